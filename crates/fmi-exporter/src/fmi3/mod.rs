//! FMI 3.0 (co-simulation and Model Exchange) over the same model
//! declaration as [`crate::fmi2`]: `modelDescription.xml` and the
//! instantiation token ([`xml`]), and the exported `fmi3*` functions
//! ([`api`]), which run the FMI 2.0 instance's checks, state machine and
//! FMU states (the two standards' state machines coincide on what these
//! FMUs do; see `api`), with the messages written in FMI 3.0's terms
//! ([`crate::standard`]); the functions these FMUs do not provide are
//! refused from one table ([`unsupported`]).

pub mod api;
pub mod types;
pub mod unsupported;
pub mod xml;
