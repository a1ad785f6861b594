//! Packaging of `crane.fmu`: a zip with
//!
//! ```text
//! modelDescription.xml            generated from src/fmi/variables.rs
//! binaries/linux64/crane.so       the cdylib libcrane.so, renamed to the modelIdentifier
//! resources/README.txt            what the unit is
//! documentation/index.html        the variables table and the paper
//! ```
//!
//! Paths in the archive use forward slashes. The binary is whatever
//! `cargo build --release` left next to the `crane` executable.

use crate::fmi::description::{self, MODEL_IDENTIFIER, escape, real_text};
use crate::fmi::variables::{Causality, Initial, Start, Type, Variability, table};
use std::fs::File;
use std::io::Write;
use std::path::{Path, PathBuf};
use thiserror::Error;
use zip::CompressionMethod;
use zip::write::SimpleFileOptions;

/// Why the FMU could not be written.
#[derive(Debug, Error)]
pub enum PackageError {
    #[error(
        "the FMU binary {0} does not exist: build it first with `cargo build --release` \
         (the crane library is built as the cdylib libcrane.so next to the crane executable)"
    )]
    MissingLibrary(PathBuf),
    #[error("{path}: {source}")]
    Io { path: PathBuf, source: std::io::Error },
    #[error("writing the zip archive {path}: {source}")]
    Zip { path: PathBuf, source: zip::result::ZipError },
}

/// File name of the cdylib Cargo builds.
pub const LIBRARY_FILE: &str = "libcrane.so";

/// The cdylib next to the running executable (the same `target/<profile>` directory, or
/// its `deps/` subdirectory where Cargo builds it; from a test executable in `deps/`, the
/// directory above). The newest one wins: `cargo run --bin crane` rebuilds `deps/libcrane.so`
/// without always copying it up to `target/<profile>/`.
pub fn library_next_to_executable() -> Result<PathBuf, PackageError> {
    let exe = std::env::current_exe()
        .map_err(|source| PackageError::Io { path: PathBuf::from("(current executable)"), source })?;
    let dir = exe.parent().unwrap_or(Path::new("."));
    let candidates =
        [dir.join(LIBRARY_FILE), dir.join("deps").join(LIBRARY_FILE), dir.join("..").join(LIBRARY_FILE)];
    candidates
        .iter()
        .filter_map(|p| {
            let modified = std::fs::metadata(p).ok()?.modified().ok()?;
            p.is_file().then(|| (modified, p.clone()))
        })
        .max_by_key(|(modified, _)| *modified)
        .map(|(_, p)| p)
        .ok_or_else(|| PackageError::MissingLibrary(candidates[0].clone()))
}

/// Where `crane fmu` writes by default: `target/fmu/crane.fmu` beside `target/<profile>/`.
pub fn default_output() -> PathBuf {
    std::env::current_exe()
        .ok()
        .and_then(|exe| exe.parent()?.parent().map(|t| t.join("fmu").join("crane.fmu")))
        .unwrap_or_else(|| PathBuf::from("target/fmu/crane.fmu"))
}

/// `resources/README.txt`.
pub fn resources_readme() -> String {
    format!(
        "crane.fmu (FMI 2.0 Co-Simulation, modelIdentifier \"{MODEL_IDENTIFIER}\", GUID {})\n\n\
         An overhead crane's jib carrying a rigid container of sloshing liquid on a cable,\n\
         with the liquid replaced by its equivalent mechanical model (Graham & Rodriguez),\n\
         driven by a jib acceleration command: TORB (time-optimal rigid body), MSIC (the\n\
         multistep input command that leaves no residual sloshing) or an external input.\n\n\
         Reference: A. Alshaya, K. Alghanim, \"Command Shaping for Sloshing Suppression of a\n\
         Suspended Liquid Container\", ASME J. Dyn. Sys., Meas., Control 142(12), 121003\n\
         (2020), DOI 10.1115/1.4047957.\n\n\
         The .rhai files here are maneuver scripts: set the String parameter `maneuver`\n\
         to one of them (e.g. pick_place.rhai) and its legs drive the jib. They also run\n\
         as studies on the command line (`crane run`).\n\
         See documentation/index.html for the variables.\n",
        description::guid()
    )
}

/// `documentation/index.html`: the variables table, rendered from the same table as the XML.
pub fn documentation_html() -> String {
    let mut rows = String::new();
    for (vr, v) in table().iter().enumerate() {
        let causality = match v.causality {
            Causality::Parameter => "parameter",
            Causality::CalculatedParameter => "calculated parameter",
            Causality::Input => "input",
            Causality::Output => "output",
        };
        let variability = match v.variability {
            Variability::Fixed => "fixed",
            Variability::Tunable => "tunable",
            Variability::Continuous => "continuous",
        };
        let ty = match v.ty {
            Type::Real(_) => "Real".to_string(),
            Type::Integer { min, max } => format!("Integer {min}..{max}"),
            Type::Boolean => "Boolean".to_string(),
            Type::String => "String".to_string(),
            Type::Enumeration(e) => {
                let items: Vec<String> = e.items.iter().map(|i| format!("{}={}", i.name, i.value)).collect();
                format!("{} ({})", e.name, items.join(", "))
            }
        };
        let start = match (v.start(), v.initial) {
            (Some(Start::Real(x)), _) => real_text(x),
            (Some(Start::Integer(i)), _) => i.to_string(),
            (Some(Start::Boolean(b)), _) => b.to_string(),
            (Some(Start::String(text)), _) => format!("\"{text}\""),
            (None, Initial::Calculated) => "calculated".to_string(),
            (None, _) => String::new(),
        };
        rows.push_str(&format!(
            "<tr><td>{vr}</td><td><code>{}</code></td><td>{causality}</td><td>{variability}</td>\
             <td>{}</td><td>{}</td><td>{}</td><td>{}</td></tr>\n",
            escape(&v.name),
            escape(&ty),
            v.unit().map(|u| escape(u.name())).unwrap_or_default(),
            escape(&start),
            escape(&v.description)
        ));
    }
    format!(
        r#"<!DOCTYPE html>
<html lang="en">
<head><meta charset="utf-8"><title>crane.fmu</title>
<style>body{{font-family:sans-serif;max-width:70em;margin:2em auto}}table{{border-collapse:collapse}}td,th{{border:1px solid #ccc;padding:2px 6px;vertical-align:top}}</style>
</head>
<body>
<h1>crane.fmu</h1>
<p>FMI 2.0 Co-Simulation unit (modelIdentifier <code>{MODEL_IDENTIFIER}</code>, GUID <code>{guid}</code>):
an overhead crane's jib carrying a suspended container of sloshing liquid, driven by
a time-optimal rigid-body command (TORB), the multistep input command (MSIC) that
leaves no residual sloshing, or an external acceleration input.</p>
<p>Reference: A. Alshaya, K. Alghanim, "Command Shaping for Sloshing Suppression of a
Suspended Liquid Container", <i>ASME J. Dyn. Sys., Meas., Control</i> 142(12), 121003 (2020),
<a href="https://doi.org/10.1115/1.4047957">DOI 10.1115/1.4047957</a>.</p>
<p>The command is designed when initialization ends; the plant (eqs. 3a, 3b, or 5a, 5b) is
integrated inside fmi2DoStep by a Dormand&ndash;Prince 5(4) integrator that stops at every
switch time of the command. Bad parameters make fmi2ExitInitializationMode fail with a
message naming the parameter, its value and the allowed range.</p>
<h2>Variables</h2>
<table>
<tr><th>vr</th><th>name</th><th>causality</th><th>variability</th><th>type</th><th>unit</th><th>start</th><th>description</th></tr>
{rows}</table>
</body>
</html>
"#,
        guid = description::guid()
    )
}

/// The example scripts of `scripts/`, shipped in the unit's `resources/` (the `maneuver`
/// parameter names one of them, e.g. `pick_place.rhai`). A test checks none is missing.
pub const SCRIPTS: &[(&str, &str)] = &[
    ("comparison.rhai", include_str!("../scripts/comparison.rhai")),
    ("depths.rhai", include_str!("../scripts/depths.rhai")),
    ("disturbance.rhai", include_str!("../scripts/disturbance.rhai")),
    ("modes.rhai", include_str!("../scripts/modes.rhai")),
    ("pick_place.rhai", include_str!("../scripts/pick_place.rhai")),
    ("robust.rhai", include_str!("../scripts/robust.rhai")),
    ("sensitivity.rhai", include_str!("../scripts/sensitivity.rhai")),
    ("sine_fit.rhai", include_str!("../scripts/sine_fit.rhai")),
    ("step_length.rhai", include_str!("../scripts/step_length.rhai")),
    ("table2.rhai", include_str!("../scripts/table2.rhai")),
    ("table3.rhai", include_str!("../scripts/table3.rhai")),
    ("tradeoff.rhai", include_str!("../scripts/tradeoff.rhai")),
    ("unmodelled.rhai", include_str!("../scripts/unmodelled.rhai")),
    ("wall_force.rhai", include_str!("../scripts/wall_force.rhai")),
];

/// Writes `crane.fmu` to `out` with `library` (a built `libcrane.so`) as its binary.
pub fn write_fmu(out: &Path, library: &Path) -> Result<(), PackageError> {
    if !library.is_file() {
        return Err(PackageError::MissingLibrary(library.to_path_buf()));
    }
    let io = |path: &Path| {
        let path = path.to_path_buf();
        move |source| PackageError::Io { path, source }
    };
    let binary = std::fs::read(library).map_err(io(library))?;
    if let Some(dir) = out.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir).map_err(io(dir))?;
    }
    let file = File::create(out).map_err(io(out))?;
    let zerr = |source| PackageError::Zip { path: out.to_path_buf(), source };
    let mut zip = zip::ZipWriter::new(file);
    let text =
        SimpleFileOptions::default().compression_method(CompressionMethod::Deflated).unix_permissions(0o644);
    let exec = text.unix_permissions(0o755);
    let so_name = format!("binaries/linux64/{MODEL_IDENTIFIER}.so");
    let readme = resources_readme();
    let doc = documentation_html();
    let scripts: Vec<(String, &[u8], SimpleFileOptions)> =
        SCRIPTS.iter().map(|(name, body)| (format!("resources/{name}"), body.as_bytes(), text)).collect();
    let entries: [(&str, &[u8], SimpleFileOptions); 4] = [
        ("modelDescription.xml", description::model_description().as_bytes(), text),
        (&so_name, &binary, exec),
        ("resources/README.txt", readme.as_bytes(), text),
        ("documentation/index.html", doc.as_bytes(), text),
    ];
    let entries = entries.into_iter().chain(scripts.iter().map(|(n, d, o)| (n.as_str(), *d, *o)));
    for (name, data, options) in entries {
        zip.start_file(name, options).map_err(zerr)?;
        zip.write_all(data).map_err(io(out))?;
    }
    zip.finish().map_err(zerr)?;
    Ok(())
}

#[cfg(test)]
mod script_list_tests {
    use super::SCRIPTS;

    #[test]
    fn every_script_in_scripts_is_shipped() {
        let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("scripts");
        let mut on_disk: Vec<String> = std::fs::read_dir(&dir)
            .unwrap()
            .filter_map(|e| e.ok()?.file_name().into_string().ok())
            .filter(|n| n.ends_with(".rhai"))
            .collect();
        on_disk.sort();
        let shipped: Vec<String> = SCRIPTS.iter().map(|(n, _)| n.to_string()).collect();
        assert_eq!(shipped, on_disk, "src/package.rs SCRIPTS must list every scripts/*.rhai");
    }
}
