//! The native co-simulation master of the studies (issue 24): the master of
//! `study.closed_loop.ClosedLoop` in Rust, over the built `.fmu` files loaded
//! through their C API as any FMI 2.0 host loads them. A run's ten thousand
//! steps cost what the FMUs cost plus a few indirect calls, instead of eight
//! ctypes calls per step.
//!
//! - [`fmu`]: one FMU unpacked, its modelDescription read, its binary
//!   checked for this platform and dlopened; instances driven through it;
//! - [`closed_loop`]: reference -> controller -> plant for many runs;
//! - the Python module `flexjoint_batch` (feature `python`, built by
//!   scripts/build-batch-master with maturin).

pub mod closed_loop;
pub mod fmu;
#[cfg(feature = "python")]
mod python;
