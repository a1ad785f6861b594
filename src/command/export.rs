//! A designed command as a table a drive or a PLC can take: the breakpoints of its
//! piecewise-constant acceleration, the velocity reference at the same instants, the
//! impulses of the shaper it was built with, and the design's facts (JSON); and the same
//! command on a drive's cycle grid, in the unit's own input format (CSV, [`DriveTable`]).
//!
//! Breakpoint `k` says: from `time[k]` on, the jib accelerates at `u_acc[k]` until
//! `time[k + 1]`; `v[k]` and `x[k]` are the jib's velocity and position at `time[k]`
//! (exact, from the command's closed-form kinematics). The last breakpoint is `T`, with
//! `u_acc = 0`: the jib stands at `x = d`. Column names and units are the FMU's (`time`
//! in s, `u_acc` in m/s², `v` in m/s, `x` in m).
//!
//! The sine command (eq. 12) is smooth, not piecewise constant: its table is the command
//! sampled every [`SINE_SAMPLE`] (`sampled = true`, said in the file as well), and holding
//! each sample until the next only approximates it. Every number is written as the
//! shortest text that reads back to the same `f64`, so a table read back rebuilds the
//! command's switch times and amplitudes bit for bit.
//!
//! The drive table holds, over each cycle `[k·dt, (k+1)·dt)`, the mean acceleration of the
//! command over it: the velocity at every cycle boundary is the command's, exactly (the mean
//! times `dt` is the velocity gained over the cycle). The means do not keep the position: a
//! switch inside a cycle moves its part of the impulse to the cycle's middle, a first moment
//! `M_k = ∫ (u − ū_k)(t − t_mid) dt` over the cycle, which misses the end position by
//! `Σ M_k` (µm at 10 ms) and shifts the phase of every mode's excitation by `ω M_k`: on 1 ms,
//! 1.4 % of the ZVD command's residual, which is itself 1.4e-5 of TORB's. So each cycle a
//! switch falls in gets a doublet: `+b` over it and `−b` over the next, `b = −M_k/dt²`, which
//! adds no velocity over the pair and the moment `M_k` back. After each pair the jib's
//! velocity and position are the command's again, the end at rest at `d` among them, and the
//! excitation is kept to second order in `ω dt`; inside a pair the velocity differs by
//! `b·dt ≤ Δu·dt/8`.
//! Its CSV is the unit's input file (`time,u_acc_ext`) as
//! FMPy reads one: linear interpolation between rows, the earlier row at a repeated time.
//! Each run of equal cycles is written as two rows, at its start and [`HOLD_GAP`] before the
//! next run's start, so every communication point inside the run reads the run's value and
//! the one at the next run's start reads that run's value (a repeated-time step would be read
//! at its earlier row, and one at t = 0 would lose the first cycle).

use super::catalog::CommandKind;
use super::impulses::Impulses;
use super::plan::{DetailedPlan, PlanDetail};
use super::profile::{Command, Shape};
use serde::{Deserialize, Serialize};
use std::fmt::Write;

/// Sampling step of the sine command's table \[s\] (the actuator grid of the paper's Sec. 4.3
/// is 10 ms; 1 ms keeps the held samples within 0.3 % of the smooth command's velocity).
pub const SINE_SAMPLE: f64 = 1e-3;

/// Most breakpoints a table may have: the sine command over a bounded stage at
/// [`SINE_SAMPLE`], or a convolved shaper's segments (at most ~16 000, see
/// [`super::impulses::MAX_IMPULSES`]), with room to spare.
pub const MAX_BREAKPOINTS: usize = 1_000_000;

/// The cycle of a drive table unless `--cycle` says otherwise \[s\]: FMPy's usual output
/// interval, the unit's communication step.
pub const DEFAULT_CYCLE: f64 = 1e-3;

/// The drive cycles a table may be resampled to \[s\]: a drive's or a PLC's (1 ms to 20 ms).
pub const CYCLE_RANGE: (f64, f64) = (1e-3, 20e-3);

/// How long before the next run's start a run's last row stands \[s\]: far below any output
/// interval an importer uses (1 ms), far above FMPy's `isclose` (1e-9 relative, 1e-6 s at
/// t = 1000 s), so the row is neither taken as a repeated time nor read at a communication
/// point of the next run.
pub const HOLD_GAP: f64 = 1e-6;

/// One breakpoint: from `time` on the acceleration is `u_acc` until the next breakpoint.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Breakpoint {
    /// Time \[s\].
    pub time: f64,
    /// Jib acceleration from `time` to the next breakpoint [m/s²].
    pub u_acc: f64,
    /// Jib velocity at `time` [m/s].
    pub v: f64,
    /// Jib position at `time` \[m\].
    pub x: f64,
}

/// One impulse of the shaper the command was convolved with.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Impulse {
    /// Time of the impulse \[s\] (the first at 0).
    pub time: f64,
    /// Its amplitude [-] (the amplitudes sum to 1).
    pub amplitude: f64,
}

/// What the design found, as exported.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct DesignFacts {
    /// Step length Δτ of the acceleration stage \[s\], unrounded (0 for the commands without
    /// equal steps: the shapers and TO ZV).
    pub dtau: f64,
    /// The acceleration stage's step amplitudes [m/s²] (empty without equal steps).
    pub amplitudes: Vec<f64>,
    /// Cruise velocity `v_f`: the largest jib velocity of the move [m/s] (a shaped command
    /// may still accelerate after its stage's end: the table's `v` reaches `v_f`).
    pub v_f: f64,
    /// Duration of the move `T` \[s\].
    #[serde(rename = "T")]
    pub duration: f64,
    /// End of the acceleration stage `t_a` \[s\].
    pub t_a: f64,
    /// Travel distance `d` \[m\]: the jib position at `T`.
    pub d: f64,
    /// Coupled natural frequencies of the plant `ω_{n,1..n+1}` [rad/s], swing mode first.
    pub omega_n: Vec<f64>,
    /// The same frequencies in Hz (`ω / 2π`).
    #[serde(default)]
    pub f_n_hz: Vec<f64>,
    /// Ψ, RMS of the wall wave height over `[0, t_a]` on the plant \[mm\], when simulated.
    pub psi_mm: Option<f64>,
    /// The robust command's (and `auto`'s choice's) worst residual over the sampled plants
    /// (linear model) [% of TORB's on each]; `None` for the other commands.
    pub robust_worst_percent: Option<f64>,
    /// The command designed: `auto`'s choice, else `command` itself.
    #[serde(default)]
    pub command_used: String,
    /// The designed command's residual at T on the plant [% of TORB's,
    /// [`crate::command::DesignSpec`]'s plant], when simulated.
    #[serde(default)]
    pub residual_percent: Option<f64>,
}

/// A designed command as a table ([module docs](self)).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct CommandTable {
    /// The command's name (`msic`, `torb`, `zvd`, …).
    pub command: String,
    /// True for the sine command: `breakpoints` are samples of a smooth command.
    pub sampled: bool,
    /// What the table is, in words (written into the file).
    pub note: String,
    pub facts: DesignFacts,
    pub breakpoints: Vec<Breakpoint>,
    /// The shaper's impulses (zv, zvd, zvdd, ei, ei2, mzv, zvmm), empty otherwise.
    pub impulses: Vec<Impulse>,
    /// The drive table's facts (its cycle, its doublets, the residual it leaves),
    /// when one was made ([`CommandTable::with_drive`]).
    #[serde(default)]
    pub drive: Option<DriveFacts>,
}

/// The facts of a [`DriveTable`], as exported beside it.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct DriveFacts {
    /// The cycle `dt` \[s\].
    pub cycle: f64,
    /// Number of cycles; the table ends at `cycles · dt` \[s\].
    pub cycles: usize,
    /// The end position the cycle means alone would reach, minus `d` \[m\] (what the doublets
    /// correct).
    pub position_error_of_means: f64,
    /// The cycles that got a doublet (a switch falls inside them).
    pub doublets: usize,
    /// The jib's end position under the table \[m\].
    pub x_end: f64,
    /// The jib's end velocity under the table [m/s].
    pub v_end: f64,
    /// The largest jib velocity of the table [m/s].
    pub v_max: f64,
    /// The table's command's residual at its end on the plant [% of TORB's], when simulated.
    pub residual_percent: Option<f64>,
    /// What the resampling costs: the table's residual minus the designed command's
    /// [percentage points of TORB's], when both were simulated.
    pub residual_cost_percent: Option<f64>,
}

/// A command on a drive's cycle grid: over cycle `k`, `[k·dt, (k+1)·dt)`, the acceleration
/// `accel[k]` ([module docs](self)).
#[derive(Clone, Debug, PartialEq)]
pub struct DriveTable {
    /// The cycle `dt` \[s\].
    pub cycle: f64,
    /// The acceleration held over each cycle [m/s²].
    pub accel: Vec<f64>,
    /// The cycles that got a doublet (`+b` over each, `−b` over the next).
    pub doublets: Vec<usize>,
    /// The end the means alone would reach, minus the command's end position \[m\].
    pub position_error_of_means: f64,
}

/// `dt` if it is a cycle a drive table may have ([`CYCLE_RANGE`]).
pub fn check_cycle(dt: f64) -> Result<f64, ExportError> {
    if dt.is_finite() && (CYCLE_RANGE.0..=CYCLE_RANGE.1).contains(&dt) {
        Ok(dt)
    } else {
        Err(ExportError::Cycle(dt))
    }
}

impl DriveTable {
    /// `command` resampled on the cycle `dt` ([`check_cycle`]): the mean acceleration over
    /// each cycle, and a doublet for each cycle a switch falls in ([module docs](self)).
    pub fn new(command: &Command, dt: f64) -> Result<DriveTable, ExportError> {
        let dt = check_cycle(dt)?;
        let t_end = command.duration();
        // a duration a few ulps past a whole number of cycles is that number
        let n = (t_end / dt * (1.0 - 1e-12)).ceil().max(1.0);
        // one more for the doublet of a switch in the last cycle
        if n + 1.0 > MAX_BREAKPOINTS as f64 {
            return Err(ExportError::TooLong { needed: (n + 1.0).min(usize::MAX as f64) as usize });
        }
        let n = n as usize + 1;
        let times: Vec<f64> = (0..=n).map(|k| cycle_start(k, dt)).collect();
        let motion: Vec<(f64, f64)> = command.motions(&times).into_iter().map(|(_, v, x)| (v, x)).collect();
        // the velocity gained over each cycle, over its length: the cycle's mean acceleration
        let mut accel: Vec<f64> = motion.windows(2).map(|w| (w[1].0 - w[0].0) / dt).collect();
        let (_, d) = command.kinematics(t_end);
        // the cycles a switch falls in; a switch on a cycle boundary (to rounding) leaves the
        // cycle's mean exact
        let mut doublets = Vec::new();
        let mut switches = command.switch_times().peekable();
        let mut hint = 0;
        let slack = 1e-9 * dt;
        for k in 0..n - 1 {
            let (t0, t1) = (times[k], times[k + 1]);
            while switches.next_if(|&t| t <= t0 + slack).is_some() {}
            if switches.peek().is_some_and(|&t| t < t1 - slack) {
                doublets.push(k);
            } else if let (_, Some(Shape::Const(a))) = command.piece_from(&mut hint, 0.5 * (t0 + t1)) {
                // inside one constant piece the mean is its acceleration: the very number, so
                // a step's cycles are one run (the velocity difference differs in the last bits)
                accel[k] = *a;
            }
        }
        let position_error_of_means = end_position(&accel, dt) - d;
        for &k in &doublets {
            // M = ∫ u (t − t_mid) dt over the cycle = the trapezoid of v minus the distance
            let ((v0, x0), (v1, x1)) = (motion[k], motion[k + 1]);
            let moment = 0.5 * (v0 + v1) * (times[k + 1] - times[k]) - (x1 - x0);
            let b = -moment / (dt * dt);
            accel[k] += b;
            accel[k + 1] -= b;
        }
        // the cycle after the end holds only a doublet's second half: drop it when empty
        if accel[n - 1] == 0.0 {
            accel.pop();
        }
        Ok(DriveTable { cycle: dt, accel, doublets, position_error_of_means })
    }

    /// The mean acceleration of `command` over each of the cycles `[k·dt, (k+1)·dt)`: the
    /// velocity it gains over the cycle, over `dt`.
    pub fn means(command: &Command, dt: f64, cycles: usize) -> Vec<f64> {
        cycle_means(command, dt, cycles)
    }

    /// The table as the command it drives: each cycle's acceleration held over it.
    pub fn command(&self, accel_end: f64) -> Command {
        let dt = self.cycle;
        let pieces = self
            .accel
            .iter()
            .enumerate()
            .map(|(k, &a)| (cycle_start(k + 1, dt) - cycle_start(k, dt), Shape::Const(a)));
        // the Ψ window ends at the end of the cycle the stage ends in
        let t_a = cycle_start((accel_end / dt * (1.0 - 1e-12)).ceil() as usize, dt);
        Command::from_pieces(pieces, t_a)
    }

    /// The jib velocity at the start of each cycle and at the table's end [m/s].
    pub fn velocities(&self) -> Vec<f64> {
        let mut v = vec![0.0];
        for &a in &self.accel {
            let last = v[v.len() - 1];
            v.push(last + a * self.cycle);
        }
        v
    }

    /// The facts of the table; `residual_percent` its command's residual and `designed`
    /// the designed command's, both in % of TORB's, when simulated.
    pub fn facts(&self, residual_percent: Option<f64>, designed: Option<f64>) -> DriveFacts {
        let v = self.velocities();
        DriveFacts {
            cycle: self.cycle,
            cycles: self.accel.len(),
            position_error_of_means: self.position_error_of_means,
            doublets: self.doublets.len(),
            x_end: end_position(&self.accel, self.cycle),
            v_end: v[v.len() - 1],
            v_max: v.into_iter().fold(0.0, |m: f64, v| m.max(v.abs())),
            residual_percent,
            residual_cost_percent: residual_percent.zip(designed).map(|(r, d)| r - d),
        }
    }

    /// The unit's input file: the header `time,u_acc_ext`, then each run of equal cycles as
    /// a row at its start and one [`HOLD_GAP`] before the next run, and a last row `0` at the
    /// table's end ([module docs](self)).
    pub fn to_csv(&self) -> String {
        let dt = self.cycle;
        let mut out = String::from("time,u_acc_ext\n");
        let mut k = 0;
        while k < self.accel.len() {
            let a = self.accel[k];
            let mut end = k + 1;
            while end < self.accel.len() && self.accel[end] == a {
                end += 1;
            }
            // writing to a String cannot fail
            let _ = writeln!(out, "{},{}", num(cycle_start(k, dt)), num(a));
            let _ = writeln!(out, "{},{}", num(cycle_start(end, dt) - HOLD_GAP), num(a));
            k = end;
        }
        let _ = writeln!(out, "{},0", num(cycle_start(self.accel.len(), dt)));
        out
    }
}

/// The start of cycle `k`: `k·dt` formed as FMPy forms its communication points
/// (`start + (n + 1)·interval`), not a running sum.
fn cycle_start(k: usize, dt: f64) -> f64 {
    k as f64 * dt
}

/// The end position of the held cycle accelerations from rest at 0, exact per cycle.
fn end_position(accel: &[f64], dt: f64) -> f64 {
    let (mut v, mut x) = (0.0, 0.0);
    for &a in accel {
        x += v * dt + 0.5 * a * dt * dt;
        v += a * dt;
    }
    x
}

/// The mean acceleration of `c` over each of `n` cycles of `dt` from 0.
fn cycle_means(c: &Command, dt: f64, n: usize) -> Vec<f64> {
    let times: Vec<f64> = (0..=n).map(|k| cycle_start(k, dt)).collect();
    let v: Vec<f64> = c.motions(&times).into_iter().map(|(_, v, _)| v).collect();
    v.windows(2).map(|w| (w[1] - w[0]) / dt).collect()
}

/// Why a table could not be made.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum ExportError {
    #[error("the command would need {needed} breakpoints, more than the {MAX_BREAKPOINTS} a table may have")]
    TooLong { needed: usize },
    #[error("{0:?}: the command table is written as .csv or .json; give a file name ending in one of them")]
    Extension(String),
    #[error("--cycle {0} s: a drive cycle is from {lo} s to {hi} s (1 ms to 20 ms)", lo = CYCLE_RANGE.0, hi = CYCLE_RANGE.1)]
    Cycle(f64),
}

impl CommandTable {
    /// The table of the designed `plan` of command `kind`, with the plant's coupled
    /// frequencies `omega_n` and, when the move was simulated, its Ψ `psi_mm`.
    pub fn from_plan(
        kind: CommandKind,
        plan: &DetailedPlan,
        omega_n: &[f64],
        psi_mm: Option<f64>,
    ) -> Result<CommandTable, ExportError> {
        let command = &plan.plan.command;
        let sampled = command.segments().iter().any(|s| matches!(s.shape, Shape::Sines(_)));
        let breakpoints = if sampled { sampled_breakpoints(command)? } else { exact_breakpoints(command)? };
        let impulses = match plan.detail.own() {
            PlanDetail::Shaper { impulses, .. } => impulse_rows(impulses),
            _ => Vec::new(),
        };
        let robust_worst_percent = plan.detail.worst_percent();
        let command_used = plan.detail.command_used(kind).name().to_string();
        // the largest velocity of the move: at a breakpoint for a piecewise-constant command
        // (v is linear between them), the largest sample of the sine's
        let v_f = breakpoints.iter().fold(0.0, |m: f64, b| m.max(b.v.abs()));
        let (_, d) = command.kinematics(command.duration());
        let note = if sampled {
            format!(
                "sampled: the {} command is smooth (eq. 12), not piecewise constant; u_acc is sampled \
                 every {SINE_SAMPLE} s and v, x are exact at each sample",
                kind.name()
            )
        } else {
            "breakpoints of a piecewise-constant acceleration: u_acc holds from time until the next \
             row; v, x are the jib's velocity and position at time"
                .to_string()
        };
        Ok(CommandTable {
            command: kind.name().to_string(),
            sampled,
            note,
            facts: DesignFacts {
                dtau: plan.plan.dtau,
                amplitudes: plan.plan.amplitudes.clone(),
                v_f,
                duration: command.duration(),
                t_a: command.accel_end(),
                d,
                omega_n: omega_n.to_vec(),
                f_n_hz: omega_n.iter().map(|w| w / std::f64::consts::TAU).collect(),
                psi_mm,
                robust_worst_percent,
                command_used,
                residual_percent: None,
            },
            breakpoints,
            impulses,
            drive: None,
        })
    }

    /// The table with the designed command's residual [% of TORB's] and the facts of its
    /// drive table.
    pub fn with_drive(mut self, residual_percent: Option<f64>, drive: DriveFacts) -> CommandTable {
        self.facts.residual_percent = residual_percent;
        self.drive = Some(drive);
        self
    }

    /// The command the breakpoints describe: each `u_acc` held until the next breakpoint.
    /// For a piecewise-constant command this is the designed command again.
    pub fn command(&self) -> Command {
        let pieces = self.breakpoints.windows(2).map(|w| (w[1].time - w[0].time, Shape::Const(w[0].u_acc)));
        Command::from_pieces(pieces, self.facts.t_a)
    }

    /// The table as JSON.
    pub fn to_json(&self) -> String {
        // every field is a finite number, a string or a list of them: serialization cannot fail
        serde_json::to_string_pretty(self).unwrap_or_default()
    }
}

/// What `--export FILE` writes, by the file's extension.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum ExportFiles {
    /// `.csv`: the drive table there, the [`CommandTable`] as JSON beside it (`.json`).
    Csv { csv: std::path::PathBuf, json: std::path::PathBuf },
    /// `.json`: the [`CommandTable`] (with its drive table's facts) only.
    Json(std::path::PathBuf),
}

impl ExportFiles {
    /// The files `path` names (`.csv` or `.json`, any case); any other is refused.
    pub fn for_path(path: &std::path::Path) -> Result<ExportFiles, ExportError> {
        let ext = path.extension().and_then(|e| e.to_str()).map(str::to_ascii_lowercase);
        match ext.as_deref() {
            Some("csv") => {
                Ok(ExportFiles::Csv { csv: path.to_path_buf(), json: path.with_extension("json") })
            }
            Some("json") => Ok(ExportFiles::Json(path.to_path_buf())),
            _ => Err(ExportError::Extension(path.display().to_string())),
        }
    }

    /// Each file with its text: the drive table's CSV and the table's JSON.
    pub fn contents(&self, table: &CommandTable, drive: &DriveTable) -> Vec<(std::path::PathBuf, String)> {
        match self {
            ExportFiles::Csv { csv, json } => {
                vec![(csv.clone(), drive.to_csv()), (json.clone(), table.to_json())]
            }
            ExportFiles::Json(json) => vec![(json.clone(), table.to_json())],
        }
    }
}

/// `x` as the shortest text that reads back to the same `f64`: plain decimals in the usual
/// range, the exponent form for the very small and very large (a rounding residue of
/// 3.3e-16 m/s, not 33 digits of zeros).
fn num(x: f64) -> String {
    if x == 0.0 || (1e-4..1e15).contains(&x.abs()) { x.to_string() } else { format!("{x:e}") }
}

fn impulse_rows(s: &Impulses) -> Vec<Impulse> {
    s.times.iter().zip(&s.amplitudes).map(|(&time, &amplitude)| Impulse { time, amplitude }).collect()
}

/// One breakpoint per segment start, and `T` with `u_acc = 0`.
fn exact_breakpoints(c: &Command) -> Result<Vec<Breakpoint>, ExportError> {
    let needed = c.segments().len() + 1;
    if needed > MAX_BREAKPOINTS {
        return Err(ExportError::TooLong { needed });
    }
    let mut out = Vec::with_capacity(needed);
    for s in c.segments() {
        let (v, x) = c.kinematics(s.start);
        out.push(Breakpoint { time: s.start, u_acc: s.shape.accel(s.start), v, x });
    }
    let t_end = c.duration();
    let (v, x) = c.kinematics(t_end);
    out.push(Breakpoint { time: t_end, u_acc: 0.0, v, x });
    Ok(out)
}

/// The command sampled every [`SINE_SAMPLE`] from 0 (each segment's start included), and `T`.
fn sampled_breakpoints(c: &Command) -> Result<Vec<Breakpoint>, ExportError> {
    let mut times = Vec::new();
    for s in c.segments() {
        let n = ((s.end - s.start) / SINE_SAMPLE).ceil().max(1.0);
        let needed = times.len() as f64 + n;
        if needed > MAX_BREAKPOINTS as f64 {
            return Err(ExportError::TooLong { needed: needed.min(usize::MAX as f64) as usize });
        }
        let n = n as usize;
        // t0 + k·h, not a running sum; the last sample of a constant segment is its start
        match s.shape {
            Shape::Const(_) => times.push(s.start),
            Shape::Sines(_) => {
                times.extend((0..n).map(|k| s.start + k as f64 * (s.end - s.start) / n as f64))
            }
        }
    }
    let mut out: Vec<Breakpoint> = c
        .motions(&times)
        .into_iter()
        .zip(&times)
        .map(|((u_acc, v, x), &time)| Breakpoint { time, u_acc, v, x })
        .collect();
    let t_end = c.duration();
    let (v, x) = c.kinematics(t_end);
    out.push(Breakpoint { time: t_end, u_acc: 0.0, v, x });
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::command::{DesignSpec, plan_detailed};
    use crate::model::Params;

    #[test]
    fn an_unknown_extension_is_an_error_naming_the_allowed_ones() {
        let p = Params::default();
        let plan = plan_detailed(&p, &DesignSpec::default(), &[0.0; 4]).unwrap();
        let t = CommandTable::from_plan(CommandKind::Msic, &plan, &[1.0, 2.0], None).unwrap();
        let err = ExportFiles::for_path("move.txt".as_ref()).unwrap_err().to_string();
        assert!(err.contains("move.txt") && err.contains(".csv") && err.contains(".json"), "{err}");
        assert!(ExportFiles::for_path("move".as_ref()).is_err());
        let files = ExportFiles::for_path("MOVE.CSV".as_ref()).unwrap();
        let drive = DriveTable::new(&plan.plan.command, DEFAULT_CYCLE).unwrap();
        let written = files.contents(&t, &drive);
        assert_eq!(written[0].0, std::path::Path::new("MOVE.CSV"));
        assert!(written[0].1.starts_with("time,u_acc_ext\n"), "the unit's input, no comment lines");
        assert_eq!(written[1].0, std::path::Path::new("MOVE.json"), "the facts beside it");
    }

    #[test]
    fn cycles_outside_1_to_20_ms_are_refused_naming_the_range() {
        let c = Command::from_pieces([(1.0, Shape::Const(0.3)), (1.0, Shape::Const(-0.3))], 1.0);
        for dt in [0.0, 5e-4, 0.021, -0.01, f64::NAN, f64::INFINITY] {
            let err = DriveTable::new(&c, dt).unwrap_err().to_string();
            assert!(err.contains("0.001 s") && err.contains("0.02 s"), "{dt}: {err}");
        }
        for dt in [1e-3, 4e-3, 0.02] {
            assert!(DriveTable::new(&c, dt).is_ok(), "{dt}");
        }
    }

    /// A rest-to-rest command whose switches fall off every cycle grid: up at a for t1, cruise,
    /// down at −a for t1 (ends at rest at d = a t1 (t1 + t2)).
    fn off_grid() -> (Command, f64) {
        let (a, t1, t2) = (0.37, 0.4567891, 1.2345678);
        let c = Command::from_pieces(
            [(t1, Shape::Const(a)), (t2, Shape::Const(0.0)), (t1, Shape::Const(-a))],
            t1,
        );
        (c, a * t1 * (t1 + t2))
    }

    #[test]
    fn the_cycle_means_give_the_command_s_velocity_at_every_cycle_end() {
        // v((k+1)dt) − v(k dt) = ∫ u over the cycle = mean · dt: an exact identity
        let (c, _) = off_grid();
        for dt in [1e-3, 7e-3, 0.02] {
            let n = (c.duration() / dt).ceil() as usize;
            let mut v = 0.0;
            for (k, a) in DriveTable::means(&c, dt, n).into_iter().enumerate() {
                v += a * dt;
                let (want, _) = c.kinematics((k + 1) as f64 * dt);
                assert!((v - want).abs() < 1e-12, "dt = {dt}, k = {k}: {v} vs {want}");
            }
            assert!(v.abs() < 1e-12, "at rest at the end");
        }
    }

    #[test]
    fn after_each_doublet_the_table_is_at_the_command_s_velocity_and_position() {
        // the doublet puts back the first moment the mean moved: at the end of every cycle
        // that is not the first of a pair, v and x are the command's (d = a t1 (t1 + t2) at
        // the end), where the means alone miss d
        let (c, d) = off_grid();
        for dt in [1e-3, 7e-3, 0.02] {
            let drive = DriveTable::new(&c, dt).unwrap();
            assert_eq!(drive.doublets.len(), 3, "dt = {dt}: the three switches off the grid");
            let replayed = drive.command(c.accel_end());
            for k in 0..=drive.accel.len() {
                if k > 0 && drive.doublets.contains(&(k - 1)) {
                    continue;
                }
                let t = k as f64 * dt;
                let ((v, x), (want_v, want_x)) = (replayed.kinematics(t), c.kinematics(t));
                assert!((v - want_v).abs() < 1e-12 && (x - want_x).abs() < 1e-12, "dt = {dt}, k = {k}");
            }
            let (v, x) = replayed.kinematics(replayed.duration());
            assert!((x - d).abs() < 1e-12 && v.abs() < 1e-12, "dt = {dt}: x = {x}, d = {d}, v = {v}");
            let f = drive.facts(None, None);
            assert!((f.x_end - d).abs() < 1e-12 && f.v_end.abs() < 1e-12, "dt = {dt}: {f:?}");
            assert!(drive.position_error_of_means.abs() > 1e-9, "dt = {dt}: the means alone miss d");
        }
    }

    #[test]
    fn the_csv_replays_each_cycle_s_value_under_fmpy_s_interpolation() {
        // FMPy: linear interpolation between rows, the value at the first row before it;
        // at every cycle start k·dt (and inside the cycle) the cycle's value, exactly
        let (c, _) = off_grid();
        let dt = 0.01;
        let drive = DriveTable::new(&c, dt).unwrap();
        let text = drive.to_csv();
        let mut lines = text.lines();
        assert_eq!(lines.next(), Some("time,u_acc_ext"));
        let rows: Vec<(f64, f64)> = lines
            .map(|l| {
                let (t, u) = l.split_once(',').unwrap();
                (t.parse().unwrap(), u.parse().unwrap())
            })
            .collect();
        assert!(rows.windows(2).all(|w| w[1].0 > w[0].0), "times strictly increase: no repeated time");
        let interp = |t: f64| {
            let i = rows.partition_point(|r| r.0 < t);
            if i == 0 {
                return rows[0].1;
            }
            if i == rows.len() {
                return rows[rows.len() - 1].1;
            }
            let ((t0, v0), (t1, v1)) = (rows[i - 1], rows[i]);
            let w0 = (t1 - t) / (t1 - t0);
            w0 * v0 + (1.0 - w0) * v1
        };
        for (k, &a) in drive.accel.iter().enumerate() {
            for n in 0..10 {
                let t = (10 * k + n) as f64 * 1e-3;
                // n·1e-3 and k·0.01 may differ in the last bit: a 1e-10 weight of the next row
                assert!((interp(t) - a).abs() < 1e-9, "cycle {k}, communication point {t}");
            }
        }
        assert!(interp(drive.accel.len() as f64 * dt).abs() < 1e-9);
        assert_eq!(rows[rows.len() - 1].1, 0.0, "held at 0 after the table");
    }

    #[test]
    fn numbers_are_written_as_text_that_reads_back_exactly() {
        for x in
            [0.0, 0.24, 2.4800000000000004, -3.3306690738754696e-16, 1e300, -5e-5, 1e-4, f64::MIN_POSITIVE]
        {
            let text = num(x);
            assert_eq!(text.parse::<f64>().unwrap(), x, "{text}");
            assert!(text.len() <= 24, "{text}: shortest form");
        }
    }

    #[test]
    fn velocities_follow_from_the_held_accelerations() {
        // v[k+1] = v[k] + u_acc[k] (t[k+1] − t[k]) exactly, for a piecewise-constant command
        let p = Params::default();
        for command in [CommandKind::Msic, CommandKind::Torb, CommandKind::Robust] {
            let spec = DesignSpec { command, ..DesignSpec::default() };
            let plan = plan_detailed(&p, &spec, &[0.0; 4]).unwrap();
            let t = CommandTable::from_plan(command, &plan, &[], None).unwrap();
            assert!(!t.sampled);
            for w in t.breakpoints.windows(2) {
                let dv = w[0].u_acc * (w[1].time - w[0].time);
                assert!((w[1].v - w[0].v - dv).abs() < 1e-12, "{command:?}");
            }
            let last = t.breakpoints.last().unwrap();
            assert!(last.v.abs() < 1e-12 && (last.x - p.distance).abs() < 1e-12, "{command:?}");
            assert_eq!(t.command(), plan.plan.command, "{command:?}: the table rebuilds the command");
        }
    }
}
