//! The cost of a communication step through the FMI 2.0 C API, measured as
//! a host pays it: the built `libflexjoint_fmu.so` is dlopened, its
//! functions are resolved by name, and every call below goes through those
//! C function pointers. The same computation called directly in Rust
//! (`flexjoint_fmu::physics`, `flexjoint_fmu::control`) is the floor, and
//! one evaluation of the dynamics, one `sin` and one `sin_cos` are the units
//! of the arithmetic limit.
//!
//! Method (see BENCHMARKS.md): every benchmark is a closure that runs a
//! batch of n operations; n is calibrated so that a batch takes about
//! 200 µs. Then the benchmarks are run in rounds, each round one batch of
//! every benchmark (starting at a rotating position), so that the samples of
//! a ratio are taken within milliseconds of each other and machine noise
//! cancels in the ratio; ratios are computed per round, then summarized.
//!
//! `--json PATH` writes the figures for `benches/report.py`; `--quick`
//! takes fewer samples (to try the harness). The library is
//! `target/release/libflexjoint_fmu.so`, or `$FLEXJOINT_FMU_SO`.

mod common;

use common::*;
use flexjoint_fmu::physics::{Rk4, State};
use std::hint::black_box;
use std::time::Instant;

/// A batch lasts about this long.
const BATCH_TARGET_NS: f64 = 200_000.0;

struct Case {
    name: String,
    what: String,
    batch: u64,
    run: Box<dyn FnMut(u64)>,
    samples: Vec<f64>,
}

struct Bench {
    cases: Vec<Case>,
    only: Option<String>,
}

impl Bench {
    fn add(&mut self, name: impl Into<String>, what: impl Into<String>, run: impl FnMut(u64) + 'static) {
        let name = name.into();
        if self.only.as_ref().is_some_and(|only| !name.contains(only.as_str())) {
            return;
        }
        self.cases.push(Case { name, what: what.into(), batch: 0, run: Box::new(run), samples: Vec::new() });
    }

    fn index(&self, name: &str) -> usize {
        self.cases.iter().position(|c| c.name == name).unwrap_or_else(|| panic!("no case {name}"))
    }

    fn samples(&self, name: &str) -> &[f64] {
        &self.cases[self.index(name)].samples
    }

    fn calibrate(&mut self) {
        for case in &mut self.cases {
            let mut batch = 1u64;
            loop {
                let elapsed = time_batch(&mut case.run, batch);
                if elapsed >= BATCH_TARGET_NS / 4.0 || batch >= 1 << 32 {
                    case.batch = ((batch as f64) * BATCH_TARGET_NS / elapsed).ceil().max(1.0) as u64;
                    break;
                }
                batch *= 2;
            }
        }
    }

    /// `rounds` rounds (after `warmup` unrecorded ones) of one batch each.
    fn measure(&mut self, warmup: usize, rounds: usize) {
        let n = self.cases.len();
        for round in 0..warmup + rounds {
            for k in 0..n {
                let case = &mut self.cases[(k + round) % n];
                let elapsed = time_batch(&mut case.run, case.batch);
                if round >= warmup {
                    case.samples.push(elapsed / case.batch as f64);
                }
            }
        }
    }

    /// Per round: sum(coefficient x numerator case) / sum(coefficient x
    /// denominator case).
    fn ratio(&self, numerator: &[(f64, &str)], denominator: &[(f64, &str)]) -> Vec<f64> {
        let combine =
            |terms: &[(f64, &str)], i: usize| terms.iter().map(|&(k, name)| k * self.samples(name)[i]).sum::<f64>();
        let rounds = self.samples(numerator[0].1).len();
        (0..rounds).map(|i| combine(numerator, i) / combine(denominator, i)).collect()
    }
}

/// A ratio: name, what it means, numerator terms, denominator terms.
type RatioSpec<'a> = (String, String, Vec<(f64, &'a str)>, Vec<(f64, &'a str)>);

fn time_batch(run: &mut Box<dyn FnMut(u64)>, batch: u64) -> f64 {
    let start = Instant::now();
    run(batch);
    start.elapsed().as_nanos() as f64
}

fn leak<T>(value: T) -> &'static T {
    Box::leak(Box::new(value))
}

fn terms_json(terms: &[(f64, &str)]) -> Json {
    Json::arr(terms.iter().map(|&(k, name)| Json::arr([Json::from(k), Json::from(name)])))
}

fn plant_name(h: f64, max_step: f64) -> String {
    format!("capi.plant.step h={h} max_step={max_step}")
}

fn main() {
    let args = args();
    let started = Instant::now();
    let loadavg_start = loadavg();
    let library_path = std::env::var("FLEXJOINT_FMU_SO")
        .unwrap_or_else(|_| concat!(env!("CARGO_MANIFEST_DIR"), "/target/release/libflexjoint_fmu.so").to_string());
    // SAFETY: the FMU binary of this crate; it stays loaded (leaked).
    let library = leak(
        unsafe { libloading::Library::new(&library_path) }
            .unwrap_or_else(|e| panic!("cannot load {library_path}: {e} (run scripts/build-fmus first)")),
    );
    // SAFETY: `library` is the FMU binary this crate built and stays loaded (leaked) for the whole run.
    let fmi: &'static Fmi = leak(unsafe { Fmi::loaded(library) }.expect("an FMI function is missing"));
    let (rounds, warmup, runs) = if args.quick { (100, 5, 5) } else { (4000, 50, 60) };
    let rounds = args.rounds.unwrap_or(rounds);
    eprintln!("step_cost: {library_path}, {rounds} rounds");

    let mut bench = Bench { cases: Vec::new(), only: args.only.clone() };
    let default_max_step = start(spec("FlexibleJoint"), "max_step");
    let plant_params = plant_params();

    // -- The plant's fmi2DoStep, for every solver setting of the table.
    for (h, max_step) in ACCURACY_CONFIGS {
        let slave = plant(fmi, max_step);
        let mut t = 0.0;
        bench.add(
            plant_name(h, max_step),
            format!("FlexibleJoint fmi2DoStep, h = {} ms, max_step = {} ms (free motion)", h * 1e3, max_step * 1e3),
            move |n| {
                for _ in 0..n {
                    slave.do_step(t, h);
                    t += h;
                }
            },
        );
    }
    {
        let mut x = X0;
        let rk4 = Rk4 { max_step: default_max_step };
        bench.add("direct.plant.step", "Rk4::step of the plant's equations, h = 1 ms, default max_step", move |n| {
            for _ in 0..n {
                rk4.step(&mut x, H, |s| plant_params.derivative(s, 0.0, 0.0)).unwrap();
            }
            black_box(&x);
        });
    }

    // -- The controllers: set the 9 inputs, get tau.
    let inputs = controller_inputs();
    for law in Law::ALL {
        let controller = Slave::instantiate(fmi, spec(law.fmu()), c"controller");
        controller.setup_experiment(0.0);
        controller.enter_initialization_mode();
        controller.exit_initialization_mode();
        let inputs_vr: [u32; 9] =
            std::array::from_fn(|i| controller.vr(if i < 4 { STATE[i] } else { REFERENCE[i - 4] }));
        let tau_vr = [controller.vr("tau")];
        let mut tau = [0.0];
        bench.add(
            format!("capi.{}.set9_get_tau", law.key()),
            format!("{} fmi2SetReal of its 9 inputs + fmi2GetReal of tau", law.fmu()),
            move |n| {
                for _ in 0..n {
                    controller.set_real(&inputs_vr, &inputs);
                    controller.get_real(&tau_vr, &mut tau);
                }
                black_box(&tau);
            },
        );
        let direct = DirectLaw::from_declared_defaults(law);
        let x: State = [inputs[0], inputs[1], inputs[2], inputs[3]];
        let r = flexjoint_fmu::control::ReferenceSample {
            xd: inputs[4],
            dxd: inputs[5],
            d2xd: inputs[6],
            d3xd: inputs[7],
            d4xd: inputs[8],
        };
        bench.add(format!("direct.{}.law", law.key()), format!("{} law called directly", law.fmu()), move |n| {
            for _ in 0..n {
                black_box(black_box(&direct).tau(black_box(&x), black_box(&r)));
            }
        });
    }

    // -- The reference: step, then get its 5 outputs.
    {
        let reference = Slave::instantiate(fmi, spec("Reference"), c"reference");
        reference.setup_experiment(0.0);
        reference.set("shape", 1.0);
        reference.set("amplitude", 1.0);
        reference.set("omega", 0.5);
        reference.enter_initialization_mode();
        reference.exit_initialization_mode();
        let outputs_vr = REFERENCE.map(|n| reference.vr(n));
        let mut out = [0.0; 5];
        let mut t = 0.0;
        bench.add("capi.reference.step_get5", "Reference (sine) fmi2DoStep + fmi2GetReal of its 5 outputs", move |n| {
            for _ in 0..n {
                reference.do_step(t, H);
                t += H;
                reference.get_real(&outputs_vr, &mut out);
            }
            black_box(&out);
        });
        let trajectory = Scenario::tracking(Law::Synergetic).trajectory();
        let mut step = 0u64;
        bench.add("direct.reference.sample", "Trajectory::sample (sine) called directly", move |n| {
            for _ in 0..n {
                step += 1;
                black_box(trajectory.sample(step as f64 * H));
            }
        });
    }

    // -- The whole closed-loop step, through the C API and directly.
    for law in Law::ALL {
        let scenario = Scenario::tracking(law);
        let mut lp = ClosedLoop::new(fmi, &scenario);
        bench.add(
            format!("capi.loop.{}", law.key()),
            format!(
                "closed-loop communication step with the {} (tracking case): 3 fmi2GetReal, 2 fmi2SetReal, 3 fmi2DoStep",
                law.fmu()
            ),
            move |n| {
                for _ in 0..n {
                    lp.step();
                }
            },
        );
        let mut direct = DirectLoop::new(&scenario);
        bench.add(
            format!("direct.loop.{}", law.key()),
            format!("the same step called directly in Rust: reference sample, {} law, plant RK4 step", law.fmu()),
            move |n| {
                for _ in 0..n {
                    direct.step();
                }
                black_box(&direct.x);
            },
        );
    }

    // -- Single calls, to attribute the C API's overhead.
    {
        let slave = plant(fmi, default_max_step);
        let state_vr = STATE.map(|n| slave.vr(n));
        let tau_vr = [slave.vr("tau")];
        let mut x = [0.0; 4];
        bench.add("capi.call.plant_get4", "FlexibleJoint fmi2GetReal of q1..dq2 (nothing to compute)", move |n| {
            for _ in 0..n {
                slave.get_real(&state_vr, &mut x);
            }
            black_box(&x);
        });
        let slave = plant(fmi, default_max_step);
        let q1_vr = [slave.vr("q1")];
        let mut q1 = [0.0];
        bench.add("capi.call.plant_get1", "FlexibleJoint fmi2GetReal of q1 (nothing to compute)", move |n| {
            for _ in 0..n {
                slave.get_real(&q1_vr, &mut q1);
            }
            black_box(&q1);
        });
        let slave = plant(fmi, default_max_step);
        bench.add("capi.call.plant_set_tau", "FlexibleJoint fmi2SetReal of tau", move |n| {
            for _ in 0..n {
                slave.set_real(&tau_vr, &[1.0]);
            }
        });
        let controller = Slave::instantiate(fmi, spec("SynergeticController"), c"controller");
        controller.setup_experiment(0.0);
        controller.enter_initialization_mode();
        controller.exit_initialization_mode();
        let inputs_vr: [u32; 9] =
            std::array::from_fn(|i| controller.vr(if i < 4 { STATE[i] } else { REFERENCE[i - 4] }));
        bench.add(
            "capi.call.controller_set9",
            "SynergeticController fmi2SetReal of its 9 inputs (checked, stored)",
            move |n| {
                for _ in 0..n {
                    controller.set_real(&inputs_vr, &inputs);
                }
            },
        );
    }

    // -- The units of the arithmetic limit, each as a dependent chain (as
    //    in RK4, where every stage needs the previous one).
    {
        // Each evaluation at X0 + 1e-3 x (the previous result): a chain whose
        // arguments stay of order one (an Euler chain would grow them until
        // sin takes its slow path for large arguments).
        let mut x = X0;
        bench.add(
            "arith.derivative",
            "one evaluation of the plant's dynamics (FlexibleJointParams::derivative)",
            move |n| {
                for _ in 0..n {
                    let d = plant_params.derivative(black_box(&x), 0.0, 0.0);
                    x = std::array::from_fn(|i| X0[i] + 1e-3 * d[i]);
                }
                black_box(&x);
            },
        );
        let mut s = 0.5f64;
        bench.add("arith.sin", "one f64::sin (glibc), argument of order one", move |n| {
            for _ in 0..n {
                s = (black_box(s) + 0.3).sin();
            }
            black_box(s);
        });
        let mut a = 0.5f64;
        bench.add("arith.sin_cos", "one f64::sin_cos (glibc sincos), argument of order one", move |n| {
            for _ in 0..n {
                let (s, c) = black_box(a).sin_cos();
                a = 0.5 * (s + c);
            }
            black_box(a);
        });
    }

    bench.calibrate();
    bench.measure(warmup, rounds);
    let interleaved_s = started.elapsed().as_secs_f64();
    if args.only.is_some() {
        for c in &bench.cases {
            let summary = summarize(&c.samples);
            eprintln!("{:<44} {:>10.1} ns  (p10 {:.1}, p90 {:.1})", c.name, summary.median, summary.p10, summary.p90);
        }
        return;
    }

    // -- Ratios, per round.
    let substeps = Rk4 { max_step: default_max_step }.substeps(H) as f64;
    let evaluations = 4.0 * substeps;
    // Tracking case, per step: the plant's RK4 stages, one sin_cos in the
    // law (TrackingErrors::new) and one in the sine reference.
    let arithmetic_limit: Vec<(f64, &str)> = vec![(evaluations, "arith.derivative"), (2.0, "arith.sin_cos")];
    let main_plant = plant_name(H, default_max_step);
    let mut ratio_specs: Vec<RatioSpec> = Vec::new();
    let loop_names: Vec<(String, String, String)> = Law::ALL
        .iter()
        .map(|l| (l.key().to_string(), format!("capi.loop.{}", l.key()), format!("direct.loop.{}", l.key())))
        .collect();
    for (key, capi, direct) in &loop_names {
        ratio_specs.push((
            format!("loop.{key}.capi_over_direct"),
            "closed-loop step: C API / direct Rust (target <= 2)".into(),
            vec![(1.0, capi.as_str())],
            vec![(1.0, direct.as_str())],
        ));
        ratio_specs.push((
            format!("loop.{key}.direct_over_arithmetic"),
            "closed-loop step: direct Rust / arithmetic limit".into(),
            vec![(1.0, direct.as_str())],
            arithmetic_limit.clone(),
        ));
        ratio_specs.push((
            format!("loop.{key}.capi_over_arithmetic"),
            "closed-loop step: C API / arithmetic limit".into(),
            vec![(1.0, capi.as_str())],
            arithmetic_limit.clone(),
        ));
    }
    ratio_specs.push((
        "plant.capi_over_direct".into(),
        "plant step: C API / direct Rust".into(),
        vec![(1.0, main_plant.as_str())],
        vec![(1.0, "direct.plant.step")],
    ));
    ratio_specs.push((
        "plant.direct_over_arithmetic".into(),
        "plant step: direct Rust / its evaluations of the dynamics".into(),
        vec![(1.0, "direct.plant.step")],
        vec![(evaluations, "arith.derivative")],
    ));
    let io_names: Vec<(String, String, String)> = Law::ALL
        .iter()
        .map(|l| (l.key().to_string(), format!("capi.{}.set9_get_tau", l.key()), format!("direct.{}.law", l.key())))
        .collect();
    for (key, capi, direct) in &io_names {
        ratio_specs.push((
            format!("{key}.capi_over_direct"),
            "controller set 9 + get tau: C API / the law called directly".into(),
            vec![(1.0, capi.as_str())],
            vec![(1.0, direct.as_str())],
        ));
    }
    ratio_specs.push((
        "reference.capi_over_direct".into(),
        "reference step + get 5: C API / Trajectory::sample".into(),
        vec![(1.0, "capi.reference.step_get5")],
        vec![(1.0, "direct.reference.sample")],
    ));
    let ratios: Vec<Json> = ratio_specs
        .iter()
        .map(|(name, what, num, den)| {
            let summary = summarize(&bench.ratio(num, den));
            eprintln!("{name:<40} {:>7.3}  (p10 {:.3}, p90 {:.3})", summary.median, summary.p10, summary.p90);
            Json::obj([
                ("name", Json::from(name.as_str())),
                ("what", Json::from(what.as_str())),
                ("numerator", terms_json(num)),
                ("denominator", terms_json(den)),
                ("summary", summary.json()),
            ])
        })
        .collect();
    let cases: Vec<Json> = bench
        .cases
        .iter()
        .map(|c| {
            let summary = summarize(&c.samples);
            eprintln!("{:<44} {:>10.1} ns  (p10 {:.1}, p90 {:.1})", c.name, summary.median, summary.p10, summary.p90);
            Json::obj([
                ("name", Json::from(c.name.as_str())),
                ("what", Json::from(c.what.as_str())),
                ("batch", Json::from(c.batch)),
                ("ns", summary.json()),
            ])
        })
        .collect();
    drop(bench);

    // -- The whole 10 s regulation case, as study/closed_loop.py runs it.
    let steps = 10_000u64;
    let mut whole_runs = Vec::new();
    for law in Law::ALL {
        let scenario = Scenario::regulation(law);
        let (mut setup, mut looped, mut teardown, mut direct_loop, mut ratio) =
            (Vec::new(), Vec::new(), Vec::new(), Vec::new(), Vec::new());
        let mut difference = 0.0f64;
        for _ in 0..runs {
            let t0 = Instant::now();
            let mut lp = ClosedLoop::new(fmi, &scenario);
            let t1 = Instant::now();
            lp.run(steps);
            let t2 = Instant::now();
            let x_capi = lp.state();
            lp.finish();
            let t3 = Instant::now();
            let mut direct = DirectLoop::new(&scenario);
            for _ in 0..steps {
                direct.step();
            }
            let t4 = Instant::now();
            black_box(&direct.x);
            for (a, b) in x_capi.iter().zip(&direct.x) {
                difference = difference.max((a - b).abs());
            }
            setup.push((t1 - t0).as_secs_f64() * 1e6);
            looped.push((t2 - t1).as_secs_f64() * 1e3);
            teardown.push((t3 - t2).as_secs_f64() * 1e6);
            direct_loop.push((t4 - t3).as_secs_f64() * 1e3);
            ratio.push((t2 - t1).as_secs_f64() / (t4 - t3).as_secs_f64());
        }
        let summary = summarize(&looped);
        eprintln!(
            "10 s regulation, {}: loop {:.3} ms (direct {:.3} ms), setup {:.0} us",
            law.fmu(),
            summary.median,
            summarize(&direct_loop).median,
            summarize(&setup).median
        );
        whole_runs.push(Json::obj([
            ("law", Json::from(law.key())),
            ("controller", Json::from(law.fmu())),
            ("case", Json::from("regulation")),
            ("steps", Json::from(steps)),
            ("runs", Json::from(runs as u64)),
            ("setup_us", summarize(&setup).json()),
            ("loop_ms", summary.json()),
            ("teardown_us", summarize(&teardown).json()),
            ("direct_loop_ms", summarize(&direct_loop).json()),
            ("loop_capi_over_direct", summarize(&ratio).json()),
            ("max_final_state_difference", Json::from(difference)),
            (
                "calls_per_step",
                Json::arr(
                    ClosedLoop::calls_per_step().into_iter().map(|(fmu, function)| {
                        Json::obj([("fmu", Json::from(fmu)), ("function", Json::from(function))])
                    }),
                ),
            ),
        ]));
    }

    // -- Per run rather than per step: instantiation, and the GUID that
    //    fmi2Instantiate computes to find the model.
    let mut per_run = Vec::new();
    let samples = if args.quick { 10 } else { 200 };
    for spec in flexjoint_fmu::registry() {
        let (mut instantiate, mut guid_us) = (Vec::new(), Vec::new());
        for _ in 0..samples {
            let t0 = Instant::now();
            let slave = Slave::instantiate(fmi, spec, c"instance");
            let t1 = Instant::now();
            drop(slave);
            let t2 = Instant::now();
            black_box(fmi_exporter::fmi2::xml::guid(spec));
            let t3 = Instant::now();
            instantiate.push((t1 - t0).as_secs_f64() * 1e6);
            let _ = t2;
            guid_us.push((t3 - t2).as_secs_f64() * 1e6);
        }
        let position = flexjoint_fmu::registry().iter().position(|s| s.name == spec.name).unwrap();
        per_run.push(Json::obj([
            ("model", Json::from(spec.name)),
            ("registry_position", Json::from(position as u64)),
            ("instantiate_us", summarize(&instantiate).json()),
            ("guid_us", summarize(&guid_us).json()),
        ]));
    }

    // -- Accuracy per cost: the plant's error over 10 s of free motion from
    //    X0 against RK4 at a 10 µs step, whose own error is bounded by
    //    comparing it with RK4 at 20 µs.
    let accuracy = accuracy(fmi, &plant_params);

    let value = Json::obj([
        (
            "meta",
            Json::obj([
                ("library", Json::from(library_path.as_str())),
                ("rounds", Json::from(rounds as u64)),
                ("warmup_rounds", Json::from(warmup as u64)),
                ("batch_target_ns", Json::from(BATCH_TARGET_NS)),
                ("quick", Json::from(args.quick)),
                ("loadavg_start", Json::from(loadavg_start)),
                ("loadavg_end", Json::from(loadavg())),
                ("interleaved_seconds", Json::from(interleaved_s)),
                ("total_seconds", Json::from(started.elapsed().as_secs_f64())),
                ("h", Json::from(H)),
                ("default_max_step", Json::from(default_max_step)),
                ("substeps_at_default", Json::from(substeps)),
                ("arithmetic_limit", terms_json(&arithmetic_limit)),
                (
                    "values_per_step",
                    Json::obj(Law::ALL.map(|l| {
                        // get 4 + get 5 + set 9 + get outputs + set tau
                        (
                            l.key(),
                            Json::obj([("set", Json::from(10u64)), ("get", Json::from(9 + l.outputs().len() as u64))]),
                        )
                    })),
                ),
            ]),
        ),
        ("cases", Json::Arr(cases)),
        ("ratios", Json::Arr(ratios)),
        ("whole_runs", Json::Arr(whole_runs)),
        ("per_run", Json::Arr(per_run)),
        ("accuracy", accuracy),
    ]);
    write_json(&args, &value);
    eprintln!("step_cost: {:.1} s", started.elapsed().as_secs_f64());
}

/// The reference: the plant's equations by RK4 at `dt`, sampled every
/// millisecond over 10 s.
fn reference_solution(plant: &flexjoint_fmu::physics::FlexibleJointParams, dt: f64) -> Vec<State> {
    let rk4 = Rk4 { max_step: dt };
    let mut x = X0;
    let mut out = vec![x];
    for _ in 0..10_000 {
        rk4.step(&mut x, 1e-3, |s| plant.derivative(s, 0.0, 0.0)).unwrap();
        out.push(x);
    }
    out
}

fn accuracy(fmi: &'static Fmi, plant_params: &flexjoint_fmu::physics::FlexibleJointParams) -> Json {
    let (dt, check_dt) = (1e-5, 2e-5);
    let reference = reference_solution(plant_params, dt);
    let check = reference_solution(plant_params, check_dt);
    let max_difference = |a: &[State], b: &[State], component: Option<usize>| {
        a.iter()
            .zip(b)
            .flat_map(|(x, y)| {
                (0..4).filter(move |&i| component.is_none_or(|c| c == i)).map(move |i| (x[i] - y[i]).abs())
            })
            .fold(0.0, f64::max)
    };
    // RK4's error scales as dt^4: err(dt) ~ |x(2 dt) - x(dt)| / 15.
    let bound_q1 = max_difference(&reference, &check, Some(0)) / 15.0;
    let bound_state = max_difference(&reference, &check, None) / 15.0;
    let mut rows = Vec::new();
    for (h, max_step) in ACCURACY_CONFIGS {
        let slave = plant(fmi, max_step);
        let state_vr = STATE.map(|n| slave.vr(n));
        let every = (h / 1e-3).round() as usize;
        let steps = 10_000 / every;
        let mut x = [0.0; 4];
        let (mut error_q1, mut error_state) = (0.0f64, 0.0f64);
        let mut t = 0.0;
        for k in 1..=steps {
            slave.do_step(t, h);
            t += h;
            slave.get_real(&state_vr, &mut x);
            let r = &reference[k * every];
            error_q1 = error_q1.max((x[0] - r[0]).abs());
            for i in 0..4 {
                error_state = error_state.max((x[i] - r[i]).abs());
            }
        }
        slave.terminate();
        drop(slave);
        rows.push(Json::obj([
            ("h", Json::from(h)),
            ("max_step", Json::from(max_step)),
            ("substeps", Json::from(Rk4 { max_step }.substeps(h))),
            ("case", Json::from(plant_name(h, max_step))),
            ("max_error_q1", Json::from(error_q1)),
            ("max_error_state", Json::from(error_state)),
        ]));
    }
    Json::obj([
        ("what", Json::from("free motion from X0 over 10 s, error at every communication point")),
        ("reference_dt", Json::from(dt)),
        ("check_dt", Json::from(check_dt)),
        ("reference_error_bound_q1", Json::from(bound_q1)),
        ("reference_error_bound_state", Json::from(bound_state)),
        ("rows", Json::Arr(rows)),
    ])
}
