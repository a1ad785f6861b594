//! The smooth sine command, the paper's eq. (12):
//! `ü(t) = Σ_{k=1..M} A_k sin(Ω_k t + φ_k)` [m/s²] on the acceleration stage
//! `[0, t_a]` (`Ω_k` in rad/s, `φ_k` in rad, `t` in s from the command's
//! start), its `3M` parameters fitted in the least-squares sense to the steps
//! of a many-mode MSIC (the paper: n = 30 modes, `Δτ = 0.03` s, 63 steps,
//! M = 6).
//!
//! What is minimised is the mean square over the m steps of (mean of `ü` over
//! step k) − `A_k`, in closed form. Over one step,
//! `∫(ü − A_k)² dt = Δτ[(ū_k − A_k)² + Var_k(ü)]`: the continuous misfit adds
//! the within-step variance of the sines, which does not depend on the steps
//! and only rewards terms near the steps' Nyquist frequency `π/Δτ` (with it, a
//! ~100 rad/s term appears that excites the high slosh modes and leaves ~1 % of
//! TORB's residual instead of ~0.1 %). The continuous RMS misfit
//! `√((1/t_a)∫(ü − A_step)² dt)` is reported too (midpoint rule on
//! `SAMPLES_PER_STEP` cells per step, none straddling a step edge).
//!
//! The fit starts from a spectral guess, so that it is reproducible: on the
//! frequency grid `Ω = gπ/(2t_a)`, `g = 1 … m` (up to half the steps' Nyquist
//! frequency, `π/(2Δτ)`), the M frequencies are picked greedily, each the one
//! whose addition lowers the joint linear least-squares misfit most
//! (orthogonal matching pursuit on the sine/cosine pairs). All `3M`
//! parameters are then refined by L-BFGS (`argmin`, at most 3000 iterations)
//! with the exact gradient, in the form `a_k sin Ω_k t + b_k cos Ω_k t`.
//!
//! The paper's own fitted parameters (its Table 4) do not reproduce (MODEL.md §8, §9.4).
//!
//! Deceleration stages are again sums of sines (`Shape::Sines` uses absolute
//! time): starting at `t_0`, the negated stage `−ü(t − t_0)` has phases
//! `φ_k − Ω_k t_0 + π`; the mirrored stage `−ü(t_a − (t − t_0))` has phases
//! `−φ_k − Ω_k (t_0 + t_a)`.

use super::error::DesignError;
use super::maneuver::{Decel, StepStage, cruise_length};
use super::profile::{Command, Shape, Sine};
use argmin::core::{CostFunction, Executor, Gradient, State};
use argmin::solver::linesearch::MoreThuenteLineSearch;
use argmin::solver::quasinewton::LBFGS;
use nalgebra::{DMatrix, DVector};
use std::f64::consts::PI;
use thiserror::Error;

/// Misfit samples per step (midpoints of equal sub-intervals).
pub const SAMPLES_PER_STEP: usize = 16;

/// Why the fit failed.
#[derive(Clone, Debug, PartialEq, Error)]
pub enum SineFitError {
    #[error("the optimizer failed while fitting {terms} sines to {steps} steps: {reason}")]
    Optimizer { terms: usize, steps: usize, reason: String },
    #[error("the fitted frequency Omega_{index} = {omega} rad/s is not allowed: it must be > 0 and finite")]
    Frequency { index: usize, omega: f64 },
}

/// A fitted sine stage and how well it fits.
#[derive(Clone, Debug, PartialEq)]
pub struct SineFit {
    /// The terms `A_k sin(Ω_k t + φ_k)`, `A_k ≥ 0`, `Ω_k > 0`, by ascending `Ω_k`.
    pub terms: Vec<Sine>,
    /// Stage length `t_a` \[s\] (that of the steps).
    pub accel_end: f64,
    /// RMS misfit to the steps over `[0, t_a]`, `√((1/t_a)∫(ü − A_step)² dt)` [m/s²].
    pub rms_misfit: f64,
    /// RMS over the steps of (mean of `ü` over step k) − `A_k` [m/s²]: what the fit minimises.
    pub rms_step_misfit: f64,
    /// `rms_step_misfit` of the spectral starting guess [m/s²].
    pub initial_misfit: f64,
    /// Jib velocity at `t_a`, `∫₀^{t_a} ü dt` [m/s] (the steps reach `Δτ Σ A_k`).
    pub final_velocity: f64,
    /// Distance covered by the stage \[m\].
    pub distance: f64,
    /// L-BFGS iterations.
    pub iterations: u64,
}

impl SineFit {
    /// The stage as one segment shape.
    pub fn shape(&self) -> Shape {
        Shape::Sines(self.terms.clone())
    }
}

/// The least-squares problem in the parameters `[a_1, b_1, Ω_1, …]`: the residuals are
/// the means of the sine stage over the steps minus the step amplitudes.
struct Problem {
    dtau: f64,
    target: Vec<f64>,
}

/// Mean over `[t0, t0 + Δ]` of `sin Ωt` and `cos Ωt`, and their derivatives in `Ω`.
fn means(w: f64, t0: f64, dt: f64) -> [f64; 4] {
    let t1 = t0 + dt;
    let (s0, c0) = (w * t0).sin_cos();
    let (s1, c1) = (w * t1).sin_cos();
    let k = 1.0 / (w * dt);
    let ms = (c0 - c1) * k;
    let mc = (s1 - s0) * k;
    // d/dΩ [g(Ω)/(ΩΔ)] = g'(Ω)/(ΩΔ) − g(Ω)/(Ω²Δ)
    let dms = (t1 * s1 - t0 * s0) * k - ms / w;
    let dmc = (t1 * c1 - t0 * c0) * k - mc / w;
    [ms, mc, dms, dmc]
}

impl Problem {
    fn new(stage: &StepStage) -> Self {
        Problem { dtau: stage.dtau, target: stage.amplitudes.clone() }
    }

    fn residuals(&self, p: &[f64]) -> Vec<f64> {
        self.target
            .iter()
            .enumerate()
            .map(|(k, &y)| {
                let t0 = k as f64 * self.dtau;
                p.chunks_exact(3)
                    .map(|c| {
                        let [ms, mc, ..] = means(c[2], t0, self.dtau);
                        c[0] * ms + c[1] * mc
                    })
                    .sum::<f64>()
                    - y
            })
            .collect()
    }

    fn mean_square(&self, p: &[f64]) -> f64 {
        self.residuals(p).iter().map(|r| r * r).sum::<f64>() / self.target.len() as f64
    }

    /// Linear least squares for the sine/cosine amplitudes at fixed frequencies.
    fn linear_fit(&self, omegas: &[f64]) -> Option<Vec<f64>> {
        let mut mat = DMatrix::zeros(self.target.len(), 2 * omegas.len());
        for k in 0..self.target.len() {
            for (j, &w) in omegas.iter().enumerate() {
                let [ms, mc, ..] = means(w, k as f64 * self.dtau, self.dtau);
                mat[(k, 2 * j)] = ms;
                mat[(k, 2 * j + 1)] = mc;
            }
        }
        let rhs = DVector::from_column_slice(&self.target);
        let sol = mat.svd(true, true).solve(&rhs, 1e-12).ok()?;
        Some(omegas.iter().enumerate().flat_map(|(j, &w)| [sol[2 * j], sol[2 * j + 1], w]).collect())
    }
}

/// RMS over `[0, t_a]` of `ü(t) − A_step(t)`, by the midpoint rule on `SAMPLES_PER_STEP`
/// cells per step (no cell straddles a step edge).
fn continuous_rms(stage: &StepStage, sines: &[Sine]) -> f64 {
    let h = stage.dtau / SAMPLES_PER_STEP as f64;
    let shape = Shape::Sines(sines.to_vec());
    let mut sum = 0.0;
    for (k, &a) in stage.amplitudes.iter().enumerate() {
        for s in 0..SAMPLES_PER_STEP {
            let t = k as f64 * stage.dtau + (s as f64 + 0.5) * h;
            let r = shape.accel(t) - a;
            sum += r * r;
        }
    }
    (sum / (stage.amplitudes.len() * SAMPLES_PER_STEP) as f64).sqrt()
}

impl CostFunction for Problem {
    type Param = Vec<f64>;
    type Output = f64;
    fn cost(&self, p: &Vec<f64>) -> Result<f64, argmin::core::Error> {
        Ok(self.mean_square(p))
    }
}

impl Gradient for Problem {
    type Param = Vec<f64>;
    type Gradient = Vec<f64>;
    fn gradient(&self, p: &Vec<f64>) -> Result<Vec<f64>, argmin::core::Error> {
        let r = self.residuals(p);
        let scale = 2.0 / self.target.len() as f64;
        let mut g = vec![0.0; p.len()];
        for (k, &rk) in r.iter().enumerate() {
            let t0 = k as f64 * self.dtau;
            for (c, gc) in p.chunks_exact(3).zip(g.chunks_exact_mut(3)) {
                let [ms, mc, dms, dmc] = means(c[2], t0, self.dtau);
                gc[0] += scale * rk * ms;
                gc[1] += scale * rk * mc;
                gc[2] += scale * rk * (c[0] * dms + c[1] * dmc);
            }
        }
        Ok(g)
    }
}

/// Most sines a fit may have (`sine_terms`).
pub const MAX_SINE_TERMS: usize = 64;

/// Fits `terms` sines to the steps of `stage` (see the module doc).
pub fn fit_sines(stage: &StepStage, terms: usize) -> Result<SineFit, DesignError> {
    if !(1..=MAX_SINE_TERMS).contains(&terms) {
        return Err(DesignError::setting(
            "sine_terms",
            terms as f64,
            format!("an integer from 1 to {MAX_SINE_TERMS}"),
        ));
    }
    let m = stage.amplitudes.len();
    if m == 0 || !(stage.dtau.is_finite() && stage.dtau > 0.0) {
        return Err(DesignError::setting("dtau", stage.dtau, "a step length > 0 s with at least one step"));
    }
    let t_a = stage.duration();
    let problem = Problem::new(stage);
    let grid: Vec<f64> = (1..=m).map(|g| g as f64 * PI / (2.0 * t_a)).collect();
    // Greedy spectral guess: add the grid frequency that lowers the joint misfit most.
    let mut chosen: Vec<f64> = Vec::with_capacity(terms);
    let mut guess = Vec::new();
    for _ in 0..terms.min(grid.len()) {
        let mut best: Option<(f64, f64, Vec<f64>)> = None;
        for &w in grid.iter().filter(|w| !chosen.contains(w)) {
            let mut trial = chosen.clone();
            trial.push(w);
            if let Some(p) = problem.linear_fit(&trial) {
                let ms = problem.mean_square(&p);
                if best.as_ref().is_none_or(|b| ms < b.0) {
                    best = Some((ms, w, p));
                }
            }
        }
        let Some((_, w, p)) = best else { break };
        chosen.push(w);
        guess = p;
    }
    let initial_misfit = problem.mean_square(&guess).sqrt();
    let solver = LBFGS::new(MoreThuenteLineSearch::new(), 10)
        .with_tolerance_grad(1e-14)
        .and_then(|s| s.with_tolerance_cost(1e-15))
        .map_err(|e| optimizer_error(terms, m, e))?;
    let result = Executor::new(problem, solver)
        .configure(|s| s.param(guess.clone()).max_iters(3000))
        .run()
        .map_err(|e| optimizer_error(terms, m, e))?;
    let state = result.state();
    let best = state.get_best_param().cloned().unwrap_or(guess);
    let problem = Problem::new(stage);
    let rms_step_misfit = problem.mean_square(&best).sqrt();
    let mut sines = Vec::with_capacity(terms);
    for (index, c) in best.chunks_exact(3).enumerate() {
        let (a, b, w) = (c[0], c[1], c[2]);
        if !(w.is_finite() && w.abs() > 1e-9) {
            return Err(SineFitError::Frequency { index: index + 1, omega: w }.into());
        }
        // a sin Ωt + b cos Ωt = A sin(Ωt + φ) with A cos φ = a, A sin φ = b; Ω < 0 flips a.
        let (a, w) = if w < 0.0 { (-a, -w) } else { (a, w) };
        sines.push(Sine { amplitude: a.hypot(b), omega: w, phase: b.atan2(a) });
    }
    sines.sort_by(|x, y| x.omega.total_cmp(&y.omega));
    let rms_misfit = continuous_rms(stage, &sines);
    let command = Command::from_pieces([(t_a, Shape::Sines(sines.clone()))], t_a);
    let (final_velocity, distance) = command.kinematics(t_a);
    Ok(SineFit {
        terms: sines,
        accel_end: t_a,
        rms_misfit,
        rms_step_misfit,
        initial_misfit,
        final_velocity,
        distance,
        iterations: state.get_iter(),
    })
}

fn optimizer_error(terms: usize, steps: usize, e: argmin::core::Error) -> DesignError {
    SineFitError::Optimizer { terms, steps, reason: e.to_string() }.into()
}

/// Velocity samples per fitted step when [`speed_limited`] looks for the stage's extremes (the
/// fitted frequencies stay below half the steps' Nyquist frequency: over 256 samples a period).
const VELOCITY_SAMPLES_PER_STEP: usize = 64;

/// Most of the stage's velocity change the fit may put after its velocity peak for
/// [`speed_limited`] to end the stage there.
const MAX_TAIL: f64 = 1e-3;

/// The fitted stage `fit` (of `steps` steps) made to keep the jib within `[0, v_f]` and to fit
/// a move of `d` under `v_max` (`decel` its deceleration form).
///
/// A sum of sines fitted to steps can overshoot its final velocity slightly before `t_a` (the
/// paper's case: by 4e-5 of `v_f`, 18 ms before the end); with the negated deceleration the jib
/// would then run backwards by as much. The stage is ended at that peak instead, where
/// `ü = 0` (the acceleration stays continuous; what is cut is under `MAX_TAIL` of the
/// velocity change, and a fit that overshoots by more, or dips below 0, is refused). Then it is
/// scaled by `k = min(v_max/v_f, d/D)` (`D` the distance both stages cover): `v_f ≤ v_max`, and
/// a move too short for the stages at full speed cruises slower (the fit is linear in its
/// amplitudes, and so is every residual on the linear model).
pub fn speed_limited(
    fit: &SineFit,
    steps: usize,
    decel: Decel,
    v_max: f64,
    d: f64,
) -> Result<SineFit, DesignError> {
    let t_a = fit.accel_end;
    let stage = Command::from_pieces([(t_a, fit.shape())], t_a);
    let n = steps.max(1) * VELOCITY_SAMPLES_PER_STEP;
    let ts: Vec<f64> = (0..=n).map(|k| t_a * k as f64 / n as f64).collect();
    let motion = stage.motions(&ts);
    let low = motion.iter().map(|m| m.1).fold(f64::INFINITY, f64::min);
    let (peak_at, peak) = motion
        .iter()
        .enumerate()
        .fold((n, motion[n].1), |(i, p), (k, m)| if m.1 > p { (k, m.1) } else { (i, p) });
    let v_end = motion[n].1;
    let what = || format!("the {}-term sine stage", fit.terms.len());
    if low < -1e-9 * v_end.abs() || v_end <= 0.0 || peak - v_end > MAX_TAIL * v_end {
        return Err(DesignError::Velocity { what: what(), low, high: peak, v_f: v_end });
    }
    let mut out = fit.clone();
    if peak_at < n {
        // the peak between the neighbouring samples, where ü changes sign
        let (mut a, mut b) = (ts[peak_at.saturating_sub(1)], ts[peak_at + 1]);
        for _ in 0..60 {
            let mid = 0.5 * (a + b);
            if stage.accel(mid) > 0.0 { a = mid } else { b = mid }
        }
        let t_p = 0.5 * (a + b);
        let (v_p, x_p) = stage.kinematics(t_p);
        out.accel_end = t_p;
        out.final_velocity = v_p;
        out.distance = x_p;
    }
    let v = out.final_velocity;
    let down = match decel {
        Decel::Negated => v * out.accel_end - out.distance,
        Decel::Mirrored => out.distance,
    };
    let k = (v_max / v).min(d / (out.distance + down)).min(1.0);
    for s in &mut out.terms {
        s.amplitude *= k;
    }
    out.final_velocity *= k;
    out.distance *= k;
    Ok(out)
}

/// The deceleration stage of `fit` starting at `t0` (see the module doc).
pub fn decel_sines(fit: &SineFit, decel: Decel, t0: f64) -> Vec<Sine> {
    fit.terms
        .iter()
        .map(|s| match decel {
            Decel::Negated => Sine { phase: s.phase - s.omega * t0 + PI, ..*s },
            Decel::Mirrored => Sine { phase: -s.phase - s.omega * (t0 + fit.accel_end), ..*s },
        })
        .collect()
}

/// The rest-to-rest command: the sine stage, cruise at its final velocity for the length
/// that makes the move exactly `d`, and the `decel` form of the stage.
pub fn sine_rest_to_rest(fit: &SineFit, decel: Decel, d: f64) -> Result<Command, DesignError> {
    let v = fit.final_velocity;
    if v.is_nan() || v <= 0.0 {
        return Err(DesignError::setting("v_max", v, "a cruise velocity > 0 reached by the sine stage"));
    }
    let t_a = fit.accel_end;
    let down = match decel {
        Decel::Negated => v * t_a - fit.distance,
        Decel::Mirrored => fit.distance,
    };
    let cruise =
        cruise_length(fit.distance + down, d, v, || "; the sine stage is too long for this distance".into())?;
    let t0 = t_a + cruise;
    let pieces =
        [(t_a, fit.shape()), (cruise, Shape::Const(0.0)), (t_a, Shape::Sines(decel_sines(fit, decel, t0)))];
    Ok(Command::from_pieces(pieces, t_a))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// `ü = a sin(πt/τ)` on `[0, t_a]`: the velocity `aτ/π (1 − cos(πt/τ))` peaks at `τ`.
    fn half_sine(a: f64, tau: f64, t_a: f64) -> SineFit {
        let w = PI / tau;
        SineFit {
            terms: vec![Sine { amplitude: a, omega: w, phase: 0.0 }],
            accel_end: t_a,
            rms_misfit: 0.0,
            rms_step_misfit: 0.0,
            initial_misfit: 0.0,
            final_velocity: a / w * (1.0 - (w * t_a).cos()),
            distance: a / w * (t_a - (w * t_a).sin() / w),
            iterations: 0,
        }
    }

    #[test]
    fn a_stage_that_overshoots_its_final_velocity_ends_at_its_peak() {
        // past the peak by 1 % of tau: the velocity falls by 2.5e-4 of its peak before t_a
        let (a, tau) = (0.5, 1.0);
        let fit = half_sine(a, tau, 1.01 * tau);
        let out = speed_limited(&fit, 10, Decel::Negated, 1.0, 100.0).unwrap();
        assert!((out.accel_end - tau).abs() < 1e-9, "t_a = {}", out.accel_end);
        let v_peak = 2.0 * a * tau / PI;
        assert!((out.final_velocity - v_peak).abs() < 1e-12, "v_f = {}", out.final_velocity);
        assert!((out.distance - a * tau * tau / PI).abs() < 1e-12);
        // v_max below the peak, and a short move: the stage scaled to each
        let slow = speed_limited(&fit, 10, Decel::Negated, 0.5 * v_peak, 100.0).unwrap();
        assert!((slow.final_velocity - 0.5 * v_peak).abs() < 1e-12);
        assert!((slow.terms[0].amplitude - 0.5 * a).abs() < 1e-12);
        let short = speed_limited(&fit, 10, Decel::Negated, 1.0, 0.01).unwrap();
        // negated deceleration: both stages cover v_f t_a = d
        assert!((short.final_velocity * short.accel_end - 0.01).abs() < 1e-12);
    }

    #[test]
    fn a_stage_that_overshoots_by_more_than_the_tail_allowed_is_refused() {
        let fit = half_sine(0.5, 1.0, 1.2);
        let err = speed_limited(&fit, 10, Decel::Negated, 1.0, 100.0).unwrap_err();
        assert!(matches!(err, DesignError::Velocity { .. }), "{err}");
    }
}
