//! The values a model computes (outputs and locals, but the state
//! derivatives): the only ones a step changes and the only ones that can be
//! non-finite (inputs and parameters are checked when set), so what must be
//! finite for anything to be read or a step to be taken, and what a
//! discarded step puts back.
//!
//! A derivative that is not finite (a state or input so large that the
//! model's right-hand side overflows) refuses only a read of itself: the
//! state it belongs to is still valid, and a step from it fails on its own.

use crate::model::ModelSpec;
use crate::variables::Causality;
use std::ops::Range;

pub struct ComputedValues {
    /// The value references, as runs of consecutive ones (usually a single
    /// run), which copy and scan as slices.
    runs: Box<[Range<usize>]>,
    /// Where a single short run can be handled as a fixed window of the
    /// store: `WINDOW` values from its start, of which the first `len` are
    /// the run's (copied and scanned with a fixed number of instructions
    /// and no loop or call, which a step's few computed values otherwise
    /// cost several times over).
    window: Option<(usize, usize)>,
    /// Which lanes of the window are the run's: all bits but the sign, or none.
    lanes: [u64; WINDOW],
    /// Their values at the start of the current step, run after run (or the
    /// whole window), allocated once, so stepping allocates nothing.
    kept: Box<[f64]>,
}

/// The width of [`ComputedValues::window`].
const WINDOW: usize = 8;
const SIGN: u64 = 1 << 63;

impl ComputedValues {
    pub fn of(spec: &ModelSpec) -> Self {
        let mut runs: Vec<Range<usize>> = Vec::new();
        let computed = spec
            .variables
            .iter()
            .filter(|v| !matches!(v.causality, Causality::Input | Causality::Parameter) && v.derivative_of.is_none());
        for vr in computed.map(|v| v.value_reference as usize) {
            match runs.last_mut() {
                Some(run) if run.end == vr => run.end += 1,
                _ => runs.push(vr..vr + 1),
            }
        }
        let window = match &runs[..] {
            [run] if run.len() <= WINDOW && run.start + WINDOW <= spec.variables.len() => Some((run.start, run.len())),
            _ => None,
        };
        let kept = vec![0.0; runs.iter().map(ExactSizeIterator::len).sum::<usize>().max(WINDOW)].into();
        let run_length = window.map_or(0, |(_, len)| len);
        let lanes = std::array::from_fn(|lane| if lane < run_length { !SIGN } else { 0 });
        ComputedValues { runs: runs.into(), window, lanes, kept }
    }

    /// Keeps the computed values of `values` (before a step).
    #[inline]
    pub fn keep(&mut self, values: &[f64]) {
        if let Some((start, _)) = self.window {
            self.kept[..WINDOW].copy_from_slice(&values[start..start + WINDOW]);
            return;
        }
        let mut at = 0;
        for run in &self.runs {
            self.kept[at..at + run.len()].copy_from_slice(&values[run.clone()]);
            at += run.len();
        }
    }

    /// Puts back into `values` what [`Self::keep`] kept.
    pub fn put_back(&self, values: &mut [f64]) {
        let mut at = 0;
        for run in &self.runs {
            values[run.clone()].copy_from_slice(&self.kept[at..at + run.len()]);
            at += run.len();
        }
    }

    /// The first computed value of `values` that is not finite, if any.
    #[inline]
    pub fn first_non_finite(&self, values: &[f64]) -> Option<u32> {
        // The common case (all finite) in one test: 0 x is ±0 for a finite x
        // and NaN otherwise; a NaN has bits besides the sign, and any NaN
        // makes a sum NaN.
        let all_finite = match self.window {
            Some((start, _)) => {
                let window = &values[start..start + WINDOW];
                (0..WINDOW).fold(0, |bits, i| bits | ((window[i] * 0.0).to_bits() & self.lanes[i])) == 0
            }
            None => self.runs.iter().all(|run| values[run.clone()].iter().fold(0.0, |sum, &v| sum + v * 0.0) == 0.0),
        };
        if all_finite {
            return None;
        }
        self.runs.iter().find_map(|run| {
            let offset = values[run.clone()].iter().position(|value| !value.is_finite())?;
            Some((run.start + offset) as u32)
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::test_support::spec;
    use crate::variables::Variable;

    crate::declare_variables! {
        enum Var {
            A = Variable::real("a", "").feedthrough_output(),
            P = Variable::real("p", "").parameter(1.0),
            B = Variable::real("b", "").feedthrough_output(),
            C = Variable::real("c", "").feedthrough_output(),
            U = Variable::real("u", "").input(0.0),
            D = Variable::real("d", "").feedthrough_output(),
        }
    }

    #[test]
    fn finds_the_first_non_finite_value_and_puts_back_what_it_kept() {
        let spec = spec(Var::VARIABLES);
        let mut computed = ComputedValues::of(&spec);
        assert_eq!(&*computed.runs, &[0..1, 2..4, 5..6]);
        let mut values = [1.0, f64::NAN, 2.0, 3.0, f64::INFINITY, 4.0];
        assert_eq!(computed.first_non_finite(&values), None, "inputs and parameters are not scanned");
        computed.keep(&values);
        values[3] = f64::NEG_INFINITY;
        values[5] = f64::NAN;
        assert_eq!(computed.first_non_finite(&values).map(|vr| Var::VARIABLES[vr as usize].name), Some(Var::C.name()));
        values[0] = 9.0;
        computed.put_back(&mut values);
        let bits = |values: &[f64]| values.iter().map(|v| v.to_bits()).collect::<Vec<_>>();
        assert_eq!(bits(&values), bits(&[1.0, f64::NAN, 2.0, 3.0, f64::INFINITY, 4.0]));
    }

    crate::declare_variables! {
        enum Short {
            U = Variable::real("u", "").input(0.0),
            X = Variable::real("x", "").state_output("x0"),
            Y = Variable::real("y", "").feedthrough_output(),
            DerX = Variable::real("der(x)", "").derivative_of("x"),
            X0 = Variable::real("x0", "").parameter(0.0).fixed(),
            P1 = Variable::real("p1", "").parameter(0.0),
            P2 = Variable::real("p2", "").parameter(0.0),
            P3 = Variable::real("p3", "").parameter(0.0),
            P4 = Variable::real("p4", "").parameter(0.0),
        }
    }

    #[test]
    fn a_single_short_run_is_handled_as_a_window_that_sees_only_the_run() {
        let spec = spec(Short::VARIABLES);
        let mut computed = ComputedValues::of(&spec);
        assert_eq!(computed.window, Some((Short::X as usize, 2)));
        let mut values = [0.5, 1.0, 2.0, f64::NAN, 0.0, 0.0, 0.0, 0.0, f64::INFINITY];
        assert_eq!(computed.first_non_finite(&values), None, "the derivative and the lanes past the run do not count");
        computed.keep(&values);
        for (value, name) in [(f64::NAN, "y"), (f64::NEG_INFINITY, "x"), (-0.0, "")] {
            let mut changed = values;
            let vr = if name == "x" { Short::X } else { Short::Y } as usize;
            changed[vr] = value;
            let found = computed.first_non_finite(&changed).map(|vr| Short::VARIABLES[vr as usize].name);
            let expected = [Short::X, Short::Y].into_iter().map(Short::name).find(|&n| n == name);
            assert_eq!(found, expected);
        }
        values[Short::X as usize] = 7.0;
        values[Short::U as usize] = 3.0;
        values[Short::DerX as usize] = 4.0;
        computed.put_back(&mut values);
        assert_eq!(values[..4], [3.0, 1.0, 2.0, 4.0], "only the run is put back");
    }
}
