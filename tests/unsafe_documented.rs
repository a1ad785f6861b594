//! Every `unsafe` block and `unsafe impl` of the crate (library, binary, tests, benches) says
//! why it is sound in a `// SAFETY:` comment directly above it, and Cargo.toml's `[lints]`
//! deny the lints that hold every build to it (clippy's `undocumented_unsafe_blocks` and
//! `missing_safety_doc`, rustc's `unsafe_op_in_unsafe_fn`), so that a new block without its
//! reason fails `cargo clippy -- -D warnings` and the check below.

use std::path::{Path, PathBuf};

fn root() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

/// The Rust sources under `dir`, recursively.
fn sources(dir: &Path, out: &mut Vec<PathBuf>) {
    for entry in std::fs::read_dir(dir).unwrap_or_else(|e| panic!("{}: {e}", dir.display())) {
        let path = entry.expect("a directory entry").path();
        if path.is_dir() {
            sources(&path, out);
        } else if path.extension().is_some_and(|e| e == "rs") {
            out.push(path);
        }
    }
}

/// The value of `key` in the table `[table]` of a TOML text (None when either is absent).
fn toml_value<'a>(text: &'a str, table: &str, key: &str) -> Option<&'a str> {
    let header = format!("[{table}]");
    let mut inside = false;
    for line in text.lines().map(str::trim) {
        if line.starts_with('[') {
            inside = line == header;
        } else if inside {
            match line.split_once('=') {
                Some((k, v)) if k.trim() == key => return Some(v.trim()),
                _ => {}
            }
        }
    }
    None
}

#[test]
fn cargo_toml_denies_undocumented_unsafe_for_every_target() {
    let toml = std::fs::read_to_string(root().join("Cargo.toml")).expect("Cargo.toml");
    for (table, key) in [
        ("lints.rust", "unsafe_op_in_unsafe_fn"),
        ("lints.clippy", "undocumented_unsafe_blocks"),
        ("lints.clippy", "missing_safety_doc"),
    ] {
        assert_eq!(
            toml_value(&toml, table, key),
            Some("\"deny\""),
            "[{table}] {key} = \"deny\" in Cargo.toml"
        );
    }
}

#[test]
fn every_unsafe_block_has_a_safety_comment_above_it() {
    // spelled in two parts, so that this file's own patterns are not blocks
    let block = concat!("unsafe", " {");
    let implementation = concat!("unsafe", " impl");
    let mut files = Vec::new();
    for dir in ["src", "tests", "benches"] {
        sources(&root().join(dir), &mut files);
    }
    let (mut blocks, mut missing) = (0, Vec::new());
    for file in &files {
        let text = std::fs::read_to_string(file).expect("a source file");
        let lines: Vec<&str> = text.lines().collect();
        for (i, line) in lines.iter().enumerate() {
            // the code of the line, not a comment after it
            let code = line.split("//").next().unwrap_or("");
            if !(code.contains(block) || code.trim_start().starts_with(implementation)) {
                continue;
            }
            blocks += 1;
            // the comment lines directly above, nearest first
            let documented = lines[..i]
                .iter()
                .rev()
                .take_while(|l| l.trim_start().starts_with("//"))
                .any(|l| l.contains("SAFETY:"));
            if !documented {
                missing.push(format!("{}:{}: {}", file.display(), i + 1, line.trim()));
            }
        }
    }
    // the crate has unsafe code (the C functions, the SIMD paths, their tests): a scan that
    // found none would be looking in the wrong place
    assert!(blocks > 100, "only {blocks} unsafe blocks found under src/, tests/, benches/");
    assert!(
        missing.is_empty(),
        "{} of {blocks} without a SAFETY comment:\n{}",
        missing.len(),
        missing.join("\n")
    );
}
