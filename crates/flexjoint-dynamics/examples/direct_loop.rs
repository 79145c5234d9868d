//! The closed loop of `benches/c_host/closed_loop_cost.c`'s plain C, in this
//! crate's Rust without any FMI: the tracking reference (sin 0.5 t), the law
//! and one RK4 step of the plant per communication step, 2,000 steps of
//! 1 ms from rest. A measuring instrument for callgrind, which counts the
//! instructions of `direct_loop` alone (`benches/c_host/instructions.py
//! --direct`), beside plain C's `plain_loop`:
//!
//! ```sh
//! cargo build --release -p flexjoint-dynamics --example direct_loop
//! valgrind --tool=callgrind --toggle-collect='direct_loop::direct_loop*' \
//!     target/release/examples/direct_loop synergetic
//! ```
//!
//! With a second argument, rounds (`direct_loop synergetic 101`), it also
//! times the loop: best and median ns per step over that many rounds, as
//! closed_loop_cost.c times plain C (load-dependent, unlike the counts).
//! Prints the final q1, the steps and the times as JSON.

use flexjoint_dynamics::control::{
    OuterManifold, SlidingModeController, SlidingModeGains, SynergeticController, SynergeticGains, TORQUE_LIMIT,
    Trajectory,
};
use flexjoint_dynamics::physics::{FlexibleJointParams, Rk4};
use std::hint::black_box;

const STEPS: usize = 2000;
const H: f64 = 1e-3;

/// One law of either kind, as the FMUs hold it.
#[derive(Clone, Copy)]
enum Law {
    Synergetic(SynergeticController),
    SlidingMode(SlidingModeController),
}

/// The loop that callgrind counts: not inlined into main, so that its
/// instructions (and those of everything it calls, libm included) are
/// exactly the closed loop's.
#[inline(never)]
fn direct_loop(plant: &FlexibleJointParams, law: &Law, reference: &Trajectory, rk4: &Rk4) -> f64 {
    let mut x = [0.0; 4];
    for n in 0..STEPS {
        let r = reference.sample(n as f64 * H);
        let tau = match law {
            Law::Synergetic(c) => c.compute(&x, &r).tau,
            Law::SlidingMode(c) => c.compute(&x, &r).tau,
        };
        if rk4.step(&mut x, H, |s| plant.derivative(s, tau, 0.0)).is_err() {
            return f64::NAN;
        }
    }
    x[0]
}

fn main() {
    let which = std::env::args().nth(1).unwrap_or_else(|| "synergetic".into());
    // black_box: the parameters are run-time values, as in plain C's
    // runtime_parameters and in the FMUs.
    let plant = black_box(FlexibleJointParams::PAPER);
    let tau_max = black_box(TORQUE_LIMIT.default);
    let law = black_box(match which.as_str() {
        "synergetic" => Law::Synergetic(SynergeticController {
            gains: SynergeticGains::PAPER,
            manifold: OuterManifold::Paper,
            model: plant,
            tau_max,
        }),
        "sliding_mode" => {
            Law::SlidingMode(SlidingModeController { gains: SlidingModeGains::PAPER, model: plant, tau_max })
        }
        other => panic!("unknown law {other}: synergetic or sliding_mode"),
    });
    let reference = black_box(Trajectory::Sine { amplitude: 1.0, angular_frequency: 0.5, phase: 0.0, offset: 0.0 });
    let rk4 = black_box(Rk4 { max_step: Rk4::MAX_STEP.default });
    let rounds: usize = std::env::args().nth(2).map_or(1, |r| r.parse().expect("rounds: a whole number"));
    let mut per_step_ns = Vec::with_capacity(rounds);
    let mut q1 = f64::NAN;
    for _ in 0..rounds {
        let started = std::time::Instant::now();
        q1 = direct_loop(&plant, &law, &reference, &rk4);
        per_step_ns.push(started.elapsed().as_secs_f64() * 1e9 / STEPS as f64);
    }
    per_step_ns.sort_by(f64::total_cmp);
    let (best, median) = (per_step_ns[0], per_step_ns[rounds / 2]);
    println!(
        "{{\"law\": \"{which}\", \"steps\": {STEPS}, \"rounds\": {rounds}, \"best_ns\": {best:.2}, \"median_ns\": {median:.2}, \"final_q1\": {q1:.17}}}"
    );
}
