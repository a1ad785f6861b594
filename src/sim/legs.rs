//! Runs of multi-leg maneuvers: the residual vibration (eq. 15) is read at the end of every
//! move, with the plant of the level in force there, next to what the unshaped TORB legs
//! leave (the runs themselves are assembled by [`super::runner::Rig`]).

use super::metrics::residual_amplitude;
use super::runner::RunError;
use super::simulation::Simulation;
use crate::command::{CommandKind, DesignSpec, Leg, Schedule};
use crate::model::Modal;

/// Residual vibration amplitude (eq. 15) at the end of each move leg of `schedule` (None for
/// other legs), stepping `sim` (the simulation of `schedule`, at t = 0) to each move's end,
/// with the coupled frequencies and the level of the plant in force there.
pub(super) fn leg_residuals(mut sim: Simulation, schedule: &Schedule) -> Result<Vec<Option<f64>>, RunError> {
    let mut out = Vec::with_capacity(schedule.legs.len());
    for leg in &schedule.legs {
        if !matches!(leg.leg, Leg::MoveTo { .. }) || leg.plan.is_none() {
            out.push(None);
            continue;
        }
        sim.advance_to(leg.end)?;
        let omega = Modal::new(sim.plant())?.natural_frequencies();
        out.push(Some(residual_amplitude(sim.state(), &omega, sim.plant().model.level)));
    }
    Ok(out)
}

/// The same legs with every move made by TORB: the unshaped reference.
pub fn torb_legs(legs: &[Leg]) -> Vec<Leg> {
    legs.iter()
        .map(|l| match l {
            Leg::MoveTo { to, spec } => {
                Leg::MoveTo { to: *to, spec: DesignSpec { command: CommandKind::Torb, ..spec.clone() } }
            }
            other => other.clone(),
        })
        .collect()
}
