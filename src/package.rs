//! Packaging of `crane.fmu`: a zip with
//!
//! ```text
//! modelDescription.xml            generated from src/fmi/variables.rs
//! binaries/linux64/crane.so       the cdylib libcrane.so, renamed to the modelIdentifier
//! binaries/win64/crane.dll        the same cdylib built for x86_64-pc-windows-gnu (optional)
//! resources/README.txt            what the unit is
//! documentation/index.html        the variables table and the paper
//! ```
//!
//! Paths in the archive use forward slashes. The Linux binary is whatever
//! `cargo build --release` left next to the `crane` executable; the Windows one is what
//! `tools/build-windows.sh` left in `target/x86_64-pc-windows-gnu/release/crane.dll`.
//! Both are built from the same sources, so they carry the same GUID and one
//! `modelDescription.xml` describes both.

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
    #[error(
        "the win64 binary {0} does not exist: build it first with `bash tools/build-windows.sh`, \
         or package without it (`--platforms linux64`)"
    )]
    MissingWindowsLibrary(PathBuf),
    #[error("unknown platform {0:?}: the unit can carry linux64 and win64")]
    UnknownPlatform(String),
    #[error("platform {0} is given twice")]
    DuplicatePlatform(&'static str),
    #[error("the unit needs a binary for at least one platform (linux64, win64)")]
    NoPlatform,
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

/// A platform the unit carries a binary for, in FMI 2.0's naming (§2.3 of the standard:
/// `binaries/<platform>/<modelIdentifier>.<extension>`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Platform {
    /// 64-bit Linux, `binaries/linux64/crane.so`.
    Linux64,
    /// 64-bit Windows, `binaries/win64/crane.dll`.
    Win64,
}

impl Platform {
    /// Every platform, in the order they are written into the archive.
    pub const ALL: [Platform; 2] = [Platform::Linux64, Platform::Win64];

    /// The folder name under `binaries/`.
    pub fn name(self) -> &'static str {
        match self {
            Platform::Linux64 => "linux64",
            Platform::Win64 => "win64",
        }
    }

    /// The binary's path inside the archive.
    pub fn archive_path(self) -> String {
        let extension = match self {
            Platform::Linux64 => "so",
            Platform::Win64 => "dll",
        };
        format!("binaries/{}/{MODEL_IDENTIFIER}.{extension}", self.name())
    }

    /// Where the build leaves this platform's binary (see the module docs).
    pub fn default_binary(self) -> Result<PathBuf, PackageError> {
        match self {
            Platform::Linux64 => library_next_to_executable(),
            Platform::Win64 => {
                let dll = windows_library();
                if dll.is_file() { Ok(dll) } else { Err(PackageError::MissingWindowsLibrary(dll)) }
            }
        }
    }
}

impl std::str::FromStr for Platform {
    type Err = PackageError;

    fn from_str(s: &str) -> Result<Platform, PackageError> {
        Platform::ALL
            .into_iter()
            .find(|p| p.name() == s.trim())
            .ok_or_else(|| PackageError::UnknownPlatform(s.to_string()))
    }
}

/// Parses a comma-separated platform list such as `linux64,win64`.
pub fn parse_platforms(list: &str) -> Result<Vec<Platform>, PackageError> {
    let mut platforms: Vec<Platform> = Vec::new();
    for item in list.split(',').filter(|i| !i.trim().is_empty()) {
        let p: Platform = item.parse()?;
        if platforms.contains(&p) {
            return Err(PackageError::DuplicatePlatform(p.name()));
        }
        platforms.push(p);
    }
    if platforms.is_empty() {
        return Err(PackageError::NoPlatform);
    }
    Ok(platforms)
}

/// The Cargo target directory of the running executable (`target/` for
/// `target/<profile>/crane` and for a test executable in `target/<profile>/deps/`).
fn target_dir() -> PathBuf {
    let exe = std::env::current_exe().unwrap_or_default();
    let mut dir = exe.parent().unwrap_or(Path::new(".")).to_path_buf();
    if dir.file_name().is_some_and(|n| n == "deps") {
        dir.pop();
    }
    dir.parent().map(Path::to_path_buf).unwrap_or_else(|| PathBuf::from("target"))
}

/// `target/x86_64-pc-windows-gnu/release/crane.dll`: where `tools/build-windows.sh`
/// (and `cargo build --release --target x86_64-pc-windows-gnu`) leave the Windows cdylib.
pub fn windows_library() -> PathBuf {
    target_dir().join("x86_64-pc-windows-gnu").join("release").join(format!("{MODEL_IDENTIFIER}.dll"))
}

/// The platforms `crane fmu` packages when none are named: linux64 always, and win64 when
/// its DLL is built and not older than the Linux library. A DLL older than the library was
/// built from older sources (the build script builds the library first, then the DLL), and
/// a unit whose two binaries disagree is worse than one without Windows. The second value
/// says why win64 was left out, for the caller to print.
pub fn default_platforms(linux: &Path) -> (Vec<Platform>, Option<String>) {
    let dll = windows_library();
    let modified = |p: &Path| std::fs::metadata(p).and_then(|m| m.modified()).ok();
    match (modified(&dll), modified(linux)) {
        (None, _) => (
            vec![Platform::Linux64],
            Some(format!("win64 left out: {} is not built (bash tools/build-windows.sh)", dll.display())),
        ),
        (Some(d), Some(l)) if d < l => (
            vec![Platform::Linux64],
            Some(format!(
                "win64 left out: {} is older than {}; rebuild it with bash tools/build-windows.sh, \
                 or name it with --platforms linux64,win64",
                dll.display(),
                linux.display()
            )),
        ),
        _ => (vec![Platform::Linux64, Platform::Win64], None),
    }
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

/// Writes `crane.fmu` to `out` with `library` (a built `libcrane.so`) as its only binary.
pub fn write_fmu(out: &Path, library: &Path) -> Result<(), PackageError> {
    write_fmu_for(out, &[(Platform::Linux64, library.to_path_buf())])
}

/// Writes `crane.fmu` to `out` with one binary per platform (each given as the built file).
pub fn write_fmu_for(out: &Path, binaries: &[(Platform, PathBuf)]) -> Result<(), PackageError> {
    if binaries.is_empty() {
        return Err(PackageError::NoPlatform);
    }
    for (i, (platform, path)) in binaries.iter().enumerate() {
        if binaries[..i].iter().any(|(p, _)| p == platform) {
            return Err(PackageError::DuplicatePlatform(platform.name()));
        }
        if !path.is_file() {
            return Err(match platform {
                Platform::Linux64 => PackageError::MissingLibrary(path.clone()),
                Platform::Win64 => PackageError::MissingWindowsLibrary(path.clone()),
            });
        }
    }
    let io = |path: &Path| {
        let path = path.to_path_buf();
        move |source| PackageError::Io { path, source }
    };
    let mut files = Vec::with_capacity(binaries.len());
    for (platform, path) in binaries {
        files.push((platform.archive_path(), std::fs::read(path).map_err(io(path))?));
    }
    if let Some(dir) = out.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir).map_err(io(dir))?;
    }
    let file = File::create(out).map_err(io(out))?;
    let zerr = |source| PackageError::Zip { path: out.to_path_buf(), source };
    let mut zip = zip::ZipWriter::new(file);
    let text =
        SimpleFileOptions::default().compression_method(CompressionMethod::Deflated).unix_permissions(0o644);
    let exec = text.unix_permissions(0o755);
    let readme = resources_readme();
    let doc = documentation_html();
    let scripts: Vec<(String, &[u8], SimpleFileOptions)> =
        SCRIPTS.iter().map(|(name, body)| (format!("resources/{name}"), body.as_bytes(), text)).collect();
    let head = [("modelDescription.xml", description::model_description().as_bytes(), text)];
    let binaries = files.iter().map(|(name, data)| (name.as_str(), data.as_slice(), exec));
    let rest: [(&str, &[u8], SimpleFileOptions); 2] = [
        ("resources/README.txt", readme.as_bytes(), text),
        ("documentation/index.html", doc.as_bytes(), text),
    ];
    let entries = head
        .into_iter()
        .chain(binaries)
        .chain(rest)
        .chain(scripts.iter().map(|(n, d, o)| (n.as_str(), *d, *o)));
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

#[cfg(test)]
mod platform_tests {
    use super::*;

    #[test]
    fn platform_list_parses_and_rejects_unknown_duplicate_and_empty() {
        assert_eq!(parse_platforms("linux64,win64").unwrap(), vec![Platform::Linux64, Platform::Win64]);
        assert_eq!(parse_platforms(" win64 ").unwrap(), vec![Platform::Win64]);
        let unknown = parse_platforms("linux64,darwin64").unwrap_err().to_string();
        assert!(unknown.contains("\"darwin64\"") && unknown.contains("linux64 and win64"), "{unknown}");
        assert!(matches!(parse_platforms("win64,win64"), Err(PackageError::DuplicatePlatform("win64"))));
        assert!(matches!(parse_platforms(""), Err(PackageError::NoPlatform)));
        assert!(matches!(parse_platforms(",,"), Err(PackageError::NoPlatform)));
    }

    #[test]
    fn archive_paths_follow_fmi2_platform_folders() {
        assert_eq!(Platform::Linux64.archive_path(), "binaries/linux64/crane.so");
        assert_eq!(Platform::Win64.archive_path(), "binaries/win64/crane.dll");
    }

    /// A temporary directory of this test process, removed on drop.
    struct TempDir(PathBuf);
    impl TempDir {
        fn new(name: &str) -> TempDir {
            let dir = std::env::temp_dir().join(format!("crane-package-{name}-{}", std::process::id()));
            std::fs::create_dir_all(&dir).unwrap();
            TempDir(dir)
        }
    }
    impl Drop for TempDir {
        fn drop(&mut self) {
            let _ = std::fs::remove_dir_all(&self.0);
        }
    }

    #[test]
    fn both_binaries_land_in_their_platform_folders_byte_for_byte() {
        let tmp = TempDir::new("two");
        let (so, dll) = (tmp.0.join("libcrane.so"), tmp.0.join("crane.dll"));
        std::fs::write(&so, b"\x7fELF linux").unwrap();
        std::fs::write(&dll, b"MZ windows").unwrap();
        let out = tmp.0.join("crane.fmu");
        write_fmu_for(&out, &[(Platform::Linux64, so), (Platform::Win64, dll)]).unwrap();
        let mut zip = zip::ZipArchive::new(File::open(&out).unwrap()).unwrap();
        let mut read = |name: &str| {
            let mut data = Vec::new();
            std::io::Read::read_to_end(&mut zip.by_name(name).unwrap(), &mut data).unwrap();
            data
        };
        assert_eq!(read("binaries/linux64/crane.so"), b"\x7fELF linux");
        assert_eq!(read("binaries/win64/crane.dll"), b"MZ windows");
        assert!(!read("modelDescription.xml").is_empty());
    }

    #[test]
    fn a_missing_or_repeated_binary_is_an_error_naming_it() {
        let tmp = TempDir::new("missing");
        let so = tmp.0.join("libcrane.so");
        std::fs::write(&so, b"so").unwrap();
        let out = tmp.0.join("crane.fmu");
        let missing = tmp.0.join("nowhere/crane.dll");
        let err = write_fmu_for(&out, &[(Platform::Linux64, so.clone()), (Platform::Win64, missing.clone())])
            .unwrap_err();
        assert!(matches!(&err, PackageError::MissingWindowsLibrary(p) if *p == missing), "{err}");
        assert!(err.to_string().contains("tools/build-windows.sh"), "{err}");
        let twice = write_fmu_for(&out, &[(Platform::Linux64, so.clone()), (Platform::Linux64, so)]);
        assert!(matches!(twice, Err(PackageError::DuplicatePlatform("linux64"))));
        assert!(matches!(write_fmu_for(&out, &[]), Err(PackageError::NoPlatform)));
        assert!(!out.exists(), "nothing is written when an input is wrong");
    }
}
