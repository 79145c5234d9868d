//! One adapter per FMU: it declares the FMU's variables (the single source
//! of their names, value references, units, ranges and descriptions) and
//! binds them to the physics and control code; [`closed_loop`] declares
//! the systems of FMUs that the SSP files carry.

pub mod closed_loop;
mod common;
pub mod flexible_joint;
pub mod reference;
pub mod sliding_mode_controller;
pub mod synergetic_controller;

use crate::fmi2::ModelSpec;

/// Every model this binary can instantiate; `fmi2Instantiate` picks one by
/// GUID, and the packager writes one `.fmu` for each.
pub const ALL: &[&ModelSpec] =
    &[&flexible_joint::SPEC, &synergetic_controller::SPEC, &sliding_mode_controller::SPEC, &reference::SPEC];
