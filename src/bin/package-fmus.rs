//! Packages every model of the library into `<out>/<Model>.fmu`, the
//! closed loop of each controller and case into `<out>/ClosedLoop_*.ssp`
//! (SSP 1.0, with those FMUs inside), and copies the C header cbindgen
//! generated to `<out>/include/`. With
//! `--refresh-committed` it also rewrites the generated files that are
//! committed (`modelDescription/<Model>.xml`, `docs/VARIABLES.md`), which
//! tests compare with what the code generates.
//!
//! Usage: package-fmus <path to libflexjoint_fmu.so> <output folder> [--refresh-committed]

use flexjoint_fmu::fmi2::{docs, package, xml};
use flexjoint_fmu::{models, ssp};
use std::path::{Path, PathBuf};
use std::process::ExitCode;

fn run() -> Result<(), String> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let [library, out, rest @ ..] = args.as_slice() else {
        return Err("usage: package-fmus <libflexjoint_fmu.so> <output folder> [--refresh-committed]".into());
    };
    let library_bytes = std::fs::read(library).map_err(|e| format!("cannot read {library}: {e}"))?;
    let refresh = match rest {
        [] => false,
        [flag] if flag == "--refresh-committed" => true,
        _ => return Err(format!("unexpected arguments {rest:?}")),
    };
    let repository = Path::new(env!("CARGO_MANIFEST_DIR"));
    let write = |path: PathBuf, content: String| -> Result<(), String> {
        std::fs::create_dir_all(path.parent().unwrap()).map_err(|e| e.to_string())?;
        std::fs::write(&path, content).map_err(|e| format!("{}: {e}", path.display()))?;
        println!("wrote {}", path.display());
        Ok(())
    };
    let out = PathBuf::from(out);
    std::fs::create_dir_all(out.join("include")).map_err(|e| e.to_string())?;
    for spec in flexjoint_fmu::registry() {
        spec.check_declaration()?;
        let destination = out.join(format!("{}.fmu", spec.name));
        package::write_fmu(spec, &library_bytes, &destination)
            .map_err(|e| format!("{}: {e}", destination.display()))?;
        println!("wrote {}", destination.display());
        if refresh {
            write(repository.join(format!("modelDescription/{}.xml", spec.name)), xml::model_description(spec))?;
        }
    }
    for (name, system) in models::closed_loop::all() {
        let destination = out.join(name);
        ssp::write_ssp(&system, &out, &destination)?;
        println!("wrote {}", destination.display());
    }
    if refresh {
        write(repository.join("docs/VARIABLES.md"), docs::variables_document(flexjoint_fmu::registry()))?;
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
