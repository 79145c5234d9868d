//! The log categories every FMU of this exporter declares, and the filter
//! that `fmi2SetDebugLogging` sets.

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum LogCategory {
    /// Calls refused or failed with fmi2Error or fmi2Fatal.
    Error,
    /// Warnings: the call succeeded but something is not quite right.
    Warning,
    /// A step that was discarded (fmi2Discard).
    Discard,
    /// A trace of every API call and the state it was made in (debug).
    Calls,
}

impl LogCategory {
    pub const ALL: [LogCategory; 4] = [Self::Error, Self::Warning, Self::Discard, Self::Calls];

    pub fn name(self) -> &'static str {
        match self {
            Self::Error => "logStatusError",
            Self::Warning => "logStatusWarning",
            Self::Discard => "logStatusDiscard",
            Self::Calls => "logCalls",
        }
    }

    pub fn description(self) -> &'static str {
        match self {
            Self::Error => "Calls refused or failed with fmi2Error or fmi2Fatal, with the reason",
            Self::Warning => "Calls that succeeded with fmi2Warning, with the reason",
            Self::Discard => "Steps discarded with fmi2Discard, with the reason",
            Self::Calls => "Every FMI function call and the state it was made in (verbose)",
        }
    }

    pub fn from_name(name: &str) -> Option<Self> {
        Self::ALL.into_iter().find(|c| c.name() == name)
    }

    fn bit(self) -> u8 {
        1 << self as u8
    }
}

/// Which categories are passed to the host's logger. Status categories are
/// on from instantiation (a refused call must always say why); the call
/// trace only with `loggingOn`. `fmi2SetDebugLogging` can change any of
/// them: with no category named it switches all of them.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct LogFilter(u8);

impl LogFilter {
    pub fn at_instantiation(logging_on: bool) -> Self {
        let status = LogCategory::Error.bit() | LogCategory::Warning.bit() | LogCategory::Discard.bit();
        LogFilter(if logging_on { status | LogCategory::Calls.bit() } else { status })
    }

    pub fn enabled(self, category: LogCategory) -> bool {
        self.0 & category.bit() != 0
    }

    pub fn set(&mut self, category: LogCategory, on: bool) {
        if on { self.0 |= category.bit() } else { self.0 &= !category.bit() }
    }

    pub fn set_all(&mut self, on: bool) {
        for category in LogCategory::ALL {
            self.set(category, on);
        }
    }
}
