//! `crane design --export`: the table a drive takes, read back from the file and replayed
//! through the plant, is the designed command (MODEL.md §4): the same residual at T as the
//! design's, to 1e-9 relative, and rest at x = d.

mod common;

use common::crane;

use crane::command::{Command, CommandKind, CommandTable, DesignSpec, Leg, Shape, plan_detailed};
use crane::model::{ModelKind, Params};
use crane::sim::{Rig, Sampling, Tolerances, residual_amplitude};
use std::path::PathBuf;

fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("crane-export-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir.join(name)
}

/// A CSV table read as a drive would: `#` lines are facts `key = value unit`, then the
/// header and the rows.
struct Csv {
    facts: Vec<(String, String)>,
    header: Vec<String>,
    rows: Vec<Vec<f64>>,
}

fn read_csv(text: &str) -> Csv {
    let mut facts = Vec::new();
    let mut lines = text.lines().peekable();
    while let Some(l) = lines.next_if(|l| l.starts_with('#')) {
        if let Some((k, v)) = l.trim_start_matches('#').split_once(" = ") {
            facts.push((k.trim().to_string(), v.trim().to_string()));
        }
    }
    let header = lines.next().expect("a header").split(',').map(String::from).collect();
    let rows = lines.map(|l| l.split(',').map(|x| x.parse::<f64>().expect("a number")).collect()).collect();
    Csv { facts, header, rows }
}

impl Csv {
    fn fact(&self, key: &str) -> f64 {
        let v = &self.facts.iter().find(|(k, _)| k == key).unwrap_or_else(|| panic!("no {key}")).1;
        v.split_whitespace().next().unwrap().parse().unwrap()
    }

    /// The command the rows describe: each `u_acc` held from its `time` to the next row's.
    fn command(&self) -> Command {
        let pieces = self.rows.windows(2).map(|w| (w[1][0] - w[0][0], Shape::Const(w[0][1])));
        Command::from_pieces(pieces, self.fact("t_a"))
    }
}

/// The design's residual at T (eq. 15 on the nonlinear plant), as `crane design` reports it.
fn design_residual(p: &Params, spec: &DesignSpec) -> f64 {
    let rig = Rig::new(p, ModelKind::Nonlinear, Tolerances::default()).unwrap();
    let legs = [Leg::MoveTo { to: p.distance, spec: spec.clone() }];
    let s = rig.sampled(&legs, 0.0, &[], Sampling { t_end: None, dt_out: 1e-2 }).unwrap();
    s.legs[0].residual.unwrap().0
}

/// The replayed command on the plant: the residual at its T and the jib at T.
fn replay(p: &Params, command: &Command) -> (f64, f64, f64) {
    let rig = Rig::new(p, ModelKind::Nonlinear, Tolerances::default()).unwrap();
    let omega = rig.natural_frequencies().unwrap();
    let mut sim = rig.command(command, &[]).unwrap();
    let t_end = command.duration();
    sim.advance_to(t_end).unwrap();
    let (v, x) = command.kinematics(t_end);
    (residual_amplitude(sim.state(), &omega, p.level), v, x)
}

const PIECEWISE: [&str; 11] =
    ["msic", "torb", "zv", "zvd", "zvdd", "ei", "ei2", "mzv", "zvmm", "tozv", "robust"];

#[test]
fn the_exported_csv_replayed_through_the_plant_gives_the_design_s_residual() {
    let p = Params::default();
    for name in PIECEWISE {
        let path = scratch(&format!("{name}.csv"));
        let (ok, _, err) = crane(&["design", "--command", name, "--export", path.to_str().unwrap()]);
        assert!(ok, "{name}: {err}");
        let csv = read_csv(&std::fs::read_to_string(&path).unwrap());
        assert_eq!(csv.header, ["time", "u_acc", "v", "x"], "{name}: the FMU's column names");
        let command = csv.command();
        let (residual, v, x) = replay(&p, &command);
        let spec = DesignSpec { command: CommandKind::from_name(name).unwrap(), ..DesignSpec::default() };
        let want = design_residual(&p, &spec);
        assert!((residual - want).abs() <= 1e-9 * want, "{name}: replayed {residual}, designed {want}");
        assert!(
            v.abs() < 1e-12 && (x - p.distance).abs() < 1e-12,
            "{name}: rest at x = d, got v = {v}, x = {x}"
        );
        assert_eq!(command.duration(), csv.fact("T"), "{name}: T");
        // the velocity column is the reference the held accelerations integrate to
        for w in csv.rows.windows(2) {
            assert!((w[1][2] - w[0][2] - w[0][1] * (w[1][0] - w[0][0])).abs() < 1e-12, "{name}: v");
        }
        let impulses = csv.facts.iter().filter(|(k, _)| k.starts_with("impulse")).count();
        let shaper = matches!(name, "zv" | "zvd" | "zvdd" | "ei" | "ei2" | "mzv" | "zvmm");
        assert_eq!(impulses > 0, shaper, "{name}: impulses exactly for the shapers");
        if name == "robust" {
            assert!(csv.facts.iter().any(|(k, v)| k == "robust_worst" && v != "- % of TORB's"), "{name}");
        }
    }
}

#[test]
fn the_exported_json_is_the_same_table_and_replays_the_same() {
    let p = Params::default();
    for name in ["msic", "zvd", "robust"] {
        let (csv_path, json_path) = (scratch(&format!("{name}-j.csv")), scratch(&format!("{name}.json")));
        for path in [&csv_path, &json_path] {
            let (ok, _, err) = crane(&["design", "--command", name, "--export", path.to_str().unwrap()]);
            assert!(ok, "{name}: {err}");
        }
        let table: CommandTable =
            serde_json::from_str(&std::fs::read_to_string(&json_path).unwrap()).unwrap();
        let csv = read_csv(&std::fs::read_to_string(&csv_path).unwrap());
        let rows: Vec<Vec<f64>> = table.breakpoints.iter().map(|b| vec![b.time, b.u_acc, b.v, b.x]).collect();
        assert_eq!(rows, csv.rows, "{name}: the same numbers in both formats");
        assert_eq!(table.facts.dtau, csv.fact("dtau"), "{name}: dtau unrounded in both");
        assert_eq!(table.facts.omega_n.len(), p.n_modes + 1);
        let (residual, ..) = replay(&p, &table.command());
        let spec = DesignSpec { command: CommandKind::from_name(name).unwrap(), ..DesignSpec::default() };
        let want = design_residual(&p, &spec);
        assert!((residual - want).abs() <= 1e-9 * want, "{name}: replayed {residual}, designed {want}");
    }
}

#[test]
fn the_msic_table_holds_the_table2_row_unrounded() {
    // MODEL.md §7, Table 2 (h/W = 0.1, Δτ = 0.24 s): the exported steps are the design's
    let path = scratch("table2.csv");
    let (ok, _, err) = crane(&["design", "--export", path.to_str().unwrap()]);
    assert!(ok, "{err}");
    let csv = read_csv(&std::fs::read_to_string(&path).unwrap());
    assert_eq!(csv.fact("dtau"), 0.24);
    let paper = [0.6544, -0.4807, 0.8958, -0.4412, 0.6218];
    for (k, want) in paper.iter().enumerate() {
        assert!((csv.rows[k][1] - want).abs() < 1e-4, "A_{}: {}", k + 1, csv.rows[k][1]);
        assert!((csv.rows[k][0] - 0.24 * k as f64).abs() < 1e-12, "breakpoint {k} at k Δτ");
    }
    assert!((csv.fact("v_f") - 0.3).abs() < 1e-12, "v_f = Δτ Σ A_k = v_max");
}

#[test]
fn the_sine_command_is_exported_sampled_and_says_so() {
    let p = Params::default();
    let plan =
        plan_detailed(&p, &DesignSpec { command: CommandKind::Sine, ..DesignSpec::default() }, &[0.0; 4])
            .unwrap();
    let table = CommandTable::from_plan(CommandKind::Sine, &plan, &[], None).unwrap();
    assert!(table.sampled && table.note.starts_with("sampled"));
    assert!(table.to_csv().contains("# sampled = true"));
    // samples of the smooth command: its acceleration at each sample time
    for b in table.breakpoints.iter().step_by(97) {
        if b.time < plan.plan.command.duration() {
            assert_eq!(b.u_acc, plan.plan.command.accel(b.time));
        }
    }
    let last = table.breakpoints.last().unwrap();
    assert!((last.x - p.distance).abs() < 1e-9 && last.v.abs() < 1e-9);
}

#[test]
fn an_export_file_of_another_kind_is_refused_naming_the_kinds() {
    let path = scratch("move.txt");
    let (ok, _, err) = crane(&["design", "--export", path.to_str().unwrap()]);
    assert!(!ok);
    assert!(err.contains(".csv") && err.contains(".json") && err.contains("move.txt"), "{err}");
    assert!(!path.exists(), "nothing written");
}
