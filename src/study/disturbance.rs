//! Initial disturbance (the paper's Fig. 14, MODEL.md §8): the container is already
//! swinging (θ_0 in −2°…2°) or sloshing (q_1(0) up to 10 % of h) when the
//! move starts. A command designed from rest leaves the free oscillation of
//! that state; re-planned from the known initial state (MODEL.md §4), its
//! acceleration stage cancels it as well.

use super::sweep::{Progress, sweep};
use super::{StudyError, Testbed};
use crate::command::{CommandKind, DesignSpec, plan};
use crate::model::{ModelKind, Params, initial_state};
use crate::sim::residual_amplitude;

/// One initial state and what each command leaves at its end.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DisturbanceRow {
    /// Initial swing angle \[rad\].
    pub theta_0: f64,
    /// Initial first-mode slosh coordinate \[m\].
    pub q1_0: f64,
    /// Residual amplitude (eq. 15) of the initial state itself [-].
    pub initial: f64,
    /// Residual amplitude at `T` of the command designed from rest [-].
    pub residual: f64,
    /// The same with the command re-planned from the initial state [-].
    pub replanned: f64,
    /// TORB's residual from the same initial state [-].
    pub torb_residual: f64,
}

/// Runs `spec` (an MSIC or sine command) on `p` from each `(θ_0 [rad], q_1(0) [m])`,
/// once designed from rest and once re-planned from that state, and TORB from it.
pub fn disturbance(
    p: &Params,
    spec: &DesignSpec,
    initial: &[(f64, f64)],
    kind: ModelKind,
    progress: Progress,
) -> Result<Vec<DisturbanceRow>, StudyError> {
    if !matches!(spec.command, CommandKind::Msic | CommandKind::Sine) {
        return Err(StudyError::setting(
            "command",
            spec.command.name(),
            "msic or sine (the commands that re-plan from an initial state)",
        ));
    }
    if let Some(bad) = initial.iter().find(|(t, q)| !(t.is_finite() && q.is_finite())) {
        return Err(StudyError::setting(
            "initial state",
            format!("{bad:?}"),
            "finite (θ_0 [rad], q_1(0) [m])",
        ));
    }
    let bed = Testbed::new(p, kind, "the disturbed plant")?;
    let from_rest = plan(p, &DesignSpec { replan: false, ..spec.clone() }, &[])
        .map_err(StudyError::design(format!("the {} command from rest", spec.command.name())))?;
    let torb = plan(p, &DesignSpec { command: CommandKind::Torb, ..DesignSpec::default() }, &[])
        .map_err(StudyError::design("the TORB reference"))?;
    let n = p.n_modes;
    let rows = sweep("initial disturbance", initial, progress, |&(theta_0, q1_0)| {
        let x0 = initial_state(n, theta_0, 0.0, q1_0);
        let what = format!("θ_0 = {theta_0} rad, q_1(0) = {q1_0} m");
        let replanned = plan(p, &DesignSpec { replan: true, ..spec.clone() }, &x0)
            .map_err(StudyError::design(format!("the re-planned command from {what}")))?;
        let run = |command| bed.run(command, &x0).map(|o| o.residual).map_err(StudyError::sim(what.clone()));
        Ok(DisturbanceRow {
            theta_0,
            q1_0,
            initial: residual_amplitude(&x0, &bed.omega, p.level),
            residual: run(&from_rest.command)?,
            replanned: run(&replanned.command)?,
            torb_residual: run(&torb.command)?,
        })
    });
    rows.into_iter().collect()
}
