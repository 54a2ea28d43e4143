//! The README's "summary.json keys" section lists exactly the key tables
//! documented in the chapter modules, so that the two cannot drift apart.

use std::path::Path;

fn read(path: &Path) -> String {
    std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

/// The table under `//! # summary.json keys` of a chapter module.
fn module_table(source: &str) -> Vec<String> {
    let mut rows = Vec::new();
    let mut inside = false;
    for line in source.lines() {
        let Some(doc) = line.strip_prefix("//!") else {
            if inside {
                break;
            }
            continue;
        };
        let doc = doc.strip_prefix(' ').unwrap_or(doc);
        if doc.trim() == "# summary.json keys" {
            inside = true;
            continue;
        }
        if inside && doc.starts_with("# ") {
            break;
        }
        if inside && doc.starts_with('|') {
            rows.push(doc.to_string());
        }
    }
    rows
}

/// The table under `### chN` of the README's keys section.
fn readme_table(readme: &str, chapter: &str) -> Vec<String> {
    let start = readme
        .find("## summary.json keys")
        .expect("README has a summary.json keys section");
    let section = &readme[start..];
    let heading = format!("### {chapter}\n");
    let at = section
        .find(&heading)
        .unwrap_or_else(|| panic!("README has no `### {chapter}`"));
    section[at + heading.len()..]
        .lines()
        .take_while(|l| !l.starts_with("## ") && !l.starts_with("### "))
        .filter(|l| l.starts_with('|'))
        .map(str::to_string)
        .collect()
}

#[test]
fn readme_lists_every_chapters_summary_keys() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let readme = read(&root.join("../../README.md"));
    for n in 2..=7 {
        let chapter = format!("ch{n}");
        let module = read(&root.join(format!("src/{chapter}/mod.rs")));
        let documented = module_table(&module);
        assert!(
            documented.len() > 3,
            "{chapter}: no key table in the module docs"
        );
        assert_eq!(
            readme_table(&readme, &chapter),
            documented,
            "README's {chapter} keys differ from src/{chapter}/mod.rs"
        );
    }
}
