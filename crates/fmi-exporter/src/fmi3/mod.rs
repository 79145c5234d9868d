//! FMI 3.0 (co-simulation and Model Exchange) over the same model
//! declaration as [`crate::fmi2`]: `modelDescription.xml` and the
//! instantiation token ([`xml`]), and the exported `fmi3*` functions
//! ([`api`]), which run the FMI 2.0 instance's checks, state machine and
//! FMU states (the two standards' state machines coincide on what these
//! FMUs do; see `api`), with the messages in FMI 3.0's terms ([`messages`]).

pub mod api;
pub mod messages;
pub mod types;
pub mod unsupported;
pub mod xml;
