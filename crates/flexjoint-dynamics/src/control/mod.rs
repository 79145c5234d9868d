//! Control laws and reference trajectories, free of any FMI concern.
//!
//! `reference` generates the desired link angle and its first four time
//! derivatives, `synergetic` and `sliding_mode` hold the two control laws of
//! `docs/DERIVATION.md` §3 and §4. `tracking` computes the tracking errors both
//! laws share.

use crate::numbers::Compact;

pub mod reference;
pub mod sampling;
pub mod sliding_mode;
pub mod synergetic;
#[cfg(test)]
mod test_support;
mod tracking;

pub use reference::{ReferenceSample, Trajectory};
pub use sampling::SampleClock;
pub use sliding_mode::{SlidingModeController, SlidingModeGains, SlidingModeOutput};
pub use synergetic::{OuterManifold, SynergeticController, SynergeticGains, SynergeticOutput, SynergeticTerms};

/// Clamps `value` to [-limit, limit]. Unlike `f64::clamp` it never panics
/// (a NaN limit lets the value through), and a NaN value stays NaN so a
/// broken state is not hidden behind a plausible torque.
fn saturate(value: f64, limit: f64) -> f64 {
    if value > limit {
        limit
    } else if value < -limit {
        -limit
    } else {
        value
    }
}

/// Refuses `value` unless it is finite and `in_range`; the message names the
/// parameter, its value and the valid range, like
/// `FlexibleJointParams::validate`.
fn require(name: &str, value: f64, in_range: bool, range: &str) -> Result<(), String> {
    if in_range && value.is_finite() {
        Ok(())
    } else {
        Err(format!("parameter {name} = {} is invalid: it must be finite and {range}", Compact(value)))
    }
}

/// Refuses a non-finite `value` of a parameter that may take any real value.
fn require_finite(name: &str, value: f64) -> Result<(), String> {
    if value.is_finite() {
        Ok(())
    } else {
        Err(format!("parameter {name} = {} is invalid: it must be finite", Compact(value)))
    }
}
