//! From parameters to a ready command: which command, which design model,
//! which step length. This is what the FMU, the CLI and the scripts call.
//!
//! Besides TORB and the MSIC, the planner builds the paper's comparison
//! commands (the smooth sine fit, eq. 12; ZVMM, eq. 13; TO ZV, eq. 14) and the
//! standard shapers applied to TORB, and the robust spill-limited command
//! (a cone program over sampled plants, `robust_*` settings). The shapers and TO ZV are designed on the
//! coupled modes of the linear design model (`ω = |λ|`, `ζ = −Re λ/|λ|`, swing
//! mode first): all `n_design + 1` of them, or the `shaper_modes` lowest.

use super::auto::AutoDesign;
use super::bang_bang::{ToZv, bang_bang_rest_to_rest, to_zv_any_distance};
use super::catalog::CommandKind;
use super::error::DesignError;
use super::impulses::{Impulses, Mode};
use super::maneuver::{Decel, StepStage, rest_to_rest_with};
use super::msic::{Limits, MsicDesigner};
use super::profile::{Command, Shape};
use super::robust::{RobustDesign, RobustSpec, robust};
use super::shapers::{multi_mode_shaper, shaped_torb};
use super::sine::{MAX_SINE_TERMS, SineFit, fit_sines, sine_rest_to_rest, speed_limited};
use super::torb::{torb, torb_stage_for};
use super::zvmm::zvmm;
use crate::model::{Equivalent, MAX_MODES, Modal, ModelKind, Params, Plant};
use serde::{Deserialize, Serialize};

/// How to design the command; `None`/0 fields mean "same as the plant".
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct DesignSpec {
    pub command: CommandKind,
    /// Modes of the design model (0: the plant's `n_modes`).
    pub n_design: usize,
    /// Liquid level the command is designed for \[m\] (0: the plant's `h`).
    pub h_design: f64,
    /// Cable length the command is designed for \[m\] (0: the plant's `a`).
    pub a_design: f64,
    /// Step length \[s\] (0: the smallest feasible on `dtau_grid`).
    pub dtau: f64,
    /// Grid of the step-length scan \[s\].
    pub dtau_grid: f64,
    pub decel: Decel,
    /// Cancel the plant's initial state as well (re-planning, MODEL.md §4; MSIC and sine only).
    pub replan: bool,
    /// Sine command: number of terms `M` (default 6).
    pub sine_terms: usize,
    /// Sine command: modes of the MSIC it is fitted to (default 30; the design model's
    /// `h_design`, `a_design` apply).
    pub sine_n: usize,
    /// Sine command: step length of that MSIC \[s\] (default 0.03).
    pub sine_dtau: f64,
    /// EI and 2-hump EI: vibration tolerance `v_tol` [-] (default 0.05).
    pub v_tol: f64,
    /// ZVMM, TO ZV and the standard shapers: how many coupled modes, lowest first, the
    /// command cancels (0, the default: all `n_design + 1`).
    pub shaper_modes: usize,
    /// Robust command: relative depth range `ε_h` of the sampled plants (default 0.3).
    pub robust_h: f64,
    /// Robust command: relative cable-length range `ε_a` (default 0).
    pub robust_a: f64,
    /// Robust command: samples per range (default 7).
    pub robust_samples: usize,
    /// Robust command: worst-case residual the fastest search allows, fraction of TORB's
    /// (default 0.05).
    pub robust_tol: f64,
    /// Robust command: spill limit on the nominal `|δ|` \[m\] (0, the default: none).
    pub spill_max: f64,
    /// Robust command: acceleration stage length \[s\] (0, the default: the shortest within
    /// `robust_tol`). Its step is `dtau_grid`.
    pub t_a_target: f64,
}

impl Default for DesignSpec {
    fn default() -> Self {
        DesignSpec {
            command: CommandKind::Msic,
            n_design: 0,
            h_design: 0.0,
            a_design: 0.0,
            dtau: 0.0,
            dtau_grid: 0.01,
            decel: Decel::Negated,
            replan: false,
            sine_terms: 6,
            sine_n: 30,
            sine_dtau: 0.03,
            v_tol: 0.05,
            shaper_modes: 0,
            robust_h: 0.3,
            robust_a: 0.0,
            robust_samples: 7,
            robust_tol: 0.05,
            spill_max: 0.0,
            t_a_target: 0.0,
        }
    }
}

/// A designed command and what the design found.
#[derive(Clone, Debug, PartialEq)]
pub struct Plan {
    pub command: Command,
    /// Step length used \[s\]: the MSIC's `Δτ`, `v_f/a_max` for TORB, the fitted MSIC's `Δτ`
    /// for the sine command; 0 for the shaped commands and TO ZV (no equal steps).
    pub dtau: f64,
    /// Acceleration-stage step amplitudes [m/s²]: the MSIC's, `[a_max]` for TORB, the
    /// fitted MSIC's for the sine command; empty for the shaped commands and TO ZV.
    pub amplitudes: Vec<f64>,
}

impl Plan {
    /// The cruise velocity `v_f` [m/s]: the jib's velocity at the end of the acceleration
    /// stage (`v_max`, or lower when the stages at `v_max` would cover more than `d`; a short
    /// TORB's peak `√(d a_max)`).
    pub fn cruise_velocity(&self) -> f64 {
        self.command.kinematics(self.command.accel_end()).0
    }
}

/// A plan and what else its design found ([`plan_detailed`]).
#[derive(Clone, Debug, PartialEq)]
pub struct DetailedPlan {
    pub plan: Plan,
    pub detail: PlanDetail,
}

/// The design's findings beyond the step amplitudes (see [`plan_detailed`]).
#[derive(Clone, Debug, PartialEq)]
pub enum PlanDetail {
    /// TORB and MSIC: `dtau` and `amplitudes` say it all.
    Steps,
    /// The sine command: the fit (its terms, misfit, final velocity); the MSIC steps it
    /// was fitted to are the plan's `dtau` and `amplitudes`.
    Sine(SineFit),
    /// ZVMM or a standard shaper convolved with TORB: the impulse sequence (`Σ A_k = 1`)
    /// and the coupled modes it was designed for.
    Shaper { impulses: Impulses, modes: Vec<Mode> },
    /// TO ZV: the bang–bang stage and the Newton search counts; `modes` as for a shaper.
    BangBang { design: ToZv, modes: Vec<Mode> },
    /// The robust command: worst case over the sampled plants, solve counts and times.
    Robust(RobustDesign),
    /// `command = auto`: the command chosen, its worst case, its own findings and every
    /// candidate tried.
    Auto(AutoDesign),
}

impl PlanDetail {
    /// The findings of the command that was designed: `auto`'s chosen command's, else these.
    pub fn own(&self) -> &PlanDetail {
        match self {
            PlanDetail::Auto(a) => &a.detail,
            d => d,
        }
    }

    /// The command that was designed for a request of `asked`: `auto`'s choice, else `asked`.
    pub fn command_used(&self, asked: CommandKind) -> CommandKind {
        match self {
            PlanDetail::Auto(a) => a.chosen,
            _ => asked,
        }
    }

    /// The worst residual over the sampled plants [% of TORB's] of the robust command and of
    /// `auto`'s choice; `None` for a command designed on the one plant.
    pub fn worst_percent(&self) -> Option<f64> {
        match self {
            PlanDetail::Robust(r) => Some(r.worst_percent),
            PlanDetail::Auto(a) => Some(a.worst_percent),
            PlanDetail::Steps
            | PlanDetail::Sine(_)
            | PlanDetail::Shaper { .. }
            | PlanDetail::BangBang { .. } => None,
        }
    }
}

impl DesignSpec {
    /// The parameters of the design model for the plant `p`.
    pub fn design_params(&self, p: &Params) -> Params {
        let or = |x: f64, d: f64| if x == 0.0 { d } else { x };
        Params {
            n_modes: if self.n_design == 0 { p.n_modes } else { self.n_design },
            level: or(self.h_design, p.level),
            cable: or(self.a_design, p.cable),
            ..p.clone()
        }
    }

    fn validate(&self) -> Result<(), DesignError> {
        if !(self.dtau.is_finite() && self.dtau >= 0.0) {
            return Err(DesignError::setting(
                "dtau",
                self.dtau,
                "a finite step length >= 0 s (0: smallest feasible)",
            ));
        }
        if !(self.dtau_grid.is_finite() && self.dtau_grid > 0.0) {
            return Err(DesignError::setting("dtau_grid", self.dtau_grid, "a finite grid step > 0 s"));
        }
        for (name, v) in [("h_design", self.h_design), ("a_design", self.a_design)] {
            if !(v.is_finite() && v >= 0.0) {
                return Err(DesignError::setting(name, v, "a finite length >= 0 m (0: the plant's)"));
            }
        }
        // TORB, the unshaped reference, ignores the initial state; the others re-plan if
        // their catalogue entry reads `replan`
        let replans = self.command.entry().replans || self.command == CommandKind::Torb;
        if self.replan && !replans {
            return Err(DesignError::setting(
                "replan",
                1.0,
                format!(
                    "false for the {} command: only msic and sine re-plan from the initial state",
                    self.command.name()
                ),
            ));
        }
        Ok(())
    }

    /// The robust command's settings (its step is `dtau_grid`).
    pub fn robust_spec(&self) -> RobustSpec {
        RobustSpec {
            eps_h: self.robust_h,
            eps_a: self.robust_a,
            samples: self.robust_samples,
            spill_max: self.spill_max,
            t_a_target: self.t_a_target,
            tol: self.robust_tol,
            grid: self.dtau_grid,
            decel: self.decel,
        }
    }

    /// The coupled modes of `design` the shaped commands cancel (`shaper_modes`).
    fn modes(&self, design: &Plant) -> Result<Vec<Mode>, DesignError> {
        let all = Mode::coupled(&Modal::new(design)?);
        match self.shaper_modes {
            0 => Ok(all),
            k if k <= all.len() => Ok(all[..k].to_vec()),
            k => Err(DesignError::setting(
                "shaper_modes",
                k as f64,
                format!("0 (all) or at most the design model's {} coupled modes (n_design + 1)", all.len()),
            )),
        }
    }
}

/// The design parameters checked, with errors naming the design settings.
fn checked_design(dp: Params) -> Result<Params, DesignError> {
    // The design model differs from the plant only in these three: name the setting.
    dp.validate().map_err(|mut e| {
        e.name = match e.name {
            "h" => "h_design",
            "a" => "a_design",
            "n_modes" => "n_design",
            other => other,
        };
        e
    })?;
    Ok(dp)
}

/// Designs the command `spec` asks for on the plant `p` whose initial state is `x0`
/// (`[θ, q_1..q_n, θ̇, q̇_1..q̇_n]` of the plant; only read when `spec.replan`).
pub fn plan(p: &Params, spec: &DesignSpec, x0: &[f64]) -> Result<Plan, DesignError> {
    plan_detailed(p, spec, x0).map(|d| d.plan)
}

/// [`plan`], with the design's findings beyond the steps: the sine fit, the shaper's
/// impulses and modes, the TO ZV stage and its Newton counts.
pub fn plan_detailed(p: &Params, spec: &DesignSpec, x0: &[f64]) -> Result<DetailedPlan, DesignError> {
    p.validate()?;
    spec.validate()?;
    // the work known and bounded before any of it is allocated, the result checked after
    super::bounds::check(p, spec)?;
    let detailed = (spec.command.entry().design)(p, spec, x0)?;
    super::bounds::check_plan(spec.command, &detailed.plan)?;
    Ok(detailed)
}

/// The design functions of the catalogue's commands ([`super::catalog::COMMANDS`]); each
/// is called with checked parameters and a checked spec.
pub(crate) mod design {
    use super::*;

    fn limits(p: &Params, spec: &DesignSpec) -> Limits {
        Limits { distance: p.distance, v_max: p.v_max, a_max: p.a_max, decel: spec.decel }
    }

    /// TORB.
    pub fn torb(p: &Params, _spec: &DesignSpec, _x0: &[f64]) -> Result<DetailedPlan, DesignError> {
        let stage = torb_stage_for(p.distance, p.v_max, p.a_max);
        let plan = Plan {
            command: super::torb(p.distance, p.v_max, p.a_max)?,
            dtau: stage.dtau,
            amplitudes: stage.amplitudes,
        };
        Ok(DetailedPlan { plan, detail: PlanDetail::Steps })
    }

    /// The MSIC: the given `dtau`, or the smallest feasible on `dtau_grid`.
    pub fn msic(p: &Params, spec: &DesignSpec, x0: &[f64]) -> Result<DetailedPlan, DesignError> {
        let dp = checked_design(spec.design_params(p))?;
        let design = Plant::new(Equivalent::new(&dp), ModelKind::Linear);
        let mut designer = MsicDesigner::new(&design)?;
        if spec.replan {
            designer = designer.with_initial_state(&project_state(x0, p.n_modes, dp.n_modes));
        }
        let limits = limits(p, spec);
        let stage = if spec.dtau == 0.0 {
            designer.fastest(spec.dtau_grid, &limits)?
        } else {
            designer.design_for_distance(spec.dtau, &limits).map_err(|e| match e {
                DesignError::Amplitude { dtau, index, value, a_max, .. } => DesignError::Amplitude {
                    dtau,
                    index,
                    value,
                    a_max,
                    smallest: designer.fastest(spec.dtau_grid, &limits).ok().map(|s| s.dtau),
                },
                e => e,
            })?
        };
        // the cruise velocity: v_max (exactly, as designed), or lower for a short move
        let v = stage.final_velocity();
        let v_f = if (v - p.v_max).abs() <= 1e-9 * p.v_max { p.v_max } else { v };
        let down = designer.deceleration(&stage, spec.decel, v_f)?;
        let command = rest_to_rest_with(&stage, down, p.distance)?;
        let plan = Plan { command, dtau: stage.dtau, amplitudes: stage.amplitudes };
        Ok(DetailedPlan { plan, detail: PlanDetail::Steps })
    }

    /// The sine command fitted to a `sine_n`-mode MSIC of step `sine_dtau`.
    pub fn sine(p: &Params, spec: &DesignSpec, x0: &[f64]) -> Result<DetailedPlan, DesignError> {
        if !(1..=MAX_SINE_TERMS).contains(&spec.sine_terms) {
            return Err(DesignError::setting(
                "sine_terms",
                spec.sine_terms as f64,
                format!("an integer from 1 to {MAX_SINE_TERMS}"),
            ));
        }
        if !(1..=MAX_MODES).contains(&spec.sine_n) {
            return Err(DesignError::setting(
                "sine_n",
                spec.sine_n as f64,
                format!("an integer from 1 to {MAX_MODES}"),
            ));
        }
        if !(spec.sine_dtau.is_finite() && spec.sine_dtau > 0.0) {
            return Err(DesignError::setting("sine_dtau", spec.sine_dtau, "a finite step length > 0 s"));
        }
        let dp = checked_design(Params { n_modes: spec.sine_n, ..spec.design_params(p) })?;
        let design = Plant::new(Equivalent::new(&dp), ModelKind::Linear);
        let mut designer = MsicDesigner::new(&design)?;
        if spec.replan {
            designer = designer.with_initial_state(&project_state(x0, p.n_modes, dp.n_modes));
        }
        // the steps at v_max, whatever d: the fit is scaled to the move by `speed_limited`
        let full = Limits { distance: f64::INFINITY, ..limits(p, spec) };
        let stage: StepStage = designer.design_feasible(spec.sine_dtau, &full)?;
        let fit = fit_sines(&stage, spec.sine_terms)?;
        let fit = speed_limited(&fit, stage.amplitudes.len(), spec.decel, p.v_max, p.distance)?;
        let command = sine_rest_to_rest(&fit, spec.decel, p.distance)?;
        check_peak(&command, "sine", p.a_max)?;
        let plan = Plan { command, dtau: stage.dtau, amplitudes: stage.amplitudes };
        Ok(DetailedPlan { plan, detail: PlanDetail::Sine(fit) })
    }

    /// The robust spill-limited command.
    pub fn robust(p: &Params, spec: &DesignSpec, _x0: &[f64]) -> Result<DetailedPlan, DesignError> {
        let dp = checked_design(spec.design_params(p))?;
        let design = super::robust(&dp, &spec.robust_spec())?;
        let command = rest_to_rest_with(&design.stage, design.stage.decel_steps(spec.decel), p.distance)?;
        let plan = Plan { command, dtau: design.stage.dtau, amplitudes: design.stage.amplitudes.clone() };
        Ok(DetailedPlan { plan, detail: PlanDetail::Robust(design) })
    }

    /// `command = auto` ([`super::super::auto`]).
    pub fn auto(p: &Params, spec: &DesignSpec, x0: &[f64]) -> Result<DetailedPlan, DesignError> {
        super::super::auto::auto(p, spec, x0)
    }

    /// TO ZV on the `shaper_modes` coupled modes.
    pub fn to_zv(p: &Params, spec: &DesignSpec, _x0: &[f64]) -> Result<DetailedPlan, DesignError> {
        let dp = checked_design(spec.design_params(p))?;
        let modes = spec.modes(&Plant::new(Equivalent::new(&dp), ModelKind::Linear))?;
        let design = to_zv_any_distance(&modes, &limits(p, spec))?;
        let command = bang_bang_rest_to_rest(&design.stage, spec.decel, p.distance)?;
        let plan = Plan { command, dtau: 0.0, amplitudes: Vec::new() };
        Ok(DetailedPlan { plan, detail: PlanDetail::BangBang { design, modes } })
    }

    /// ZVMM on the `shaper_modes` coupled modes, convolved with TORB.
    pub fn zvmm(p: &Params, spec: &DesignSpec, _x0: &[f64]) -> Result<DetailedPlan, DesignError> {
        let dp = checked_design(spec.design_params(p))?;
        let modes = spec.modes(&Plant::new(Equivalent::new(&dp), ModelKind::Linear))?;
        let impulses = super::zvmm(&modes)?.impulses;
        shaped_by(p, impulses, modes)
    }

    /// A standard shaper per coupled mode (`shaper_modes`), convolved, applied to TORB.
    pub fn shaper(p: &Params, spec: &DesignSpec, _x0: &[f64]) -> Result<DetailedPlan, DesignError> {
        let CommandKind::Shaped(shaper) = spec.command else {
            return Err(DesignError::setting(
                "command",
                0.0,
                "a standard shaper (zv, zvd, zvdd, ei, ei2, mzv)",
            ));
        };
        let dp = checked_design(spec.design_params(p))?;
        let modes = spec.modes(&Plant::new(Equivalent::new(&dp), ModelKind::Linear))?;
        let impulses = multi_mode_shaper(shaper, &modes, spec.v_tol)?;
        shaped_by(p, impulses, modes)
    }

    fn shaped_by(p: &Params, impulses: Impulses, modes: Vec<Mode>) -> Result<DetailedPlan, DesignError> {
        let command = shaped_torb(&impulses, p.distance, p.v_max, p.a_max)?;
        let plan = Plan { command, dtau: 0.0, amplitudes: Vec::new() };
        Ok(DetailedPlan { plan, detail: PlanDetail::Shaper { impulses, modes } })
    }
}

/// Fails if the command's acceleration exceeds `a_max` anywhere (sampled at 1 ms and at
/// every segment's ends; a constant segment is checked exactly).
fn check_peak(command: &Command, what: &'static str, a_max: f64) -> Result<(), DesignError> {
    let mut peak: f64 = 0.0;
    for seg in command.segments() {
        if let Shape::Const(a) = seg.shape {
            // constant: exact, whatever its length (a cruise may last 1e9 s)
            peak = peak.max(a.abs());
            continue;
        }
        let samples = ((seg.end - seg.start) / 1e-3).ceil().max(1.0) as usize;
        for k in 0..=samples {
            let t = seg.start + (seg.end - seg.start) * k as f64 / samples as f64;
            peak = peak.max(seg.shape.accel(t).abs());
        }
    }
    if peak > a_max * (1.0 + 1e-9) {
        return Err(DesignError::Peak { command: what, peak, a_max });
    }
    Ok(())
}

/// Maps a plant state with `n_plant` modes onto a model with `n_model` modes
/// (extra modes dropped, missing ones at rest).
pub fn project_state(x: &[f64], n_plant: usize, n_model: usize) -> Vec<f64> {
    assert_eq!(x.len(), 2 * n_plant + 2, "a state of {n_plant} modes has 2n + 2 values");
    let mut out = vec![0.0; 2 * n_model + 2];
    let k = n_plant.min(n_model) + 1;
    out[..k].copy_from_slice(&x[..k]);
    out[n_model + 1..n_model + 1 + k].copy_from_slice(&x[n_plant + 1..n_plant + 1 + k]);
    out
}
