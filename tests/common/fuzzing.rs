//! The fuzz targets' side of the random-call tests (fuzz/): a fuzzer's
//! input decodes into a sequence of the very calls a test's proptest
//! strategy draws, so the fuzzer explores the tests' call language and is
//! checked by the tests' reference model.
//!
//! Each CHUNK bytes of the input seed the draw of one call, so the fuzzer's
//! mutations act call by call: changing a chunk changes one call, inserting
//! or erasing chunks inserts or erases calls, and coverage steers which.
//! (proptest's pass-through RNG, which reads the bytes as the choices
//! themselves, cannot be used: every `prop_oneof!` splits the bytes left in
//! half for a child RNG, so a sequence runs dry after a few calls.)

use proptest::strategy::{Strategy, ValueTree};
use proptest::test_runner::{Config, RngAlgorithm, TestRng, TestRunner};
use std::path::{Path, PathBuf};

/// Bytes of the input per call.
pub const CHUNK: usize = 4;

/// The sequence of values of `element` that `bytes` choose, one per
/// CHUNK bytes, at most `max` of them.
pub fn decode_sequence<S: Strategy>(element: &S, bytes: &[u8], max: usize) -> Vec<S::Value> {
    bytes.chunks(CHUNK).take(max).map(|chunk| draw(element, chunk)).collect()
}

/// The value of `strategy` that `chunk` seeds (XorShift, its 16-byte seed
/// the chunk spread over a fixed non-zero pattern).
fn draw<S: Strategy>(strategy: &S, chunk: &[u8]) -> S::Value {
    let mut seed: [u8; 16] = *b"flexjoint fuzzer";
    for (i, byte) in chunk.iter().enumerate() {
        for j in (i..16).step_by(CHUNK) {
            seed[j] ^= byte.rotate_left(j as u32);
        }
    }
    let rng = TestRng::from_seed(RngAlgorithm::XorShift, &seed);
    let mut runner = TestRunner::new_with_rng(Config::default(), rng);
    strategy.new_tree(&mut runner).expect("the strategies here reject nothing").current()
}

/// `count` inputs of `calls` calls each, from a fixed pseudo-random stream:
/// the seed corpus of a target (fuzz/corpus/<target>), sequences drawn by
/// the tests' own strategy (written there by [`write_seeds`]).
pub fn seed_corpus(target: &str, count: usize, calls: usize) -> Vec<Vec<u8>> {
    let mut x: u64 = 0x9e37_79b9_7f4a_7c15 ^ target.len() as u64;
    let mut next = || {
        // xorshift64: a fixed stream, the same on every machine.
        x ^= x << 13;
        x ^= x >> 7;
        x ^= x << 17;
        (x >> 56) as u8
    };
    let inputs: Vec<Vec<u8>> = (0..count).map(|_| (0..calls * CHUNK).map(|_| next()).collect()).collect();
    write_seeds(target, &inputs);
    inputs
}

/// With FLEXJOINT_WRITE_FUZZ_SEEDS=1 in the environment, writes `inputs` as
/// the seed corpus of `target` (fuzz/corpus/<target>/seed-NNN), replacing
/// the old seeds; without it, nothing.
pub fn write_seeds(target: &str, inputs: &[Vec<u8>]) {
    if std::env::var_os("FLEXJOINT_WRITE_FUZZ_SEEDS").is_some() {
        let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("fuzz/corpus").join(target);
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).unwrap();
        for (i, bytes) in inputs.iter().enumerate() {
            std::fs::write(dir.join(format!("seed-{i:03}")), bytes).unwrap();
        }
    }
}

/// Runs the inputs a fuzz target keeps through `run`: its findings
/// (fuzz/regressions/<target>, each fixed, so each a regression test) and
/// its seed corpus (fuzz/corpus/<target>), file by file in name order.
/// Returns how many it ran.
pub fn replay_kept_inputs(target: &str, run: impl Fn(&[u8])) -> usize {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("fuzz");
    let mut inputs = 0;
    for kind in ["regressions", "corpus"] {
        let Ok(dir) = std::fs::read_dir(root.join(kind).join(target)) else { continue };
        let mut paths: Vec<PathBuf> = dir.map(|entry| entry.unwrap().path()).collect();
        paths.sort();
        for path in paths {
            eprintln!("{target}: {}", path.display());
            run(&std::fs::read(&path).unwrap());
            inputs += 1;
        }
    }
    inputs
}
