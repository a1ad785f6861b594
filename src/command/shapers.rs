//! The standard input shapers of motion-control practice, designed per
//! damped mode and convolved over several modes, for comparison with the
//! MSIC (they are applied to the TORB command, like the paper's ZVMM).
//!
//! For a mode of natural frequency `ω` [rad/s], damping `ζ`, damped period
//! `T_d = 2π/(ω√(1−ζ²))` and `K = e^{−ζπ/√(1−ζ²)}` (amplitudes normalised to
//! `Σ A_k = 1`, times in s):
//!
//! | shaper | times / T_d | amplitudes ∝ | V at the design frequency |
//! |---|---|---|---|
//! | ZV   | 0, ½        | 1, K | 0 |
//! | ZVD  | 0, ½, 1     | 1, 2K, K² | 0 (and dV/dω = 0) |
//! | ZVDD | 0, ½, 1, 3⁄2 | 1, 3K, 3K², K³ | 0 (and d²V/dω² = 0) |
//! | MZV  | 0, 3⁄8, ¾   | 1−1/√2, (√2−1)K_m, (1−1/√2)K_m², `K_m = K^{3/4}` | 0 |
//! | EI   | 0, ½, 1     | (1+V')/4, (1−V')K/2, (1+V')K²/4 | `v_tol` |
//! | 2-hump EI | 0, ½, 1, 3⁄2 | A_1, (½−A_1)K, (½−A_1)K², A_1K³ | 0 (humps at `v_tol`) |
//!
//! At `ζ = 0` the residual ratios are `|cos(πr/2)|`, `cos²(πr/2)`, `|cos³(πr/2)|` for
//! ZV, ZVD, ZVDD at frequency ratio `r = ω/ω_design` (ZVD and ZVDD are ZV convolved
//! with itself two and three times). EI (Singhose, Seering & Singer 1994) keeps `v_tol`
//! of the vibration at the design frequency with zeros on either side; with damping
//! the impulses are weighted by `K` as usual and `V' = v_tol (1+K)² / (4K² − v_tol(1−K)²)`
//! (`= v_tol` at `ζ = 0`) makes the residual at the design frequency exactly `v_tol`.
//! The 2-hump EI (Singhose, Seering & Singer 1997) has `X = (v_tol²(√(1−v_tol²)+1))^{1/3}`,
//! `A_1 = (3X² + 2X + 3v_tol²)/(16X)`: at `ζ = 0` both humps reach exactly `v_tol`; the
//! `K` weighting keeps the zero at the design frequency for `ζ > 0`, and the hump heights
//! then differ from `v_tol` by O(ζ).

use super::catalog::CommandKind;
use super::error::DesignError;
use super::impulses::{Impulses, Mode};
use super::profile::Command;
use super::torb::torb;
use std::f64::consts::SQRT_2;

/// Which standard shaper.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum ShaperKind {
    /// Zero vibration: 2 impulses over `T_d/2`.
    Zv,
    /// Zero vibration and derivative: 3 impulses over `T_d`.
    Zvd,
    /// Zero vibration, derivative and second derivative: 4 impulses over `3T_d/2`.
    Zvdd,
    /// Extra-insensitive (one hump, `v_tol` at the design frequency): 3 impulses over `T_d`.
    Ei,
    /// Two-hump extra-insensitive: 4 impulses over `3T_d/2`.
    Ei2,
    /// Modified ZV: 3 impulses over `3T_d/4`.
    Mzv,
}

impl ShaperKind {
    /// Every kind, in the one order of the shapers: the catalogue's and the FMU values'
    /// (`registry::SHAPER_ENUM`).
    pub const ALL: [ShaperKind; 6] =
        [ShaperKind::Zv, ShaperKind::Zvd, ShaperKind::Zvdd, ShaperKind::Ei, ShaperKind::Ei2, ShaperKind::Mzv];

    /// The name of its command in the catalogue (`"zv"`, `"zvd"`, …).
    pub fn name(&self) -> &'static str {
        CommandKind::Shaped(*self).name()
    }

    /// Whether the shaper uses the vibration tolerance `v_tol`.
    pub fn uses_v_tol(&self) -> bool {
        matches!(self, ShaperKind::Ei | ShaperKind::Ei2)
    }
}

/// Checks a vibration tolerance: `0 < v_tol < 1`.
pub fn validate_v_tol(v_tol: f64) -> Result<(), DesignError> {
    if !(v_tol.is_finite() && v_tol > 0.0 && v_tol < 1.0) {
        return Err(DesignError::setting("v_tol", v_tol, "a vibration tolerance with 0 < v_tol < 1"));
    }
    Ok(())
}

/// The shaper `kind` for one mode (`v_tol` is read by EI and 2-hump EI only).
pub fn shaper(kind: ShaperKind, mode: Mode, v_tol: f64) -> Result<Impulses, DesignError> {
    mode.validate("mode")?;
    if kind.uses_v_tol() {
        validate_v_tol(v_tol)?;
    }
    let t_d = mode.period();
    let s = (1.0 - mode.zeta * mode.zeta).sqrt();
    let k = (-mode.zeta * std::f64::consts::PI / s).exp();
    let (times, amps): (Vec<f64>, Vec<f64>) = match kind {
        ShaperKind::Zv => (vec![0.0, 0.5], vec![1.0, k]),
        ShaperKind::Zvd => (vec![0.0, 0.5, 1.0], vec![1.0, 2.0 * k, k * k]),
        ShaperKind::Zvdd => (vec![0.0, 0.5, 1.0, 1.5], vec![1.0, 3.0 * k, 3.0 * k * k, k.powi(3)]),
        ShaperKind::Mzv => {
            let km = k.powf(0.75);
            let a1 = 1.0 - 1.0 / SQRT_2;
            (vec![0.0, 0.375, 0.75], vec![a1, (SQRT_2 - 1.0) * km, a1 * km * km])
        }
        ShaperKind::Ei => {
            let v = v_tol * (1.0 + k).powi(2) / (4.0 * k * k - v_tol * (1.0 - k).powi(2));
            if !(v > 0.0 && v < 1.0) {
                return Err(DesignError::setting(
                    "v_tol",
                    v_tol,
                    format!("small enough for zeta = {}: the EI's middle impulse would be <= 0", mode.zeta),
                ));
            }
            (vec![0.0, 0.5, 1.0], vec![0.25 * (1.0 + v), 0.5 * (1.0 - v) * k, 0.25 * (1.0 + v) * k * k])
        }
        ShaperKind::Ei2 => {
            let v2 = v_tol * v_tol;
            let x = (v2 * ((1.0 - v2).sqrt() + 1.0)).cbrt();
            let a1 = (3.0 * x * x + 2.0 * x + 3.0 * v2) / (16.0 * x);
            let a2 = 0.5 - a1;
            (vec![0.0, 0.5, 1.0, 1.5], vec![a1, a2 * k, a2 * k * k, a1 * k.powi(3)])
        }
    };
    let sum: f64 = amps.iter().sum();
    Impulses::new(times.into_iter().map(|t| t * t_d).collect(), amps.into_iter().map(|a| a / sum).collect())
}

/// The shaper `kind` designed for each of `modes` and convolved: it cancels (or, for the EI
/// shapers, limits) the vibration of every one of them.
pub fn multi_mode_shaper(kind: ShaperKind, modes: &[Mode], v_tol: f64) -> Result<Impulses, DesignError> {
    if modes.is_empty() {
        return Err(DesignError::setting("shaper_modes", 0.0, "at least one mode to shape for"));
    }
    let shapers = modes.iter().map(|&m| shaper(kind, m, v_tol)).collect::<Result<Vec<_>, _>>()?;
    Impulses::convolve_all(&shapers, kind.name())
}

/// The TORB command over `d` at `v_max`, `a_max` convolved with `shaper` (`Σ A_k = 1`,
/// all `A_k ≥ 0`, so `|ü| ≤ a_max`). `T = d/v_f + v_f/a_max + t_m`.
pub fn shaped_torb(shaper: &Impulses, d: f64, v_max: f64, a_max: f64) -> Result<Command, DesignError> {
    let sum = shaper.sum();
    if (sum - 1.0).abs() > 1e-9 {
        return Err(DesignError::setting("shaper sum", sum, "impulse amplitudes summing to 1"));
    }
    if shaper.min_amplitude() < 0.0 {
        return Err(DesignError::setting(
            "shaper amplitude",
            shaper.min_amplitude(),
            "amplitudes >= 0 (a negative impulse could push |ü| above a_max)",
        ));
    }
    shaper.shape(&torb(d, v_max, a_max)?)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_shaper_cancels_or_limits_its_design_mode() {
        for zeta in [0.0, 0.01, 0.1] {
            let mode = Mode { omega: 5.0, zeta };
            for kind in ShaperKind::ALL {
                let s = shaper(kind, mode, 0.05).unwrap();
                assert!((s.sum() - 1.0).abs() < 1e-14);
                assert!(s.min_amplitude() > 0.0);
                let v = s.vibration(mode);
                let want = if kind == ShaperKind::Ei { 0.05 } else { 0.0 };
                assert!((v - want).abs() < 1e-12, "{kind:?} at zeta = {zeta}: V = {v}");
            }
        }
    }
}
