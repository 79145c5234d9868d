//! The Python module `flexjoint_batch`: `ClosedLoop`, the native master of
//! study/closed_loop.py's `ClosedLoop` (study/native_master.py wraps it with
//! the Python master's interface).

use std::path::PathBuf;

use pyo3::buffer::PyBuffer;
use pyo3::exceptions::{PyKeyError, PyRuntimeError, PyValueError};
use pyo3::prelude::*;
use std::ptr::NonNull;

use crate::closed_loop::{self, Scenario};
use crate::fmu::Error;

pyo3::create_exception!(flexjoint_batch, LoadError, PyRuntimeError, "An FMU that cannot be loaded here.");
pyo3::create_exception!(
    flexjoint_batch,
    CallError,
    PyRuntimeError,
    "An FMI call that failed (args: function, status, the FMU's message or None)."
);

fn to_python(error: Error) -> PyErr {
    match error {
        Error::Load(text) => LoadError::new_err(text),
        Error::UnknownVariable(name) => PyKeyError::new_err(name),
        Error::Call { function, status, message } => CallError::new_err((function, status, message)),
    }
}

/// What `ClosedLoop.run` returns to Python: (status, the index of the point
/// whose call failed or None, rows, the step loop's wall and CPU seconds).
type RunResult = (i32, Option<usize>, usize, f64, f64);

/// The log's memory, handed to the run while the GIL is released.
struct Log(NonNull<[f64]>);
// SAFETY: the buffer stays alive (the PyBuffer is held across the run) and
// only the run's thread writes it; the caller promises not to touch it
// during the run (documented on `run`).
unsafe impl Send for Log {}

/// ClosedLoop(reference_fmu, controller_fmu, plant_fmu, unpack_root, outputs)
///
/// Loads the three .fmu files (unpacked under unpack_root) and instantiates
/// them once. A run releases the GIL; one run at a time per loop (a second
/// thread's call meanwhile raises "Already borrowed").
#[pyclass(module = "flexjoint_batch")]
struct ClosedLoop {
    inner: closed_loop::ClosedLoop,
}

#[pymethods]
impl ClosedLoop {
    #[new]
    fn new(
        reference_fmu: PathBuf,
        controller_fmu: PathBuf,
        plant_fmu: PathBuf,
        unpack_root: PathBuf,
        outputs: Vec<String>,
    ) -> PyResult<Self> {
        let outputs: Vec<&str> = outputs.iter().map(String::as_str).collect();
        closed_loop::ClosedLoop::new(&reference_fmu, &controller_fmu, &plant_fmu, &unpack_root, &outputs)
            .map(|inner| ClosedLoop { inner })
            .map_err(to_python)
    }

    /// The log's width: time, q1..dq2, xd..d4xd, the outputs but tau, tau, tau_ext.
    #[getter]
    fn width(&self) -> usize {
        self.inner.width()
    }

    /// run(log, reference, controller, plant, steps, step, disturbance=None)
    /// -> (status, failed_at_index or None, rows, loop seconds, loop CPU seconds)
    ///
    /// log: a writable C-contiguous float64 buffer of at least steps + 1
    /// rows of `width` (a numpy array, reused across runs), which the run
    /// fills row by row and which nothing else may touch meanwhile (the GIL
    /// is released); reference, controller, plant: lists of (name, value)
    /// set before initialization; disturbance: tau_ext at every point as
    /// float64 bytes. The loop seconds are the step loop's time alone (the
    /// FMUs and the calls into them). Raises CallError if an FMI call outside
    /// the step loop fails, KeyError for an unknown name.
    #[pyo3(signature = (log, reference, controller, plant, steps, step, disturbance=None))]
    #[allow(clippy::too_many_arguments)]
    fn run(
        &mut self,
        py: Python<'_>,
        log: PyBuffer<f64>,
        reference: Vec<(String, f64)>,
        controller: Vec<(String, f64)>,
        plant: Vec<(String, f64)>,
        steps: usize,
        step: f64,
        disturbance: Option<&[u8]>,
    ) -> PyResult<RunResult> {
        let values: Option<Vec<f64>> = match disturbance {
            Some(bytes) if bytes.len() % 8 != 0 => {
                return Err(PyValueError::new_err("disturbance: float64 bytes expected"));
            }
            Some(bytes) => Some(bytes.chunks_exact(8).map(|b| f64::from_ne_bytes(b.try_into().unwrap())).collect()),
            None => None,
        };
        let scenario = Scenario {
            reference: &reference,
            controller: &controller,
            plant: &plant,
            steps,
            step,
            disturbance: values.as_deref(),
        };
        if log.readonly() {
            return Err(PyValueError::new_err("log: a writable buffer expected"));
        }
        let memory =
            Log(log.as_slice_ptr().ok_or_else(|| PyValueError::new_err("log: a C-contiguous buffer expected"))?);
        let inner = &mut self.inner;
        let run = py
            .detach(move || {
                let memory = memory;
                // SAFETY: a live, writable, C-contiguous buffer of f64 (checked
                // above, held by `log` until after this call), written by this
                // thread alone (see `Log`).
                inner.run(&scenario, unsafe { &mut *memory.0.as_ptr() })
            })
            .map_err(to_python)?;
        drop(log);
        Ok((run.status, run.failed_at, run.rows, run.loop_seconds, run.loop_cpu_seconds))
    }
}

#[pymodule]
fn flexjoint_batch(module: &Bound<'_, PyModule>) -> PyResult<()> {
    module.add_class::<ClosedLoop>()?;
    module.add("LoadError", module.py().get_type::<LoadError>())?;
    module.add("CallError", module.py().get_type::<CallError>())?;
    Ok(())
}
