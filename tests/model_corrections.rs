//! The corrections docs/MODEL.md §9 makes to the paper's printed formulas, each against the
//! evidence: the paper's own Table 2 (MODEL.md §7), or an identity the printed form breaks.

mod common;
use common::params;
use crane::command::MsicDesigner;
use crane::model::{Equivalent, ModelKind, Plant};
use std::f64::consts::PI;

/// Table 2's first row (h/W = 0.1, Δτ = 0.24 s), MODEL.md §7.
const TABLE2_ROW1: [f64; 5] = [0.6544, -0.4807, 0.8958, -0.4412, 0.6218];

fn msic_amplitudes(eq: Equivalent, dtau: f64) -> Vec<f64> {
    let designer = MsicDesigner::new(&Plant::new(eq, ModelKind::Linear)).unwrap();
    designer.design(dtau, 0.3).unwrap().amplitudes
}

/// The same model with the arms the paper prints, `l_i = L − h_i` (and `I_eq`, `M_l`
/// rebuilt from them).
fn with_printed_arms(mut eq: Equivalent, big_l: f64) -> Equivalent {
    let (mut i_eq, mut m_l) = (eq.i_eq, eq.m_l);
    for m in &mut eq.modes {
        i_eq -= m.mass * m.arm * m.arm;
        m_l -= m.mass * m.arm;
        m.arm = big_l - m.height;
        i_eq += m.mass * m.arm * m.arm;
        m_l += m.mass * m.arm;
    }
    eq.i_eq = i_eq;
    eq.m_l = m_l;
    eq
}

#[test]
fn the_arm_l_plus_h_i_reproduces_table2_and_the_printed_l_minus_h_i_does_not() {
    let p = params(0.025, 1);
    let eq = Equivalent::new(&p);
    let big_l = p.cable + p.height - p.level / 2.0;
    for m in &eq.modes {
        assert!((m.arm - (big_l + m.height)).abs() < 1e-15, "l_i = L + h_i");
    }
    let corrected = msic_amplitudes(eq.clone(), 0.24);
    let printed = msic_amplitudes(with_printed_arms(eq, big_l), 0.24);
    let worst = |a: &[f64]| a.iter().zip(&TABLE2_ROW1).map(|(x, y)| (x - y).abs()).fold(0.0, f64::max);
    assert!(worst(&corrected) < 1e-4, "L + h_i: {corrected:?}");
    assert!(worst(&printed) > 1e-3, "L − h_i would have matched Table 2: {printed:?}");
}

#[test]
fn omega_i_squared_is_k_i_over_m_i() {
    // ω_i² = k_i/m_i = (jπg/W) tanh(jπh/W): the spring–mass frequency of the model's own
    // m_i and k_i (the printed A1e is not that ratio)
    for h in [0.025, 0.05, 0.15, 0.2] {
        let p = params(h, 5);
        for (i, m) in Equivalent::new(&p).modes.iter().enumerate() {
            let j = (2 * i + 1) as f64;
            let closed = j * PI * p.g / p.width * (j * PI * h / p.width).tanh();
            assert!(
                (m.omega * m.omega / (m.stiffness / m.mass) - 1.0).abs() < 1e-12,
                "h = {h}, i = {}",
                i + 1
            );
            assert!((m.omega * m.omega / closed - 1.0).abs() < 1e-12, "h = {h}, i = {}", i + 1);
        }
    }
}

#[test]
fn every_test_model_md_names_exists() {
    // docs/MODEL.md names the tests that hold each section as `file.rs::name` (Rust, under
    // tests/), `src/…/file.rs::name` (a unit test) or `tests/python/file.py::name`; each must be
    // a test function there
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
    let doc = std::fs::read_to_string(root.join("docs/MODEL.md")).unwrap();
    let mut checked = 0;
    for cite in doc.split('`').filter(|c| c.contains("::")) {
        let (file, name) = cite.split_once("::").unwrap();
        if !(file.ends_with(".rs") || file.ends_with(".py"))
            || file.ends_with("/file.py")
            || file.starts_with("file.")
        {
            continue; // a path in the code (`sim::RESIDUAL_DEFINITION`) or the notation's example
        }
        let path = if file.starts_with("tests/") || file.starts_with("src/") {
            root.join(file)
        } else {
            root.join("tests").join(file)
        };
        let source =
            std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{cite}: {}: {e}", path.display()));
        let def = if file.ends_with(".py") { format!("def {name}(") } else { format!("fn {name}()") };
        assert!(source.contains(&def), "MODEL.md cites {cite}, which {} does not define", path.display());
        checked += 1;
    }
    assert!(checked >= 20, "only {checked} citations found");
}
