//! Packages every model of the library into `<out>/<Model>.fmu`, the
//! closed loop of each controller and case into `<out>/ClosedLoop_*.ssp`
//! (SSP 1.0, with those FMUs inside), and copies the C header cbindgen
//! generated to `<out>/include/`. With
//! `--refresh-committed` it also rewrites the generated files that are
//! committed (`modelDescription/<Model>.xml`, `docs/VARIABLES.md`), which
//! tests compare with what the code generates.
//!
//! Usage: package-fmus <output folder> <platform>=<library>... [--refresh-committed]
//! e.g. `package-fmus dist linux64=target/release/libflexjoint_fmu.so`; each
//! library goes into `binaries/<platform>/` of every FMU.

use flexjoint_fmu::fmi2::package::Binary;
use flexjoint_fmu::fmi2::{docs, package, xml};
use flexjoint_fmu::{models, ssp};
use std::path::{Path, PathBuf};
use std::process::ExitCode;

const USAGE: &str = "usage: package-fmus <output folder> <platform>=<library>... [--refresh-committed]";

fn run() -> Result<(), String> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let [out, rest @ ..] = args.as_slice() else {
        return Err(USAGE.into());
    };
    let mut refresh = false;
    let mut libraries: Vec<(String, Vec<u8>)> = Vec::new();
    for arg in rest {
        if arg == "--refresh-committed" {
            refresh = true;
        } else if let Some((platform, library)) = arg.split_once('=') {
            let bytes = std::fs::read(library).map_err(|e| format!("cannot read {library}: {e}"))?;
            libraries.push((platform.to_string(), bytes));
        } else {
            return Err(format!("unexpected argument {arg:?}; {USAGE}"));
        }
    }
    if libraries.is_empty() {
        return Err(format!("no library given; {USAGE}"));
    }
    let binaries: Vec<Binary> = libraries.iter().map(|(platform, library)| Binary { platform, library }).collect();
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
        package::write_fmu(spec, &binaries, &destination).map_err(|e| format!("{}: {e}", destination.display()))?;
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
