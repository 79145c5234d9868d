//! Parameter and input values into each model's law and integrator, for
//! each model of the binary's registry: the oracle and the input layout are
//! in tests/fuzz_inputs.rs.
#![no_main]

#[path = "../../tests/fuzz_inputs.rs"]
#[allow(dead_code, unused_imports)]
mod fuzz_inputs;

libfuzzer_sys::fuzz_target!(|bytes: &[u8]| fuzz_inputs::fuzz_model_laws(bytes));
