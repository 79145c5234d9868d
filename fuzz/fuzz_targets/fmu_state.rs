//! fmi2DeSerializeFMUstate / fmi3DeserializeFMUState of any bytes, for each
//! model of the binary's registry, then a restore, a get and a step: the
//! oracle and the input layout are in tests/fuzz_inputs.rs.
#![no_main]

#[path = "../../tests/fuzz_inputs.rs"]
#[allow(dead_code, unused_imports)]
mod fuzz_inputs;

libfuzzer_sys::fuzz_target!(|bytes: &[u8]| fuzz_inputs::fuzz_fmu_state(bytes));
