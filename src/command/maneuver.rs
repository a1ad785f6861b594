//! Rest-to-rest maneuvers (MODEL.md §4): acceleration stage, cruise at `v_f`,
//! deceleration stage, with the cruise length solved so that the jib travels
//! exactly `d`.

use super::error::DesignError;
use super::profile::{Command, Shape};
use serde::{Deserialize, Serialize};

/// How the deceleration stage is built from the acceleration steps `A_1..A_m`.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Decel {
    /// `−A_1, …, −A_m`: cancels the acceleration stage exactly on the linear model;
    /// `T = t_a + d/v_f`.
    #[default]
    Negated,
    /// `−A_m, …, −A_1`: the paper's mirrored velocity profile; with damping it
    /// leaves a small residual.
    Mirrored,
}

/// An acceleration stage of `m` equal steps of length `dtau`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct StepStage {
    /// Step length `Δτ` \[s\].
    pub dtau: f64,
    /// Step amplitudes `A_1..A_m` [m/s²].
    pub amplitudes: Vec<f64>,
}

impl StepStage {
    /// Stage length `t_a = m Δτ` \[s\].
    pub fn duration(&self) -> f64 {
        self.amplitudes.len() as f64 * self.dtau
    }

    /// Velocity at the end of the stage, `Δτ Σ A_k` [m/s].
    pub fn final_velocity(&self) -> f64 {
        self.dtau * self.amplitudes.iter().sum::<f64>()
    }

    /// The deceleration steps for `decel`.
    pub fn decel_steps(&self, decel: Decel) -> Vec<f64> {
        match decel {
            Decel::Negated => self.amplitudes.iter().map(|a| -a).collect(),
            Decel::Mirrored => self.amplitudes.iter().rev().map(|a| -a).collect(),
        }
    }
}

/// Exact distance of the steps `amps` of length `dtau` from velocity `v0`:
/// `Σ (v_{k−1} + v_k) Δτ / 2` with `v_k = v_{k−1} + A_k Δτ`.
pub fn step_distance(v0: f64, dtau: f64, amps: &[f64]) -> f64 {
    let mut v = v0;
    let mut dist = 0.0;
    for a in amps {
        let v1 = v + a * dtau;
        dist += 0.5 * (v + v1) * dtau;
        v = v1;
    }
    dist
}

/// Cruise length that makes the whole move exactly `d`, or the error saying by how much the
/// stages overshoot. `stages` is the distance of both stages, `v` the cruise velocity.
pub fn cruise_length(stages: f64, d: f64, v: f64, what: impl FnOnce() -> String) -> Result<f64, DesignError> {
    let cruise = (d - stages) / v;
    // Rounding of the stage sums must not make an exactly fitting move infeasible.
    if cruise < -1e-12 * (1.0 + d / v) {
        return Err(DesignError::Distance { stages, d, cruise, what: what() });
    }
    Ok(cruise.max(0.0))
}

/// The rest-to-rest command: `stage`, cruise, the `decel` form of `stage`.
pub fn rest_to_rest(stage: &StepStage, decel: Decel, d: f64) -> Result<Command, DesignError> {
    rest_to_rest_with(stage, stage.decel_steps(decel), d)
}

/// The rest-to-rest command with the deceleration steps `down` (of the stage's step length)
/// given apart: when the acceleration stage also cancels an initial state, the deceleration
/// starts from rest and is the from-rest design's.
pub fn rest_to_rest_with(stage: &StepStage, down: Vec<f64>, d: f64) -> Result<Command, DesignError> {
    let v = stage.final_velocity();
    if v.is_nan() || v <= 0.0 {
        return Err(DesignError::setting(
            "v_max",
            v,
            "a cruise velocity > 0 reached by the acceleration stage",
        ));
    }
    let stages = step_distance(0.0, stage.dtau, &stage.amplitudes) + step_distance(v, stage.dtau, &down);
    let cruise =
        cruise_length(stages, d, v, || format!("; dtau = {} s is too long for this distance", stage.dtau))?;
    let t_a = stage.duration();
    let pieces = stage
        .amplitudes
        .iter()
        .map(|&a| (stage.dtau, Shape::Const(a)))
        .chain(std::iter::once((cruise, Shape::Const(0.0))))
        .chain(down.into_iter().map(|a| (stage.dtau, Shape::Const(a))));
    Ok(Command::from_pieces(pieces, t_a))
}
