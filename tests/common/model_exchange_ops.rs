//! The Model Exchange calls of the random-call tests (tests/random_calls.rs
//! for FMI 2.0, tests/random_calls_fmi3.rs for FMI 3.0), drawn alike for
//! both standards: each test runs them through its own standard's functions
//! against its own state table. Where the standards differ, `Standard` says
//! which is drawn: FMI 2.0 has fmi2SetupExperiment (FMI 3.0 sets the
//! experiment up in fmi3EnterInitializationMode), and FMI 3.0's discrete
//! update and integrator step have more outputs a host can leave NULL.
//!
//! The strategies are those each test had before they were shared, arm for
//! arm in the same order and with the same weights, so that a seed draws
//! the same calls as it did.

use super::MODELS;
use super::fuzzing;
use proptest::prelude::*;
use proptest::strategy::{BoxedStrategy, Union};
use proptest::test_runner::{Config, RngSeed, TestRunner};

/// Which standard's Model Exchange calls to draw.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Standard {
    Fmi2,
    Fmi3,
}

#[derive(Clone, Debug)]
pub enum MeOp {
    /// fmi2SetupExperiment (FMI 2.0 only).
    Setup,
    Enter,
    Exit,
    EnterEventMode,
    /// fmi2NewDiscreteStates / fmi3UpdateDiscreteStates, with the output
    /// of index `null` (if any) passed as NULL.
    DiscreteStates {
        null: Option<u8>,
    },
    EnterContinuousTimeMode,
    /// The same for fmiXCompletedIntegratorStep's outputs.
    CompletedIntegratorStep {
        null: Option<u8>,
    },
    SetTime {
        pick: u8,
    },
    SetStates {
        values: Vec<u8>,
        null: bool,
    },
    GetStates {
        function: u8,
        n: u8,
        null: bool,
    },
    EventIndicators {
        n: u8,
    },
    SetInput {
        pick: u8,
    },
    SetTunable {
        pick: u8,
    },
    DoStep,
    Terminate,
    Reset,
    SaveState,
    RestoreState {
        pick: u8,
    },
    /// The host's ordinary next call for the state.
    Advance,
}

/// The longest ME sequence drawn.
pub const MAX_ME_CALLS: usize = 200;

/// One ME call of `standard`. (What `prop_oneof!` builds for more than ten
/// arms, written out so that FMI 2.0's extra first arm can be left out.)
pub fn me_op(standard: Standard) -> Union<BoxedStrategy<MeOp>> {
    // Which output is NULL: FMI 2.0 has one pointer that may be (10% and 20%
    // of the calls); FMI 3.0 draws 0..30 (0..6 names one of its six outputs)
    // and 0..10 (0..2 names one of two).
    let (discrete_null, step_null) = match standard {
        Standard::Fmi2 => (
            prop::bool::weighted(0.1).prop_map(|null| null.then_some(0)).boxed(),
            prop::bool::weighted(0.2).prop_map(|null| null.then_some(0)).boxed(),
        ),
        Standard::Fmi3 => (
            (0..30u8).prop_map(|null| (null < 6).then_some(null)).boxed(),
            (0..10u8).prop_map(|null| (null < 2).then_some(null)).boxed(),
        ),
    };
    let setup = (standard == Standard::Fmi2).then(|| (1, Just(MeOp::Setup).boxed()));
    let arms = [
        (1, Just(MeOp::Enter).boxed()),
        (1, Just(MeOp::Exit).boxed()),
        (2, Just(MeOp::EnterEventMode).boxed()),
        (2, discrete_null.prop_map(|null| MeOp::DiscreteStates { null }).boxed()),
        (2, Just(MeOp::EnterContinuousTimeMode).boxed()),
        (2, step_null.prop_map(|null| MeOp::CompletedIntegratorStep { null }).boxed()),
        (3, any::<u8>().prop_map(|pick| MeOp::SetTime { pick }).boxed()),
        (
            4,
            (prop::collection::vec(any::<u8>(), 0..6), prop::bool::weighted(0.1))
                .prop_map(|(values, null)| MeOp::SetStates { values, null })
                .boxed(),
        ),
        (
            4,
            (0..3u8, 0..6u8, prop::bool::weighted(0.1))
                .prop_map(|(function, n, null)| MeOp::GetStates { function, n, null })
                .boxed(),
        ),
        (1, (0..3u8).prop_map(|n| MeOp::EventIndicators { n }).boxed()),
        (2, any::<u8>().prop_map(|pick| MeOp::SetInput { pick }).boxed()),
        (1, any::<u8>().prop_map(|pick| MeOp::SetTunable { pick }).boxed()),
        (1, Just(MeOp::DoStep).boxed()),
        (1, Just(MeOp::Terminate).boxed()),
        (1, Just(MeOp::Reset).boxed()),
        (1, Just(MeOp::SaveState).boxed()),
        (1, any::<u8>().prop_map(|pick| MeOp::RestoreState { pick }).boxed()),
        (8, Just(MeOp::Advance).boxed()),
    ];
    Union::new_weighted(setup.into_iter().chain(arms).collect())
}

/// A model and a sequence of ME calls on one instance of it.
pub fn me_sequence(standard: Standard) -> impl Strategy<Value = (usize, Vec<MeOp>)> {
    (0..MODELS.len(), prop::collection::vec(me_op(standard), 1..MAX_ME_CALLS))
}

/// Instantiates (and frees) an ME instance of every model, so that what a
/// process allocates once (GUIDs, instantiation tokens) is allocated before
/// a leak check counts.
pub fn warm_up<Instance>(instantiate: impl Fn(&'static str) -> Instance) {
    for model in MODELS {
        drop(instantiate(model));
    }
}

/// One input of an ME fuzz target: the first byte picks the model, each
/// chunk after it a call (tests/common/fuzzing.rs), run by `run`.
pub fn fuzz_input(standard: Standard, bytes: &[u8], run: impl Fn(usize, &[MeOp])) {
    let Some((&model, calls)) = bytes.split_first() else { return };
    run(model as usize % MODELS.len(), &fuzzing::decode_sequence(&me_op(standard), calls, MAX_ME_CALLS));
}

/// Runs the ME property test: 500 sequences from `default_seed`, or
/// PROPTEST_CASES fresh ones, each through `run`.
pub fn run_sequences(standard: Standard, default_seed: u64, run: impl Fn(usize, &[MeOp])) {
    let cases: Option<u32> = std::env::var("PROPTEST_CASES").ok().and_then(|s| s.parse().ok());
    let config = Config {
        cases: cases.unwrap_or(500),
        rng_seed: if cases.is_some() { RngSeed::Random } else { RngSeed::Fixed(default_seed) },
        failure_persistence: None,
        ..Config::default()
    };
    TestRunner::new(config)
        .run(&me_sequence(standard), |(model, ops)| {
            run(model, &ops);
            Ok(())
        })
        .unwrap();
}
