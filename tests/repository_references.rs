//! Every reference in the repository points inside it: no tracked file
//! names a path outside the clone (the design notes and the paper the
//! project was started from are not part of it), every mention of the
//! derivation is `docs/DERIVATION.md` with sections and items that exist,
//! and every relative Markdown link resolves to a tracked file.

use std::collections::BTreeSet;
use std::path::{Path, PathBuf};
use std::process::Command;

fn repository() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

/// The files of the repository: tracked, or new and not ignored (a fresh
/// clone has git).
fn repository_files() -> Vec<PathBuf> {
    let output = Command::new("git")
        .args(["ls-files", "-z", "--cached", "--others", "--exclude-standard"])
        .current_dir(repository())
        .output()
        .expect("git must be installed to list the repository's files");
    assert!(output.status.success(), "git ls-files failed: {}", String::from_utf8_lossy(&output.stderr));
    let names = String::from_utf8(output.stdout).unwrap();
    names.split('\0').filter(|name| !name.is_empty()).map(PathBuf::from).collect()
}

/// The text files among them, with their contents.
fn tracked_text_files() -> Vec<(PathBuf, String)> {
    let files: Vec<(PathBuf, String)> = repository_files()
        .into_iter()
        .filter_map(|name| {
            // Binary files (figures) and files deleted in the work tree are skipped.
            let text = std::fs::read_to_string(repository().join(&name)).ok()?;
            Some((name, text))
        })
        .collect();
    assert!(files.len() > 50, "only {} text files found", files.len());
    files
}

/// Strings that can only mean a place outside the repository.
const OUTSIDE: [&str; 4] = ["../shared", "/work/", "shared/design", "shared/paper"];

#[test]
fn no_tracked_file_points_outside_the_repository() {
    let mut offending = Vec::new();
    for (path, text) in tracked_text_files() {
        // This file must name the patterns it looks for.
        if path == Path::new("tests/repository_references.rs") {
            continue;
        }
        for (number, line) in text.lines().enumerate() {
            if OUTSIDE.iter().any(|pattern| line.contains(pattern)) {
                offending.push(format!("{}:{}: {}", path.display(), number + 1, line.trim()));
            }
        }
    }
    assert!(offending.is_empty(), "references outside the repository:\n{}", offending.join("\n"));
}

/// Section numbers ("3", "3.4") and the numbered items of §6 of the derivation.
fn derivation_anchors() -> (BTreeSet<String>, BTreeSet<u32>) {
    let path = repository().join("docs/DERIVATION.md");
    let text = std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let mut sections = BTreeSet::new();
    let mut items = BTreeSet::new();
    let mut in_differences = false;
    for line in text.lines() {
        if let Some(heading) = line.strip_prefix("## ").or_else(|| line.strip_prefix("### ")) {
            let number: String = heading.chars().take_while(|c| c.is_ascii_digit() || *c == '.').collect();
            let number = number.trim_end_matches('.').to_string();
            in_differences = line.starts_with("## ") && number == "6";
            sections.insert(number);
        } else if in_differences {
            let digits: String = line.chars().take_while(char::is_ascii_digit).collect();
            if !digits.is_empty() && line[digits.len()..].starts_with(". ") {
                items.insert(digits.parse().unwrap());
            }
        }
    }
    (sections, items)
}

/// The section references ("§3.4") and item numbers ("§6 items 2, 11") that
/// follow a mention of DERIVATION.md on one line.
fn references_after(text: &str) -> (Vec<String>, Vec<u32>) {
    let mut sections = Vec::new();
    let mut items = Vec::new();
    let mut rest = text;
    while let Some(at) = rest.find('§') {
        rest = &rest[at + '§'.len_utf8()..];
        let number: String = rest.chars().take_while(|c| c.is_ascii_digit() || *c == '.').collect();
        let number = number.trim_end_matches('.').to_string();
        if number.is_empty() {
            continue;
        }
        let after = rest[number.len()..].trim_start_matches('.');
        if let Some(list) = after.strip_prefix(" items ").or_else(|| after.strip_prefix(" item ")) {
            for part in list.split(',') {
                let digits: String = part.trim().chars().take_while(char::is_ascii_digit).collect();
                if digits.is_empty() {
                    break;
                }
                items.push(digits.parse().unwrap());
            }
        }
        sections.push(number);
    }
    (sections, items)
}

#[test]
fn every_mention_of_the_derivation_resolves() {
    let (sections, items) = derivation_anchors();
    assert!(sections.contains("6") && items.len() >= 10, "docs/DERIVATION.md lacks its sections: {sections:?}");
    let mut mentions = 0;
    let mut broken = Vec::new();
    for (path, text) in tracked_text_files() {
        for (number, line) in text.lines().enumerate() {
            let mut rest = line;
            while let Some(at) = rest.find("DERIVATION.md") {
                mentions += 1;
                let where_ = format!("{}:{}", path.display(), number + 1);
                if !rest[..at].ends_with("docs/") && path != Path::new("tests/repository_references.rs") {
                    broken.push(format!("{where_}: name it docs/DERIVATION.md: {}", line.trim()));
                }
                rest = &rest[at + "DERIVATION.md".len()..];
                // Only the references up to the next mention belong to this one.
                let scope = rest.find("DERIVATION.md").map_or(rest, |next| &rest[..next]);
                let (cited_sections, cited_items) = references_after(scope);
                for section in cited_sections.iter().filter(|s| !sections.contains(*s)) {
                    broken.push(format!("{where_}: no §{section} in docs/DERIVATION.md"));
                }
                for item in cited_items.iter().filter(|i| !items.contains(*i)) {
                    broken.push(format!("{where_}: no item {item} in §6 of docs/DERIVATION.md"));
                }
            }
        }
    }
    assert!(mentions > 10, "only {mentions} mentions of the derivation found");
    assert!(broken.is_empty(), "broken references to the derivation:\n{}", broken.join("\n"));
}

#[test]
fn relative_markdown_links_resolve() {
    let files = tracked_text_files();
    let tracked: BTreeSet<PathBuf> = repository_files().into_iter().collect();
    let mut broken = Vec::new();
    for (path, text) in files.iter().filter(|(path, _)| path.extension().is_some_and(|e| e == "md")) {
        let mut rest = text.as_str();
        while let Some(at) = rest.find("](") {
            rest = &rest[at + 2..];
            let Some(end) = rest.find(')') else { break };
            let target = rest[..end].split('#').next().unwrap();
            if target.is_empty() || target.contains("://") || target.starts_with("mailto:") {
                continue;
            }
            // Inside the clone, and a tracked file or a folder.
            let root = repository().canonicalize().unwrap();
            let resolved = repository().join(path.parent().unwrap()).join(target).canonicalize();
            let fine = resolved.is_ok_and(|resolved| {
                resolved.strip_prefix(&root).is_ok_and(|relative| tracked.contains(relative) || resolved.is_dir())
            });
            if !fine {
                broken.push(format!("{}: ({target})", path.display()));
            }
        }
    }
    assert!(broken.is_empty(), "Markdown links that do not resolve inside the repository:\n{}", broken.join("\n"));
}

#[test]
fn the_parser_reads_section_and_item_references() {
    assert_eq!(references_after(" §3.4) and"), (vec!["3.4".to_string()], vec![]));
    assert_eq!(references_after(" §6 items 2, 9, "), (vec!["6".to_string()], vec![2, 9]));
    assert_eq!(references_after(" §6 item 4)."), (vec!["6".to_string()], vec![4]));
    assert_eq!(references_after(" §3-§4, plus"), (vec!["3".to_string(), "4".to_string()], vec![]));
    assert_eq!(references_after(" §5: inside"), (vec!["5".to_string()], vec![]));
}

/// The README is a front door that quotes its figures: every row of a table
/// in README.md is a line of one of the documents under docs/, where the
/// figure is measured and explained, so a new measurement is written there
/// and the README's quote, if it is stale, fails here.
#[test]
fn the_readme_quotes_its_tables_from_the_docs() {
    let readme = std::fs::read_to_string(repository().join("README.md")).unwrap();
    let docs: BTreeSet<String> = tracked_text_files()
        .into_iter()
        .filter(|(path, _)| path.starts_with("docs") && path.extension().is_some_and(|e| e == "md"))
        .flat_map(|(_, text)| text.lines().map(str::to_string).collect::<Vec<_>>())
        .collect();
    let rows: Vec<&str> = readme.lines().filter(|line| line.starts_with('|')).collect();
    assert!(rows.len() > 10, "only {} table rows in the README", rows.len());
    let unquoted: Vec<&&str> = rows.iter().filter(|row| !docs.contains(**row)).collect();
    assert!(unquoted.is_empty(), "README table rows found in no document under docs/:\n{unquoted:#?}");
}
