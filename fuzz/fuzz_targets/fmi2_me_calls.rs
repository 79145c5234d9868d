//! Call sequences through the FMI 2.0 Model Exchange C API, decoded from the fuzzer's
//! bytes into the random-call tests' calls (tests/random_calls.rs: function,
//! arguments including NULL, lengths, value references, NaN and huge
//! values) and checked by their reference model call by call: status,
//! state, values, FMU states held, and no leak after each sequence.
#![no_main]

#[path = "../../tests/random_calls.rs"]
#[allow(dead_code, unused_imports)]
mod random_calls;

libfuzzer_sys::fuzz_target!(|bytes: &[u8]| random_calls::fuzz_model_exchange(bytes));
