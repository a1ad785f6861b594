//! What each feature set compiles, read from Cargo's own dependency graph (`cargo tree`, offline,
//! from Cargo.lock): the unit (`--no-default-features`) carries neither the packaging nor the
//! command line's dependencies; the packager of the first unit (`--features package` alone,
//! tools/demo.sh through tools/setup.sh's CRANE_PACKAGER=package) carries zip and clap for
//! `crane fmu` and none of what makes the whole command line slow to build: plots and their
//! fonts (plotters, font-kit, freetype), PDF figures (svg2pdf, usvg, fontdb), the studies' thread
//! pool (rayon) and progress bars (indicatif).

use std::collections::BTreeSet;
use std::process::Command;

/// The crates built for this host with `args` (normal dependencies only: what the library and
/// the binary link, not the tests' or build scripts').
fn crates(args: &[&str]) -> BTreeSet<String> {
    let cargo = std::env::var("CARGO").unwrap_or_else(|_| "cargo".into());
    let out = Command::new(cargo)
        .args(["tree", "--locked", "--offline", "--edges", "normal", "--prefix", "none", "--format", "{p}"])
        .args(args)
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .output()
        .expect("cargo runs");
    assert!(out.status.success(), "cargo tree {args:?} failed: {}", String::from_utf8_lossy(&out.stderr));
    String::from_utf8(out.stdout)
        .expect("cargo tree prints UTF-8")
        .lines()
        .filter_map(|l| l.split_whitespace().next())
        .map(str::to_string)
        .collect()
}

/// The `cli` feature's dependencies the packaging does not need.
const CLI_ONLY: [&str; 8] =
    ["plotters", "font-kit", "freetype-sys", "svg2pdf", "usvg", "fontdb", "rayon", "indicatif"];

#[test]
fn the_packager_builds_crane_fmu_without_the_command_lines_heavy_dependencies() {
    let package = crates(&["--no-default-features", "--features", "package"]);
    for needed in ["crane", "zip", "clap"] {
        assert!(package.contains(needed), "--features package lacks {needed}: {package:?}");
    }
    for heavy in CLI_ONLY {
        assert!(!package.contains(heavy), "--features package builds {heavy}, a dependency of cli alone");
    }
    // the library the unit needs is the same: the packager adds to it only what packages
    let unit = crates(&["--no-default-features"]);
    assert!(
        unit.is_subset(&package),
        "the unit's crates {:?} are not all in the packager's",
        unit.difference(&package)
    );
}

#[test]
fn the_unit_carries_neither_packaging_nor_command_line() {
    let unit = crates(&["--no-default-features"]);
    for absent in CLI_ONLY.iter().chain(&["zip", "clap"]) {
        assert!(!unit.contains(*absent), "the unit's library (--no-default-features) builds {absent}");
    }
}

#[test]
fn the_whole_command_line_still_has_every_dependency() {
    let cli = crates(&[]);
    for needed in CLI_ONLY.iter().chain(&["zip", "clap"]) {
        assert!(cli.contains(*needed), "the default features (cli) lack {needed}");
    }
}
