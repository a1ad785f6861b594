//! Packaging of `crane.fmu` (FMI 2.0) and `crane-fmi3.fmu` (FMI 3.0). `crane.fmu` is a zip with
//!
//! ```text
//! modelDescription.xml            generated from src/fmi/variables.rs
//! binaries/linux64/crane.so       the cdylib libcrane.so, renamed to the modelIdentifier
//! binaries/win64/crane.dll        the same cdylib built for x86_64-pc-windows-gnu (optional)
//! resources/README.txt            the commands and every variable, from the table
//! resources/*.rhai                the maneuver scripts (not the studies)
//! documentation/index.html        the same as tables, and the paper
//! ```
//!
//! Paths in the archive use forward slashes. Each platform's binary is given
//! ([`Binary`]); the Linux one is by default the portable build
//! ([`portable_linux_library`]: `--lib --no-default-features` for glibc 2.28,
//! built by tools/setup.sh); the Windows one is what `tools/build-windows.sh`
//! left in `target/x86_64-pc-windows-gnu/release/crane.dll` ([`windows_library`]).
//! Both are built from the same sources, so one `modelDescription.xml` describes
//! both; packaging refuses a binary that does not carry the GUID of this
//! modelDescription (a stale build).
//!
//! `crane-fmi3.fmu` ([`write_fmu3`], written beside it: [`fmi3_output`]) holds the same
//! library, which exports the `fmi3*` functions too, under the FMI 3.0 platform folders
//! (`binaries/x86_64-linux/crane.so`, `binaries/x86_64-windows/crane.dll`), the FMI 3.0
//! `modelDescription.xml` (`modelDescription/modelDescription3.xml`) and the same resources
//! and documentation; packaging refuses a binary without its instantiation token. It can also
//! carry `binaries/aarch64-linux/crane.so` (the cdylib `tools/build-aarch64.sh` left in
//! `target/aarch64-unknown-linux-gnu/release/libcrane.so`, [`aarch64_linux_library`]): FMI 2.0
//! names no folder for aarch64 Linux, so `crane.fmu` goes without it.

use crate::fmi::description::{self, MODEL_IDENTIFIER, escape};
use crate::fmi::logger::Category;
use crate::fmi::variables::{Causality, ENUM_TYPES, Initial, Type, Variable, table};
use std::fmt::Write as _;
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
        "the FMU binary {0} does not exist: build it first with `bash tools/setup.sh` (the portable \
         Linux library, tools/unit-build.sh: cargo-zigbuild rustc --release --locked --lib \
         --crate-type cdylib --no-default-features --target x86_64-unknown-linux-gnu.2.28) or give its path with --linux64-binary"
    )]
    MissingLibrary(PathBuf),
    #[error(
        "{path} does not carry this modelDescription's GUID {guid}: it was built from other sources; \
         rebuild it (bash tools/setup.sh) and package again"
    )]
    StaleLibrary { path: PathBuf, guid: String },
    #[error(
        "the win64 binary {0} does not exist: build it first with `bash tools/build-windows.sh`, \
         or package without it (`--platforms linux64`)"
    )]
    MissingWindowsLibrary(PathBuf),
    #[error(
        "the aarch64-linux binary {0} does not exist: build it first with `bash tools/build-aarch64.sh`, \
         or package without it (`--platforms linux64`)"
    )]
    MissingAarch64Library(PathBuf),
    #[error("unknown platform {0:?}: the unit can carry linux64, win64 and aarch64-linux (all: every one)")]
    UnknownPlatform(String),
    #[error("platform {0} is given twice")]
    DuplicatePlatform(&'static str),
    #[error("the unit needs a binary for at least one platform (linux64, win64, aarch64-linux)")]
    NoPlatform,
    #[error(
        "the FMI 2.0 unit needs a binary for linux64 or win64: FMI 2.0 names no platform folder for \
         aarch64-linux, which only the FMI 3.0 unit carries"
    )]
    NoFmi2Platform,
    #[error("{path}: {source}")]
    Io { path: PathBuf, source: std::io::Error },
    #[error("writing the zip archive {path}: {source}")]
    Zip { path: PathBuf, source: zip::result::ZipError },
}

/// File name of the cdylib Cargo builds.
pub const LIBRARY_FILE: &str = "libcrane.so";

/// The platforms a unit can carry a binary for (`binaries/<name>/crane.<ext>`, FMI 2.0 §2.3).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Platform {
    /// x86_64 Linux, glibc 2.28 or newer: `binaries/linux64/crane.so`.
    Linux64,
    /// 64-bit Windows: `binaries/win64/crane.dll`.
    Win64,
    /// aarch64 (ARMv8-A, 64-bit) Linux, glibc 2.28 or newer: `binaries/aarch64-linux/crane.so`
    /// in the FMI 3.0 unit only (FMI 2.0 has no name for it).
    Aarch64Linux,
}

impl Platform {
    /// Every platform, in the order they are written into the archive.
    pub const ALL: [Platform; 3] = [Platform::Linux64, Platform::Win64, Platform::Aarch64Linux];

    /// The platform's name in `--platforms`: its FMI 2.0 folder under `binaries/`, or its FMI 3.0
    /// one where FMI 2.0 has none.
    pub fn name(self) -> &'static str {
        self.fmi2_name().unwrap_or_else(|| self.fmi3_name())
    }

    /// The platform's folder under `binaries/` in an FMI 2.0 unit (FMI 2.0 §2.3), if FMI 2.0
    /// names one.
    pub fn fmi2_name(self) -> Option<&'static str> {
        match self {
            Platform::Linux64 => Some("linux64"),
            Platform::Win64 => Some("win64"),
            Platform::Aarch64Linux => None,
        }
    }

    /// The shared library's extension.
    pub fn extension(self) -> &'static str {
        match self {
            Platform::Linux64 | Platform::Aarch64Linux => "so",
            Platform::Win64 => "dll",
        }
    }

    /// The binary's path in an FMI 2.0 unit, if FMI 2.0 names the platform.
    pub fn archive_path(self) -> Option<String> {
        self.fmi2_name().map(|name| format!("binaries/{name}/{MODEL_IDENTIFIER}.{}", self.extension()))
    }

    /// The platform's folder under `binaries/` in an FMI 3.0 unit (FMI 3.0 §2.5.1.1).
    pub fn fmi3_name(self) -> &'static str {
        match self {
            Platform::Linux64 => "x86_64-linux",
            Platform::Win64 => "x86_64-windows",
            Platform::Aarch64Linux => "aarch64-linux",
        }
    }

    /// The binary's path in an FMI 3.0 unit (every platform has one).
    pub fn fmi3_archive_path(self) -> Option<String> {
        Some(format!("binaries/{}/{MODEL_IDENTIFIER}.{}", self.fmi3_name(), self.extension()))
    }

    /// Where the build leaves this platform's binary (see the module docs).
    pub fn default_binary(self) -> Result<PathBuf, PackageError> {
        match self {
            Platform::Linux64 => portable_linux_library(),
            Platform::Win64 => {
                let dll = windows_library();
                if dll.is_file() { Ok(dll) } else { Err(PackageError::MissingWindowsLibrary(dll)) }
            }
            Platform::Aarch64Linux => {
                let so = aarch64_linux_library();
                if so.is_file() { Ok(so) } else { Err(PackageError::MissingAarch64Library(so)) }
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

/// Parses a comma-separated platform list such as `linux64,win64`; `all` is every platform
/// ([`Platform::ALL`]).
pub fn parse_platforms(list: &str) -> Result<Vec<Platform>, PackageError> {
    if list.trim() == "all" {
        return Ok(Platform::ALL.to_vec());
    }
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
/// leaves the Windows cdylib.
pub fn windows_library() -> PathBuf {
    target_dir().join("x86_64-pc-windows-gnu").join("release").join(format!("{MODEL_IDENTIFIER}.dll"))
}

/// `target/aarch64-unknown-linux-gnu/release/libcrane.so`: where `tools/build-aarch64.sh`
/// leaves the aarch64 Linux cdylib.
pub fn aarch64_linux_library() -> PathBuf {
    target_dir().join("aarch64-unknown-linux-gnu").join("release").join(LIBRARY_FILE)
}

/// The platforms `crane fmu` packages when none are named: linux64 always, and win64 when
/// its DLL is built and not older than the Linux library (the build script builds the
/// library first, then the DLL; an older DLL was built from older sources). The second value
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

/// One platform's built library, to be packaged.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Binary {
    pub platform: Platform,
    pub path: PathBuf,
}

/// Target directory of the portable Linux build, below Cargo's `target/`: what
/// `tools/unit-build.sh` writes with `cargo-zigbuild rustc --release --locked --lib --crate-type
/// cdylib --no-default-features --target x86_64-unknown-linux-gnu.2.28` (the glibc version is not part of the folder).
pub const PORTABLE_LINUX_DIR: &str = "x86_64-unknown-linux-gnu/release";

/// The portable Linux build, `target/x86_64-unknown-linux-gnu/release/libcrane.so`, found
/// from the running executable (`target/<profile>/crane` or a test in `target/<profile>/deps`).
pub fn portable_linux_library() -> Result<PathBuf, PackageError> {
    let exe = std::env::current_exe()
        .map_err(|source| PackageError::Io { path: PathBuf::from("(current executable)"), source })?;
    let candidates: Vec<PathBuf> = exe
        .ancestors()
        .skip(2)
        .take(2)
        .map(|target| target.join(PORTABLE_LINUX_DIR).join(LIBRARY_FILE))
        .collect();
    candidates.iter().find(|p| p.is_file()).cloned().ok_or_else(|| {
        PackageError::MissingLibrary(
            candidates.first().cloned().unwrap_or_else(|| PathBuf::from(LIBRARY_FILE)),
        )
    })
}

/// The cdylib next to the running executable (the same `target/<profile>` directory, or
/// its `deps/` subdirectory where Cargo builds it; from a test executable in `deps/`, the
/// directory above): the default-feature build, for tests that package in-tree. The newest
/// one wins: `cargo run --bin crane` rebuilds `deps/libcrane.so` without always copying it
/// up to `target/<profile>/`.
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

/// Text of a variable's type: `Real [unit]`, `Integer min..max` (FMI 3.0: `Float64 [unit]`,
/// `Int32 min..max`), an enumeration with its items.
fn type_text(v: &Variable, fmi3: bool) -> String {
    let (real, integer) = if fmi3 { ("Float64", "Int32") } else { ("Real", "Integer") };
    match v.ty() {
        Type::Real(u) => format!("{real} [{}]", u.name()),
        Type::Integer { min, max } => format!("{integer} {min}..{max}"),
        Type::Boolean => "Boolean".to_string(),
        Type::String => "String".to_string(),
        Type::Enumeration(e) => {
            let items: Vec<String> = e.items.iter().map(|i| format!("{}={}", i.name, i.value)).collect();
            format!("{} ({})", e.name, items.join(", "))
        }
    }
}

/// Text of a variable's start value as the XML gives it ("calculated" for calculated ones,
/// empty for none; a String's in quotes).
fn start_text(v: &Variable) -> String {
    match (description::start_value(v), v.ty(), v.initial) {
        (Some(text), Type::String, _) => format!("\"{text}\""),
        (Some(text), ..) => text,
        (None, _, Initial::Calculated) => "calculated".to_string(),
        (None, ..) => String::new(),
    }
}

/// The sections of the documentation: heading and the causality it lists.
const SECTIONS: [(&str, Causality); 6] = [
    ("Parameters", Causality::Parameter),
    ("Inputs", Causality::Input),
    ("Outputs", Causality::Output),
    ("Calculated parameters (set when initialization ends)", Causality::CalculatedParameter),
    (
        "Model Exchange: the Psi quadrature state and the derivatives of the 65 continuous states",
        Causality::Local,
    ),
    ("Independent variable", Causality::Independent),
];

/// What a maneuver script may call (the unit's engine has nothing else).
const MANEUVER_FUNCTIONS: [(&str, &str); 5] = [
    ("crane(), crane(#{ h: 0.2, ... })", "a plant: the defaults of Table 1, entries changed by the map"),
    (
        "torb(), msic(#{ ... }), sine(), zvmm(), tozv(), zv(), zvd(), zvdd(), ei(), ei2(), mzv(), robust()",
        "the commands, with the design options of the map",
    ),
    ("move_to(x, command)", "a leg: move the jib to x [m] with the command, designed for the level in force"),
    ("dwell(seconds)", "a leg: stand still"),
    ("set_level(h)", "a leg: the liquid level becomes h [m] (filling or pouring while standing still)"),
];

/// `resources/README.txt`: the unit, its commands, every variable, the maneuver scripts and
/// the log categories, generated from the variable table.
pub fn resources_readme() -> String {
    readme(false)
}

/// The unit's name, interface and identity, as the README and the documentation open with.
fn unit_title(fmi3: bool) -> String {
    if fmi3 {
        format!(
            "crane-fmi3.fmu (FMI 3.0 Co-Simulation and Model Exchange, modelIdentifier \"{MODEL_IDENTIFIER}\", \
             instantiationToken {})",
            description::instantiation_token()
        )
    } else {
        format!(
            "crane.fmu (FMI 2.0 Co-Simulation and Model Exchange, modelIdentifier \"{MODEL_IDENTIFIER}\", GUID {})",
            description::guid()
        )
    }
}

/// `resources/README.txt` of the FMI 2.0 unit, or of the FMI 3.0 one (`fmi3`).
fn readme(fmi3: bool) -> String {
    let title = unit_title(fmi3);
    let set_as = if fmi3 { "Int64" } else { "Integer" };
    let mut out = format!(
        "{title}\n\n\
         An overhead crane's jib carrying a rigid container of sloshing liquid on a cable,\n\
         with the liquid replaced by its equivalent mechanical model (Graham & Rodriguez),\n\
         driven by a jib acceleration command designed when initialization ends.\n\n\
         Reference: A. Alshaya, K. Alghanim, \"Command Shaping for Sloshing Suppression of a\n\
         Suspended Liquid Container\", ASME J. Dyn. Sys., Meas., Control 142(12), 121003\n\
         (2020), DOI 10.1115/1.4047957.\n",
    );
    for e in ENUM_TYPES {
        let _ = writeln!(out, "\n{} ({}), set as {set_as}:", e.name, e.description);
        for i in e.items {
            let _ = writeln!(out, "  {:>2} {:<9} {}", i.value, i.name, i.description);
        }
    }
    for (heading, causality) in SECTIONS {
        let _ = writeln!(out, "\n{heading}: name, value reference, type, start, description");
        for v in table().iter().filter(|v| v.causality == causality) {
            let start = start_text(v);
            let start = if start.is_empty() { String::new() } else { format!(", start {start}") };
            let _ =
                writeln!(out, "  {} (vr {}, {}{start}): {}", v.name, v.vr, type_text(v, fmi3), v.description);
        }
    }
    out.push_str(
        "\nManeuver scripts: the .rhai files here are maneuvers. Set the String parameter\n\
         `maneuver` to one of them (e.g. pick_place.rhai) or to an absolute path, and its\n\
         legs drive the jib; the script sees the unit's plant as `plant`. A script may use:\n",
    );
    for (call, what) in MANEUVER_FUNCTIONS {
        let _ = writeln!(out, "  {call}\n      {what}");
    }
    out.push_str(
        "and rhai's arithmetic; legs join with `+`. What it prints goes to the logger.\n\nLog categories:\n",
    );
    for c in Category::ALL {
        let _ = writeln!(out, "  {}: {}", c.name(), c.description());
    }
    out.push_str("\nSee documentation/index.html for the same as a table.\n");
    out
}

/// `documentation/index.html`: the commands and every variable, rendered from the same table
/// as the XML.
pub fn documentation_html() -> String {
    documentation(false)
}

/// `documentation/index.html` of the FMI 2.0 unit, or of the FMI 3.0 one (`fmi3`).
fn documentation(fmi3: bool) -> String {
    let (unit, interface, id_name, id, prefix) = if fmi3 {
        ("crane-fmi3.fmu", "FMI 3.0", "instantiationToken", description::instantiation_token(), "fmi3")
    } else {
        ("crane.fmu", "FMI 2.0", "GUID", description::guid(), "fmi2")
    };
    let set_as = if fmi3 { "Int64" } else { "Integer" };
    let mut sections = String::new();
    for e in ENUM_TYPES {
        let _ = writeln!(
            sections,
            "<h2>{} <small>({}, set as {set_as})</small></h2>\n<table>\n<tr><th>value</th><th>name</th><th>description</th></tr>",
            escape(e.name),
            escape(e.description)
        );
        for i in e.items {
            let _ = writeln!(
                sections,
                "<tr><td>{}</td><td><code>{}</code></td><td>{}</td></tr>",
                i.value,
                escape(i.name),
                escape(i.description)
            );
        }
        sections.push_str("</table>\n");
    }
    for (heading, causality) in SECTIONS {
        let _ = writeln!(
            sections,
            "<h2>{}</h2>\n<table>\n<tr><th>vr</th><th>name</th><th>causality</th><th>variability</th>\
             <th>type</th><th>unit</th><th>start</th><th>description</th></tr>",
            escape(heading)
        );
        for v in table().iter().filter(|v| v.causality == causality) {
            let _ = writeln!(
                sections,
                "<tr><td>{}</td><td><code>{}</code></td><td>{}</td><td>{}</td>\
                 <td>{}</td><td>{}</td><td>{}</td><td>{}</td></tr>",
                v.vr,
                escape(v.name),
                description::causality_name(v.causality),
                description::variability_name(v.variability),
                escape(&type_text(v, fmi3)),
                v.unit().map(|u| escape(u.name())).unwrap_or_default(),
                escape(&start_text(v)),
                escape(v.description)
            );
        }
        sections.push_str("</table>\n");
    }
    sections.push_str("<h2>Maneuver scripts</h2>\n<p>The <code>.rhai</code> files in <code>resources/</code> are maneuvers: set the String parameter <code>maneuver</code> to one of them (or an absolute path) and its legs drive the jib; the script sees the unit's plant as <code>plant</code>. What it prints goes to the logger (category <code>logScript</code>). A script may use rhai's arithmetic and:</p>\n<table>\n");
    for (call, what) in MANEUVER_FUNCTIONS {
        let _ =
            writeln!(sections, "<tr><td><code>{}</code></td><td>{}</td></tr>", escape(call), escape(what));
    }
    sections.push_str("</table>\n<h2>Log categories</h2>\n<table>\n");
    for c in Category::ALL {
        let _ = writeln!(
            sections,
            "<tr><td><code>{}</code></td><td>{}</td></tr>",
            c.name(),
            escape(c.description())
        );
    }
    sections.push_str("</table>\n");
    format!(
        r#"<!DOCTYPE html>
<html lang="en">
<head><meta charset="utf-8"><title>{unit}</title>
<style>body{{font-family:sans-serif;max-width:70em;margin:2em auto}}table{{border-collapse:collapse}}td,th{{border:1px solid #ccc;padding:2px 6px;vertical-align:top}}</style>
</head>
<body>
<h1>{unit}</h1>
<p>{interface} Co-Simulation and Model Exchange unit (modelIdentifier <code>{MODEL_IDENTIFIER}</code>, {id_name} <code>{id}</code>):
an overhead crane's jib carrying a suspended container of sloshing liquid, driven by
one of the commands below (the multistep input command, MSIC, by default), an external
acceleration input, or the legs of a maneuver script.</p>
<p>Reference: A. Alshaya, K. Alghanim, "Command Shaping for Sloshing Suppression of a
Suspended Liquid Container", <i>ASME J. Dyn. Sys., Meas., Control</i> 142(12), 121003 (2020),
<a href="https://doi.org/10.1115/1.4047957">DOI 10.1115/1.4047957</a>.</p>
<p>The command is designed when initialization ends; the plant (eqs. 3a, 3b, or 5a, 5b) is
integrated inside {prefix}DoStep by DOP853 (Dormand&ndash;Prince 5(4) on pieces of the command
under 10 ms and under an external input), stopping at every switch time of the command. Bad parameters make {prefix}ExitInitializationMode fail with a
message naming the parameter, its value and the allowed range.</p>
{sections}
</body>
</html>
"#
    )
}

/// The maneuver scripts of `scripts/`, shipped in the unit's `resources/` (the `maneuver`
/// parameter names one of them). The studies stay out: they need the command line's bindings.
/// A test checks that exactly the scripts that evaluate as maneuvers in the unit are here.
pub const MANEUVERS: &[(&str, &str)] = &[("pick_place.rhai", include_str!("../scripts/pick_place.rhai"))];

/// Writes `crane.fmu` to `out` with one binary per platform that FMI 2.0 names (the others
/// are left out: see [`Platform::fmi2_name`]).
pub fn write_fmu(out: &Path, binaries: &[Binary]) -> Result<(), PackageError> {
    let texts = [description::model_description().to_string(), resources_readme(), documentation_html()];
    // FMI 2.0 names no folder for every platform (aarch64-linux): those binaries stay out
    let named: Vec<Binary> = binaries.iter().filter(|b| b.platform.fmi2_name().is_some()).cloned().collect();
    if named.is_empty() && !binaries.is_empty() {
        return Err(PackageError::NoFmi2Platform);
    }
    write_unit(out, &named, &texts, description::guid(), Platform::archive_path)
}

/// Writes `crane-fmi3.fmu` to `out` with one binary per platform (the same libraries as
/// [`write_fmu`]'s).
pub fn write_fmu3(out: &Path, binaries: &[Binary]) -> Result<(), PackageError> {
    let texts = [description::model_description3().to_string(), readme(true), documentation(true)];
    write_unit(out, binaries, &texts, description::instantiation_token(), Platform::fmi3_archive_path)
}

/// Where the FMI 3.0 unit goes beside the FMI 2.0 unit `out`: `crane.fmu` → `crane-fmi3.fmu`
/// in the same folder.
pub fn fmi3_output(out: &Path) -> PathBuf {
    let stem = out.file_stem().map_or_else(|| "crane".into(), |s| s.to_string_lossy().into_owned());
    out.with_file_name(format!("{stem}-fmi3.fmu"))
}

/// Writes a unit: `texts` are its modelDescription.xml (whose GUID or instantiation token is
/// `token`: every binary must carry it), resources/README.txt and documentation/index.html;
/// each binary goes to `archive_path(platform)`.
fn write_unit(
    out: &Path,
    binaries: &[Binary],
    texts: &[String; 3],
    token: &str,
    archive_path: fn(Platform) -> Option<String>,
) -> Result<(), PackageError> {
    let io = |path: &Path| {
        let path = path.to_path_buf();
        move |source| PackageError::Io { path, source }
    };
    if binaries.is_empty() {
        return Err(PackageError::NoPlatform);
    }
    let guid = token;
    let mut libraries = Vec::with_capacity(binaries.len());
    for (i, b) in binaries.iter().enumerate() {
        if binaries[..i].iter().any(|o| o.platform == b.platform) {
            return Err(PackageError::DuplicatePlatform(b.platform.name()));
        }
        if !b.path.is_file() {
            return Err(match b.platform {
                Platform::Linux64 => PackageError::MissingLibrary(b.path.clone()),
                Platform::Win64 => PackageError::MissingWindowsLibrary(b.path.clone()),
                Platform::Aarch64Linux => PackageError::MissingAarch64Library(b.path.clone()),
            });
        }
        let bytes = std::fs::read(&b.path).map_err(io(&b.path))?;
        if !bytes.windows(guid.len()).any(|w| w == guid.as_bytes()) {
            return Err(PackageError::StaleLibrary { path: b.path.clone(), guid: guid.to_string() });
        }
        // the callers pass only binaries their version names a folder for
        let Some(name) = archive_path(b.platform) else {
            return Err(PackageError::NoFmi2Platform);
        };
        libraries.push((name, bytes));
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
    let [xml, readme, doc] = texts;
    let mut entries: Vec<(String, &[u8], SimpleFileOptions)> = vec![
        ("modelDescription.xml".into(), xml.as_bytes(), text),
        ("resources/README.txt".into(), readme.as_bytes(), text),
        ("documentation/index.html".into(), doc.as_bytes(), text),
    ];
    entries.extend(libraries.iter().map(|(name, bytes)| (name.clone(), bytes.as_slice(), exec)));
    entries.extend(MANEUVERS.iter().map(|(name, body)| (format!("resources/{name}"), body.as_bytes(), text)));
    for (name, data, options) in entries {
        zip.start_file(name, options).map_err(zerr)?;
        zip.write_all(data).map_err(io(out))?;
    }
    zip.finish().map_err(zerr)?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::Params;
    use std::sync::Arc;

    fn scripts_on_disk() -> Vec<(String, PathBuf)> {
        let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("scripts");
        let mut on_disk: Vec<(String, PathBuf)> = std::fs::read_dir(&dir)
            .unwrap()
            .filter_map(|e| {
                let e = e.ok()?;
                let name = e.file_name().into_string().ok()?;
                name.ends_with(".rhai").then(|| (name, e.path()))
            })
            .collect();
        on_disk.sort();
        on_disk
    }

    #[test]
    fn exactly_the_maneuvers_are_shipped() {
        let p = Params::default();
        let mut maneuvers = Vec::new();
        for (name, path) in scripts_on_disk() {
            // the unit's own engine: a study calls bindings it does not have and fails
            if crate::script::eval_maneuver(&path, &p, Arc::new(|_: &str| {})).is_ok() {
                maneuvers.push(name);
            }
        }
        let shipped: Vec<String> = MANEUVERS.iter().map(|(n, _)| n.to_string()).collect();
        assert_eq!(shipped, maneuvers, "src/package.rs MANEUVERS must list the maneuver scripts, no study");
    }

    #[test]
    fn readme_and_documentation_list_every_variable_and_item() {
        let readme = resources_readme();
        let html = documentation_html();
        for v in table() {
            assert!(readme.contains(&format!("  {} (vr {}, ", v.name, v.vr)), "README.txt lacks {}", v.name);
            assert!(readme.contains(v.description), "README.txt lacks the description of {}", v.name);
            let row = format!("<tr><td>{}</td><td><code>{}</code></td>", v.vr, escape(v.name));
            assert!(html.contains(&row), "index.html lacks {}", v.name);
            assert!(html.contains(&escape(v.description)), "index.html lacks the description of {}", v.name);
        }
        for e in ENUM_TYPES {
            for i in e.items {
                assert!(
                    readme.contains(&format!(" {} {:<9} {}", i.value, i.name, i.description)),
                    "{}",
                    i.name
                );
                assert!(html.contains(&format!("<code>{}</code>", i.name)), "{}", i.name);
            }
        }
        for c in Category::ALL {
            assert!(readme.contains(c.name()) && html.contains(c.name()), "{}", c.name());
        }
    }

    #[test]
    fn a_library_without_this_guid_is_refused() {
        let dir = std::env::temp_dir().join(format!("crane-package-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let lib = dir.join("libcrane.so");
        std::fs::write(&lib, b"not the library of this modelDescription").unwrap();
        let out = dir.join("crane.fmu");
        let err = write_fmu(&out, &[Binary { platform: Platform::Linux64, path: lib }]).unwrap_err();
        assert!(matches!(err, PackageError::StaleLibrary { .. }), "{err}");
        assert!(!out.exists());
        let err = write_fmu(&out, &[Binary { platform: Platform::Linux64, path: dir.join("none.so") }])
            .unwrap_err();
        assert!(matches!(err, PackageError::MissingLibrary(_)), "{err}");
        std::fs::remove_dir_all(&dir).ok();
    }

    #[test]
    fn platform_list_parses_and_rejects_unknown_duplicate_and_empty() {
        assert_eq!(parse_platforms("linux64,win64").unwrap(), vec![Platform::Linux64, Platform::Win64]);
        assert_eq!(parse_platforms(" win64 ").unwrap(), vec![Platform::Win64]);
        let unknown = parse_platforms("linux64,darwin64").unwrap_err().to_string();
        assert!(unknown.contains("\"darwin64\"") && unknown.contains("win64 and aarch64-linux"), "{unknown}");
        assert_eq!(parse_platforms("aarch64-linux").unwrap(), vec![Platform::Aarch64Linux]);
        assert_eq!(
            parse_platforms(" all ").unwrap(),
            vec![Platform::Linux64, Platform::Win64, Platform::Aarch64Linux]
        );
        assert!(matches!(parse_platforms("all,linux64"), Err(PackageError::UnknownPlatform(_))));
        assert!(matches!(parse_platforms("win64,win64"), Err(PackageError::DuplicatePlatform("win64"))));
        assert!(matches!(parse_platforms(""), Err(PackageError::NoPlatform)));
        assert!(matches!(parse_platforms(",,"), Err(PackageError::NoPlatform)));
    }

    #[test]
    fn archive_paths_follow_fmi2_platform_folders() {
        assert_eq!(Platform::Linux64.archive_path().unwrap(), "binaries/linux64/crane.so");
        assert_eq!(Platform::Win64.archive_path().unwrap(), "binaries/win64/crane.dll");
        // FMI 2.0 §2.3 names linux32/64, win32/64 and darwin32/64 only
        assert_eq!(Platform::Aarch64Linux.archive_path(), None);
    }

    #[test]
    fn fmi3_archive_paths_follow_fmi3_platform_folders_and_the_unit_sits_beside() {
        assert_eq!(Platform::Linux64.fmi3_archive_path().unwrap(), "binaries/x86_64-linux/crane.so");
        assert_eq!(Platform::Win64.fmi3_archive_path().unwrap(), "binaries/x86_64-windows/crane.dll");
        // FMI 3.0 §2.5.1.1: <arch>-<sys>, aarch64 among the architectures
        assert_eq!(Platform::Aarch64Linux.fmi3_archive_path().unwrap(), "binaries/aarch64-linux/crane.so");
        assert_eq!(fmi3_output(Path::new("target/fmu/crane.fmu")), Path::new("target/fmu/crane-fmi3.fmu"));
        assert_eq!(fmi3_output(Path::new("out/unit.fmu")), Path::new("out/unit-fmi3.fmu"));
    }

    #[test]
    fn the_fmi3_unit_carries_the_fmi3_description_and_refuses_a_library_without_its_token() {
        let dir = std::env::temp_dir().join(format!("crane-package-fmi3-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let token = description::instantiation_token();
        let so = dir.join("libcrane.so");
        let out = dir.join("crane-fmi3.fmu");
        // a library with the FMI 2.0 GUID only is not this unit's
        std::fs::write(&so, description::guid()).unwrap();
        let linux = [Binary { platform: Platform::Linux64, path: so.clone() }];
        assert!(matches!(write_fmu3(&out, &linux), Err(PackageError::StaleLibrary { .. })));
        std::fs::write(&so, format!("\x7fELF {} {token}", description::guid())).unwrap();
        write_fmu3(&out, &linux).unwrap();
        let mut zip = zip::ZipArchive::new(File::open(&out).unwrap()).unwrap();
        let mut read = |name: &str| {
            let mut data = Vec::new();
            std::io::Read::read_to_end(&mut zip.by_name(name).unwrap(), &mut data).unwrap();
            data
        };
        assert_eq!(read("modelDescription.xml"), description::model_description3().as_bytes());
        assert!(!read("binaries/x86_64-linux/crane.so").is_empty());
        let readme = String::from_utf8(read("resources/README.txt")).unwrap();
        assert!(
            readme.starts_with("crane-fmi3.fmu (FMI 3.0 Co-Simulation") && readme.contains(token),
            "{readme}"
        );
        let html = String::from_utf8(read("documentation/index.html")).unwrap();
        assert!(html.contains("<h1>crane-fmi3.fmu</h1>") && html.contains("fmi3DoStep"), "{html}");
        for fmi2_only in ["fmi2DoStep", "fmi2ExitInitializationMode", "set as Integer", "Real ["] {
            assert!(!html.contains(fmi2_only) && !readme.contains(fmi2_only), "{fmi2_only}");
        }
        assert!(zip.by_name("binaries/linux64/crane.so").is_err());
        std::fs::remove_dir_all(&dir).ok();
    }

    #[test]
    fn both_binaries_land_in_their_platform_folders_byte_for_byte() {
        let dir = std::env::temp_dir().join(format!("crane-package-two-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let guid = description::guid();
        let (so, dll) = (dir.join("libcrane.so"), dir.join("crane.dll"));
        std::fs::write(&so, format!("\x7fELF linux {guid}")).unwrap();
        std::fs::write(&dll, format!("MZ windows {guid}")).unwrap();
        let out = dir.join("crane.fmu");
        let binaries = [
            Binary { platform: Platform::Linux64, path: so },
            Binary { platform: Platform::Win64, path: dll },
        ];
        write_fmu(&out, &binaries).unwrap();
        let mut zip = zip::ZipArchive::new(File::open(&out).unwrap()).unwrap();
        let mut read = |name: &str| {
            let mut data = Vec::new();
            std::io::Read::read_to_end(&mut zip.by_name(name).unwrap(), &mut data).unwrap();
            data
        };
        assert_eq!(read("binaries/linux64/crane.so"), format!("\x7fELF linux {guid}").as_bytes());
        assert_eq!(read("binaries/win64/crane.dll"), format!("MZ windows {guid}").as_bytes());
        assert!(!read("modelDescription.xml").is_empty());
        std::fs::remove_dir_all(&dir).ok();
    }

    #[test]
    fn the_aarch64_binary_lands_in_the_fmi3_unit_only() {
        let dir = std::env::temp_dir().join(format!("crane-package-arm-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let marks = format!("{} {}", description::guid(), description::instantiation_token());
        let (so, arm) = (dir.join("libcrane.so"), dir.join("arm.so"));
        std::fs::write(&so, format!("\x7fELF x86_64 {marks}")).unwrap();
        std::fs::write(&arm, format!("\x7fELF aarch64 {marks}")).unwrap();
        let binaries = [
            Binary { platform: Platform::Linux64, path: so },
            Binary { platform: Platform::Aarch64Linux, path: arm.clone() },
        ];
        let names = |out: &Path| -> Vec<String> {
            let zip = zip::ZipArchive::new(File::open(out).unwrap()).unwrap();
            zip.file_names().filter(|n| n.starts_with("binaries/")).map(str::to_string).collect()
        };
        let (out2, out3) = (dir.join("crane.fmu"), dir.join("crane-fmi3.fmu"));
        write_fmu(&out2, &binaries).unwrap();
        write_fmu3(&out3, &binaries).unwrap();
        assert_eq!(names(&out2), ["binaries/linux64/crane.so"]);
        let mut fmi3 = names(&out3);
        fmi3.sort();
        assert_eq!(fmi3, ["binaries/aarch64-linux/crane.so", "binaries/x86_64-linux/crane.so"]);
        // an FMI 2.0 unit of the aarch64 binary alone would have no binary: refused, named
        let alone = [Binary { platform: Platform::Aarch64Linux, path: arm }];
        let err = write_fmu(&dir.join("arm.fmu"), &alone).unwrap_err();
        assert!(
            matches!(err, PackageError::NoFmi2Platform) && err.to_string().contains("aarch64-linux"),
            "{err}"
        );
        let missing = dir.join("nowhere/libcrane.so");
        let err = write_fmu3(&out3, &[Binary { platform: Platform::Aarch64Linux, path: missing.clone() }])
            .unwrap_err();
        assert!(matches!(&err, PackageError::MissingAarch64Library(p) if *p == missing), "{err}");
        assert!(err.to_string().contains("tools/build-aarch64.sh"), "{err}");
        std::fs::remove_dir_all(&dir).ok();
    }

    #[test]
    fn a_missing_or_repeated_binary_is_an_error_naming_it() {
        let dir = std::env::temp_dir().join(format!("crane-package-missing-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let so = dir.join("libcrane.so");
        std::fs::write(&so, description::guid()).unwrap();
        let out = dir.join("crane.fmu");
        let missing = dir.join("nowhere/crane.dll");
        let linux = Binary { platform: Platform::Linux64, path: so };
        let err =
            write_fmu(&out, &[linux.clone(), Binary { platform: Platform::Win64, path: missing.clone() }])
                .unwrap_err();
        assert!(matches!(&err, PackageError::MissingWindowsLibrary(p) if *p == missing), "{err}");
        assert!(err.to_string().contains("tools/build-windows.sh"), "{err}");
        let twice = write_fmu(&out, &[linux.clone(), linux]);
        assert!(matches!(twice, Err(PackageError::DuplicatePlatform("linux64"))));
        assert!(matches!(write_fmu(&out, &[]), Err(PackageError::NoPlatform)));
        assert!(!out.exists(), "nothing is written when an input is wrong");
        std::fs::remove_dir_all(&dir).ok();
    }
}
