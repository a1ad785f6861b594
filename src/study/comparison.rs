//! Commands side by side on one plant (the paper's Sec. 4.5–4.6): maneuver
//! time `T` \[s\], Ψ \[mm\] (RMS of the wall wave height over `[0, t_a]`) and the
//! residual vibration amplitude (eq. 15) at the end of each command, on the
//! nonlinear plant and on its linearisation, with the nonlinear residual in
//! percent of TORB's.
//!
//! [`paper_comparison`] runs the paper's case (MODEL.md §8: h/W = 0.1, n = 5,
//! negligible damping, `a_max = 0.3` m/s², `v_f = 1` m/s, `d = 5` m) for TORB,
//! MSIC, ZVMM and TO ZV. There the 0.01 s grid has no feasible MSIC step
//! length (at `Δτ = 0.34` s the largest step is 0.3002 m/s²), so the MSIC is
//! designed on a 1 ms grid.

use super::sweep::{Progress, sweep};
use super::{StudyError, Testbed};
use crate::command::{CommandKind, DesignSpec, DetailedPlan, Plan, PlanDetail, plan_detailed};
use crate::model::{ModelKind, Params};
use crate::sim::percent_of;

/// The numbers of one command.
#[derive(Clone, Debug, PartialEq)]
pub struct CommandReport {
    pub kind: CommandKind,
    /// Maneuver time `T` \[s\].
    pub duration: f64,
    /// End of the acceleration stage `t_a` \[s\] (the Ψ window).
    pub accel_end: f64,
    /// Ψ \[mm\] on the nonlinear plant.
    pub psi_mm: f64,
    /// Residual amplitude (eq. 15) at `T` on the nonlinear plant [-].
    pub residual: f64,
    /// The same on the linear model [-].
    pub linear_residual: f64,
    /// `residual` in percent of TORB's nonlinear residual at its own `T`.
    pub residual_percent: f64,
    /// Largest `|ü|` of the command [m/s²].
    pub peak_accel: f64,
    /// The plan and what its design found.
    pub plan: Plan,
    pub detail: PlanDetail,
}

/// Designs and simulates each of `specs` on the plant `p` (from rest), and TORB as the reference.
pub fn compare(
    p: &Params,
    specs: &[DesignSpec],
    progress: Progress,
) -> Result<Vec<CommandReport>, StudyError> {
    let nonlinear = Testbed::new(p, ModelKind::Nonlinear, "the compared plant")?;
    let linear = Testbed::new(p, ModelKind::Linear, "the compared plant")?;
    let design = |spec: &DesignSpec| {
        plan_detailed(p, spec, &[])
            .map_err(StudyError::design(format!("the {} command", spec.command.name())))
    };
    let run = |bed: &Testbed, plan: &Plan, kind: CommandKind| {
        bed.run(&plan.command, &[]).map_err(StudyError::sim(format!("the {} command", kind.name())))
    };
    let torb = design(&DesignSpec { command: CommandKind::Torb, ..DesignSpec::default() })?;
    let torb_residual = run(&nonlinear, &torb.plan, CommandKind::Torb)?.residual;
    let reports = sweep("comparison", specs, progress, |spec| {
        let kind = spec.command;
        let DetailedPlan { plan, detail } = design(spec)?;
        let outcome = run(&nonlinear, &plan, kind)?;
        let linear_residual = run(&linear, &plan, kind)?.residual;
        let peak_accel = plan
            .command
            .segments()
            .iter()
            .flat_map(|s| [s.shape.accel(s.start), s.shape.accel(0.5 * (s.start + s.end))])
            .fold(0.0, |m: f64, a| m.max(a.abs()));
        Ok(CommandReport {
            kind,
            duration: plan.command.duration(),
            accel_end: plan.command.accel_end(),
            psi_mm: outcome.psi_mm,
            residual: outcome.residual,
            linear_residual,
            residual_percent: percent_of(outcome.residual, torb_residual),
            peak_accel,
            plan,
            detail,
        })
    });
    reports.into_iter().collect()
}

/// The paper's comparison case (MODEL.md §8): Table 1 at h/W = 0.1 with n = 5, `ζ = 0`,
/// `a_max = 0.3` m/s², `v_f = 1` m/s, `d = 5` m; negated deceleration, 1 ms `Δτ` grid.
pub fn paper_case() -> (Params, DesignSpec) {
    let p = Params {
        level: 0.025,
        n_modes: 5,
        zeta: 0.0,
        a_max: 0.3,
        v_max: 1.0,
        distance: 5.0,
        ..Params::default()
    };
    (p, DesignSpec { dtau_grid: 0.001, ..DesignSpec::default() })
}

/// TORB, MSIC, ZVMM and TO ZV on the paper's case (see [`paper_case`]).
pub fn paper_comparison() -> Result<Vec<CommandReport>, StudyError> {
    let (p, spec) = paper_case();
    let kinds = [CommandKind::Torb, CommandKind::Msic, CommandKind::Zvmm, CommandKind::ToZv];
    compare(&p, &kinds.map(|command| DesignSpec { command, ..spec.clone() }), Progress::Hidden)
}
