//! FMI 2.0 (co-simulation and Model Exchange) over the model declaration of
//! the crate root:
//! - `modelDescription.xml` ([`xml`]) and its GUID ([`guid`]), a hash of
//!   what it is written from;
//! - the exported C API ([`api`]) with the FMI 2.0 state machine
//!   ([`state`]) and the instance behind it ([`instance`]);
//! - the standard's C types ([`types`]).
//!
//! FMI 3.0 ([`crate::fmi3`]) goes beside this module over the same
//! [`ModelSpec`](crate::ModelSpec); its exports run the same work functions
//! (`api::set_real`, ...) on the same instance, never an `fmi2*` export.

pub mod access;
pub mod api;
pub mod computed;
pub mod guid;
pub mod instance;
pub mod state;
pub mod types;
pub mod xml;
