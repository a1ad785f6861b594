//! The `crane` command line: design, simulate and run give what docs/MODEL.md says.

mod common;

use common::crane;

#[test]
fn design_json_gives_the_table3_row() {
    let (ok, out, err) = crane(&["design", "--h", "0.05", "--decel", "mirrored", "--json"]);
    assert!(ok, "{err}");
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    assert!(
        (v["dtau"].as_f64().unwrap() - 0.21).abs() < 1e-12,
        "MODEL.md §7 Table 3: dtau = 0.21 s at h/W = 0.2"
    );
    let a1 = v["amplitudes"][0].as_f64().unwrap();
    assert!((a1 - 0.7512).abs() < 1e-4, "MODEL.md §7 Table 3: A_1 = 0.7512, got {a1}");
    assert!((v["T"].as_f64().unwrap() - 3.04).abs() < 0.01);
    assert!((v["psi_mm"].as_f64().unwrap() - 1.29).abs() < 0.05 * 1.29);
}

#[test]
fn bad_parameter_is_named_and_fails() {
    let (ok, _, err) = crane(&["design", "--h", "0.7"]);
    assert!(!ok);
    assert!(err.contains("h = 0.7") && err.contains("h < H = 0.5"), "{err}");
}

#[test]
fn simulate_writes_csv_and_plot() {
    let dir = std::env::temp_dir().join(format!("crane-cli-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let (csv, png) = (dir.join("r.csv"), dir.join("r.png"));
    let (ok, out, err) = crane(&[
        "simulate",
        "--command",
        "torb",
        "--csv",
        csv.to_str().unwrap(),
        "--plot",
        png.to_str().unwrap(),
    ]);
    assert!(ok, "{err}");
    assert!(out.contains("T = 2.3333 s"), "TORB: T = d/v_f + v_f/a_max: {out}");
    let text = std::fs::read_to_string(&csv).unwrap();
    assert!(text.starts_with("time,x,v,u_acc,theta"));
    let last: Vec<f64> = text.lines().last().unwrap().split(',').map(|c| c.parse().unwrap()).collect();
    assert!((last[1] - 0.6).abs() < 1e-12, "the jib ends at d");
    assert!(std::fs::metadata(&png).unwrap().len() > 10_000);
}

#[test]
fn run_executes_a_script_into_its_output_directory() {
    let dir = std::env::temp_dir().join(format!("crane-cli-run-{}", std::process::id()));
    let script = concat!(env!("CARGO_MANIFEST_DIR"), "/scripts/table2.rhai");
    let (ok, out, err) = crane(&["run", script, "--out", dir.to_str().unwrap()]);
    assert!(ok, "{err}");
    assert!(out.contains("Table 2"), "{out}");
    assert!(dir.join("table2.csv").is_file());
}

#[test]
fn run_quick_runs_a_study_on_its_reduced_grid() {
    let dir = std::env::temp_dir().join(format!("crane-cli-quick-{}", std::process::id()));
    let script = concat!(env!("CARGO_MANIFEST_DIR"), "/scripts/tradeoff.rhai");
    let (ok, out, err) = crane(&["run", script, "--quick", "--out", dir.to_str().unwrap()]);
    assert!(ok, "{err}");
    assert!(out.contains("reduction"), "{out}");
    // the reduced grid has two depths (h/W = 0.1 and 0.6), the full one five
    let csv = std::fs::read_to_string(dir.join("tradeoff.csv")).unwrap();
    let depths: std::collections::BTreeSet<&str> =
        csv.lines().skip(1).filter_map(|l| l.split(',').next()).collect();
    assert_eq!(depths.len(), 2, "{csv}");
    assert!(dir.join("tradeoff.png").is_file());
}

#[test]
fn design_takes_every_command_and_any_design_option() {
    let (ok, out, err) = crane(&["design", "--command", "robust", "--option", "t_a_target=1.95", "--json"]);
    assert!(ok, "{err}");
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    // the stage on the 0.01 s sampling grid, T = t_a + d/v_f
    assert_eq!(v["steps"], 195);
    assert!((v["T"].as_f64().unwrap() - (1.95 + 0.6 / 0.3)).abs() < 1e-9, "{v}");
    let (ok, _, err) = crane(&["design", "--command", "robus"]);
    assert!(!ok && err.contains("robust") && err.contains("tozv"), "{err}");
    let (ok, _, err) = crane(&["design", "--option", "robust_hh=0.2"]);
    assert!(!ok && err.contains("robust_hh") && err.contains("robust_h"), "{err}");
}

#[test]
fn simulate_csv_columns_are_the_fmu_s_output_names_in_its_order() {
    use crane::fmi::variables::{Causality, by_reference, reference_of};
    let dir = std::env::temp_dir().join(format!("crane-cli-names-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let csv = dir.join("names.csv");
    let (ok, _, err) = crane(&["simulate", "--n-modes", "3", "--t-end", "6", "--csv", csv.to_str().unwrap()]);
    assert!(ok, "{err}");
    let text = std::fs::read_to_string(&csv).unwrap();
    let header: Vec<&str> = text.lines().next().unwrap().split(',').collect();
    assert_eq!(header[0], "time", "FMPy's first column");
    // psi_mm: the FMU's psi, named with its unit (mm)
    let refs: Vec<u32> = header[1..]
        .iter()
        .map(|n| n.strip_suffix("_mm").unwrap_or(n))
        .map(|n| reference_of(n).unwrap_or_else(|| panic!("column {n:?} is no FMU variable")))
        .collect();
    for (n, vr) in header[1..].iter().zip(&refs) {
        assert_eq!(by_reference(*vr).unwrap().causality, Causality::Output, "{n} is an FMU output");
    }
    assert!(refs.windows(2).all(|w| w[0] < w[1]), "the FMU's order: {header:?}");
    for want in ["q[1]", "q[3]", "q_dot[3]", "vib_amp", "F_wall"] {
        assert!(header.contains(&want), "{want} in {header:?}");
    }
    // vib_amp is eq. 15 of the state, as the FMU's output: at 6 s, after the move, the MSIC's
    // residual is small next to its peak during the move
    let col = |name: &str| -> Vec<f64> {
        let k = header.iter().position(|h| *h == name).unwrap();
        text.lines().skip(1).map(|l| l.split(',').nth(k).unwrap().parse().unwrap()).collect()
    };
    let vib = col("vib_amp");
    let peak = vib.iter().cloned().fold(0.0, f64::max);
    assert!(*vib.last().unwrap() < 0.01 * peak, "{} vs {peak}", vib.last().unwrap());
}

#[test]
fn simulate_runs_the_live_commands_from_their_schedules() {
    let dir = std::env::temp_dir().join(format!("crane-cli-live-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let csv = dir.join("target.csv");
    // a target changed twice in mid-move: at rest at the last, after three re-plans
    let (ok, out, err) = crane(&[
        "simulate",
        "--command",
        "target",
        "--robust-h",
        "0",
        "--x-target",
        "0:0.6,1:0.3,2:1.2",
        "--csv",
        csv.to_str().unwrap(),
    ]);
    assert!(ok, "{err}");
    assert!(out.contains("3 re-plans"), "{out}");
    let text = std::fs::read_to_string(&csv).unwrap();
    let last: Vec<f64> = text.lines().last().unwrap().split(',').map(|c| c.parse().unwrap()).collect();
    assert!((last[0] - 17.0).abs() < 1e-9, "t_end: 15 s after the last target");
    assert!((last[1] - 1.2).abs() < 1e-6 && last[2].abs() < 1e-9, "at rest at 1.2 m: {last:?}");
    // a speed demand of 0.2 m/s held 3 s: 0.6 m, the shaper's delay and ramps moving no distance
    let (ok, out, err) =
        crane(&["simulate", "--command", "joystick", "--v-demand", "0:0.2,3:0", "--t-end", "10"]);
    assert!(ok, "{err}");
    assert!(out.contains("x_end = 0.600000 m") && out.contains("still moving at t_end: false"), "{out}");
    // their schedules are required and checked; design has no live commands
    for (args, says) in [
        (&["simulate", "--command", "target"][..], "--x-target"),
        (&["simulate", "--command", "target", "--x-target", "0:0.6,-1:2"][..], "strictly ascending"),
        (&["simulate", "--command", "joystick", "--v-demand", "0.2"][..], "TIME:VALUE"),
        (&["design", "--command", "target"][..], "crane simulate --command target"),
        (&["simulate", "--command", "external"][..], "the FMU's own"),
    ] {
        let (ok, _, err) = crane(args);
        assert!(!ok && err.contains(says), "{args:?}: {err}");
    }
}

/// The columns of a CSV that `crane simulate --csv` wrote: the header, then each row's numbers.
fn csv_rows(path: &std::path::Path) -> (Vec<String>, Vec<Vec<f64>>) {
    let text = std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let mut lines = text.lines();
    let header = lines.next().unwrap().split(',').map(String::from).collect();
    let rows = lines.map(|l| l.split(',').map(|c| c.parse().unwrap()).collect()).collect();
    (header, rows)
}

fn temp_dir(name: &str) -> std::path::PathBuf {
    let dir = std::env::temp_dir().join(format!("crane-cli-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

#[test]
fn simulate_starts_from_the_initial_state_and_replans_from_it() {
    let dir = temp_dir("initial");
    let run = |name: &str, extra: &[&str]| {
        let csv = dir.join(name);
        let mut args = vec!["simulate", "--model", "linear", "--csv", csv.to_str().unwrap()];
        args.extend_from_slice(extra);
        let (ok, _, err) = crane(&args);
        assert!(ok, "{extra:?}: {err}");
        csv_rows(&csv)
    };
    let col = |header: &[String], name: &str| header.iter().position(|h| h == name).unwrap();
    let (header, rows) = run("theta.csv", &["--option", "theta_0=0.05", "--option", "theta_dot_0=0.02"]);
    let (theta, theta_dot, vib) = (col(&header, "theta"), col(&header, "theta_dot"), col(&header, "vib_amp"));
    assert_eq!(rows[0][theta], 0.05, "the first row is the initial state given");
    assert_eq!(rows[0][theta_dot], 0.02);
    let (header, rows) = run("q1.csv", &["--option", "q1_0=0.004"]);
    assert_eq!(rows[0][col(&header, "q[1]")], 0.004);
    assert_eq!(rows[0][col(&header, "theta")], 0.0);
    // designed from rest, the MSIC leaves the free oscillation of the initial swing; re-planned
    // from it, its acceleration stage cancels it too, exactly on the linear model (MODEL.md §4)
    let (_, kept) = run("kept.csv", &["--option", "theta_0=0.05"]);
    let (_, replanned) = run("replanned.csv", &["--option", "theta_0=0.05", "--option", "replan=true"]);
    let (kept, replanned) = (kept.last().unwrap()[vib], replanned.last().unwrap()[vib]);
    assert!(kept > 0.01, "the swing of 0.05 rad stays: residual {kept}");
    assert!(replanned < 1e-6 * 0.05, "re-planned: residual {replanned}");
    // the live runs start at rest: an initial state there is refused, naming it
    let (ok, _, err) =
        crane(&["simulate", "--command", "target", "--x-target", "0:0.6", "--option", "theta_0=0.05"]);
    assert!(!ok && err.contains("theta_0") && err.contains("runs from rest"), "{err}");
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn design_reads_its_residual_from_the_initial_state() {
    let json = |extra: &[&str]| {
        let mut args = vec!["design", "--json", "--model", "linear"];
        args.extend_from_slice(extra);
        let (ok, out, err) = crane(&args);
        assert!(ok, "{extra:?}: {err}");
        serde_json::from_str::<serde_json::Value>(&out).unwrap()["residual_percent_of_torb"].as_f64().unwrap()
    };
    // from θ_0 the MSIC designed from rest keeps the swing; re-planned, it cancels it on the
    // linear model (TORB, the reference, keeps it as well, so the ratio is well above 0)
    let kept = json(&["--option", "theta_0=0.05"]);
    let replanned = json(&["--option", "theta_0=0.05", "--option", "replan=true"]);
    assert!(kept > 1.0, "{kept} % of TORB's");
    assert!(replanned < 1e-4, "{replanned} % of TORB's");
}

#[test]
fn a_failing_csv_still_writes_the_plot_and_fails_naming_the_csv() {
    let dir = temp_dir("outputs");
    let csv = dir.join("no/such/dir/r.csv");
    let png = dir.join("r.png");
    let (ok, _, err) = crane(&[
        "simulate",
        "--command",
        "torb",
        "--csv",
        csv.to_str().unwrap(),
        "--plot",
        png.to_str().unwrap(),
    ]);
    assert!(!ok, "a requested output that could not be written fails the run");
    assert!(err.contains(&*csv.to_string_lossy()), "the error names the CSV: {err}");
    assert!(std::fs::metadata(&png).unwrap().len() > 10_000, "the plot is written all the same");
    // nothing else is left beside it: no temporary file of either write
    let names: Vec<String> =
        std::fs::read_dir(&dir).unwrap().map(|e| e.unwrap().file_name().to_string_lossy().into()).collect();
    assert_eq!(names, vec!["r.png".to_string()], "{names:?}");
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn an_interrupted_csv_leaves_the_file_under_its_name_as_it_was() {
    let dir = temp_dir("interrupted");
    let csv = dir.join("r.csv");
    std::fs::write(&csv, "old\n").unwrap();
    // a file size limit of 128 blocks (64 KiB) kills the run by SIGXFSZ in the middle of its
    // CSV of 4 300 rows of 12 numbers: an interruption, as a full disk or a kill would be
    let status = std::process::Command::new("sh")
        .arg("-c")
        .arg("ulimit -f 128; exec \"$0\" simulate --command torb --csv \"$1\"")
        .arg(env!("CARGO_BIN_EXE_crane"))
        .arg(&csv)
        .stdout(std::process::Stdio::null())
        .stderr(std::process::Stdio::null())
        .status()
        .unwrap();
    assert!(!status.success(), "the run was interrupted");
    assert_eq!(std::fs::read_to_string(&csv).unwrap(), "old\n", "no truncated CSV under its name");
    // and once a run completes, the whole file is there
    let (ok, _, err) = crane(&["simulate", "--command", "torb", "--csv", csv.to_str().unwrap()]);
    assert!(ok, "{err}");
    let (_, rows) = csv_rows(&csv);
    assert!((rows.last().unwrap()[1] - 0.6).abs() < 1e-12, "the CSV is whole: the jib ends at d");
    std::fs::remove_dir_all(&dir).unwrap();
}

/// Runs `crane args` with its standard output a pipe that is closed after `lines` lines have
/// been read: (exit code, None when a signal ended it; standard error).
fn with_stdout_closed_after(args: &[&str], lines: usize) -> (Option<i32>, String) {
    use std::io::{BufRead, Read};
    let mut child = std::process::Command::new(env!("CARGO_BIN_EXE_crane"))
        .args(args)
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .expect("crane runs");
    let mut out = std::io::BufReader::new(child.stdout.take().unwrap());
    for _ in 0..lines {
        let mut line = String::new();
        out.read_line(&mut line).unwrap();
    }
    drop(out);
    let mut err = String::new();
    child.stderr.take().unwrap().read_to_string(&mut err).unwrap();
    let status =
        common::logged::bounded(120, "crane with a closed standard output", move || child.wait().unwrap());
    (status.code(), err)
}

#[test]
fn a_closed_standard_output_ends_the_program_quietly() {
    let dir = temp_dir("pipe");
    let script = dir.join("loud.rhai");
    std::fs::write(
        &script,
        "let r = simulate(crane(), torb()); for i in 0..200000 { print(`line ${i}`); } r.T",
    )
    .unwrap();
    let out = dir.join("out");
    let cases: [(&[&str], usize); 4] = [
        (&["design"], 0),
        (&["simulate", "--command", "torb"], 0),
        (&["design", "--json"], 1),
        (&["run", script.to_str().unwrap(), "--out", out.to_str().unwrap()], 1),
    ];
    for (args, lines) in cases {
        let (code, err) = with_stdout_closed_after(args, lines);
        assert!(!err.contains("Broken pipe") && !err.contains("panicked"), "{args:?}: {err}");
        // exit 0, or ended by SIGPIPE as other tools are (no exit code then)
        assert!(matches!(code, None | Some(0)), "{args:?}: exit {code:?}, {err}");
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn a_loop_over_simulate_or_design_ends_with_the_native_work_budget() {
    // rhai counts a call as one operation: the budget of native work ends these loops
    let dir = temp_dir("budget");
    // the default budget, and one set with --budget (each option accepted changes the result)
    let loops = [
        ("simulate", "let c = crane(); while true { simulate(c, msic(), #{}) }", "45"),
        ("design", "let c = crane(); loop { design(c, msic()); }", "2"),
    ];
    let children: Vec<_> = loops
        .iter()
        .map(|(name, src, budget)| {
            let script = dir.join(format!("{name}.rhai"));
            std::fs::write(&script, src).unwrap();
            let out_dir = dir.join("out");
            let mut args = vec!["run", script.to_str().unwrap(), "--out", out_dir.to_str().unwrap()];
            if *budget != "45" {
                args.extend(["--budget", budget]);
            }
            std::process::Command::new(env!("CARGO_BIN_EXE_crane"))
                .args(&args)
                .stdout(std::process::Stdio::null())
                .stderr(std::process::Stdio::piped())
                .spawn()
                .expect("crane runs")
        })
        .collect();
    // 45 s and 2 s of processor time; the bound only catches a loop that never ends
    let outputs = common::logged::bounded(600, "a loop over simulate and one over design", move || {
        children.into_iter().map(|c| c.wait_with_output().unwrap()).collect::<Vec<_>>()
    });
    for ((name, _, budget), out) in loops.iter().zip(outputs) {
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(!out.status.success(), "{name}: {err}");
        assert!(
            err.contains(&format!("{name}: this script has used up its budget of {budget} s of native work")),
            "{err}"
        );
    }
    let (ok, _, err) = crane(&["run", "x.rhai", "--budget", "0"]);
    assert!(!ok && err.contains("--budget 0 s: a script's budget is from 1 s to 86400 s"), "{err}");
    // a study script runs as ever
    let script = concat!(env!("CARGO_MANIFEST_DIR"), "/scripts/table2.rhai");
    let (ok, out, err) = crane(&["run", script, "--out", dir.join("out").to_str().unwrap()]);
    assert!(ok && out.contains("Table 2"), "{err}");
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn figures_are_png_svg_or_pdf_by_their_extension_and_show_torb_and_the_target() {
    let dir = temp_dir("figures");
    let path = |name: &str| dir.join(name).to_string_lossy().into_owned();
    let (ok, _, err) = crane(&["simulate", "--plot", &path("r.svg")]);
    assert!(ok, "{err}");
    let svg = std::fs::read_to_string(dir.join("r.svg")).unwrap();
    let texts: Vec<&str> = svg.lines().filter(|l| !l.starts_with('<')).collect();
    for text in ["jib position x", "msic", "TORB (reference)", "target x = 0.6 m", "x [m]"] {
        assert!(texts.contains(&text), "the response figure shows {text:?}: {texts:?}");
    }
    let (ok, _, err) = crane(&["simulate", "--command", "zvd", "--plot", &path("r.pdf")]);
    assert!(ok, "{err}");
    let pdf = std::fs::read(dir.join("r.pdf")).unwrap();
    assert!(pdf.starts_with(b"%PDF-") && pdf.len() > 10_000, "a PDF page");
    // ZVD has three impulses per mode; Table 1's plant (n = 1) has two coupled modes
    let (ok, _, err) = crane(&["design", "--command", "zvd", "--plot", &path("d.svg")]);
    assert!(ok, "{err}");
    let svg = std::fs::read_to_string(dir.join("d.svg")).unwrap();
    for text in [
        "jib acceleration u",
        "jib velocity v",
        "impulses of the shaper",
        "zvd: 9 impulses",
        "target d = 0.6 m",
    ] {
        assert!(svg.lines().any(|l| l == text), "the design figure shows {text:?}");
    }
    for (command, name) in [("simulate", "r.jpg"), ("design", "d.gif"), ("simulate", "noext")] {
        let (ok, out, err) = crane(&[command, "--plot", &path(name)]);
        assert!(!ok && out.is_empty(), "{command} --plot {name} is refused before any work: {out}");
        assert!(err.contains(".png, .svg or .pdf") && err.contains(name), "{err}");
        assert!(!dir.join(name).exists());
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn design_gives_each_mode_in_hz_beside_rad_per_s() {
    use std::f64::consts::TAU;
    let (ok, out, err) = crane(&["design", "--n-modes", "3", "--json"]);
    assert!(ok, "{err}");
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    let floats = |k: &str| -> Vec<f64> {
        v[k].as_array()
            .unwrap_or_else(|| panic!("{k} in {out}"))
            .iter()
            .map(|x| x.as_f64().unwrap())
            .collect()
    };
    let (omega, hz) = (floats("omega_n"), floats("f_n_hz"));
    assert_eq!(omega.len(), 4, "the swing mode and 3 slosh modes: {out}");
    assert_eq!(hz.len(), omega.len(), "{out}");
    for (w, f) in omega.iter().zip(&hz) {
        assert!((f - w / TAU).abs() <= 1e-9 * (w / TAU), "f = omega/(2 pi): {f} Hz vs {w} rad/s");
    }
    // the table: each omega_n[k] row [rad/s] followed by f_n[k] [Hz], both to 4 decimals
    let (ok, out, err) = crane(&["design", "--n-modes", "3"]);
    assert!(ok, "{err}");
    let row = |name: &str| -> (f64, String) {
        let line = out.lines().find(|l| l.split_whitespace().next() == Some(name));
        let cells: Vec<&str> = line.unwrap_or_else(|| panic!("{name} in {out}")).split_whitespace().collect();
        (cells[1].parse().unwrap(), cells[2].to_string())
    };
    for k in 1..=4 {
        let (w, w_unit) = row(&format!("omega_n[{k}]"));
        let (f, f_unit) = row(&format!("f_n[{k}]"));
        assert_eq!((w_unit.as_str(), f_unit.as_str()), ("rad/s", "Hz"));
        // both rounded to 5e-5: f and omega/(2 pi) of the printed omega differ by at most that
        // and 5e-5/(2 pi)
        assert!((f - w / TAU).abs() <= 5e-5 * (1.0 + 1.0 / TAU) + 1e-12, "mode {k}: {f} Hz, {w} rad/s");
        assert!((f - hz[k - 1]).abs() <= 5e-5 + 1e-12, "the table's f_n[{k}] is the JSON's");
    }
}

/// The units that need no name of their own (SI, or none), as the FMU declares them.
const SI_UNITS: [&str; 15] = [
    "1", "m", "s", "kg", "kg.m2", "kg/m3", "m/s", "m/s2", "rad", "rad/s", "rad/s2", "m2", "m2.s", "N", "N/m",
];

/// A column name that says its unit: `_mm`, `_percent`, `_deg`, `_over_h` or ` [unit]`.
fn names_its_unit(column: &str) -> bool {
    ["_mm", "_percent", "_deg", "_over_h"].iter().any(|s| column.ends_with(s))
        || (column.ends_with(']') && column.contains(" ["))
}

#[test]
fn every_response_csv_column_is_in_si_units_or_named_with_its_unit() {
    use crane::fmi::variables::{by_reference, reference_of};
    let dir = temp_dir("units");
    let csv = dir.join("r.csv");
    let (ok, _, err) = crane(&["simulate", "--n-modes", "2", "--csv", csv.to_str().unwrap()]);
    assert!(ok, "{err}");
    let (header, _) = csv_rows(&csv);
    for column in &header {
        // the column is the FMU's output of that name (time: FMPy's, in s), or of that name
        // less the unit it is named with
        let unit =
            |name: &str| reference_of(name).and_then(by_reference).and_then(|v| v.unit()).map(|u| u.name());
        let (name, unit) = match (column.as_str(), unit(column)) {
            ("time", _) => ("time", "s"),
            (c, Some(u)) => (c, u),
            (c, None) => {
                let (base, suffix) = c.rsplit_once('_').unwrap_or_else(|| panic!("{c:?} is no FMU output"));
                let u = unit(base).unwrap_or_else(|| panic!("{c:?} is no FMU output nor one with its unit"));
                assert_eq!(suffix, u.replace('%', "percent"), "{c:?} names the unit of {base}, {u}");
                (base, u)
            }
        };
        assert!(
            SI_UNITS.contains(&unit) || (column != name && names_its_unit(column)),
            "column {column:?} is in {unit}: in SI units, or named with its unit"
        );
    }
    assert!(header.iter().any(|c| c == "psi_mm") && !header.iter().any(|c| c == "psi"), "{header:?}");
    std::fs::remove_dir_all(&dir).unwrap();
}

/// The study scripts' CSV columns that need no unit in their names, each with its unit (README,
/// "A response's CSV"): SI, a count, a ratio or a label.
const STUDY_SI_COLUMNS: [(&str, &str); 31] = [
    ("", "label"),
    ("label", "label"),
    ("command", "label"),
    ("vary", "label"),
    ("band_open", "true/false"),
    ("replanned", "1 (eq. 15)"),
    ("T", "s"),
    ("t_a", "s"),
    ("torb_T", "s"),
    ("dtau", "s"),
    ("d", "m"),
    ("residual", "1 (eq. 15)"),
    ("linear_residual", "1 (eq. 15)"),
    ("torb_residual", "1 (eq. 15)"),
    ("initial", "1 (eq. 15)"),
    ("peak_accel", "m/s2"),
    ("peak", "N/m"),
    ("residual_peak", "N/m"),
    ("hw", "1 (h/W)"),
    ("h/W", "1"),
    ("n", "1 (count)"),
    ("n_design", "1 (count)"),
    ("steps", "1 (count)"),
    ("band_lo", "1 (ratio)"),
    ("band_hi", "1 (ratio)"),
    ("band_width", "1 (ratio)"),
    ("A_1", "m/s2"),
    ("A_2", "m/s2"),
    ("A_3", "m/s2"),
    ("A_4", "m/s2"),
    ("A_5", "m/s2"),
];

/// The header of every `write_csv(headers, rows, file)` in `source`: an array literal, or a
/// variable bound to one (`let headers = [...]`).
fn csv_headers(source: &str) -> Vec<Vec<String>> {
    // the strings of the array literal `text` starts with (a `]` in a string is text)
    let array = |text: &str| -> Vec<String> {
        let (mut items, mut item, mut quoted) = (Vec::new(), None::<String>, false);
        for c in text[1..].chars() {
            match (quoted, c) {
                (false, ']') => return items,
                (false, '"') => (quoted, item) = (true, Some(String::new())),
                (true, '"') => {
                    quoted = false;
                    items.extend(item.take());
                }
                (true, c) => item.get_or_insert_with(String::new).push(c),
                (false, _) => {}
            }
        }
        panic!("an array of strings that does not close: {text}")
    };
    source
        .match_indices("write_csv(")
        .map(|(at, call)| {
            let args = source[at + call.len()..].trim_start();
            if args.starts_with('[') {
                return array(args);
            }
            let name: String = args.chars().take_while(|c| c.is_alphanumeric() || *c == '_').collect();
            let binding = format!("let {name} = [");
            let at = source.find(&binding).unwrap_or_else(|| panic!("write_csv({name}, ..): no `{binding}`"));
            array(&source[at + binding.len() - 1..])
        })
        .collect()
}

#[test]
fn every_study_csv_column_is_in_si_units_or_named_with_its_unit() {
    let dir = std::path::Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/scripts"));
    let mut checked = 0;
    for entry in std::fs::read_dir(dir).unwrap() {
        let path = entry.unwrap().path();
        if path.extension().is_none_or(|e| e != "rhai") {
            continue;
        }
        let source = std::fs::read_to_string(&path).unwrap();
        for header in csv_headers(&source) {
            for column in header {
                assert!(
                    STUDY_SI_COLUMNS.iter().any(|(c, _)| *c == column) || names_its_unit(&column),
                    "{}: column {column:?} is neither a column in SI units nor named with its unit",
                    path.display()
                );
                checked += 1;
            }
        }
    }
    assert!(checked > 50, "the scripts' CSV files have their columns checked: {checked}");
}

#[test]
fn an_output_step_is_not_called_a_tolerance() {
    let (ok, _, err) = crane(&["simulate", "--dt-out", "0"]);
    assert!(!ok && err.contains("output step dt_out = 0 s is not allowed"), "{err}");
    assert!(!err.contains("tolerance"), "{err}");
}

#[test]
fn progress_lines_draw_nothing_on_a_standard_error_that_is_a_pipe() {
    // crane() reads standard error through a pipe: the spinner of a design longer than its
    // delay (the robust stage: about a second), a script's budget line and a sweep's bar
    // stay hidden, and only the program's messages reach it
    let dir = temp_dir("quiet");
    let script = dir.join("sweep.rhai");
    std::fs::write(
        &script,
        "let c = crane(); design(c, robust()); \
         let rs = simulate_all([[c, torb()], [c, msic()], [c, zvd()]], #{ t_end: 4 }); \
         print_table([#{ n: rs.len() }]);",
    )
    .unwrap();
    let runs: [&[&str]; 3] = [
        &["design", "--command", "robust"],
        &["simulate", "--command", "robust"],
        &["run", script.to_str().unwrap(), "--out", dir.to_str().unwrap()],
    ];
    for args in runs {
        let (ok, out, err) = crane(args);
        assert!(ok, "{args:?}: {err}");
        assert!(!out.is_empty(), "{args:?}");
        assert!(
            !err.contains('\r') && !err.contains('\u{1b}'),
            "{args:?}: progress drawn on a pipe: {err:?}"
        );
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn tune_ranks_every_command_by_t_and_recommends_the_fastest_within_the_tolerance() {
    let dir = temp_dir("tune");
    let csv = dir.join("tune.csv");
    let (ok, out, err) = crane(&["tune", "--h-range", "0.02:0.03", "--csv", csv.to_str().unwrap()]);
    assert!(ok, "{err}");
    assert!(out.contains("recommended: "), "{out}");
    let text = std::fs::read_to_string(&csv).unwrap();
    let mut lines = text.lines();
    assert_eq!(lines.next(), Some("command,settings,T,worst_pct,max_delta_mm,recommended"));
    let rows: Vec<Vec<&str>> = lines.map(|l| l.split(',').collect()).collect();
    assert_eq!(rows.len(), 12, "every designed command on Table 1's crane: {rows:?}");
    let t: Vec<f64> = rows.iter().map(|r| r[2].parse().unwrap()).collect();
    assert!(t.windows(2).all(|w| w[0] <= w[1]), "sorted by T: {t:?}");
    // TORB over TORB on every plant: exactly 100 %; and TORB is the fastest (time-optimal)
    assert_eq!(rows[0][0], "torb");
    assert!((rows[0][3].parse::<f64>().unwrap() - 100.0).abs() < 1e-9);
    let picked: Vec<&Vec<&str>> = rows.iter().filter(|r| r[5] == "true").collect();
    assert_eq!(picked.len(), 1, "one recommendation");
    let worst: f64 = picked[0][3].parse().unwrap();
    assert!(worst <= 5.0, "within the tolerance: {worst}");
    for r in &rows {
        let w: f64 = r[3].parse().unwrap();
        let faster = r[2].parse::<f64>().unwrap() < picked[0][2].parse::<f64>().unwrap();
        assert!(!faster || w > 5.0, "{} is faster and within 5 %: {r:?}", r[0]);
        assert!(r[1].starts_with("command="), "{r:?}");
    }
    for (args, named) in [
        (vec!["tune"], "--h-range"),
        (vec!["tune", "--h-range", "0.3"], "LO:HI"),
        (vec!["tune", "--h-range", "0.03:0.02"], "h_range"),
        (vec!["tune", "--a-range", "0.2:0.4", "--tol", "0"], "tol"),
    ] {
        let (ok, _, err) = crane(&args);
        assert!(!ok && err.contains(named), "{args:?}: {err}");
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

/// `crane design --command auto` and rhai's `design(crane, auto(..))`: the command they name is
/// the one they designed (its own design has the same T), within robust_tol over the sampled
/// plants, and every other command of the catalogue is listed as a candidate.
#[test]
fn auto_names_the_command_it_designed_in_the_cli_and_in_rhai() {
    let (ok, out, err) = crane(&["design", "--command", "auto", "--robust-h", "0.2", "--json"]);
    assert!(ok, "{err}");
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    let used = v["command_used"].as_str().unwrap_or_else(|| panic!("command_used in {out}")).to_string();
    assert!(
        crane::command::CommandKind::from_name(&used).is_some_and(|k| k != crane::command::CommandKind::Auto),
        "{used}"
    );
    assert!(v["robust_worst_percent"].as_f64().unwrap() <= 5.0, "{out}");
    let tried: Vec<&str> =
        v["tried"].as_array().unwrap().iter().map(|t| t["command"].as_str().unwrap()).collect();
    let others: Vec<&str> =
        crane::command::COMMANDS.iter().map(|e| e.name).filter(|n| *n != "auto").collect();
    assert_eq!(tried, others);
    let (ok, alone, err) = crane(&["design", "--command", &used, "--robust-h", "0.2", "--json"]);
    assert!(ok, "{err}");
    let alone: serde_json::Value = serde_json::from_str(&alone).unwrap();
    assert_eq!(alone["T"], v["T"], "{used}");
    assert_eq!(alone["command_used"].as_str(), Some(used.as_str()));

    let dir = temp_dir("auto_rhai");
    let script = dir.join("auto.rhai");
    std::fs::write(
        &script,
        "let d = design(crane(), auto(#{ robust_h: 0.2 }));\n\
         print(`${d.command_used} ${d.T} ${d.worst_percent} ${d.tried.len()}`);\n",
    )
    .unwrap();
    let (ok, out, err) = crane(&["run", script.to_str().unwrap()]);
    assert!(ok, "{err}");
    let cells: Vec<&str> = out.split_whitespace().collect();
    assert_eq!(cells[0], used, "{out}");
    assert_eq!(cells[1].parse::<f64>().unwrap(), v["T"].as_f64().unwrap(), "{out}");
    assert_eq!(cells[3], "12", "{out}");
}
