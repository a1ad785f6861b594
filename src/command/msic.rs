//! The multistep input command (MSIC, MODEL.md §4): `m = 2n + 3` equal steps of
//! length `Δτ` whose amplitudes bring the LINEAR model from its initial state
//! to rest at `t_a = mΔτ` with the jib at `v_f`.
//!
//! The end state is `x(t_a) = Φ^m x_0 + Σ_k Φ^{m−k} Γ A_k` with the exact ZOH
//! maps `Φ = e^{FΔτ}`, `Γ = ∫₀^{Δτ} e^{Fs} G ds` (the paper's eq. (10) in another
//! basis). In the modal coordinates of [`Modal`] both maps are diagonal:
//! mode p contributes `w_p^{m−k} (w_p − 1)/λ_p b_p A_k` with `w_p = e^{λ_p Δτ}`,
//! so `x(t_a) = 0` is, after dividing each mode's equation by its nonzero gain,
//! `Σ_k w_p^{m−k} A_k = −w_p^m z_{0,p} λ_p / ((w_p − 1) b_p)` for each of the
//! n + 1 oscillating modes (real and imaginary parts: 2n + 2 rows), plus
//! `Δτ Σ A_k = v_f`. One decomposition serves every Δτ of a scan.

use super::error::DesignError;
use super::maneuver::{Decel, StepStage, cruise_length, step_distance};
use crate::model::{Modal, Plant};
use nalgebra::{Complex, DMatrix, DVector};

/// Most grid points the smallest-Δτ scan tries.
///
/// The scan solves one `m × m` system per point (`m = 2n + 3 ≤ 83`), so 4096 points stay
/// well under a second at 40 modes. MODEL.md's cases find their step within 80 points of the
/// default 0.01 s grid; 4096 leaves room for a grid 50 times finer, and a grid so fine that
/// the first feasible step lies beyond it (`dtau_grid = 1e-9` s: 10⁸ points) would keep the
/// caller waiting for hours.
pub const MAX_SCAN_POINTS: usize = 4096;

/// Designs MSIC stages on one linear design model.
#[derive(Clone, Debug)]
pub struct MsicDesigner {
    modal: Modal,
    /// Modal coordinates of the initial state to cancel (empty: start from rest).
    z0: Vec<Complex<f64>>,
}

/// The limits a stage must respect to be feasible.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Limits {
    /// Travel distance `d` \[m\].
    pub distance: f64,
    /// Cruise velocity `v_f` [m/s].
    pub v_max: f64,
    /// Largest allowed `|A_k|` [m/s²].
    pub a_max: f64,
    /// Deceleration form (it decides the distance the stages cover).
    pub decel: Decel,
}

impl MsicDesigner {
    /// A designer on the linear model of `design` that starts from rest.
    pub fn new(design: &Plant) -> Result<Self, DesignError> {
        Ok(MsicDesigner { modal: Modal::new(design)?, z0: Vec::new() })
    }

    /// Re-plans from the design model's state `x0` (`[θ, q.., θ̇, q̇..]`, 2n + 2 values):
    /// the stage then cancels the free response `Φ^m x_0` as well.
    pub fn with_initial_state(mut self, x0: &[f64]) -> Self {
        self.z0 = if x0.iter().all(|&x| x == 0.0) { Vec::new() } else { self.modal.coordinates(x0) };
        self
    }

    /// Number of steps `m = 2n + 3`.
    pub fn steps(&self) -> usize {
        2 * self.modal.lambda.len() + 1
    }

    /// The modal decomposition of the design model.
    pub fn modal(&self) -> &Modal {
        &self.modal
    }

    /// The amplitudes `A_1..A_m` for step length `dtau` and final velocity `v_max`.
    pub fn design(&self, dtau: f64, v_max: f64) -> Result<StepStage, DesignError> {
        self.design_from(dtau, v_max, &self.z0)
    }

    /// The deceleration steps for `stage` (designed by this designer): the `decel` form of the
    /// stage, or, when the stage also cancels an initial state, of the from-rest design at the
    /// same step length (the deceleration starts from rest after the cruise; negating the
    /// re-planned stage would bring the disturbance back).
    pub fn deceleration(&self, stage: &StepStage, decel: Decel, v_max: f64) -> Result<Vec<f64>, DesignError> {
        if self.z0.is_empty() {
            Ok(stage.decel_steps(decel))
        } else {
            Ok(self.design_from(stage.dtau, v_max, &[])?.decel_steps(decel))
        }
    }

    fn design_from(&self, dtau: f64, v_max: f64, z0: &[Complex<f64>]) -> Result<StepStage, DesignError> {
        if !(dtau.is_finite() && dtau > 0.0) {
            return Err(DesignError::setting("dtau", dtau, "a finite step length > 0 s"));
        }
        let m = self.steps();
        let modes = self.modal.lambda.len();
        let mut mat = DMatrix::<f64>::zeros(m, m);
        let mut rhs = DVector::<f64>::zeros(m);
        for (p, &l) in self.modal.lambda.iter().enumerate() {
            let w = (l * dtau).exp();
            // column k (0-based) holds w^(m-1-k): fill from the last column backwards
            let mut pow = Complex::new(1.0, 0.0);
            for k in (0..m).rev() {
                mat[(2 * p, k)] = pow.re;
                mat[(2 * p + 1, k)] = pow.im;
                pow *= w;
            }
            if !z0.is_empty() {
                // pow is now w^m
                let r = -pow * z0[p] * l / ((w - 1.0) * self.modal.input_gains()[p]);
                rhs[2 * p] = r.re;
                rhs[2 * p + 1] = r.im;
            }
        }
        for k in 0..m {
            mat[(2 * modes, k)] = dtau;
        }
        rhs[2 * modes] = v_max;
        let amps = mat.lu().solve(&rhs).ok_or(DesignError::Singular { dtau })?;
        if amps.iter().any(|a| !a.is_finite()) {
            return Err(DesignError::Singular { dtau });
        }
        Ok(StepStage { dtau, amplitudes: amps.as_slice().to_vec() })
    }

    /// The stage for `dtau`, checked against `limits`.
    pub fn design_feasible(&self, dtau: f64, limits: &Limits) -> Result<StepStage, DesignError> {
        let stage = self.design(dtau, limits.v_max)?;
        let down = self.deceleration(&stage, limits.decel, limits.v_max)?;
        check_with(&stage, &down, limits)?;
        if !self.z0.is_empty() {
            // the from-rest deceleration must respect a_max as well
            check_amplitudes(&StepStage { dtau, amplitudes: down }, limits)?;
        }
        Ok(stage)
    }

    /// The smallest feasible `Δτ = k·grid`, `k = 1, 2, …`, up to `max_dtau`, walking at most
    /// [`MAX_SCAN_POINTS`] points (an error names the limit when the walk reaches it first).
    pub fn smallest_feasible(
        &self,
        grid: f64,
        max_dtau: f64,
        limits: &Limits,
    ) -> Result<StepStage, DesignError> {
        if !(grid.is_finite() && grid > 0.0) {
            return Err(DesignError::setting("dtau_grid", grid, "a finite grid step > 0 s"));
        }
        let mut last = None;
        // as f64 → usize saturates: an infinite or huge ratio is a huge count, not a wrap.
        let kmax = (max_dtau / grid + 1e-9).floor() as usize;
        for k in 1..=kmax {
            if k > MAX_SCAN_POINTS {
                return Err(DesignError::ScanPoints {
                    grid,
                    limit: MAX_SCAN_POINTS,
                    reached: MAX_SCAN_POINTS as f64 * grid,
                    max_dtau,
                    finest: max_dtau / MAX_SCAN_POINTS as f64,
                });
            }
            match self.design_feasible(k as f64 * grid, limits) {
                Ok(stage) => return Ok(stage),
                Err(e) => last = Some(e),
            }
        }
        Err(DesignError::NoFeasible {
            grid,
            max_dtau,
            last: Box::new(last.unwrap_or(DesignError::setting(
                "max_dtau",
                max_dtau,
                "at least one grid step",
            ))),
        })
    }

    /// Longest Δτ worth scanning: both stages together last `2mΔτ`, and the jib moves at
    /// least near `v_f/2` on average over them, so beyond `mΔτ = 2d/v_f` no stage fits.
    pub fn scan_bound(&self, limits: &Limits) -> f64 {
        2.0 * limits.distance / limits.v_max / self.steps() as f64
    }

    /// The stage for the given `dtau` over `limits.distance`: at `v_f = limits.v_max`, or, when
    /// the stages at `v_max` would cover more than `d`, at the lower `v_f` that makes them cover
    /// `d` exactly (the amplitudes scale with `v_f`; the cruise is then empty).
    pub fn design_for_distance(&self, dtau: f64, limits: &Limits) -> Result<StepStage, DesignError> {
        match self.design_feasible(dtau, limits) {
            Err(DesignError::Distance { .. }) => {
                let v_f = self.fitting_velocity(dtau, limits)?;
                self.design_feasible(dtau, &Limits { v_max: v_f, ..*limits })
            }
            other => other,
        }
    }

    /// `v_max d / D`, with `D` the distance both stages of step `dtau` cover at `v_max`.
    fn fitting_velocity(&self, dtau: f64, limits: &Limits) -> Result<f64, DesignError> {
        let unit = self.design(dtau, limits.v_max)?;
        let down = self.deceleration(&unit, limits.decel, limits.v_max)?;
        let covered = step_distance(0.0, dtau, &unit.amplitudes) + step_distance(limits.v_max, dtau, &down);
        Ok(limits.v_max * (limits.distance / covered).min(1.0))
    }

    /// The design of the smallest feasible step: [`MsicDesigner::smallest_feasible`] at
    /// `v_f = v_max` up to [`MsicDesigner::scan_bound`] (the long move, as the paper designs
    /// it), or, when no stage at `v_max` fits in `d`, [`MsicDesigner::fastest_short`].
    pub fn fastest(&self, grid: f64, limits: &Limits) -> Result<StepStage, DesignError> {
        match self.smallest_feasible(grid, self.scan_bound(limits), limits) {
            Ok(stage) => Ok(stage),
            Err(e @ DesignError::ScanPoints { .. }) => Err(e),
            Err(_) => self.fastest_short(grid, limits),
        }
    }

    /// For a move too short for the stages at `v_max`: `Δτ = k·grid` and the cruise velocity
    /// `v_f ≤ v_max` chosen together for the shortest `T`.
    ///
    /// From rest the amplitudes are linear in `v_f`, so at each `Δτ` the largest `v_f` is
    /// `min(v_max, a_max v_max / max|A_k(v_max)|, v_max d / D(v_max))` (`D` the stages'
    /// distance); the velocity profile only scales, so whether it stays within `[0, v_f]` does
    /// not depend on `v_f`. `T = 2mΔτ + (d − v_f D/v_max)/v_f` is nondecreasing in `d` at each
    /// `Δτ`, so the shortest `T` is as well. The stages last `2mΔτ`: the scan stops when that
    /// alone exceeds the best `T` (or at [`MAX_SCAN_POINTS`]). Re-planned stages (initial
    /// state) are affine in `v_f`: the same `v_f` is tried and a `Δτ` where it breaks a limit
    /// is skipped.
    pub fn fastest_short(&self, grid: f64, limits: &Limits) -> Result<StepStage, DesignError> {
        if !(grid.is_finite() && grid > 0.0) {
            return Err(DesignError::setting("dtau_grid", grid, "a finite grid step > 0 s"));
        }
        let m = self.steps() as f64;
        let mut best: Option<(f64, StepStage)> = None;
        let mut last = None;
        for k in 1..=MAX_SCAN_POINTS {
            let dtau = k as f64 * grid;
            if best.as_ref().is_some_and(|(t, _)| 2.0 * m * dtau >= *t) {
                break;
            }
            let tried = (|| {
                let unit = self.design(dtau, limits.v_max)?;
                let down = self.deceleration(&unit, limits.decel, limits.v_max)?;
                check_velocity(&unit, &down)?;
                let peak = unit.amplitudes.iter().chain(&down).fold(0.0, |p: f64, a| p.max(a.abs()));
                let covered =
                    step_distance(0.0, dtau, &unit.amplitudes) + step_distance(limits.v_max, dtau, &down);
                let v_f = limits.v_max * (limits.a_max / peak).min(limits.distance / covered).min(1.0);
                let at = Limits { v_max: v_f, ..*limits };
                let stage = self.design_feasible(dtau, &at)?;
                let down = self.deceleration(&stage, limits.decel, v_f)?;
                let covered = step_distance(0.0, dtau, &stage.amplitudes) + step_distance(v_f, dtau, &down);
                let cruise = ((limits.distance - covered) / v_f).max(0.0);
                Ok::<_, DesignError>((2.0 * stage.duration() + cruise, stage))
            })();
            match tried {
                Ok((t, stage)) => {
                    if best.as_ref().is_none_or(|(b, _)| t < *b - 1e-12) {
                        best = Some((t, stage));
                    }
                }
                Err(e) => last = Some(e),
            }
        }
        best.map(|(_, stage)| stage).ok_or_else(|| DesignError::NoFeasible {
            grid,
            max_dtau: MAX_SCAN_POINTS as f64 * grid,
            last: Box::new(last.unwrap_or(DesignError::setting(
                "dtau_grid",
                grid,
                "a grid with a feasible step",
            ))),
        })
    }
}

/// Checks `|A_k| ≤ a_max`, that the jib velocity stays within `[0, v_f]` over both stages
/// (`v_f` the stage's final velocity), and that the stages, with the deceleration steps
/// `down`, leave a cruise of length ≥ 0.
fn check_with(stage: &StepStage, down: &[f64], limits: &Limits) -> Result<(), DesignError> {
    check_amplitudes(stage, limits)?;
    let v = stage.final_velocity();
    check_velocity(stage, down)?;
    let stages = step_distance(0.0, stage.dtau, &stage.amplitudes) + step_distance(v, stage.dtau, down);
    cruise_length(stages, limits.distance, v, || {
        format!("; dtau = {} s is too long for this distance", stage.dtau)
    })?;
    Ok(())
}

/// The lowest and highest velocity of the steps `amps` of length `dtau` from `v0`, `v0`
/// included (the velocity is piecewise linear: its extremes are at the step ends).
pub fn velocity_range(v0: f64, dtau: f64, amps: &[f64]) -> (f64, f64) {
    let mut v = v0;
    let (mut low, mut high) = (v0, v0);
    for a in amps {
        v += a * dtau;
        low = low.min(v);
        high = high.max(v);
    }
    (low, high)
}

/// Fails when the velocity of the stage (from rest) or of the deceleration `down` (from the
/// stage's final velocity `v_f`) leaves `[0, v_f]` by more than rounding.
fn check_velocity(stage: &StepStage, down: &[f64]) -> Result<(), DesignError> {
    let v_f = stage.final_velocity();
    let (l1, h1) = velocity_range(0.0, stage.dtau, &stage.amplitudes);
    let (l2, h2) = velocity_range(v_f, stage.dtau, down);
    let (low, high) = (l1.min(l2), h1.max(h2));
    let tol = 1e-9 * v_f.abs();
    if low < -tol || high > v_f + tol {
        return Err(DesignError::Velocity {
            what: format!("the MSIC of dtau = {} s", stage.dtau),
            low,
            high,
            v_f,
        });
    }
    Ok(())
}

fn check_amplitudes(stage: &StepStage, limits: &Limits) -> Result<(), DesignError> {
    let tol = 1e-12 * limits.a_max;
    if let Some((k, &a)) = stage
        .amplitudes
        .iter()
        .enumerate()
        .filter(|(_, a)| a.abs() > limits.a_max + tol)
        .max_by(|x, y| x.1.abs().total_cmp(&y.1.abs()))
    {
        return Err(DesignError::Amplitude {
            dtau: stage.dtau,
            index: k + 1,
            value: a.abs(),
            a_max: limits.a_max,
            smallest: None,
        });
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::{Equivalent, ModelKind, Params};

    fn designer() -> MsicDesigner {
        MsicDesigner::new(&Plant::new(Equivalent::new(&Params::default()), ModelKind::Linear)).unwrap()
    }

    #[test]
    fn velocity_range_includes_the_start_and_every_step_end() {
        assert_eq!(velocity_range(0.0, 0.5, &[2.0, -4.0, 2.0]), (-1.0, 1.0));
        assert_eq!(velocity_range(0.5, 1.0, &[-0.25]), (0.25, 0.5));
    }

    #[test]
    fn a_stage_whose_velocity_leaves_0_v_f_is_refused() {
        // at dtau = 0.05 s the steps alternate by several m/s²: with a_max out of the way,
        // the velocity bound is what refuses the stage
        let limits = Limits { distance: 10.0, v_max: 0.3, a_max: 1e6, decel: Decel::Negated };
        let err = designer().design_feasible(0.05, &limits).unwrap_err();
        assert!(matches!(err, DesignError::Velocity { .. }), "{err}");
        assert!(err.to_string().contains("[0, v_f = 0.3000 m/s]"), "{err}");
    }

    #[test]
    fn a_short_move_scales_the_full_speed_stage_by_v_f() {
        let d = designer();
        let limits = Limits { distance: 0.001, v_max: 0.3, a_max: 0.9, decel: Decel::Negated };
        let stage = d.fastest(0.01, &limits).unwrap();
        let v_f = stage.final_velocity();
        // the equations are linear in v_f: the same stage as at v_max, scaled
        let full = d.design(stage.dtau, 0.3).unwrap();
        for (a, b) in stage.amplitudes.iter().zip(&full.amplitudes) {
            assert!((a - b * v_f / 0.3).abs() < 1e-12 * b.abs().max(1.0), "{a} vs {b}");
        }
        // 1 mm is far too short for the amplitudes to bind: both stages cover d, v_f t_a = d
        assert!((v_f * stage.duration() - 0.001).abs() < 1e-15, "v_f = {v_f}, t_a = {}", stage.duration());
    }
}
