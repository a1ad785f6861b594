//! The time-optimal rigid-body command (TORB), the unshaped reference:
//! `+a_max` for `v_f/a_max`, cruise at `v_f`, `−a_max` for `v_f/a_max`;
//! `T = d/v_f + v_f/a_max`. A move shorter than `v_max²/a_max` never reaches
//! `v_max`: TORB is then the triangular bang–bang, `+a_max` for `√(d/a_max)`
//! and `−a_max` for as long (peak velocity `v_p = √(d a_max)`, `T = 2√(d/a_max)`),
//! the time-optimal rest-to-rest move under `|ü| ≤ a_max` and `u̇ ≤ v_max`.

use super::error::DesignError;
use super::maneuver::{Decel, StepStage, rest_to_rest};
use super::profile::Command;

/// The acceleration stage of TORB at full speed: one step of `a_max` lasting `v_f/a_max`.
pub fn torb_stage(v_max: f64, a_max: f64) -> StepStage {
    StepStage { dtau: v_max / a_max, amplitudes: vec![a_max] }
}

/// The cruise (or, for a short move, peak) velocity of TORB over `d`: `min(v_max, √(d a_max))`.
pub fn torb_velocity(d: f64, v_max: f64, a_max: f64) -> f64 {
    if d >= v_max * v_max / a_max { v_max } else { (d * a_max).sqrt() }
}

/// The acceleration stage of TORB over `d`: [`torb_stage`] at [`torb_velocity`].
pub fn torb_stage_for(d: f64, v_max: f64, a_max: f64) -> StepStage {
    torb_stage(torb_velocity(d, v_max, a_max), a_max)
}

/// The TORB command over distance `d` (triangular when `d < v_max²/a_max`).
pub fn torb(d: f64, v_max: f64, a_max: f64) -> Result<Command, DesignError> {
    if !(d.is_finite() && d > 0.0) {
        return Err(DesignError::setting("d", d, "a finite distance > 0 m"));
    }
    rest_to_rest(&torb_stage_for(d, v_max, a_max), Decel::Negated, d)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_short_move_is_the_triangular_bang_bang() {
        // v_max²/a_max = 0.1 m: below it the jib never reaches v_max
        let (v_max, a_max) = (0.3, 0.9);
        for d in [1e-3, 0.05, 0.0999] {
            let c = torb(d, v_max, a_max).unwrap();
            let t = 2.0 * (d / a_max).sqrt();
            assert!((c.duration() - t).abs() < 1e-12, "d = {d}: T = {} s, want {t} s", c.duration());
            let (v, x) = c.kinematics(c.duration());
            assert!(v.abs() < 1e-15 && (x - d).abs() < 1e-15, "d = {d}: v = {v}, x = {x}");
            let (v_peak, _) = c.kinematics(0.5 * t);
            assert!((v_peak - (d * a_max).sqrt()).abs() < 1e-15 && v_peak < v_max);
        }
        // from v_max²/a_max on, the trapezoid: T = d/v_max + v_max/a_max
        for d in [0.1, 0.6] {
            let c = torb(d, v_max, a_max).unwrap();
            assert!((c.duration() - (d / v_max + v_max / a_max)).abs() < 1e-12);
        }
    }
}
