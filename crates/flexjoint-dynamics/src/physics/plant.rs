//! The single flexible joint of eq. (6) of the paper (see `docs/DERIVATION.md` §1):
//!
//! ```text
//! x1' = x2
//! x2' = -(m g l / I) sin x1 - (k / I)(x1 - x3) + tau_ext / I
//! x3' = x4
//! x4' =  (k / J)(x1 - x3) + tau / J
//! ```
//!
//! x1 = q1 is the link angle, x3 = q2 the motor angle. The link hangs: its
//! potential energy is m g l (1 - cos q1), which is what gives the
//! `+ m g l sin q1` restoring term. `tau_ext` is an external disturbance
//! torque acting on the link (zero in the paper).

use crate::parameter::Parameter;
use nalgebra::{Matrix4, Vector4};

/// State vector x = [q1, q1', q2, q2'] in rad and rad/s.
pub type State = [f64; 4];
/// Time derivative of [`State`].
pub type StateDerivative = [f64; 4];

/// Physical parameters of the joint (SI units).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FlexibleJointParams {
    /// Link mass, kg.
    pub m: f64,
    /// Distance from the joint axis to the link's centre of mass, m.
    pub l: f64,
    /// Gravitational acceleration, m/s^2.
    pub g: f64,
    /// Link inertia about the joint axis, kg m^2.
    pub link_inertia: f64,
    /// Motor (rotor) inertia, kg m^2.
    pub motor_inertia: f64,
    /// Torsional stiffness of the joint, N m / rad.
    pub stiffness: f64,
}

impl FlexibleJointParams {
    /// The link mass m: default and range (Table 1 of the paper).
    pub const M: Parameter = Parameter::any("m", 1.0).at_least(0.0);
    /// The centre-of-mass distance l.
    pub const L: Parameter = Parameter::any("l", 1.0).at_least(0.0);
    /// Gravity g.
    pub const G: Parameter = Parameter::any("g", 9.81).at_least(0.0);
    /// The link inertia I.
    pub const LINK_INERTIA: Parameter = Parameter::any("I", 1.0).above(0.0);
    /// The motor inertia J.
    pub const MOTOR_INERTIA: Parameter = Parameter::any("J", 1.0).above(0.0);
    /// The joint stiffness k.
    pub const STIFFNESS: Parameter = Parameter::any("k", 50.0).above(0.0);

    /// The motor's initial angle q2(t0) (the plant's and the drive's).
    pub const INITIAL_MOTOR_ANGLE: Parameter = Parameter::any("q2_0", 0.0);
    /// The motor's initial velocity q2'(t0).
    pub const INITIAL_MOTOR_VELOCITY: Parameter = Parameter::any("dq2_0", 0.0);

    /// Table 1 of the paper: every parameter at its default.
    pub const PAPER: Self = Self {
        m: Self::M.default,
        l: Self::L.default,
        g: Self::G.default,
        link_inertia: Self::LINK_INERTIA.default,
        motor_inertia: Self::MOTOR_INERTIA.default,
        stiffness: Self::STIFFNESS.default,
    };

    /// Gravity coefficient a = m g l / I (1/s^2).
    pub fn gravity_coefficient(&self) -> f64 {
        self.m * self.g * self.l / self.link_inertia
    }

    /// Spring coefficient b = k / I (1/s^2), which is also d f1 / d x3.
    pub fn spring_coefficient(&self) -> f64 {
        self.stiffness / self.link_inertia
    }

    /// Link acceleration f1(x1, x3) without disturbance.
    pub fn link_acceleration(&self, q1: f64, q2: f64) -> f64 {
        -self.gravity_coefficient() * q1.sin() - self.spring_coefficient() * (q1 - q2)
    }

    /// Right-hand side of the equations of motion for the given torques.
    #[inline]
    pub fn derivative(&self, x: &State, tau: f64, tau_ext: f64) -> StateDerivative {
        let spring_torque = self.stiffness * (x[0] - x[2]);
        let gravity_torque = self.m * self.g * self.l * x[0].sin();
        [
            x[1],
            (-gravity_torque - spring_torque + tau_ext) / self.link_inertia,
            x[3],
            (spring_torque + tau) / self.motor_inertia,
        ]
    }

    /// The Jacobian of [`Self::derivative`] at `x`: the equations are
    /// affine in both torques, so it does not depend on them.
    pub fn jacobian(&self, x: &State) -> PlantJacobian {
        let (i, j, k) = (self.link_inertia, self.motor_inertia, self.stiffness);
        // d/dx1 of the link acceleration: gravity's slope m g l cos x1 and the spring.
        let link_stiffness = -(self.m * self.g * self.l * x[0].cos() + k) / i;
        PlantJacobian {
            state: Matrix4::new(
                0.0,
                1.0,
                0.0,
                0.0, //
                link_stiffness,
                0.0,
                k / i,
                0.0, //
                0.0,
                0.0,
                0.0,
                1.0, //
                k / j,
                0.0,
                -k / j,
                0.0,
            ),
            torque: Vector4::new(0.0, 0.0, 0.0, 1.0 / j),
            disturbance: Vector4::new(0.0, 1.0 / i, 0.0, 0.0),
        }
    }

    /// Total mechanical energy (J): kinetic energy of link and motor, spring
    /// energy, and the link's potential energy measured from hanging at rest.
    /// Conserved when both torques are zero.
    pub fn energy(&self, x: &State) -> f64 {
        let kinetic = 0.5 * self.link_inertia * x[1] * x[1] + 0.5 * self.motor_inertia * x[3] * x[3];
        let spring = 0.5 * self.stiffness * (x[0] - x[2]) * (x[0] - x[2]);
        let gravity = self.m * self.g * self.l * (1.0 - x[0].cos());
        kinetic + spring + gravity
    }

    /// Angular frequency (rad/s) of the free joint's elastic mode for small
    /// motion without gravity: the link and motor swing against the spring.
    pub fn elastic_mode_frequency(&self) -> f64 {
        (self.stiffness * (1.0 / self.link_inertia + 1.0 / self.motor_inertia)).sqrt()
    }

    /// Checks the physical admissibility of the parameters, naming the first
    /// offending one together with its valid range.
    pub fn validate(&self) -> Result<(), String> {
        Self::M.check(self.m)?;
        Self::L.check(self.l)?;
        Self::G.check(self.g)?;
        Self::LINK_INERTIA.check(self.link_inertia)?;
        Self::MOTOR_INERTIA.check(self.motor_inertia)?;
        Self::STIFFNESS.check(self.stiffness)
    }
}

/// The partial derivatives of the state derivative x' = f(x, tau, tau_ext)
/// (`docs/DERIVATION.md` §1): the linearization x' ~ A dx + b dtau + e dtau_ext.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PlantJacobian {
    /// A = df/dx (row: component of x', column: component of x).
    pub state: Matrix4<f64>,
    /// b = df/dtau.
    pub torque: Vector4<f64>,
    /// e = df/dtau_ext.
    pub disturbance: Vector4<f64>,
}

impl PlantJacobian {
    /// The directional derivative of x' along (dx, dtau, dtau_ext).
    pub fn apply(&self, dx: &State, dtau: f64, dtau_ext: f64) -> StateDerivative {
        (self.state * Vector4::from(*dx) + self.torque * dtau + self.disturbance * dtau_ext).into()
    }
}

impl Default for FlexibleJointParams {
    fn default() -> Self {
        Self::PAPER
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn derivative_matches_equation_six() {
        let p = FlexibleJointParams::PAPER;
        let x = [0.3, 0.5, -0.2, 0.7];
        let d = p.derivative(&x, 2.0, 0.0);
        assert_eq!(d[0], 0.5);
        assert!((d[1] - (-9.81 * 0.3f64.sin() - 50.0 * 0.5)).abs() < 1e-14);
        assert_eq!(d[2], 0.7);
        assert!((d[3] - (50.0 * 0.5 + 2.0)).abs() < 1e-14);
        assert!((d[1] - p.link_acceleration(x[0], x[2])).abs() < 1e-14);
    }

    #[test]
    fn energy_rate_is_the_power_of_the_torques() {
        // dE/dt = tau * q2' + tau_ext * q1' along any trajectory.
        let p = FlexibleJointParams { m: 1.3, l: 0.7, g: 9.81, link_inertia: 0.8, motor_inertia: 1.4, stiffness: 35.0 };
        let x = [0.4, -0.3, 0.1, 0.9];
        let (tau, tau_ext) = (1.5, -0.4);
        let d = p.derivative(&x, tau, tau_ext);
        let eps = 1e-6;
        let plus = p.energy(&std::array::from_fn(|i| x[i] + eps * d[i]));
        let minus = p.energy(&std::array::from_fn(|i| x[i] - eps * d[i]));
        let rate = (plus - minus) / (2.0 * eps);
        assert!((rate - (tau * x[3] + tau_ext * x[1])).abs() < 1e-7, "rate {rate}");
    }

    #[test]
    fn jacobian_matches_central_differences_at_random_points() {
        let mut worst = 0.0f64;
        let mut seed = 0x2545_f491_4f6c_dd1du64;
        let mut uniform = |low: f64, high: f64| {
            seed ^= seed << 13;
            seed ^= seed >> 7;
            seed ^= seed << 17;
            low + (high - low) * ((seed >> 11) as f64 / (1u64 << 53) as f64)
        };
        for _ in 0..1000 {
            let p = FlexibleJointParams {
                m: uniform(0.5, 2.0),
                l: uniform(0.3, 1.5),
                g: uniform(5.0, 12.0),
                link_inertia: uniform(0.3, 2.0),
                motor_inertia: uniform(0.3, 2.0),
                stiffness: uniform(10.0, 5000.0),
            };
            let x: State = std::array::from_fn(|_| uniform(-3.0, 3.0));
            let (tau, tau_ext) = (uniform(-10.0, 10.0), uniform(-1.0, 1.0));
            let dx: State = std::array::from_fn(|_| uniform(-1.0, 1.0));
            let (dtau, dtau_ext) = (uniform(-1.0, 1.0), uniform(-1.0, 1.0));
            // Only sin x1 bends f, so a wide step costs little truncation
            // (h^2/6 m g l/I ~ 1e-8) and keeps rounding (eps |k x| / h) small.
            let h = 1e-4;
            let at = |s: f64| {
                let moved: State = std::array::from_fn(|i| x[i] + s * dx[i]);
                p.derivative(&moved, tau + s * dtau, tau_ext + s * dtau_ext)
            };
            let (ahead, behind) = (at(h), at(-h));
            let analytic = p.jacobian(&x).apply(&dx, dtau, dtau_ext);
            let value = p.derivative(&x, tau, tau_ext);
            for i in 0..4 {
                let numeric = (ahead[i] - behind[i]) / (2.0 * h);
                // Floor: where the terms of f cancel, its rounding (eps k |x| / h) dominates.
                let error = (analytic[i] - numeric).abs() / analytic[i].abs().max(1e-3 * value[i].abs()).max(1e-6);
                worst = worst.max(error);
                assert!(error < 1e-6, "component {i}: {} vs {numeric} at {x:?}, {p:?}", analytic[i]);
            }
        }
        println!("plant Jacobian: worst relative error against central differences {worst:.2e}");
    }

    #[test]
    fn validation_names_the_parameter_and_its_range() {
        let mut p = FlexibleJointParams::PAPER;
        assert!(p.validate().is_ok());
        p.stiffness = 0.0;
        let msg = p.validate().unwrap_err();
        assert!(msg.contains("k = 0") && msg.contains("> 0"), "{msg}");
        p = FlexibleJointParams { g: -1.0, ..FlexibleJointParams::PAPER };
        assert!(p.validate().unwrap_err().contains("g = -1"));
        p = FlexibleJointParams { link_inertia: f64::NAN, ..FlexibleJointParams::PAPER };
        assert!(p.validate().unwrap_err().contains("I = NaN"));
    }
}
