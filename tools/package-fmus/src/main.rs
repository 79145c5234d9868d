//! Packages every model of the library into `<out>/<Model>.fmu` (with its
//! reference results, `reference_runs`), the
//! closed loop of each controller and case into `<out>/ClosedLoop_*.ssp`
//! (SSP 1.0, with those FMUs and its parameter sets inside), every parameter
//! set also into `<out>/parameters/<set>.<Model>.ssv`, and copies the C header cbindgen
//! generated to `<out>/include/`, with the standard's headers it includes. With
//! `--refresh-committed` it also rewrites the generated files that are
//! committed (`modelDescription/<Model>.xml`, `docs/VARIABLES.md`), which
//! tests compare with what the code generates.
//!
//! The FMUs' generation time (`generationDateAndTime` and the zip entries'
//! timestamps) is `SOURCE_DATE_EPOCH` if set (the reproducible-builds
//! convention), else the time of the checked-out commit, never the clock: two
//! packagings of one commit give the same bytes.
//!
//! Usage: `package-fmus <output folder> <platform>=<library>... [--refresh-committed] [--fmi2-only]`,
//! e.g. `package-fmus dist linux64=target/release/libflexjoint_fmu.so`; each
//! library goes into `binaries/<platform>/` of every FMU, and into the FMI 3.0
//! platform folder of what it is (`x86_64-linux`, `x86_64-windows`,
//! `aarch64-linux`) of every `<out>/fmi3/<Model>.fmu` (not with `--fmi2-only`).

// An FMU binary without its checks is a benchmark's instrument, never a
// product (the feature's comment in the root Cargo.toml).
const _: () = assert!(
    !fmi_exporter::UNCHECKED_FLOOR,
    "package-fmus does not build with the feature unchecked-floor: no .fmu may carry a binary without its checks"
);

use flexjoint_fmu::models;
use fmi_exporter::fmi2::xml;
use fmi_exporter::package::{Binary, Standard};
use fmi_exporter::provenance::GenerationTime;
use fmi_exporter::{docs, package};
use std::path::{Path, PathBuf};
use std::process::{Command, ExitCode};

mod closed_loop;
mod reference_runs;
mod ssp;

/// The FMI 2.0.1 and 3.0 standards' headers (2-clause BSD, Modelica
/// Association), copied unchanged into `crates/fmi-exporter/src/fmi2/headers/`
/// and `fmi3/headers/`; `flexjoint_fmu.h` includes the type headers of both.
const STANDARD_HEADERS: [(&str, &str); 6] = [
    ("fmi2", "fmi2TypesPlatform.h"),
    ("fmi2", "fmi2FunctionTypes.h"),
    ("fmi2", "fmi2Functions.h"),
    ("fmi3", "fmi3PlatformTypes.h"),
    ("fmi3", "fmi3FunctionTypes.h"),
    ("fmi3", "fmi3Functions.h"),
];

/// Unix seconds of `SOURCE_DATE_EPOCH`, else of the commit checked out in
/// `repository` (its committer time).
fn generation_time(repository: &Path) -> Result<GenerationTime, String> {
    if let Some(value) = std::env::var_os("SOURCE_DATE_EPOCH") {
        let value = value.to_string_lossy();
        let seconds = value
            .trim()
            .parse::<i64>()
            .map_err(|_| format!("SOURCE_DATE_EPOCH = {value:?} is not a number of seconds since 1970"))?;
        return Ok(GenerationTime::from_unix_seconds(seconds));
    }
    let output = Command::new("git")
        .args(["log", "-1", "--format=%ct", "HEAD"])
        .current_dir(repository)
        .output()
        .map_err(|e| format!("cannot run git for the commit time ({e}): set SOURCE_DATE_EPOCH"))?;
    let text = String::from_utf8_lossy(&output.stdout);
    match text.trim().parse::<i64>() {
        Ok(seconds) if output.status.success() => Ok(GenerationTime::from_unix_seconds(seconds)),
        _ => Err(format!(
            "no commit time from git in {} ({}): set SOURCE_DATE_EPOCH",
            repository.display(),
            String::from_utf8_lossy(&output.stderr).trim()
        )),
    }
}

const USAGE: &str = "usage: package-fmus <output folder> <platform>=<library>... [--refresh-committed] [--fmi2-only]";

fn run() -> Result<(), String> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let [out, rest @ ..] = args.as_slice() else {
        return Err(USAGE.into());
    };
    let mut refresh = false;
    let mut fmi3 = true;
    let mut libraries: Vec<(String, Vec<u8>)> = Vec::new();
    for arg in rest {
        if arg == "--refresh-committed" {
            refresh = true;
        } else if arg == "--fmi2-only" {
            fmi3 = false;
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
    // The FMI 3.0 FMUs hold the same libraries in FMI 3.0's platform folders,
    // each named by what the library is (a library given twice, as for FMI
    // 2.0 hosts on aarch64, goes in once).
    let mut fmi3_binaries: Vec<Binary> = Vec::new();
    for binary in &binaries {
        let kind = package::binary_kind(binary.library).unwrap_or("not a shared library");
        let platform = Standard::fmi3_platform(kind)
            .ok_or_else(|| format!("{}: {kind} has no FMI 3.0 platform folder here", binary.platform))?;
        if !fmi3_binaries.iter().any(|b| b.platform == platform) {
            fmi3_binaries.push(Binary { platform, library: binary.library });
        }
    }
    // This crate is tools/package-fmus of the repository.
    let repository = Path::new(env!("CARGO_MANIFEST_DIR")).ancestors().nth(2).expect("tools/package-fmus");
    let generated = generation_time(repository)?;
    println!("generation time {}", generated.iso8601());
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
        let experiment = reference_runs::experiment(spec)?;
        let references = fmi_exporter::ls_ref::files(spec, &experiment)?;
        package::write_fmu_with(spec, &binaries, &references, &destination, &generated)
            .map_err(|e| format!("{}: {e}", destination.display()))?;
        println!("wrote {}", destination.display());
        if fmi3 {
            let destination = out.join(format!("fmi3/{}.fmu", spec.name));
            std::fs::create_dir_all(out.join("fmi3")).map_err(|e| e.to_string())?;
            package::write_archive(Standard::Fmi3, spec, &fmi3_binaries, &references, &destination, &generated)
                .map_err(|e| format!("{}: {e}", destination.display()))?;
            println!("wrote {}", destination.display());
        }
        if refresh {
            write(repository.join(format!("modelDescription/{}.xml", spec.name)), xml::model_description(spec))?;
            write(
                repository.join(format!("modelDescription/fmi3/{}.xml", spec.name)),
                fmi_exporter::fmi3::xml::model_description(spec),
            )?;
        }
    }
    // Every parameter set also beside the SSPs, in dist/parameters/: the
    // same file whichever SSP has it (a plant's case is the same for both
    // controllers).
    let mut parameter_sets: Vec<(String, String)> = Vec::new();
    for (name, system) in closed_loop::all() {
        let destination = out.join(name);
        ssp::write_ssp(&system, &out, &destination)?;
        println!("wrote {}", destination.display());
        for (path, content) in ssp::parameter_set_files(&system)? {
            let file = path.trim_start_matches("resources/").to_string();
            match parameter_sets.iter().find(|(f, _)| *f == file) {
                Some((_, other)) if *other != content => return Err(format!("{file} differs between two SSPs")),
                Some(_) => {}
                None => parameter_sets.push((file, content)),
            }
        }
    }
    let folder = out.join("parameters");
    if folder.exists() {
        std::fs::remove_dir_all(&folder).map_err(|e| format!("{}: {e}", folder.display()))?;
    }
    for (file, content) in parameter_sets {
        write(folder.join(file), content)?;
    }
    if refresh {
        write(
            repository.join("docs/VARIABLES.md"),
            docs::variables_document(models::VARIABLES_DOCUMENT_PREAMBLE, flexjoint_fmu::registry()),
        )?;
    }
    let header = Path::new(flexjoint_fmu::C_HEADER_PATH);
    std::fs::copy(header, out.join("include/flexjoint_fmu.h")).map_err(|e| format!("{}: {e}", header.display()))?;
    // Our header includes the standard's type headers rather than redefining
    // the types; ship them beside it so that it compiles alone.
    for (standard, name) in STANDARD_HEADERS {
        let source = repository.join("crates/fmi-exporter/src").join(standard).join("headers").join(name);
        std::fs::copy(&source, out.join("include").join(name)).map_err(|e| format!("{}: {e}", source.display()))?;
    }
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
