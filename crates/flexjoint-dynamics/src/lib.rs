//! The science of flexjoint-fmu, free of any FMI concern:
//! - [`physics`]: the plant's equations of motion and the RK4 integrator;
//! - [`control`]: the control laws, the reference trajectories and
//!   sample-and-hold;
//! - [`parameter`]: a scalar parameter's name, default and valid range,
//!   declared once here and read both by the checks of this crate and by
//!   the FMU declarations built on it.

pub mod control;
pub mod parameter;
pub mod physics;

/// The compact number text of every message.
pub use number_text as numbers;
