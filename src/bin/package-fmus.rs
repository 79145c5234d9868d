//! Packages every model of the library into `<out>/<Model>.fmu`, writes
//! `modelDescription/<Model>.xml` when asked to refresh the committed copies,
//! and copies the C header cbindgen generated to `<out>/include/`.
//!
//! Usage: package-fmus <path to libflexjoint_fmu.so> <output folder> [--update-model-descriptions]

use flexjoint_fmu::fmi2::{package, xml};
use std::path::{Path, PathBuf};
use std::process::ExitCode;

fn run() -> Result<(), String> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let [library, out, rest @ ..] = args.as_slice() else {
        return Err("usage: package-fmus <libflexjoint_fmu.so> <output folder> [--update-model-descriptions]".into());
    };
    let library_bytes = std::fs::read(library).map_err(|e| format!("cannot read {library}: {e}"))?;
    let out = PathBuf::from(out);
    std::fs::create_dir_all(out.join("include")).map_err(|e| e.to_string())?;
    for spec in flexjoint_fmu::registry() {
        spec.check_declaration()?;
        let destination = out.join(format!("{}.fmu", spec.name));
        package::write_fmu(spec, &library_bytes, &destination).map_err(|e| format!("{}: {e}", destination.display()))?;
        println!("wrote {}", destination.display());
        if rest.iter().any(|a| a == "--update-model-descriptions") {
            let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("modelDescription").join(format!("{}.xml", spec.name));
            std::fs::create_dir_all(path.parent().unwrap()).map_err(|e| e.to_string())?;
            std::fs::write(&path, xml::model_description(spec)).map_err(|e| e.to_string())?;
            println!("wrote {}", path.display());
        }
    }
    let header = Path::new(env!("OUT_DIR")).join("flexjoint_fmu.h");
    std::fs::copy(&header, out.join("include/flexjoint_fmu.h")).map_err(|e| format!("{}: {e}", header.display()))?;
    Ok(())
}

fn main() -> ExitCode {
    match run() {
        Ok(()) => ExitCode::SUCCESS,
        Err(message) => {
            eprintln!("package-fmus: {message}");
            ExitCode::FAILURE
        }
    }
}
