fn main() {
    println!("cargo:rerun-if-changed=logger.c");
    cc::Build::new().file("logger.c").warnings(true).extra_warnings(true).compile("flexjoint_bench_logger");
}
