//! Export Rust models as FMI 2.0 and FMI 3.0 FMUs (co-simulation and Model Exchange).
//!
//! Nothing in here knows about any particular model. A model is described
//! once by a [`ModelSpec`] (its variables, units, default experiment,
//! provenance and documentation) and implements [`Model`] (its behaviour on
//! the value store). The FMU crate (a `cdylib`) names its models once with
//! [`export_models!`]; from that one declaration this crate derives:
//! - the engine both standards' exports run on, in neither standard's
//!   terms ([`engine`]): the boundary of every export, the instance, the
//!   state machine as data, FMU state snapshots in a versioned, checksummed
//!   format;
//! - FMI 2.0 ([`fmi2`]) and FMI 3.0 ([`fmi3`]), thin siblings over the
//!   engine: each its `modelDescription.xml`, GUID or instantiation token,
//!   C types, names and state table, and exported C functions;
//! - with the feature `package`, the HTML documentation ([`docs`]) and the
//!   `.fmu` archive ([`package`]).
//!
//! See `examples/dahlquist.rs` for a complete model in a few lines.

#[cfg(feature = "package")]
pub mod docs;
pub mod engine;
pub mod fmi2;
pub mod fmi3;
pub mod logging;
#[cfg(feature = "package")]
pub mod ls_ref;
pub mod model;
#[cfg(feature = "package")]
pub mod package;
pub mod provenance;
#[cfg(feature = "package")]
pub mod ssv;
pub mod testing;
pub mod units;
pub mod variables;
pub mod xml_writer;

pub use logging::ModelLogCategory;
pub use model::{Capabilities, DefaultExperiment, Interface, Model, ModelSpec, Values, VariableId};
pub use provenance::Provenance;
pub use units::{BaseUnit, DisplayUnit, Unit};
pub use variables::{Causality, Dependencies, Initial, Type, Variability, Variable};

/// Whether this build has the feature `unchecked-floor` (a benchmark's
/// instrument): a packager refuses to build with it.
pub const UNCHECKED_FLOOR: bool = cfg!(feature = "unchecked-floor");

/// A value reference (both standards' are a 32-bit unsigned integer).
pub type ValueReference = u32;

/// Declares the variables of one model once: an enum whose discriminants are
/// the value references, and `Enum::VARIABLES`, the table of their
/// declarations in value-reference order.
///
/// ```ignore
/// declare_variables! {
///     pub enum PlantVar {
///         Tau = Variable::real("tau", "Motor torque").input(0.0).unit("N.m"),
///     }
/// }
/// ```
#[macro_export]
macro_rules! declare_variables {
    ($vis:vis enum $Enum:ident { $( $Var:ident = $spec:expr ),* $(,)? }) => {
        #[repr(u32)]
        #[derive(Clone, Copy, Debug, PartialEq, Eq)]
        $vis enum $Enum { $( $Var ),* }

        impl $Enum {
            /// Every variable's declaration, indexed by value reference.
            pub const VARIABLES: &'static [$crate::Variable] = &[
                $( $crate::Variable { value_reference: $Enum::$Var as u32, ..$spec } ),*
            ];

            /// The variable's name, as in modelDescription.xml.
            pub const fn name(self) -> &'static str {
                Self::VARIABLES[self as usize].name
            }
        }

        impl $crate::VariableId for $Enum {
            #[inline]
            fn index(self) -> usize { self as usize }
        }
    };
}
