//! The registry drives every interface: the README's settings table is the registry's,
//! and the FMU's enumerations (committed XML), rhai's constructors and `crane design
//! --command` accept exactly the catalogue's names (the FMU adds `external`, `target` and
//! `joystick`, driven by its inputs).

use crane::command::{COMMANDS, CommandKind};
use crane::registry::{COMMAND_ENUM, ENUMERATIONS, INPUT_COMMANDS, SETTINGS, markdown_table};
use std::collections::BTreeSet;
use std::path::Path;

const BEGIN: &str = "<!-- settings: generated from src/registry.rs -->\n";
const END: &str = "<!-- end of settings -->";

#[test]
fn the_readme_settings_table_is_the_registry() {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("README.md");
    let text = std::fs::read_to_string(&path).unwrap();
    let a = text.find(BEGIN).expect("the README marks its settings table") + BEGIN.len();
    let b = a + text[a..].find(END).expect("the table's end marker");
    let want = markdown_table();
    if text[a..b] != want {
        if std::env::var_os("CRANE_BLESS").is_some() {
            std::fs::write(&path, format!("{}{want}{}", &text[..a], &text[b..])).unwrap();
            return;
        }
        panic!(
            "README.md's settings table differs from the registry; run CRANE_BLESS=1 cargo test --release --test registry"
        );
    }
    for s in &SETTINGS {
        assert!(want.contains(&format!("| `{}` |", s.name)), "{}", s.name);
    }
}

/// The items of `<SimpleType name=NAME>` in the committed modelDescription.xml.
fn xml_items(name: &str) -> Vec<(String, i32)> {
    let xml = crane::fmi::description::model_description();
    let start = xml.find(&format!("<SimpleType name=\"{name}\"")).expect(name);
    let end = start + xml[start..].find("</SimpleType>").unwrap();
    xml[start..end]
        .split("<Item ")
        .skip(1)
        .map(|item| {
            let attr = |k: &str| {
                let i = item.find(&format!("{k}=\"")).unwrap() + k.len() + 2;
                item[i..i + item[i..].find('"').unwrap()].to_string()
            };
            (attr("name"), attr("value").parse().unwrap())
        })
        .collect()
}

#[test]
fn the_xml_enumerations_are_the_registry() {
    for e in ENUMERATIONS {
        let want: Vec<(String, i32)> = e.items.iter().map(|i| (i.name.to_string(), i.value)).collect();
        assert_eq!(xml_items(e.name), want, "{}", e.name);
    }
    let fmu: BTreeSet<String> = xml_items(COMMAND_ENUM.name).into_iter().map(|(n, _)| n).collect();
    let mut catalogue: BTreeSet<String> = COMMANDS.iter().map(|e| e.name.to_string()).collect();
    catalogue.extend(INPUT_COMMANDS.iter().map(|c| c.0.to_string()));
    assert_eq!(fmu, catalogue);
}

#[test]
fn rhai_has_exactly_one_constructor_per_command() {
    let engine = crane::script::engine(&crane::script::Host::default());
    for e in &COMMANDS {
        let kind: String =
            engine.eval(&format!("{}().kind", e.name)).unwrap_or_else(|err| panic!("{}: {err}", e.name));
        assert_eq!(kind, e.name);
    }
    assert!(engine.eval::<rhai::Dynamic>("external()").is_err(), "external is the FMU's own");
}

#[test]
fn crane_design_accepts_exactly_the_catalogue() {
    let crane = |cmd: &str| {
        std::process::Command::new(env!("CARGO_BIN_EXE_crane"))
            .args(["design", "--command", cmd, "--json"])
            .output()
            .expect("crane runs")
    };
    for kind in CommandKind::ALL {
        let out = crane(kind.name());
        assert!(out.status.success(), "{}: {}", kind.name(), String::from_utf8_lossy(&out.stderr));
    }
    for name in ["external", "zw", "3"] {
        let out = crane(name);
        assert!(!out.status.success(), "--command {name} must be refused");
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(err.contains("robust") && err.contains("torb"), "{err}");
    }
}
