//! What the getters and setters check for each variable (its type, the
//! states in which a host may set it, its valid range), in a compact table
//! built once per instance from the declarations. The checks of every value
//! a host passes read one small entry instead of a whole [`Variable`]; only
//! a refusal goes back to the declaration, for its message. The table says
//! exactly what the declaration says (tested below against
//! [`Variable::check`] and [`settable_in`]).

use super::state::InstanceState;
use crate::model::ModelSpec;
use crate::variables::{Causality, Initial, Type, Variability, Variable};

/// Whether a host may set `variable` in `state` (given that the state
/// machine allows the setter at all): inputs always; before initialization
/// ends, what has an exact start value; after, the tunable parameters
/// (in Model Exchange only at an event, not in continuous-time mode).
pub fn settable_in(variable: &Variable, state: InstanceState) -> bool {
    if variable.causality == Causality::Input {
        true
    } else if matches!(state, InstanceState::Instantiated | InstanceState::InitializationMode) {
        variable.initial == Some(Initial::Exact)
    } else {
        variable.causality == Causality::Parameter
            && variable.variability == Variability::Tunable
            && state != InstanceState::ContinuousTimeMode
    }
}

/// One state's bit in an entry's bits (bits 0 to 10): the states in which
/// a host may set the variable.
#[inline]
pub fn state_bit(state: InstanceState) -> u32 {
    1 << state as u32
}

/// One type's bit in an entry's bits (bits 12 to 14): the variable's type.
#[inline]
pub fn kind_bit(kind: Type) -> u32 {
    1 << (12 + kind as u32)
}

/// The bits of an entry that a setter collects over the values it
/// stores (a parameter or an input among them), and a getter over those it
/// reads (a state derivative among them).
pub const PARAMETER: u32 = 1 << 15;
pub const INPUT: u32 = 1 << 16;
pub const DERIVATIVE: u32 = 1 << 17;
const FLAGS: u32 = PARAMETER | INPUT | DERIVATIVE;

/// The checks of one variable.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Access {
    /// The valid values are exactly those in `low..=high`: the declared
    /// bounds, an exclusive one moved to the next representable value
    /// inside, and at most ±`f64::MAX`, so that NaN and the infinities are
    /// out of range too.
    low: f64,
    high: f64,
    /// One word, so that a setter tests type and state with one mask: the
    /// states in which a host may set the variable ([`state_bit`]), its
    /// type ([`kind_bit`]), and whether it is a [`PARAMETER`], an
    /// [`INPUT`] or a state [`DERIVATIVE`].
    bits: u32,
}

impl Access {
    pub fn of(variable: &Variable) -> Self {
        let low = variable.min.map_or(f64::MIN, |b| if b.exclusive { b.value.next_up() } else { b.value });
        let high = variable.max.map_or(f64::MAX, |b| if b.exclusive { b.value.next_down() } else { b.value });
        let states = InstanceState::ALL
            .iter()
            .filter(|&&state| settable_in(variable, state))
            .fold(0, |bits, &state| bits | state_bit(state));
        let role = match variable.causality {
            Causality::Parameter => PARAMETER,
            Causality::Input => INPUT,
            Causality::Output | Causality::Local => 0,
        };
        let derivative = if variable.derivative_of.is_some() { DERIVATIVE } else { 0 };
        let bits = states | kind_bit(variable.kind) | role | derivative;
        Access { low: low.max(f64::MIN), high: high.min(f64::MAX), bits }
    }

    /// [`Variable::check`] without the message: finite, in range, and a
    /// value of the variable's type (`kind` is the type the caller already
    /// matched, a constant in the generic setters).
    #[inline]
    pub fn admits(&self, value: f64, kind: Type) -> bool {
        (self.low <= value)
            & (value <= self.high)
            & match kind {
                Type::Real => true,
                Type::Integer => value.fract() == 0.0,
                Type::Boolean => value == 0.0 || value == 1.0,
            }
    }
}

/// The checks of all of a model's variables, by value reference; what a
/// getter or setter runs over the host's whole array of value references
/// before it touches anything. Both checks run every value through the same
/// few instructions with no branch but the one on the table's length, and
/// decide once at the end: a refusal then goes back to the declaration to
/// find which value was wrong and why.
pub struct AccessTable(Box<[Access]>);

impl AccessTable {
    pub fn of(spec: &ModelSpec) -> Self {
        AccessTable(spec.variables.iter().map(Access::of).collect())
    }

    /// The number of variables: one entry per value of the store.
    pub fn variable_count(&self) -> usize {
        self.0.len()
    }

    /// The union of the [`PARAMETER`], [`INPUT`] and [`DERIVATIVE`] bits of `vrs` if every one of them is a
    /// variable of type `kind`; `None` if one is not.
    #[inline(always)]
    pub fn readable(&self, vrs: &[u32], kind: Type) -> Option<u32> {
        let (mut all, mut any) = (u32::MAX, 0);
        for &vr in vrs {
            let bits = self.0.get(vr as usize)?.bits;
            all &= bits;
            any |= bits;
        }
        (all & kind_bit(kind) != 0).then_some(any & FLAGS)
    }

    /// The union of the [`PARAMETER`], [`INPUT`] and [`DERIVATIVE`] bits of `vrs` if a host may set every
    /// one of them to the value beside it (`values`, as stored) with a
    /// setter of type `kind` in `state` (`wanted` is `state_bit(state) |
    /// kind_bit(kind)`); `None` if it may not set one of them.
    #[inline(always)]
    pub fn settable(&self, vrs: &[u32], values: impl Iterator<Item = f64>, wanted: u32, kind: Type) -> Option<u32> {
        let (mut all, mut any, mut admitted) = (u32::MAX, 0, true);
        for (&vr, value) in vrs.iter().zip(values) {
            let access = self.0.get(vr as usize)?;
            all &= access.bits;
            any |= access.bits;
            admitted &= access.admits(value, kind);
        }
        (all & wanted == wanted && admitted).then_some(any & FLAGS)
    }

    /// [`Self::settable`] and the store together, for a host's array of
    /// inputs: stores `values` into `store` (the value store, one value per
    /// entry of the table) for `vrs` and returns true if every one of them
    /// is an input that a host may set to its value with a setter of type
    /// `kind` in the state of `wanted` (as for `settable`). Otherwise, or
    /// for more than [`Self::STORED_AT_ONCE`] values, leaves `store` as it
    /// was and returns false. One pass: each value is stored as soon as it
    /// is checked and the one it replaces kept aside, to be put back if a
    /// later one is refused.
    #[inline(always)]
    pub fn store_inputs(
        &self,
        store: &mut [f64],
        vrs: &[u32],
        values: impl Iterator<Item = f64>,
        wanted: u32,
        kind: Type,
    ) -> bool {
        if vrs.len() > Self::STORED_AT_ONCE || store.len() != self.0.len() {
            return false;
        }
        let wanted = wanted | INPUT;
        let mut replaced = [0.0; Self::STORED_AT_ONCE];
        for (i, (&vr, value)) in vrs.iter().zip(values).enumerate() {
            let index = vr as usize;
            let settable = self.0.get(index).is_some_and(|a| a.bits & wanted == wanted && a.admits(value, kind));
            if !settable {
                // Back to front, so that a reference given twice gets its
                // first value back.
                for (j, &vr) in vrs[..i].iter().enumerate().rev() {
                    store[vr as usize] = replaced[j];
                }
                return false;
            }
            replaced[i] = std::mem::replace(&mut store[index], value);
        }
        true
    }

    /// The most values [`Self::store_inputs`] takes at once.
    pub const STORED_AT_ONCE: usize = 16;
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_table_says_what_the_declaration_says() {
        let variables = [
            Variable::real("free", "").input(0.0),
            Variable::real("positive", "").parameter(1.0).above(0.0),
            Variable::real("unit_interval", "").parameter(0.5).min(0.0).max(1.0),
            Variable::real("below_one", "").parameter(0.5).below(1.0).fixed(),
            Variable::real("state", "").state_output("x0"),
            Variable::real("out", "").feedthrough_output(),
            Variable::real("der(state)", "").derivative_of("state"),
            Variable::integer("shape", "").parameter(1.0).min(0.0).max(2.0).fixed(),
            Variable::integer("count", "").parameter(1.0),
            Variable::boolean("flag", "").parameter(0.0),
            Variable::real("huge", "").parameter(0.0).min(f64::NEG_INFINITY).max(f64::INFINITY),
        ];
        let values = [
            f64::NAN,
            f64::NEG_INFINITY,
            f64::MIN,
            -1.5,
            -1.0,
            -f64::MIN_POSITIVE,
            -0.0,
            0.0,
            5e-324,
            0.5,
            1.0_f64.next_down(),
            1.0,
            1.0_f64.next_up(),
            1.5,
            2.0,
            3.0,
            f64::MAX,
            f64::INFINITY,
        ];
        for variable in &variables {
            let access = Access::of(variable);
            // The table's checks, as a getter and a setter run them, on a
            // table of this variable alone (value reference 0).
            let table = AccessTable(Box::new([access]));
            for kind in [Type::Real, Type::Integer, Type::Boolean] {
                assert_eq!(table.readable(&[0], kind).is_some(), variable.kind == kind);
            }
            for value in values {
                assert_eq!(
                    access.admits(value, variable.kind),
                    variable.check(value).is_ok(),
                    "{} = {value}",
                    variable.name
                );
            }
            let admitted = values.into_iter().find(|&v| access.admits(v, variable.kind)).expect("a valid value");
            for state in InstanceState::ALL {
                for kind in [Type::Real, Type::Integer, Type::Boolean] {
                    let permitted = settable_in(variable, state) && variable.kind == kind;
                    let wanted = state_bit(state) | kind_bit(kind);
                    let settable = table.settable(&[0], [admitted].into_iter(), wanted, kind);
                    assert_eq!(settable.is_some(), permitted, "{} in {state:?}", variable.name);
                    let mut store = [f64::NAN];
                    let stored = table.store_inputs(&mut store, &[0], [admitted].into_iter(), wanted, kind);
                    assert_eq!(
                        stored,
                        permitted && variable.causality == Causality::Input,
                        "{} in {state:?}",
                        variable.name
                    );
                }
            }
            let flags = table.readable(&[0], variable.kind).expect("its own type");
            assert_eq!(flags & PARAMETER != 0, variable.causality == Causality::Parameter);
            assert_eq!(flags & INPUT != 0, variable.causality == Causality::Input);
            assert_eq!(flags & DERIVATIVE != 0, variable.derivative_of.is_some());
        }
    }

    crate::declare_variables! {
        enum Var {
            U = Variable::real("u", "").input(0.0),
            V = Variable::real("v", "").input(0.0).min(-1.0).max(1.0),
            P = Variable::real("p", "").parameter(0.5),
            Y = Variable::real("y", "").feedthrough_output(),
        }
    }

    #[test]
    fn inputs_are_stored_in_one_pass_or_not_at_all() {
        let table = AccessTable::of(&crate::model::test_support::spec(Var::VARIABLES));
        let wanted = state_bit(InstanceState::StepComplete) | kind_bit(Type::Real);
        let start = [1.0, 0.5, 0.5, 7.0];
        let store_inputs = |vrs: &[Var], values: &[f64]| {
            let mut store = start;
            let vrs: Vec<u32> = vrs.iter().map(|&v| v as u32).collect();
            let stored = table.store_inputs(&mut store, &vrs, values.iter().copied(), wanted, Type::Real);
            (stored, store)
        };
        assert_eq!(store_inputs(&[Var::U, Var::V], &[3.0, -1.0]), (true, [3.0, -1.0, 0.5, 7.0]));
        // A reference given twice: the last value stays, and a refusal after
        // it puts the first one back.
        assert_eq!(store_inputs(&[Var::U, Var::U], &[3.0, 4.0]), (true, [4.0, 0.5, 0.5, 7.0]));
        for (vrs, values) in [
            (&[Var::U, Var::U, Var::V][..], &[3.0, 4.0, 2.0][..]),
            (&[Var::U, Var::V, Var::P], &[3.0, 0.0, 0.1]),
            (&[Var::V, Var::Y], &[0.0, 0.0]),
            (&[Var::U, Var::V], &[3.0, f64::NAN]),
        ] {
            let names: Vec<&str> = vrs.iter().map(|v| v.name()).collect();
            assert_eq!(store_inputs(vrs, values), (false, start), "{names:?} = {values:?}");
        }
        let mut store = start;
        let too_many = [Var::U as u32; AccessTable::STORED_AT_ONCE + 1];
        assert!(!table.store_inputs(&mut store, &too_many, too_many.iter().map(|_| 0.0), wanted, Type::Real));
        assert!(
            !table.store_inputs(&mut [0.0; 3], &[0], [0.0].into_iter(), wanted, Type::Real),
            "a store of another length"
        );
    }
}
