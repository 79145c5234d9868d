//! What the step path does besides arithmetic, counted rather than timed:
//! heap allocations, log messages, and evaluations of sin and cos (the
//! arithmetic limit's unit), per communication step.
//!
//! How it counts:
//! - the FMI functions are the crate's own `extern "C"` exports
//!   (`fmi_exporter::fmi2::api::fmi2DoStep`, ...), linked into this binary
//!   and called through C function pointers exactly as the `.so`'s are in
//!   `step_cost`: the same code path. Linked here, they allocate through this
//!   binary's `#[global_allocator]`, which counts (a dlopened `.so` would use
//!   its own allocator, invisible from here);
//! - this binary defines `sin`, `cos` and `sincos` itself: the static linker
//!   binds the crate's calls to libm to these, which count and forward to
//!   libm's (looked up in libm itself with `dlopen`/`dlsym`). Every sin or cos the
//!   crate evaluates is counted, whatever inlining decided;
//! - dynamics evaluations: the plant's right-hand side contains exactly one
//!   `sin` and the plant's step nothing else trigonometric, so the sines of
//!   a plant step are its evaluations of the dynamics; the direct Rust path
//!   counts them independently by wrapping the right-hand side given to
//!   `Rk4::step`.
//!
//! Nothing here is timed, so the instrumentation costs nothing that matters.
//! `step_cost` (timing) has none of it.

mod common;

use common::*;
use flexjoint_fmu::physics::Rk4;
use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;
use std::hint::black_box;
use std::sync::OnceLock;
use std::sync::atomic::{AtomicU64, Ordering::Relaxed};

// ---------------------------------------------------------------------------
// Counting allocator

static ALLOCATIONS: AtomicU64 = AtomicU64::new(0);
static REALLOCATIONS: AtomicU64 = AtomicU64::new(0);
static DEALLOCATIONS: AtomicU64 = AtomicU64::new(0);
static BYTES: AtomicU64 = AtomicU64::new(0);

struct Counting;

// SAFETY: every method forwards to the system allocator with the caller's arguments unchanged and only counts on the side.
unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        ALLOCATIONS.fetch_add(1, Relaxed);
        BYTES.fetch_add(layout.size() as u64, Relaxed);
        // SAFETY: the caller's contract is GlobalAlloc's, passed on unchanged.
        unsafe { System.alloc(layout) }
    }

    unsafe fn alloc_zeroed(&self, layout: Layout) -> *mut u8 {
        ALLOCATIONS.fetch_add(1, Relaxed);
        BYTES.fetch_add(layout.size() as u64, Relaxed);
        // SAFETY: the caller's contract is GlobalAlloc's, passed on unchanged.
        unsafe { System.alloc_zeroed(layout) }
    }

    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        REALLOCATIONS.fetch_add(1, Relaxed);
        BYTES.fetch_add(new_size as u64, Relaxed);
        // SAFETY: the caller's contract is GlobalAlloc's, passed on unchanged.
        unsafe { System.realloc(ptr, layout, new_size) }
    }

    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        DEALLOCATIONS.fetch_add(1, Relaxed);
        // SAFETY: the caller's contract is GlobalAlloc's, passed on unchanged.
        unsafe { System.dealloc(ptr, layout) }
    }
}

#[global_allocator]
static ALLOCATOR: Counting = Counting;

// ---------------------------------------------------------------------------
// Counting sin and cos

static SINES: AtomicU64 = AtomicU64::new(0);
static COSINES: AtomicU64 = AtomicU64::new(0);

/// libm, opened by name: this binary defines every libm function the crate
/// calls, so the linker (`--as-needed`) does not keep libm as a dependency
/// and `dlsym(RTLD_NEXT, ..)` would find nothing.
fn libm() -> &'static libloading::Library {
    static LIBM: OnceLock<libloading::Library> = OnceLock::new();
    // SAFETY: the system's libm, whose initialisers have no preconditions.
    LIBM.get_or_init(|| unsafe { libloading::Library::new("libm.so.6") }.expect("cannot dlopen libm.so.6"))
}

/// libm's own definition of `name` (a handle's lookup starts at that
/// library, so this never finds the counting wrappers below).
fn libm_function<F: Copy + Send + Sync + 'static>(cell: &'static OnceLock<F>, name: &'static [u8]) -> F {
    // SAFETY: F is the C prototype of libm's function of that name.
    *cell.get_or_init(|| unsafe { *libm().get::<F>(name).expect("libm lacks a function") })
}

#[unsafe(no_mangle)]
pub extern "C" fn sin(x: f64) -> f64 {
    static NEXT: OnceLock<extern "C" fn(f64) -> f64> = OnceLock::new();
    SINES.fetch_add(1, Relaxed);
    libm_function(&NEXT, b"sin")(x)
}

#[unsafe(no_mangle)]
pub extern "C" fn cos(x: f64) -> f64 {
    static NEXT: OnceLock<extern "C" fn(f64) -> f64> = OnceLock::new();
    COSINES.fetch_add(1, Relaxed);
    libm_function(&NEXT, b"cos")(x)
}

/// LLVM merges `x.sin()` and `x.cos()` of one argument (`f64::sin_cos`) into
/// one `sincos` call: one sine and one cosine.
///
/// # Safety
/// As libm's `sincos`: `s` and `c` must be valid for writing an f64.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn sincos(x: f64, s: *mut f64, c: *mut f64) {
    static NEXT: OnceLock<unsafe extern "C" fn(f64, *mut f64, *mut f64)> = OnceLock::new();
    SINES.fetch_add(1, Relaxed);
    COSINES.fetch_add(1, Relaxed);
    // SAFETY: libm's sincos(double, double *, double *) with two valid out-pointers.
    unsafe { libm_function(&NEXT, b"sincos")(x, s, c) }
}

// ---------------------------------------------------------------------------

#[derive(Clone, Copy, Debug)]
struct Counts {
    allocations: u64,
    reallocations: u64,
    deallocations: u64,
    bytes: u64,
    sines: u64,
    cosines: u64,
    messages: u64,
}

impl Counts {
    fn now() -> Self {
        Counts {
            allocations: ALLOCATIONS.load(Relaxed),
            reallocations: REALLOCATIONS.load(Relaxed),
            deallocations: DEALLOCATIONS.load(Relaxed),
            bytes: BYTES.load(Relaxed),
            sines: SINES.load(Relaxed),
            cosines: COSINES.load(Relaxed),
            messages: log_count(),
        }
    }

    fn since(before: Counts) -> Self {
        let now = Counts::now();
        Counts {
            allocations: now.allocations - before.allocations,
            reallocations: now.reallocations - before.reallocations,
            deallocations: now.deallocations - before.deallocations,
            bytes: now.bytes - before.bytes,
            sines: now.sines - before.sines,
            cosines: now.cosines - before.cosines,
            messages: now.messages - before.messages,
        }
    }

    /// Counts of `f`, run once.
    fn of(f: impl FnOnce()) -> Self {
        let before = Counts::now();
        f();
        Counts::since(before)
    }

    fn json(&self, per: u64) -> Json {
        let per_op = |x: u64| Json::from(x as f64 / per as f64);
        Json::obj([
            ("operations", Json::from(per)),
            ("allocations", Json::from(self.allocations)),
            ("reallocations", Json::from(self.reallocations)),
            ("deallocations", Json::from(self.deallocations)),
            ("bytes", Json::from(self.bytes)),
            ("log_messages", Json::from(self.messages)),
            ("sines", Json::from(self.sines)),
            ("cosines", Json::from(self.cosines)),
            ("allocations_per_op", per_op(self.allocations + self.reallocations)),
            ("sines_per_op", per_op(self.sines)),
            ("cosines_per_op", per_op(self.cosines)),
        ])
    }
}

fn main() {
    let args = args();
    let steps: u64 = if args.quick { 1_000 } else { 10_000 };
    let fmi = Fmi::linked();
    let mut results: Vec<(String, Json)> = Vec::new();

    // Load libm and compute the GUIDs before anything is counted.
    black_box(black_box(0.5f64).sin_cos());
    black_box(black_box(0.5f64).sin());
    black_box(black_box(0.5f64).cos());
    for spec in flexjoint_fmu::registry() {
        guid(spec);
    }
    // The interposed functions must see the crate's calls: a self-test.
    let probe = Counts::of(|| {
        black_box(black_box(0.5f64).sin());
        black_box(black_box(0.5f64).sin_cos());
    });
    assert!(probe.sines == 2 && probe.cosines == 1, "the sin/cos interposers are not in the call path: {probe:?}");

    // Closed loop, from the first step after fmi2ExitInitializationMode.
    let mut loops = Vec::new();
    for law in Law::ALL {
        for (case, scenario) in [("regulation", Scenario::regulation(law)), ("tracking", Scenario::tracking(law))] {
            let mut lp = None;
            let setup = Counts::of(|| lp = Some(ClosedLoop::new(fmi, &scenario)));
            let mut lp = lp.unwrap();
            let run = Counts::of(|| lp.run(steps));
            let finish = Counts::of(|| lp.finish());
            // The direct path, for its counts of the same steps.
            let evaluations = Cell::new(0u64);
            let mut direct = DirectLoop::new(&scenario);
            let direct_counts = Counts::of(|| {
                for _ in 0..steps {
                    let t = direct.n as f64 * direct.h;
                    let r = direct.trajectory.sample(t);
                    let tau = direct.law.tau(&direct.x, &r);
                    let plant = direct.plant;
                    direct
                        .rk4
                        .step(&mut direct.x, direct.h, |s| {
                            evaluations.set(evaluations.get() + 1);
                            plant.derivative(s, tau, 0.0)
                        })
                        .unwrap();
                    direct.n += 1;
                }
            });
            eprintln!(
                "{} {case}: {} steps: {} allocations, {} log messages, {:.2} sin + {:.2} cos per step \
                 (direct Rust: {:.2} sin + {:.2} cos, {:.2} evaluations of the dynamics per step)",
                law.fmu(),
                steps,
                run.allocations + run.reallocations,
                run.messages,
                run.sines as f64 / steps as f64,
                run.cosines as f64 / steps as f64,
                direct_counts.sines as f64 / steps as f64,
                direct_counts.cosines as f64 / steps as f64,
                evaluations.get() as f64 / steps as f64,
            );
            loops.push(Json::obj([
                ("law", Json::from(law.key())),
                ("controller", Json::from(law.fmu())),
                ("case", Json::from(case)),
                ("steps", Json::from(steps)),
                ("setup", setup.json(1)),
                ("run", run.json(steps)),
                ("finish", finish.json(1)),
                ("direct", direct_counts.json(steps)),
                ("direct_dynamics_evaluations_per_step", Json::from(evaluations.get() as f64 / steps as f64)),
            ]));
        }
    }
    results.push(("closed_loop".into(), Json::Arr(loops)));

    // One FMU at a time, as in step_cost.
    let mut single = Vec::new();
    let reps = 1_000u64;
    {
        let rk4_evals = |h: f64, max_step: f64| {
            let evaluations = Cell::new(0u64);
            let plant = plant_params();
            let mut x = X0;
            Rk4 { max_step }
                .step(&mut x, h, |s| {
                    evaluations.set(evaluations.get() + 1);
                    plant.derivative(s, 0.0, 0.0)
                })
                .unwrap();
            evaluations.get()
        };
        for (h, max_step) in ACCURACY_CONFIGS {
            let plant = plant(fmi, max_step);
            let mut t = 0.0;
            let counts = Counts::of(|| {
                for _ in 0..reps {
                    plant.do_step(t, h);
                    t += h;
                }
            });
            plant.terminate();
            drop(plant);
            single.push(Json::obj([
                ("name", Json::from(format!("plant.do_step h={h} max_step={max_step}"))),
                ("fmu", Json::from("FlexibleJoint")),
                ("h", Json::from(h)),
                ("max_step", Json::from(max_step)),
                ("substeps", Json::from(Rk4 { max_step }.substeps(h))),
                ("direct_dynamics_evaluations", Json::from(rk4_evals(h, max_step))),
                ("counts", counts.json(reps)),
            ]));
        }
    }
    for law in Law::ALL {
        let controller = Slave::instantiate(fmi, spec(law.fmu()), c"controller");
        controller.setup_experiment(0.0);
        controller.enter_initialization_mode();
        controller.exit_initialization_mode();
        let inputs_vr: [u32; 9] =
            std::array::from_fn(|i| controller.vr(if i < 4 { STATE[i] } else { REFERENCE[i - 4] }));
        let tau_vr = [controller.vr("tau")];
        let inputs = controller_inputs();
        let mut tau = [0.0];
        let counts = Counts::of(|| {
            for _ in 0..reps {
                controller.set_real(&inputs_vr, &inputs);
                controller.get_real(&tau_vr, &mut tau);
            }
        });
        controller.terminate();
        drop(controller);
        single.push(Json::obj([
            ("name", Json::from(format!("{}.set9_get_tau", law.key()))),
            ("fmu", Json::from(law.fmu())),
            ("counts", counts.json(reps)),
        ]));
    }
    {
        let reference = Slave::instantiate(fmi, spec("Reference"), c"reference");
        reference.setup_experiment(0.0);
        reference.set("shape", 1.0);
        reference.enter_initialization_mode();
        reference.exit_initialization_mode();
        let outputs_vr = REFERENCE.map(|n| reference.vr(n));
        let mut out = [0.0; 5];
        let mut t = 0.0;
        let counts = Counts::of(|| {
            for _ in 0..reps {
                reference.do_step(t, H);
                t += H;
                reference.get_real(&outputs_vr, &mut out);
            }
        });
        reference.terminate();
        drop(reference);
        single.push(Json::obj([
            ("name", Json::from("reference.step_get5 (sine)")),
            ("fmu", Json::from("Reference")),
            ("counts", counts.json(reps)),
        ]));
    }
    results.push(("single_fmu".into(), Json::Arr(single)));

    // Controls: the counters do see the crate's allocations and messages.
    let mut controls = Vec::new();
    {
        let plant = Slave::instantiate(fmi, spec("FlexibleJoint"), c"plant");
        plant.setup_experiment(0.0);
        plant.enter_initialization_mode();
        plant.exit_initialization_mode();
        // A refused step (wrong communication point) formats and logs why.
        eprintln!("(the next log message is expected: a deliberately refused call)");
        let refused = Counts::of(|| {
            // SAFETY: `plant.c` is a live instance; scalar arguments only.
            let status = unsafe { (fmi.do_step)(plant.c, 5.0, H, fmi_exporter::fmi2::types::fmi2True) };
            assert_eq!(status, fmi_exporter::fmi2::types::fmi2Error);
        });
        let instantiate = Counts::of(|| {
            let other = Slave::instantiate(fmi, spec("FlexibleJoint"), c"other");
            drop(other);
        });
        plant.terminate();
        drop(plant);
        controls
            .push(Json::obj([("name", Json::from("refused fmi2DoStep (logs an error)")), ("counts", refused.json(1))]));
        controls.push(Json::obj([
            ("name", Json::from("fmi2Instantiate + fmi2FreeInstance")),
            ("counts", instantiate.json(1)),
        ]));
        assert!(refused.allocations > 0 && refused.messages == 1, "the counters missed a refused call: {refused:?}");
        assert!(instantiate.allocations > 0, "the allocator missed fmi2Instantiate: {instantiate:?}");
    }
    results.push(("controls".into(), Json::Arr(controls)));
    results.push(("probe".into(), probe.json(1)));

    write_json(&args, &Json::Obj(results));
}
