//! The multimode zero-vibration shaper (ZVMM), the paper's eq. (13).
//!
//! `m = N + 1` impulses `A_k` [-] at `0 = t_1 < … < t_m` \[s\] that cancel every
//! one of `N` damped modes `λ_j = −ζ_jω_j + iω_j√(1−ζ_j²)`:
//! `Σ_k A_k e^{ζ_jω_j t_k} sin(ω_{d,j} t_k) = 0` and the same with `cos`, for
//! every j, with `Σ A_k = 1` (the paper's `Σ A_k = a_max` against a unit
//! rigid-body command). That is `2N + 1` equations in the `2N + 1` unknowns
//! `A_1..A_m, t_2..t_m`, solved by Newton (written here, equivalently, as
//! `Σ_k A_k e^{λ_j(t_m − t_k)} = 0`, which stays bounded for damped modes).
//!
//! The system has many isolated solutions. The design runs Newton from a fixed
//! grid of starting sequences (durations from the slowest mode's half period
//! `π/ω_{d,1}`, the least any positive shaper can last, up to 1.5 times the
//! convolved ZV shaper's `Σ_j π/ω_{d,j}`) and keeps the shortest solution with
//! all `A_k > 0` (so `|ü| ≤ a_max` after convolution): the result is the
//! shortest found, and reproducible.

use super::error::DesignError;
use super::impulses::{Impulses, Mode};
use super::newton::{self, NewtonError};
use nalgebra::{Complex, DMatrix, DVector};
use std::f64::consts::PI;
use thiserror::Error;

/// Why no ZVMM sequence was found.
#[derive(Clone, Debug, PartialEq, Error)]
pub enum ZvmmError {
    #[error(
        "no ZVMM sequence of {impulses} positive impulses cancels the {modes} modes: Newton converged \
         from {converged} of {starts} starts, and {rejected} of those had a negative amplitude or \
         coincident times{last}",
        last = last.as_ref().map(|e| format!("; the last failure: {e}")).unwrap_or_default()
    )]
    NotFound {
        modes: usize,
        impulses: usize,
        starts: usize,
        converged: usize,
        rejected: usize,
        last: Option<NewtonError>,
    },
}

/// The designed ZVMM and how the search went.
#[derive(Clone, Debug, PartialEq)]
pub struct Zvmm {
    /// The shaper, `Σ A_k = 1`.
    pub impulses: Impulses,
    /// Newton runs started, converged, and converged to an admissible (positive, ordered) sequence.
    pub starts: usize,
    pub converged: usize,
    pub admissible: usize,
}

/// Residual tolerance of the Newton solve (the conditions are dimensionless, O(1)).
const TOL: f64 = 1e-13;

/// The shortest ZVMM found for `modes` (the swing and slosh modes of the design model).
pub fn zvmm(modes: &[Mode]) -> Result<Zvmm, DesignError> {
    if modes.is_empty() {
        return Err(DesignError::setting("shaper_modes", 0.0, "at least one mode to shape for"));
    }
    for m in modes {
        m.validate("mode")?;
    }
    let n = modes.len();
    let m = n + 1;
    let lambdas: Vec<Complex<f64>> = modes.iter().map(Mode::eigenvalue).collect();
    let slowest = modes.iter().map(Mode::damped).fold(f64::INFINITY, f64::min);
    let lower = PI / slowest;
    let upper = 1.5 * modes.iter().map(|md| PI / md.damped()).sum::<f64>();

    // unknowns x = [A_1..A_m, t_2..t_m]; equations: Re, Im of each mode, then Σ A − 1.
    let system = |x: &[f64], f: &mut DVector<f64>, j: &mut DMatrix<f64>| {
        let (a, t_rest) = x.split_at(m);
        let time = |k: usize| if k == 0 { 0.0 } else { t_rest[k - 1] };
        let t_m = time(m - 1);
        j.fill(0.0);
        for (p, &l) in lambdas.iter().enumerate() {
            let mut sum = Complex::new(0.0, 0.0);
            for k in 0..m {
                let e = (l * (t_m - time(k))).exp();
                let term = a[k] * e;
                sum += term;
                j[(2 * p, k)] = e.re;
                j[(2 * p + 1, k)] = e.im;
                if k > 0 && k < m - 1 {
                    let d = -l * term;
                    j[(2 * p, m + k - 1)] = d.re;
                    j[(2 * p + 1, m + k - 1)] = d.im;
                }
            }
            // ∂/∂t_m: every term but the last one depends on t_m − t_k
            let d = l * (sum - a[m - 1]);
            j[(2 * p, 2 * m - 2)] = d.re;
            j[(2 * p + 1, 2 * m - 2)] = d.im;
            f[2 * p] = sum.re;
            f[2 * p + 1] = sum.im;
        }
        f[2 * n] = a.iter().sum::<f64>() - 1.0;
        for k in 0..m {
            j[(2 * n, k)] = 1.0;
        }
    };
    let ordered = |x: &[f64]| {
        let t = &x[m..];
        t[0] > 0.0 && t.windows(2).all(|w| w[1] > w[0])
    };

    let mut best: Option<Impulses> = None;
    let (mut starts, mut converged, mut admissible) = (0, 0, 0);
    let mut last = None;
    let mut jitter = xorshift(0x2545_f491_4f6c_dd1d);
    const DURATIONS: usize = 100;
    const VARIANTS: usize = 6;
    for i in 0..DURATIONS {
        let t0 = lower * (upper / lower).powf(i as f64 / (DURATIONS - 1) as f64);
        for variant in 0..VARIANTS {
            let mut times: Vec<f64> = (0..m).map(|k| t0 * k as f64 / n as f64).collect();
            if variant > 0 {
                for t in &mut times[1..m - 1] {
                    *t += 0.3 * t0 / n as f64 * jitter();
                }
            }
            let amps = amplitude_guess(&lambdas, &times);
            let x0: Vec<f64> = amps.iter().copied().chain(times[1..].iter().copied()).collect();
            starts += 1;
            match newton::solve(&x0, system, ordered, TOL, 100) {
                Ok(root) => {
                    converged += 1;
                    let (a, t) = root.x.split_at(m);
                    let gap_ok = std::iter::once(0.0)
                        .chain(t.iter().copied())
                        .collect::<Vec<_>>()
                        .windows(2)
                        .all(|w| w[1] - w[0] > 1e-9);
                    if a.iter().all(|&v| v > 1e-9) && gap_ok {
                        admissible += 1;
                        let t_m = *t.last().unwrap();
                        if best.as_ref().is_none_or(|b| t_m < b.duration() - 1e-12) {
                            let times = std::iter::once(0.0).chain(t.iter().copied()).collect();
                            best = Some(Impulses { times, amplitudes: a.to_vec() });
                        }
                    }
                }
                Err(e) => last = Some(e),
            }
        }
    }
    match best {
        Some(impulses) => Ok(Zvmm { impulses, starts, converged, admissible }),
        None => Err(ZvmmError::NotFound {
            modes: n,
            impulses: m,
            starts,
            converged,
            rejected: converged - admissible,
            last,
        }
        .into()),
    }
}

/// Amplitudes for given times: least squares on the mode conditions with `Σ A = 1` imposed
/// (by a heavily weighted row), clipped to stay positive.
fn amplitude_guess(lambdas: &[Complex<f64>], times: &[f64]) -> Vec<f64> {
    let m = times.len();
    let t_m = times[m - 1];
    let rows = 2 * lambdas.len() + 1;
    let mut mat = DMatrix::zeros(rows, m);
    let mut rhs = DVector::zeros(rows);
    for (p, &l) in lambdas.iter().enumerate() {
        for (k, &t) in times.iter().enumerate() {
            let e = (l * (t_m - t)).exp();
            mat[(2 * p, k)] = e.re;
            mat[(2 * p + 1, k)] = e.im;
        }
    }
    let w = 1e3;
    for k in 0..m {
        mat[(rows - 1, k)] = w;
    }
    rhs[rows - 1] = w;
    let uniform = vec![1.0 / m as f64; m];
    let Ok(sol) = mat.svd(true, true).solve(&rhs, 1e-12) else { return uniform };
    let clipped: Vec<f64> = sol.iter().map(|a| a.max(0.05 / m as f64)).collect();
    let s: f64 = clipped.iter().sum();
    clipped.into_iter().map(|a| a / s).collect()
}

/// A deterministic sequence in [-1, 1) (xorshift64) for the starting points.
pub(crate) fn xorshift(seed: u64) -> impl FnMut() -> f64 {
    let mut s = seed;
    move || {
        s ^= s << 13;
        s ^= s >> 7;
        s ^= s << 17;
        (s >> 11) as f64 / (1u64 << 52) as f64 - 1.0
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn one_mode_gives_the_zv_shaper() {
        let mode = Mode { omega: 4.0, zeta: 0.05 };
        let z = zvmm(&[mode]).unwrap().impulses;
        let zv = super::super::shapers::shaper(super::super::shapers::ShaperKind::Zv, mode, 0.05).unwrap();
        assert_eq!(z.len(), 2);
        assert!((z.duration() - zv.duration()).abs() < 1e-10, "{z:?} vs {zv:?}");
        assert!((z.amplitudes[1] - zv.amplitudes[1]).abs() < 1e-10);
    }
}
