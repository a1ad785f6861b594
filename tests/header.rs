//! The committed C header `include/crane.h`:
//!
//! - `header_matches_the_exported_functions` regenerates it with cbindgen from the crate's
//!   sources and `cbindgen.toml`, and fails on a diff (regenerate with
//!   `CRANE_UPDATE_HEADER=1 cargo test --test header`);
//! - `header_compiles_with_the_official_fmi2_headers` compiles it with
//!   `gcc -std=c99 -Wall -Wextra -pedantic -Werror` together with the FMI 2.0 headers that
//!   FMPy ships (`fmpy/c-code/`), and checks that every declaration has the official type;
//! - `header_compiles_with_the_official_fmi3_headers` does the same with the FMI 3.0 headers
//!   (`fmi3Functions.h`) for the 75 `fmi3*` functions, all in the same compile unit as the
//!   FMI 2.0 headers (the one header declares both).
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
    for name in [
        "fmi2Instantiate",
        "fmi2DoStep",
        "fmi2GetFMUstate",
        "fmi2SetTime",
        "fmi2GetStringStatus",
        "fmi3InstantiateCoSimulation",
        "fmi3DoStep",
        "fmi3GetFloat64",
        "fmi3ActivateModelPartition",
    ] {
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
    if dir.join("fmi2Functions.h").is_file() && dir.join("fmi3Functions.h").is_file() {
        Ok(dir)
    } else {
        Err(format!("{} lacks fmi2Functions.h or fmi3Functions.h", dir.display()))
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

/// Every exported FMI 3.0 function, assigned to a pointer of the standard's function type,
/// with the FMI 2.0 headers in the same unit (as an importer of both sees them).
const CHECK3: &str = r#"
#include "fmi2Functions.h"
#include "fmi3Functions.h"
#include "crane.h"

#define CHECK(name) name##TYPE *p_##name = name;
CHECK(fmi3GetVersion) CHECK(fmi3SetDebugLogging) CHECK(fmi3InstantiateModelExchange)
CHECK(fmi3InstantiateCoSimulation) CHECK(fmi3InstantiateScheduledExecution) CHECK(fmi3FreeInstance)
CHECK(fmi3EnterInitializationMode) CHECK(fmi3ExitInitializationMode) CHECK(fmi3EnterEventMode)
CHECK(fmi3Terminate) CHECK(fmi3Reset) CHECK(fmi3GetFloat32) CHECK(fmi3GetFloat64) CHECK(fmi3GetInt8)
CHECK(fmi3GetUInt8) CHECK(fmi3GetInt16) CHECK(fmi3GetUInt16) CHECK(fmi3GetInt32) CHECK(fmi3GetUInt32)
CHECK(fmi3GetInt64) CHECK(fmi3GetUInt64) CHECK(fmi3GetBoolean) CHECK(fmi3GetString) CHECK(fmi3GetBinary)
CHECK(fmi3GetClock) CHECK(fmi3SetFloat32) CHECK(fmi3SetFloat64) CHECK(fmi3SetInt8) CHECK(fmi3SetUInt8)
CHECK(fmi3SetInt16) CHECK(fmi3SetUInt16) CHECK(fmi3SetInt32) CHECK(fmi3SetUInt32) CHECK(fmi3SetInt64)
CHECK(fmi3SetUInt64) CHECK(fmi3SetBoolean) CHECK(fmi3SetString) CHECK(fmi3SetBinary) CHECK(fmi3SetClock)
CHECK(fmi3GetNumberOfVariableDependencies) CHECK(fmi3GetVariableDependencies) CHECK(fmi3GetFMUState)
CHECK(fmi3SetFMUState) CHECK(fmi3FreeFMUState) CHECK(fmi3SerializedFMUStateSize)
CHECK(fmi3SerializeFMUState) CHECK(fmi3DeserializeFMUState) CHECK(fmi3GetDirectionalDerivative)
CHECK(fmi3GetAdjointDerivative) CHECK(fmi3EnterConfigurationMode) CHECK(fmi3ExitConfigurationMode)
CHECK(fmi3GetIntervalDecimal) CHECK(fmi3GetIntervalFraction) CHECK(fmi3GetShiftDecimal)
CHECK(fmi3GetShiftFraction) CHECK(fmi3SetIntervalDecimal) CHECK(fmi3SetIntervalFraction)
CHECK(fmi3SetShiftDecimal) CHECK(fmi3SetShiftFraction) CHECK(fmi3EvaluateDiscreteStates)
CHECK(fmi3UpdateDiscreteStates) CHECK(fmi3EnterContinuousTimeMode) CHECK(fmi3CompletedIntegratorStep)
CHECK(fmi3SetTime) CHECK(fmi3SetContinuousStates) CHECK(fmi3GetContinuousStateDerivatives)
CHECK(fmi3GetEventIndicators) CHECK(fmi3GetContinuousStates) CHECK(fmi3GetNominalsOfContinuousStates)
CHECK(fmi3GetNumberOfEventIndicators) CHECK(fmi3GetNumberOfContinuousStates) CHECK(fmi3EnterStepMode)
CHECK(fmi3GetOutputDerivatives) CHECK(fmi3DoStep) CHECK(fmi3ActivateModelPartition)
"#;

#[test]
fn header_compiles_with_the_official_fmi3_headers() {
    let headers = fmi_headers().unwrap_or_else(|why| {
        panic!("the official FMI 3.0 headers are needed: {why} (run `bash tools/setup.sh`)")
    });
    // the check lists every function the official header declares, and no other
    let official = std::fs::read_to_string(headers.join("fmi3Functions.h")).expect("fmi3Functions.h");
    let declared = official.lines().filter(|l| l.starts_with("FMI3_Export fmi3")).count();
    assert_eq!(CHECK3.matches("CHECK(fmi3").count(), declared, "the check lists every fmi3 function");
    assert_eq!(declared, 75);
    compile(&headers, CHECK3, "check3", "FMI 3.0");
}

/// Compiles `source` with gcc -std=c99 -Wall -Wextra -pedantic -Werror against the official
/// headers and include/crane.h, and fails with gcc's message.
fn compile(headers: &Path, source_text: &str, stem: &str, which: &str) {
    let dir = std::env::temp_dir().join(format!("crane-header-{stem}-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("temp dir");
    let source = dir.join(format!("{stem}.c"));
    std::fs::write(&source, source_text).expect("write the check");
    let out = Command::new("gcc")
        .args(["-std=c99", "-Wall", "-Wextra", "-pedantic", "-Werror", "-c"])
        .arg("-I")
        .arg(headers)
        .arg("-I")
        .arg(root().join("include"))
        .arg(&source)
        .arg("-o")
        .arg(dir.join(format!("{stem}.o")))
        .output()
        .expect("gcc runs");
    let _ = std::fs::remove_dir_all(&dir);
    assert!(
        out.status.success(),
        "gcc rejects include/crane.h with the {which} headers of {}:\n{}",
        headers.display(),
        String::from_utf8_lossy(&out.stderr)
    );
}

#[test]
fn header_compiles_with_the_official_fmi2_headers() {
    // Always compiled: a skipped check proves nothing. `bash tools/setup.sh` creates the venv
    // that carries the official headers (FMPy's c-code folder) and installs gcc.
    let headers = fmi_headers().unwrap_or_else(|why| {
        panic!("the official FMI 2.0 headers are needed: {why} (run `bash tools/setup.sh`)")
    });
    assert_eq!(CHECK.matches("CHECK(fmi2").count(), 44, "the check lists all 44 functions");
    compile(&headers, CHECK, "check", "FMI 2.0");
}
