//! Which command for the uncertainty you have: every designed command, designed on the
//! nominal plant (the midpoint of the fill-level and cable-length ranges), run on plants
//! sampled across the ranges, ranked by its maneuver time `T` with the worst residual it
//! leaves there (% of TORB's on the same sampled plant, MODEL.md §6), the band of each
//! coupled mode's frequency it holds within the tolerance and the largest wall wave during
//! the move; the fastest command within the tolerance is recommended.
//!
//! A mode's band is read from the command's spectrum: on the linear model each coupled mode
//! of frequency `ω` is left with an amplitude proportional to `|U(ω)|`, `U(ω) = ∫₀ᵀ u(t)
//! e^{-iωt} dt`, so `|U(ω)| / |U_TORB(ω)|` is the residual of a mode moved to `ω` in percent of
//! TORB's. For a shaper applied to TORB it is the shaper's own `|Σ A_j e^{-iω t_j}|` (ZV:
//! `|cos(π ω / (2 ω_d))|` on an undamped mode), as Beckhoff's and Klipper's tables give it.

use super::sweep::{Progress, sweep};
use super::{StudyError, Testbed};
use crate::command::auto::candidates;
use crate::command::{Command, CommandKind, DesignSpec, Shape, plan};
use crate::model::{ModelKind, Params};
use crate::sim::{percent_of, residual_amplitude};

/// What `tune` is asked: the ranges of the uncertain parameters (absolute, metres), the
/// tolerance and the model the sampled plants are run on.
#[derive(Clone, Debug, PartialEq)]
pub struct TuneSpec {
    /// Fill level range `(lo, hi)` \[m\]; `None`: the plant's own level.
    pub h_range: Option<(f64, f64)>,
    /// Cable length range `(lo, hi)` \[m\]; `None`: the plant's own length.
    pub a_range: Option<(f64, f64)>,
    /// Worst residual allowed [% of TORB's].
    pub tol_percent: f64,
    pub model: ModelKind,
}

/// Plants sampled along one range alone, and along each of two.
pub const SAMPLES_ONE_RANGE: usize = 9;
pub const SAMPLES_TWO_RANGES: usize = 5;

/// One sampled plant and what a command left on it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TunePoint {
    /// The plant's fill level and cable length \[m\].
    pub h: f64,
    pub a: f64,
    /// Residual at the end of the command [% of TORB's on this plant].
    pub percent: f64,
    /// Largest wall wave height |δ| during the move \[m\].
    pub max_delta: f64,
}

/// The band of one coupled mode's frequency a command holds within the tolerance: from
/// `lo` to `hi` [% of the mode's nominal frequency, `lo` ≤ 0 ≤ `hi`]; `None` when even the
/// nominal frequency is above the tolerance.
pub type ModeBand = Option<(f64, f64)>;

/// One command as the table ranks it.
#[derive(Clone, Debug, PartialEq)]
pub struct Candidate {
    pub command: &'static str,
    /// The unit's start values beyond the plant's own and `h_design`/`a_design` that make it
    /// (`KEY=VALUE`, space-separated; enumerations by their item value).
    pub settings: String,
    /// Maneuver time \[s\].
    pub duration: f64,
    /// The worst of `points` [% of TORB's].
    pub worst_percent: f64,
    /// Per coupled mode of the nominal plant, swing mode first.
    pub bands: Vec<ModeBand>,
    /// The largest |δ| over `points` \[m\].
    pub max_delta: f64,
    pub recommended: bool,
    pub points: Vec<TunePoint>,
    /// The designed command itself.
    pub designed: Command,
}

/// The ranked table and its verdict.
#[derive(Clone, Debug, PartialEq)]
pub struct Tuning {
    /// Sorted by `T`, the fastest first.
    pub candidates: Vec<Candidate>,
    /// Commands that could not be designed on the nominal plant, with why.
    pub refused: Vec<(&'static str, String)>,
    /// The nominal plant and its coupled natural frequencies [rad/s].
    pub nominal: Params,
    pub omega: Vec<f64>,
    /// The recommendation in words.
    pub verdict: String,
}

fn check_range(name: &'static str, r: Option<(f64, f64)>) -> Result<(), StudyError> {
    match r {
        Some((lo, hi)) if !(lo.is_finite() && hi.is_finite() && lo > 0.0 && lo <= hi) => {
            Err(StudyError::setting(name, format!("{lo}:{hi}"), "LO:HI with 0 < LO ≤ HI, finite, in metres"))
        }
        _ => Ok(()),
    }
}

fn samples(range: Option<(f64, f64)>, own: f64, n: usize) -> Vec<f64> {
    match range {
        Some((lo, hi)) if hi > lo => (0..n).map(|k| lo + (hi - lo) * k as f64 / (n - 1) as f64).collect(),
        Some((lo, _)) => vec![lo],
        None => vec![own],
    }
}

/// Ranks every designed command over the plants `spec` spans ([module docs](self)); `base`
/// is the crane (its level and cable length are replaced by the ranges' midpoints) and
/// `design` the design settings every command shares.
pub fn tune(
    base: &Params,
    design: &DesignSpec,
    spec: &TuneSpec,
    progress: Progress,
) -> Result<Tuning, StudyError> {
    // the design plant is the ranges' midpoint: a design plant given beside them would be ignored
    for (name, v) in [("h_design", design.h_design), ("a_design", design.a_design)] {
        if v != 0.0 {
            return Err(StudyError::setting(
                name,
                v,
                "left unset: tune designs every command on the ranges' midpoint",
            ));
        }
    }
    check_range("h_range", spec.h_range)?;
    check_range("a_range", spec.a_range)?;
    if !(spec.tol_percent.is_finite() && spec.tol_percent > 0.0 && spec.tol_percent < 100.0) {
        return Err(StudyError::setting(
            "tol",
            spec.tol_percent,
            "a percentage of TORB's residual in (0, 100)",
        ));
    }
    let mid = |r: Option<(f64, f64)>, own: f64| r.map_or(own, |(lo, hi)| 0.5 * (lo + hi));
    let nominal =
        Params { level: mid(spec.h_range, base.level), cable: mid(spec.a_range, base.cable), ..base.clone() };
    let bed = Testbed::new(&nominal, spec.model, "the nominal plant")?;
    let n =
        if spec.h_range.is_some() && spec.a_range.is_some() { SAMPLES_TWO_RANGES } else { SAMPLES_ONE_RANGE };
    let plants: Vec<Params> = samples(spec.h_range, nominal.level, n)
        .iter()
        .flat_map(|&h| samples(spec.a_range, nominal.cable, n).into_iter().map(move |a| (h, a)))
        .map(|(h, a)| Params { level: h, cable: a, ..nominal.clone() })
        .collect();
    let beds: Vec<Testbed> = plants
        .iter()
        .map(|p| Testbed::new(p, spec.model, &format!("the plant h = {} m, a = {} m", p.level, p.cable)))
        .collect::<Result<_, _>>()?;
    // the robust command's sampled plants span the ranges (relative half-widths)
    let half = |r: Option<(f64, f64)>| r.map_or(0.0, |(lo, hi)| (hi - lo) / (hi + lo));
    // every command but auto, which is this table's verdict made inside the unit
    let designs: Vec<(CommandKind, DesignSpec)> = candidates()
        .map(|kind| {
            let mut s = DesignSpec {
                command: kind,
                h_design: nominal.level,
                a_design: nominal.cable,
                ..design.clone()
            };
            if kind == CommandKind::Robust {
                s.robust_h = half(spec.h_range);
                s.robust_a = half(spec.a_range);
            }
            (kind, s)
        })
        .collect();
    let designed = sweep("tune: designing", &designs, progress, |(_, s)| plan(&nominal, s, &[]));
    let torb = plan(&nominal, &DesignSpec { command: CommandKind::Torb, ..design.clone() }, &[])
        .map_err(StudyError::design("TORB, the reference"))?;
    let torb_residuals: Vec<f64> = sweep("tune: TORB on the sampled plants", &beds, progress, |b| {
        b.run(&torb.command, &[]).map(|o| o.residual)
    })
    .into_iter()
    .collect::<Result<_, _>>()
    .map_err(StudyError::sim("TORB on a sampled plant"))?;
    let mut refused = Vec::new();
    let mut ok: Vec<(CommandKind, &DesignSpec, Command)> = Vec::new();
    for ((kind, s), d) in designs.iter().zip(designed) {
        match d {
            Ok(p) => ok.push((*kind, s, p.command)),
            Err(e) => refused.push((kind.name(), e.to_string())),
        }
    }
    let cases: Vec<(usize, usize)> =
        (0..ok.len()).flat_map(|c| (0..beds.len()).map(move |b| (c, b))).collect();
    let runs = sweep("tune: commands on the sampled plants", &cases, progress, |&(c, b)| {
        let command = &ok[c].2;
        let mut sim = beds[b].rig.command(command, &[])?;
        let dt = (command.duration() / 2000.0).min(0.005);
        let r = sim.sample(command.duration(), dt)?;
        let residual = residual_amplitude(sim.state(), &beds[b].omega, beds[b].params().level);
        Ok::<_, crate::sim::RunError>((residual, r.max_delta()))
    });
    let mut runs = runs.into_iter();
    let mut candidates = Vec::new();
    for (kind, s, command) in &ok {
        let mut points = Vec::with_capacity(beds.len());
        for (b, bed) in beds.iter().enumerate() {
            let (residual, max_delta) = runs.next().expect("one run per command and plant").map_err(
                StudyError::sim(format!("{} on the plant h = {} m", kind.name(), bed.params().level)),
            )?;
            points.push(TunePoint {
                h: bed.params().level,
                a: bed.params().cable,
                percent: percent_of(residual, torb_residuals[b]),
                max_delta,
            });
        }
        let worst = points.iter().map(|p| p.percent).fold(0.0, f64::max);
        candidates.push(Candidate {
            command: kind.name(),
            settings: settings(*kind, s),
            duration: command.duration(),
            worst_percent: worst,
            bands: bed
                .omega
                .iter()
                .map(|&w| mode_band(command, &torb.command, w, spec.tol_percent))
                .collect(),
            max_delta: points.iter().map(|p| p.max_delta).fold(0.0, f64::max),
            recommended: false,
            points,
            designed: command.clone(),
        });
    }
    candidates.sort_by(|a, b| a.duration.total_cmp(&b.duration));
    let verdict = recommend(&mut candidates, spec.tol_percent);
    Ok(Tuning { candidates, refused, nominal, omega: bed.omega.clone(), verdict })
}

/// Along one range: the plants from half its width below it to half its width above (`n`
/// of them, the other parameter nominal; a plant the model refuses, e.g. a level above the
/// container, is left out) and, per candidate, its residual there [% of TORB's].
pub fn curves(
    t: &Tuning,
    axis: super::Varied,
    (lo, hi): (f64, f64),
    model: ModelKind,
    n: usize,
    progress: Progress,
) -> Result<(Vec<f64>, Vec<Vec<f64>>), StudyError> {
    let w = hi - lo;
    let xs: Vec<f64> = (0..n).map(|k| lo - 0.5 * w + 2.0 * w * k as f64 / (n - 1).max(1) as f64).collect();
    let beds: Vec<(f64, Testbed)> = xs
        .iter()
        .filter(|&&x| x > 0.0)
        .filter_map(|&x| {
            let p = match axis {
                super::Varied::Level => Params { level: x, ..t.nominal.clone() },
                super::Varied::Cable => Params { cable: x, ..t.nominal.clone() },
            };
            Testbed::new(&p, model, "a plant of the plot").ok().map(|b| (x, b))
        })
        .collect();
    let torb = t.candidates.iter().find(|c| c.command == CommandKind::Torb.name()).map(|c| &c.designed);
    let torb =
        torb.ok_or_else(|| StudyError::setting("tune", "without TORB", "a table with TORB, the reference"))?;
    let cases: Vec<(usize, usize)> =
        (0..=t.candidates.len()).flat_map(|c| (0..beds.len()).map(move |b| (c, b))).collect();
    let runs = sweep("tune: the plot's plants", &cases, progress, |&(c, b)| {
        let command = t.candidates.get(c).map_or(torb, |cd| &cd.designed);
        beds[b].1.run(command, &[]).map(|o| o.residual)
    });
    let runs: Vec<f64> =
        runs.into_iter().collect::<Result<_, _>>().map_err(StudyError::sim("a plant of the plot"))?;
    let m = beds.len();
    let torb_at = &runs[t.candidates.len() * m..];
    let percents = (0..t.candidates.len())
        .map(|c| (0..m).map(|b| percent_of(runs[c * m + b], torb_at[b])).collect())
        .collect();
    Ok((beds.iter().map(|(x, _)| *x).collect(), percents))
}

/// Marks the fastest candidate within `tol` as recommended, or else the closest one, and
/// says which and why.
fn recommend(candidates: &mut [Candidate], tol: f64) -> String {
    if let Some(c) = candidates.iter_mut().find(|c| c.worst_percent <= tol) {
        c.recommended = true;
        return format!(
            "recommended: {} — the fastest command within {tol} % of TORB's over the range (T = {:.4} s, worst {:.3} %)",
            c.command, c.duration, c.worst_percent
        );
    }
    let Some(best) = candidates.iter_mut().min_by(|a, b| a.worst_percent.total_cmp(&b.worst_percent)) else {
        return "no command could be designed on the nominal plant".into();
    };
    best.recommended = true;
    let held = best.points.iter().filter(|p| p.percent <= tol).count();
    format!(
        "no command holds {tol} % of TORB's over the whole range; the closest is {} (worst {:.3} %, T = {:.4} s), \
         within {tol} % on {held} of the {} sampled plants: narrow the range, or design robust for it",
        best.command,
        best.worst_percent,
        best.duration,
        best.points.len()
    )
}

/// The unit's start values that make `kind` as `s` designs it, beyond the plant's and the
/// design plant's own.
fn settings(kind: CommandKind, s: &DesignSpec) -> String {
    let mut out = vec![format!("command={}", kind.entry().value)];
    if kind == CommandKind::Robust {
        out.push(format!("robust_h={}", crate::digits::significant(s.robust_h, 6)));
        out.push(format!("robust_a={}", crate::digits::significant(s.robust_a, 6)));
    }
    out.join(" ")
}

/// `∫_{t0}^{t1} e^{iκt} dt` as (re, im).
fn exp_integral(kappa: f64, t0: f64, t1: f64) -> (f64, f64) {
    if kappa.abs() * (t1 - t0) < 1e-9 {
        return (t1 - t0, 0.0);
    }
    // (e^{iκt1} − e^{iκt0}) / (iκ) = (sin κt1 − sin κt0, cos κt0 − cos κt1) / κ
    (((kappa * t1).sin() - (kappa * t0).sin()) / kappa, ((kappa * t0).cos() - (kappa * t1).cos()) / kappa)
}

/// `|U(ω)|` of `command`: the magnitude of its acceleration's Fourier integral over
/// `[0, T]`, exact piece by piece (a constant, or a sum of sines: each `sin(Ωt + φ)` is
/// `(e^{i(Ωt+φ)} − e^{−i(Ωt+φ)}) / 2i`).
pub fn spectrum(command: &Command, omega: f64) -> f64 {
    let (mut re, mut im) = (0.0, 0.0);
    let mut t0 = 0.0;
    for (duration, shape) in command.pieces() {
        let t1 = t0 + duration;
        match &shape {
            Shape::Const(a) => {
                let (c, s) = exp_integral(-omega, t0, t1);
                re += a * c;
                im += a * s;
            }
            Shape::Sines(sines) => {
                for w in sines {
                    // A/(2i) [e^{iφ} ∫e^{i(Ω−ω)t} − e^{−iφ} ∫e^{−i(Ω+ω)t}]
                    let (c1, s1) = exp_integral(w.omega - omega, t0, t1);
                    let (c2, s2) = exp_integral(-(w.omega + omega), t0, t1);
                    let (cp, sp) = (w.phase.cos(), w.phase.sin());
                    let first = (cp * c1 - sp * s1, cp * s1 + sp * c1);
                    let second = (cp * c2 + sp * s2, cp * s2 - sp * c2);
                    let diff = (first.0 - second.0, first.1 - second.1);
                    // divided by 2i: (x + iy)/(2i) = (y − ix)/2
                    re += w.amplitude * diff.1 / 2.0;
                    im -= w.amplitude * diff.0 / 2.0;
                }
            }
        }
        t0 = t1;
    }
    re.hypot(im)
}

/// The residual of a mode moved to `omega` in percent of TORB's ([module docs](self)).
pub fn spectral_percent(command: &Command, torb: &Command, omega: f64) -> f64 {
    percent_of(spectrum(command, omega), spectrum(torb, omega))
}

/// The band of frequencies around `omega` where the mode's residual stays within `tol`
/// [% of `omega`], its ends interpolated between 0.5 % steps, searched to ±90 %.
pub fn mode_band(command: &Command, torb: &Command, omega: f64, tol: f64) -> ModeBand {
    let at = |s: f64| spectral_percent(command, torb, s * omega);
    if at(1.0) > tol {
        return None;
    }
    let edge = |dir: f64| {
        let (mut s, mut prev): (f64, f64) = (1.0, at(1.0));
        while (s - 1.0).abs() < 0.9 {
            let next_s = s + dir * 0.005;
            let next = at(next_s);
            if next > tol {
                // linear between the last point within and the first beyond
                let f = (tol - prev) / (next - prev);
                return 100.0 * (s + dir * 0.005 * f - 1.0);
            }
            (s, prev) = (next_s, next);
        }
        100.0 * (s - 1.0)
    };
    Some((edge(-1.0), edge(1.0)))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::command::ShaperKind;

    fn designed(kind: CommandKind, p: &Params) -> Command {
        plan(p, &DesignSpec { command: kind, ..DesignSpec::default() }, &[]).unwrap().command
    }

    /// `shaper` cancelling the lowest coupled mode (the swing) alone.
    fn on_the_swing_mode(shaper: ShaperKind, p: &Params) -> Command {
        let spec =
            DesignSpec { command: CommandKind::Shaped(shaper), shaper_modes: 1, ..DesignSpec::default() };
        plan(p, &spec, &[]).unwrap().command
    }

    /// One undamped swing mode: the residual ratio of ZV designed for `ω_d` is
    /// `|cos(π ω / (2 ω_d))|` at every `ω`, so its band within `tol` is
    /// `ω/ω_d ∈ [1 − x, 1 + x]`, `x = (2/π)·asin(tol/100)`.
    #[test]
    fn zv_leaves_cos_of_the_frequency_ratio_and_its_band_is_known_in_closed_form() {
        let p = Params { n_modes: 1, zeta: 0.0, ..Params::default() };
        let bed = Testbed::new(&p, ModelKind::Linear, "test").unwrap();
        let (zv, torb) = (designed(CommandKind::Shaped(ShaperKind::Zv), &p), designed(CommandKind::Torb, &p));
        // the shaper cancels every coupled mode; the lowest (swing) one is checked alone
        // where the other's impulses leave its own factor: ZV on both modes multiplies the
        // two cosines
        let w = &bed.omega;
        for s in [0.6, 0.8, 0.9, 1.1, 1.3] {
            let omega = s * w[0];
            let expected: f64 =
                w.iter().map(|wd| (std::f64::consts::PI * omega / (2.0 * wd)).cos().abs()).product();
            let got = spectral_percent(&zv, &torb, omega) / 100.0;
            assert!((got - expected).abs() < 1e-6, "at {s}·ω₁: {got} against {expected}");
        }
        // ZV on the swing mode alone: its band within 5 % is ±(2/π)·asin(0.05) = ±3.183 %
        let zv1 = on_the_swing_mode(ShaperKind::Zv, &p);
        let x = 100.0 * 2.0 / std::f64::consts::PI * 0.05f64.asin();
        let (lo, hi) = mode_band(&zv1, &torb, w[0], 5.0).unwrap();
        assert!((lo + x).abs() < 0.01 && (hi - x).abs() < 0.01, "band [{lo}, {hi}] % against ±{x} %");
    }

    #[test]
    fn zvd_holds_a_wider_band_than_zv_and_ei_leaves_v_tol_at_its_frequency() {
        let p = Params { n_modes: 1, zeta: 0.0, ..Params::default() };
        let bed = Testbed::new(&p, ModelKind::Linear, "test").unwrap();
        let torb = designed(CommandKind::Torb, &p);
        let zv = designed(CommandKind::Shaped(ShaperKind::Zv), &p);
        let zvd = designed(CommandKind::Shaped(ShaperKind::Zvd), &p);
        for &w in &bed.omega {
            let (a, b) = (mode_band(&zv, &torb, w, 5.0).unwrap(), mode_band(&zvd, &torb, w, 5.0).unwrap());
            assert!(b.0 < a.0 && b.1 > a.1, "ZVD's band {b:?} contains ZV's {a:?}");
        }
        // EI designed for v_tol leaves v_tol at the design frequency of one mode, times the
        // other mode's factor there (the EI of the other mode); with one mode cancelled alone
        let ei1 = on_the_swing_mode(ShaperKind::Ei, &p);
        let v_tol = DesignSpec::default().v_tol;
        let got = spectral_percent(&ei1, &torb, bed.omega[0]) / 100.0;
        assert!((got - v_tol).abs() < 1e-6, "EI leaves {got} at its design frequency, v_tol = {v_tol}");
    }

    #[test]
    fn the_recommended_command_holds_the_tolerance_on_every_sampled_plant_when_simulated_again() {
        let p = Params::default();
        let spec = TuneSpec {
            h_range: Some((0.02, 0.03)),
            a_range: None,
            tol_percent: 5.0,
            model: ModelKind::Nonlinear,
        };
        let t = tune(&p, &DesignSpec::default(), &spec, Progress::Hidden).unwrap();
        assert_eq!(t.candidates.iter().filter(|c| c.recommended).count(), 1);
        let r = t.candidates.iter().find(|c| c.recommended).unwrap();
        assert!(r.worst_percent <= 5.0, "{}", t.verdict);
        assert!(
            t.candidates.iter().all(|c| c.duration >= r.duration || c.worst_percent > 5.0),
            "the fastest within 5 %"
        );
        assert_eq!(r.points.len(), SAMPLES_ONE_RANGE);
        // every sampled plant again, on its own: the command and TORB, each simulated anew
        let kind = CommandKind::from_name(r.command).unwrap();
        let d = DesignSpec { command: kind, h_design: 0.025, a_design: p.cable, ..DesignSpec::default() };
        let command = plan(&Params { level: 0.025, ..p.clone() }, &d, &[]).unwrap().command;
        let torb = designed(CommandKind::Torb, &p);
        for pt in &r.points {
            let bed =
                Testbed::new(&Params { level: pt.h, ..p.clone() }, ModelKind::Nonlinear, "test").unwrap();
            let pct =
                percent_of(bed.run(&command, &[]).unwrap().residual, bed.run(&torb, &[]).unwrap().residual);
            assert!(pct <= 5.0 && (pct - pt.percent).abs() < 1e-6 * pct.max(1.0), "h = {}: {pct} %", pt.h);
        }
        assert!(t.candidates.windows(2).all(|w| w[0].duration <= w[1].duration), "sorted by T");
    }

    /// The closed-form integral over the pieces equals a fine quadrature of `u(t) e^{-iωt}`,
    /// for the constant pieces of the MSIC and the sums of sines of the sine command.
    #[test]
    fn the_spectrum_is_the_fourier_integral_of_the_acceleration() {
        let p = Params::default();
        for kind in [CommandKind::Msic, CommandKind::Sine] {
            let c = designed(kind, &p);
            for omega in [0.5, 3.8, 7.6, 20.0] {
                let steps = 400_000;
                let dt = c.duration() / steps as f64;
                let (mut re, mut im) = (0.0, 0.0);
                for k in 0..steps {
                    let t = (k as f64 + 0.5) * dt;
                    re += c.accel(t) * (omega * t).cos() * dt;
                    im -= c.accel(t) * (omega * t).sin() * dt;
                }
                let (got, want) = (spectrum(&c, omega), re.hypot(im));
                assert!(
                    (got - want).abs() < 1e-5 * want.max(1e-3),
                    "{kind:?} at ω = {omega}: {got} against {want}"
                );
            }
        }
    }

    #[test]
    fn bad_ranges_and_tolerances_are_named() {
        let p = Params::default();
        for (h, tol, name) in [
            (Some((0.03, 0.02)), 5.0, "h_range"),
            (Some((-0.01, 0.02)), 5.0, "h_range"),
            (None, 0.0, "tol"),
            (None, f64::NAN, "tol"),
        ] {
            let spec = TuneSpec { h_range: h, a_range: None, tol_percent: tol, model: ModelKind::Linear };
            let e = tune(&p, &DesignSpec::default(), &spec, Progress::Hidden).unwrap_err().to_string();
            assert!(e.contains(name), "{e}");
        }
        let spec = TuneSpec {
            h_range: Some((0.02, 0.03)),
            a_range: None,
            tol_percent: 5.0,
            model: ModelKind::Linear,
        };
        let e = tune(&p, &DesignSpec { h_design: 0.02, ..DesignSpec::default() }, &spec, Progress::Hidden)
            .unwrap_err();
        assert!(e.to_string().contains("h_design"), "{e}");
    }
}
