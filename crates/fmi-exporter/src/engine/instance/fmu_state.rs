//! An instance's FMU states: saving, checking and restoring a snapshot, and
//! the handles the host holds.

use super::*;

impl Instance {
    pub fn last_successful_time(&self) -> f64 {
        self.last_successful_time
    }

    /// The instance's complete state in the serialized snapshot format.
    pub fn save(&mut self) -> Vec<u8> {
        let mut model_state = Vec::new();
        self.model.get().save_state(&mut model_state);
        let snapshot = InstanceSnapshot {
            state: self.state,
            time: self.time,
            last_successful_time: self.last_successful_time,
            outputs_stale: self.outputs_stale,
            values: self.values.as_slice().to_vec(),
            model_state,
        };
        snapshot::encode(self.spec.name, &self.guid, &snapshot)
    }

    /// Checks that `bytes` are a snapshot this instance can restore,
    /// returning the decoded snapshot and the model it describes. Beyond the
    /// format (`snapshot::decode`), what the bytes say must be something
    /// this instance could have saved: a state in which `fmi2GetFMUstate`
    /// is allowed (no other state could be left again: from *step in
    /// progress* not even `fmi2FreeInstance` is allowed), every value a host
    /// can set and every state output valid for its variable (other computed outputs may be anything,
    /// NaN included: a law fed absurd inputs computes NaN, and its state
    /// must still restore), and, once initialization is over, the
    /// parameters valid together. Only a host that forges bytes with a
    /// correct checksum can fail these checks.
    pub fn check_snapshot(&self, bytes: &[u8]) -> Result<(InstanceSnapshot, Box<dyn Model>), String> {
        let snapshot = snapshot::decode(bytes, self.spec.name, &self.guid, self.spec.variables.len())?;
        if !self.standard.states.allows(Function::GetFMUstate, snapshot.state) {
            return Err(format!(
                "the FMU state is in state {}, in which no FMU state can be saved",
                self.standard().state(snapshot.state)
            ));
        }
        let values = Values::from_slice(&snapshot.values);
        for (variable, &value) in self.spec.variables.iter().zip(values.as_slice()) {
            let settable = matches!(variable.causality, Causality::Input | Causality::Parameter)
                || variable.initial == Some(Initial::Exact);
            // A state output always holds a valid state: steps that would
            // leave the finite numbers are discarded.
            if settable || variable.initial_value_from.is_some() {
                variable.check(value).map_err(|reason| format!("the FMU state holds an invalid value: {reason}"))?;
            }
        }
        if let Some(interface) = snapshot.state.interface()
            && interface != self.interface
        {
            return Err(format!(
                "the FMU state is in state {} of {}, and this instance was made for {}",
                self.standard().state(snapshot.state),
                interface.name(),
                self.interface.name()
            ));
        }
        let mut model = fresh_model(self.spec, self.interface);
        if !matches!(snapshot.state, InstanceState::Instantiated | InstanceState::InitializationMode) {
            model.validate(&values).map_err(|reason| format!("the FMU state holds invalid parameters: {reason}"))?;
        }
        model.restore_state(&snapshot.model_state)?;
        Ok((snapshot, model))
    }

    /// Keeps `bytes` as an FMU state of this instance: in `existing` if the
    /// host passes one of ours back (the standard allows reusing it), else
    /// in a new one. Returns the handle, or `None` if `existing` is neither
    /// NULL nor one of this instance's FMU states.
    pub fn keep_fmu_state(&mut self, existing: *mut c_void, bytes: Vec<u8>) -> Option<*mut c_void> {
        if existing.is_null() {
            let mut state = Box::new(FmuState { bytes });
            let handle = &mut *state as *mut FmuState as *mut c_void;
            self.fmu_states.push(state);
            return Some(handle);
        }
        let index = self.fmu_state_index(existing)?;
        self.fmu_states[index].bytes = bytes;
        Some(existing)
    }

    pub(super) fn fmu_state_index(&self, handle: *const c_void) -> Option<usize> {
        self.fmu_states.iter().position(|state| std::ptr::eq(&**state as *const FmuState as *const c_void, handle))
    }

    /// The FMU state behind `handle` if it is one of this instance's.
    pub fn fmu_state(&self, handle: *const c_void) -> Option<&FmuState> {
        self.fmu_state_index(handle).map(|index| &*self.fmu_states[index])
    }

    /// Frees one of this instance's FMU states; false if `handle` is not one.
    pub fn free_fmu_state(&mut self, handle: *const c_void) -> bool {
        match self.fmu_state_index(handle) {
            Some(index) => {
                self.fmu_states.swap_remove(index);
                true
            }
            None => false,
        }
    }

    /// How many FMU states this instance holds for the host.
    pub fn live_fmu_states(&self) -> usize {
        self.fmu_states.len()
    }

    /// Restores a snapshot; on error the instance is unchanged.
    pub fn restore(&mut self, function: Function, bytes: &[u8]) -> Status {
        match self.check_snapshot(bytes) {
            Ok((snapshot, model)) => {
                self.state = snapshot.state;
                self.time = snapshot.time;
                self.last_successful_time = snapshot.last_successful_time;
                self.outputs_stale = snapshot.outputs_stale;
                // Not in the snapshot: computed again when asked for.
                self.derivatives_changed();
                self.values.as_mut_slice().copy_from_slice(&snapshot.values);
                self.non_finite = self.first_non_finite();
                self.install(model);
                Status::OK
            }
            Err(message) => self.error(function, &format!("{message}; the instance was left as it was")),
        }
    }
}
