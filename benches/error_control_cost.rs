//! What the error-controlled plant costs per communication step, against the
//! RK4 plant: the FlexibleJoint FMU with a tolerance set in
//! fmi2SetupExperiment (DOP853, `physics::dop853`) and without one (RK4,
//! default max_step = 1 ms), through the C API of the dlopened `.so` as a host
//! pays it, for k = 50, 400, 5000 N.m/rad, tolerances 1e-4 ... 1e-10, h = 2.5 ms,
//! from x0 = [0.1, 0, -0.1, 0], under three torques: held at 1 N.m, changed
//! at every communication point, and held for 8 points at a time.
//!
//! Each measurement is a whole 5 s run (2000 steps, fmi2SetReal of tau and
//! fmi2DoStep each), restored from the FMU state saved after initialization,
//! so the initial step estimate and the first steps are included; the figure
//! is the median over the rounds of the run's time divided by its steps. The
//! same run is repeated directly in Rust with a counting right-hand side for
//! the evaluations and internal steps per communication step. Writes JSON
//! (`--json PATH`; `benches/report.py` turns it into its own section of
//! BENCHMARKS.md). Nothing here asserts a time.

mod common;

use common::*;
use flexjoint_fmu::physics::dop853::Memory;
use flexjoint_fmu::physics::{Dop853, FlexibleJointParams, Rk4};
use fmi_exporter::fmi2::types::{fmi2FMUstate, fmi2False, fmi2OK, fmi2True};
use std::cell::Cell;
use std::hint::black_box;
use std::time::Instant;

const STIFFNESSES: [f64; 3] = [50.0, 400.0, 5000.0];
const TOLERANCES: [f64; 7] = [1e-4, 1e-5, 1e-6, 1e-7, 1e-8, 1e-9, 1e-10];
const STEP: f64 = 2.5e-3;
const STEPS: usize = 2000;
const START: [f64; 4] = [0.1, 0.0, -0.1, 0.0];

#[derive(Clone, Copy)]
enum Torque {
    Held,
    Changing,
    HeldFor8,
}

impl Torque {
    const ALL: [Torque; 3] = [Torque::Held, Torque::Changing, Torque::HeldFor8];

    fn key(self) -> &'static str {
        match self {
            Torque::Held => "held",
            Torque::Changing => "changing",
            Torque::HeldFor8 => "held_8",
        }
    }

    /// The torque the host sets at communication point n.
    fn at(self, n: usize) -> f64 {
        let smooth = |t: f64| (2.0 * t).sin() + 0.5 * (7.0 * t).cos();
        match self {
            Torque::Held => 1.0,
            Torque::Changing => smooth(n as f64 * STEP),
            Torque::HeldFor8 => smooth((n / 8 * 8) as f64 * STEP),
        }
    }
}

fn leak<T>(value: T) -> &'static T {
    Box::leak(Box::new(value))
}

/// A plant at START with stiffness k and, if given, a tolerance; its FMU
/// state right after initialization.
fn plant(fmi: &'static Fmi, k: f64, tolerance: Option<f64>) -> (Slave, fmi2FMUstate) {
    let slave = Slave::instantiate(fmi, spec("FlexibleJoint"), c"plant");
    let (defined, value) = match tolerance {
        Some(t) => (fmi2True, t),
        None => (fmi2False, 0.0),
    };
    // SAFETY: `c` is a live instance; scalar arguments only.
    let status = unsafe { (fmi.setup_experiment)(slave.c, defined, value, 0.0, fmi2False, 0.0) };
    assert_eq!(status, fmi2OK);
    for (name, value) in INITIAL_STATE.iter().zip(START) {
        slave.set(name, value);
    }
    slave.set("k", k);
    slave.enter_initialization_mode();
    slave.exit_initialization_mode();
    let mut state: fmi2FMUstate = std::ptr::null_mut();
    // SAFETY: `c` is live; `state` receives a new FMU state.
    assert_eq!(unsafe { (fmi.get_fmu_state)(slave.c, &mut state) }, fmi2OK);
    (slave, state)
}

/// The median ns per communication step of whole runs.
fn time_runs(fmi: &'static Fmi, slave: &Slave, initial: fmi2FMUstate, torque: Torque, rounds: usize) -> f64 {
    let tau_vr = [slave.vr("tau")];
    let torques: Vec<f64> = (0..STEPS).map(|n| torque.at(n)).collect();
    let mut per_step: Vec<f64> = (0..rounds + 2)
        .map(|_| {
            // SAFETY: `initial` is one of this instance's FMU states.
            assert_eq!(unsafe { (fmi.set_fmu_state)(slave.c, initial) }, fmi2OK);
            let started = Instant::now();
            let mut t = 0.0;
            for &tau in &torques {
                slave.set_real(&tau_vr, &[tau]);
                slave.do_step(t, STEP);
                t += STEP;
            }
            started.elapsed().as_secs_f64() * 1e9 / STEPS as f64
        })
        .skip(2) // warm-up
        .collect();
    per_step.sort_by(f64::total_cmp);
    quantile(&per_step, 0.5)
}

/// Evaluations of the right-hand side and internal steps per communication
/// step of the same run, directly in Rust.
fn count_work(k: f64, tolerance: Option<f64>, torque: Torque) -> (f64, f64) {
    let p = FlexibleJointParams { stiffness: k, ..FlexibleJointParams::PAPER };
    let evaluations = Cell::new(0u64);
    let mut x = START;
    let mut internal_steps = 0u64;
    let mut memory = Memory::default();
    let mut last_tau = None;
    for n in 0..STEPS {
        let tau = torque.at(n);
        let rhs = |s: &[f64; 4]| {
            evaluations.set(evaluations.get() + 1);
            p.derivative(s, tau, 0.0)
        };
        match tolerance {
            None => {
                let rk4 = Rk4 { max_step: Rk4::MAX_STEP.default };
                rk4.step(&mut x, STEP, rhs).unwrap();
                internal_steps += rk4.substeps(STEP);
            }
            Some(tolerance) => {
                let work = Dop853::for_run_tolerance(tolerance)
                    .step(&mut memory, &mut x, n as f64 * STEP, STEP, last_tau == Some(tau), rhs)
                    .unwrap();
                internal_steps += work.accepted + work.rejected;
            }
        }
        last_tau = Some(tau);
    }
    black_box(x);
    (evaluations.get() as f64 / STEPS as f64, internal_steps as f64 / STEPS as f64)
}

fn main() {
    let args = args();
    let library_path = std::env::var("FLEXJOINT_FMU_SO")
        .unwrap_or_else(|_| concat!(env!("CARGO_MANIFEST_DIR"), "/target/release/libflexjoint_fmu.so").to_string());
    // SAFETY: the FMU binary of this crate; it stays loaded (leaked).
    let library = leak(
        unsafe { libloading::Library::new(&library_path) }
            .unwrap_or_else(|e| panic!("cannot load {library_path}: {e} (run scripts/build-fmus first)")),
    );
    // SAFETY: `library` is the FMU binary this crate built and stays loaded (leaked) for the whole run.
    let fmi: &'static Fmi = leak(unsafe { Fmi::loaded(library) }.expect("an FMI function is missing"));
    let rounds = if args.quick { 3 } else { 31 };
    let loadavg_start = loadavg();
    let started = Instant::now();
    let mut rows = Vec::new();
    for k in STIFFNESSES {
        for torque in Torque::ALL {
            let settings = std::iter::once(None).chain(TOLERANCES.map(Some));
            for tolerance in settings {
                let (slave, initial) = plant(fmi, k, tolerance);
                let ns = time_runs(fmi, &slave, initial, torque, rounds);
                let (evaluations, internal_steps) = count_work(k, tolerance, torque);
                eprintln!(
                    "k = {k}, torque {}, {}: {ns:.0} ns per step, {evaluations:.2} evaluations, {internal_steps:.3} internal steps",
                    torque.key(),
                    tolerance.map_or("RK4 (no tolerance)".to_string(), |t| format!("tolerance {t:e}")),
                );
                rows.push(Json::obj([
                    ("k", Json::from(k)),
                    ("torque", Json::from(torque.key())),
                    ("tolerance", tolerance.map_or(Json::Null, Json::from)),
                    ("ns_per_step", Json::from(ns)),
                    ("evaluations_per_step", Json::from(evaluations)),
                    ("internal_steps_per_step", Json::from(internal_steps)),
                ]));
                drop(slave); // frees the FMU state with the instance
            }
        }
    }
    let result = Json::obj([
        ("step", Json::from(STEP)),
        ("steps_per_run", Json::from(STEPS as f64)),
        ("rounds", Json::from(rounds as f64)),
        ("quick", Json::from(args.quick)),
        ("loadavg_start", Json::from(loadavg_start)),
        ("loadavg_end", Json::from(loadavg())),
        ("seconds", Json::from(started.elapsed().as_secs_f64())),
        ("rows", Json::arr(rows)),
    ]);
    write_json(&args, &result);
}
