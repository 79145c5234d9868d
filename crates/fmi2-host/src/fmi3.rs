//! The FMI 3.0 counterpart of [`crate::Fmu`]: one instance of the linked
//! `fmi3*` exports with its own [`Log`] (FMI 3.0's logger is not variadic,
//! so it is a plain Rust function), driven as an FMI 3.0 host drives it.

use crate::{Log, Record, spec};
use fmi_exporter::ModelSpec;
use fmi_exporter::fmi3::api::*;
use fmi_exporter::fmi3::types::*;
use fmi_exporter::fmi3::xml;
use std::ffi::{CStr, CString, c_char};
use std::ptr;

pub use fmi_exporter::fmi2::types::fmi2Status as fmi3Status;
use fmi_exporter::fmi3::types::fmi3OK;

fn text(p: *const c_char) -> String {
    if p.is_null() {
        return "<NULL>".into();
    }
    // SAFETY: non-NULL strings the FMU passes are NUL-terminated (FMI 3.0, 2.3.1).
    unsafe { CStr::from_ptr(p) }.to_string_lossy().into_owned()
}

/// The FMI 3.0 logger: appends to the [`Log`] the environment points to.
///
/// # Safety
/// `environment` must point to a live [`Log`]; the strings must be NULL or
/// NUL-terminated (what an FMU passes to the logger).
pub unsafe extern "C" fn record_message3(
    environment: fmi3InstanceEnvironment,
    status: fmi3Status,
    category: fmi3String,
    message: fmi3String,
) {
    // SAFETY: every environment handed to an instance here is a live `Log`.
    let log = unsafe { &*(environment as *const Log) };
    let record = Record { status, category: text(category), message: text(message), instance_name: String::new() };
    if log.echo {
        eprintln!("{} ({:?}): {}", record.category, record.status, record.message);
    }
    log.records.lock().unwrap().push(record);
}

/// The instantiation token of `spec`, as the exporter computes it.
pub fn instantiation_token(spec: &ModelSpec) -> CString {
    CString::new(xml::instantiation_token(spec)).unwrap()
}

/// An FMI 3.0 instance (co-simulation or Model Exchange); freed on drop.
pub struct Fmu3 {
    pub c: fmi3Instance,
    pub spec: &'static ModelSpec,
    pub model: &'static str,
    pub log: Box<Log>,
    pub model_exchange: bool,
    /// The host's time.
    pub time: f64,
}

impl Fmu3 {
    /// A co-simulation instance of `model`, logging off.
    pub fn co_simulation(model: &'static str) -> Self {
        Self::new(model, false)
    }

    /// A Model Exchange instance of `model`, logging off.
    pub fn model_exchange(model: &'static str) -> Self {
        Self::new(model, true)
    }

    fn new(model: &'static str, model_exchange: bool) -> Self {
        let spec = spec(model);
        let log = Box::new(Log::default());
        let token = instantiation_token(spec);
        let environment = &*log as *const Log as fmi3InstanceEnvironment;
        // SAFETY: every pointer is valid for the call; the environment (the
        // boxed log) lives as long as the instance.
        let c = unsafe {
            if model_exchange {
                fmi3InstantiateModelExchange(
                    c"instance".as_ptr(),
                    token.as_ptr(),
                    ptr::null(),
                    false,
                    false,
                    environment,
                    Some(record_message3),
                )
            } else {
                fmi3InstantiateCoSimulation(
                    c"instance".as_ptr(),
                    token.as_ptr(),
                    ptr::null(),
                    false,
                    false,
                    false,
                    false,
                    ptr::null(),
                    0,
                    environment,
                    Some(record_message3),
                    None,
                )
            }
        };
        assert!(!c.is_null(), "instantiation of {model} returned NULL: {:?}", log.all());
        Fmu3 { c, spec, model, log, model_exchange, time: 0.0 }
    }

    pub fn vr(&self, name: &str) -> u32 {
        crate::vr(self.spec, name)
    }

    /// The value reference of the independent variable `time`.
    pub fn time_vr(&self) -> u32 {
        xml::time_value_reference(self.spec)
    }

    /// The FMI 3.0 name of the instance's state, as the exporter's test
    /// accessor reads it (its step complete is FMI 3.0's Step Mode).
    pub fn state(&self) -> &'static str {
        fmi3_state_name(self.view().state.name())
    }

    /// The instance as the exporter's test accessor shows it.
    pub fn view(&self) -> fmi_exporter::testing::InstanceView {
        assert!(!self.c.is_null(), "instance already freed");
        // SAFETY: `c` is a live instance an instantiation returned.
        unsafe { fmi_exporter::testing::inspect(self.c) }.expect("an instance of the linked exports")
    }

    pub fn enter_initialization_mode(&self, start: f64) -> fmi3Status {
        // SAFETY: `c` is live; scalar arguments only.
        unsafe { fmi3EnterInitializationMode(self.c, false, 0.0, start, false, 0.0) }
    }

    /// Enters and leaves initialization mode with `values` set in it, and
    /// for Model Exchange goes on into Continuous-Time Mode.
    pub fn initialize(&mut self, start: f64, values: &[(&str, f64)]) {
        assert_eq!(self.enter_initialization_mode(start), fmi3OK, "{:?}", self.log.all());
        assert_eq!(self.set_float64(values), fmi3OK, "{:?}", self.log.all());
        // SAFETY: `c` is live.
        assert_eq!(unsafe { fmi3ExitInitializationMode(self.c) }, fmi3OK, "{:?}", self.log.all());
        self.time = start;
        if self.model_exchange {
            assert_eq!(self.update_discrete_states(), fmi3OK, "{:?}", self.log.all());
            // SAFETY: `c` is live.
            assert_eq!(unsafe { fmi3EnterContinuousTimeMode(self.c) }, fmi3OK, "{:?}", self.log.all());
        }
    }

    /// fmi3UpdateDiscreteStates with every output written into locals.
    pub fn update_discrete_states(&self) -> fmi3Status {
        let (mut a, mut b, mut c, mut d, mut e, mut next) = (false, false, false, false, false, 0.0);
        // SAFETY: every pointer is to a live local.
        unsafe { fmi3UpdateDiscreteStates(self.c, &mut a, &mut b, &mut c, &mut d, &mut e, &mut next) }
    }

    /// fmi3SetFloat64 by name.
    pub fn set_float64(&self, values: &[(&str, f64)]) -> fmi3Status {
        let vrs: Vec<u32> = values.iter().map(|(n, _)| self.vr(n)).collect();
        let vals: Vec<f64> = values.iter().map(|(_, v)| *v).collect();
        // SAFETY: both arrays hold vrs.len() elements.
        unsafe { fmi3SetFloat64(self.c, vrs.as_ptr(), vrs.len(), vals.as_ptr(), vals.len()) }
    }

    /// Every Float64 variable's value (and `time`), by value reference.
    pub fn all_float64(&self) -> Vec<f64> {
        let mut vrs = crate::vrs_of_type(self.spec, fmi_exporter::Type::Real);
        vrs.push(self.time_vr());
        let mut out = vec![0.0; vrs.len()];
        // SAFETY: both arrays hold vrs.len() elements.
        let status = unsafe { fmi3GetFloat64(self.c, vrs.as_ptr(), vrs.len(), out.as_mut_ptr(), out.len()) };
        assert_eq!(status, fmi3OK, "{:?}", self.log.all());
        out
    }

    /// One fmi3DoStep from the host's time; the time advances on fmi3OK.
    pub fn step(&mut self, h: f64) -> fmi3Status {
        let (mut event, mut terminate, mut early, mut last) = (false, false, false, 0.0);
        // SAFETY: `c` is live; every output is a live local.
        let status =
            unsafe { fmi3DoStep(self.c, self.time, h, true, &mut event, &mut terminate, &mut early, &mut last) };
        if status == fmi3OK {
            self.time += h;
        }
        status
    }

    /// Explicit Euler steps of `h` to `end` (Model Exchange).
    pub fn euler(&mut self, end: f64, h: f64) {
        let n = self.spec.continuous_states().len();
        let (mut x, mut dx) = (vec![0.0; n], vec![0.0; n]);
        while self.time < end - 1e-12 {
            // SAFETY: both arrays hold n elements; locals for the outputs.
            unsafe {
                assert_eq!(fmi3GetContinuousStates(self.c, x.as_mut_ptr(), n), fmi3OK);
                assert_eq!(fmi3GetContinuousStateDerivatives(self.c, dx.as_mut_ptr(), n), fmi3OK);
                x.iter_mut().zip(&dx).for_each(|(xi, dxi)| *xi += h * dxi);
                self.time += h;
                assert_eq!(fmi3SetTime(self.c, self.time), fmi3OK);
                assert_eq!(fmi3SetContinuousStates(self.c, x.as_ptr(), n), fmi3OK);
                let (mut event, mut terminate) = (false, false);
                assert_eq!(fmi3CompletedIntegratorStep(self.c, true, &mut event, &mut terminate), fmi3OK);
            }
        }
    }

    /// The instance's complete state, serialized (get, serialize, free).
    pub fn snapshot(&self) -> Option<Vec<u8>> {
        let mut state: fmi3FMUState = ptr::null_mut();
        // SAFETY: every pointer is valid for its call; `bytes` holds `size`
        // bytes; the state is the instance's own and freed once.
        unsafe {
            if fmi3GetFMUState(self.c, &mut state) != fmi3OK {
                return None;
            }
            let mut size = 0usize;
            assert_eq!(fmi3SerializedFMUStateSize(self.c, state, &mut size), fmi3OK);
            let mut bytes = vec![0u8; size];
            assert_eq!(fmi3SerializeFMUState(self.c, state, bytes.as_mut_ptr(), size), fmi3OK);
            assert_eq!(fmi3FreeFMUState(self.c, &mut state), fmi3OK);
            Some(bytes)
        }
    }

    /// fmi3FreeInstance, once.
    pub fn free(&mut self) {
        if !self.c.is_null() {
            // SAFETY: `c` is live and freed only here, once.
            unsafe { fmi3FreeInstance(self.c) };
            self.c = ptr::null_mut();
        }
    }
}

impl Drop for Fmu3 {
    fn drop(&mut self) {
        self.free();
    }
}

/// FMI 3.0's name for the FMI 2.0 instance state `fmi2_name`.
pub fn fmi3_state_name(fmi2_name: &str) -> &'static str {
    match fmi2_name {
        "instantiated" => "instantiated",
        "initialization mode" => "initialization mode",
        "step complete" => "step mode",
        "step failed" => "step mode (failed)",
        "terminated" => "terminated",
        "event mode" => "event mode",
        "continuous-time mode" => "continuous-time mode",
        "error" => "error",
        "fatal" => "fatal",
        other => panic!("no FMI 3.0 counterpart of state {other}"),
    }
}
