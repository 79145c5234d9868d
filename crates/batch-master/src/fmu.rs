//! One FMI 2.0 co-simulation FMU loaded as any host loads it: the `.fmu`
//! unpacked, its `modelDescription.xml` read for the GUID, the model
//! identifier and the value references, and the binary of this platform
//! checked and dlopened; then instances of it driven through its C API.

use std::collections::HashMap;
use std::ffi::{CStr, CString, c_char, c_int, c_void};
use std::fmt;
use std::fs::File;
use std::path::{Path, PathBuf};
use std::sync::{Arc, Mutex};

use fmi_schema::fmi2::{Fmi2ModelDescription, ScalarVariableElement};

pub type Component = *mut c_void;
pub type Status = c_int;
pub const OK: Status = 0;
pub const WARNING: Status = 1;
/// fmpy's names of the statuses, indexed by status (`LoopRun.outcome`).
pub const STATUS_NAMES: [&str; 6] = ["fmi2OK", "fmi2Warning", "fmi2Discard", "fmi2Error", "fmi2Fatal", "fmi2Pending"];

/// Why an FMU could not be loaded or a call failed.
#[derive(Debug)]
pub enum Error {
    /// The archive, its modelDescription or its binary is missing or unusable.
    Load(String),
    /// A name the FMU does not declare.
    UnknownVariable(String),
    /// An FMI function answered worse than fmi2Warning (as fmpy refuses it).
    Call { function: &'static str, status: Status, message: Option<String> },
}

impl fmt::Display for Error {
    fn fmt(&self, f: &mut fmt::Formatter) -> fmt::Result {
        match self {
            Error::Load(text) => f.write_str(text),
            Error::UnknownVariable(name) => write!(f, "no variable {name:?}"),
            Error::Call { function, status, message } => {
                let name = STATUS_NAMES.get(*status as usize).copied().unwrap_or("unknown status");
                write!(f, "{function} failed with status {status} ({name})")?;
                match message {
                    Some(text) => write!(f, ": {text}"),
                    None => Ok(()),
                }
            }
        }
    }
}

impl std::error::Error for Error {}

fn load_error(text: impl Into<String>) -> Error {
    Error::Load(text.into())
}

// ---------------------------------------------------------------------------
// The binary's platform

/// FMI 2.0's platform folder of this machine, and what its binaries are.
fn this_platform() -> Result<(&'static str, &'static str, u16), Error> {
    match (std::env::consts::OS, std::env::consts::ARCH) {
        // (folder, what a user calls it, ELF e_machine)
        ("linux", "x86_64") => Ok(("linux64", "x86-64 Linux", 62)),
        ("linux", "aarch64") => Ok(("linux64", "AArch64 Linux", 183)),
        (os, arch) => Err(load_error(format!("the batch master runs on Linux only, not on {os}/{arch}"))),
    }
}

/// What the first bytes of a file say it is, in words, if it is not an ELF
/// shared library of `machine` (ELF e_machine), 64-bit little-endian; None
/// if it is one. dlopen's own refusal ("invalid ELF header") names neither
/// the file's platform nor the remedy, so the batch master checks first.
pub fn foreign_binary(header: &[u8], machine: u16) -> Option<String> {
    const ELF: &[u8] = b"\x7fELF";
    if header.starts_with(b"MZ") {
        return Some("a Windows (PE/COFF) binary".into());
    }
    if [[0xcf, 0xfa, 0xed, 0xfe], [0xce, 0xfa, 0xed, 0xfe], [0xca, 0xfe, 0xba, 0xbe]]
        .iter()
        .any(|magic| header.starts_with(magic))
    {
        return Some("a macOS (Mach-O) binary".into());
    }
    if !header.starts_with(ELF) || header.len() < 20 {
        return Some("not a shared library (no ELF, PE or Mach-O header)".into());
    }
    if header[4] != 2 || header[5] != 1 {
        return Some("a 32-bit or big-endian ELF binary".into());
    }
    let found = u16::from_le_bytes([header[18], header[19]]);
    if found == machine {
        return None;
    }
    let name = match found {
        3 => "x86 (32-bit)",
        40 => "ARM (32-bit)",
        62 => "x86-64",
        183 => "AArch64",
        243 => "RISC-V",
        _ => "another processor",
    };
    Some(format!("an ELF binary for {name} (e_machine {found})"))
}

// ---------------------------------------------------------------------------
// The C API

type Logger = unsafe extern "C" fn(*mut c_void, *const c_char, Status, *const c_char, *const c_char, ...);

#[repr(C)]
struct CallbackFunctions {
    logger: Option<Logger>,
    allocate_memory: Option<unsafe extern "C" fn(usize, usize) -> *mut c_void>,
    free_memory: Option<unsafe extern "C" fn(*mut c_void)>,
    step_finished: Option<unsafe extern "C" fn(*mut c_void, Status)>,
    component_environment: *mut c_void,
}

unsafe extern "C" {
    /// src/logger.c: formats the message and hands it to the environment.
    fn batch_master_logger(
        environment: *mut c_void,
        instance: *const c_char,
        status: Status,
        category: *const c_char,
        message: *const c_char,
        ...
    );
    fn calloc(count: usize, size: usize) -> *mut c_void;
    fn free(pointer: *mut c_void);
}

/// The FMI 2.0 functions the master calls, resolved once from the binary.
pub struct Functions {
    instantiate: unsafe extern "C" fn(
        *const c_char,
        c_int,
        *const c_char,
        *const c_char,
        *const CallbackFunctions,
        c_int,
        c_int,
    ) -> Component,
    free_instance: unsafe extern "C" fn(Component),
    setup_experiment: unsafe extern "C" fn(Component, c_int, f64, f64, c_int, f64) -> Status,
    enter_initialization_mode: unsafe extern "C" fn(Component) -> Status,
    exit_initialization_mode: unsafe extern "C" fn(Component) -> Status,
    terminate: unsafe extern "C" fn(Component) -> Status,
    reset: unsafe extern "C" fn(Component) -> Status,
    pub get_real: unsafe extern "C" fn(Component, *const u32, usize, *mut f64) -> Status,
    pub set_real: unsafe extern "C" fn(Component, *const u32, usize, *const f64) -> Status,
    set_integer: unsafe extern "C" fn(Component, *const u32, usize, *const c_int) -> Status,
    set_boolean: unsafe extern "C" fn(Component, *const u32, usize, *const c_int) -> Status,
    pub do_step: unsafe extern "C" fn(Component, f64, f64, c_int) -> Status,
}

/// A variable's FMI type, as the setters need it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Kind {
    Real,
    Integer,
    Boolean,
    Other,
}

/// A loaded FMU: its description and its binary's functions. The library
/// stays loaded as long as this lives.
pub struct Fmu {
    pub model_identifier: String,
    guid: CString,
    resource_location: CString,
    variables: HashMap<String, (u32, Kind)>,
    pub functions: Functions,
    _library: libloading::Library,
}

impl Fmu {
    /// Unpacks `archive` into `directory` (which it makes) and loads the
    /// binary of this platform.
    pub fn load(archive: &Path, directory: &Path) -> Result<Fmu, Error> {
        let file = File::open(archive).map_err(|e| load_error(format!("cannot open {}: {e}", archive.display())))?;
        let mut zip = zip::ZipArchive::new(file)
            .map_err(|e| load_error(format!("{} is not an FMU (a zip archive): {e}", archive.display())))?;
        std::fs::create_dir_all(directory)
            .map_err(|e| load_error(format!("cannot make {}: {e}", directory.display())))?;
        zip.extract(directory).map_err(|e| {
            load_error(format!("cannot unpack {} into {}: {e}", archive.display(), directory.display()))
        })?;
        let xml_path = directory.join("modelDescription.xml");
        let xml = std::fs::read_to_string(&xml_path)
            .map_err(|e| load_error(format!("{} has no readable modelDescription.xml: {e}", archive.display())))?;
        let description: Fmi2ModelDescription = fmi_schema::deserialize(&xml).map_err(|e| {
            load_error(format!("the modelDescription.xml of {} is not FMI 2.0's: {e}", archive.display()))
        })?;
        let model_identifier = description
            .co_simulation
            .as_ref()
            .ok_or_else(|| load_error(format!("{} has no co-simulation interface", archive.display())))?
            .model_identifier
            .clone();
        let variables = description
            .model_variables
            .variables
            .iter()
            .map(|v| {
                let kind = match v.elem {
                    ScalarVariableElement::Real(_) => Kind::Real,
                    ScalarVariableElement::Integer(_) => Kind::Integer,
                    ScalarVariableElement::Boolean(_) => Kind::Boolean,
                    _ => Kind::Other,
                };
                (v.name.clone(), (v.value_reference, kind))
            })
            .collect();
        let library = open_binary(archive, directory, &model_identifier)?;
        // SAFETY: the symbols are FMI 2.0's functions, whose C prototypes
        // (fmi2FunctionTypes.h) the field types above copy.
        let functions = unsafe { resolve(&library) }
            .map_err(|e| load_error(format!("{} lacks an FMI 2.0 function: {e}", archive.display())))?;
        let resources = directory.join("resources");
        let absolute = std::path::absolute(&resources).unwrap_or(resources);
        let resource_location =
            CString::new(file_uri(&absolute)).map_err(|_| load_error("the unpack folder's path holds a NUL byte"))?;
        Ok(Fmu {
            model_identifier,
            guid: CString::new(description.guid).map_err(|_| load_error("the GUID holds a NUL byte"))?,
            resource_location,
            variables,
            functions,
            _library: library,
        })
    }

    /// The value reference and type of `name`.
    pub fn variable(&self, name: &str) -> Result<(u32, Kind), Error> {
        self.variables.get(name).copied().ok_or_else(|| Error::UnknownVariable(name.to_string()))
    }

    pub fn value_references(&self, names: &[&str]) -> Result<Vec<u32>, Error> {
        names.iter().map(|name| self.variable(name).map(|(vr, _)| vr)).collect()
    }
}

/// `path` (absolute) as a file URI, percent-encoded as fmpy's
/// `pathlib.Path.as_uri()` writes the resource location.
fn file_uri(path: &Path) -> String {
    let mut uri = String::from("file://");
    for &byte in path.as_os_str().as_encoded_bytes() {
        if byte.is_ascii_alphanumeric() || b"-._~/".contains(&byte) {
            uri.push(byte as char);
        } else {
            uri.push_str(&format!("%{byte:02X}"));
        }
    }
    uri
}

fn open_binary(archive: &Path, directory: &Path, model_identifier: &str) -> Result<libloading::Library, Error> {
    let (folder, platform, machine) = this_platform()?;
    let relative = PathBuf::from("binaries").join(folder).join(format!("{model_identifier}.so"));
    let path = directory.join(&relative);
    let mut header = [0u8; 64];
    let read = File::open(&path).and_then(|mut f| std::io::Read::read(&mut f, &mut header));
    let read = match read {
        Ok(n) => n,
        Err(_) => {
            let present: Vec<String> = std::fs::read_dir(directory.join("binaries"))
                .map(|entries| {
                    entries.filter_map(|e| e.ok()).map(|e| e.file_name().to_string_lossy().into_owned()).collect()
                })
                .unwrap_or_default();
            return Err(load_error(format!(
                "{} has no binary for {platform}: {} is missing (binaries present: {})",
                archive.display(),
                relative.display(),
                if present.is_empty() { "none".to_string() } else { present.join(", ") }
            )));
        }
    };
    if let Some(what) = foreign_binary(&header[..read], machine) {
        return Err(load_error(format!(
            "{}: {} is {what}, not a shared library for {platform}; rebuild the FMU for this platform \
             (scripts/build-fmus)",
            archive.display(),
            relative.display()
        )));
    }
    // SAFETY: loading an FMU binary runs its initializers, as every FMI host
    // does; the file was checked to be a shared library of this platform.
    unsafe { libloading::Library::new(&path) }
        .map_err(|e| load_error(format!("{}: cannot load {}: {e}", archive.display(), relative.display())))
}

/// # Safety
/// `library` must export FMI 2.0's functions with the standard prototypes.
unsafe fn resolve(library: &libloading::Library) -> Result<Functions, libloading::Error> {
    macro_rules! get {
        ($name:literal) => {
            // SAFETY: the caller guarantees the prototype (see above).
            *unsafe { library.get(concat!($name, "\0").as_bytes()) }?
        };
    }
    Ok(Functions {
        instantiate: get!("fmi2Instantiate"),
        free_instance: get!("fmi2FreeInstance"),
        setup_experiment: get!("fmi2SetupExperiment"),
        enter_initialization_mode: get!("fmi2EnterInitializationMode"),
        exit_initialization_mode: get!("fmi2ExitInitializationMode"),
        terminate: get!("fmi2Terminate"),
        reset: get!("fmi2Reset"),
        get_real: get!("fmi2GetReal"),
        set_real: get!("fmi2SetReal"),
        set_integer: get!("fmi2SetInteger"),
        set_boolean: get!("fmi2SetBoolean"),
        do_step: get!("fmi2DoStep"),
    })
}

// ---------------------------------------------------------------------------
// Instances

/// What an instance's logger received since the last call that failed: the
/// text of the error an FMI call turns into. First field: the sink that
/// src/logger.c calls (`struct batch_master_environment`).
#[repr(C)]
struct Messages {
    sink: unsafe extern "C" fn(*mut c_void, Status, *const c_char, *const c_char),
    last: Mutex<Option<String>>,
}

unsafe extern "C" fn keep_message(
    environment: *mut c_void,
    status: Status,
    _category: *const c_char,
    message: *const c_char,
) {
    if status <= WARNING || message.is_null() {
        return;
    }
    // SAFETY: logger.c passes the environment this crate gave the instance
    // (a live, boxed `Messages`) and a NUL-terminated message.
    let (messages, text) = unsafe { (&*(environment as *const Messages), CStr::from_ptr(message)) };
    if let Ok(mut last) = messages.last.lock() {
        *last = Some(text.to_string_lossy().into_owned());
    }
}

unsafe extern "C" fn host_calloc(count: usize, size: usize) -> *mut c_void {
    // SAFETY: the C allocator, as FMI's allocateMemory.
    unsafe { calloc(count, size) }
}

unsafe extern "C" fn host_free(pointer: *mut c_void) {
    // SAFETY: `pointer` came from host_calloc or is NULL (FMI 2.0, 2.1.5).
    unsafe { free(pointer) }
}

/// One co-simulation instance of an `Fmu`, freed when dropped.
pub struct Instance {
    pub fmu: Arc<Fmu>,
    pub component: Component,
    // Boxed: their addresses are handed to the FMU and must not move.
    messages: Box<Messages>,
    _callbacks: Box<CallbackFunctions>,
}

impl Instance {
    /// fmi2Instantiate as fmpy's FMU2Slave.instantiate() calls it: co-simulation,
    /// not visible, logging off.
    pub fn new(fmu: Arc<Fmu>, name: &str) -> Result<Instance, Error> {
        let messages = Box::new(Messages { sink: keep_message, last: Mutex::new(None) });
        let callbacks = Box::new(CallbackFunctions {
            logger: Some(batch_master_logger),
            allocate_memory: Some(host_calloc),
            free_memory: Some(host_free),
            step_finished: None,
            component_environment: &*messages as *const Messages as *mut c_void,
        });
        let c_name = CString::new(name).map_err(|_| load_error("an instance name holds a NUL byte"))?;
        const CO_SIMULATION: c_int = 1;
        // SAFETY: every pointer is a live NUL-terminated string or the boxed
        // callbacks, which outlive the instance (fields of the result).
        let component = unsafe {
            (fmu.functions.instantiate)(
                c_name.as_ptr(),
                CO_SIMULATION,
                fmu.guid.as_ptr(),
                fmu.resource_location.as_ptr(),
                &*callbacks,
                0,
                0,
            )
        };
        let instance = Instance { fmu, component, messages, _callbacks: callbacks };
        if component.is_null() {
            return Err(instance.failed("fmi2Instantiate", 3));
        }
        Ok(instance)
    }

    fn failed(&self, function: &'static str, status: Status) -> Error {
        let message = self.messages.last.lock().ok().and_then(|mut last| last.take());
        Error::Call { function, status, message }
    }

    /// fmpy's rule: a status worse than fmi2Warning is an error.
    pub fn check(&self, function: &'static str, status: Status) -> Result<(), Error> {
        if status > WARNING { Err(self.failed(function, status)) } else { Ok(()) }
    }

    pub fn setup_experiment(&self, start_time: f64) -> Result<(), Error> {
        // SAFETY: a live instance (self).
        let status = unsafe { (self.fmu.functions.setup_experiment)(self.component, 0, 0.0, start_time, 0, 0.0) };
        self.check("fmi2SetupExperiment", status)
    }

    pub fn enter_initialization_mode(&self) -> Result<(), Error> {
        // SAFETY: a live instance.
        self.check("fmi2EnterInitializationMode", unsafe {
            (self.fmu.functions.enter_initialization_mode)(self.component)
        })
    }

    pub fn exit_initialization_mode(&self) -> Result<(), Error> {
        // SAFETY: a live instance.
        self.check("fmi2ExitInitializationMode", unsafe {
            (self.fmu.functions.exit_initialization_mode)(self.component)
        })
    }

    pub fn terminate(&self) -> Result<(), Error> {
        // SAFETY: a live instance.
        self.check("fmi2Terminate", unsafe { (self.fmu.functions.terminate)(self.component) })
    }

    pub fn reset(&self) -> Result<(), Error> {
        // SAFETY: a live instance.
        self.check("fmi2Reset", unsafe { (self.fmu.functions.reset)(self.component) })
    }

    /// `study.closed_loop.Component.set`: the values by name, in one
    /// fmi2SetReal, then one fmi2SetInteger, then one fmi2SetBoolean call
    /// (each in the given order, each only if there is such a value).
    pub fn set(&self, values: &[(String, f64)]) -> Result<(), Error> {
        let (mut reals, mut integers, mut booleans) = ((vec![], vec![]), (vec![], vec![]), (vec![], vec![]));
        for (name, value) in values {
            let (vr, kind) = self.fmu.variable(name)?;
            match kind {
                Kind::Real => (reals.0.push(vr), reals.1.push(*value)),
                Kind::Integer => (integers.0.push(vr), integers.1.push(*value as c_int)),
                Kind::Boolean => (booleans.0.push(vr), booleans.1.push(c_int::from(*value != 0.0))),
                Kind::Other => return Err(load_error(format!("{name} is neither Real, Integer nor Boolean"))),
            };
        }
        let f = &self.fmu.functions;
        // SAFETY: each call gets arrays of the length it is told, and a live instance.
        unsafe {
            if !reals.0.is_empty() {
                self.check(
                    "fmi2SetReal",
                    (f.set_real)(self.component, reals.0.as_ptr(), reals.0.len(), reals.1.as_ptr()),
                )?;
            }
            if !integers.0.is_empty() {
                self.check(
                    "fmi2SetInteger",
                    (f.set_integer)(self.component, integers.0.as_ptr(), integers.0.len(), integers.1.as_ptr()),
                )?;
            }
            if !booleans.0.is_empty() {
                self.check(
                    "fmi2SetBoolean",
                    (f.set_boolean)(self.component, booleans.0.as_ptr(), booleans.0.len(), booleans.1.as_ptr()),
                )?;
            }
        }
        Ok(())
    }
}

impl Drop for Instance {
    fn drop(&mut self) {
        if !self.component.is_null() {
            // SAFETY: a live instance, freed once.
            unsafe { (self.fmu.functions.free_instance)(self.component) }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn elf(machine: u16) -> Vec<u8> {
        let mut header = b"\x7fELF\x02\x01\x01".to_vec();
        header.resize(18, 0);
        header.extend(machine.to_le_bytes());
        header
    }

    #[test]
    fn binaries_of_other_platforms_are_named() {
        assert_eq!(foreign_binary(&elf(62), 62), None);
        assert_eq!(foreign_binary(&elf(183), 62).unwrap(), "an ELF binary for AArch64 (e_machine 183)");
        assert_eq!(foreign_binary(b"MZ\x90\x00", 62).unwrap(), "a Windows (PE/COFF) binary");
        assert_eq!(foreign_binary(&[0xcf, 0xfa, 0xed, 0xfe, 7, 0, 0, 1], 62).unwrap(), "a macOS (Mach-O) binary");
        assert_eq!(foreign_binary(b"garbage", 62).unwrap(), "not a shared library (no ELF, PE or Mach-O header)");
        let mut thirty_two = elf(3);
        thirty_two[4] = 1;
        assert_eq!(foreign_binary(&thirty_two, 62).unwrap(), "a 32-bit or big-endian ELF binary");
    }

    #[test]
    fn the_resource_location_is_percent_encoded_as_fmpy_writes_it() {
        assert_eq!(file_uri(Path::new("/tmp/a b/resources")), "file:///tmp/a%20b/resources");
    }
}
