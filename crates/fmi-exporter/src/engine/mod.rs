//! The engine both standards' exports run on, in neither standard's terms:
//! the boundary of every export ([`boundary`]: the instance pointer, the
//! panic guard, the host's arrays, the instantiation), the instance
//! ([`instance`]: lifecycle, values with their checks, derivatives, steps,
//! FMU states, Model Exchange), its state machine as data ([`state`]), the
//! names and table of each standard as data ([`standard`]), FMU state
//! snapshots ([`snapshot`]), the models of the binary ([`registry`]), and
//! the work of every exported function ([`calls`]), which each standard's
//! C exports run.
//!
//! Rules (checked by `tests/engine_rules.rs` of this crate): nothing here
//! names either standard's module or C types (comments may cite the
//! standards' text), and nothing here reaches up into `crate::fmi2` or
//! `crate::fmi3`; those two are thin C exports over this module.

pub mod access;
pub mod boundary;
pub mod calls;
pub mod computed;
pub mod instance;
pub mod registry;
pub mod snapshot;
pub mod standard;
pub mod state;
pub mod status;

pub use status::Status;
