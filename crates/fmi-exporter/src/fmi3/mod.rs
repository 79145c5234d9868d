//! FMI 3.0 (co-simulation and Model Exchange) over the same model
//! declaration and engine ([`crate::engine`]) as [`crate::fmi2`]:
//! `modelDescription.xml` and the instantiation token ([`xml`]), the
//! exported `fmi3*` functions ([`api`]), thin exports over the engine, the
//! standard's names and state table ([`standard`]) and C types
//! ([`types`]); the functions these FMUs do not provide are refused from
//! one table ([`unsupported`]).

pub mod api;
#[cfg(test)]
mod instance_tests;
pub mod standard;
pub mod types;
pub mod unsupported;
pub mod xml;
