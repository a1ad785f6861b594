//! `modelDescription.xml`, generated from the variable table
//! ([`super::variables`]) and the log categories ([`super::logger`]).
//!
//! The GUID is a 128-bit FNV-1a hash of the generated document with the GUID
//! left out, written like a UUID: any change of a variable, a unit, a
//! capability or the version gives another GUID, and fmi2Instantiate refuses
//! a modelDescription that does not match the binary.
//!
//! The committed copy lives in `modelDescription/modelDescription.xml` and is
//! what the library carries (`include_str!`), GUID included: nothing is built
//! on first use, so loading and unloading the library allocates nothing that
//! outlives it. Tests fail when the copy drifts from what this file generates
//! or when its GUID is not the hash of its content. Regenerate it with
//! `cargo run --release --bin crane -- fmu --write-xml`.

use super::logger::Category;
use super::settings::FMU_MAX_MODES;
use super::variables::{
    Causality, ENUM_TYPES, Initial, Known, Start, Type, Unit, Variability, Variable, reference_of, table,
};
use std::collections::BTreeSet;
use std::fmt::Write;

/// `modelIdentifier`: the binary is `binaries/linux64/crane.so`.
pub const MODEL_IDENTIFIER: &str = "crane";

/// Default experiment: start, stop and communication step \[s\].
pub const DEFAULT_EXPERIMENT: (f64, f64, f64) = (0.0, 6.0, 1e-3);

const GUID_PLACEHOLDER: &str = "@GUID@";

/// Escapes text for an XML attribute.
pub fn escape(s: &str) -> String {
    let mut out = String::with_capacity(s.len());
    for c in s.chars() {
        match c {
            '&' => out.push_str("&amp;"),
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '"' => out.push_str("&quot;"),
            '\'' => out.push_str("&apos;"),
            c => out.push(c),
        }
    }
    out
}

/// A float as the XML writes it: the shortest text that reads back to the same f64.
pub fn real_text(x: f64) -> String {
    let s = format!("{x:?}");
    s.strip_suffix(".0").map(str::to_string).unwrap_or(s)
}

/// A causality as FMI 2.0 spells it (the XML's attribute, the documentation's column).
pub fn causality_name(c: Causality) -> &'static str {
    match c {
        Causality::Parameter => "parameter",
        Causality::CalculatedParameter => "calculatedParameter",
        Causality::Input => "input",
        Causality::Output => "output",
        Causality::Local => "local",
        Causality::Independent => "independent",
    }
}

/// A variability as FMI 2.0 spells it.
pub fn variability_name(v: Variability) -> &'static str {
    match v {
        Variability::Fixed => "fixed",
        Variability::Tunable => "tunable",
        Variability::Discrete => "discrete",
        Variability::Continuous => "continuous",
    }
}

/// A variable's start value as the XML writes it (unescaped), None when it has none.
pub fn start_value(v: &Variable) -> Option<String> {
    Some(match v.start()? {
        Start::Real(x) => real_text(x),
        Start::Integer(i) => i.to_string(),
        Start::Boolean(b) => b.to_string(),
        Start::String(text) => text,
    })
}

/// The ScalarVariable index (1-based position in the table) of value reference `vr`.
fn index_of(vr: u32) -> usize {
    table().iter().position(|v| v.vr == vr).map_or(0, |i| i + 1)
}

/// The ScalarVariable index of the variable called `name`.
#[cfg(test)]
fn index_named(name: &str) -> usize {
    table().iter().position(|v| v.name == name).map_or(0, |i| i + 1)
}

/// The value references of the input and the continuous states the value of `v` depends on
/// (`dependencies` in `<ModelStructure>`), ascending.
pub fn dependency_references(v: &Variable) -> Vec<u32> {
    let vr = |name: &str| reference_of(name).unwrap_or(u32::MAX);
    let modes = |name: &str| (1..=FMU_MAX_MODES).map(|k| vr(&format!("{name}[{k}]"))).collect::<Vec<_>>();
    let mut out: Vec<u32> = Vec::new();
    for known in v.depends {
        match known {
            Known::Input => out.push(vr("u_acc_ext")),
            Known::XTarget => out.push(vr("x_target")),
            Known::Theta => out.push(vr("theta")),
            Known::ThetaDot => out.push(vr("theta_dot")),
            Known::Q => out.extend(modes("q")),
            Known::QDot => out.extend(modes("q_dot")),
            Known::SameQDot => out.push(vr(&format!("q_dot[{}]", v.element + 1))),
            Known::V => out.push(vr("v")),
            Known::PsiIntegral => out.push(vr("psi_integral")),
        }
    }
    out.sort_unstable();
    out.dedup();
    out
}

/// The `dependencies` of `v` in FMI 2.0's `<ModelStructure>`: ScalarVariable indices, ascending.
pub fn dependencies(v: &Variable) -> Vec<usize> {
    let mut out: Vec<usize> = dependency_references(v).into_iter().map(index_of).collect();
    out.sort_unstable();
    out
}

/// Whether `v` is listed among the initial unknowns: outputs, calculated parameters, and the
/// continuous states and derivatives the unit computes at initialization.
fn initial_unknown(v: &Variable) -> bool {
    let computed = v.initial == Initial::Calculated && (is_state(v) || v.derivative_of.is_some());
    matches!(v.causality, Causality::Output | Causality::CalculatedParameter) || computed
}

/// An `<Unknown>` of `<ModelStructure>` with its dependencies.
fn unknown(out: &mut String, index: usize, v: &Variable) {
    let deps: Vec<String> = dependencies(v).iter().map(usize::to_string).collect();
    let _ = writeln!(out, "      <Unknown index=\"{index}\" dependencies=\"{}\"/>", deps.join(" "));
}

/// Whether `v` is a continuous state (some variable is its derivative).
pub fn is_state(v: &Variable) -> bool {
    table().iter().any(|d| d.derivative_of == Some(v.vr))
}

fn scalar_variable(out: &mut String, index: usize, v: &Variable) {
    let _ = write!(
        out,
        "    <!-- index {index} -->\n    <ScalarVariable name=\"{}\" valueReference=\"{}\" description=\"{}\" causality=\"{}\" variability=\"{}\"",
        escape(v.name),
        v.vr,
        escape(v.description),
        causality_name(v.causality),
        variability_name(v.variability),
    );
    match v.initial {
        Initial::Exact => out.push_str(" initial=\"exact\""),
        Initial::Calculated => out.push_str(" initial=\"calculated\""),
        Initial::None => {}
    }
    out.push_str(">\n      ");
    let start = start_value(v).map_or(String::new(), |text| format!(" start=\"{}\"", escape(&text)));
    let derivative = v.derivative_of.map_or(String::new(), |of| format!(" derivative=\"{}\"", index_of(of)));
    let _ = match v.ty() {
        Type::Real(unit) => write!(out, "<Real unit=\"{}\"{derivative}{start}/>", escape(unit.name())),
        Type::Integer { min, max } => write!(out, "<Integer min=\"{min}\" max=\"{max}\"{start}/>"),
        Type::Boolean => write!(out, "<Boolean{start}/>"),
        Type::String => write!(out, "<String{start}/>"),
        Type::Enumeration(e) => write!(out, "<Enumeration declaredType=\"{}\"{start}/>", e.name),
    };
    out.push_str("\n    </ScalarVariable>\n");
}

fn unit_definitions(out: &mut String) {
    let units: BTreeSet<Unit> = table().iter().filter_map(Variable::unit).collect();
    out.push_str("  <UnitDefinitions>\n");
    for u in units {
        let ([kg, m, s, rad], factor) = u.base();
        let mut base = String::new();
        for (name, e) in [("kg", kg), ("m", m), ("s", s), ("rad", rad)] {
            if e != 0 {
                let _ = write!(base, " {name}=\"{e}\"");
            }
        }
        if factor != 1.0 {
            let _ = write!(base, " factor=\"{}\"", real_text(factor));
        }
        let _ =
            writeln!(out, "    <Unit name=\"{}\">\n      <BaseUnit{base}/>\n    </Unit>", escape(u.name()));
    }
    out.push_str("  </UnitDefinitions>\n");
}

fn type_definitions(out: &mut String) {
    out.push_str("  <TypeDefinitions>\n");
    for e in ENUM_TYPES {
        let _ = writeln!(
            out,
            "    <SimpleType name=\"{}\" description=\"{}\">\n      <Enumeration>",
            e.name,
            escape(e.description)
        );
        for item in e.items {
            let _ = writeln!(
                out,
                "        <Item name=\"{}\" value=\"{}\" description=\"{}\"/>",
                item.name,
                item.value,
                escape(item.description)
            );
        }
        out.push_str("      </Enumeration>\n    </SimpleType>\n");
    }
    out.push_str("  </TypeDefinitions>\n");
}

/// `<LogCategories>` and `<DefaultExperiment>`, the same in both versions' descriptions.
fn log_categories_and_experiment(out: &mut String) {
    out.push_str("  <LogCategories>\n");
    for c in Category::ALL {
        let _ = writeln!(
            out,
            "    <Category name=\"{}\" description=\"{}\"/>",
            c.name(),
            escape(c.description())
        );
    }
    out.push_str("  </LogCategories>\n");
    let (start, stop, step) = DEFAULT_EXPERIMENT;
    let _ = writeln!(
        out,
        "  <DefaultExperiment startTime=\"{}\" stopTime=\"{}\" stepSize=\"{}\"/>",
        real_text(start),
        real_text(stop),
        real_text(step)
    );
}

fn generate(guid: &str) -> String {
    let mut out = String::new();
    let version = env!("CARGO_PKG_VERSION");
    let _ = write!(
        out,
        r#"<?xml version="1.0" encoding="UTF-8"?>
<!-- Generated by src/fmi/description.rs from the variable table in src/fmi/variables.rs:
     do not edit. The module docs of src/fmi/description.rs say how to regenerate it. -->
<fmiModelDescription
  fmiVersion="2.0"
  modelName="crane"
  guid="{guid}"
  description="Crane jib carrying a suspended container of sloshing liquid, driven by a shaped command (Alshaya and Alghanim 2020, DOI 10.1115/1.4047957)"
  version="{version}"
  license="MIT OR Apache-2.0"
  generationTool="crane {version}"
  variableNamingConvention="structured"
  numberOfEventIndicators="0">
  <ModelExchange
    modelIdentifier="{MODEL_IDENTIFIER}"
    needsExecutionTool="false"
    completedIntegratorStepNotNeeded="true"
    canBeInstantiatedOnlyOncePerProcess="false"
    canNotUseMemoryManagementFunctions="true"
    canGetAndSetFMUstate="true"
    canSerializeFMUstate="true"
    providesDirectionalDerivative="false"/>
  <CoSimulation
    modelIdentifier="{MODEL_IDENTIFIER}"
    needsExecutionTool="false"
    canHandleVariableCommunicationStepSize="true"
    canInterpolateInputs="false"
    maxOutputDerivativeOrder="0"
    canRunAsynchronuously="false"
    canBeInstantiatedOnlyOncePerProcess="false"
    canNotUseMemoryManagementFunctions="true"
    canGetAndSetFMUstate="true"
    canSerializeFMUstate="true"
    providesDirectionalDerivative="false"/>
"#
    );
    unit_definitions(&mut out);
    type_definitions(&mut out);
    log_categories_and_experiment(&mut out);
    out.push_str("  <ModelVariables>\n");
    for (i, v) in table().iter().enumerate() {
        scalar_variable(&mut out, i + 1, v);
    }
    out.push_str("  </ModelVariables>\n  <ModelStructure>\n    <Outputs>\n");
    for (i, v) in table().iter().enumerate() {
        if v.causality == Causality::Output {
            unknown(&mut out, i + 1, v);
        }
    }
    out.push_str("    </Outputs>\n    <Derivatives>\n");
    for (i, v) in table().iter().enumerate() {
        if v.derivative_of.is_some() {
            unknown(&mut out, i + 1, v);
        }
    }
    out.push_str("    </Derivatives>\n    <InitialUnknowns>\n");
    // they depend on the parameters (no dependencies listed)
    for (i, v) in table().iter().enumerate() {
        if initial_unknown(v) {
            let _ = writeln!(out, "      <Unknown index=\"{}\"/>", i + 1);
        }
    }
    out.push_str("    </InitialUnknowns>\n  </ModelStructure>\n</fmiModelDescription>\n");
    out
}

/// 128-bit FNV-1a.
fn fnv1a_128(bytes: &[u8]) -> u128 {
    const OFFSET: u128 = 0x6c62272e07bb014262b821756295c58d;
    const PRIME: u128 = 0x0000000001000000000000000000013b;
    bytes.iter().fold(OFFSET, |h, &b| (h ^ b as u128).wrapping_mul(PRIME))
}

/// The identity of a document generated with [`GUID_PLACEHOLDER`] in place of it: its
/// 128-bit FNV-1a hash, written like a UUID (the FMI 2.0 GUID, the FMI 3.0 token).
fn identity(document: &str) -> String {
    let hex = format!("{:032x}", fnv1a_128(document.as_bytes()));
    format!("{{{}-{}-{}-{}-{}}}", &hex[0..8], &hex[8..12], &hex[12..16], &hex[16..20], &hex[20..32])
}

/// The value of attribute `name` (the first one) in a committed document, "" if it has none.
fn attribute<'a>(xml: &'a str, name: &str) -> &'a str {
    // a malformed copy cannot pass the tests; an empty identity then only makes instantiation fail
    xml.split_once(&format!("{name}=\"")).and_then(|(_, rest)| rest.split_once('"')).map_or("", |(g, _)| g)
}

/// The GUID the variable table gives: the hash of the document without it.
pub fn generated_guid() -> String {
    identity(&generate(GUID_PLACEHOLDER))
}

/// `modelDescription.xml` as the variable table gives it now (what `crane fmu --write-xml`
/// commits).
pub fn generated() -> String {
    generate(&generated_guid())
}

/// The committed `modelDescription.xml`, which the library carries.
const XML: &str = include_str!("../../modelDescription/modelDescription.xml");

/// The GUID of this FMU: the one in the committed XML (a test checks it is the table's).
pub fn guid() -> &'static str {
    attribute(XML, "guid")
}

/// The complete `modelDescription.xml`.
pub fn model_description() -> &'static str {
    XML
}

// ---------------------------------------------------------------------------------------------
// FMI 3.0: modelDescription3.xml (crane-fmi3.fmu), from the same table and helpers
// ---------------------------------------------------------------------------------------------
//
// The FMI 3.0 document describes the same variables with the same value references, units,
// ranges, descriptions and start values; only the spelling differs (`<Float64>`, `<Int32>`,
// `<Boolean>`, `<String>` with a `<Start value>` child, `<Enumeration declaredType>`,
// `<EnumerationType>`, ModelStructure entries by value reference instead of by index).
//
// `q`, `q_dot`, `A` and `omega_n` stay scalars `q[1]` … `q[30]` as in FMI 2.0: an FMI 3.0 array
// variable has ONE value reference for all its elements, so declaring `q` as an array of 30
// would take the 30 value references 46..=75 that FMI 2.0 importers use for `q[k]` away from
// them (or give the array a new number and leave its elements unreachable by the FMI 2
// numbers). As scalars, every FMI 2.0 value reference means the same variable in FMI 3.0.
//
// The instantiation token plays the FMI 2.0 GUID's role with the same scheme: the FNV-1a hash
// of this document with the token left out. fmi3Instantiate* refuses any other token.
//
// A row with a `derivative` relation becomes `<Float64 … derivative="VR">` (the state named by
// its value reference) and a `<ContinuousStateDerivative valueReference=…/>` entry; rows with
// causality `local` are written like outputs without an `<Output>` entry.

/// The FMI 3.0 element of a variable's type.
fn fmi3_element(t: Type) -> &'static str {
    match t {
        Type::Real(_) => "Float64",
        Type::Integer { .. } => "Int32",
        Type::Boolean => "Boolean",
        Type::String => "String",
        Type::Enumeration(_) => "Enumeration",
    }
}

fn fmi3_variable(out: &mut String, v: &Variable) {
    let t = v.ty();
    let _ = write!(
        out,
        "    <{} name=\"{}\" valueReference=\"{}\" description=\"{}\" causality=\"{}\" variability=\"{}\"",
        fmi3_element(t),
        escape(v.name),
        v.vr,
        escape(v.description),
        causality_name(v.causality),
        variability_name(v.variability),
    );
    match v.initial {
        Initial::Exact => out.push_str(" initial=\"exact\""),
        Initial::Calculated => out.push_str(" initial=\"calculated\""),
        Initial::None => {}
    }
    let _ = match t {
        Type::Real(unit) => {
            let derivative = v.derivative_of.map_or(String::new(), |of| format!(" derivative=\"{of}\""));
            write!(out, " unit=\"{}\"{derivative}", escape(unit.name()))
        }
        Type::Integer { min, max } => write!(out, " min=\"{min}\" max=\"{max}\""),
        Type::Enumeration(e) => write!(out, " declaredType=\"{}\"", e.name),
        Type::Boolean | Type::String => Ok(()),
    };
    match (t, start_value(v)) {
        (Type::String, Some(text)) => {
            let _ = write!(out, ">\n      <Start value=\"{}\"/>\n    </String>\n", escape(&text));
        }
        (_, Some(text)) => {
            let _ = writeln!(out, " start=\"{}\"/>", escape(&text));
        }
        (_, None) => out.push_str("/>\n"),
    }
}

fn fmi3_type_definitions(out: &mut String) {
    out.push_str("  <TypeDefinitions>\n");
    for e in ENUM_TYPES {
        let _ = writeln!(
            out,
            "    <EnumerationType name=\"{}\" description=\"{}\">",
            e.name,
            escape(e.description)
        );
        for item in e.items {
            let _ = writeln!(
                out,
                "      <Item name=\"{}\" value=\"{}\" description=\"{}\"/>",
                item.name,
                item.value,
                escape(item.description)
            );
        }
        out.push_str("    </EnumerationType>\n");
    }
    out.push_str("  </TypeDefinitions>\n");
}

fn generate3(token: &str) -> String {
    let mut out = String::new();
    let version = env!("CARGO_PKG_VERSION");
    let _ = write!(
        out,
        r#"<?xml version="1.0" encoding="UTF-8"?>
<!-- Generated by src/fmi/description.rs from the variable table in src/fmi/variables.rs:
     do not edit. The module docs of src/fmi/description.rs say how to regenerate it. -->
<fmiModelDescription
  fmiVersion="3.0"
  modelName="crane"
  instantiationToken="{token}"
  description="Crane jib carrying a suspended container of sloshing liquid, driven by a shaped command (Alshaya and Alghanim 2020, DOI 10.1115/1.4047957)"
  version="{version}"
  license="MIT OR Apache-2.0"
  generationTool="crane {version}"
  variableNamingConvention="structured">
  <ModelExchange
    modelIdentifier="{MODEL_IDENTIFIER}"
    needsExecutionTool="false"
    canBeInstantiatedOnlyOncePerProcess="false"
    canGetAndSetFMUState="true"
    canSerializeFMUState="true"
    providesDirectionalDerivatives="false"
    providesAdjointDerivatives="false"
    providesPerElementDependencies="false"
    needsCompletedIntegratorStep="false"
    providesEvaluateDiscreteStates="false"/>
  <CoSimulation
    modelIdentifier="{MODEL_IDENTIFIER}"
    needsExecutionTool="false"
    canBeInstantiatedOnlyOncePerProcess="false"
    canGetAndSetFMUState="true"
    canSerializeFMUState="true"
    providesDirectionalDerivatives="false"
    providesAdjointDerivatives="false"
    providesPerElementDependencies="false"
    canHandleVariableCommunicationStepSize="true"
    maxOutputDerivativeOrder="0"
    providesIntermediateUpdate="false"
    mightReturnEarlyFromDoStep="false"
    canReturnEarlyAfterIntermediateUpdate="false"
    hasEventMode="false"
    providesEvaluateDiscreteStates="false"/>
"#
    );
    unit_definitions(&mut out);
    fmi3_type_definitions(&mut out);
    log_categories_and_experiment(&mut out);
    out.push_str("  <ModelVariables>\n");
    // FMI 3.0 wants the independent variable first (§2.4.7: the first variable may be it;
    // FMPy and the Reference-FMUs put it there); the others follow in the table's order.
    for v in table().iter().filter(|v| v.causality == Causality::Independent) {
        fmi3_variable(&mut out, v);
    }
    for v in table().iter().filter(|v| v.causality != Causality::Independent) {
        fmi3_variable(&mut out, v);
    }
    out.push_str("  </ModelVariables>\n  <ModelStructure>\n");
    let listed = |v: &Variable| {
        let deps: Vec<String> = dependency_references(v).iter().map(u32::to_string).collect();
        format!("valueReference=\"{}\" dependencies=\"{}\"", v.vr, deps.join(" "))
    };
    for v in table().iter().filter(|v| v.causality == Causality::Output) {
        let _ = writeln!(out, "    <Output {}/>", listed(v));
    }
    for v in table().iter().filter(|v| v.derivative_of.is_some()) {
        let _ = writeln!(out, "    <ContinuousStateDerivative {}/>", listed(v));
    }
    for v in table().iter().filter(|v| initial_unknown(v)) {
        let _ = writeln!(out, "    <InitialUnknown valueReference=\"{}\"/>", v.vr);
    }
    out.push_str("  </ModelStructure>\n</fmiModelDescription>\n");
    out
}

/// The instantiation token the variable table gives: the hash of the FMI 3.0 document
/// without it, written like the FMI 2.0 GUID.
pub fn generated_token() -> String {
    identity(&generate3(GUID_PLACEHOLDER))
}

/// The FMI 3.0 `modelDescription.xml` as the variable table gives it now (what
/// `crane fmu --write-xml` commits as `modelDescription/modelDescription3.xml`).
pub fn generated3() -> String {
    generate3(&generated_token())
}

/// The committed FMI 3.0 `modelDescription3.xml`, which the library carries.
const XML3: &str = include_str!("../../modelDescription/modelDescription3.xml");

/// The instantiation token of the FMI 3.0 unit: the one in the committed XML.
pub fn instantiation_token() -> &'static str {
    attribute(XML3, "instantiationToken")
}

/// The complete FMI 3.0 `modelDescription.xml` (the file is `modelDescription.xml` in
/// `crane-fmi3.fmu`).
pub fn model_description3() -> &'static str {
    XML3
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Path of the committed copy.
    fn committed_path() -> std::path::PathBuf {
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("modelDescription/modelDescription.xml")
    }

    #[test]
    fn committed_model_description_matches_the_table() {
        let path = committed_path();
        let committed = std::fs::read_to_string(&path).unwrap_or_default();
        assert_eq!(committed, model_description(), "the library carries the committed copy");
        assert!(
            committed == generated(),
            "{} differs from what src/fmi/variables.rs generates; regenerate it with\n    \
             cargo run --release --bin crane -- fmu --write-xml\nand commit it",
            path.display()
        );
    }

    #[test]
    fn guid_changes_with_the_content() {
        assert_ne!(
            fnv1a_128(generate("x").as_bytes()),
            fnv1a_128(generate("x").replace("unit=\"m\"", "unit=\"mm\"").as_bytes())
        );
        let g = guid();
        assert_eq!(g, generated_guid(), "the committed GUID is the hash of the committed content");
        assert_eq!(g.len(), 38);
        assert!(g.starts_with('{') && g.ends_with('}'));
        assert!(model_description().contains(&format!("guid=\"{g}\"")));
    }

    #[test]
    fn every_output_and_calculated_parameter_is_an_initial_unknown() {
        let xml = model_description();
        let (_, structure) = xml.split_once("<ModelStructure>").expect("structure");
        let (outputs, rest) = structure.split_once("<Derivatives>").expect("derivatives");
        let (derivatives, initial) = rest.split_once("<InitialUnknowns>").expect("initial unknowns");
        for (i, v) in table().iter().enumerate() {
            let entry = format!("<Unknown index=\"{}\"", i + 1);
            let listed =
                |part: &str| part.contains(&format!("{entry} ")) || part.contains(&format!("{entry}/>"));
            assert_eq!(listed(outputs), v.causality == Causality::Output, "{} in <Outputs>", v.name);
            assert_eq!(listed(derivatives), v.derivative_of.is_some(), "{} in <Derivatives>", v.name);
            let computed_state = is_state(v) || v.derivative_of.is_some();
            assert_eq!(
                listed(initial),
                matches!(v.causality, Causality::Output | Causality::CalculatedParameter) || computed_state,
                "{} in <InitialUnknowns>",
                v.name
            );
        }
    }

    #[test]
    fn the_derivatives_list_the_states_in_the_model_exchange_order() {
        use super::super::model_exchange::{STATES, state_name};
        let states: Vec<&str> = table()
            .iter()
            .filter_map(|d| d.derivative_of)
            .map(|vr| table().iter().find(|v| v.vr == vr).map_or("", |v| v.name))
            .collect();
        assert_eq!(states.len(), STATES);
        for (k, name) in states.iter().enumerate() {
            assert_eq!(*name, state_name(k), "state {k}");
        }
        // a derivative's dependencies: der(q[3]) on q_dot[3] only, der(v) on the input only
        let named = |n: &str| table().iter().find(|v| v.name == n).expect(n);
        assert_eq!(dependencies(named("der(q[3])")), vec![index_named("q_dot[3]")]);
        assert_eq!(dependencies(named("der(v)")), vec![index_named("u_acc_ext")]);
        assert_eq!(dependencies(named("x")), Vec::<usize>::new());
        assert_eq!(dependencies(named("der(q_dot[1])")).len(), 2 + 2 * 30 + 1);
    }

    #[test]
    fn capabilities_are_declared() {
        let xml = model_description();
        for flag in [
            "canHandleVariableCommunicationStepSize=\"true\"",
            "canGetAndSetFMUstate=\"true\"",
            "canSerializeFMUstate=\"true\"",
            "canNotUseMemoryManagementFunctions=\"true\"",
            "canRunAsynchronuously=\"false\"",
            "fmiVersion=\"2.0\"",
        ] {
            assert!(xml.contains(flag), "{flag}");
        }
    }

    #[test]
    fn floats_read_back_exactly() {
        for x in [0.025, 1e-9, 1000.0, 0.1 + 0.2, 6.0, 1e-3] {
            assert_eq!(real_text(x).parse::<f64>().ok(), Some(x));
        }
        assert_eq!(real_text(6.0), "6");
        assert_eq!(real_text(0.001), "0.001");
    }

    #[test]
    fn committed_fmi3_model_description_matches_the_table() {
        let path =
            std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("modelDescription/modelDescription3.xml");
        let committed = std::fs::read_to_string(&path).unwrap_or_default();
        assert_eq!(committed, model_description3(), "the library carries the committed copy");
        assert!(
            committed == generated3(),
            "{} differs from what src/fmi/variables.rs generates; regenerate it with\n    \
             cargo run --release --bin crane -- fmu --write-xml\nand commit it",
            path.display()
        );
        let token = instantiation_token();
        assert_eq!(token, generated_token(), "the committed token is the hash of the committed content");
        assert_eq!(token.len(), 38);
        assert_ne!(token, guid(), "the FMI 3.0 document is another document");
    }

    #[test]
    fn fmi3_lists_every_variable_once_by_its_value_reference() {
        let xml = model_description3();
        for v in table() {
            let tag = format!("name=\"{}\" valueReference=\"{}\"", escape(v.name), v.vr);
            assert_eq!(xml.matches(&tag).count(), 1, "{}", v.name);
            let output = format!("<Output valueReference=\"{}\" ", v.vr);
            assert_eq!(xml.contains(&output), v.causality == Causality::Output, "{} in <Output>", v.name);
            let derivative = format!("<ContinuousStateDerivative valueReference=\"{}\" ", v.vr);
            assert_eq!(
                xml.contains(&derivative),
                v.derivative_of.is_some(),
                "{} in <ContinuousStateDerivative>",
                v.name
            );
            let initial = format!("<InitialUnknown valueReference=\"{}\"/>", v.vr);
            assert_eq!(xml.contains(&initial), initial_unknown(v), "{} in <InitialUnknown>", v.name);
        }
        for flag in [
            "fmiVersion=\"3.0\"",
            "hasEventMode=\"false\"",
            "canReturnEarlyAfterIntermediateUpdate=\"false\"",
            "providesIntermediateUpdate=\"false\"",
            "canGetAndSetFMUState=\"true\"",
            "canSerializeFMUState=\"true\"",
            "canHandleVariableCommunicationStepSize=\"true\"",
            "<Float64 name=\"time\" valueReference=\"271\"",
        ] {
            assert!(xml.contains(flag), "{flag}");
        }
    }
}
