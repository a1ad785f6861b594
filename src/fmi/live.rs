//! The FMU's live commands, driven by an input that changes while the load moves:
//! `command = target` (re-plan to rest at `x_target` whenever it changes) and
//! `command = joystick` (the speed demand `v_demand` shaped sample by sample). The planning
//! and the shaping are the core's (`command::replan`, `command::joystick`); this file steps
//! the simulation's held input through their piecewise-constant accelerations.
//!
//! Both drive the jib through the simulation's held input (as `command = external` does):
//! within a communication step the input is set to each constant piece in turn and the plant
//! integrated to its end, so a second unit that holds the reported `u_acc` over the same
//! steps (its `u_acc_ext`) integrates the same pieces. Switch times that fall within
//! [`slack`] of a communication point (`k h` against a plan's grid `t_0 + j Δ` differ by
//! rounding) are taken at that point, and `u_acc` reports the piece that starts there.
//!
//! Target: a re-plan starts from the instance's own state at the communication point (jib
//! position and velocity from the command in force, swing and slosh from the simulated plant)
//! and replaces the plan in force. A target that cannot be re-planned leaves the plan in force
//! and is not tried again until `x_target` changes once more (a warning says why). A change
//! within [`TARGET_RESOLUTION`] (relative) of the last target tried is none.
//!
//! Joystick: the shaper's sample `k` covers `[k Δ, (k + 1) Δ)` with `Δ = dtau_grid` (the
//! grid of the re-plans, and the library's live sample step by default). Its demand is the
//! `v_demand` held over the communication step that reaches `k Δ` (sample 0: the value at
//! initialization), so the sample is pushed as soon as the step lands on its start and the
//! acceleration over the coming step is known when the step returns.

use super::error::FmuError;
use crate::command::{
    LiveShaper, LiveShaperState, MAX_REPLAN_STEPS, ReplanError, ReplanSpec, ShaperKind, StartState,
    correction, next_correction, replan_with,
};
use crate::model::Params;
use crate::sim::Simulation;
use serde::{Deserialize, Serialize};

/// Most values a live command keeps between steps: the amplitudes of a re-plan (at most
/// [`MAX_REPLAN_STEPS`]), or the ramp history of a live shaper (refused above it).
pub const MAX_LIVE_VALUES: usize = MAX_REPLAN_STEPS;

/// A change of `x_target` by at most this, relative to `max(1, |x_target|)`, is no change:
/// an importer that interpolates a piecewise-constant input (FMPy's `--input-file`) hands
/// over the same target a few rounding errors apart, and each would re-plan.
pub const TARGET_RESOLUTION: f64 = 1e-12;

/// Time within which a switch counts as at a communication point \[s\], at time `t`.
pub fn slack(t: f64) -> f64 {
    1e-9 * t.abs().max(1.0)
}

/// The plan in force of `command = target`: `amplitudes[k]` over
/// `[start + k grid, start + (k + 1) grid)` (times since the start time), at rest at `x_target` after.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct TargetPlan {
    pub start: f64,
    pub grid: f64,
    pub amplitudes: Vec<f64>,
    pub x_target: f64,
}

impl TargetPlan {
    /// The planned arrival at rest \[s since the start time\].
    pub fn arrival(&self) -> f64 {
        self.start + self.amplitudes.len() as f64 * self.grid
    }

    /// The piece in force from `t` on (its right limit): its acceleration and its end
    /// (infinite after the arrival).
    fn piece_at(&self, t: f64) -> (f64, f64) {
        let k = ((t - self.start + slack(t)) / self.grid).floor().max(0.0);
        match self.amplitudes.get(k as usize) {
            Some(&a) if k < self.amplitudes.len() as f64 => (a, self.start + (k + 1.0) * self.grid),
            _ => (0.0, f64::INFINITY),
        }
    }
}

/// `command = target`.
#[derive(Clone, Debug, PartialEq)]
pub struct Target {
    params: Params,
    spec: ReplanSpec,
    pub plan: TargetPlan,
    /// Successful re-plans to a new target.
    pub replans: u64,
    /// The last `x_target` a re-plan was tried for (successful or not).
    pub tried: f64,
    /// When the next correction is due \[s since the start time\] (infinite: none).
    pub next_correction: f64,
    /// Successful corrections (re-plans to the same target).
    pub corrections: u64,
}

/// `command = joystick`.
#[derive(Clone, Debug, PartialEq)]
pub struct Joystick {
    pub shaper: LiveShaper,
}

/// A live command.
#[derive(Clone, Debug, PartialEq)]
pub enum Live {
    Target(Target),
    Joystick(Joystick),
}

/// What a live command carries from step to step, for an FMU state.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub enum LiveState {
    Target { plan: TargetPlan, replans: u64, tried: f64, next_correction: f64, corrections: u64 },
    Joystick(LiveShaperState),
}

impl Target {
    /// The tracker of `p` with the re-plans of `spec` (its grid, robustness, spill limit, and
    /// the interval of the corrections of a moving plan), at rest at the start, with nothing
    /// planned yet.
    pub fn new(params: &Params, spec: ReplanSpec) -> Result<Target, FmuError> {
        spec.check().map_err(|e| match e {
            ReplanError::Input { name, value, allowed } => FmuError::setting(name, value, allowed),
            other => FmuError::setting("replan_interval", spec.correction, other.to_string()),
        })?;
        Ok(Target {
            params: params.clone(),
            plan: TargetPlan { start: 0.0, grid: spec.grid, amplitudes: Vec::new(), x_target: 0.0 },
            spec,
            replans: 0,
            tried: 0.0,
            next_correction: f64::INFINITY,
            corrections: 0,
        })
    }

    /// The next correction after a plan or an attempt at `now` (the core's rule).
    fn schedule(&mut self, now: f64) {
        self.next_correction = next_correction(&self.spec, now, self.plan.arrival());
    }

    /// Corrects the moving plan if a correction is due at the simulation's time: a re-plan to
    /// the same target from the state now, which the plant (nonlinear, or not the design
    /// model) has drifted to. A failure keeps the plan in force and is returned; the next
    /// correction is due an interval later either way.
    pub fn correct(&mut self, sim: &Simulation) -> Option<String> {
        let t = sim.time();
        if t < self.next_correction - slack(t) {
            return None;
        }
        let x_target = self.plan.x_target;
        match self.plan_from(sim, x_target, true) {
            Ok(()) => {
                self.corrections += 1;
                None
            }
            Err(e) => {
                self.schedule(t);
                Some(format!(
                    "the correction of the plan to x_target_used = {x_target} m at t = {t} s (since the \
                     start time) failed: {e}; the plan in force stays"
                ))
            }
        }
    }

    /// Re-plans to `x_target` from the simulation's state now if it differs from the last
    /// target tried; returns why not when the re-plan failed (the plan in force stays).
    pub fn retarget(&mut self, sim: &Simulation, x_target: f64, first: bool) -> Option<String> {
        if !first && (x_target - self.tried).abs() <= TARGET_RESOLUTION * x_target.abs().max(1.0) {
            return None;
        }
        self.tried = x_target;
        let result = self.plan_from(sim, x_target, false);
        result.err().map(|e| {
            self.schedule(sim.time());
            self.refused(sim.time(), x_target, &e)
        })
    }

    /// The plan at initialization: a parameter the re-plan refuses (a robust range, the grid)
    /// is an error of the parameters; any other failure keeps the jib at rest and is a warning.
    pub fn first_plan(&mut self, sim: &Simulation, x_target: f64) -> Result<Option<String>, FmuError> {
        self.tried = x_target;
        match self.plan_from(sim, x_target, false) {
            Ok(()) => Ok(None),
            Err(ReplanError::Design(e)) => Err(e.into()),
            Err(ReplanError::Input { name: "dtau_grid", value, allowed }) => {
                Err(FmuError::setting("dtau_grid", value, allowed))
            }
            Err(e) => Ok(Some(self.refused(sim.time(), x_target, &e))),
        }
    }

    /// A plan to `x_target` from the simulation's state now: a correction of the plan in
    /// force (counted apart, searched from its steps left) or a re-plan.
    fn plan_from(&mut self, sim: &Simulation, x_target: f64, corrects: bool) -> Result<(), ReplanError> {
        let t = sim.time();
        let (_, v, x) = sim.jib();
        let start = StartState { time: t, x, v, modes: sim.state().to_vec() };
        let r = if corrects {
            correction(&self.params, &self.spec, &start, x_target, self.plan.arrival())?
        } else {
            replan_with(&self.params, &self.spec, &start, x_target)?
        };
        self.plan = TargetPlan { start: t, grid: r.grid, amplitudes: r.amplitudes, x_target };
        if !corrects {
            self.replans += 1;
        }
        self.schedule(t);
        Ok(())
    }

    fn refused(&self, t: f64, x_target: f64, e: &ReplanError) -> String {
        format!(
            "x_target = {x_target} m at t = {t} s (since the start time) was not re-planned: {e}; \
             the plan to x_target_used = {} m stays in force",
            self.plan.x_target
        )
    }

    /// The acceleration of the plan in force from `t` on.
    pub fn plan_accel(&self, t: f64) -> f64 {
        self.plan.piece_at(t).0
    }
}

impl Joystick {
    /// The live shaper `kind` on the coupled modes of `p`, on samples of `dt`, its first
    /// sample pushed with `v_demand`.
    pub fn new(
        p: &Params,
        kind: ShaperKind,
        v_tol: f64,
        dt: f64,
        v_demand: f64,
    ) -> Result<Joystick, FmuError> {
        let mut shaper = LiveShaper::for_plant(p, kind, v_tol, dt)?;
        if shaper.history_len() > MAX_LIVE_VALUES {
            return Err(FmuError::setting(
                "dtau_grid",
                dt,
                format!(
                    "a sample step of at least {:.3e} s: live_shaper lasts {} s, and a live shaper keeps \
                     at most {MAX_LIVE_VALUES} samples of history",
                    shaper.shaper().duration() / (MAX_LIVE_VALUES - 3) as f64,
                    shaper.shaper().duration()
                ),
            ));
        }
        shaper.push(v_demand);
        Ok(Joystick { shaper })
    }

    /// The piece in force from `t` on within the last sample pushed: its acceleration and end.
    fn piece_at(&self, t: f64) -> (f64, f64) {
        let dt = self.shaper.dt();
        let k = self.shaper.samples().saturating_sub(1) as f64;
        let pieces = self.shaper.pieces();
        let mut end = k * dt;
        for (i, &(d, a)) in pieces.iter().enumerate() {
            end = if i + 1 == pieces.len() { (k + 1.0) * dt } else { end + d };
            if end > t + slack(t) {
                return (a, end);
            }
        }
        (0.0, (k + 1.0) * dt)
    }

    /// Pushes the next sample with `v_demand` when `t` is at the end of the last one.
    fn sample_at(&mut self, t: f64, v_demand: f64) {
        let end = self.shaper.samples() as f64 * self.shaper.dt();
        if t >= end - slack(t) {
            self.shaper.push(v_demand);
        }
    }
}

impl Live {
    /// The acceleration in force from `t` on (the right limit at a switch).
    pub fn accel(&self, t: f64) -> f64 {
        match self {
            Live::Target(g) => g.plan.piece_at(t).0,
            Live::Joystick(j) => j.piece_at(t).0,
        }
    }

    /// Whether the jib still moves at `t`: before the planned arrival, or while the shaper's
    /// ramp or delayed accelerations are not all zero.
    pub fn moving(&self, t: f64) -> bool {
        match self {
            Live::Target(g) => t < g.plan.arrival() - slack(t),
            Live::Joystick(j) => j.shaper.moving(),
        }
    }

    /// Integrates `sim` to `t_end` through the pieces of the live command, `v_demand` the
    /// joystick's demand held over the step. Allocates nothing.
    pub fn advance(&mut self, sim: &mut Simulation, t_end: f64, v_demand: f64) -> Result<(), FmuError> {
        loop {
            let t = sim.time();
            if t >= t_end - slack(t_end) {
                return Ok(());
            }
            let (a, end) = match self {
                Live::Target(g) => g.plan.piece_at(t),
                Live::Joystick(j) => j.piece_at(t),
            };
            let stop = if end < t_end - slack(t_end) { end } else { t_end };
            sim.set_hold(a);
            sim.advance_to(stop)?;
            if let Live::Joystick(j) = self {
                j.sample_at(stop, v_demand);
            }
        }
    }

    /// The state to save.
    pub fn state(&self) -> LiveState {
        match self {
            Live::Target(g) => LiveState::Target {
                plan: g.plan.clone(),
                replans: g.replans,
                tried: g.tried,
                next_correction: g.next_correction,
                corrections: g.corrections,
            },
            Live::Joystick(j) => LiveState::Joystick(j.shaper.state()),
        }
    }

    /// Restores a saved state at simulation time `t` (since the start time), checked as a
    /// step could have produced it; on an error nothing changes.
    pub fn restore(&mut self, s: &LiveState, t: f64) -> Result<(), String> {
        match (self, s) {
            (Live::Target(g), LiveState::Target { plan, replans, tried, next_correction, corrections }) => {
                let a_max = g.params.a_max * (1.0 + 1e-9);
                let ok = plan.amplitudes.len() <= MAX_REPLAN_STEPS
                    && plan.amplitudes.iter().all(|a| a.is_finite() && a.abs() <= a_max)
                    && plan.grid.to_bits() == g.spec.grid.to_bits()
                    && plan.start.is_finite()
                    && (0.0..=t + slack(t)).contains(&plan.start)
                    && plan.x_target.is_finite()
                    && tried.is_finite()
                    && (*next_correction == f64::INFINITY
                        || (next_correction.is_finite() && *next_correction <= plan.arrival()));
                if !ok {
                    return Err(format!(
                        "the target plan (start {} s, grid {} s, {} steps, x_target {} m, last tried {} m) \
                         is not one a re-plan makes: at most {MAX_REPLAN_STEPS} steps within a_max on \
                         dtau_grid = {} s, started by now, all finite, its next correction before its arrival",
                        plan.start,
                        plan.grid,
                        plan.amplitudes.len(),
                        plan.x_target,
                        tried,
                        g.spec.grid
                    ));
                }
                g.plan = plan.clone();
                g.replans = *replans;
                g.tried = *tried;
                g.next_correction = *next_correction;
                g.corrections = *corrections;
                Ok(())
            }
            (Live::Joystick(j), LiveState::Joystick(state)) => {
                // sample k is pushed when the run reaches k Δ: at t, samples ⌊t/Δ⌋ + 1
                let dt = j.shaper.dt();
                let expected = ((t + slack(t)) / dt).floor() + 1.0;
                if state.samples as f64 != expected {
                    return Err(format!(
                        "the live shaper has pushed {} samples, at t = {t} s on samples of {dt} s it has {expected}",
                        state.samples
                    ));
                }
                j.shaper.restore(state)
            }
            _ => Err("the state was saved with another live command (target or joystick)".into()),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn plan() -> TargetPlan {
        TargetPlan { start: 0.25, grid: 0.01, amplitudes: vec![0.9, -0.3, 0.0, -0.9], x_target: 0.0 }
    }

    #[test]
    fn the_piece_in_force_is_the_right_limit_within_rounding_of_a_switch() {
        let p = plan();
        for (k, &a) in p.amplitudes.iter().enumerate() {
            let switch = p.start + k as f64 * p.grid;
            // a communication point k h a rounding error before or after the grid point
            for t in [switch - 1e-12, switch, switch + 1e-12, switch + 0.5 * p.grid] {
                let (got, end) = p.piece_at(t);
                assert_eq!(got, a, "k = {k}, t = {t}");
                assert!((end - (switch + p.grid)).abs() < 1e-15, "k = {k}: end {end}");
            }
        }
        assert_eq!(p.piece_at(p.arrival() - 1e-12), (0.0, f64::INFINITY));
        assert_eq!(p.arrival(), 0.25 + 4.0 * 0.01);
    }

    #[test]
    fn a_saved_target_plan_is_checked_before_it_is_used() {
        let p = Params::default();
        let mut live = Live::Target(Target::new(&p, ReplanSpec::on_grid(0.01)).unwrap());
        let good =
            LiveState::Target { plan: plan(), replans: 3, tried: 0.0, next_correction: 0.26, corrections: 1 };
        assert!(live.restore(&good, 1.0).is_ok());
        let mut too_fast = plan();
        too_fast.amplitudes[1] = 2.0 * p.a_max;
        let later = plan();
        let mut grid = plan();
        grid.grid = 0.02;
        for bad in [too_fast, TargetPlan { start: 2.0, ..later }, grid] {
            let state = LiveState::Target {
                plan: bad,
                replans: 1,
                tried: 0.0,
                next_correction: f64::INFINITY,
                corrections: 0,
            };
            let e = live.restore(&state, 1.0).unwrap_err();
            assert!(e.contains("not one a re-plan makes"), "{e}");
        }
        assert_eq!(live.state(), good);
        let late =
            LiveState::Target { plan: plan(), replans: 3, tried: 0.0, next_correction: 1.0, corrections: 1 };
        assert!(live.restore(&late, 1.0).is_err(), "a correction due after the arrival");
        assert!(
            Target::new(&p, ReplanSpec { correction: -1.0, ..ReplanSpec::on_grid(0.01) })
                .unwrap_err()
                .to_string()
                .contains("replan_interval")
        );
        let e = live.restore(
            &LiveState::Joystick(LiveShaperState {
                history: vec![],
                samples: 0,
                v_ramp: 0.0,
                v_jib: 0.0,
                pieces: vec![],
            }),
            1.0,
        );
        assert!(e.unwrap_err().contains("another live command"));
    }

    #[test]
    fn a_saved_shaper_must_have_pushed_the_samples_of_its_time() {
        let p = Params::default();
        let j = Joystick::new(&p, ShaperKind::Zvd, 0.05, 0.01, 0.2).unwrap();
        let mut live = Live::Joystick(j);
        let state = live.state();
        // one sample pushed: the state of t in [0, 0.01)
        assert!(live.restore(&state, 0.005).is_ok());
        let e = live.restore(&state, 0.5).unwrap_err();
        assert!(e.contains("pushed 1 samples") && e.contains("51"), "{e}");
    }
}
