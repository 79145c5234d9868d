//! flexjoint-fmu: a flexible-joint manipulator, its controllers and a
//! reference trajectory, exported as FMUs of FMI 2.0 and FMI 3.0
//! (co-simulation and Model Exchange).
//!
//! Layers, from the science to the interface:
//! - [`physics`]: the plant's equations of motion and the integrator;
//! - [`control`]: the control laws and the reference trajectories;
//! - [`fmi_exporter`] (crates/fmi-exporter): a general FMI 2.0 and 3.0
//!   exporter (co-simulation and Model Exchange) that knows nothing of
//!   flexible joints (variables, XML, state machine, C API);
//! - [`models`]: one adapter per FMU that declares its variables and binds
//!   them to the physics or control code, and the closed-loop system.
//!
//! The packager (tools/package-fmus, its own crate so that this one links
//! neither zip nor the dev host) writes the `.fmu` and `.ssp` files.

pub mod models;

pub use flexjoint_dynamics::{control, numbers, physics};

// The models this binary exports: `fmi2Instantiate` picks one by GUID.
fmi_exporter::export_models!(
    models::flexible_joint::SPEC,
    models::synergetic_controller::SPEC,
    models::sliding_mode_controller::SPEC,
    models::reference::SPEC,
    models::flexible_joint_drive::SPEC,
);

/// The models this library exports, for the packager and the tests.
pub fn registry() -> &'static [&'static fmi_exporter::ModelSpec] {
    fmi_exporter::engine::registry::models()
}

/// The C header of the exported API, as build.rs wrote it with cbindgen
/// (the packager copies it to `dist/include/`).
pub const C_HEADER_PATH: &str = concat!(env!("OUT_DIR"), "/flexjoint_fmu.h");
