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
    /// Their values at the start of the current step, run after run
    /// (allocated once, so stepping allocates nothing).
    kept: Box<[f64]>,
}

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
        let kept = vec![0.0; runs.iter().map(ExactSizeIterator::len).sum()].into();
        ComputedValues { runs: runs.into(), kept }
    }

    /// Keeps the computed values of `values` (before a step).
    #[inline]
    pub fn keep(&mut self, values: &[f64]) {
        if let [run] = &*self.runs {
            self.kept.copy_from_slice(&values[run.clone()]);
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
        // One test per run in the common case (all finite): 0 x is ±0 for a
        // finite x and NaN otherwise, and any NaN makes the sum NaN.
        let all_finite = |run: &[f64]| run.iter().fold(0.0, |sum, &value| sum + value * 0.0) == 0.0;
        if let [run] = &*self.runs
            && all_finite(&values[run.clone()])
        {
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
}
