//! Reference -> controller -> FlexibleJoint, for many runs: the master of
//! `study.closed_loop.ClosedLoop`, call for call. The FMUs are instantiated
//! once; every run after the first starts with fmi2Reset on each instance,
//! then sets the scenario's values and initializes as `study.closed_loop.initialize`;
//! at every communication point t_n = n h it reads the plant's state and the
//! reference, hands both to the controller, reads its outputs (tau last),
//! hands (tau, tau_ext) to the plant and steps the reference, the controller
//! and the plant; the first status other than fmi2OK of the loop ends the run
//! there, with no fmi2Terminate. The series are the Python master's bit for
//! bit (fmu-tests/test_native_master.py).

use std::path::Path;
use std::sync::Arc;
use std::time::Instant;

use crate::fmu::{Error, Fmu, Instance, OK, Status};

pub const STATE: [&str; 4] = ["q1", "dq1", "q2", "dq2"];
pub const REFERENCE: [&str; 5] = ["xd", "dxd", "d2xd", "d3xd", "d4xd"];

/// The scenario of one run, as `study.closed_loop.Scenario` gives it.
pub struct Scenario<'a> {
    /// The values set before initialization, per FMU, in the order given.
    pub reference: &'a [(String, f64)],
    pub controller: &'a [(String, f64)],
    pub plant: &'a [(String, f64)],
    pub steps: usize,
    pub step: f64,
    /// tau_ext at every communication point (steps + 1 values), or None:
    /// the plant's tau_ext is then set to 0.0 at every step, as ClosedLoop does.
    pub disturbance: Option<&'a [f64]>,
}

/// How a run ended; its log's first `rows` rows are the communication
/// points reached.
pub struct Run {
    pub status: Status,
    /// The index of the communication point whose call failed (the log's last row).
    pub failed_at: Option<usize>,
    pub rows: usize,
    /// The step loop's wall time alone: the FMUs' work and the calls into
    /// them, without reset, initialization or the log's hand-over (the
    /// floor that `scripts/robustness --bench` reports).
    pub loop_seconds: f64,
    /// The same as the CPU time the calling thread got (less inflated by
    /// other processes sharing the cores).
    pub loop_cpu_seconds: f64,
}

#[repr(C)]
struct Timespec {
    seconds: i64,
    nanoseconds: i64,
}

unsafe extern "C" {
    fn clock_gettime(clock: i32, time: *mut Timespec) -> i32;
}

/// The CPU time of the calling thread [s] (Linux's CLOCK_THREAD_CPUTIME_ID).
fn thread_cpu_seconds() -> f64 {
    const CLOCK_THREAD_CPUTIME_ID: i32 = 3;
    let mut time = Timespec { seconds: 0, nanoseconds: 0 };
    // SAFETY: clock_gettime writes one timespec (two longs on 64-bit Linux) through a valid pointer.
    unsafe { clock_gettime(CLOCK_THREAD_CPUTIME_ID, &mut time) };
    time.seconds as f64 + 1e-9 * time.nanoseconds as f64
}

pub struct ClosedLoop {
    reference: Instance,
    controller: Instance,
    plant: Instance,
    runs: usize,
    /// The controller's outputs other than tau, in the order asked.
    others: usize,
    state_vr: Vec<u32>,
    reference_vr: Vec<u32>,
    controller_inputs_vr: Vec<u32>,
    controller_outputs_vr: Vec<u32>,
    plant_inputs_vr: Vec<u32>,
}

// SAFETY: the instances' pointers are used only through `&mut self` (`run`)
// and in `drop`, so never by two threads at once; FMI 2.0 asks no more of a
// host (an instance may be called from any thread, one call at a time).
unsafe impl Send for ClosedLoop {}
// SAFETY: through `&ClosedLoop` nothing calls an instance (`width` reads a
// count), so sharing references lets no two threads call one.
unsafe impl Sync for ClosedLoop {}

impl ClosedLoop {
    /// Loads the three FMUs (each unpacked into its own folder under
    /// `unpack_root`) and instantiates them; `outputs` are the controller's
    /// outputs the log keeps, `tau` among them.
    pub fn new(
        reference: &Path,
        controller: &Path,
        plant: &Path,
        unpack_root: &Path,
        outputs: &[&str],
    ) -> Result<ClosedLoop, Error> {
        let load = |archive: &Path, name: &str| -> Result<Instance, Error> {
            let fmu = Arc::new(Fmu::load(archive, &unpack_root.join(name))?);
            Instance::new(fmu, name)
        };
        let reference = load(reference, "reference")?;
        let controller = load(controller, "controller")?;
        let plant = load(plant, "plant")?;
        if !outputs.contains(&"tau") {
            return Err(Error::UnknownVariable("tau (among the controller's outputs)".into()));
        }
        let others: Vec<&str> = outputs.iter().copied().filter(|name| *name != "tau").collect();
        let inputs: Vec<&str> = STATE.iter().chain(REFERENCE.iter()).copied().collect();
        let read: Vec<&str> = others.iter().copied().chain(["tau"]).collect();
        Ok(ClosedLoop {
            state_vr: plant.fmu.value_references(&STATE)?,
            reference_vr: reference.fmu.value_references(&REFERENCE)?,
            controller_inputs_vr: controller.fmu.value_references(&inputs)?,
            controller_outputs_vr: controller.fmu.value_references(&read)?,
            plant_inputs_vr: plant.fmu.value_references(&["tau", "tau_ext"])?,
            others: others.len(),
            reference,
            controller,
            plant,
            runs: 0,
        })
    }

    /// The log's columns: time, the state, the reference, the outputs but
    /// tau, tau, tau_ext (ClosedLoop's row: the plant's inputs are one pair).
    pub fn width(&self) -> usize {
        1 + STATE.len() + REFERENCE.len() + self.others + 2
    }

    fn instances(&self) -> [&Instance; 3] {
        [&self.reference, &self.controller, &self.plant]
    }

    /// Runs the scenario, writing its log into `log`, row-major, `width()`
    /// values a row (the caller's buffer, reused across runs: a run
    /// allocates nothing); `log` must hold `steps + 1` rows.
    pub fn run(&mut self, scenario: &Scenario, log: &mut [f64]) -> Result<Run, Error> {
        let (steps, h, width) = (scenario.steps, scenario.step, self.width());
        if log.len() < (steps + 1) * width {
            return Err(Error::Load(format!("the log holds {} values, not {} x {width}", log.len(), steps + 1)));
        }
        if let Some(d) = scenario.disturbance
            && d.len() != scenario.steps + 1
        {
            return Err(Error::Load(format!("tau_ext has {} values for {} points", d.len(), scenario.steps + 1)));
        }
        if self.runs > 0 {
            for instance in self.instances() {
                instance.reset()?;
            }
        }
        self.runs += 1;
        // study.closed_loop.initialize
        for instance in self.instances() {
            instance.setup_experiment(0.0)?;
        }
        self.reference.set(scenario.reference)?;
        self.controller.set(scenario.controller)?;
        self.plant.set(scenario.plant)?;
        for instance in self.instances() {
            instance.enter_initialization_mode()?;
        }
        for instance in self.instances() {
            instance.exit_initialization_mode()?;
        }

        let (state_at, reference_at) = (1, 1 + STATE.len());
        let tau_at = reference_at + REFERENCE.len() + self.others;
        let outputs_at = tau_at - self.others;
        for (n, row) in log.chunks_exact_mut(width).take(steps + 1).enumerate() {
            row[0] = n as f64 * h;
            row[width - 1] = scenario.disturbance.map_or(0.0, |d| d[n]);
        }
        let (r, c, p) = (self.reference.component, self.controller.component, self.plant.component);
        let (rf, cf, pf) = (&self.reference.fmu.functions, &self.controller.fmu.functions, &self.plant.fmu.functions);
        let mut status = OK;
        let mut last = steps;
        let (started, started_cpu) = (Instant::now(), thread_cpu_seconds());
        for n in 0..=steps {
            let row = log[n * width..(n + 1) * width].as_mut_ptr();
            // SAFETY: every array passed is as long as the count passed with
            // it: the row holds the state, the reference (contiguous, the
            // controller's nine inputs), the outputs with tau last, then
            // tau_ext; the instances are live.
            unsafe {
                status = (pf.get_real)(p, self.state_vr.as_ptr(), STATE.len(), row.add(state_at));
                if status == OK {
                    status = (rf.get_real)(r, self.reference_vr.as_ptr(), REFERENCE.len(), row.add(reference_at));
                }
                if status == OK {
                    status = (cf.set_real)(
                        c,
                        self.controller_inputs_vr.as_ptr(),
                        self.controller_inputs_vr.len(),
                        row.add(state_at),
                    );
                }
                if status == OK {
                    status = (cf.get_real)(
                        c,
                        self.controller_outputs_vr.as_ptr(),
                        self.controller_outputs_vr.len(),
                        row.add(outputs_at),
                    );
                }
                if status != OK || n == steps {
                    last = n;
                    break;
                }
                let t = n as f64 * h;
                status = (pf.set_real)(p, self.plant_inputs_vr.as_ptr(), 2, row.add(tau_at));
                if status == OK {
                    status = (rf.do_step)(r, t, h, 1);
                }
                if status == OK {
                    status = (cf.do_step)(c, t, h, 1);
                }
                if status == OK {
                    status = (pf.do_step)(p, t, h, 1);
                }
            }
            if status != OK {
                last = n;
                break;
            }
        }
        let (loop_seconds, loop_cpu_seconds) = (started.elapsed().as_secs_f64(), thread_cpu_seconds() - started_cpu);
        if status == OK {
            for instance in self.instances() {
                instance.terminate()?;
            }
        }
        Ok(Run { status, failed_at: (status != OK).then_some(last), rows: last + 1, loop_seconds, loop_cpu_seconds })
    }
}
