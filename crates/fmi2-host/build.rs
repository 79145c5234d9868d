//! Compiles the C logger (src/logger.c): FMI's logger type is variadic,
//! which stable Rust cannot define.
fn main() {
    println!("cargo:rerun-if-changed=src/logger.c");
    cc::Build::new().file("src/logger.c").warnings(true).extra_warnings(true).compile("fmi2_host_logger");
}
