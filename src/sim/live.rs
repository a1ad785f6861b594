//! Live runs: the plant driven by a command that changes while it moves.
//!
//! A target schedule `[(t_i, x_i)]` is followed by a [`TargetTracker`]: at each `t_i` the
//! simulation stands at `t_i`, the jib's position and velocity come from the command in
//! force and the swing and slosh state from the simulation, and the tracker re-plans from
//! there to rest at `x_i`; the new plan replaces the rest of the old one. Between them the
//! tracker corrects a moving plan from the simulated state every `ReplanSpec::correction`
//! seconds. A re-plan or correction that fails leaves the plan in force and is reported with
//! its reason (the run goes on).
//!
//! A speed demand schedule `[(t_i, v_i)]` (held piecewise constant) is fed to a
//! [`LiveShaper`] one sample at a time; the shaped acceleration pieces drive the plant.
//!
//! Both build one command from t = 0 and sample it as any other run, so the response's
//! jib columns are the command's exact kinematics. Its Ψ window is the whole run.

use super::dopri::SimError;
use super::response::Response;
use super::runner::{Rig, RunError};
use crate::command::{Command, LiveShaper, ReplanError, ReplanSpec, Shape, StartState, TargetTracker};
use thiserror::Error;

/// Longest live run \[s\].
pub const MAX_LIVE_SECONDS: f64 = 3600.0;

/// Most entries of a target or demand schedule (each target a re-plan at most).
pub const MAX_SCHEDULE: usize = 500;

/// Most shaper samples of a joystick run (`t_end / dt`).
pub const MAX_LIVE_SAMPLES: usize = 2_000_000;

/// Why a live run could not be made.
#[derive(Debug, Error)]
pub enum LiveError {
    #[error(transparent)]
    Run(#[from] RunError),
    #[error(transparent)]
    Sim(#[from] SimError),
    /// The first plan (to stay at rest at the start) could not be made.
    #[error(transparent)]
    Replan(#[from] ReplanError),
    /// A schedule or run end that is not allowed.
    #[error("{what} is not allowed: it must be {allowed}")]
    Schedule { what: String, allowed: String },
}

/// A successful re-plan of a live run.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Retarget {
    /// When it was made \[s\], to which target \[m\], and its planned arrival at rest there \[s\].
    pub time: f64,
    pub x_target: f64,
    pub arrival: f64,
}

/// A sampled live run.
#[derive(Clone, Debug)]
pub struct LiveRun {
    pub response: Response,
    /// The jib command the run was driven by, from t = 0 to `t_end`.
    pub command: Command,
    /// Successful re-plans to a new target, and each one with its arrival as last corrected
    /// (target mode).
    pub replans: u64,
    pub arrivals: Vec<Retarget>,
    /// Successful corrections of a moving plan (re-plans to the same target, every
    /// `ReplanSpec::correction`).
    pub corrections: u64,
    /// The re-plans and corrections that failed: their time and why (the plan in force was kept).
    pub kept: Vec<(f64, String)>,
    /// Whether the shaper still moved the jib at `t_end` (joystick mode).
    pub moving: bool,
}

fn schedule_error(what: &str, allowed: String) -> LiveError {
    LiveError::Schedule { what: what.to_string(), allowed }
}

/// Checks a schedule `[(t_i, value_i)]` of `name` and the run's `t_end` before any work.
fn check_schedule(name: &str, schedule: &[(f64, f64)], t_end: f64) -> Result<(), LiveError> {
    if !(t_end.is_finite() && t_end > 0.0 && t_end <= MAX_LIVE_SECONDS) {
        return Err(schedule_error(
            &format!("t_end = {t_end} s"),
            format!("a run end > 0 s and at most {MAX_LIVE_SECONDS} s"),
        ));
    }
    if schedule.is_empty() || schedule.len() > MAX_SCHEDULE {
        return Err(schedule_error(
            &format!("a {name} schedule of {} entries", schedule.len()),
            format!("1 to {MAX_SCHEDULE} pairs [t, {name}]"),
        ));
    }
    if schedule[0].0 != 0.0 {
        return Err(schedule_error(
            &format!("the {name} schedule starting at t = {} s", schedule[0].0),
            "its first pair at t = 0".into(),
        ));
    }
    for (i, &(t, value)) in schedule.iter().enumerate() {
        if !(t.is_finite() && value.is_finite()) {
            return Err(schedule_error(
                &format!("{name} schedule pair {i} [{t}, {value}]"),
                "finite numbers".into(),
            ));
        }
        if t > t_end {
            return Err(schedule_error(
                &format!("{name} schedule pair {i} at t = {t} s"),
                format!("times up to t_end = {t_end} s"),
            ));
        }
        if i > 0 && t <= schedule[i - 1].0 {
            return Err(schedule_error(
                &format!("{name} schedule pair {i} at t = {t} s after t = {} s", schedule[i - 1].0),
                "strictly ascending times".into(),
            ));
        }
    }
    Ok(())
}

/// Appends `(duration, ü)` to `pieces`, merging equal neighbours.
fn push_piece(pieces: &mut Vec<(f64, f64)>, duration: f64, a: f64) {
    if duration <= 0.0 {
        return;
    }
    match pieces.last_mut() {
        Some(last) if last.1 == a => last.0 += duration,
        _ => pieces.push((duration, a)),
    }
}

/// The command of `pieces`, held at zero acceleration up to `t_end`, its Ψ window the run.
fn command_to(pieces: &[(f64, f64)], t_end: f64) -> Command {
    let used: f64 = pieces.iter().map(|p| p.0).sum();
    let tail = [(t_end - used, 0.0)];
    Command::from_pieces(
        pieces.iter().chain(tail.iter().filter(|p| p.0 > 0.0)).map(|&(d, a)| (d, Shape::Const(a))),
        t_end,
    )
}

/// The pieces `(duration, ü)` of a piecewise-constant `command` up to `t`.
fn truncated(command: &Command, t: f64) -> Vec<(f64, f64)> {
    let mut pieces = Vec::new();
    let mut at = 0.0;
    for (d, shape) in command.pieces() {
        if at >= t {
            break;
        }
        let a = match shape {
            Shape::Const(a) => a,
            other => other.accel(at),
        };
        push_piece(&mut pieces, d.min(t - at), a);
        at += d;
    }
    push_piece(&mut pieces, t - at.min(t), 0.0);
    pieces
}

impl Rig {
    /// Follows the target schedule `[(t_i, x_i)]` (ascending, the first at t = 0) from rest
    /// at x = 0 with re-plans of `spec` on this rig's parameters, to `t_end`, sampled every
    /// `dt_out`.
    pub fn track(
        &self,
        spec: &ReplanSpec,
        schedule: &[(f64, f64)],
        t_end: f64,
        dt_out: f64,
    ) -> Result<LiveRun, LiveError> {
        check_schedule("x_target", schedule, t_end)?;
        let mut tracker = TargetTracker::new(&self.params, spec, 0.0, 0.0)?;
        let mut command = command_to(&[], t_end);
        let mut sim = self.command(&command, &[])?;
        let (mut arrivals, mut kept) = (Vec::<Retarget>::new(), Vec::new());
        let mut next = 0;
        loop {
            // the next schedule entry or the tracker's next correction, whichever is first
            let t_schedule = schedule.get(next).map_or(f64::INFINITY, |e| e.0);
            let t = t_schedule.min(tracker.next_correction());
            if t > t_end {
                break;
            }
            sim.advance_to(t)?;
            let (_, v, x) = command.motion(t);
            let start = StartState { time: t, x, v, modes: sim.state().to_vec() };
            let result = if t == t_schedule {
                let x_target = schedule[next].1;
                next += 1;
                tracker.retarget(&start, x_target).map(|r| {
                    arrivals.push(Retarget { time: t, x_target, arrival: r.arrival() });
                })
            } else {
                match tracker.correct(&start) {
                    Some(Ok(r)) => {
                        // a correction moves the arrival of the move in force
                        if let Some(last) = arrivals.last_mut() {
                            last.arrival = r.arrival();
                        }
                        Ok(())
                    }
                    Some(Err(e)) => Err(e),
                    None => Ok(()),
                }
            };
            match result {
                Ok(()) if tracker.plan().start.time == t => {
                    // the past is the command in force up to t, the new plan follows it
                    let mut pieces = truncated(&command, t);
                    let plan = tracker.plan();
                    for &a in &plan.amplitudes {
                        push_piece(&mut pieces, plan.grid, a);
                    }
                    command = command_to(&pieces, t_end);
                    let snapshot = sim.snapshot();
                    sim = self.command(&command, &[])?;
                    sim.restore(&snapshot)
                        .map_err(|reason| schedule_error("the live run's state", reason))?;
                }
                Ok(()) => {}
                Err(e) => kept.push((t, e.to_string())),
            }
        }
        let (replans, corrections) = (tracker.replans(), tracker.corrections());
        let response = self.command(&command, &[])?.sample(t_end, dt_out)?;
        Ok(LiveRun { response, command, replans, corrections, arrivals, kept, moving: false })
    }

    /// Feeds the speed demand schedule `[(t_i, v_i)]` (held between its times, the first at
    /// t = 0) to `shaper` one sample at a time and drives the plant from rest with the
    /// shaped acceleration, to `t_end`, sampled every `dt_out`.
    pub fn joystick(
        &self,
        mut shaper: LiveShaper,
        schedule: &[(f64, f64)],
        t_end: f64,
        dt_out: f64,
    ) -> Result<LiveRun, LiveError> {
        check_schedule("v_demand", schedule, t_end)?;
        let dt = shaper.dt();
        let samples = (t_end / dt).floor();
        if samples > MAX_LIVE_SAMPLES as f64 {
            return Err(schedule_error(
                &format!("t_end / dt = {t_end} / {dt} = {samples} shaper samples"),
                format!("at most {MAX_LIVE_SAMPLES} (a shorter t_end or a longer sample step)"),
            ));
        }
        let mut pieces: Vec<(f64, f64)> = Vec::new();
        let mut i = 0;
        for k in 0..samples as usize {
            let t = k as f64 * dt;
            while i + 1 < schedule.len() && schedule[i + 1].0 <= t + 1e-12 * dt {
                i += 1;
            }
            for &(d, a) in shaper.push(schedule[i].1) {
                push_piece(&mut pieces, d, a);
            }
        }
        let command = command_to(&pieces, t_end);
        let response = self.command(&command, &[])?.sample(t_end, dt_out)?;
        Ok(LiveRun {
            response,
            command,
            replans: 0,
            corrections: 0,
            arrivals: Vec::new(),
            kept: Vec::new(),
            moving: shaper.moving(),
        })
    }
}
