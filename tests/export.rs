//! `crane design --export`: the breakpoints of the JSON beside the drive table, read back and
//! replayed through the plant, are the designed command (MODEL.md §4): the same residual at T
//! as the design's, to 1e-9 relative, and rest at x = d; the drive table itself (the unit's
//! input file, the mean over each 1 ms cycle) ends at rest at d and leaves the design's
//! residual within 1 %.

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

/// The drive table read as the unit's input: the header, then rows `time,u_acc_ext`; each
/// value held from its row to the next row of another value (a run's two rows hold one value).
struct Csv {
    header: Vec<String>,
    rows: Vec<Vec<f64>>,
}

fn read_csv(text: &str) -> Csv {
    let mut lines = text.lines();
    let header = lines.next().expect("a header").split(',').map(String::from).collect();
    let rows = lines.map(|l| l.split(',').map(|x| x.parse::<f64>().expect("a number")).collect()).collect();
    Csv { header, rows }
}

impl Csv {
    /// The command the rows drive: each run's value from its first row to the next run's.
    fn command(&self, accel_end: f64) -> Command {
        let starts: Vec<&Vec<f64>> = self.rows.iter().step_by(2).collect();
        let pieces = starts.windows(2).map(|w| (w[1][0] - w[0][0], Shape::Const(w[0][1])));
        Command::from_pieces(pieces, accel_end)
    }
}

/// The JSON written beside the CSV.
fn beside(path: &std::path::Path) -> CommandTable {
    serde_json::from_str(&std::fs::read_to_string(path.with_extension("json")).unwrap()).unwrap()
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
        assert_eq!(csv.header, ["time", "u_acc_ext"], "{name}: the FMU's input");
        let table = beside(&path);
        let spec = DesignSpec { command: CommandKind::from_name(name).unwrap(), ..DesignSpec::default() };
        let want = design_residual(&p, &spec);
        // the breakpoints are the designed command, exactly
        let command = table.command();
        let (residual, v, x) = replay(&p, &command);
        assert!((residual - want).abs() <= 1e-9 * want, "{name}: replayed {residual}, designed {want}");
        assert!(
            v.abs() < 1e-12 && (x - p.distance).abs() < 1e-12,
            "{name}: rest at x = d, got v = {v}, x = {x}"
        );
        assert_eq!(command.duration(), table.facts.duration, "{name}: T");
        // the velocity column is the reference the held accelerations integrate to
        for w in table.breakpoints.windows(2) {
            assert!((w[1].v - w[0].v - w[0].u_acc * (w[1].time - w[0].time)).abs() < 1e-12, "{name}: v");
        }
        // v_f is the largest velocity of the move, one the table reaches
        let v_top = table.breakpoints.iter().map(|b| b.v.abs()).fold(0.0, f64::max);
        assert_eq!(table.facts.v_f, v_top, "{name}: v_f is the table's largest v");
        // the drive table: rest at d, the design's residual within 1 %
        let drive = csv.command(table.facts.t_a);
        let (residual, v, x) = replay(&p, &drive);
        assert!((residual - want).abs() <= 0.01 * want, "{name}: drive table {residual}, designed {want}");
        assert!(v.abs() < 1e-9 && (x - p.distance).abs() < 1e-9, "{name}: drive table at v = {v}, x = {x}");
        let shaper = matches!(name, "zv" | "zvd" | "zvdd" | "ei" | "ei2" | "mzv" | "zvmm");
        assert_eq!(!table.impulses.is_empty(), shaper, "{name}: impulses exactly for the shapers");
        assert_eq!(table.facts.robust_worst_percent.is_some(), name == "robust", "{name}");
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
        assert_eq!(table, beside(&csv_path), "{name}: the same numbers beside the CSV");
        let spec = DesignSpec { command: CommandKind::from_name(name).unwrap(), ..DesignSpec::default() };
        let plan = plan_detailed(&p, &spec, &[0.0; 4]).unwrap();
        assert_eq!(table.facts.dtau, plan.plan.dtau, "{name}: dtau unrounded");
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
    let table = beside(&path);
    assert_eq!(table.facts.dtau, 0.24);
    let paper = [0.6544, -0.4807, 0.8958, -0.4412, 0.6218];
    for (k, want) in paper.iter().enumerate() {
        let b = table.breakpoints[k];
        assert!((b.u_acc - want).abs() < 1e-4, "A_{}: {}", k + 1, b.u_acc);
        assert!((b.time - 0.24 * k as f64).abs() < 1e-12, "breakpoint {k} at k Δτ");
    }
    assert!((table.facts.v_f - 0.3).abs() < 1e-12, "v_f = Δτ Σ A_k = v_max");
    // the drive table on the 1 ms grid: Δτ = 240 cycles, so each step is held whole
    let csv = read_csv(&std::fs::read_to_string(&path).unwrap());
    for (k, want) in paper.iter().enumerate() {
        let row = &csv.rows[2 * k];
        assert!(
            (row[0] - 0.24 * k as f64).abs() < 1e-12 && (row[1] - want).abs() < 1e-4,
            "cycle run {k}: {row:?}"
        );
    }
}

#[test]
fn the_sine_command_is_exported_sampled_and_says_so() {
    let p = Params::default();
    let plan =
        plan_detailed(&p, &DesignSpec { command: CommandKind::Sine, ..DesignSpec::default() }, &[0.0; 4])
            .unwrap();
    let table = CommandTable::from_plan(CommandKind::Sine, &plan, &[], None).unwrap();
    assert!(table.sampled && table.note.starts_with("sampled"));
    assert!(table.to_json().contains("\"sampled\": true"));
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

#[test]
fn a_cycle_outside_1_to_20_ms_is_refused_naming_the_range() {
    let path = scratch("cycle.csv");
    for dt in ["0.0005", "0.05", "0", "-0.01", "NaN"] {
        let (ok, _, err) = crane(&["design", "--export", path.to_str().unwrap(), "--cycle", dt]);
        assert!(!ok, "{dt}");
        assert!(err.contains("--cycle") && err.contains("0.001 s") && err.contains("0.02 s"), "{dt}: {err}");
        assert!(!path.exists() && !path.with_extension("json").exists(), "{dt}: nothing written");
    }
    // a cycle with nothing to resample is refused, not ignored
    let (ok, _, err) = crane(&["design", "--cycle", "0.01"]);
    assert!(!ok && err.contains("--export"), "{err}");
}

#[test]
fn a_resampled_table_ends_at_rest_at_d_and_says_what_it_costs() {
    let p = Params::default();
    let path = scratch("zvd-10ms.csv");
    let (ok, _, err) =
        crane(&["design", "--command", "zvd", "--export", path.to_str().unwrap(), "--cycle", "0.01"]);
    assert!(ok, "{err}");
    let table = beside(&path);
    let drive = table.drive.as_ref().expect("the drive table's facts");
    assert_eq!(drive.cycle, 0.01);
    let csv = read_csv(&std::fs::read_to_string(&path).unwrap());
    for r in csv.rows.iter().step_by(2) {
        let k = r[0] / 0.01;
        assert!((k - k.round()).abs() < 1e-9, "each run starts on the 10 ms grid: {}", r[0]);
    }
    let (residual, v, x) = replay(&p, &csv.command(table.facts.t_a));
    assert!(v.abs() < 1e-9 && (x - p.distance).abs() < 1e-3, "rest at d: v = {v}, x = {x}");
    let spec = DesignSpec { command: CommandKind::from_name("zvd").unwrap(), ..DesignSpec::default() };
    let designed = design_residual(&p, &spec);
    let (got, want) = (drive.residual_percent.unwrap(), table.facts.residual_percent.unwrap());
    // the reported percentages are in the ratio of the two residuals on the plant
    assert!((got / want - residual / designed).abs() < 1e-6 * (residual / designed), "{got} / {want}");
    assert!((drive.residual_cost_percent.unwrap() - (got - want)).abs() < 1e-12);
    assert!(err.contains("resampling costs"), "{err}");
}
