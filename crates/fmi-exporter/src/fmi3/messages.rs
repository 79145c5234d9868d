//! The exporter's messages are written once, in FMI 2.0's terms (the
//! instance's checks name the fmi2 function refused, the capability flag,
//! the state). An FMI 3.0 instance runs the same checks, so its logger
//! rewrites those names into FMI 3.0's before the host sees them.

/// FMI 2.0 names whose FMI 3.0 counterpart is not the same name with
/// `fmi3` for `fmi2`, and texts that differ beyond the prefix.
const RENAMED: &[(&str, &str)] = &[
    ("fmi2GetReal", "fmi3GetFloat64"),
    ("fmi2SetReal", "fmi3SetFloat64"),
    ("fmi2GetInteger", "fmi3GetInt32"),
    ("fmi2SetInteger", "fmi3SetInt32"),
    ("fmi2GetFMUstate", "fmi3GetFMUState"),
    ("fmi2SetFMUstate", "fmi3SetFMUState"),
    ("fmi2FreeFMUstate", "fmi3FreeFMUState"),
    ("fmi2SerializedFMUstateSize", "fmi3SerializedFMUStateSize"),
    ("fmi2SerializeFMUstate", "fmi3SerializeFMUState"),
    ("fmi2DeSerializeFMUstate", "fmi3DeserializeFMUState"),
    ("fmi2SetupExperiment", "fmi3EnterInitializationMode"),
    ("fmi2NewDiscreteStates", "fmi3UpdateDiscreteStates"),
    ("fmi2GetDerivatives", "fmi3GetContinuousStateDerivatives"),
    ("fmi2GetRealOutputDerivatives", "fmi3GetOutputDerivatives"),
    ("fmi2Instantiate", "fmi3InstantiateCoSimulation or fmi3InstantiateModelExchange"),
];

/// Phrases (not names) that FMI 3.0 words differently.
const REWORDED: &[(&str, &str)] = &[
    ("canGetAndSetFMUstate", "canGetAndSetFMUState"),
    ("canSerializeFMUstate", "canSerializeFMUState"),
    ("providesDirectionalDerivative=", "providesDirectionalDerivatives="),
    ("state step complete", "state step mode"),
    ("state step failed", "state step mode after a failed step"),
    ("fmuType given to", "function called:"),
];

/// `message` with every FMI 2.0 function, status and attribute name in it
/// replaced by its FMI 3.0 counterpart.
pub fn translate(message: &str) -> String {
    let mut out = String::with_capacity(message.len() + 16);
    let mut rest = message;
    while let Some(at) = rest.find("fmi2") {
        out.push_str(&rest[..at]);
        let name_len = rest[at..].find(|c: char| !c.is_ascii_alphanumeric()).unwrap_or(rest.len() - at);
        let name = &rest[at..at + name_len];
        match RENAMED.iter().find(|(fmi2, _)| *fmi2 == name) {
            Some((_, fmi3)) => out.push_str(fmi3),
            None => {
                out.push_str("fmi3");
                out.push_str(&name[4..]);
            }
        }
        rest = &rest[at + name_len..];
    }
    out.push_str(rest);
    REWORDED.iter().fold(out, |text, (from, to)| text.replace(from, to))
}

#[cfg(test)]
mod tests {
    use super::translate;

    #[test]
    fn names_become_fmi3_names() {
        assert_eq!(
            translate("fmi2GetReal: value reference 99 does not exist -> fmi2Error"),
            "fmi3GetFloat64: value reference 99 does not exist -> fmi3Error"
        );
        assert_eq!(translate("fmi2DoStep(x) in state step complete"), "fmi3DoStep(x) in state step mode");
        assert_eq!(
            translate("not provided (canGetAndSetFMUstate=\"false\")"),
            "not provided (canGetAndSetFMUState=\"false\")"
        );
        assert_eq!(translate("fmi2DeSerializeFMUstate"), "fmi3DeserializeFMUState");
        assert_eq!(translate("no name here"), "no name here");
    }
}
