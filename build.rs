//! Writes the C header of the exported FMI API into OUT_DIR with cbindgen
//! (the packager copies it to `dist/include/flexjoint_fmu.h`), and passes
//! the copyright line of LICENSE to the crate as FLEXJOINT_COPYRIGHT, the
//! FMUs' `copyright` attribute (declared once, in LICENSE).

fn main() {
    let crate_dir = std::env::var("CARGO_MANIFEST_DIR").expect("cargo sets CARGO_MANIFEST_DIR");
    let out_dir = std::env::var("OUT_DIR").expect("cargo sets OUT_DIR");
    println!("cargo:rerun-if-changed=crates/fmi-exporter/src/fmi2");
    println!("cargo:rerun-if-changed=crates/fmi-exporter/src/fmi3");
    println!("cargo:rerun-if-changed=cbindgen.toml");
    println!("cargo:rerun-if-changed=LICENSE");
    let license = std::fs::read_to_string(format!("{crate_dir}/LICENSE")).expect("LICENSE is readable");
    let copyright = license
        .lines()
        .map(str::trim)
        .find(|line| line.starts_with("Copyright"))
        .expect("LICENSE has a Copyright line");
    println!("cargo:rustc-env=FLEXJOINT_COPYRIGHT={copyright}");
    // Rust's libc crate asks every macOS binary to load libiconv, which the
    // FMU library never calls: the linker drops the dylibs nothing binds to,
    // so the library loads libSystem only (fmu-tests/test_macos.py).
    if std::env::var("CARGO_CFG_TARGET_VENDOR").as_deref() == Ok("apple") {
        println!("cargo:rustc-cdylib-link-arg=-Wl,-dead_strip_dylibs");
    }
    let config = cbindgen::Config::from_file(format!("{crate_dir}/cbindgen.toml")).expect("cbindgen.toml is valid");
    cbindgen::Builder::new()
        // The exported functions are the exporter crate's; this crate only
        // names the models they serve.
        .with_crate(format!("{crate_dir}/crates/fmi-exporter"))
        .with_config(config)
        .generate()
        .expect("cbindgen can parse the crate")
        .write_to_file(format!("{out_dir}/flexjoint_fmu.h"));
}
