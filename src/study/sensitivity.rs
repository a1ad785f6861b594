//! Robustness to modelling errors (the paper's Fig. 13, MODEL.md §8): commands
//! designed for the modelled depth `h_m` (or cable length `a_m`) run on plants
//! whose actual value is `ratio · h_m`, `ratio` over 0.7…1.3. Each point is the
//! residual amplitude (eq. 15) at the end of the command in percent of TORB's on
//! the same actual plant; each curve's tolerance band is the interval of ratios
//! around 1 where it stays under 5 %.
//!
//! The plant of a curve has as many sloshing modes as the command's design
//! model (`n_design`, or the base plant's `n` when that is 0), so the study
//! isolates the error in `h` or `a`; [`super::modes`] studies unmodelled modes.

use super::sweep::{Progress, sweep};
use super::{StudyError, Testbed};
use crate::command::{CommandKind, DesignSpec, Plan, plan};
use crate::model::{ModelKind, Params};
use crate::sim::percent_of;
use std::collections::BTreeMap;

/// The parameter that differs between the design model and the plant.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Varied {
    /// The liquid level `h` (ratio `h_a/h_m`).
    Level,
    /// The cable length `a` (ratio `a_a/a_m`).
    Cable,
}

impl Varied {
    /// Its parameter name, as the FMU and the scripts spell it.
    pub fn name(self) -> &'static str {
        match self {
            Varied::Level => "h",
            Varied::Cable => "a",
        }
    }

    /// `"h"` or `"a"`.
    pub fn parse(name: &str) -> Result<Self, StudyError> {
        match name {
            "h" => Ok(Varied::Level),
            "a" => Ok(Varied::Cable),
            other => Err(StudyError::setting(
                "vary",
                format!("{other:?}"),
                "\"h\" (liquid level) or \"a\" (cable length)",
            )),
        }
    }

    fn value(self, p: &Params) -> f64 {
        match self {
            Varied::Level => p.level,
            Varied::Cable => p.cable,
        }
    }

    fn scaled(self, p: &Params, ratio: f64) -> Params {
        match self {
            Varied::Level => Params { level: ratio * p.level, ..p.clone() },
            Varied::Cable => Params { cable: ratio * p.cable, ..p.clone() },
        }
    }
}

/// One run: the plant's actual/modelled ratio and what the command left there.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Point {
    pub ratio: f64,
    /// Residual amplitude (eq. 15) at the end of the command [-].
    pub residual: f64,
    /// TORB's residual amplitude on the same plant [-].
    pub torb_residual: f64,
    /// `residual` in percent of `torb_residual`.
    pub percent: f64,
}

/// The interval of ratios around 1 where a curve stays under the threshold, its ends
/// interpolated linearly between grid points; an end at the edge of the grid is `open`
/// (the band reaches at least that far).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Band {
    pub lo: f64,
    pub hi: f64,
    pub open_lo: bool,
    pub open_hi: bool,
}

impl Band {
    pub fn width(&self) -> f64 {
        self.hi - self.lo
    }
}

/// One command's sensitivity curve.
#[derive(Clone, Debug, PartialEq)]
pub struct Curve {
    pub label: String,
    pub kind: CommandKind,
    /// Modes of the design model (and of the plant it runs on).
    pub n_design: usize,
    /// Step length of the MSIC \[s\] (0 for commands without equal steps).
    pub dtau: f64,
    /// Maneuver time `T` and acceleration stage `t_a` of the command \[s\].
    pub duration: f64,
    pub accel_end: f64,
    /// One point per ratio, in the order given.
    pub points: Vec<Point>,
    /// The 5 % band ([`band`]); `None` when even the nearest ratio to 1 is above it.
    pub band: Option<Band>,
}

/// The tolerance band of `points` (ratio, percent) sorted by ratio: the run of points
/// under `threshold` around the ratio nearest 1, with linearly interpolated ends.
pub fn band(points: &[(f64, f64)], threshold: f64) -> Option<Band> {
    let k =
        (0..points.len()).min_by(|&i, &j| (points[i].0 - 1.0).abs().total_cmp(&(points[j].0 - 1.0).abs()))?;
    // NaN counts as above the threshold
    if points[k].1.is_nan() || points[k].1 > threshold {
        return None;
    }
    let crossing = |inside: (f64, f64), outside: (f64, f64)| {
        let s = (threshold - inside.1) / (outside.1 - inside.1);
        if s.is_finite() { inside.0 + s.clamp(0.0, 1.0) * (outside.0 - inside.0) } else { inside.0 }
    };
    let mut lo = k;
    while lo > 0 && points[lo - 1].1 <= threshold {
        lo -= 1;
    }
    let mut hi = k;
    while hi + 1 < points.len() && points[hi + 1].1 <= threshold {
        hi += 1;
    }
    Some(Band {
        lo: if lo == 0 { points[0].0 } else { crossing(points[lo], points[lo - 1]) },
        hi: if hi + 1 == points.len() { points[hi].0 } else { crossing(points[hi], points[hi + 1]) },
        open_lo: lo == 0,
        open_hi: hi + 1 == points.len(),
    })
}

/// The 5 % level of MODEL.md §6.
pub const BAND_PERCENT: f64 = 5.0;

/// Designs each `(label, spec)` for the modelled plant `base` and runs it, and TORB, on
/// the plants `varied = ratio · base` for every ratio (`kind` equations, from rest).
pub fn sensitivity(
    base: &Params,
    varied: Varied,
    ratios: &[f64],
    cases: &[(String, DesignSpec)],
    kind: ModelKind,
    progress: Progress,
) -> Result<Vec<Curve>, StudyError> {
    if ratios.is_empty() || ratios.iter().any(|r| !(r.is_finite() && *r > 0.0)) {
        return Err(StudyError::setting(
            "ratios",
            format!("{ratios:?}"),
            "a non-empty list of finite actual/modelled ratios > 0",
        ));
    }
    base.validate().map_err(|source| StudyError::Param { what: "the modelled plant".into(), source })?;
    // the designs too are swept with a bar: a robust one takes seconds
    let designs = sweep("designing", cases, progress, |(label, spec)| {
        let spec = DesignSpec { h_design: base.level, a_design: base.cable, ..spec.clone() };
        let n = spec.design_params(base).n_modes;
        let plan = plan(base, &spec, &[]).map_err(StudyError::design(format!("{label:?}")))?;
        Ok((n, plan))
    })
    .into_iter()
    .collect::<Result<Vec<(usize, Plan)>, StudyError>>()?;
    // The actual plants: one per (modes, ratio), shared by every curve with those modes.
    let mut beds = BTreeMap::new();
    for &(n, _) in &designs {
        for (j, &r) in ratios.iter().enumerate() {
            if let std::collections::btree_map::Entry::Vacant(e) = beds.entry((n, j)) {
                let p = Params { n_modes: n, ..varied.scaled(base, r) };
                let what = format!("{} = {} ({} × modelled), n = {n}", varied.name(), varied.value(&p), r);
                e.insert(Testbed::new(&p, kind, &what)?);
            }
        }
    }
    let torb = plan(base, &DesignSpec { command: CommandKind::Torb, ..DesignSpec::default() }, &[])
        .map_err(StudyError::design("the TORB reference"))?;
    // Every run: (command, plant); TORB's first, then each curve's.
    let keys: Vec<(usize, usize)> = beds.keys().copied().collect();
    let mut runs: Vec<(&Plan, (usize, usize))> = keys.iter().map(|&key| (&torb, key)).collect();
    for (n, plan) in &designs {
        runs.extend((0..ratios.len()).map(|j| (plan, (*n, j))));
    }
    let results = sweep("sensitivity", &runs, progress, |(plan, key)| beds[key].run(&plan.command, &[]));
    let mut results = results.into_iter().zip(&runs).map(|(r, (_, (n, j)))| {
        r.map(|o| o.residual).map_err(StudyError::sim(format!(
            "on {} = {} × modelled, n = {n}",
            varied.name(),
            ratios[*j]
        )))
    });
    let torb_residual: BTreeMap<(usize, usize), f64> = keys
        .iter()
        .map(|&key| Ok((key, results.next().expect("one TORB run per plant")?)))
        .collect::<Result<_, StudyError>>()?;
    designs
        .iter()
        .zip(cases)
        .map(|((n, plan), (label, spec))| {
            let points = ratios
                .iter()
                .enumerate()
                .map(|(j, &ratio)| {
                    let residual = results.next().expect("one run per ratio")?;
                    let torb_residual = torb_residual[&(*n, j)];
                    Ok(Point { ratio, residual, torb_residual, percent: percent_of(residual, torb_residual) })
                })
                .collect::<Result<Vec<Point>, StudyError>>()?;
            let mut sorted: Vec<(f64, f64)> = points.iter().map(|p| (p.ratio, p.percent)).collect();
            sorted.sort_by(|a, b| a.0.total_cmp(&b.0));
            Ok(Curve {
                label: label.clone(),
                kind: spec.command,
                n_design: *n,
                dtau: plan.dtau,
                duration: plan.command.duration(),
                accel_end: plan.command.accel_end(),
                band: band(&sorted, BAND_PERCENT),
                points,
            })
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::PI;

    /// ZV's residual ratio is |cos(πr/2)| (at ζ = 0): its 5 % band is
    /// `1 ± 2 asin(0.05)/π` exactly; the linear interpolation on a 0.01 grid is within 1e-4.
    #[test]
    fn band_of_the_zv_ratio_curve_is_its_analytic_interval() {
        let points: Vec<(f64, f64)> = (70..=130)
            .map(|k| {
                let r = k as f64 / 100.0;
                (r, 100.0 * (PI * r / 2.0).cos().abs())
            })
            .collect();
        let b = band(&points, 5.0).unwrap();
        let half = 2.0 * (0.05f64).asin() / PI;
        assert!((b.lo - (1.0 - half)).abs() < 1e-4 && (b.hi - (1.0 + half)).abs() < 1e-4, "{b:?}");
        assert!(!b.open_lo && !b.open_hi);
        assert!((b.width() - 2.0 * half).abs() < 2e-4);
    }

    #[test]
    fn band_reaching_the_grid_edge_is_open_and_none_when_above_at_one() {
        let flat = [(0.7, 1.0), (1.0, 0.0), (1.3, 1.0)];
        let b = band(&flat, 5.0).unwrap();
        assert_eq!((b.lo, b.hi, b.open_lo, b.open_hi), (0.7, 1.3, true, true));
        assert_eq!(band(&[(0.9, 6.0), (1.1, 7.0)], 5.0), None);
        assert_eq!(band(&[], 5.0), None);
    }

    #[test]
    fn bad_settings_are_named() {
        let p = Params::default();
        let err = sensitivity(&p, Varied::Level, &[], &[], ModelKind::Linear, Progress::Hidden).unwrap_err();
        assert!(err.to_string().contains("ratios"), "{err}");
        let err = Varied::parse("W").unwrap_err().to_string();
        assert!(err.contains("vary") && err.contains("\"W\""), "{err}");
    }
}
