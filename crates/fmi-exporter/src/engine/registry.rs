//! The one link from this generic crate to the models of an FMU binary.
//!
//! The FMU crate names its models once with [`export_models!`](crate::export_models),
//! which defines the symbol [`models`] reads. `fmi2Instantiate` picks a model
//! from it by GUID; a packager writes one `.fmu` per entry.

use crate::model::ModelSpec;

// The symbol `export_models!` defines in the FMU crate (Rust ABI: a slice).
unsafe extern "Rust" {
    safe fn fmi_exporter_models() -> &'static [&'static ModelSpec];
}

/// Every model of this binary, in the order `export_models!` names them.
pub fn models() -> &'static [&'static ModelSpec] {
    fmi_exporter_models()
}

/// Names the models an FMU binary exports: exactly one invocation, in the
/// crate that is built as the `cdylib`.
///
/// ```ignore
/// fmi_exporter::export_models!(dahlquist::SPEC);
/// ```
#[macro_export]
macro_rules! export_models {
    ($($spec:expr),+ $(,)?) => {
        /// The models this binary exports (read by `fmi_exporter::engine::registry::models`).
        #[unsafe(no_mangle)]
        pub fn fmi_exporter_models() -> &'static [&'static $crate::ModelSpec] {
            static MODELS: &[&$crate::ModelSpec] = &[$(&$spec),+];
            MODELS
        }
    };
}
