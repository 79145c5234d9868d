//! An instance's co-simulation step and what a discarded step leaves.

use super::*;

impl Instance {
    #[inline(always)]
    pub fn do_step(&mut self, current_communication_point: f64, step: f64) -> Status {
        let end = current_communication_point + step;
        // Comparisons that NaN and the infinities fail (the time is finite).
        let valid = step > 0.0
            && step <= f64::MAX
            && (current_communication_point - self.time).abs() <= time_tolerance(self.time)
            && self.stop_time.is_none_or(|stop| end <= stop + time_tolerance(stop));
        if !valid {
            return self.refuse_step(current_communication_point, step);
        }
        // Bring feedthrough outputs up to date so that what the step starts
        // from is what the host could have read (the state derivatives are
        // not part of that: the step computes its own).
        if self.outputs_stale {
            self.compute_outputs();
        }
        self.computed.keep(self.values.as_slice());
        // A step refused before it ran, or by the model (which then changed
        // nothing), leaves the model as it was; one the model completed but
        // whose results are not finite may have moved the model's own state.
        let outcome = match self.non_finite {
            Some(vr) => Err((self.non_finite_reason(vr), ModelAfterDiscard::Unchanged)),
            None => match self.model.get().do_step(&mut self.values, current_communication_point, step) {
                Err(message) => Err((message, ModelAfterDiscard::Unchanged)),
                Ok(()) => {
                    self.forward_model_log();
                    // What the step computed must be finite too.
                    self.first_non_finite()
                        .map_or(Ok(()), |vr| Err((self.non_finite_reason(vr), ModelAfterDiscard::MayHaveMoved)))
                }
            },
        };
        match outcome {
            Ok(()) => {
                self.time = current_communication_point + step;
                self.last_successful_time = self.time;
                // The store was just found finite.
                self.non_finite = None;
                self.outputs_stale = !self.outputs_current_after_step;
                self.derivatives_changed();
                Status::OK
            }
            Err((message, model)) => self.discard_step(current_communication_point, step, &message, model),
        }
    }

    /// Why [`Self::do_step`] refuses its arguments (out of line: the step's
    /// checks are on the hot path, the messages are not).
    #[cold]
    #[inline(never)]
    pub(super) fn refuse_step(&self, current_communication_point: f64, step: f64) -> Status {
        let function = Function::DoStep;
        if !(step > 0.0 && step.is_finite()) {
            return self.error(
                function,
                &format!("communicationStepSize {} must be positive and finite", number_text::compact(step)),
            );
        }
        let end = current_communication_point + step;
        match self.stop_time {
            _ if !current_communication_point.is_finite()
                || (current_communication_point - self.time).abs() > time_tolerance(self.time) =>
            {
                self.error(
                    function,
                    &format!(
                        "currentCommunicationPoint {} is not the instance's time {}",
                        number_text::compact(current_communication_point),
                        number_text::compact(self.time)
                    ),
                )
            }
            Some(stop) => self.error(
                function,
                &format!(
                    "the step would end at {}, after the stopTime {} declared in {}",
                    number_text::compact(end),
                    number_text::compact(stop),
                    self.function_name(Function::SetupExperiment)
                ),
            ),
            None => self.error(function, "the step was refused"),
        }
    }

    /// A step that did not happen: the values the model computes are put
    /// back. FMI 2.0 then enters step failed (`fmi2Discard`). FMI 3.0's
    /// `fmi3Discard` says the FMU is as it was before the call and the
    /// computation may go on, so an FMI 3.0 instance stays in Step Mode,
    /// where a host may step again (shorter, or with other inputs); but
    /// if the model had completed the step, its own state may have moved on
    /// and the instance is not as before: `fmi3Error`, and step failed until
    /// an FMU state is restored or the instance reset.
    #[cold]
    #[inline(never)]
    pub(super) fn discard_step(&mut self, from: f64, step: f64, reason: &str, model: ModelAfterDiscard) -> Status {
        self.computed.put_back(self.values.as_mut_slice());
        self.derivatives_changed();
        let (from, step, kept) =
            (number_text::compact(from), number_text::compact(step), number_text::compact(self.time));
        let [do_step, set_fmu_state, reset] =
            [Function::DoStep, Function::SetFMUstate, Function::Reset].map(|f| self.function_name(f));
        if self.standard.discarded_step_stays_in_step_mode {
            if model == ModelAfterDiscard::Unchanged {
                self.log(
                    Status::Discard,
                    LogCategory::Discard,
                    &format!(
                        "{do_step}: step from t = {from} by {step} discarded: {reason}; the instance is as it was \
                         at t = {kept}: step again from there (a shorter step, other inputs), restore an earlier \
                         FMU state with {set_fmu_state}, or start again with {reset}"
                    ),
                );
                return Status::Discard;
            }
            self.state = InstanceState::StepFailed;
            return self.error(
                Function::DoStep,
                &format!(
                    "the step from t = {from} by {step} failed: {reason}; the values at t = {kept} are kept, but \
                     the model had completed the step and may not be as it was: restore an earlier FMU state \
                     with {set_fmu_state}, or start again with {reset}"
                ),
            );
        }
        self.state = InstanceState::StepFailed;
        self.log(
            Status::Discard,
            LogCategory::Discard,
            &format!(
                "{do_step}: step from t = {from} by {step} discarded: {reason}; the values at t = {kept} are \
                 kept. To go on, restore an earlier FMU state with {set_fmu_state}, or start again with {reset}"
            ),
        );
        Status::Discard
    }
}
