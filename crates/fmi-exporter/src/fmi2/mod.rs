//! FMI 2.0 (co-simulation and Model Exchange) over the model declaration of
//! the crate root and the engine ([`crate::engine`]):
//! - `modelDescription.xml` ([`xml`]) and its GUID ([`guid`]), a hash of
//!   what it is written from;
//! - the exported C API ([`api`]), thin exports over the engine;
//! - the standard's names and state table ([`standard`]) and C types
//!   ([`types`]).
//!
//! FMI 3.0 ([`crate::fmi3`]) is its sibling over the same engine; neither
//! calls the other's exports.

pub mod api;
pub mod guid;
pub mod standard;
pub mod types;
pub mod xml;
