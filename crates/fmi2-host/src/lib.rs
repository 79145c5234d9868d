//! Support for the benchmarks in `benches/`: links `logger.c`, the FMI 2.0
//! logger (`fmi2CallbackLogger`, variadic) that the benchmark hosts hand to
//! `fmi2Instantiate`. The benchmarks declare its two C functions with the
//! FMI types themselves (`benches/common/mod.rs`); this crate only has to be
//! linked, which `use flexjoint_bench_support as _;` does.
#![no_std]
