//! Variable declarations shared by both controller FMUs, declared once so
//! that the two FMUs present the same interface for the same quantity.

use crate::control::SampleClock;
use crate::fmi2::Variable;
use crate::fmi2::snapshot::Reader;

// Measured plant state: named like the plant's outputs so that connecting
// the FMUs is name-to-name.
pub const MEASURED_Q1: Variable = Variable::real("q1", "Measured link angle q1").input(0.0).unit("rad").display_unit("deg");
pub const MEASURED_DQ1: Variable = Variable::real("dq1", "Measured link angular velocity").input(0.0).unit("rad/s");
pub const MEASURED_Q2: Variable = Variable::real("q2", "Measured motor angle q2").input(0.0).unit("rad").display_unit("deg");
pub const MEASURED_DQ2: Variable = Variable::real("dq2", "Measured motor angular velocity").input(0.0).unit("rad/s");

// Reference and its derivatives: named like the Reference FMU's outputs.
pub const REFERENCE_XD: Variable = Variable::real("xd", "Desired link angle").input(0.0).unit("rad").display_unit("deg");
pub const REFERENCE_DXD: Variable = Variable::real("dxd", "First time derivative of xd").input(0.0).unit("rad/s");
pub const REFERENCE_D2XD: Variable = Variable::real("d2xd", "Second time derivative of xd").input(0.0).unit("rad/s2");
pub const REFERENCE_D3XD: Variable = Variable::real("d3xd", "Third time derivative of xd").input(0.0).unit("rad/s3");
pub const REFERENCE_D4XD: Variable = Variable::real("d4xd", "Fourth time derivative of xd").input(0.0).unit("rad/s4");

pub const TORQUE: Variable =
    Variable::real("tau", "Applied motor torque: tau_cmd limited to +-tau_max").feedthrough_output().unit("N.m");
pub const TORQUE_COMMAND: Variable =
    Variable::real("tau_cmd", "Torque the law asks for, before the limit").feedthrough_output().unit("N.m");
pub const TORQUE_LIMIT: Variable =
    Variable::real("tau_max", "Torque limit: the applied torque is clamped to +-tau_max").parameter(10.0).above(0.0).unit("N.m");
pub const SAMPLE_PERIOD: Variable = Variable::real(
    "Ts",
    "Sample period of the digital controller: 0 = evaluated at every call (direct feedthrough); \
     > 0 = sampled at start time + n Ts and held",
)
.parameter(0.0)
.fixed()
.min(0.0)
.unit("s")
.display_unit("ms");

// The plant model the law inverts; defaults equal the plant's so that model
// mismatch is a deliberate choice.
pub const MODEL_M: Variable = Variable::real("m", "Link mass assumed by the law").parameter(1.0).min(0.0).unit("kg");
pub const MODEL_L: Variable =
    Variable::real("l", "Centre-of-mass distance assumed by the law").parameter(1.0).min(0.0).unit("m");
pub const MODEL_G: Variable = Variable::real("g", "Gravity assumed by the law").parameter(9.81).min(0.0).unit("m/s2");
pub const MODEL_I: Variable = Variable::real("I", "Link inertia assumed by the law").parameter(1.0).above(0.0).unit("kg.m2");
pub const MODEL_J: Variable = Variable::real("J", "Motor inertia assumed by the law").parameter(1.0).above(0.0).unit("kg.m2");
pub const MODEL_K: Variable =
    Variable::real("k", "Joint stiffness assumed by the law").parameter(50.0).above(0.0).unit("N.m/rad");

/// Appends a controller's sample clock to an FMU state snapshot:
/// period (f64), first sample instant (f64), next sample index (u64).
pub fn save_clock(clock: &SampleClock, out: &mut Vec<u8>) {
    let (period, first_sample, next_index) = clock.parts();
    out.extend_from_slice(&period.to_le_bytes());
    out.extend_from_slice(&first_sample.to_le_bytes());
    out.extend_from_slice(&next_index.to_le_bytes());
}

/// Reads back what `save_clock` wrote.
pub fn restore_clock(bytes: &[u8]) -> Result<SampleClock, String> {
    let mut reader = Reader::new(bytes);
    let parts = (reader.f64("sample period")?, reader.f64("first sample time")?, reader.u64("next sample index")?);
    if !(reader.is_empty() && parts.0 >= 0.0 && parts.1.is_finite()) {
        return Err("the controller's sample clock in the FMU state is malformed".into());
    }
    Ok(SampleClock::from_parts(parts))
}
