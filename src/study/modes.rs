//! Unmodelled higher modes (the paper's Fig. 8): commands designed on
//! `n_design` sloshing modes run on a plant with more. Each left-out mode
//! keeps the residual the command leaves in it; eq. (15) weighs every slosh
//! mode by `1/h`, so the residual falls as `n_design` approaches the plant's
//! `n`, and at `n_design = n` only the nonlinearity is left.

use super::sweep::{Progress, sweep};
use super::{StudyError, Testbed};
use crate::command::{CommandKind, DesignSpec, plan};
use crate::model::{ModelKind, Params};
use crate::sim::percent_of;

/// One design model's command on the richer plant.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ModesRow {
    pub n_design: usize,
    /// Step length \[s\] (0 for commands without equal steps), `t_a` and `T` \[s\].
    pub dtau: f64,
    pub accel_end: f64,
    pub duration: f64,
    /// Ψ \[mm\] on the plant.
    pub psi_mm: f64,
    /// Residual amplitude (eq. 15) at `T` on the plant [-], and in percent of TORB's.
    pub residual: f64,
    pub residual_percent: f64,
}

/// Designs `spec` on `n_design` modes for each entry of `n_designs` and runs it on the
/// plant `p` (its own `n_modes`, at least every `n_design`).
pub fn unmodelled_modes(
    p: &Params,
    spec: &DesignSpec,
    n_designs: &[usize],
    kind: ModelKind,
    progress: Progress,
) -> Result<Vec<ModesRow>, StudyError> {
    if let Some(&bad) = n_designs.iter().find(|&&n| n == 0 || n > p.n_modes) {
        return Err(StudyError::setting(
            "n_design",
            bad,
            format!(
                "from 1 to the plant's n = {} (the plant has the modes the design leaves out)",
                p.n_modes
            ),
        ));
    }
    let bed = Testbed::new(p, kind, "the plant with all modes")?;
    let torb = plan(p, &DesignSpec { command: CommandKind::Torb, ..DesignSpec::default() }, &[])
        .map_err(StudyError::design("the TORB reference"))?;
    let torb_residual = bed.run(&torb.command, &[]).map_err(StudyError::sim("the TORB reference"))?.residual;
    let rows = sweep("unmodelled modes", n_designs, progress, |&n_design| {
        let what = format!("the {} command on n_design = {n_design}", spec.command.name());
        let pl = plan(p, &DesignSpec { n_design, ..spec.clone() }, &[]).map_err(StudyError::design(&what))?;
        let o = bed.run(&pl.command, &[]).map_err(StudyError::sim(&what))?;
        Ok(ModesRow {
            n_design,
            dtau: pl.dtau,
            accel_end: pl.command.accel_end(),
            duration: pl.command.duration(),
            psi_mm: o.psi_mm,
            residual: o.residual,
            residual_percent: percent_of(o.residual, torb_residual),
        })
    });
    rows.into_iter().collect()
}
