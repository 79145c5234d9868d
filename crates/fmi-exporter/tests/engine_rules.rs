//! The layout's rules, as a reader can check them (docs/ARCHITECTURE.md):
//! `src/engine/` names neither standard (its module, C types, functions or
//! messages: comments may cite the standards' text), so nothing in it
//! reaches up into `fmi2/` or `fmi3/`; and `src/fmi3/` calls no `fmi2*`
//! function.

use std::path::{Path, PathBuf};

fn sources(dir: &Path) -> Vec<PathBuf> {
    let mut files = Vec::new();
    for entry in std::fs::read_dir(dir).expect("a source folder") {
        let path = entry.expect("a folder entry").path();
        if path.is_dir() {
            files.extend(sources(&path));
        } else if path.extension().is_some_and(|e| e == "rs") {
            files.push(path);
        }
    }
    files.sort();
    files
}

/// Each line of code of `file` with its number, comments cut off (a `//`
/// inside a string literal would cut too early, which can only hide text,
/// and no string of these files holds one).
fn code_lines(file: &Path) -> Vec<(usize, String)> {
    let text = std::fs::read_to_string(file).expect("a readable source");
    text.lines()
        .enumerate()
        .map(|(i, line)| (i + 1, line.split("//").next().unwrap_or("").to_string()))
        .filter(|(_, code)| !code.trim().is_empty())
        .collect()
}

fn src(folder: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("src").join(folder)
}

#[test]
fn the_engine_names_neither_standard() {
    let files = sources(&src("engine"));
    assert!(files.len() >= 10, "the engine's files: {files:?}");
    let mut found = Vec::new();
    for file in &files {
        for (number, code) in code_lines(file) {
            let lower = code.to_lowercase();
            if lower.contains("fmi2") || lower.contains("fmi3") {
                found.push(format!("{}:{number}: {}", file.display(), code.trim()));
            }
        }
    }
    assert!(found.is_empty(), "engine/ names a standard:\n{}", found.join("\n"));
}

#[test]
fn fmi3_calls_no_fmi2_function() {
    let mut found = Vec::new();
    for file in sources(&src("fmi3")) {
        for (number, code) in code_lines(&file) {
            // A call: `fmi2` and a capital letter (the C functions'
            // spelling), then an opening parenthesis.
            let calls = code.match_indices("fmi2").any(|(at, _)| {
                let rest = &code[at + 4..];
                let name_len = rest.find(|c: char| !c.is_ascii_alphanumeric() && c != '_').unwrap_or(rest.len());
                rest.starts_with(|c: char| c.is_ascii_uppercase()) && rest[name_len..].trim_start().starts_with('(')
            });
            if calls {
                found.push(format!("{}:{number}: {}", file.display(), code.trim()));
            }
        }
    }
    assert!(found.is_empty(), "fmi3/ calls an fmi2* function:\n{}", found.join("\n"));
}
