//! Fixed-step classical Runge-Kutta (RK4) over one communication step.
//!
//! A communication step of length h is split into n = ceil(h / max_step)
//! equal sub-steps, so the integrator always lands exactly on t + h, for any
//! h, without a shortened last step. The inputs are held constant over the
//! step (zero-order hold), so the right-hand side is smooth inside the step
//! and RK4 keeps its fourth order. RK4 was chosen over an adaptive method
//! because its cost per step is fixed and small (4 evaluations per sub-step)
//! and its error at the default sub-step is far below what the tests demand
//! (see `BENCHMARKS.md` and the order-of-convergence test).

use crate::numbers::Compact;

/// Why a step could not be taken. The caller's state is left untouched.
#[derive(Clone, Debug, PartialEq)]
pub enum StepError {
    /// h was not a positive finite number.
    InvalidStepSize(f64),
    /// The solution left the finite numbers (inputs far too large).
    NonFiniteState,
    /// h / max_step asks for more than [`MAX_SUBSTEPS`] sub-steps, which
    /// would take unbounded time (a huge h, or a tiny max_step).
    TooManySubsteps { h: f64, max_step: f64 },
    /// The error-controlled integrator needed a step too small to make
    /// progress in floating point (a singularity, or absurd inputs).
    StepSizeUnderflow { t: f64, step: f64 },
    /// The error-controlled integrator took [`super::dop853::MAX_ATTEMPTS`]
    /// internal steps without reaching the end of the communication step.
    TooManyInternalSteps { h: f64, tolerance: f64 },
}

/// The most sub-steps one step may take: about half a second of computing
/// for the plant (measured 0.57 s). A host asking for more (h = 1e300, or
/// max_step = 1e-300) gets an error in bounded time instead of a process
/// that hangs.
pub const MAX_SUBSTEPS: u64 = 10_000_000;

impl std::fmt::Display for StepError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            StepError::InvalidStepSize(h) => write!(f, "step size {} is not a positive finite number", Compact(*h)),
            StepError::NonFiniteState => write!(f, "the state became non-finite during the step"),
            StepError::TooManySubsteps { h, max_step } => write!(
                f,
                "a step of {} s with sub-steps of at most {} s needs more than {MAX_SUBSTEPS} sub-steps; take shorter steps or a larger max_step",
                Compact(*h),
                Compact(*max_step)
            ),
            StepError::StepSizeUnderflow { t, step } => write!(
                f,
                "the error-controlled integrator's step size underflowed ({} s at t = {} s): the tolerance cannot be met",
                Compact(*step),
                Compact(*t)
            ),
            StepError::TooManyInternalSteps { h, tolerance } => write!(
                f,
                "a step of {} s at tolerance {} needs more than {} internal steps; take shorter steps or a larger tolerance",
                Compact(*h),
                Compact(*tolerance),
                super::dop853::MAX_ATTEMPTS
            ),
        }
    }
}

/// The RK4 integrator with its largest allowed sub-step.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Rk4 {
    pub max_step: f64,
}

impl Rk4 {
    /// The largest sub-step max_step (s): default and range.
    pub const MAX_STEP: crate::parameter::Parameter =
        crate::parameter::Parameter::any("max_step", 1e-3).above(0.0).at_most(1.0);

    /// Number of equal sub-steps used for a step of length `h`.
    pub fn substeps(&self, h: f64) -> u64 {
        // One sub-step, the common case, without a division (h / max_step
        // <= 1 gives 1 below too) or the libm call of `ceil`.
        if h <= self.max_step {
            return 1;
        }
        // The small relative slack keeps h = 1 ms with max_step = 1 ms at one
        // sub-step despite rounding in h.
        let ratio = (h / self.max_step) * (1.0 - 1e-12);
        if ratio <= 1.0 { 1 } else { ratio.ceil() as u64 }
    }

    /// Advances `x` by `h` under the autonomous right-hand side `f` (the
    /// plant's four states, or the drive's two). On error `x` is unchanged. Takes bounded time: at most
    /// [`MAX_SUBSTEPS`] sub-steps, and it stops at the first sub-step whose
    /// result is not finite (a non-finite state never becomes finite again).
    #[inline]
    pub fn step<const N: usize>(
        &self,
        x: &mut [f64; N],
        h: f64,
        f: impl Fn(&[f64; N]) -> [f64; N],
    ) -> Result<(), StepError> {
        // Positive and finite (NaN fails both comparisons).
        if !(h > 0.0 && h <= f64::MAX) {
            return Err(StepError::InvalidStepSize(h));
        }
        let n = self.substeps(h);
        if n > MAX_SUBSTEPS {
            return Err(StepError::TooManySubsteps { h, max_step: self.max_step });
        }
        // h / 1 is h: no division for the common single sub-step.
        let dt = if n == 1 { h } else { h / n as f64 };
        // The first sub-step outside the loop: the common single sub-step is
        // then straight-line code, without the loop's set-up (callgrind:
        // benches/c_host/instructions.py, BENCHMARKS.md).
        let mut y = rk4_substep(x, dt, &f);
        if !all_finite(&y) {
            return Err(StepError::NonFiniteState);
        }
        for _ in 1..n {
            y = rk4_substep(&y, dt, &f);
            if !all_finite(&y) {
                return Err(StepError::NonFiniteState);
            }
        }
        *x = y;
        Ok(())
    }
}

/// Whether every component is finite, in a few instructions: v * 0 is ±0
/// for a finite v and NaN for an infinite or NaN one, and a sum of ±0 is ±0,
/// which equals 0; any NaN makes the sum NaN, which does not. (The same
/// answer as `iter().all(is_finite)`, without a compare and branch per
/// component; it cannot overflow, unlike a sum of the values themselves.)
#[inline]
fn all_finite<const N: usize>(y: &[f64; N]) -> bool {
    y.iter().fold(0.0, |sum, v| sum + v * 0.0) == 0.0
}

#[inline]
fn rk4_substep<const N: usize>(y: &[f64; N], dt: f64, f: &impl Fn(&[f64; N]) -> [f64; N]) -> [f64; N] {
    let along = |k: &[f64; N], c: f64| -> [f64; N] { std::array::from_fn(|i| y[i] + c * k[i]) };
    let k1 = f(y);
    let k2 = f(&along(&k1, 0.5 * dt));
    let k3 = f(&along(&k2, 0.5 * dt));
    let k4 = f(&along(&k3, dt));
    std::array::from_fn(|i| y[i] + dt / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn all_finite_agrees_with_is_finite() {
        let specials = [
            0.0,
            -0.0,
            1.0,
            -2.5,
            f64::MAX,
            f64::MIN,
            f64::MIN_POSITIVE,
            5e-324,
            -5e-324,
            f64::INFINITY,
            f64::NEG_INFINITY,
            f64::NAN,
        ];
        for &a in &specials {
            for &b in &specials {
                for &c in &specials {
                    for &d in &[0.0, f64::MAX, f64::NAN, f64::NEG_INFINITY] {
                        let y = [a, b, c, d];
                        assert_eq!(all_finite(&y), y.iter().all(|v| v.is_finite()), "{y:?}");
                    }
                }
            }
        }
    }
    use crate::physics::{FlexibleJointParams, State};

    /// Integrates the free paper case from x0 over `duration` in steps of `h`.
    fn free_paper_case(h: f64, duration: f64, max_step: f64) -> State {
        let p = FlexibleJointParams::PAPER;
        let solver = Rk4 { max_step };
        let mut x = [0.3, 0.5, 0.3, 0.5];
        let steps = (duration / h).round() as usize;
        for _ in 0..steps {
            solver.step(&mut x, h, |s| p.derivative(s, 0.0, 0.0)).unwrap();
        }
        x
    }

    #[test]
    fn order_of_convergence_is_four() {
        // Halving the step must divide the error by about 2^4 = 16. The
        // reference is the same scheme at a much finer step.
        let reference = free_paper_case(1e-4, 2.0, 1e-4 / 8.0);
        let error = |h: f64| (free_paper_case(h, 2.0, h)[0] - reference[0]).abs();
        let (e1, e2, e3) = (error(0.02), error(0.01), error(0.005));
        let order_a = (e1 / e2).log2();
        let order_b = (e2 / e3).log2();
        println!("RK4 errors {e1:.3e} {e2:.3e} {e3:.3e}, observed orders {order_a:.3} {order_b:.3}");
        assert!((order_a - 4.0).abs() < 0.15 && (order_b - 4.0).abs() < 0.15, "orders {order_a} {order_b}");
    }

    #[test]
    fn lands_exactly_on_the_step_end_with_substeps() {
        let solver = Rk4 { max_step: 1e-3 };
        assert_eq!(solver.substeps(1e-3), 1);
        assert_eq!(solver.substeps(0.0025), 3);
        assert_eq!(solver.substeps(1e-5), 1);
        // The shortcut for h <= max_step agrees with the rounded ratio it skips,
        // and h just above max_step (by rounding) still takes one sub-step.
        for max_step in [1e-3, 0.1, 1.0 / 3.0, 7e-5] {
            let solver = Rk4 { max_step };
            let mut h = max_step;
            for _ in 0..8 {
                let ratio = (h / max_step) * (1.0 - 1e-12);
                assert_eq!(solver.substeps(h), if ratio <= 1.0 { 1 } else { ratio.ceil() as u64 }, "h = {h:e}");
                h = f64::from_bits(h.to_bits() - 1);
            }
            assert_eq!(solver.substeps(f64::from_bits(max_step.to_bits() + 1)), 1);
        }
        // x' = 1 integrates exactly: the end time is what was asked.
        let mut x = [0.0; 4];
        solver.step(&mut x, 0.0025, |_| [1.0, 0.0, 0.0, 0.0]).unwrap();
        assert!((x[0] - 0.0025).abs() < 1e-18);
    }

    #[test]
    fn refuses_bad_steps_and_keeps_the_state() {
        let solver = Rk4 { max_step: 1e-3 };
        let mut x = [1.0, 2.0, 3.0, 4.0];
        for h in [0.0, -1e-3, f64::NAN, f64::INFINITY] {
            assert!(matches!(solver.step(&mut x, h, |s| *s), Err(StepError::InvalidStepSize(_))));
        }
        assert_eq!(solver.step(&mut x, 1e-3, |_| [f64::INFINITY; 4]), Err(StepError::NonFiniteState));
        assert_eq!(x, [1.0, 2.0, 3.0, 4.0]);
    }

    #[test]
    fn refuses_steps_that_would_take_unbounded_time() {
        // Each of these used to loop for (nearly) ever: u64::MAX sub-steps.
        let p = FlexibleJointParams::PAPER;
        let mut x = [1.0, 2.0, 3.0, 4.0];
        for (max_step, h) in [(1e-3, 1e300), (1e-300, 1e-3), (1e-3, 1e5)] {
            let started = std::time::Instant::now();
            let result = Rk4 { max_step }.step(&mut x, h, |s| p.derivative(s, 0.0, 0.0));
            assert!(matches!(result, Err(StepError::TooManySubsteps { .. })), "{result:?}");
            assert!(started.elapsed().as_secs_f64() < 0.1);
        }
        assert_eq!(x, [1.0, 2.0, 3.0, 4.0]);
        // The largest allowed number of sub-steps is still taken.
        assert_eq!(Rk4 { max_step: 1e-3 }.substeps(1e4), MAX_SUBSTEPS);
        // A state that leaves the finite numbers stops the step at once.
        let started = std::time::Instant::now();
        let result = Rk4 { max_step: 1e-3 }.step(&mut x, 1e3, |_| [f64::MAX; 4]);
        assert_eq!(result, Err(StepError::NonFiniteState));
        assert!(started.elapsed().as_secs_f64() < 0.1);
    }

    #[test]
    fn free_motion_conserves_energy() {
        let p = FlexibleJointParams::PAPER;
        let x0 = [0.3, 0.5, 0.3, 0.5];
        let x = free_paper_case(1e-3, 10.0, 1e-3);
        let drift = ((p.energy(&x) - p.energy(&x0)) / p.energy(&x0)).abs();
        println!("relative energy drift over 10 s at h = 1 ms: {drift:.3e}");
        assert!(drift < 1e-9, "drift {drift}");
    }
}
