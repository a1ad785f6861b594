//! The force of the liquid on the container wall (the paper's Fig. 7, eq. 11)
//! over a move and after it: its peak during the move and the peak of what
//! keeps oscillating once the command has ended (`t > T`).

use super::sweep::{Progress, sweep};
use super::{StudyError, Testbed};
use crate::command::{CommandKind, DesignSpec, plan};
use crate::model::{ModelKind, Params};

/// One command's wall force history.
#[derive(Clone, Debug, PartialEq)]
pub struct WallForce {
    pub kind: CommandKind,
    /// Maneuver time `T` \[s\].
    pub duration: f64,
    /// Sample times \[s\] and the wall force `F` (eq. 11) there [N/m, per metre of container depth].
    pub t: Vec<f64>,
    pub force: Vec<f64>,
    /// Largest `|F|` over the whole run, and over `t > T` [N/m].
    pub peak: f64,
    pub residual_peak: f64,
}

/// Runs each of `specs` on `p` from rest to `t_end`, sampling the wall force every `dt`.
pub fn wall_force(
    p: &Params,
    specs: &[DesignSpec],
    t_end: f64,
    dt: f64,
    kind: ModelKind,
    progress: Progress,
) -> Result<Vec<WallForce>, StudyError> {
    if !(dt.is_finite() && dt > 0.0) {
        return Err(StudyError::setting("dt_out", dt, "a finite output step > 0 s"));
    }
    let bed = Testbed::new(p, kind, "the plant")?;
    let runs = sweep("wall force", specs, progress, |spec| {
        let what = format!("the {} command", spec.command.name());
        let pl = plan(p, spec, &[]).map_err(StudyError::design(&what))?;
        let duration = pl.command.duration();
        if !(t_end.is_finite() && t_end > duration) {
            return Err(StudyError::setting("t_end", t_end, format!("a finite time after T = {duration} s")));
        }
        let response = bed
            .rig
            .command(&pl.command, &[])
            .and_then(|mut sim| Ok(sim.sample(t_end, dt)?))
            .map_err(StudyError::sim(&what))?;
        let force = response.wall_force();
        let peak_over = |from: f64| {
            response
                .t
                .iter()
                .zip(&force)
                .filter(|(t, _)| **t >= from)
                .fold(0.0, |m: f64, (_, f)| m.max(f.abs()))
        };
        Ok(WallForce {
            kind: spec.command,
            duration,
            peak: peak_over(0.0),
            residual_peak: peak_over(duration),
            t: response.t.clone(),
            force,
        })
    });
    runs.into_iter().collect()
}
