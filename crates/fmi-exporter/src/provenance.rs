//! Who generated an FMU, which version, under which terms, and when: the
//! attributes `generationTool`, `version`, `author`, `copyright`, `license`
//! and `generationDateAndTime` of `modelDescription.xml`.
//!
//! The FMU crate declares them once with [`provenance!`](macro@crate::provenance),
//! which reads its own `Cargo.toml` (version, authors, license) and takes the
//! copyright line. The generation time is not read from the clock: the
//! packager passes it (e.g. from `SOURCE_DATE_EPOCH` or the commit), so that
//! packaging one commit twice gives the same bytes. It is not part of the
//! GUID, which follows the interface only.

/// The provenance attributes of a model description.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Provenance {
    /// `generationTool`.
    pub generation_tool: &'static str,
    /// `version`: the FMU crate's version.
    pub version: &'static str,
    /// `author`: the FMU crate's authors (Cargo.toml separates several with ':').
    pub author: &'static str,
    /// `license`: an SPDX license expression.
    pub license: &'static str,
    /// `copyright`.
    pub copyright: &'static str,
}

/// The [`Provenance`] of the crate that invokes it, from its `Cargo.toml`:
/// `provenance!(tool = "my-fmus", copyright = "Copyright (c) ...")`; the
/// generation tool is `tool` followed by the crate's version.
#[macro_export]
macro_rules! provenance {
    (tool = $tool:expr, copyright = $copyright:expr $(,)?) => {
        $crate::Provenance {
            generation_tool: concat!($tool, " ", env!("CARGO_PKG_VERSION")),
            version: env!("CARGO_PKG_VERSION"),
            author: env!("CARGO_PKG_AUTHORS"),
            license: env!("CARGO_PKG_LICENSE"),
            copyright: $copyright,
        }
    };
}

/// A UTC instant to the second, as FMI and zip archives write it.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct GenerationTime {
    pub year: i64,
    pub month: u8,
    pub day: u8,
    pub hour: u8,
    pub minute: u8,
    pub second: u8,
}

impl GenerationTime {
    /// The instant `seconds` after 1970-01-01T00:00:00Z (a Unix time, as
    /// `SOURCE_DATE_EPOCH` and `git log --format=%ct` give it).
    pub fn from_unix_seconds(seconds: i64) -> Self {
        let (days, time_of_day) = (seconds.div_euclid(86_400), seconds.rem_euclid(86_400));
        // Days to a proleptic Gregorian date (H. Hinnant's civil_from_days).
        let z = days + 719_468;
        let era = z.div_euclid(146_097);
        let day_of_era = z.rem_euclid(146_097);
        let year_of_era = (day_of_era - day_of_era / 1460 + day_of_era / 36_524 - day_of_era / 146_096) / 365;
        let day_of_year = day_of_era - (365 * year_of_era + year_of_era / 4 - year_of_era / 100);
        let shifted_month = (5 * day_of_year + 2) / 153; // 0 = March
        let day = (day_of_year - (153 * shifted_month + 2) / 5 + 1) as u8;
        let month = if shifted_month < 10 { shifted_month + 3 } else { shifted_month - 9 } as u8;
        let year = year_of_era + era * 400 + i64::from(month <= 2);
        Self {
            year,
            month,
            day,
            hour: (time_of_day / 3600) as u8,
            minute: (time_of_day / 60 % 60) as u8,
            second: (time_of_day % 60) as u8,
        }
    }

    /// `generationDateAndTime`: XML Schema dateTime in UTC, e.g.
    /// `2026-12-16T13:05:09Z`.
    pub fn iso8601(&self) -> String {
        format!(
            "{:04}-{:02}-{:02}T{:02}:{:02}:{:02}Z",
            self.year, self.month, self.day, self.hour, self.minute, self.second
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn unix_seconds_become_utc_dates() {
        // Reference values from `date -u -d @<seconds> +%FT%TZ`.
        for (seconds, expected) in [
            (0, "1970-01-01T00:00:00Z"),
            (951_782_399, "2000-02-28T23:59:59Z"),
            (951_782_400, "2000-02-29T00:00:00Z"),
            (1_709_251_199, "2024-02-29T23:59:59Z"),
            (1_798_000_000, "2026-12-23T04:26:40Z"),
            (4_102_444_800, "2100-01-01T00:00:00Z"),
            (-1, "1969-12-31T23:59:59Z"),
        ] {
            assert_eq!(GenerationTime::from_unix_seconds(seconds).iso8601(), expected, "{seconds}");
        }
    }
}
