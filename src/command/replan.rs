//! Re-planning to a target from any state: the shortest piecewise-constant
//! acceleration on the sampling grid `Δ` (`dtau_grid`) that brings the linear
//! design model exactly to rest at `x_target`.
//!
//! The design model is the ZOH-discretised linear model (eqs. 5a, 5b) of the swing
//! and slosh modes, `s_{k+1} = Φ s_k + Γ a_k` (`s = [θ, q.., θ̇, q̇..]`), with the jib
//! integrated exactly under each step, `v_{k+1} = v_k + Δ a_k`,
//! `x_{k+1} = x_k + Δ (v_k + v_{k+1})/2`. From the current state `(s_0, x_0, v_0)` a
//! plan of `N` steps is feasible when there are amplitudes `a_0..a_{N−1}` with
//!
//! ```text
//! Φ^N s_0 + Σ_k Φ^{N−1−k} Γ a_k = 0          every mode at rest (weighted as in eq. 15)
//! v_N = 0,   x_N = x_target                  the jib at rest at the target
//! |a_k| ≤ a_max,   |v_k| ≤ v_max (k = 1..N)  the drive's limits at every grid point
//! ```
//!
//! (velocity is linear between grid points, so the bound holds at every instant). Each
//! length is a feasibility linear program (Clarabel) in the grid velocities `v_1..v_N`
//! alone, each amplitude the difference `a_k = (v_{k+1} − v_k)/Δ`; a plan of
//! `N` steps followed by a zero step stays at rest, so feasibility is monotone in `N`
//! and the shortest length is found by bisection, from below by the rigid jib's
//! time-optimal move (no plan is shorter), galloping up to a feasible length, never past
//! a bound from the distance, the limits and the modes' periods, checked before the search
//! starts. The program holds the limits with a relative margin of
//! [`LIMIT_MARGIN`], so that projecting the interior-point solution exactly onto the
//! rest conditions (the least-norm correction, as the robust command does) stays
//! within them.

use super::error::DesignError;
use super::profile::{Command, Shape};
use crate::model::{Equivalent, Modal, ModelKind, Params, Plant, Zoh};
use clarabel::algebra::CscMatrix;
use clarabel::solver::{DefaultSettings, DefaultSolver, IPSolver, SolverStatus, SupportedConeT};
use nalgebra::{DMatrix, DVector};
use std::f64::consts::PI;
use thiserror::Error;

/// Most grid steps a re-plan may have (the bound on `N` must be within it).
pub const MAX_REPLAN_STEPS: usize = 20_000;

/// Relative margin by which the program tightens `a_max` and `v_max`.
pub const LIMIT_MARGIN: f64 = 1e-6;

/// The state a re-plan starts from.
#[derive(Clone, Debug, PartialEq)]
pub struct StartState {
    /// Absolute time \[s\] at which the new plan starts.
    pub time: f64,
    /// Jib position \[m\] and velocity [m/s].
    pub x: f64,
    pub v: f64,
    /// Swing and slosh state of the linear model `[θ, q.., θ̇, q̇..]` (length `2 n + 2`).
    pub modes: Vec<f64>,
}

impl StartState {
    /// At rest at `x` at time `time`, with `n` slosh modes.
    pub fn at_rest(time: f64, x: f64, n: usize) -> Self {
        StartState { time, x, v: 0.0, modes: vec![0.0; 2 * n + 2] }
    }

    /// Whether the jib already rests at `x_target`, the load still: no swing, no slosh, and
    /// the distance within rounding of the positions (1e-12 of the larger, or of 1 m). The one
    /// definition of "already there": a plan of no steps.
    pub fn rests_at(&self, x_target: f64) -> bool {
        let scale = self.x.abs().max(x_target.abs()).max(1.0);
        self.v == 0.0 && self.modes.iter().all(|m| *m == 0.0) && (x_target - self.x).abs() <= 1e-12 * scale
    }
}

/// A re-planned move from a [`StartState`].
#[derive(Clone, Debug, PartialEq)]
pub struct Replan {
    /// The start state it was planned from.
    pub start: StartState,
    pub x_target: f64,
    /// Grid steps `N` and their length `Δ` \[s\].
    pub steps: usize,
    pub grid: f64,
    /// The step amplitudes `a_k` [m/s²].
    pub amplitudes: Vec<f64>,
    /// The acceleration as a command, its time from `start.time`. Its own kinematics
    /// start from rest: the jib moves by `v_0 t` plus the command's position, see
    /// [`Replan::kinematics`].
    pub command: Command,
    /// Linear programs solved and their total interior-point iterations.
    pub solves: usize,
    pub iterations: u32,
}

impl Replan {
    /// Absolute time \[s\] at which the jib arrives at rest at the target.
    pub fn arrival(&self) -> f64 {
        self.start.time + self.steps as f64 * self.grid
    }

    /// Jib acceleration, velocity and position at absolute time `t >= start.time`.
    pub fn kinematics(&self, t: f64) -> (f64, f64, f64) {
        let tau = t - self.start.time;
        let (a, dv, dx) = self.command.motion(tau);
        (a, self.start.v + dv, self.start.x + self.start.v * tau + dx)
    }
}

/// The plan a moving target is followed by: each new target re-plans from the state the
/// caller reports and replaces the plan in force; a target that cannot be re-planned leaves
/// the previous plan (and its target) in force and returns why.
///
/// While a plan moves the jib it is also corrected every `spec.correction` seconds: re-planned
/// to the same target from the state the caller reports. The plan is exact for the linear
/// design model; the plant it drives (the nonlinear equations, swinging several degrees under
/// a time-optimal plan) drifts from it, and each correction starts again from where the
/// plant is, so the drift left at the arrival is only what builds up after the last one.
#[derive(Clone, Debug, PartialEq)]
pub struct TargetTracker {
    p: Params,
    spec: ReplanSpec,
    plan: Replan,
    replans: u64,
    corrections: u64,
    /// When the next correction is due [s] (infinite: none).
    next_correction: f64,
}

impl TargetTracker {
    /// At rest at `x0` at time `time`, nothing planned yet (the plan in force is to stay).
    pub fn new(p: &Params, spec: &ReplanSpec, time: f64, x0: f64) -> Result<Self, ReplanError> {
        spec.check()?;
        let plan = replan_with(p, spec, &StartState::at_rest(time, x0, p.n_modes), x0)?;
        let mut tracker = TargetTracker {
            p: p.clone(),
            spec: spec.clone(),
            plan,
            replans: 0,
            corrections: 0,
            next_correction: f64::INFINITY,
        };
        tracker.schedule_correction(time);
        Ok(tracker)
    }

    /// Re-plans to `x_target` from `start`; on failure the plan in force stays.
    pub fn retarget(&mut self, start: &StartState, x_target: f64) -> Result<&Replan, ReplanError> {
        self.plan = replan_with(&self.p, &self.spec, start, x_target)?;
        self.replans += 1;
        self.schedule_correction(start.time);
        Ok(&self.plan)
    }

    /// When the next correction is due \[s\]: `spec.correction` after the last plan (or the last
    /// attempt), while the plan in force still has a grid step left; infinite otherwise.
    pub fn next_correction(&self) -> f64 {
        self.next_correction
    }

    /// Corrects the plan in force from `start` if a correction is due at `start.time`: a
    /// re-plan to the same target. `None` when none is due; a correction that fails keeps
    /// the plan in force, and the next one is due an interval later.
    pub fn correct(&mut self, start: &StartState) -> Option<Result<&Replan, ReplanError>> {
        if start.time < self.next_correction {
            return None;
        }
        match correction(&self.p, &self.spec, start, self.plan.x_target, self.plan.arrival()) {
            Ok(plan) => {
                self.plan = plan;
                self.corrections += 1;
                self.schedule_correction(start.time);
                Some(Ok(&self.plan))
            }
            Err(e) => {
                self.schedule_correction(start.time);
                Some(Err(e))
            }
        }
    }

    /// Successful corrections so far (re-plans to the same target, not counted in `replans`).
    pub fn corrections(&self) -> u64 {
        self.corrections
    }

    fn schedule_correction(&mut self, now: f64) {
        self.next_correction = next_correction(&self.spec, now, self.plan.arrival());
    }

    /// The plan in force.
    pub fn plan(&self) -> &Replan {
        &self.plan
    }

    /// The target of the plan in force \[m\].
    pub fn x_target_used(&self) -> f64 {
        self.plan.x_target
    }

    /// Successful re-plans to a new target so far.
    pub fn replans(&self) -> u64 {
        self.replans
    }

    /// Planned arrival time of the move in force \[s\].
    pub fn arrival(&self) -> f64 {
        self.plan.arrival()
    }

    /// Whether the plan in force still moves the jib at time `t`.
    pub fn moving(&self, t: f64) -> bool {
        t < self.plan.arrival()
    }

    /// Jib acceleration of the plan in force at time `t` [m/s²] (0 before its start and
    /// after its arrival).
    pub fn accel(&self, t: f64) -> f64 {
        self.plan.command.accel(t - self.plan.start.time)
    }
}

/// Why a re-plan could not be made.
#[derive(Clone, Debug, PartialEq, Error)]
pub enum ReplanError {
    #[error(transparent)]
    Design(#[from] DesignError),
    #[error("{name} = {value} is not allowed: it must be {allowed}")]
    Input { name: &'static str, value: f64, allowed: String },
    #[error(
        "the current jib velocity {v} m/s is beyond v_max = {v_max} m/s by more than one grid step \
         at a_max can remove ({dv} m/s): no plan keeps |v| <= v_max at the next grid point"
    )]
    Velocity { v: f64, v_max: f64, dv: f64 },
    #[error(
        "a move of {distance:.4} m from v = {v} m/s needs up to {steps} grid steps of {grid} s \
         by the bound, above the limit of {limit}; choose a coarser dtau_grid"
    )]
    Steps { distance: f64, v: f64, steps: usize, grid: f64, limit: usize },
    #[error(
        "no plan of up to {steps} grid steps ({t_max:.3} s, the bound from the distance, v_max, \
         a_max and the modes' periods) brings the design model to rest at x_target = {x_target} m \
         within |a| <= a_max, |v| <= v_max{robust}"
    )]
    NoPlan { steps: usize, t_max: f64, x_target: f64, robust: String },
    #[error("the linear program stopped with {status} at N = {steps} grid steps")]
    Solver { status: String, steps: usize },
}

/// The linear design model's maps on the grid, long enough for any length tried.
struct Maps {
    /// `Φ^l Γ`, `l = 0..n_max`.
    columns: Vec<DVector<f64>>,
    /// `Φ^l s_0`, `l = 0..=n_max`.
    free: Vec<DVector<f64>>,
    /// eq. (15) weights of each state row.
    weights: Vec<f64>,
    /// Coupled natural frequencies [rad/s].
    omega: Vec<f64>,
}

fn check_robust(r: &RobustReplan) -> Result<(), ReplanError> {
    for (name, v) in [("robust_h", r.eps_h), ("robust_a", r.eps_a)] {
        if !(v.is_finite() && (0.0..0.9).contains(&v)) {
            return Err(
                DesignError::setting(name, v, "a relative range from 0 to below 0.9 (0.3: ±30 %)").into()
            );
        }
    }
    let most = super::robust::MAX_ROBUST_SAMPLES;
    if !(1..=most).contains(&r.samples) {
        return Err(DesignError::setting(
            "robust_samples",
            r.samples as f64,
            format!("an integer from 1 to {most}"),
        )
        .into());
    }
    if !(r.tol.is_finite() && r.tol > 0.0 && r.tol <= 1.0) {
        return Err(DesignError::setting(
            "robust_tol",
            r.tol,
            "a fraction of TORB's residual in (0, 1] (0.05: 5 %)",
        )
        .into());
    }
    Ok(())
}

fn check_inputs(p: &Params, grid: f64, start: &StartState, x_target: f64) -> Result<(), ReplanError> {
    p.validate().map_err(DesignError::from)?;
    if !(grid.is_finite() && grid >= 1e-3) {
        return Err(ReplanError::Input {
            name: "dtau_grid",
            value: grid,
            allowed: "a grid >= 0.001 s".into(),
        });
    }
    let finite = |name: &'static str, value: f64| {
        if value.is_finite() {
            Ok(())
        } else {
            Err(ReplanError::Input { name, value, allowed: "a finite number".into() })
        }
    };
    finite("x_target", x_target)?;
    finite("start time", start.time)?;
    finite("jib position", start.x)?;
    finite("jib velocity", start.v)?;
    if start.modes.len() != 2 * p.n_modes + 2 {
        return Err(ReplanError::Input {
            name: "mode state length",
            value: start.modes.len() as f64,
            allowed: format!("2 n_modes + 2 = {}", 2 * p.n_modes + 2),
        });
    }
    for &m in &start.modes {
        finite("mode state", m)?;
    }
    let dv = p.a_max * grid;
    if start.v.abs() > p.v_max + dv {
        return Err(ReplanError::Velocity { v: start.v, v_max: p.v_max, dv });
    }
    Ok(())
}

/// The bound on `N`: stop the jib, cover the distance left like TORB, and two periods
/// of every mode for the cancellation, plus one step per rest condition.
fn step_bound(p: &Params, grid: f64, start: &StartState, x_target: f64, omega: &[f64]) -> (usize, f64) {
    let (a, vm) = (p.a_max, p.v_max);
    let v0 = start.v.abs().min(vm);
    let distance = (x_target - start.x).abs() + v0 * v0 / (2.0 * a);
    let t_move = if distance >= vm * vm / a { distance / vm + vm / a } else { 2.0 * (distance / a).sqrt() };
    let periods: f64 = omega.iter().map(|w| 2.0 * PI / w).sum();
    let t_bound = v0 / a + t_move + 2.0 * periods;
    ((t_bound / grid).ceil() as usize + 2 * p.n_modes + 4, distance)
}

/// The rigid jib's time-optimal move from `(x, v)` to rest at `x_target` within `|a| <= a_max`,
/// `|v| <= v_max` [s], for `|v| <= v_max`: a lower bound on the length of any plan.
fn rigid_time(p: &Params, start: &StartState, x_target: f64) -> f64 {
    let (am, vm) = (p.a_max, p.v_max);
    let v0 = start.v;
    let d = x_target - start.x;
    let stopping = v0 * v0.abs() / (2.0 * am);
    if d == stopping {
        return v0.abs() / am;
    }
    // move in the direction s, w the velocity along it (negative: moving away first)
    let s = (d - stopping).signum();
    let (d, w) = (s * d, s * v0);
    let peak = ((2.0 * am * d + w * w) / 2.0).max(0.0).sqrt();
    if peak <= vm {
        (peak - w) / am + peak / am
    } else {
        let ramps = (2.0 * vm * vm - w * w) / (2.0 * am);
        (vm - w) / am + vm / am + (d - ramps) / vm
    }
}

/// What a re-plan asks for beyond the plant: the grid, optionally robustness, and how often
/// a [`TargetTracker`] corrects a moving plan.
#[derive(Clone, Debug, PartialEq)]
pub struct ReplanSpec {
    /// The sampling grid `Δ` (`dtau_grid`) \[s\].
    pub grid: f64,
    /// Bound the residual over sampled plants (`robust_h`, `robust_a`), or not.
    pub robust: Option<RobustReplan>,
    /// Interval of the tracker's corrections while a plan moves \[s\] (`replan_interval`;
    /// 0: none, only new targets re-plan).
    pub correction: f64,
    /// Limit on the nominal wall wave height |δ| at every grid instant of a plan \[m\]
    /// (`spill_max`; 0: none).
    pub spill_max: f64,
}

/// Default interval of a tracker's corrections \[s\]. On Table 1's nonlinear plant a 1.2 m
/// time-optimal move keeps about 1.1 % of TORB's residual uncorrected, 0.14 % corrected
/// every 2 s and 0.11 % every 1 s; shorter intervals gain nothing more (the drift left is
/// then the model's, after the last correction).
pub const DEFAULT_CORRECTION: f64 = 1.0;

/// Longest correction interval \[s\].
pub const MAX_CORRECTION: f64 = 3600.0;

impl ReplanSpec {
    /// The grid `grid`, not robust, corrected every [`DEFAULT_CORRECTION`].
    pub fn on_grid(grid: f64) -> Self {
        ReplanSpec { grid, robust: None, correction: DEFAULT_CORRECTION, spill_max: 0.0 }
    }

    /// Checks the correction interval and the spill limit (the grid and the robust ranges are
    /// checked by each re-plan).
    pub fn check(&self) -> Result<(), ReplanError> {
        let c = self.correction;
        if !(c == 0.0 || (c.is_finite() && c >= self.grid && c <= MAX_CORRECTION)) {
            return Err(ReplanError::Input {
                name: "replan_interval",
                value: c,
                allowed: format!(
                    "0 (no corrections) or from dtau_grid = {} s to {MAX_CORRECTION} s",
                    self.grid
                ),
            });
        }
        if !(self.spill_max.is_finite() && self.spill_max >= 0.0) {
            return Err(ReplanError::Input {
                name: "spill_max",
                value: self.spill_max,
                allowed: "a wave height limit >= 0 m (0: none)".into(),
            });
        }
        Ok(())
    }
}

/// When the correction after a plan (or an attempt) made at `now` is due \[s\]: `spec.correction`
/// later, while the plan arriving at `arrival` still has a grid step left then; infinite
/// otherwise (no corrections, or the plan about to arrive).
pub fn next_correction(spec: &ReplanSpec, now: f64, arrival: f64) -> f64 {
    let next = now + spec.correction;
    if spec.correction > 0.0 && next <= arrival - spec.grid { next } else { f64::INFINITY }
}

/// A correction of the plan arriving at `arrival` from `start`: the re-plan to the same
/// `x_target`, searched from the steps the plan has left (the tail of a shortest plan is a
/// shortest plan from its states, so its length is within a step of them).
pub fn correction(
    p: &Params,
    spec: &ReplanSpec,
    start: &StartState,
    x_target: f64,
    arrival: f64,
) -> Result<Replan, ReplanError> {
    let left = ((arrival - start.time) / spec.grid - 1e-9).ceil().max(1.0);
    let hint = if left.is_finite() && left < MAX_REPLAN_STEPS as f64 { Some(left as usize) } else { None };
    replan_near(p, spec, start, x_target, hint)
}

/// The sampled plants of a robust re-plan, as the robust command samples them.
#[derive(Clone, Debug, PartialEq)]
pub struct RobustReplan {
    /// Relative depth and cable-length ranges `ε_h`, `ε_a` (plants at `h (1 ± ε_h)`, …).
    pub eps_h: f64,
    pub eps_a: f64,
    /// Samples per range (1 to [`super::robust::MAX_ROBUST_SAMPLES`]).
    pub samples: usize,
    /// The residual (eq. 15) each sampled plant may keep at the arrival, as a fraction of
    /// TORB's over Table 1's `d` on that plant.
    pub tol: f64,
}

/// Re-plans to `x_target` from `start` on the grid `grid`: the shortest feasible number of
/// steps, found by bisection on the feasibility program.
pub fn replan(p: &Params, grid: f64, start: &StartState, x_target: f64) -> Result<Replan, ReplanError> {
    replan_with(p, &ReplanSpec::on_grid(grid), start, x_target)
}

/// [`replan`] with the settings of `spec`. With `spec.robust` every sampled plant, started
/// from the same swing and slosh state, must also end within its residual bound (a second-order
/// cone per sample and mode); the length is searched as without it (assumed monotone: a
/// plant's free vibration after the plan does not grow).
pub fn replan_with(
    p: &Params,
    spec: &ReplanSpec,
    start: &StartState,
    x_target: f64,
) -> Result<Replan, ReplanError> {
    replan_near(p, spec, start, x_target, None)
}

/// [`replan_with`], the search started at `hint` steps when given (a correction's hint is
/// the steps left of the plan it corrects, which is feasible or nearly so): from there it
/// gallops down (or up) in steps of 1, 2, 4… to the other side and bisects, so an exact
/// hint costs two programs. The result is the same shortest length as without a hint.
fn replan_near(
    p: &Params,
    spec: &ReplanSpec,
    start: &StartState,
    x_target: f64,
    hint: Option<usize>,
) -> Result<Replan, ReplanError> {
    let grid = spec.grid;
    if let Some(r) = &spec.robust {
        check_robust(r)?;
    }
    spec.check()?;
    check_inputs(p, grid, start, x_target)?;
    let plant = Plant::new(Equivalent::new(p), ModelKind::Linear);
    let omega = Modal::new(&plant).map_err(DesignError::from)?.natural_frequencies();
    let (n_max, distance) = step_bound(p, grid, start, x_target, &omega);
    if n_max > MAX_REPLAN_STEPS {
        return Err(ReplanError::Steps { distance, v: start.v, steps: n_max, grid, limit: MAX_REPLAN_STEPS });
    }
    let mut planner = Planner::new(p, spec, start, x_target, n_max)?;
    if start.rests_at(x_target) {
        return Ok(planner.finish(0, Vec::new()));
    }
    // No plan is shorter than the rigid jib's time-optimal move (nor than stopping it), so
    // `lo` is infeasible; the search gallops up from there in steps of a quarter of the
    // slowest mode's period, doubling, to a feasible length, then bisects. Feasibility is
    // monotone in N, and n_max bounds the gallop.
    // (a start above v_max, allowed by up to one step's a_max Δ, has no rigid bound here)
    let n_rigid = if start.v.abs() <= p.v_max {
        (rigid_time(p, start, x_target) / grid - 1e-9).ceil() as usize
    } else {
        0
    };
    let n_stop = (start.v.abs() / (p.a_max * (1.0 - LIMIT_MARGIN) * grid) - 1e-9).ceil() as usize;
    let mut lo = n_rigid.max(n_stop).max(1) - 1;
    let slowest = omega.iter().fold(f64::INFINITY, |a, &w| a.min(w));
    let mut stride = ((0.5 * PI / slowest) / grid).ceil().max(1.0) as usize;
    if let Some(h) = hint.filter(|&h| h > lo).map(|h| h.min(n_max)) {
        match planner.solve(h)? {
            Some(mut best) => {
                // down from a feasible hint to an infeasible length (or the lower bound)
                let (mut hi, mut step) = (h, 1);
                while hi - lo > 1 {
                    let m = hi.saturating_sub(step).max(lo + 1);
                    match planner.solve(m)? {
                        Some(a) => (hi, best, step) = (m, a, 2 * step),
                        None => {
                            lo = m;
                            break;
                        }
                    }
                }
                return bisect(&mut planner, lo, hi, best);
            }
            None => (lo, stride) = (h, 1),
        }
    }
    let (hi, best) = loop {
        let m = (lo + stride).min(n_max);
        if let Some(a) = planner.solve(m)? {
            break (m, a);
        }
        if m == n_max {
            let mut robust = spec.robust.as_ref().map_or(String::new(), |r| {
                format!(
                    " and every sampled plant (robust_h = {}, robust_a = {}) within robust_tol = {} % of TORB's residual",
                    r.eps_h,
                    r.eps_a,
                    100.0 * r.tol
                )
            });
            if spec.spill_max > 0.0 {
                robust.push_str(&format!(
                    " and the nominal wave |delta| <= spill_max = {} m at every grid instant",
                    spec.spill_max
                ));
            }
            robust.push_str(planner.undecided.as_deref().unwrap_or(""));
            return Err(ReplanError::NoPlan { steps: n_max, t_max: n_max as f64 * grid, x_target, robust });
        }
        lo = m;
        stride *= 2;
    };
    bisect(&mut planner, lo, hi, best)
}

/// The shortest feasible length between `lo` (infeasible) and `hi` (feasible, its plan `best`).
fn bisect(
    planner: &mut Planner,
    mut lo: usize,
    mut hi: usize,
    mut best: Vec<f64>,
) -> Result<Replan, ReplanError> {
    while hi - lo > 1 {
        let mid = lo + (hi - lo) / 2;
        match planner.solve(mid)? {
            Some(a) => (hi, best) = (mid, a),
            None => lo = mid,
        }
    }
    Ok(planner.finish(hi, best))
}

/// Whether a plan of exactly `steps` grid steps exists (the program [`replan_with`] bisects on).
pub fn feasible(
    p: &Params,
    spec: &ReplanSpec,
    start: &StartState,
    x_target: f64,
    steps: usize,
) -> Result<bool, ReplanError> {
    let grid = spec.grid;
    if let Some(r) = &spec.robust {
        check_robust(r)?;
    }
    spec.check()?;
    check_inputs(p, grid, start, x_target)?;
    if steps > MAX_REPLAN_STEPS {
        return Err(ReplanError::Input {
            name: "steps",
            value: steps as f64,
            allowed: format!("at most {MAX_REPLAN_STEPS}"),
        });
    }
    if steps == 0 {
        return Ok(start.rests_at(x_target));
    }
    let mut planner = Planner::new(p, spec, start, x_target, steps)?;
    Ok(planner.solve(steps)?.is_some())
}

struct Planner<'a> {
    p: &'a Params,
    grid: f64,
    start: &'a StartState,
    x_target: f64,
    maps: Maps,
    /// The sampled plants of a robust re-plan (none otherwise).
    samples: Vec<RobustSample>,
    /// The last length the solver could not decide, as the error's note.
    undecided: Option<String>,
    /// The limit on the nominal |δ| at the grid instants [m] (0: none).
    spill_max: f64,
    solves: usize,
    iterations: u32,
}

impl Maps {
    /// The maps of the linear model of `p` on the grid, from the mode state `s0`.
    fn new(p: &Params, grid: f64, s0: &[f64], n_max: usize) -> Result<Self, ReplanError> {
        let plant = Plant::new(Equivalent::new(p), ModelKind::Linear);
        let omega = Modal::new(&plant).map_err(DesignError::from)?.natural_frequencies();
        let (f, g) = plant.linear_matrices();
        let zoh = Zoh::new(&f, &g, grid);
        let mut columns = Vec::with_capacity(n_max);
        let mut free = Vec::with_capacity(n_max + 1);
        let mut c = zoh.gamma.clone();
        let mut s = DVector::from_column_slice(s0);
        for _ in 0..n_max {
            let next_c = &zoh.phi * &c;
            columns.push(std::mem::replace(&mut c, next_c));
            let next_s = &zoh.phi * &s;
            free.push(std::mem::replace(&mut s, next_s));
        }
        free.push(s);
        let n = p.n_modes;
        let w = |i: usize| omega[i.min(omega.len() - 1)];
        let mut weights = vec![0.0; 2 * n + 2];
        for i in 0..=n {
            let scale = if i == 0 { 1.0 } else { 1.0 / p.level };
            weights[i] = scale;
            weights[n + 1 + i] = scale / w(i);
        }
        Ok(Maps { columns, free, weights, omega })
    }
}

/// A sampled plant of the robust re-plan: its maps and the residual its end state may keep.
struct RobustSample {
    maps: Maps,
    /// `robust_tol` times TORB's residual over Table 1's `d` on this plant (eq. 15).
    bound: f64,
}

impl<'a> Planner<'a> {
    fn new(
        p: &'a Params,
        spec: &ReplanSpec,
        start: &'a StartState,
        x_target: f64,
        n_max: usize,
    ) -> Result<Self, ReplanError> {
        let maps = Maps::new(p, spec.grid, &start.modes, n_max)?;
        let mut samples = Vec::new();
        if let Some(r) = &spec.robust {
            for h in super::robust::range(p.level, r.eps_h, r.samples) {
                for a in super::robust::range(p.cable, r.eps_a, r.samples) {
                    let q = Params { level: h, cable: a, ..p.clone() };
                    let sample = Maps::new(&q, spec.grid, &start.modes, n_max)?;
                    let plant = Plant::new(Equivalent::new(&q), ModelKind::Linear);
                    let torb = super::torb::torb(q.distance, q.v_max, q.a_max)?;
                    let end = super::profile::linear_state_at(
                        &plant,
                        &torb,
                        &vec![0.0; plant.state_len()],
                        torb.duration(),
                    );
                    let bound = r.tol * crate::model::residual_amplitude(&end, &sample.omega, h);
                    samples.push(RobustSample { maps: sample, bound });
                }
            }
        }
        Ok(Planner {
            p,
            grid: spec.grid,
            start,
            x_target,
            maps,
            samples,
            undecided: None,
            spill_max: spec.spill_max,
            solves: 0,
            iterations: 0,
        })
    }

    /// The rest conditions on the amplitudes alone, `E a = e`: every mode, `v_N`, `x_N`.
    fn equalities(&self, m: usize) -> (DMatrix<f64>, DVector<f64>) {
        let dim = self.maps.weights.len();
        let (dt, v0) = (self.grid, self.start.v);
        let mut e = DMatrix::zeros(dim + 2, m);
        let mut rhs = DVector::zeros(dim + 2);
        for r in 0..dim {
            let w = self.maps.weights[r];
            for k in 0..m {
                e[(r, k)] = w * self.maps.columns[m - 1 - k][r];
            }
            rhs[r] = -w * self.maps.free[m][r];
        }
        for k in 0..m {
            e[(dim, k)] = 1.0;
            // x_N = x_0 + N Δ v_0 + Σ Δ² (N − k − ½) a_k, divided by Δ²
            e[(dim + 1, k)] = m as f64 - k as f64 - 0.5;
        }
        rhs[dim] = -v0 / dt;
        rhs[dim + 1] = (self.x_target - self.start.x - m as f64 * dt * v0) / (dt * dt);
        (e, rhs)
    }

    /// Solves the feasibility program of `m` steps: the amplitudes, or `None` if infeasible.
    fn solve(&mut self, m: usize) -> Result<Option<Vec<f64>>, ReplanError> {
        let (dt, v0) = (self.grid, self.start.v);
        let a_lim = self.p.a_max * (1.0 - LIMIT_MARGIN);
        let v_lim = self.p.v_max * (1.0 - LIMIT_MARGIN);
        let (e, e_rhs) = self.equalities(m);
        // variables [v_1..v_m, s_{j,i}]: the grid velocities (s: mode i's residual on sample j);
        // each amplitude is a difference, a_k = (v_{k+1} − v_k)/Δ with v_0 the start's
        let modes = self.p.n_modes + 1;
        let vars = m + self.samples.len() * modes;
        let s_col = |j: usize, i: usize| m + j * modes + i;
        // a row Σ_k c_k a_k = Σ_j (c_{j−1} − c_j)/Δ v_j − c_0 v_0/Δ (c_m = 0): the entries on
        // v, and the constant, which moves to the right-hand side
        let on_v = |c: &dyn Fn(usize) -> f64| {
            let entries: Vec<(usize, f64)> = (1..=m)
                .map(|j| {
                    let next = if j < m { c(j) } else { 0.0 };
                    (j - 1, (c(j - 1) - next) / dt)
                })
                .collect();
            (entries, -c(0) * v0 / dt)
        };
        let (mut rows, mut cols, mut vals, mut b) = (Vec::new(), Vec::new(), Vec::new(), Vec::new());
        let mut push = |entries: &[(usize, f64)], rhs: f64, b: &mut Vec<f64>| {
            let r = b.len();
            for &(c, v) in entries {
                if v != 0.0 {
                    rows.push(r);
                    cols.push(c);
                    vals.push(v);
                }
            }
            b.push(rhs);
        };
        // zero cone: the mode rest conditions and x_N, then v_N = 0
        let dim = self.maps.weights.len();
        for r in (0..dim).chain([dim + 1]) {
            let (entries, constant) = on_v(&|k| e[(r, k)]);
            push(&entries, e_rhs[r] - constant, &mut b);
        }
        push(&[(m - 1, 1.0)], 0.0, &mut b);
        let zeros = b.len();
        for k in 0..m {
            // ±(v_{k+1} − v_k)/Δ <= a_max, the start's v_0 on the right for k = 0
            for sign in [1.0, -1.0] {
                if k == 0 {
                    push(&[(0, sign / dt)], a_lim + sign * v0 / dt, &mut b);
                } else {
                    push(&[(k, sign / dt), (k - 1, -sign / dt)], a_lim, &mut b);
                }
            }
            push(&[(k, 1.0)], v_lim, &mut b);
            push(&[(k, -1.0)], v_lim, &mut b);
        }
        if self.spill_max > 0.0 {
            // |δ_k| <= spill_max at every grid instant k = 1..m, δ_k = Σ_i q_i of the mode state
            // Φ^k s_0 + Σ_{j<k} Φ^{k−1−j} Γ a_j (q_i: rows 1..=n of the state)
            let n = self.p.n_modes;
            let wave = |v: &DVector<f64>| v.rows(1, n).sum();
            for k in 1..=m {
                let free = wave(&self.maps.free[k]);
                let (entries, constant) =
                    on_v(&|j| if j < k { wave(&self.maps.columns[k - 1 - j]) } else { 0.0 });
                let entries: Vec<(usize, f64)> = entries.into_iter().filter(|e| e.0 < k).collect();
                for sign in [1.0, -1.0] {
                    let signed: Vec<(usize, f64)> = entries.iter().map(|&(c, v)| (c, sign * v)).collect();
                    push(&signed, self.spill_max - sign * (free + constant), &mut b);
                }
            }
        }
        for (j, sample) in self.samples.iter().enumerate() {
            // Σ_i s_{j,i} <= bound_j: eq. (15) on sample j within robust_tol of TORB's there
            let entries: Vec<(usize, f64)> = (0..modes).map(|i| (s_col(j, i), 1.0)).collect();
            push(&entries, sample.bound, &mut b);
        }
        let nonneg = b.len() - zeros;
        // second-order cones: s_{j,i} >= ‖(weighted position, weighted velocity)‖ of mode i
        // at the end of sample j, whose end state is Φ_j^m s_0 + Σ_k Φ_j^{m−1−k} Γ_j a_k
        let n = self.p.n_modes;
        for (j, sample) in self.samples.iter().enumerate() {
            for i in 0..modes {
                push(&[(s_col(j, i), -1.0)], 0.0, &mut b);
                for r in [i, n + 1 + i] {
                    let w = sample.maps.weights[r];
                    let (entries, constant) = on_v(&|k| -w * sample.maps.columns[m - 1 - k][r]);
                    push(&entries, w * sample.maps.free[m][r] - constant, &mut b);
                }
            }
        }
        let a = CscMatrix::new_from_triplets(b.len(), vars, rows, cols, vals);
        let q = vec![0.0; vars];
        let empty = CscMatrix::new_from_triplets(vars, vars, vec![], vec![], vec![]);
        let mut cones = vec![SupportedConeT::ZeroConeT(zeros), SupportedConeT::NonnegativeConeT(nonneg)];
        cones.extend(std::iter::repeat_n(SupportedConeT::SecondOrderConeT(3), self.samples.len() * modes));
        // No iterative refinement of the KKT solves: the solution is projected exactly onto
        // the rest conditions below and checked against the limits, so the interior point's
        // own accuracy only has to decide feasibility (it halves the time of a re-plan).
        let settings = DefaultSettings {
            verbose: false,
            max_iter: 200,
            iterative_refinement_enable: false,
            ..DefaultSettings::default()
        };
        let mut solver = DefaultSolver::new(&empty, &q, &a, &b, &cones, settings)
            .map_err(|e| ReplanError::Solver { status: format!("{e:?}"), steps: m })?;
        solver.solve();
        self.solves += 1;
        self.iterations += solver.solution.iterations;
        match solver.solution.status {
            SolverStatus::Solved | SolverStatus::AlmostSolved => {}
            SolverStatus::PrimalInfeasible | SolverStatus::AlmostPrimalInfeasible => return Ok(None),
            // a length the solver cannot decide (near infeasible, badly scaled) is taken as
            // infeasible: the search goes on to longer plans, and the error names it if none is found
            status => {
                self.undecided = Some(format!(" (the solver stopped with {status:?} at N = {m})"));
                return Ok(None);
            }
        }
        // project onto the rest conditions exactly (least-norm correction)
        let v = &solver.solution.x[..m];
        let mut x = DVector::from_fn(m, |k, _| (v[k] - if k == 0 { v0 } else { v[k - 1] }) / dt);
        let defect = &e * &x - &e_rhs;
        if let Ok(fix) = e.svd(true, true).solve(&defect, 1e-14) {
            x -= fix;
        }
        // the margin absorbs the correction; anything beyond it is not a plan within the limits
        let mut v = v0;
        for &ak in x.iter() {
            v += dt * ak;
            if ak.abs() > self.p.a_max || v.abs() > self.p.v_max * (1.0 + 1e-12) {
                return Ok(None);
            }
        }
        Ok(Some(x.as_slice().to_vec()))
    }

    fn finish(&self, steps: usize, amplitudes: Vec<f64>) -> Replan {
        let command = Command::from_pieces(
            amplitudes.iter().map(|&a| (self.grid, Shape::Const(a))),
            steps as f64 * self.grid,
        );
        Replan {
            start: self.start.clone(),
            x_target: self.x_target,
            steps,
            grid: self.grid,
            amplitudes,
            command,
            solves: self.solves,
            iterations: self.iterations,
        }
    }
}
