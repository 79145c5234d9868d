//! The Model Exchange work of an instance (FMI 2.0.4, chapter 3): the host
//! integrates the continuous states with its own solver, setting time and
//! states and reading derivatives, and calls in event mode for the model's
//! discrete changes. The states are the variables that a `derivative_of`
//! variable names (`ModelSpec::continuous_states`), so the state vector,
//! its derivatives and its nominals all come from the one declaration.
//!
//! The checks follow co-simulation's error policy: a refused call changes
//! nothing and says why through the logger.

use super::*;

/// What `fmi2NewDiscreteStates` found: the model's next time event.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DiscreteStatesUpdate {
    pub next_event_time: Option<f64>,
}

impl Instance {
    /// The number of continuous states (nx of the ME functions).
    pub fn continuous_state_count(&self) -> usize {
        self.continuous_states.len()
    }

    /// Refuses an array of `n` elements where the model has `expected`.
    #[cold]
    #[inline(never)]
    fn refuse_count(&self, function: Function, argument: &str, n: usize, expected: usize, what: &str) -> Status {
        self.error(
            function,
            &format!("{argument} = {n}, but {} has {expected} {what}; nothing was done", self.spec.name),
        )
    }

    /// Checks nx against the model's number of continuous states.
    pub fn check_state_count(&self, function: Function, nx: usize) -> Result<(), Status> {
        let expected = self.continuous_states.len();
        if nx == expected { Ok(()) } else { Err(self.refuse_count(function, "nx", nx, expected, "continuous states")) }
    }

    /// Checks ni against the number of event indicators: this exporter's
    /// models have none (`numberOfEventIndicators="0"`); their events are
    /// time events.
    pub fn check_event_indicator_count(&self, function: Function, ni: usize) -> Result<(), Status> {
        if ni == 0 { Ok(()) } else { Err(self.refuse_count(function, "ni", ni, 0, "event indicators")) }
    }

    pub fn enter_event_mode(&mut self) -> Status {
        self.state = InstanceState::EventMode;
        Status::OK
    }

    pub fn enter_continuous_time_mode(&mut self) -> Status {
        self.state = InstanceState::ContinuousTimeMode;
        Status::OK
    }

    /// Event mode: the model takes its discrete changes at the current time
    /// (a sample of its inputs) and names its next time event. One call
    /// settles them all, so no further iteration is needed.
    pub fn new_discrete_states(&mut self) -> DiscreteStatesUpdate {
        // What the change starts from is what the host could have read.
        self.refresh_outputs();
        let next_event_time = self.model.get().update_discrete_states(&mut self.values, self.time);
        self.forward_model_log();
        self.outputs_stale = true;
        DiscreteStatesUpdate { next_event_time }
    }

    /// Sets the independent variable. Any finite time is accepted: an
    /// integrator may go back within its step, and a variable-step one
    /// (CVODE in fmpy) evaluates the model a little past the stop time to
    /// interpolate back to it, so a declared stop time is not enforced here
    /// as `fmi2DoStep` does in co-simulation.
    pub fn set_time(&mut self, time: f64) -> Status {
        let function = Function::SetTime;
        if !time.is_finite() {
            return self.error(
                function,
                &format!("time {} is not finite; the time was not changed", number_text::compact(time)),
            );
        }
        if time != self.time {
            self.time = time;
            self.outputs_stale = true;
        }
        Status::OK
    }

    /// Sets the continuous states after checking every one (finite and in
    /// its variable's range): a refused call changes nothing.
    pub fn set_continuous_states(&mut self, x: &[f64]) -> Status {
        let function = Function::SetContinuousStates;
        if let Err(status) = self.check_state_count(function, x.len()) {
            return status;
        }
        for (i, (&(state, _), &value)) in self.continuous_states.iter().zip(x).enumerate() {
            let variable = &self.spec.variables[state as usize];
            if let Err(reason) = variable.check(value) {
                return self.error(function, &format!("x[{i}]: {reason}; no state was changed"));
            }
        }
        let values = self.values.as_mut_slice();
        for (&(state, _), &value) in self.continuous_states.iter().zip(x) {
            values[state as usize] = value;
        }
        self.non_finite = None;
        self.outputs_stale = true;
        Status::OK
    }

    /// Brings the value store up to date (in initialization mode the states
    /// come from their start parameters) for a read of `n` states or
    /// derivatives: refused if `n` is not the number of states or a
    /// computed value is not finite.
    fn prepare_state_read(&mut self, function: Function, n: usize) -> Result<(), Status> {
        self.check_state_count(function, n)?;
        self.refresh_outputs();
        match self.non_finite {
            Some(vr) => Err(self.refuse_non_finite(function, vr)),
            None => Ok(()),
        }
    }

    /// The continuous states, in the order of their derivatives.
    pub fn get_continuous_states(&mut self, function: Function, out: &mut [f64]) -> Status {
        if let Err(status) = self.prepare_state_read(function, out.len()) {
            return status;
        }
        let values = self.values.as_slice();
        for (slot, &(state, _)) in out.iter_mut().zip(self.continuous_states.iter()) {
            *slot = values[state as usize];
        }
        Status::OK
    }

    /// The state derivatives at the current time, states and inputs.
    pub fn get_derivatives(&mut self, function: Function, out: &mut [f64]) -> Status {
        if let Err(status) = self.prepare_state_read(function, out.len()) {
            return status;
        }
        let values = self.values.as_slice();
        if let Some(&(_, derivative)) = self.continuous_states.iter().find(|(_, d)| !values[*d as usize].is_finite()) {
            return self.refuse_non_finite(function, derivative);
        }
        for (slot, &(_, derivative)) in out.iter_mut().zip(self.continuous_states.iter()) {
            *slot = values[derivative as usize];
        }
        Status::OK
    }

    /// Each state's nominal value: its variable's `nominal`, else 1.
    pub fn get_nominals_of_continuous_states(&self, function: Function, out: &mut [f64]) -> Status {
        if let Err(status) = self.check_state_count(function, out.len()) {
            return status;
        }
        for (slot, &(state, _)) in out.iter_mut().zip(self.continuous_states.iter()) {
            *slot = self.spec.variables[state as usize].nominal.unwrap_or(1.0);
        }
        Status::OK
    }
}
