//! flexjoint-fmu: a flexible-joint manipulator, its controllers and a
//! reference trajectory, exported as FMI 2.0 co-simulation FMUs.
//!
//! Layers, from the science to the interface:
//! - [`physics`]: the plant's equations of motion and the integrator;
//! - [`control`]: the control laws and the reference trajectories;
//! - [`fmi2`]: a general FMI 2.0 co-simulation exporter that knows nothing
//!   of flexible joints (variables, XML, state machine, C API);
//! - [`models`]: one adapter per FMU that declares its variables and binds
//!   them to the physics or control code, and the closed-loop system;
//! - [`ssp`]: a general SSP 1.0 writer (systems of FMUs, their connections
//!   and parameter sets) that knows nothing of flexible joints either.

pub mod control;
pub mod fmi2;
pub mod models;
pub mod numbers;
pub mod physics;
pub mod ssp;

/// The models this library exports, for the FMI layer's `fmi2Instantiate`
/// and for the packager.
pub fn registry() -> &'static [&'static fmi2::ModelSpec] {
    models::ALL
}
