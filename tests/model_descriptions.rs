//! The committed `modelDescription/<Model>.xml` files are what the code
//! generates, and every model's declaration is consistent. Refresh the
//! committed copies with
//! `scripts/build-fmus --refresh-committed`.

use flexjoint_fmu::fmi2::xml;
use std::path::Path;

#[test]
fn committed_model_descriptions_match_the_generated_ones() {
    let folder = Path::new(env!("CARGO_MANIFEST_DIR")).join("modelDescription");
    for spec in flexjoint_fmu::registry() {
        let path = folder.join(format!("{}.xml", spec.name));
        let committed = std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
        assert!(
            committed == xml::model_description(spec),
            "{} differs from what the code generates: refresh it (see this file's header) and review the diff",
            path.display()
        );
    }
    let files = std::fs::read_dir(&folder).unwrap().count();
    assert_eq!(files, flexjoint_fmu::registry().len(), "modelDescription/ holds a file of no model");
}

#[test]
fn committed_variable_document_matches_the_declarations() {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("docs/VARIABLES.md");
    let committed = std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    assert!(
        committed == flexjoint_fmu::fmi2::docs::variables_document(flexjoint_fmu::registry()),
        "docs/VARIABLES.md is out of date: run scripts/build-fmus --refresh-committed"
    );
}

#[test]
fn every_declaration_is_consistent() {
    for spec in flexjoint_fmu::registry() {
        spec.check_declaration().unwrap();
    }
}

#[test]
fn guids_are_distinct_and_follow_the_interface() {
    let guids: Vec<String> = flexjoint_fmu::registry().iter().map(|s| xml::guid(s)).collect();
    for (i, g) in guids.iter().enumerate() {
        assert!(g.starts_with('{') && g.ends_with('}') && g.len() == 38, "{g}");
        assert!(!guids[..i].contains(g), "duplicate GUID {g}");
        // The GUID is a hash of the description without it: regenerating
        // gives the same value, and it appears in the XML.
        let spec = flexjoint_fmu::registry()[i];
        assert_eq!(&xml::guid(spec), g);
        assert!(xml::model_description(spec).contains(&format!("guid=\"{g}\"")));
    }
}

#[test]
fn the_guid_changes_when_the_interface_changes() {
    let original = flexjoint_fmu::registry()[0];
    let changed = |edit: fn(&mut Vec<flexjoint_fmu::fmi2::Variable>)| {
        let mut variables = original.variables.to_vec();
        edit(&mut variables);
        let spec = flexjoint_fmu::fmi2::ModelSpec { variables: variables.leak(), ..*original };
        xml::guid(&spec)
    };
    let base = xml::guid(original);
    assert_ne!(changed(|v| v[0].start = Some(0.25)), base);
    assert_ne!(changed(|v| v[0].unit = Some("deg")), base);
    assert_ne!(changed(|v| v[1].name = "omega1"), base);
    assert_ne!(
        changed(|v| {
            v.pop();
        }),
        base
    );
    assert_eq!(changed(|_| ()), base);
}
