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

    /// Whether the category explains a status a call returns (as opposed to
    /// a debug trace).
    pub fn is_status(self) -> bool {
        !matches!(self, Self::Calls)
    }

    fn bit(self) -> u8 {
        1 << self as u8
    }
}

/// Which categories are passed to the host's logger.
///
/// The status categories (error, warning, discard) explain a status the
/// call returns, so they are on from instantiation whatever `loggingOn`
/// says, and only a host that names one of them in `fmi2SetDebugLogging`
/// can switch it off: hosts call `fmi2SetDebugLogging(c, fmi2False, 0,
/// NULL)` by default, and a refusal must still say why. The debug category
/// (the call trace) follows `loggingOn` and the unnamed form of
/// `fmi2SetDebugLogging`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct LogFilter(u8);

impl LogFilter {
    const STATUS: u8 =
        1 << LogCategory::Error as u8 | 1 << LogCategory::Warning as u8 | 1 << LogCategory::Discard as u8;

    pub fn at_instantiation(logging_on: bool) -> Self {
        let mut filter = LogFilter(Self::STATUS);
        filter.set_all(logging_on);
        filter
    }

    pub fn enabled(self, category: LogCategory) -> bool {
        self.0 & category.bit() != 0
    }

    /// Switches one category the host named.
    pub fn set(&mut self, category: LogCategory, on: bool) {
        if on { self.0 |= category.bit() } else { self.0 &= !category.bit() }
    }

    /// `fmi2SetDebugLogging` with no category named: on switches every
    /// category on; off switches the debug categories off and leaves the
    /// status categories as they are.
    pub fn set_all(&mut self, on: bool) {
        for category in LogCategory::ALL {
            if on || !category.is_status() {
                self.set(category, on);
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn refusals_are_explained_unless_the_host_names_the_category() {
        for logging_on in [false, true] {
            let mut filter = LogFilter::at_instantiation(logging_on);
            assert!(filter.enabled(LogCategory::Error));
            assert_eq!(filter.enabled(LogCategory::Calls), logging_on);
            filter.set_all(false); // what hosts call by default
            assert!(filter.enabled(LogCategory::Error) && filter.enabled(LogCategory::Discard));
            assert!(!filter.enabled(LogCategory::Calls));
            filter.set(LogCategory::Error, false); // named: honoured
            assert!(!filter.enabled(LogCategory::Error) && filter.enabled(LogCategory::Warning));
            filter.set_all(true);
            assert!(LogCategory::ALL.iter().all(|&c| filter.enabled(c)));
        }
    }
}
