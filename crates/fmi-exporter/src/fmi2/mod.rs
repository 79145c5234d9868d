//! A general FMI 2.0 co-simulation exporter.
//!
//! Nothing in here knows about flexible joints. A model is described once by
//! a [`ModelSpec`] (its variables, log categories, default experiment and
//! documentation) and implements [`Model`] (its behaviour on the value
//! store). From that one declaration this layer derives:
//! - `modelDescription.xml` ([`xml`]), including the GUID, a hash of it;
//! - the exported C API with the FMI state machine ([`api`], [`state`]);
//! - the HTML documentation ([`docs`]) and the `.fmu` archive ([`package`]),
//!   with who generated it, under which terms and when ([`provenance`]).

pub mod api;
pub mod docs;
pub mod instance;
pub mod logging;
pub mod model;
pub mod package;
pub mod provenance;
pub mod snapshot;
pub mod state;
pub mod types;
pub mod units;
pub mod variables;
pub mod xml;

pub use model::{Model, ModelSpec, Values, VariableId};
pub use variables::{Causality, Dependencies, Initial, Type, Variability, Variable};

/// The value reference type of FMI 2.0.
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
            pub const VARIABLES: &'static [$crate::fmi2::Variable] = &[
                $( $crate::fmi2::Variable { value_reference: $Enum::$Var as u32, ..$spec } ),*
            ];

            /// The variable's name, as in modelDescription.xml.
            pub const fn name(self) -> &'static str {
                Self::VARIABLES[self as usize].name
            }
        }

        impl $crate::fmi2::VariableId for $Enum {
            #[inline]
            fn index(self) -> usize { self as usize }
        }
    };
}
