//! The Model Exchange functions of the host: their table ([`MeFunctions`],
//! part of [`Fmi`]) and the calls of an [`Fmu`] instantiated for Model
//! Exchange ([`Fmu::new_model_exchange`]), as a host with its own
//! integrator makes them.

use crate::{Fmi, Fmu, Log, check, spec};
use fmi_exporter::fmi2::types::*;

use std::ffi::CString;

pub type Transition = unsafe extern "C" fn(fmi2Component) -> fmi2Status;
pub type NewDiscreteStates = unsafe extern "C" fn(fmi2Component, *mut fmi2EventInfo) -> fmi2Status;
pub type CompletedIntegratorStep =
    unsafe extern "C" fn(fmi2Component, fmi2Boolean, *mut fmi2Boolean, *mut fmi2Boolean) -> fmi2Status;
pub type SetTime = unsafe extern "C" fn(fmi2Component, fmi2Real) -> fmi2Status;
pub type SetStates = unsafe extern "C" fn(fmi2Component, *const fmi2Real, usize) -> fmi2Status;
pub type GetStateSized = unsafe extern "C" fn(fmi2Component, *mut fmi2Real, usize) -> fmi2Status;

/// The ten Model Exchange functions as C function pointers.
pub struct MeFunctions {
    pub enter_event_mode: Transition,
    pub new_discrete_states: NewDiscreteStates,
    pub enter_continuous_time_mode: Transition,
    pub completed_integrator_step: CompletedIntegratorStep,
    pub set_time: SetTime,
    pub set_continuous_states: SetStates,
    pub get_event_indicators: GetStateSized,
    pub get_continuous_states: GetStateSized,
    pub get_derivatives: GetStateSized,
    pub get_nominals_of_continuous_states: GetStateSized,
}

impl MeFunctions {
    pub const LINKED: MeFunctions = {
        use fmi_exporter::fmi2::api;
        MeFunctions {
            enter_event_mode: api::fmi2EnterEventMode,
            new_discrete_states: api::fmi2NewDiscreteStates,
            enter_continuous_time_mode: api::fmi2EnterContinuousTimeMode,
            completed_integrator_step: api::fmi2CompletedIntegratorStep,
            set_time: api::fmi2SetTime,
            set_continuous_states: api::fmi2SetContinuousStates,
            get_event_indicators: api::fmi2GetEventIndicators,
            get_continuous_states: api::fmi2GetContinuousStates,
            get_derivatives: api::fmi2GetDerivatives,
            get_nominals_of_continuous_states: api::fmi2GetNominalsOfContinuousStates,
        }
    };

    /// # Safety
    /// As [`Fmi::loaded`].
    pub unsafe fn loaded(library: &libloading::Library) -> Result<Self, libloading::Error> {
        // SAFETY: the caller promises an FMI 2.0 binary, whose symbols of
        // these names have exactly these types (fmi2FunctionTypes.h).
        unsafe {
            Ok(MeFunctions {
                enter_event_mode: *library.get(b"fmi2EnterEventMode")?,
                new_discrete_states: *library.get(b"fmi2NewDiscreteStates")?,
                enter_continuous_time_mode: *library.get(b"fmi2EnterContinuousTimeMode")?,
                completed_integrator_step: *library.get(b"fmi2CompletedIntegratorStep")?,
                set_time: *library.get(b"fmi2SetTime")?,
                set_continuous_states: *library.get(b"fmi2SetContinuousStates")?,
                get_event_indicators: *library.get(b"fmi2GetEventIndicators")?,
                get_continuous_states: *library.get(b"fmi2GetContinuousStates")?,
                get_derivatives: *library.get(b"fmi2GetDerivatives")?,
                get_nominals_of_continuous_states: *library.get(b"fmi2GetNominalsOfContinuousStates")?,
            })
        }
    }
}

impl Fmu {
    /// A Model Exchange instance of `model` through the linked exports.
    pub fn new_model_exchange(model: &'static str) -> Self {
        Self::with_type(
            Fmi::linked(),
            spec(model),
            &CString::new("instance").unwrap(),
            Log::default(),
            fmi2ModelExchange,
        )
    }

    /// The number of continuous states, from the model's declaration.
    pub fn nx(&self) -> usize {
        self.spec.continuous_states().len()
    }

    pub fn enter_event_mode(&self) -> fmi2Status {
        // SAFETY: `c` is live.
        unsafe { (self.fmi.me.enter_event_mode)(self.c) }
    }

    pub fn enter_continuous_time_mode(&self) -> fmi2Status {
        // SAFETY: `c` is live.
        unsafe { (self.fmi.me.enter_continuous_time_mode)(self.c) }
    }

    /// fmi2NewDiscreteStates: the status and the next time event, if any.
    pub fn new_discrete_states(&self) -> (fmi2Status, Option<f64>) {
        let mut info = fmi2EventInfo {
            newDiscreteStatesNeeded: fmi2True,
            terminateSimulation: fmi2True,
            nominalsOfContinuousStatesChanged: fmi2True,
            valuesOfContinuousStatesChanged: fmi2True,
            nextEventTimeDefined: fmi2False,
            nextEventTime: 0.0,
        };
        // SAFETY: `c` is live and `info` writable.
        let status = unsafe { (self.fmi.me.new_discrete_states)(self.c, &mut info) };
        (status, (info.nextEventTimeDefined != fmi2False).then_some(info.nextEventTime))
    }

    pub fn set_time(&mut self, time: f64) -> fmi2Status {
        // SAFETY: `c` is live; a scalar argument.
        let status = unsafe { (self.fmi.me.set_time)(self.c, time) };
        if status == fmi2OK {
            self.time = time;
        }
        status
    }

    pub fn set_continuous_states(&self, x: &[f64]) -> fmi2Status {
        // SAFETY: `x` holds x.len() elements.
        unsafe { (self.fmi.me.set_continuous_states)(self.c, x.as_ptr(), x.len()) }
    }

    /// fmi2GetContinuousStates; panics unless fmi2OK.
    pub fn continuous_states(&self) -> Vec<f64> {
        let mut x = vec![0.0; self.nx()];
        // SAFETY: `x` holds nx writable elements.
        check(
            unsafe { (self.fmi.me.get_continuous_states)(self.c, x.as_mut_ptr(), x.len()) },
            "fmi2GetContinuousStates",
            self.model,
        );
        x
    }

    /// fmi2GetDerivatives; panics unless fmi2OK.
    pub fn derivatives(&self) -> Vec<f64> {
        let mut dx = vec![0.0; self.nx()];
        // SAFETY: `dx` holds nx writable elements.
        check(
            unsafe { (self.fmi.me.get_derivatives)(self.c, dx.as_mut_ptr(), dx.len()) },
            "fmi2GetDerivatives",
            self.model,
        );
        dx
    }

    /// fmi2CompletedIntegratorStep: the status and (enterEventMode, terminateSimulation).
    pub fn completed_integrator_step(&self) -> (fmi2Status, bool, bool) {
        let (mut event, mut terminate) = (fmi2True, fmi2True);
        // SAFETY: `c` is live, both flags writable.
        let status = unsafe { (self.fmi.me.completed_integrator_step)(self.c, fmi2True, &mut event, &mut terminate) };
        (status, event != fmi2False, terminate != fmi2False)
    }

    /// setupExperiment(start), initialization with `values`, exit, the
    /// event iteration at the start time and continuous-time mode: what a
    /// Model Exchange host does before it integrates. Returns the first
    /// time event.
    pub fn initialize_model_exchange(&mut self, start: f64, values: &[(&str, f64)]) -> Option<f64> {
        self.initialize(start, values);
        let (status, next) = self.new_discrete_states();
        assert_eq!(status, fmi2OK, "{:?}", self.log.all());
        assert_eq!(self.enter_continuous_time_mode(), fmi2OK, "{:?}", self.log.all());
        next
    }

    /// Explicit Euler from the host's time to `end` in steps of `h` (no
    /// event handling): the plainest Model Exchange integration.
    pub fn euler(&mut self, end: f64, h: f64) {
        let mut x = self.continuous_states();
        while self.time < end - 1e-12 {
            let dx = self.derivatives();
            for (xi, dxi) in x.iter_mut().zip(dx) {
                *xi += h * dxi;
            }
            assert_eq!(self.set_time(self.time + h), fmi2OK);
            assert_eq!(self.set_continuous_states(&x), fmi2OK, "{:?}", self.log.all());
            assert_eq!(self.completed_integrator_step().0, fmi2OK);
        }
    }
}
