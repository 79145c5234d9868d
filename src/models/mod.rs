//! One adapter per FMU: it declares the FMU's variables (the single source
//! of their names, value references, units, ranges and descriptions) and
//! binds them to the physics and control code.

pub mod flexible_joint;

use crate::fmi2::ModelSpec;

/// Every model this binary can instantiate; `fmi2Instantiate` picks one by
/// GUID, and the packager writes one `.fmu` for each.
pub const ALL: &[&ModelSpec] = &[&flexible_joint::SPEC];
