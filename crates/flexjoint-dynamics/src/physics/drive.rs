//! The drive of the flexible joint: the motor rotor and the torsion spring
//! of the plant (`plant.rs`, `docs/DERIVATION.md` §1), with the link left to
//! whatever model carries it (a multibody host), which supplies the link's
//! angle q1 and velocity q1' and receives the spring's torque:
//!
//! ```text
//! q2'' = (tau - tau_spring) / J
//! tau_spring = k (q2 - q1) + d (q2' - q1')     (the torque on the link)
//! ```
//!
//! The signs are the plant's: its link sees `-k (q1 - q2) = k (q2 - q1)`
//! and its motor `k (q1 - q2) + tau`. A rigid link I q1'' = -m g l sin q1 +
//! tau_spring (+ tau_ext) closes the drive into eq. (6) exactly when d = 0.
//! The damping d (viscous, between rotor and link) is not in the paper:
//! its default is 0.

use super::plant::FlexibleJointParams;
use crate::parameter::Parameter;
use nalgebra::{Matrix2, Matrix2x3, Vector2, Vector3};

/// The drive's state [q2, q2'] in rad and rad/s.
pub type DriveState = [f64; 2];

/// What the link's model supplies: its angle q1 and velocity q1'.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LinkMotion {
    pub q1: f64,
    pub dq1: f64,
}

/// The drive's parameters (SI units).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DriveParams {
    /// Motor (rotor) inertia J, kg m^2.
    pub motor_inertia: f64,
    /// Torsional stiffness k, N m / rad.
    pub stiffness: f64,
    /// Viscous damping d of the spring, N m s / rad.
    pub damping: f64,
}

impl DriveParams {
    /// J: the plant's declaration, so the two cannot differ.
    pub const MOTOR_INERTIA: Parameter = FlexibleJointParams::MOTOR_INERTIA;
    /// k: the plant's declaration.
    pub const STIFFNESS: Parameter = FlexibleJointParams::STIFFNESS;
    /// d: none in the paper.
    pub const DAMPING: Parameter = Parameter::any("d", 0.0).at_least(0.0);
    /// q2(t0): the plant's.
    pub const INITIAL_ANGLE: Parameter = FlexibleJointParams::INITIAL_MOTOR_ANGLE;
    /// q2'(t0): the plant's.
    pub const INITIAL_VELOCITY: Parameter = FlexibleJointParams::INITIAL_MOTOR_VELOCITY;

    /// The paper's rotor and spring (Table 1), undamped.
    pub const PAPER: Self = Self {
        motor_inertia: Self::MOTOR_INERTIA.default,
        stiffness: Self::STIFFNESS.default,
        damping: Self::DAMPING.default,
    };

    /// The torque the spring puts on the link (and minus that on the rotor).
    #[inline]
    pub fn spring_torque(&self, x: &DriveState, link: LinkMotion) -> f64 {
        self.stiffness * (x[0] - link.q1) + self.damping * (x[1] - link.dq1)
    }

    /// Right-hand side of the rotor's equation of motion with the motor
    /// torque `tau` and the link's motion held.
    #[inline]
    pub fn derivative(&self, x: &DriveState, tau: f64, link: LinkMotion) -> DriveState {
        [x[1], (tau - self.spring_torque(x, link)) / self.motor_inertia]
    }

    /// The partial derivatives of the state derivative and of the spring
    /// torque: everything is affine, so they are constant.
    pub fn jacobian(&self) -> DriveJacobian {
        let (j, k, d) = (self.motor_inertia, self.stiffness, self.damping);
        DriveJacobian {
            state: Matrix2::new(0.0, 1.0, -k / j, -d / j),
            // Columns: tau, q1, dq1.
            inputs: Matrix2x3::new(0.0, 0.0, 0.0, 1.0 / j, k / j, d / j),
            spring_state: Vector2::new(k, d),
            spring_inputs: Vector3::new(0.0, -k, -d),
        }
    }

    /// Checks the parameters, naming the first offending one and its range.
    pub fn validate(&self) -> Result<(), String> {
        Self::MOTOR_INERTIA.check(self.motor_inertia)?;
        Self::STIFFNESS.check(self.stiffness)?;
        Self::DAMPING.check(self.damping)
    }
}

impl Default for DriveParams {
    fn default() -> Self {
        Self::PAPER
    }
}

/// The linearization of the drive in its state x = [q2, q2'] and inputs
/// u = [tau, q1, q1']: x' ~ A dx + B du, tau_spring ~ c dx + e du.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DriveJacobian {
    pub state: Matrix2<f64>,
    pub inputs: Matrix2x3<f64>,
    pub spring_state: Vector2<f64>,
    pub spring_inputs: Vector3<f64>,
}

impl DriveJacobian {
    /// The directional derivatives (of x', of tau_spring) along (dx, du).
    pub fn apply(&self, dx: &DriveState, du: [f64; 3]) -> (DriveState, f64) {
        let (dx, du) = (Vector2::from(*dx), Vector3::from(du));
        ((self.state * dx + self.inputs * du).into(), self.spring_state.dot(&dx) + self.spring_inputs.dot(&du))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::physics::{Rk4, State};

    #[test]
    fn with_a_rigid_link_the_drive_is_the_plant() {
        // The link I q1'' = -m g l sin q1 + tau_spring with the drive's
        // q2'' is eq. (6), term for term, at random states and torques.
        let plant =
            FlexibleJointParams { m: 1.3, l: 0.7, g: 9.81, link_inertia: 0.8, motor_inertia: 1.4, stiffness: 35.0 };
        let drive = DriveParams { motor_inertia: plant.motor_inertia, stiffness: plant.stiffness, damping: 0.0 };
        for (x, tau) in [([0.4, -0.3, 0.1, 0.9], 1.5), ([-2.0, 1.0, 3.0, -0.5], -7.0), ([0.0; 4], 0.0)] {
            let link = LinkMotion { q1: x[0], dq1: x[1] };
            let spring = drive.spring_torque(&[x[2], x[3]], link);
            let link_acceleration = (-plant.m * plant.g * plant.l * x[0].sin() + spring) / plant.link_inertia;
            let [dq2, ddq2] = drive.derivative(&[x[2], x[3]], tau, link);
            let coupled: State = [x[1], link_acceleration, dq2, ddq2];
            let direct = plant.derivative(&x, tau, 0.0);
            for i in 0..4 {
                assert!((coupled[i] - direct[i]).abs() <= 1e-14 * (1.0 + direct[i].abs()), "{coupled:?} {direct:?}");
            }
        }
    }

    #[test]
    fn the_damping_takes_energy_out_of_the_spring() {
        // With the link held at rest, the rotor's energy (kinetic + spring)
        // falls at the rate d q2'^2 and is conserved for d = 0.
        for damping in [0.0, 0.8] {
            let drive = DriveParams { damping, ..DriveParams::PAPER };
            let energy = |x: &DriveState| 0.5 * drive.motor_inertia * x[1] * x[1] + 0.5 * drive.stiffness * x[0] * x[0];
            let link = LinkMotion { q1: 0.0, dq1: 0.0 };
            let mut x = [0.2, -0.4];
            let e0 = energy(&x);
            for _ in 0..1000 {
                Rk4 { max_step: 1e-3 }.step(&mut x, 1e-3, |s| drive.derivative(s, 0.0, link)).unwrap();
            }
            let loss = e0 - energy(&x);
            if damping == 0.0 { assert!(loss.abs() < 1e-9 * e0, "{loss}") } else { assert!(loss > 0.1 * e0, "{loss}") }
        }
    }

    #[test]
    fn the_jacobian_is_exact() {
        // Affine: one-sided differences of any size agree to rounding.
        let drive = DriveParams { motor_inertia: 0.7, stiffness: 120.0, damping: 0.3 };
        let (x, tau, link) = ([0.3, -1.2], 2.0, LinkMotion { q1: 0.1, dq1: 0.4 });
        let (dx, du) = ([0.5, -0.25], [1.0, -0.75, 0.2]);
        let (rate, spring) = drive.jacobian().apply(&dx, du);
        let moved = [x[0] + dx[0], x[1] + dx[1]];
        let moved_link = LinkMotion { q1: link.q1 + du[1], dq1: link.dq1 + du[2] };
        let ahead = drive.derivative(&moved, tau + du[0], moved_link);
        let here = drive.derivative(&x, tau, link);
        for i in 0..2 {
            assert!((ahead[i] - here[i] - rate[i]).abs() < 1e-12, "{i}");
        }
        let spring_change = drive.spring_torque(&moved, moved_link) - drive.spring_torque(&x, link);
        assert!((spring_change - spring).abs() < 1e-12);
    }

    #[test]
    fn validation_names_the_parameter_and_its_range() {
        assert!(DriveParams::PAPER.validate().is_ok());
        let msg = DriveParams { damping: -0.1, ..DriveParams::PAPER }.validate().unwrap_err();
        assert_eq!(msg, "parameter d = -0.1 is invalid: it must be finite and >= 0");
        assert!(DriveParams { motor_inertia: 0.0, ..DriveParams::PAPER }.validate().unwrap_err().contains("J = 0"));
    }
}
