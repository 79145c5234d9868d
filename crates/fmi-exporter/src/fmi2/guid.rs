//! The GUID of a model: a hash of everything its `modelDescription.xml` is
//! written from, so that it changes whenever the description does.
//!
//! `fmi2Instantiate` needs the GUIDs of the registered models to find the
//! one a host asks for. Rendering and hashing the description took 35 to
//! 115 µs per model, up to four of them on the first instantiation in a
//! process; hashing the declaration itself takes a few microseconds. What
//! the description is made of:
//! - the declaration ([`ModelSpec`] without its behaviour and its HTML
//!   documentation, which the description does not contain), every field
//!   fed to the hash, destructured without `..` so that a new field cannot
//!   be forgotten;
//! - the exporter's own log categories, which every description lists;
//! - the code that turns the declaration into text: the source of
//!   `xml.rs` (the layout), `variables.rs` (bounds and names as text) and
//!   the `number-text` crate (numbers as text), by a fingerprint taken at
//!   compile time. Any edit of those files changes every GUID, which is
//!   harmless: a GUID may change more often than the interface, never less.
//!
//! The one input not covered is the `quick-xml` crate's own output for the
//! same events, which `Cargo.lock` pins; the test that compares every
//! description with its committed copy in `modelDescription/` would show a
//! change there.

use crate::logging::LogCategory;
use crate::model::{Capabilities, DefaultExperiment, ModelSpec};
use crate::provenance::Provenance;
use crate::units::{BaseUnit, DisplayUnit, Unit};
use crate::variables::{Bound, Dependencies, Initial, Variable};
use sha2::{Digest, Sha256};

/// FNV-1a (64 bits) of `bytes`, at compile time: the fingerprint of the
/// source texts (any change of a byte changes it, which is all it is for).
const fn fnv1a(bytes: &[u8]) -> u64 {
    let mut hash = 0xcbf2_9ce4_8422_2325_u64;
    let mut i = 0;
    while i < bytes.len() {
        hash ^= bytes[i] as u64;
        hash = hash.wrapping_mul(0x0000_0100_0000_01b3);
        i += 1;
    }
    hash
}

/// The code that writes an FMI 2.0 description as text, fingerprinted
/// (`xml_writer.rs` holds what FMI 2.0 and 3.0 write alike).
const WRITER_FINGERPRINT: [u64; 4] = [
    fnv1a(include_str!("xml.rs").as_bytes()),
    fnv1a(include_str!("../xml_writer.rs").as_bytes()),
    fnv1a(include_str!("../variables.rs").as_bytes()),
    fnv1a(include_str!("../../../number-text/src/lib.rs").as_bytes()),
];

/// The same for FMI 3.0's description (the instantiation token).
const FMI3_WRITER_FINGERPRINT: [u64; 4] = [
    fnv1a(include_str!("../fmi3/xml.rs").as_bytes()),
    fnv1a(include_str!("../xml_writer.rs").as_bytes()),
    fnv1a(include_str!("../variables.rs").as_bytes()),
    fnv1a(include_str!("../../../number-text/src/lib.rs").as_bytes()),
];

/// What is fed to the hash, each item framed so that no two different
/// declarations give the same byte stream.
struct Feed(Sha256);

impl Feed {
    fn text(&mut self, text: &str) {
        self.0.update((text.len() as u64).to_le_bytes());
        self.0.update(text.as_bytes());
    }

    fn number(&mut self, value: f64) {
        self.0.update(value.to_bits().to_le_bytes());
    }

    fn integer(&mut self, value: i64) {
        self.0.update(value.to_le_bytes());
    }

    fn flag(&mut self, on: bool) {
        self.0.update([on as u8]);
    }

    /// `None` and `Some` apart, then the value.
    fn option<T>(&mut self, value: Option<T>, feed: impl FnOnce(&mut Self, T)) {
        self.flag(value.is_some());
        if let Some(value) = value {
            feed(self, value);
        }
    }

    fn bound(&mut self, bound: Option<Bound>) {
        self.option(bound, |feed, Bound { value, exclusive }| {
            feed.number(value);
            feed.flag(exclusive);
        });
    }

    fn variable(&mut self, variable: &Variable) {
        let Variable {
            value_reference,
            name,
            description,
            kind,
            causality,
            variability,
            initial,
            start,
            unit,
            display_unit,
            min,
            max,
            nominal,
            dependencies,
            initial_value_from,
            derivative_of,
        } = *variable;
        self.integer(value_reference.into());
        self.text(name);
        self.text(description);
        self.text(kind.name());
        self.text(causality.name());
        self.text(variability.name());
        self.option(initial, |feed, initial| {
            feed.text(match initial {
                Initial::Exact => "exact",
                Initial::Calculated => "calculated",
            })
        });
        self.option(start, Self::number);
        self.option(unit, Self::text);
        self.option(display_unit, Self::text);
        self.bound(min);
        self.bound(max);
        self.option(nominal, Self::number);
        match dependencies {
            Dependencies::NoInputs => self.text("no inputs"),
            Dependencies::AllInputs => self.text("all inputs"),
            Dependencies::Knowns(names) => {
                self.text("knowns");
                self.integer(names.len() as i64);
                names.iter().for_each(|name| self.text(name));
            }
        }
        self.option(initial_value_from, Self::text);
        self.option(derivative_of, Self::text);
    }

    fn unit(&mut self, unit: &Unit) {
        let Unit { name, base, display_units } = *unit;
        self.text(name);
        let BaseUnit { kg, m, s, a, k, mol, cd, rad } = base;
        for exponent in [kg, m, s, a, k, mol, cd, rad] {
            self.integer(exponent.into());
        }
        self.integer(display_units.len() as i64);
        for &DisplayUnit { name, factor } in display_units {
            self.text(name);
            self.number(factor);
        }
    }
}

/// The GUID of `spec`, `{8-4-4-4-12}` hex digits of the hash.
pub fn guid(spec: &ModelSpec) -> String {
    interface_hash(spec, "fmi2", &WRITER_FINGERPRINT)
}

/// The FMI 3.0 instantiation token of `spec`: the same hash over the FMI 3.0
/// writer's code, so it differs from the GUID and follows the FMI 3.0
/// description as the GUID follows the FMI 2.0 one.
pub fn instantiation_token(spec: &ModelSpec) -> String {
    interface_hash(spec, "fmi3", &FMI3_WRITER_FINGERPRINT)
}

/// The hash of `spec` as the description of `standard` ("fmi2", "fmi3",
/// which also prefixes the statuses the log categories name) written by
/// the code of `fingerprints`.
fn interface_hash(spec: &ModelSpec, standard: &str, fingerprints: &[u64]) -> String {
    let ModelSpec {
        name,
        description,
        variables,
        units,
        provenance,
        default_experiment,
        capabilities,
        log_categories,
        documentation_html: _,
        create: _,
    } = *spec;
    let mut feed = Feed(Sha256::new());
    feed.text(standard);
    for fingerprint in fingerprints {
        feed.0.update(fingerprint.to_le_bytes());
    }
    feed.text(name);
    feed.text(description);
    let Provenance { generation_tool, version, author, license, copyright } = *provenance;
    for text in [generation_tool, version, author, license, copyright] {
        feed.text(text);
    }
    let DefaultExperiment { start_time, stop_time, step_size } = default_experiment;
    for time in [start_time, stop_time, step_size] {
        feed.number(time);
    }
    let Capabilities { variable_communication_step_size, fmu_state, directional_derivative } = capabilities;
    feed.flag(variable_communication_step_size);
    feed.flag(fmu_state);
    feed.flag(directional_derivative);
    feed.integer(units.len() as i64);
    for unit in units {
        feed.unit(unit);
    }
    let exporters = LogCategory::ALL.iter().map(|c| (c.name(), c.description(standard)));
    let categories: Vec<(&str, String)> =
        exporters.chain(log_categories.iter().map(|c| (c.name, c.description.to_string()))).collect();
    feed.integer(categories.len() as i64);
    for (name, description) in categories {
        feed.text(name);
        feed.text(&description);
    }
    feed.integer(variables.len() as i64);
    for variable in variables {
        feed.variable(variable);
    }
    let digest = feed.0.finalize();
    let hex: String = digest.iter().take(16).map(|b| format!("{b:02x}")).collect();
    format!("{{{}-{}-{}-{}-{}}}", &hex[0..8], &hex[8..12], &hex[12..16], &hex[16..20], &hex[20..32])
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::test_support::spec;

    const X: Variable = Variable { value_reference: 0, ..Variable::real("x", "a state").state_output("x0") };
    const X0: Variable = Variable { value_reference: 1, ..Variable::real("x0", "its start").parameter(0.5).fixed() };

    #[test]
    fn changes_with_anything_the_description_says() {
        let base = spec(&[X, X0]);
        let guid_of = |changed: &ModelSpec| guid(changed);
        let original = guid(&base);
        assert_eq!(original, guid(&spec(&[X, X0])), "a function of the declaration");
        assert_eq!(original.len(), 38);
        static RENAMED: [Variable; 2] = [Variable { name: "y", ..X }, X0];
        static BOUNDED: [Variable; 2] = [X, Variable { min: Some(Bound { value: 0.0, exclusive: false }), ..X0 }];
        static STRICT: [Variable; 2] = [X, Variable { min: Some(Bound { value: 0.0, exclusive: true }), ..X0 }];
        static STARTED: [Variable; 2] = [X, Variable { start: Some(0.25), ..X0 }];
        let changes = [
            guid_of(&ModelSpec { name: "N", ..spec(&[X, X0]) }),
            guid_of(&ModelSpec { description: "other", ..spec(&[X, X0]) }),
            guid_of(&spec(&RENAMED)),
            guid_of(&spec(&BOUNDED)),
            guid_of(&spec(&STRICT)),
            guid_of(&spec(&STARTED)),
            guid_of(&spec(&[X])),
            guid_of(&ModelSpec {
                capabilities: Capabilities { fmu_state: false, ..Capabilities::ALL },
                ..spec(&[X, X0])
            }),
            guid_of(&ModelSpec {
                default_experiment: DefaultExperiment { step_size: 0.2, ..base.default_experiment },
                ..spec(&[X, X0])
            }),
            guid_of(&ModelSpec {
                log_categories: &[crate::ModelLogCategory { name: "logMine", description: "" }],
                ..spec(&[X, X0])
            }),
        ];
        let mut all: Vec<&String> = changes.iter().collect();
        all.push(&original);
        all.sort();
        all.dedup();
        assert_eq!(all.len(), changes.len() + 1, "every change gives a GUID of its own");
    }
}
