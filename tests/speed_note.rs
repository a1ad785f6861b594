//! docs/speed.md is a design note, not a diary: at most 250 lines, one table of figures, every
//! criterion bench of Cargo.toml with the command that runs it, a pointer to the diary in git
//! history, and every reference elsewhere to one of its sections names a heading it has.

use std::path::{Path, PathBuf};

fn root() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

fn read(path: &Path) -> String {
    std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

fn note() -> String {
    read(&root().join("docs/speed.md"))
}

/// The `name = "…"` of every `[[bench]]` in Cargo.toml.
fn benches() -> Vec<String> {
    let toml = read(&root().join("Cargo.toml"));
    let mut names = Vec::new();
    let mut in_bench = false;
    for line in toml.lines().map(str::trim) {
        if line.starts_with('[') {
            in_bench = line == "[[bench]]";
        } else if in_bench && line.starts_with("name") {
            let name = line.split('"').nth(1).expect("name = \"…\"");
            names.push(name.to_string());
        }
    }
    names
}

#[test]
fn speed_md_is_a_note_of_at_most_250_lines_with_one_table_and_the_diary_in_history() {
    let text = note();
    let lines = text.lines().count();
    assert!(lines <= 250, "docs/speed.md has {lines} lines, at most 250 allowed");
    // a table's separator row: `|---|…`
    let tables = text.lines().filter(|l| l.starts_with("|---") || l.starts_with("| ---")).count();
    assert_eq!(tables, 1, "docs/speed.md has {tables} tables: one table of the current figures");
    assert!(
        text.contains("git log -p docs/speed.md") || text.contains("git show "),
        "docs/speed.md says how to read the diary in git history"
    );
}

#[test]
fn every_bench_is_named_with_its_cargo_bench_command() {
    let text = note();
    let names = benches();
    assert!(names.len() >= 4, "Cargo.toml's [[bench]] entries: {names:?}");
    for name in &names {
        let command = format!("`cargo bench --bench {name}`");
        assert!(text.contains(&command), "docs/speed.md does not give {command}");
    }
    // and no command for a bench that does not exist
    for (i, _) in text.match_indices("cargo bench --bench ") {
        let name: String = text[i + "cargo bench --bench ".len()..]
            .chars()
            .take_while(|c| c.is_alphanumeric() || *c == '_')
            .collect();
        assert!(
            names.contains(&name),
            "docs/speed.md runs `cargo bench --bench {name}`, not a bench of Cargo.toml"
        );
    }
}

/// The text files that may cite docs/speed.md.
fn citing_files(dir: &Path, out: &mut Vec<PathBuf>) {
    for entry in std::fs::read_dir(dir).unwrap_or_else(|e| panic!("{}: {e}", dir.display())) {
        let path = entry.expect("a directory entry").path();
        if path.is_dir() {
            citing_files(&path, out);
        } else if path
            .extension()
            .is_some_and(|e| ["rs", "md", "sh", "py", "toml", "rhai"].iter().any(|x| e == *x))
        {
            out.push(path);
        }
    }
}

#[test]
fn references_to_a_section_of_speed_md_name_one_of_its_headings() {
    let text = note();
    // a heading's title, without the files it names in parentheses: "The build (`Cargo.toml`)"
    let headings: Vec<&str> = text
        .lines()
        .filter_map(|l| l.strip_prefix("## "))
        .map(|h| h.split(" (").next().unwrap_or(h))
        .collect();
    let mut files = vec![root().join("README.md"), root().join("ARCHITECTURE.md"), root().join("Cargo.toml")];
    for dir in ["src", "tools", "docs", "benches", "python", "scripts"] {
        if root().join(dir).is_dir() {
            citing_files(&root().join(dir), &mut files);
        }
    }
    let cite = "docs/speed.md, ";
    let mut found = 0;
    for file in &files {
        let body = read(file);
        for (i, _) in body.match_indices(cite) {
            found += 1;
            // `(docs/speed.md, "Title")`: the section named, in quotes, up to the parenthesis
            let rest = &body[i + cite.len()..];
            let named = rest.split(')').next().unwrap_or("");
            let heading = named.strip_prefix('"').and_then(|n| n.strip_suffix('"'));
            assert!(
                heading.is_some_and(|h| headings.contains(&h)),
                "{} cites docs/speed.md, {named}: not one of its headings {headings:?}",
                file.display()
            );
        }
    }
    assert!(found >= 1, "tools/unit-build.sh cites a section of docs/speed.md");
}
