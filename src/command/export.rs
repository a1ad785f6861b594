//! A designed command as a table a drive or a PLC can take: the breakpoints of its
//! piecewise-constant acceleration, the velocity reference at the same instants, the
//! impulses of the shaper it was built with, and the design's facts.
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

use super::catalog::CommandKind;
use super::impulses::Impulses;
use super::plan::{DetailedPlan, PlanDetail};
use super::profile::{Command, Shape};
use serde::{Deserialize, Serialize};
use std::fmt::Write;

/// Sampling step of the sine command's table [s] (the actuator grid of the paper's Sec. 4.3
/// is 10 ms; 1 ms keeps the held samples within 0.3 % of the smooth command's velocity).
pub const SINE_SAMPLE: f64 = 1e-3;

/// Most breakpoints a table may have: the sine command over a bounded stage at
/// [`SINE_SAMPLE`], or a convolved shaper's segments (at most ~16 000, see
/// [`super::impulses::MAX_IMPULSES`]), with room to spare.
pub const MAX_BREAKPOINTS: usize = 1_000_000;

/// One breakpoint: from `time` on the acceleration is `u_acc` until the next breakpoint.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Breakpoint {
    /// Time [s].
    pub time: f64,
    /// Jib acceleration from `time` to the next breakpoint [m/s²].
    pub u_acc: f64,
    /// Jib velocity at `time` [m/s].
    pub v: f64,
    /// Jib position at `time` [m].
    pub x: f64,
}

/// One impulse of the shaper the command was convolved with.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Impulse {
    /// Time of the impulse [s] (the first at 0).
    pub time: f64,
    /// Its amplitude [-] (the amplitudes sum to 1).
    pub amplitude: f64,
}

/// What the design found, as exported.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct DesignFacts {
    /// Step length Δτ of the acceleration stage [s], unrounded (0 for the commands without
    /// equal steps: the shapers and TO ZV).
    pub dtau: f64,
    /// The acceleration stage's step amplitudes [m/s²] (empty without equal steps).
    pub amplitudes: Vec<f64>,
    /// Cruise velocity `v_f`: the jib velocity at the end of the acceleration stage [m/s].
    pub v_f: f64,
    /// Duration of the move `T` [s].
    #[serde(rename = "T")]
    pub duration: f64,
    /// End of the acceleration stage `t_a` [s].
    pub t_a: f64,
    /// Travel distance `d` [m]: the jib position at `T`.
    pub d: f64,
    /// Coupled natural frequencies of the plant `ω_{n,1..n+1}` [rad/s], swing mode first.
    pub omega_n: Vec<f64>,
    /// Ψ, RMS of the wall wave height over `[0, t_a]` on the plant [mm], when simulated.
    pub psi_mm: Option<f64>,
    /// The robust command's worst residual over its sampled plants (linear model) [% of
    /// TORB's on each]; `None` for the other commands.
    pub robust_worst_percent: Option<f64>,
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
}

/// Why a table could not be made.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum ExportError {
    #[error("the command would need {needed} breakpoints, more than the {MAX_BREAKPOINTS} a table may have")]
    TooLong { needed: usize },
    #[error("{0:?}: the command table is written as .csv or .json; give a file name ending in one of them")]
    Extension(String),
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
        let impulses = match &plan.detail {
            PlanDetail::Shaper { impulses, .. } => impulse_rows(impulses),
            _ => Vec::new(),
        };
        let robust_worst_percent = match &plan.detail {
            PlanDetail::Robust(r) => Some(r.worst_percent),
            _ => None,
        };
        let (v_f, _) = command.kinematics(command.accel_end());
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
                psi_mm,
                robust_worst_percent,
            },
            breakpoints,
            impulses,
        })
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

    /// The table as CSV: `#` lines with the note, the facts and the impulses, then the
    /// breakpoints under the header `time,u_acc,v,x`.
    pub fn to_csv(&self) -> String {
        let f = &self.facts;
        let list = |v: &[f64]| v.iter().map(|&x| num(x)).collect::<Vec<_>>().join(" ");
        let opt = |v: Option<f64>| v.map_or("-".to_string(), num);
        let mut out = String::new();
        // writing to a String cannot fail
        let _ = writeln!(out, "# command = {}", self.command);
        let _ = writeln!(out, "# {}", self.note);
        let _ = writeln!(out, "# sampled = {}", self.sampled);
        let _ = writeln!(out, "# dtau = {} s", num(f.dtau));
        let _ = writeln!(out, "# amplitudes = {} m/s2", list(&f.amplitudes));
        let _ = writeln!(out, "# v_f = {} m/s", num(f.v_f));
        let _ = writeln!(out, "# T = {} s", num(f.duration));
        let _ = writeln!(out, "# t_a = {} s", num(f.t_a));
        let _ = writeln!(out, "# d = {} m", num(f.d));
        let _ = writeln!(out, "# omega_n = {} rad/s", list(&f.omega_n));
        let _ = writeln!(out, "# psi = {} mm", opt(f.psi_mm));
        let _ = writeln!(out, "# robust_worst = {} % of TORB's", opt(f.robust_worst_percent));
        for i in &self.impulses {
            let _ = writeln!(out, "# impulse time = {} s, amplitude = {}", num(i.time), num(i.amplitude));
        }
        out.push_str("time,u_acc,v,x\n");
        for b in &self.breakpoints {
            let _ = writeln!(out, "{},{},{},{}", num(b.time), num(b.u_acc), num(b.v), num(b.x));
        }
        out
    }

    /// The table in the format `path` names by its extension (`.csv` or `.json`).
    pub fn render_for(&self, path: &str) -> Result<String, ExportError> {
        let ext =
            std::path::Path::new(path).extension().and_then(|e| e.to_str()).map(str::to_ascii_lowercase);
        match ext.as_deref() {
            Some("csv") => Ok(self.to_csv()),
            Some("json") => Ok(self.to_json()),
            _ => Err(ExportError::Extension(path.to_string())),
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
        let err = t.render_for("move.txt").unwrap_err().to_string();
        assert!(err.contains("move.txt") && err.contains(".csv") && err.contains(".json"), "{err}");
        assert!(t.render_for("move").is_err());
        assert!(t.render_for("MOVE.CSV").unwrap().contains("time,u_acc,v,x"));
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
