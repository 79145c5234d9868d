//! Instances are independent in any threads: 8 instances of each of the five
//! FMUs (40 in all), each instantiated, initialized with its own parameters,
//! stepped with its own inputs, saved and restored in its own thread, all
//! threads released at once, give bit for bit the results of running the 40
//! one after another in one thread.

mod common;

use common::*;
use std::ptr;
use std::sync::{Arc, Barrier};

const PER_MODEL: usize = 8;
const STEPS: usize = 3000;
const H: f64 = 1e-3;

fn outputs(model: &str) -> &'static [&'static str] {
    match model {
        "FlexibleJoint" => &["q1", "dq1", "q2", "dq2"],
        "SynergeticController" => &["tau", "tau_cmd", "psi3", "psi2", "s1"],
        "SlidingModeController" => &["tau", "tau_cmd", "sigma"],
        "FlexibleJointDrive" => &["q2", "dq2", "tau_spring"],
        _ => &["xd", "dxd", "d2xd", "d3xd", "d4xd"],
    }
}

/// One instance's whole run: every output after every step, as bits, with
/// a save at step 1000 and a restore at step 2000 (so steps 1000..2000 run
/// twice and the record holds both passes).
fn run(model: &'static str, index: usize, barrier: Option<&Barrier>) -> Vec<u64> {
    let mut fmu = Fmu::named(model, &format!("{model} #{index}"));
    let k = index as f64;
    let parameters: Vec<(&str, f64)> = match model {
        "FlexibleJoint" => vec![("q1_0", 0.1 * k), ("dq1_0", 0.5), ("k", 40.0 + k), ("m", 1.0 + 0.1 * k)],
        "SynergeticController" | "SlidingModeController" => {
            vec![("Ts", if index.is_multiple_of(2) { 0.0 } else { 0.005 }), ("tau_max", 5.0 + k)]
        }
        "FlexibleJointDrive" => vec![("q2_0", 0.1 * k), ("k", 40.0 + k), ("d", 0.1 * k)],
        _ => vec![("amplitude", 0.5 + 0.1 * k), ("omega", 0.5 + k)],
    };
    if let Some(barrier) = barrier {
        barrier.wait(); // every thread instantiated: start together
    }
    fmu.initialize(0.0, &parameters);
    let names = outputs(model);
    let mut record = Vec::with_capacity(STEPS * 2 * names.len());
    let mut saved: fmi2FMUstate = ptr::null_mut();
    let mut step = 0;
    let mut restored = false;
    while step < STEPS {
        let t = step as f64 * H;
        match model {
            "FlexibleJoint" => assert_eq!(fmu.set_reals(&[("tau", (3.0 * t + k).sin()), ("tau_ext", 0.1 * k)]), fmi2OK),
            "Reference" => {}
            "FlexibleJointDrive" => {
                let inputs = [("tau", (3.0 * t + k).sin()), ("q1", 0.3 * t.sin()), ("dq1", 0.3 * t.cos())];
                assert_eq!(fmu.set_reals(&inputs), fmi2OK);
            }
            _ => {
                let (s, c) = (t.sin(), t.cos());
                let inputs = [
                    ("q1", 0.3 * s + 0.01 * k),
                    ("dq1", 0.3 * c),
                    ("q2", 0.31 * s),
                    ("dq2", 0.31 * c),
                    ("xd", 0.5 * s),
                ];
                assert_eq!(fmu.set_reals(&inputs), fmi2OK);
            }
        }
        fmu.time = t;
        assert_eq!(fmu.step(H), fmi2OK, "{model} #{index} at step {step}");
        record.extend(fmu.get_reals(names).iter().map(|v| v.to_bits()));
        step += 1;
        if step == 1000 && saved.is_null() {
            // SAFETY: `c` is a live instance; every pointer is valid for the call and every array holds the count passed.
            assert_eq!(unsafe { fmi2GetFMUstate(fmu.c, &mut saved) }, fmi2OK);
        }
        if step == 2000 && !restored {
            // SAFETY: `c` is a live instance; every pointer is valid for the call and every array holds the count passed.
            assert_eq!(unsafe { fmi2SetFMUstate(fmu.c, saved) }, fmi2OK);
            // SAFETY: `c` is a live instance; every pointer is valid for the call and every array holds the count passed.
            assert_eq!(unsafe { fmi2FreeFMUstate(fmu.c, &mut saved) }, fmi2OK);
            restored = true;
            step = 1000;
        }
        if step % 64 == 0 {
            std::thread::yield_now(); // interleave the threads more
        }
    }
    assert!(fmu.log.all().is_empty(), "{model} #{index} logged {:?}", fmu.log.all());
    record
}

#[test]
fn concurrent_instances_give_exactly_the_sequential_results() {
    let jobs: Vec<(&'static str, usize)> = MODELS.iter().flat_map(|m| (0..PER_MODEL).map(move |i| (*m, i))).collect();
    let started = std::time::Instant::now();
    let sequential: Vec<Vec<u64>> = jobs.iter().map(|(m, i)| run(m, *i, None)).collect();
    let sequential_time = started.elapsed();

    let barrier = Arc::new(Barrier::new(jobs.len()));
    let started = std::time::Instant::now();
    let handles: Vec<_> = jobs
        .iter()
        .map(|&(m, i)| {
            let barrier = Arc::clone(&barrier);
            std::thread::spawn(move || run(m, i, Some(&barrier)))
        })
        .collect();
    let concurrent: Vec<Vec<u64>> = handles.into_iter().map(|h| h.join().expect("a thread panicked")).collect();
    let concurrent_time = started.elapsed();

    for ((model, index), (a, b)) in jobs.iter().zip(sequential.iter().zip(&concurrent)) {
        assert_eq!(a.len(), b.len());
        assert!(a == b, "{model} #{index}: concurrent run differs from the sequential one");
    }
    // The instances differ from each other: the comparison is not vacuous.
    for model in 0..MODELS.len() {
        let first = &sequential[model * PER_MODEL];
        assert!(
            sequential[model * PER_MODEL + 1..(model + 1) * PER_MODEL].iter().all(|r| r != first),
            "{}",
            MODELS[model]
        );
    }
    let values: usize = sequential.iter().map(Vec::len).sum();
    println!(
        "threads: {} instances ({PER_MODEL} of each FMU) in {} threads, {} steps each incl. a restore, {values} output values \
         bit-identical to the sequential run (sequential {sequential_time:?}, concurrent {concurrent_time:?})",
        jobs.len(),
        jobs.len(),
        STEPS + 1000
    );
}
