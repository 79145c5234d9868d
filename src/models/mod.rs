//! One adapter per FMU: it declares the FMU's variables (the single source
//! of their names, value references, units, ranges and descriptions) and
//! binds them to the physics and control code; [`closed_loop`] declares
//! the systems of FMUs that the SSP files carry.

pub mod closed_loop;
mod common;
pub mod flexible_joint;
pub mod flexible_joint_drive;
pub mod reference;
pub mod sliding_mode_controller;
pub mod synergetic_controller;

pub mod units;

use fmi_exporter::Provenance;

/// Who generated the FMUs, which version, under which terms: the crate's
/// version, authors and license (Cargo.toml) and the copyright line of
/// LICENSE (passed by build.rs), declared once for every model.
pub static PROVENANCE: Provenance =
    fmi_exporter::provenance!(tool = "flexjoint-fmu", copyright = env!("FLEXJOINT_COPYRIGHT"));

/// The preamble of `docs/VARIABLES.md`.
pub const VARIABLES_DOCUMENT_PREAMBLE: &str = "# Variables of every FMU\n\nGenerated from the models' declarations (`src/models/`) by \
     `package-fmus --refresh-committed`; a test fails when it is out of date. Value references \
     are listed for reference only: look variables up by name.\n";

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_metadata_is_declared() {
        assert!(!PROVENANCE.author.is_empty() && !PROVENANCE.version.is_empty());
        assert_eq!(PROVENANCE.license, "MIT");
        assert!(
            PROVENANCE.copyright.starts_with("Copyright (c) ") && PROVENANCE.copyright.contains(PROVENANCE.author),
            "{}",
            PROVENANCE.copyright
        );
        assert_eq!(PROVENANCE.generation_tool, concat!("flexjoint-fmu ", env!("CARGO_PKG_VERSION")));
    }
}
