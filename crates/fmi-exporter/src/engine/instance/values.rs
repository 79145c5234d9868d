//! An instance's values: the type and range checks of every value a host
//! gets or sets (the fast path of each, then the full path, which decides
//! and says why), the non-finite policy, and directional derivatives.

use super::*;

impl Instance {
    /// Looks up `vr` and checks that it is of the type the caller uses.
    /// On the hot path of every getter and setter: the refusal is out of line.
    #[inline]
    pub(super) fn lookup(
        &self,
        function: Function,
        vr: ValueReference,
        kind: Type,
    ) -> Result<&'static Variable, Status> {
        match self.spec.variable(vr) {
            Some(variable) if variable.kind == kind => Ok(variable),
            found => Err(self.refuse_lookup(function, vr, kind, found)),
        }
    }

    #[cold]
    #[inline(never)]
    pub(super) fn refuse_lookup(
        &self,
        function: Function,
        vr: ValueReference,
        kind: Type,
        found: Option<&Variable>,
    ) -> Status {
        let message = match found {
            // A standard that declares the independent variable `time`
            // numbers it after the declared ones (FMI 3.0).
            None if self.standard.time_after_declared_variables => format!(
                "value reference {vr} does not exist in {} (valid: 0 to {}, and {} for time)",
                self.spec.name,
                self.spec.variables.len().saturating_sub(1),
                self.spec.variables.len()
            ),
            None => format!(
                "value reference {vr} does not exist in {} (valid: 0 to {})",
                self.spec.name,
                self.spec.variables.len().saturating_sub(1)
            ),
            Some(variable) => {
                format!(
                    "value reference {vr} ({}) is of type {}, not {}",
                    variable.name,
                    variable.kind.name(),
                    kind.name()
                )
            }
        };
        self.error(function, &message)
    }

    /// Brings every computed value up to date, the state derivatives too.
    #[inline]
    pub(super) fn refresh_outputs(&mut self) {
        if self.outputs_stale || self.derivatives_stale {
            self.compute_outputs();
        }
    }

    /// Marks the state derivatives (if the model has any) as to be computed
    /// before one is read.
    #[inline]
    pub(super) fn derivatives_changed(&mut self) {
        self.derivatives_stale = !self.continuous_states.is_empty();
    }

    /// The body of [`Self::refresh_outputs`], out of line so that a call
    /// with the outputs up to date costs only the test.
    #[inline(never)]
    pub(super) fn compute_outputs(&mut self) {
        if self.state == InstanceState::InitializationMode {
            self.spec.start_state_outputs(&mut self.values);
        }
        self.model.get().update_outputs(&mut self.values, self.time);
        self.forward_model_log();
        self.outputs_stale = false;
        self.derivatives_stale = false;
        self.non_finite = self.first_non_finite();
    }

    /// The common case of a getter, with nothing but its checks: `function`
    /// allowed, calls not traced, the outputs up to date and finite, and
    /// `vrs` naming variables of type `T` but no state derivative; then
    /// reads them into `out` (of the same length) as [`Self::get`] does and
    /// returns true. Otherwise returns false having done nothing, and the
    /// caller takes [`Self::get`], which decides and says why. The C API
    /// runs this outside its unwinding guard: it calls no model code, and
    /// nothing in it can panic.
    #[inline(always)]
    pub fn read_fast_path<T: HostValue>(&self, function: Function, vrs: &[ValueReference], out: &mut [T::C]) -> bool {
        let ready = self.allows(function) && !self.tracing() && !self.outputs_stale && self.non_finite.is_none();
        match self.access.readable(vrs, T::KIND) {
            Some(flags) if ready && flags & access::DERIVATIVE == 0 => {
                self.copy_out::<T>(vrs, out);
                true
            }
            _ => false,
        }
    }

    /// Copies the values of `vrs`, which [`AccessTable::readable`] has
    /// found, into `out`.
    #[inline(always)]
    pub(super) fn copy_out<T: HostValue>(&self, vrs: &[ValueReference], out: &mut [T::C]) {
        let values = self.values.as_slice();
        debug_assert_eq!(values.len(), self.access.variable_count());
        for (slot, &vr) in out.iter_mut().zip(vrs) {
            // SAFETY: `readable` found every vr in the table, which has an
            // entry for each value of the store (both are made from the
            // declaration, and the store never changes length).
            *slot = T::from_store(unsafe { *values.get_unchecked(vr as usize) });
        }
    }

    /// Reads the values of `vrs` into `out` (of the same length).
    #[inline(always)]
    pub fn get<T: HostValue>(&mut self, function: Function, vrs: &[ValueReference], out: &mut [T::C]) -> Status {
        // All references are checked before anything is written.
        let Some(flags) = self.access.readable(vrs, T::KIND) else {
            return self.refuse_get(function, vrs, T::KIND);
        };
        // The state derivatives are computed only when one is asked for.
        let derivative_asked = flags & access::DERIVATIVE != 0;
        if !vrs.is_empty() && (self.outputs_stale || (derivative_asked && self.derivatives_stale)) {
            self.compute_outputs();
        }
        // No output is handed out while one is not finite: it is either
        // asked for, or the others were computed along with it.
        if let Some(vr) = self.non_finite
            && !vrs.is_empty()
        {
            return self.refuse_non_finite(function, vr);
        }
        let values = self.values.as_slice();
        // A state derivative is checked only when asked for (see
        // `ComputedValues`); every other value is finite here.
        if derivative_asked && let Some(&vr) = vrs.iter().find(|&&vr| !values[vr as usize].is_finite()) {
            return self.refuse_non_finite(function, vr);
        }
        self.copy_out::<T>(vrs, out);
        Status::OK
    }

    /// Why [`AccessTable::readable`] refused `vrs`: the first of them that
    /// is no variable of type `kind`.
    #[cold]
    #[inline(never)]
    pub(super) fn refuse_get(&self, function: Function, vrs: &[ValueReference], kind: Type) -> Status {
        vrs.iter().find_map(|&vr| self.lookup(function, vr, kind).err()).unwrap_or(Status::Error)
    }

    /// The first variable in the store that is not finite, if any. Inputs
    /// and parameters are checked when set, so this finds a computed output
    /// that the model could not compute (absurd inputs or parameters).
    #[inline]
    pub(super) fn first_non_finite(&self) -> Option<ValueReference> {
        self.computed.first_non_finite(self.values.as_slice())
    }

    /// Why `vr` could not be computed: its value and what it was computed
    /// from (the inputs, largest first, or the time and the parameters).
    #[cold]
    #[inline(never)]
    pub(super) fn non_finite_reason(&self, vr: ValueReference) -> String {
        let values = self.values.as_slice();
        let name = self.spec.variable(vr).map_or("?", |v| v.name);
        let mut inputs: Vec<(&str, f64)> = self
            .spec
            .variables
            .iter()
            .filter(|v| v.causality == Causality::Input)
            .map(|v| (v.name, values[v.value_reference as usize]))
            .collect();
        let source = if inputs.is_empty() {
            format!("at t = {} from the parameters", number_text::compact(self.time))
        } else {
            inputs.sort_by(|a, b| b.1.abs().total_cmp(&a.1.abs()));
            let listed: Vec<String> =
                inputs.iter().map(|(n, v)| format!("{n} = {}", number_text::compact(*v))).collect();
            format!("from the inputs {} (largest first)", listed.join(", "))
        };
        format!(
            "{name} cannot be computed {source}: it came out as {}; these values are beyond what the model \
             can compute, so set smaller ones",
            number_text::compact(values[vr as usize])
        )
    }

    #[cold]
    #[inline(never)]
    pub(super) fn refuse_non_finite(&self, function: Function, vr: ValueReference) -> Status {
        self.error(function, &format!("{}; nothing was read", self.non_finite_reason(vr)))
    }

    /// Whether a host may name `variable` as a known of
    /// `fmi2GetDirectionalDerivative`: an input, a continuous state, or a
    /// parameter the model differentiates with respect to.
    pub(super) fn is_known(&self, variable: &Variable) -> bool {
        variable.causality == Causality::Input
            || self.is_state(variable)
            || (variable.causality == Causality::Parameter
                && self.model.declared().differentiable_parameters().contains(&variable.value_reference))
    }

    /// Whether `variable` is a continuous state (a derivative names it).
    pub(super) fn is_state(&self, variable: &Variable) -> bool {
        self.spec.variables.iter().any(|d| d.derivative_of == Some(variable.name))
    }

    /// Whether a host may name `variable` as an unknown: an output, or the
    /// derivative of a state.
    pub(super) fn is_unknown(&self, variable: &Variable) -> bool {
        variable.causality == Causality::Output || variable.derivative_of.is_some()
    }

    /// The directional derivatives of the `unknowns` along the change
    /// `seed` (one per known) of the `knowns`, into `out` (one per unknown),
    /// at the current values. Every argument is checked before anything is
    /// computed; a refused call writes nothing.
    pub fn directional_derivative(
        &mut self,
        function: Function,
        unknowns: &[ValueReference],
        knowns: &[ValueReference],
        seed: &[f64],
        out: &mut [f64],
    ) -> Status {
        let knowns_text = || {
            let names: Vec<&str> = self
                .spec
                .variables
                .iter()
                .filter(|v| v.kind == Type::Real && self.is_known(v))
                .map(|v| v.name)
                .collect();
            if names.is_empty() { "none".to_string() } else { names.join(", ") }
        };
        for (i, &vr) in knowns.iter().enumerate() {
            let variable = match self.lookup(function, vr, Type::Real) {
                Ok(variable) => variable,
                Err(status) => return status,
            };
            if !self.is_known(variable) {
                return self.error(
                    function,
                    &format!(
                        "vKnown_ref[{i}] = {vr} ({}) is not an input, a continuous state or a parameter {} is \
                         differentiated with respect to (knowns: {})",
                        variable.name,
                        self.spec.name,
                        knowns_text()
                    ),
                );
            }
            if knowns[..i].contains(&vr) {
                return self.error(function, &format!("vKnown_ref[{i}] = {vr} ({}) is listed twice", variable.name));
            }
            if !seed[i].is_finite() {
                return self.error(
                    function,
                    &format!("dvKnown[{i}] = {} (for {}) is not finite", number_text::compact(seed[i]), variable.name),
                );
            }
        }
        for (i, &vr) in unknowns.iter().enumerate() {
            let variable = match self.lookup(function, vr, Type::Real) {
                Ok(variable) => variable,
                Err(status) => return status,
            };
            if !self.is_unknown(variable) {
                let unknowns: Vec<&str> =
                    self.spec.variables.iter().filter(|v| self.is_unknown(v)).map(|v| v.name).collect();
                return self.error(
                    function,
                    &format!(
                        "vUnknown_ref[{i}] = {vr} ({}) is not an output or the derivative of a state (unknowns: {})",
                        variable.name,
                        unknowns.join(", ")
                    ),
                );
            }
        }
        if unknowns.is_empty() {
            return Status::OK;
        }
        self.refresh_outputs();
        if let Some(vr) = self.non_finite {
            return self.refuse_non_finite(function, vr);
        }
        let count = self.spec.variables.len();
        let mut direction = Values::from_slice(&vec![0.0; count]);
        for (&vr, &dv) in knowns.iter().zip(seed) {
            direction.as_mut_slice()[vr as usize] = dv;
        }
        let mut tangent = Values::from_slice(&vec![0.0; count]);
        if let Err(message) = self.model.get().directional_derivative(&self.values, self.time, &direction, &mut tangent)
        {
            return self.error(function, &message);
        }
        self.forward_model_log();
        let tangent = tangent.as_slice();
        if let Some(&vr) = unknowns.iter().find(|&&vr| !tangent[vr as usize].is_finite()) {
            let name = self.spec.variable(vr).map_or("?", |v| v.name);
            return self.error(
                function,
                &format!(
                    "the derivative of {name} came out as {}: the seeds or the current values are beyond what \
                     the model can differentiate",
                    number_text::compact(tangent[vr as usize])
                ),
            );
        }
        for (slot, &vr) in out.iter_mut().zip(unknowns) {
            *slot = tangent[vr as usize];
        }
        Status::OK
    }

    /// Why [`AccessTable::settable`] refused `incoming` for `vrs`: the
    /// checks of [`Self::set`] in full, on the declarations, up to the
    /// first value that fails one, for the message.
    #[cold]
    #[inline(never)]
    pub(super) fn refuse_set<T: HostValue>(
        &self,
        function: Function,
        vrs: &[ValueReference],
        incoming: &[T::C],
    ) -> Status {
        for (&vr, &value) in vrs.iter().zip(incoming) {
            let value = T::to_store(value);
            let variable = match self.lookup(function, vr, T::KIND) {
                Ok(variable) => variable,
                Err(status) => return status,
            };
            if !access::settable_in(variable, self.state) {
                return self.refuse_setting(function, variable);
            }
            if let Err(reason) = variable.check(value) {
                return self.error(function, &format!("{reason}; the value was not applied"));
            }
        }
        self.error(function, "the values were refused")
    }

    #[cold]
    #[inline(never)]
    pub(super) fn refuse_setting(&self, function: Function, variable: &Variable) -> Status {
        let reason = if let Some(parameter) = variable.initial_value_from {
            format!(
                "{} is computed by the model and cannot be set; its initial value is the parameter {parameter}",
                variable.name
            )
        } else if variable.initial == Some(Initial::Calculated) {
            format!("{} is computed by the model and cannot be set", variable.name)
        } else if variable.variability == Variability::Tunable && self.state == InstanceState::ContinuousTimeMode {
            format!(
                "{} is a tunable parameter, which can be set in event mode ({}) but not in continuous-time mode",
                variable.name,
                self.function_name(Function::EnterEventMode)
            )
        } else {
            let state = self.standard().state(self.state);
            format!("{} can only be set before initialization ends (state is {state})", variable.name)
        };
        self.error(function, &reason)
    }

    /// The common case of a setter, with nothing but its checks: `function`
    /// allowed, calls not traced, and `vrs` naming no parameter but
    /// variables of type `T` that a host may set now to the values beside
    /// them in `incoming` (of the same length); then stores them as
    /// [`Self::set`] does and returns true. Otherwise returns false having
    /// done nothing, and the caller takes [`Self::set`], which decides and
    /// says why. The C API runs this outside its unwinding guard: it calls
    /// no model code (the model hears of the inputs at its next call, see
    /// `ModelSlot`), and nothing in it can panic.
    #[inline(always)]
    pub fn write_fast_path<T: HostValue>(
        &mut self,
        function: Function,
        vrs: &[ValueReference],
        incoming: &[T::C],
    ) -> bool {
        if !self.allows(function) || self.tracing() {
            return false;
        }
        let wanted = access::state_bit(self.state) | access::kind_bit(T::KIND);
        let as_stored = incoming.iter().map(|&value| T::to_store(value));
        let stored = self.access.store_inputs(self.values.as_mut_slice(), vrs, as_stored, wanted, T::KIND);
        if stored && !vrs.is_empty() {
            self.note_set(access::INPUT);
        }
        stored
    }

    /// Stores `incoming` (of the same length as `vrs`) after checking all.
    #[inline(always)]
    pub fn set<T: HostValue>(&mut self, function: Function, vrs: &[ValueReference], incoming: &[T::C]) -> Status {
        let wanted = access::state_bit(self.state) | access::kind_bit(T::KIND);
        // Every value is checked before any is stored: a refused call
        // changes nothing.
        let as_stored = incoming.iter().map(|&value| T::to_store(value));
        let Some(flags) = self.access.settable(vrs, as_stored, wanted, T::KIND) else {
            return self.refuse_set::<T>(function, vrs, incoming);
        };
        let parameter_changed = flags & access::PARAMETER != 0;
        // Parameters set after initialization are checked together at once;
        // before that, only when initialization mode is left.
        let check_now =
            parameter_changed && matches!(self.state, InstanceState::StepComplete | InstanceState::EventMode);
        let previous = check_now.then(|| self.values.clone());
        self.store::<T>(vrs, incoming);
        if let Some(previous) = previous
            && let Err(message) = self.model.get().validate(&self.values)
        {
            self.values = previous;
            return self.error(function, &format!("{message}; the change was not applied"));
        }
        if parameter_changed {
            self.model.get().parameters_changed(&self.values);
        }
        self.note_set(flags);
        Status::OK
    }

    /// Stores `incoming` for `vrs`, which [`AccessTable::settable`] has
    /// found.
    #[inline(always)]
    pub(super) fn store<T: HostValue>(&mut self, vrs: &[ValueReference], incoming: &[T::C]) {
        let values = self.values.as_mut_slice();
        debug_assert_eq!(values.len(), self.access.variable_count());
        for (&vr, &value) in vrs.iter().zip(incoming) {
            // SAFETY: `settable` found every vr in the table, which has an
            // entry for each value of the store (both are made from the
            // declaration, and the store never changes length).
            unsafe { *values.get_unchecked_mut(vr as usize) = T::to_store(value) };
        }
    }

    /// What a stored set of values with the [`AccessTable`] flags `flags`
    /// makes stale, and the model to be told of new inputs.
    #[inline(always)]
    pub(super) fn note_set(&mut self, flags: u32) {
        let (parameter_changed, input_set) = (flags & access::PARAMETER != 0, flags & access::INPUT != 0);
        if input_set {
            self.model.inputs_set = true;
            self.derivatives_changed();
        }
        if parameter_changed || (input_set && self.inputs_feed_through) {
            self.outputs_stale = true;
        }
    }
}
