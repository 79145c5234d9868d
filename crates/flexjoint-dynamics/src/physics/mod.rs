//! Physics of the flexible-joint manipulator, free of any FMI concern.
//!
//! `plant` holds the equations of motion, `integrator` the fixed-step
//! Runge-Kutta scheme that advances them over a communication step, and
//! `dop853` the error-controlled one used when the host sets a tolerance;
//! `drive` is the plant's rotor and spring alone, for a host that carries the link.

pub mod dop853;
mod dop853_tableau;
pub mod drive;
pub mod integrator;
pub mod plant;

pub use dop853::Dop853;
pub use drive::{DriveJacobian, DriveParams, DriveState, LinkMotion};
pub use integrator::{Rk4, StepError};
pub use plant::{FlexibleJointParams, PlantJacobian, State, StateDerivative};
