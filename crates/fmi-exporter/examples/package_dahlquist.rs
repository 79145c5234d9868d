//! Packages the example model of `dahlquist.rs` as `<out>/Dahlquist.fmu`
//! around the binary `cargo build --example dahlquist` built:
//! `cargo run --release -p fmi-exporter --features package --example package_dahlquist -- <libdahlquist.so> <out>`.
#[path = "dahlquist.rs"]
mod dahlquist;

use fmi_exporter::package::Binary;
use fmi_exporter::provenance::GenerationTime;
use std::path::PathBuf;

fn main() -> Result<(), String> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let [library, out] = args.as_slice() else {
        return Err("usage: package_dahlquist <libdahlquist.so> <output folder>".into());
    };
    dahlquist::SPEC.check_declaration()?;
    let library = std::fs::read(library).map_err(|e| format!("cannot read {library}: {e}"))?;
    std::fs::create_dir_all(out).map_err(|e| e.to_string())?;
    let destination = PathBuf::from(out).join("Dahlquist.fmu");
    // A fixed time: the example's archive is reproducible too.
    let generated = GenerationTime::from_unix_seconds(1_798_000_000);
    let binaries = [Binary { platform: "linux64", library: &library }];
    fmi_exporter::package::write_fmu(&dahlquist::SPEC, &binaries, &destination, &generated)
        .map_err(|e| e.to_string())?;
    println!("wrote {}", destination.display());
    Ok(())
}
