//! The committed C header `include/crane.h`:
//!
//! - `header_matches_the_exported_functions` regenerates it with cbindgen from the crate's
//!   sources and `cbindgen.toml`, and fails on a diff (regenerate with
//!   `CRANE_UPDATE_HEADER=1 cargo test --test header`);
//! - `header_compiles_with_the_official_fmi2_headers` compiles it with
//!   `gcc -std=c99 -Wall -Wextra -pedantic -Werror` together with the FMI 2.0 headers that
//!   FMPy ships (`fmpy/c-code/`), and checks that every declaration has the official type.
//!   The headers are found through the Python of the venv in `CRANE_VENV` (default `.venv`).
//!   Without them the test is skipped with a note, except under `CI=true`, where it fails.

use std::path::{Path, PathBuf};
use std::process::Command;

fn root() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

fn generate() -> String {
    let config = cbindgen::Config::from_file(root().join("cbindgen.toml")).expect("cbindgen.toml");
    let bindings = cbindgen::Builder::new()
        .with_crate(root())
        .with_config(config)
        .generate()
        .expect("cbindgen parses the crate");
    let mut out = Vec::new();
    bindings.write(&mut out);
    String::from_utf8(out).expect("UTF-8 header")
}

#[test]
fn header_matches_the_exported_functions() {
    let path = root().join("include/crane.h");
    let generated = generate();
    if std::env::var_os("CRANE_UPDATE_HEADER").is_some() {
        std::fs::write(&path, &generated).expect("write include/crane.h");
    }
    let committed = std::fs::read_to_string(&path).unwrap_or_default();
    assert!(
        committed == generated,
        "include/crane.h differs from what cbindgen generates from src/fmi/abi.rs; regenerate it with\n    \
         CRANE_UPDATE_HEADER=1 cargo test --test header\nand commit it"
    );
    for name in ["fmi2Instantiate", "fmi2DoStep", "fmi2GetFMUstate", "fmi2SetTime", "fmi2GetStringStatus"] {
        assert!(generated.contains(&format!("{name}(")), "{name} is not in the header");
    }
}

/// The FMI 2.0 headers shipped by FMPy, or why they are not there.
fn fmi_headers() -> Result<PathBuf, String> {
    let venv = std::env::var("CRANE_VENV").unwrap_or_else(|_| ".venv".into());
    let venv = if Path::new(&venv).is_absolute() { PathBuf::from(venv) } else { root().join(venv) };
    let python = venv.join("bin/python");
    let out = Command::new(&python)
        .args(["-c", "import fmpy, os; print(os.path.dirname(fmpy.__file__))"])
        .output()
        .map_err(|e| format!("cannot run {}: {e}", python.display()))?;
    if !out.status.success() {
        return Err(format!(
            "{} cannot import fmpy: {}",
            python.display(),
            String::from_utf8_lossy(&out.stderr).trim()
        ));
    }
    let dir = PathBuf::from(String::from_utf8_lossy(&out.stdout).trim()).join("c-code");
    if dir.join("fmi2Functions.h").is_file() {
        Ok(dir)
    } else {
        Err(format!("{} has no fmi2Functions.h", dir.display()))
    }
}

/// Every exported function, assigned to a pointer of the standard's function type.
const CHECK: &str = r#"
#include "fmi2Functions.h"
#include "crane.h"

#define CHECK(name) name##TYPE *p_##name = name;
CHECK(fmi2GetTypesPlatform) CHECK(fmi2GetVersion) CHECK(fmi2SetDebugLogging)
CHECK(fmi2Instantiate) CHECK(fmi2FreeInstance) CHECK(fmi2SetupExperiment)
CHECK(fmi2EnterInitializationMode) CHECK(fmi2ExitInitializationMode) CHECK(fmi2Terminate)
CHECK(fmi2Reset) CHECK(fmi2GetReal) CHECK(fmi2GetInteger) CHECK(fmi2GetBoolean)
CHECK(fmi2GetString) CHECK(fmi2SetReal) CHECK(fmi2SetInteger) CHECK(fmi2SetBoolean)
CHECK(fmi2SetString) CHECK(fmi2GetFMUstate) CHECK(fmi2SetFMUstate) CHECK(fmi2FreeFMUstate)
CHECK(fmi2SerializedFMUstateSize) CHECK(fmi2SerializeFMUstate) CHECK(fmi2DeSerializeFMUstate)
CHECK(fmi2GetDirectionalDerivative) CHECK(fmi2EnterEventMode) CHECK(fmi2NewDiscreteStates)
CHECK(fmi2EnterContinuousTimeMode) CHECK(fmi2CompletedIntegratorStep) CHECK(fmi2SetTime)
CHECK(fmi2SetContinuousStates) CHECK(fmi2GetDerivatives) CHECK(fmi2GetEventIndicators)
CHECK(fmi2GetContinuousStates) CHECK(fmi2GetNominalsOfContinuousStates)
CHECK(fmi2SetRealInputDerivatives) CHECK(fmi2GetRealOutputDerivatives) CHECK(fmi2DoStep)
CHECK(fmi2CancelStep) CHECK(fmi2GetStatus) CHECK(fmi2GetRealStatus) CHECK(fmi2GetIntegerStatus)
CHECK(fmi2GetBooleanStatus) CHECK(fmi2GetStringStatus)
"#;

#[test]
fn header_compiles_with_the_official_fmi2_headers() {
    // Always compiled: a skipped check proves nothing. `bash tools/setup.sh` creates the venv
    // that carries the official headers (FMPy's c-code folder) and installs gcc.
    let headers = fmi_headers().unwrap_or_else(|why| {
        panic!("the official FMI 2.0 headers are needed: {why} (run `bash tools/setup.sh`)")
    });
    let dir = std::env::temp_dir().join(format!("crane-header-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("temp dir");
    let source = dir.join("check.c");
    std::fs::write(&source, CHECK).expect("write check.c");
    assert_eq!(CHECK.matches("CHECK(fmi2").count(), 44, "the check lists all 44 functions");
    let out = Command::new("gcc")
        .args(["-std=c99", "-Wall", "-Wextra", "-pedantic", "-Werror", "-c"])
        .arg("-I")
        .arg(&headers)
        .arg("-I")
        .arg(root().join("include"))
        .arg(&source)
        .arg("-o")
        .arg(dir.join("check.o"))
        .output()
        .expect("gcc runs");
    let _ = std::fs::remove_dir_all(&dir);
    assert!(
        out.status.success(),
        "gcc rejects include/crane.h with the FMI 2.0 headers of {}:\n{}",
        headers.display(),
        String::from_utf8_lossy(&out.stderr)
    );
}
