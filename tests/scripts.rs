//! The scripts in scripts/, run as `crane run` runs them, their outputs
//! checked against MODEL.md §7 and against physics.

mod common;
use common::*;
use crane::script::{Host, run_file};
use rhai::{Dynamic, Map, Scope};
use std::path::{Path, PathBuf};

fn out_dir(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("crane-scripts-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn run(name: &str) -> (Vec<Map>, PathBuf) {
    run_with(name, Scope::new())
}

/// A study script on its reduced grid (`quick`, as `crane run --quick` sets it).
fn run_quick(name: &str) -> (Vec<Map>, PathBuf) {
    let mut scope = Scope::new();
    scope.push_constant("quick", true);
    run_with(name, scope)
}

fn run_with(name: &str, mut scope: Scope) -> (Vec<Map>, PathBuf) {
    let dir = out_dir(name);
    let host = Host {
        out_dir: Some(dir.clone()),
        on_print: Some(std::sync::Arc::new(|_| {})),
        progress: false,
        native_work: crane::script::sandbox::NATIVE_WORK,
    };
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("scripts").join(name);
    let value = run_file(&path, &host, &mut scope).unwrap_or_else(|e| panic!("{e}"));
    let rows = value
        .into_array()
        .map(|a| a.into_iter().filter_map(|r| r.try_cast::<Map>()).collect())
        .unwrap_or_default();
    (rows, dir)
}

fn s(m: &Map, k: &str) -> String {
    m.get(k).unwrap_or_else(|| panic!("no {k} in {m:?}")).to_string()
}

fn f(m: &Map, k: &str) -> f64 {
    let v = m.get(k).unwrap_or_else(|| panic!("no {k} in {m:?}"));
    v.as_float().or_else(|_| v.as_int().map(|i| i as f64)).unwrap()
}

fn amps(m: &Map) -> Vec<f64> {
    m["A"].clone().into_array().unwrap().iter().map(|v: &Dynamic| v.as_float().unwrap()).collect()
}

/// A PNG that exists, decodes, has the expected size and is not one flat colour.
fn check_png(path: &Path) {
    let img = image::open(path).unwrap_or_else(|e| panic!("{}: {e}", path.display())).to_rgb8();
    assert_eq!(img.dimensions(), (1400, 1000));
    let first = *img.get_pixel(0, 0);
    let differing = img.pixels().filter(|p| **p != first).count();
    assert!(differing > 10_000, "{} is almost blank ({differing} pixels differ)", path.display());
}

/// Each computed row against its MODEL.md §7 row: (Δτ, A_1..A_5, Ψ, T) with MODEL.md's tolerances.
fn check_rows(rows: &[Map], spec: &[(f64, [f64; 5], f64, f64)]) {
    assert_eq!(rows.len(), spec.len());
    for (row, (dtau, a, psi, t)) in rows.iter().zip(spec) {
        assert_close("dtau", f(row, "dtau"), *dtau, 1e-12);
        for (got, want) in amps(row).iter().zip(a) {
            assert_close("A_k", *got, *want, 1e-4);
        }
        assert_rel("Psi", f(row, "psi"), *psi, 0.05);
        assert_close("T", f(row, "T"), *t, 0.01);
    }
}

#[test]
fn table2_script_matches_spec() {
    let (rows, dir) = run("table2.rhai");
    let spec = [
        (0.24, [0.6544, -0.4807, 0.8958, -0.4412, 0.6218], 3.53, 3.19),
        (0.30, [0.2656, 0.1149, 0.2421, 0.1283, 0.2491], 1.71, 3.49),
        (0.35, [0.1531, 0.1904, 0.1760, 0.1954, 0.1421], 0.97, 3.74),
    ];
    check_rows(&rows, &spec);
    let csv = std::fs::read_to_string(dir.join("table2.csv")).unwrap();
    assert_eq!(csv.lines().count(), 7, "header + paper and computed row per step length");
}

#[test]
fn table3_script_matches_spec() {
    let (rows, _) = run("table3.rhai");
    let spec = [
        (0.24, [0.6544, -0.4807, 0.8958, -0.4412, 0.6218], 3.53, 3.19),
        (0.21, [0.7512, -0.0857, 0.0777, -0.0172, 0.7027], 1.29, 3.04),
        (0.20, [0.7846, 0.1289, -0.3493, 0.1993, 0.7365], 0.23, 2.99),
        (0.20, [0.7782, 0.0937, -0.2642, 0.1587, 0.7335], 0.25, 2.99),
    ];
    check_rows(&rows, &spec);
}

#[test]
fn modes_script_gives_feasible_shortest_maneuvers() {
    let (rows, _) = run("modes.rhai");
    assert_eq!(rows.iter().map(|r| f(r, "n")).collect::<Vec<_>>(), [1.0, 3.0, 5.0, 7.0]);
    for r in &rows {
        let n = f(r, "n");
        assert_eq!(f(r, "steps"), 2.0 * n + 3.0, "m = 2n + 3");
        assert_close("t_a = m dtau", f(r, "t_a"), f(r, "steps") * f(r, "dtau"), 1e-9);
        // negated deceleration: T = t_a + d/v_f
        assert_close("T", f(r, "T"), f(r, "t_a") + 0.6 / 0.3, 1e-9);
        // vibration-free on the nonlinear plant: well under 1 % of TORB's residual
        assert!(f(r, "residual_percent") < 1.0, "n = {n}: {} % of TORB", f(r, "residual_percent"));
        // the smallest feasible step on the 0.01 s grid
        assert!((f(r, "dtau") / 0.01 - (f(r, "dtau") / 0.01).round()).abs() < 1e-9);
    }
}

#[test]
fn step_length_script_draws_fig3() {
    let (rows, dir) = run("step_length.rhai");
    check_png(&dir.join("step_length.png"));
    // longer steps: longer maneuvers, smaller Ψ (MODEL.md §7 Table 2 ordering)
    let t: Vec<f64> = rows.iter().take(3).map(|r| f(r, "T")).collect();
    let psi: Vec<f64> = rows.iter().take(3).map(|r| f(r, "psi")).collect();
    assert!(t[0] < t[1] && t[1] < t[2], "{t:?}");
    assert!(psi[0] > psi[1] && psi[1] > psi[2], "{psi:?}");
    assert_close("TORB T", f(&rows[3], "T"), 0.6 / 0.3 + 0.3 / 0.9, 1e-9);
}

#[test]
fn depths_script_draws_fig4() {
    let (rows, dir) = run("depths.rhai");
    check_png(&dir.join("depths.png"));
    // MODEL.md §7 Table 3, mirrored deceleration
    for (r, t) in rows.iter().zip([3.19, 3.04, 2.99, 2.99]) {
        assert_close("T", f(r, "T"), t, 0.01);
    }
}

#[test]
fn pick_place_script_moves_out_and_back_without_residual() {
    let dir = out_dir("pick_place");
    let host = Host {
        out_dir: Some(dir.clone()),
        on_print: Some(std::sync::Arc::new(|_| {})),
        progress: false,
        native_work: crane::script::sandbox::NATIVE_WORK,
    };
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("scripts/pick_place.rhai");
    let value = run_file(&path, &host, &mut Scope::new()).unwrap();
    let m = value.try_cast::<crane::script::ScriptManeuver>().expect("the script ends with its maneuver");
    assert_eq!(m.0.len(), 5);
    check_png(&dir.join("pick_place.png"));
}

#[test]
fn sensitivity_script_bands_widen_with_command_length_and_with_depth() {
    let (rows, dir) = run_quick("sensitivity.rhai");
    let msic = |hw: f64| -> Vec<(f64, f64)> {
        rows.iter()
            .filter(|r| f(r, "hw") == hw && s(r, "label").starts_with("MSIC"))
            .map(|r| (f(r, "t_a"), f(r, "band_width")))
            .collect()
    };
    let (shallow, deep) = (msic(0.1), msic(0.4));
    assert_eq!(shallow.len(), 3, "three command lengths: {rows:?}");
    // the paper's Fig. 13: at h/W = 0.1 the MSIC's 5 % band widens as t_a grows ...
    assert!(shallow.windows(2).all(|w| w[1].0 > w[0].0 && w[1].1 > w[0].1), "{shallow:?}");
    // ... and it is wider for deep liquid than for shallow, length for length
    for (s, d) in shallow.iter().zip(&deep) {
        assert!(d.1 >= s.1, "h/W = 0.4 band {} narrower than h/W = 0.1 band {}", d.1, s.1);
    }
    // at the modelled depth every command leaves under 1 % of TORB's residual (nonlinearity only)
    for r in &rows {
        let pct = f(r, "at_1");
        let tol = if s(r, "label").starts_with("EI") { 5.0 } else { 1.0 }; // EI leaves v_tol by design
        assert!(pct < tol, "{}: {pct} % at the modelled depth", s(r, "label"));
    }
    assert!(rows.iter().any(|r| s(r, "label") == "ZV"), "the standard shapers are on the same axes");
    for name in ["sensitivity_h_hw0.1.png", "sensitivity_h_hw0.4.png"] {
        check_png(&dir.join(name));
    }
    let csv = std::fs::read_to_string(dir.join("sensitivity.csv")).unwrap();
    assert_eq!(csv.lines().count(), rows.len() + 1);
}

#[test]
fn disturbance_script_replanning_cancels_the_initial_state() {
    let (rows, dir) = run_quick("disturbance.rhai");
    assert_eq!(rows.len(), 5, "three swing angles and two slosh levels");
    for r in rows.iter().filter(|r| f(r, "initial") > 0.0) {
        // from rest the command leaves the free oscillation; re-planned it cancels it
        assert!(f(r, "residual") > 0.5 * f(r, "initial"), "{r:?}");
        assert!(f(r, "replanned") < 0.05 * f(r, "residual"), "{r:?}");
    }
    check_png(&dir.join("disturbance.png"));
}

#[test]
fn tradeoff_script_lengthens_t_by_13_dtau_and_calms_the_liquid() {
    let (rows, dir) = run_quick("tradeoff.rhai");
    assert!(rows.len() >= 6, "{rows:?}");
    for r in &rows {
        // n = 5: m = 13 steps per stage, cruise at v_f over the rest of d = 0.6 m at 0.3 m/s
        assert_close("T", f(r, "T"), 13.0 * f(r, "dtau") + 0.6 / 0.3, 1e-9);
        assert_close("TORB T", f(r, "torb_T"), 0.6 / 0.3 + 0.3 / 0.9, 1e-9);
    }
    for hw in [0.1, 0.6] {
        let psi: Vec<f64> = rows.iter().filter(|r| f(r, "hw") == hw).map(|r| f(r, "psi")).collect();
        assert!(psi.last() < psi.first(), "h/W = {hw}: the longest step is calmer: {psi:?}");
    }
    check_png(&dir.join("tradeoff.png"));
}

#[test]
fn unmodelled_script_leaves_only_nonlinearity_when_every_mode_is_designed() {
    let (rows, dir) = run_quick("unmodelled.rhai");
    let (few, all) = (&rows[0], &rows[rows.len() - 1]);
    assert_eq!((f(few, "n_design"), f(all, "n_design")), (1.0, 5.0));
    assert!(f(all, "residual_percent") < 1.0, "{all:?}");
    assert!(f(few, "residual") > f(all, "residual"), "{rows:?}");
    check_png(&dir.join("unmodelled.png"));
}

#[test]
fn wall_force_script_msic_leaves_no_force_oscillation() {
    let (rows, dir) = run_quick("wall_force.rhai");
    let get = |c: &str| rows.iter().find(|r| s(r, "command") == c).unwrap();
    let (torb, msic) = (get("TORB"), get("MSIC"));
    assert!(f(msic, "residual_peak") < 0.01 * f(torb, "residual_peak"), "{rows:?}");
    // TORB ends its move with the liquid still sloshing: the peak after T is the peak overall
    assert!(f(torb, "residual_peak") > 0.5 * f(torb, "peak"), "{torb:?}");
    check_png(&dir.join("wall_force.png"));
}

#[test]
fn sine_fit_script_reaches_v_f_and_leaves_under_one_percent() {
    let (rows, dir) = run_quick("sine_fit.rhai");
    let fit = rows.iter().find(|r| s(r, "label") == "fit").unwrap();
    assert_eq!(f(fit, "terms"), 6.0);
    assert_rel("v(t_a)", f(fit, "v_a"), f(fit, "v_f"), 0.01);
    let sine = rows.iter().find(|r| s(r, "label").starts_with("sine")).unwrap();
    assert!(f(sine, "residual_percent") < 1.0, "{sine:?}");
    check_png(&dir.join("sine_fit.png"));
}

#[test]
fn comparison_script_to_zv_is_shortest_and_all_cancel_the_residual() {
    let (rows, dir) = run_quick("comparison.rhai");
    let get = |l: &str| rows.iter().find(|r| s(r, "label") == l).unwrap_or_else(|| panic!("no {l}"));
    // MODEL.md §8 / the paper: TO ZV is shorter than the MSIC on the same case
    assert!(f(get("TO ZV"), "T") < f(get("MSIC"), "T"));
    assert_close("TORB T", f(get("TORB"), "T"), 5.0 / 1.0 + 1.0 / 0.3, 1e-9);
    for l in ["MSIC", "ZVMM", "TO ZV"] {
        assert!(f(get(l), "residual_percent") < 1.0, "{l}: {:?}", get(l));
        assert!(f(get(l), "linear_residual") < 1e-6 * f(get("TORB"), "linear_residual"), "{l}");
        assert!(f(get(l), "peak_accel") <= 0.3 + 1e-9, "{l} respects a_max");
    }
    check_png(&dir.join("comparison.png"));
}

#[test]
fn robust_script_keeps_the_whole_band_where_the_msic_does_not() {
    let (rows, dir) = run_quick("robust.rhai");
    let get =
        |l: &str| rows.iter().find(|r| r.contains_key("label") && s(r, "label").starts_with(l)).unwrap();
    let (msic, robust, spill) = (get("MSIC"), get("robust ±30 % depth"), get("robust, spill"));
    // the prototype's figures at t_a = 1.95 s: MSIC under 5 % only from 0.88 up; robust over 0.7–1.3
    assert!(f(msic, "band_lo") > 0.75, "{msic:?}");
    for r in [robust, spill] {
        assert!(f(r, "band_lo") <= 0.7 + 1e-9 && f(r, "band_hi") >= 1.3 - 1e-9, "{r:?}");
        assert!(f(r, "worst") <= 2.8, "{r:?}");
    }
    assert!(f(get("robust, fastest"), "t_a") < 1.95 && f(get("robust, fastest"), "worst") <= 5.0 + 1e-9);
    let modes: Vec<&Map> = rows.iter().filter(|r| r.contains_key("solve_seconds")).collect();
    assert_eq!(modes.len(), 2, "n = 1 and 3 on the reduced grid");
    for m in modes {
        assert!(f(m, "band_lo") <= 0.7 + 1e-9 && f(m, "band_hi") >= 1.3 - 1e-9, "{m:?}");
    }
    check_png(&dir.join("robust.png"));
}

/// The first `rhai` code block of README.md's "## Scripts" section.
fn readme_example() -> String {
    let readme = std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join("README.md")).unwrap();
    let section = &readme[readme.find("## Scripts").expect("README has a Scripts section")..];
    let start = section.find("```rhai\n").expect("a rhai block") + "```rhai\n".len();
    let len = section[start..].find("```").unwrap();
    section[start..start + len].to_string()
}

#[test]
fn readme_rhai_example_shows_what_it_claims() {
    let code = readme_example();
    let dir = out_dir("readme");
    let script = dir.join("readme.rhai");
    std::fs::write(&script, &code).unwrap();
    let printed = std::sync::Arc::new(std::sync::Mutex::new(Vec::<String>::new()));
    let sink = printed.clone();
    let host = Host {
        out_dir: Some(dir.clone()),
        on_print: Some(std::sync::Arc::new(move |s: &str| sink.lock().unwrap().push(s.to_string()))),
        progress: false,
        native_work: crane::script::sandbox::NATIVE_WORK,
    };
    let _value = run_file(&script, &host, &mut Scope::new()).unwrap_or_else(|e| panic!("{e}\n{code}"));
    let line = printed.lock().unwrap().join("\n");
    let pct: f64 = line
        .split("residual after the last move ")
        .nth(1)
        .and_then(|s| s.split_whitespace().next())
        .and_then(|s| s.parse().ok())
        .unwrap_or_else(|| panic!("no residual printed: {line}"));
    // MODEL.md §4, §9.3: the negated deceleration leaves ~0.1 % of TORB's on the nonlinear
    // plant, the mirrored ~5 %; the README says about 0.07 %
    assert!(pct < 0.2, "the example shows {pct} % of TORB's, not a residual far below it");
    let readme = std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join("README.md")).unwrap();
    assert!(
        readme.contains(&format!("about {:.2} % of TORB's", pct)),
        "the README's figure is the run's: {pct}"
    );
    // every curve labelled by its command, the reference simulated over the same 12 s
    for call in code.split("simulate(").skip(1) {
        let args = &call[..call.find(";\n").unwrap()];
        assert!(args.contains("label: \"msic\"") || args.contains("label: \"torb\""), "unlabelled: {args}");
        assert!(args.contains("t_end: 12"), "the reference ends with the shaped run: {args}");
    }
    let csv = std::fs::read_to_string(dir.join("pick_place.csv")).unwrap();
    let last: Vec<f64> = csv.lines().last().unwrap().split(',').map(|c| c.parse().unwrap()).collect();
    assert!((last[0] - 12.0).abs() < 1e-9 && last[1].abs() < 1e-12, "back at x = 0 by t = 12 s");
    check_png(&dir.join("pick_place.png"));
}

#[test]
fn short_moves_script_draws_t_against_d_down_to_1_mm() {
    let (rows, dir) = run_quick("short_moves.rhai");
    assert_eq!(rows.len(), 4 * 7, "4 commands at 7 distances");
    let p = crane::model::Params::default();
    for label in ["MSIC", "TORB", "ZVD", "robust"] {
        let curve: Vec<(f64, f64)> =
            rows.iter().filter(|r| s(r, "command") == label).map(|r| (f(r, "d"), f(r, "T"))).collect();
        assert_eq!(curve.len(), 7);
        // robust's curve ends at 1 m, where its design stays within the work bound
        let top = if label == "robust" { 1.0 } else { 2.0 };
        assert!((curve[0].0 - 1e-3).abs() < 1e-12 && (curve[6].0 - top).abs() < 1e-9, "{curve:?}");
        assert!(curve.windows(2).all(|w| w[1].1 >= w[0].1 - 1e-9), "{label}: T falls with d: {curve:?}");
        for &(d, t) in &curve {
            // no command is faster than the time-optimal rigid-body move
            let torb = if d < p.v_max * p.v_max / p.a_max {
                2.0 * (d / p.a_max).sqrt()
            } else {
                d / p.v_max + p.v_max / p.a_max
            };
            if label == "TORB" {
                assert_close("TORB's T", t, torb, 1e-9);
            } else {
                assert!(t > torb, "{label} at d = {d} m: T = {t} s");
            }
        }
    }
    check_png(&dir.join("short_moves.png"));
}

#[test]
fn live_script_ends_each_run_at_rest_at_its_target() {
    let (rows, dir) = run("live.rhai");
    assert_eq!(rows.len(), 2);
    for row in &rows {
        let run = s(row, "run");
        // at rest at the last target: 1.2 m, and the joystick's 0.3 m/s for 4 s less 0.2 m/s for 3 s
        assert_close(&format!("{run}: x_end"), f(row, "x_end"), f(row, "target"), 1e-6);
        assert!(f(row, "v_end").abs() < 1e-9, "{run}: v_end = {}", f(row, "v_end"));
        // the design model's rest leaves only the nonlinearity: the time-optimal re-plans
        // swing the load to 7° and keep under 2 % of TORB's residual, ZVD's gentler
        // session under 1 %
        let bound = if run == "target" { 2.0 } else { 1.0 };
        assert!(f(row, "residual_percent") < bound, "{run}: {} % of TORB's", f(row, "residual_percent"));
    }
    assert_eq!(f(&rows[0], "target"), 1.2);
    assert_eq!(f(&rows[0], "replans"), 3.0);
    assert_close("joystick target", f(&rows[1], "target"), 0.3 * 4.0 - 0.2 * 3.0, 1e-12);
    check_png(&dir.join("live_target.png"));
    check_png(&dir.join("live_joystick.png"));
}

/// A host that writes no files and swallows prints.
fn quiet() -> Host {
    Host {
        out_dir: None,
        on_print: Some(std::sync::Arc::new(|_| {})),
        progress: false,
        native_work: crane::script::sandbox::NATIVE_WORK,
    }
}

/// The number a one-line script gives.
fn number(src: &str) -> f64 {
    let v = crane::script::eval_str(src, &quiet()).unwrap_or_else(|e| panic!("{src}: {e}"));
    v.as_float().unwrap_or_else(|t| panic!("{src} gave a {t}, not a number"))
}

#[test]
fn simulate_from_an_initial_state_reads_the_residual_it_leaves() {
    let lin = "model: \"linear\"";
    // a move of (almost) no length: the state at its end is the initial one, whose eq. 15
    // amplitude is θ_0 itself; the 67 µs of the move change it by O(g θ_0 t / (ω h))
    let tiny = number(&format!(
        "simulate(crane(#{{ d: 0.000000001 }}), torb(), #{{ theta_0: 0.05, {lin} }}).residual"
    ));
    assert_rel("eq. 15 of (θ_0 = 0.05, rest)", tiny, 0.05, 1e-2);
    // superposition on the linear model: the MSIC designed from rest leaves (almost) nothing of
    // its own, so from θ_0 it leaves the free oscillation of θ_0 over its T, that is what a
    // dwell of T leaves
    let kept = number(&format!("simulate(crane(), msic(), #{{ theta_0: 0.02, {lin} }}).residual"));
    let free = number(&format!(
        "let t = simulate(crane(), msic()).T; \
         simulate(crane(), dwell(t) + move_to(0.000000001, torb()), #{{ theta_0: 0.02, {lin} }}).residual"
    ));
    assert_rel("the MSIC from θ_0 against the free swing over its T", kept, free, 1e-3);
    // re-planned from θ_0, the acceleration stage cancels it as well: exactly on the linear
    // model (MODEL.md §4), and far below the swing kept on the nonlinear one
    let replanned = number(&format!(
        "simulate(crane(), msic(#{{ replan: true }}), #{{ theta_0: 0.02, {lin} }}).residual"
    ));
    assert!(replanned < 1e-6 * 0.02, "re-planned on the linear model: {replanned}");
    for initial in ["theta_0: 0.02", "theta_dot_0: 0.05", "q1_0: 0.005"] {
        let run = |cmd: &str| number(&format!("simulate(crane(), {cmd}, #{{ {initial} }}).residual"));
        let (kept, replanned) = (run("msic()"), run("msic(#{ replan: true })"));
        assert!(kept.is_finite() && kept > 0.0, "{initial}: {kept}");
        assert!(replanned < 0.1 * kept, "{initial}: re-planned {replanned}, designed from rest {kept}");
    }
    // TORB from θ_0 has a residual, and the percentage of TORB's is its own: 100 %
    let torb = number("simulate(crane(), torb(), #{ theta_0: 0.02 }).residual");
    assert!(torb.is_finite() && torb > 0.0, "{torb}");
    assert_close(
        "TORB in % of TORB's",
        number("simulate(crane(), torb(), #{ theta_0: 0.02 }).residual_percent"),
        100.0,
        1e-9,
    );
    let err =
        crane::script::eval_str("simulate(crane(), torb(), #{ theta_0: 1.0 / 0.0 })", &quiet()).unwrap_err();
    assert!(err.contains("theta_0") && err.contains("finite"), "{err}");
}

#[test]
fn a_missing_maneuver_named_by_a_relative_path_says_where_it_was_looked_for() {
    use crane::fmi::abi::*;
    use crane::fmi::c_types::*;
    // the harness's unit has the resource location file:///nonexistent/resources
    let f = common::logged::Logged::new();
    assert_eq!(f.set_string("maneuver", "pick_place.rhai"), fmi2OK);
    assert_eq!(fmi2SetupExperiment(f.c, 0, 0.0, 0.0, 0, 0.0), fmi2OK);
    assert_eq!(fmi2EnterInitializationMode(f.c), fmi2OK);
    assert_eq!(fmi2ExitInitializationMode(f.c), fmi2Error);
    let msg = f.last_error();
    assert!(msg.contains("/nonexistent/resources/pick_place.rhai"), "the full path tried: {msg}");
    assert!(msg.contains("looked for pick_place.rhai in /nonexistent/resources"), "{msg}");
    assert!(msg.contains("resolved against the unit's resources directory"), "{msg}");
    assert!(msg.contains("an absolute path"), "{msg}");
}
