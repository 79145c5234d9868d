//! Shared by the two benchmark binaries (`step_cost`: timing through the
//! dlopened `.so`; `step_counts`: allocations and sines/cosines through the
//! crate's own exported functions):
//! - [`Fmi`] and [`Slave`] from the workspace's one FMI host (crates/fmi2-host):
//!   the FMI 2.0 functions as a table of C function pointers, filled either
//!   from a dlopened library or from the crate's exports, and an instance;
//! - [`ClosedLoop`], a minimal FMI master that makes exactly the calls of
//!   `study/closed_loop.py`, in the same order;
//! - [`DirectLoop`], the same computation called directly in Rust (the floor);
//! - statistics and a small JSON writer.
// Each benchmark binary uses a different part of this module.
#![allow(dead_code, unused_imports)]

use flexjoint_fmu::control::{
    OuterManifold, ReferenceSample, SlidingModeController, SlidingModeGains, SynergeticController, SynergeticGains,
    Trajectory,
};
use flexjoint_fmu::models::closed_loop::{self, Case};
use flexjoint_fmu::physics::{FlexibleJointParams, Rk4, State};
use fmi_exporter::ModelSpec;
use std::fmt::{self, Write as _};

// The workspace's one FMI host (crates/fmi2-host): the function table, the
// C logger (which prints to stderr and counts) and the instance wrapper.
pub use fmi2_host::{Fmi, guid, log_count, spec, start};

/// One FMU instance, driven as a host drives it.
pub type Slave = fmi2_host::Fmu;

// ---------------------------------------------------------------------------
// The scenarios

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Law {
    Synergetic,
    SlidingMode,
}

impl Law {
    pub const ALL: [Law; 2] = [Law::Synergetic, Law::SlidingMode];

    pub fn fmu(self) -> &'static str {
        match self {
            Law::Synergetic => "SynergeticController",
            Law::SlidingMode => "SlidingModeController",
        }
    }

    /// Short name for case names.
    pub fn key(self) -> &'static str {
        match self {
            Law::Synergetic => "synergetic",
            Law::SlidingMode => "sliding_mode",
        }
    }

    /// The outputs `study/closed_loop.py` reads every step (`tau` first).
    pub fn outputs(self) -> &'static [&'static str] {
        match self {
            Law::Synergetic => &["tau", "tau_cmd", "psi3", "psi2", "s1"],
            Law::SlidingMode => &["tau", "tau_cmd", "sigma"],
        }
    }
}

pub const STATE: [&str; 4] = ["q1", "dq1", "q2", "dq2"];
/// The plant's parameters of its initial state, in the order of STATE.
pub const INITIAL_STATE: [&str; 4] = ["q1_0", "dq1_0", "q2_0", "dq2_0"];
pub const REFERENCE: [&str; 5] = ["xd", "dxd", "d2xd", "d3xd", "d4xd"];
/// The paper's initial state, the regulation case's (`models::closed_loop::CASES`).
pub const X0: State = closed_loop::PAPER_INITIAL_STATE;
/// The communication step of the paper's cases.
pub const H: f64 = closed_loop::COMMUNICATION_STEP;

#[derive(Clone, Copy)]
pub struct Scenario {
    pub law: Law,
    /// The paper's case, declared once in `models::closed_loop`.
    pub case: &'static Case,
    pub x0: State,
    pub h: f64,
}

impl Scenario {
    fn of_case(law: Law, name: &str) -> Self {
        let case = Case::named(name);
        Scenario { law, case, x0: case.initial_state, h: H }
    }

    /// The paper's case 1 ("regulation"): from X0 to the origin, 10 s at 1 ms.
    pub fn regulation(law: Law) -> Self {
        Self::of_case(law, "regulation")
    }

    /// The paper's case 2 ("tracking"): q1 follows sin(0.5 t) from rest. The
    /// per-step benchmarks use it because its state and reference stay of
    /// order one, so sin and cos cost what they cost in general (regulation
    /// decays to 1e-15, where glibc's sin takes a shortcut).
    pub fn tracking(law: Law) -> Self {
        Self::of_case(law, "tracking")
    }

    pub fn trajectory(&self) -> Trajectory {
        self.case.trajectory()
    }
}

/// A plant instance at X0 with `max_step`, initialized, torques zero.
pub fn plant(fmi: &'static Fmi, max_step: f64) -> Slave {
    let plant = Slave::instantiate(fmi, spec("FlexibleJoint"), c"plant");
    plant.setup_experiment(0.0);
    for (name, value) in INITIAL_STATE.iter().zip(X0) {
        plant.set(name, value);
    }
    plant.set("max_step", max_step);
    plant.enter_initialization_mode();
    plant.exit_initialization_mode();
    plant
}

/// (h, max_step) of the accuracy-per-cost table: the plant's communication
/// step and its largest RK4 sub-step.
pub const ACCURACY_CONFIGS: [(f64, f64); 11] = [
    (1e-3, 1e-3),
    (1e-3, 5e-4),
    (1e-3, 2.5e-4),
    (1e-3, 1e-4),
    (1e-2, 1e-2),
    (1e-2, 5e-3),
    (1e-2, 2e-3),
    (1e-2, 1e-3),
    (1e-2, 5e-4),
    (1e-2, 2.5e-4),
    (1e-2, 1e-4),
];

/// A plausible point for the controllers' inputs: the paper's initial state
/// and the sine reference at t = 1 s.
pub fn controller_inputs() -> [f64; 9] {
    let r = Scenario::tracking(Law::Synergetic).trajectory().sample(1.0);
    [X0[0], X0[1], X0[2], X0[3], r.xd, r.dxd, r.d2xd, r.d3xd, r.d4xd]
}

// ---------------------------------------------------------------------------
// The closed loop through the FMI API

/// Reference -> controller -> plant, with the calls of
/// `study/closed_loop.py` in its order: at each communication point
/// `plant.getReal(q1..dq2)`, `reference.getReal(xd..d4xd)`,
/// `controller.setReal(9 inputs)`, `controller.getReal(its outputs)`,
/// `plant.setReal(tau)`, then `fmi2DoStep` of reference, controller, plant.
pub struct ClosedLoop {
    pub reference: Slave,
    pub controller: Slave,
    pub plant: Slave,
    state_vr: [u32; 4],
    reference_vr: [u32; 5],
    controller_in_vr: [u32; 9],
    controller_out_vr: [u32; 5],
    outputs: usize,
    tau_vr: [u32; 1],
    /// q1..dq2 then xd..d4xd, as read at the last exchange.
    pub inputs: [f64; 9],
    /// The controller's outputs as read at the last exchange (tau first).
    pub outputs_read: [f64; 5],
    pub n: u64,
    pub h: f64,
}

impl ClosedLoop {
    /// Instantiates and initializes the three FMUs for `scenario`, as
    /// `study/closed_loop.py` does.
    pub fn new(fmi: &'static Fmi, scenario: &Scenario) -> Self {
        let reference = Slave::instantiate(fmi, spec("Reference"), c"reference");
        let controller = Slave::instantiate(fmi, spec(scenario.law.fmu()), c"controller");
        let plant = Slave::instantiate(fmi, spec("FlexibleJoint"), c"plant");
        for s in [&reference, &controller, &plant] {
            s.setup_experiment(0.0);
        }
        for &(parameter, value) in scenario.case.reference {
            reference.set(parameter.name(), value);
        }
        for (name, value) in INITIAL_STATE.iter().zip(scenario.x0) {
            plant.set(name, value);
        }
        for s in [&reference, &controller, &plant] {
            s.enter_initialization_mode();
        }
        for s in [&reference, &controller, &plant] {
            s.exit_initialization_mode();
        }
        let names = scenario.law.outputs();
        let mut controller_out_vr = [0; 5];
        for (slot, name) in controller_out_vr.iter_mut().zip(names) {
            *slot = controller.vr(name);
        }
        let state_vr = STATE.map(|n| plant.vr(n));
        let reference_vr = REFERENCE.map(|n| reference.vr(n));
        let controller_in_vr = std::array::from_fn(|i| controller.vr(if i < 4 { STATE[i] } else { REFERENCE[i - 4] }));
        let tau_vr = [plant.vr("tau")];
        ClosedLoop {
            reference,
            controller,
            plant,
            state_vr,
            reference_vr,
            controller_in_vr,
            controller_out_vr,
            outputs: names.len(),
            tau_vr,
            inputs: [0.0; 9],
            outputs_read: [0.0; 5],
            n: 0,
            h: scenario.h,
        }
    }

    /// The exchange at a communication point: read the plant and the
    /// reference, hand both to the controller, read the controller.
    #[inline(always)]
    pub fn exchange(&mut self) {
        let (x, r) = self.inputs.split_at_mut(4);
        self.plant.get_real(&self.state_vr, x);
        self.reference.get_real(&self.reference_vr, r);
        self.controller.set_real(&self.controller_in_vr, &self.inputs);
        self.controller.get_real(&self.controller_out_vr[..self.outputs], &mut self.outputs_read[..self.outputs]);
    }

    /// One whole communication step: the exchange, the torque to the plant,
    /// and the three steps from t = n h.
    #[inline(always)]
    pub fn step(&mut self) {
        self.exchange();
        let t = self.n as f64 * self.h;
        self.plant.set_real(&self.tau_vr, &self.outputs_read[..1]);
        self.reference.do_step(t, self.h);
        self.controller.do_step(t, self.h);
        self.plant.do_step(t, self.h);
        self.n += 1;
    }

    /// A whole run of `steps` steps as `study/closed_loop.py` makes it:
    /// steps + 1 exchanges (the last one at the stop time) and `steps` steps.
    pub fn run(&mut self, steps: u64) {
        for _ in 0..steps {
            self.step();
        }
        self.exchange();
    }

    /// The FMI calls one `step()` makes, per FMU and function (`run(steps)`
    /// makes `steps` times these, plus one exchange), for checking against
    /// what fmpy makes in `study/host_cost.py`.
    pub fn calls_per_step() -> [(&'static str, &'static str); 8] {
        [
            ("plant", "getReal"),
            ("reference", "getReal"),
            ("controller", "setReal"),
            ("controller", "getReal"),
            ("plant", "setReal"),
            ("reference", "doStep"),
            ("controller", "doStep"),
            ("plant", "doStep"),
        ]
    }

    pub fn state(&self) -> State {
        [self.inputs[0], self.inputs[1], self.inputs[2], self.inputs[3]]
    }

    pub fn finish(mut self) {
        for s in [&self.reference, &self.controller, &self.plant] {
            s.terminate();
        }
        self.reference.free();
        self.controller.free();
        self.plant.free();
    }
}

// ---------------------------------------------------------------------------
// The same computation called directly in Rust: the floor

/// Either law, with the parameters the FMU declares as defaults.
#[derive(Clone, Copy, Debug)]
pub enum DirectLaw {
    Synergetic(SynergeticController),
    SlidingMode(SlidingModeController),
}

fn model_params(spec: &ModelSpec, k: &str) -> FlexibleJointParams {
    FlexibleJointParams {
        m: start(spec, "m"),
        l: start(spec, "l"),
        g: start(spec, "g"),
        link_inertia: start(spec, "I"),
        motor_inertia: start(spec, "J"),
        stiffness: start(spec, k),
    }
}

/// The plant's parameters as the FlexibleJoint FMU declares them.
pub fn plant_params() -> FlexibleJointParams {
    model_params(spec("FlexibleJoint"), "k")
}

/// The plant's integrator with the FMU's default `max_step`.
pub fn default_rk4() -> Rk4 {
    Rk4 { max_step: start(spec("FlexibleJoint"), "max_step") }
}

impl DirectLaw {
    pub fn from_declared_defaults(law: Law) -> Self {
        let s = spec(law.fmu());
        match law {
            Law::Synergetic => DirectLaw::Synergetic(SynergeticController {
                gains: SynergeticGains { k: start(s, "K"), t1: start(s, "T1"), t2: start(s, "T2"), t3: start(s, "T3") },
                manifold: if start(s, "exact_tracking") != 0.0 {
                    OuterManifold::ExactTracking
                } else {
                    OuterManifold::Paper
                },
                model: model_params(s, "k"),
                tau_max: start(s, "tau_max"),
            }),
            Law::SlidingMode => DirectLaw::SlidingMode(SlidingModeController {
                gains: SlidingModeGains {
                    alpha1: start(s, "alpha1"),
                    alpha2: start(s, "alpha2"),
                    alpha3: start(s, "alpha3"),
                    gamma: start(s, "Gamma"),
                    phi: start(s, "Phi"),
                },
                model: model_params(s, "k"),
                tau_max: start(s, "tau_max"),
            }),
        }
    }

    /// The applied torque (the law's `tau` output).
    #[inline(always)]
    pub fn tau(&self, x: &State, r: &ReferenceSample) -> f64 {
        match self {
            DirectLaw::Synergetic(c) => c.compute(x, r).tau,
            DirectLaw::SlidingMode(c) => c.compute(x, r).tau,
        }
    }
}

/// The closed loop without FMI: reference sample, law, RK4 step of the
/// plant, as the three FMUs compute them, with nothing in between.
pub struct DirectLoop {
    pub trajectory: Trajectory,
    pub law: DirectLaw,
    pub plant: FlexibleJointParams,
    pub rk4: Rk4,
    pub x: State,
    pub n: u64,
    pub h: f64,
}

impl DirectLoop {
    pub fn new(scenario: &Scenario) -> Self {
        DirectLoop {
            trajectory: scenario.trajectory(),
            law: DirectLaw::from_declared_defaults(scenario.law),
            plant: plant_params(),
            rk4: default_rk4(),
            x: scenario.x0,
            n: 0,
            h: scenario.h,
        }
    }

    #[inline(always)]
    pub fn step(&mut self) {
        let t = self.n as f64 * self.h;
        let r = self.trajectory.sample(t);
        let tau = self.law.tau(&self.x, &r);
        let plant = self.plant;
        self.rk4.step(&mut self.x, self.h, |s| plant.derivative(s, tau, 0.0)).expect("direct step failed");
        self.n += 1;
    }
}

// ---------------------------------------------------------------------------
// Statistics

/// The p-quantile (0..=1) of sorted samples, linearly interpolated.
pub fn quantile(sorted: &[f64], p: f64) -> f64 {
    assert!(!sorted.is_empty());
    let position = p * (sorted.len() - 1) as f64;
    let (lo, hi) = (position.floor() as usize, position.ceil() as usize);
    sorted[lo] + (sorted[hi] - sorted[lo]) * (position - lo as f64)
}

#[derive(Clone, Copy, Debug)]
pub struct Summary {
    pub n: usize,
    pub median: f64,
    pub p10: f64,
    pub p90: f64,
    pub min: f64,
    pub max: f64,
}

pub fn summarize(samples: &[f64]) -> Summary {
    let mut sorted = samples.to_vec();
    sorted.sort_by(f64::total_cmp);
    Summary {
        n: sorted.len(),
        median: quantile(&sorted, 0.5),
        p10: quantile(&sorted, 0.1),
        p90: quantile(&sorted, 0.9),
        min: sorted[0],
        max: sorted[sorted.len() - 1],
    }
}

impl Summary {
    pub fn json(&self) -> Json {
        Json::obj([
            ("n", Json::from(self.n as f64)),
            ("median", self.median.into()),
            ("p10", self.p10.into()),
            ("p90", self.p90.into()),
            ("min", self.min.into()),
            ("max", self.max.into()),
        ])
    }
}

// ---------------------------------------------------------------------------
// JSON, written by hand to keep the benchmarks' dependencies at two

pub enum Json {
    Null,
    Bool(bool),
    Num(f64),
    Str(String),
    Arr(Vec<Json>),
    Obj(Vec<(String, Json)>),
}

impl Json {
    pub fn obj<K: Into<String>>(entries: impl IntoIterator<Item = (K, Json)>) -> Json {
        Json::Obj(entries.into_iter().map(|(k, v)| (k.into(), v)).collect())
    }

    pub fn arr(items: impl IntoIterator<Item = Json>) -> Json {
        Json::Arr(items.into_iter().collect())
    }

    fn write(&self, out: &mut String, indent: usize) {
        let pad = |out: &mut String, n: usize| out.extend(std::iter::repeat_n(' ', n));
        match self {
            Json::Null => out.push_str("null"),
            Json::Bool(b) => out.push_str(if *b { "true" } else { "false" }),
            Json::Num(x) if x.is_finite() => {
                let _ = write!(out, "{x:?}");
            }
            Json::Num(_) => out.push_str("null"),
            Json::Str(s) => {
                out.push('"');
                for c in s.chars() {
                    match c {
                        '"' => out.push_str("\\\""),
                        '\\' => out.push_str("\\\\"),
                        '\n' => out.push_str("\\n"),
                        c if (c as u32) < 0x20 => {
                            let _ = write!(out, "\\u{:04x}", c as u32);
                        }
                        c => out.push(c),
                    }
                }
                out.push('"');
            }
            Json::Arr(items) if items.is_empty() => out.push_str("[]"),
            Json::Arr(items) => {
                out.push_str("[\n");
                for (i, item) in items.iter().enumerate() {
                    pad(out, indent + 2);
                    item.write(out, indent + 2);
                    out.push_str(if i + 1 < items.len() { ",\n" } else { "\n" });
                }
                pad(out, indent);
                out.push(']');
            }
            Json::Obj(entries) if entries.is_empty() => out.push_str("{}"),
            Json::Obj(entries) => {
                out.push_str("{\n");
                for (i, (key, value)) in entries.iter().enumerate() {
                    pad(out, indent + 2);
                    Json::Str(key.clone()).write(out, indent + 2);
                    out.push_str(": ");
                    value.write(out, indent + 2);
                    out.push_str(if i + 1 < entries.len() { ",\n" } else { "\n" });
                }
                pad(out, indent);
                out.push('}');
            }
        }
    }
}

impl fmt::Display for Json {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let mut out = String::new();
        self.write(&mut out, 0);
        f.write_str(&out)
    }
}

impl From<f64> for Json {
    fn from(x: f64) -> Json {
        Json::Num(x)
    }
}

impl From<u64> for Json {
    fn from(x: u64) -> Json {
        Json::Num(x as f64)
    }
}

impl From<bool> for Json {
    fn from(b: bool) -> Json {
        Json::Bool(b)
    }
}

impl From<&str> for Json {
    fn from(s: &str) -> Json {
        Json::Str(s.to_string())
    }
}

impl From<String> for Json {
    fn from(s: String) -> Json {
        Json::Str(s)
    }
}

// ---------------------------------------------------------------------------
// Command line shared by both binaries

/// `--json PATH`; `--quick` (fewer samples, to try the harness);
/// `--only TEXT --rounds N` (step_cost: only the per-step benchmarks whose
/// name contains TEXT, for N rounds, e.g. under `perf record`). Anything
/// else (cargo passes `--bench`) is ignored.
pub struct Args {
    pub json: Option<std::path::PathBuf>,
    pub quick: bool,
    pub only: Option<String>,
    pub rounds: Option<usize>,
}

pub fn args() -> Args {
    let mut parsed = Args { json: None, quick: false, only: None, rounds: None };
    let mut it = std::env::args().skip(1);
    while let Some(a) = it.next() {
        match a.as_str() {
            "--json" => parsed.json = it.next().map(Into::into),
            "--quick" => parsed.quick = true,
            "--only" => parsed.only = it.next(),
            "--rounds" => parsed.rounds = it.next().and_then(|n| n.parse().ok()),
            _ => {}
        }
    }
    parsed
}

pub fn write_json(args: &Args, value: &Json) {
    let text = format!("{value}\n");
    match &args.json {
        Some(path) => {
            if let Some(dir) = path.parent() {
                std::fs::create_dir_all(dir).expect("cannot create the JSON's directory");
            }
            std::fs::write(path, text).expect("cannot write the JSON");
            eprintln!("wrote {}", path.display());
        }
        None => print!("{text}"),
    }
}

pub fn loadavg() -> String {
    std::fs::read_to_string("/proc/loadavg").map(|s| s.trim().to_string()).unwrap_or_default()
}
