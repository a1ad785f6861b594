//! The time-optimal flexible-body command (TO ZV), the paper's eq. (14):
//! a bang–bang acceleration stage
//! `ü = a_max H(t−τ_1) + 2 a_max Σ_{i≥2} (−1)^{i−1} H(t−τ_i)` on `[0, t_a]`
//! (`τ_1 = 0`; `ü` in m/s², times in s), that is `+a_max, −a_max, +a_max, …,
//! +a_max` over `2N + 1` intervals for `N` modes, ending at `t_a`.
//!
//! The `2N + 1` unknowns `τ_2..τ_{2N+1}, t_a` solve the rest-to-rest
//! conditions of MODEL.md §4 on the LINEAR model: every mode at rest at `t_a` and
//! the jib at `v_f`. With `ü` piecewise constant, mode `λ` is at rest at
//! `t_a` iff `Σ_i c_i e^{λ(t_a − τ_i)} = 0`, where `c_i` are the jumps of
//! `ü/a_max` (`+1` at 0, `∓2` at the interior switches, `−1` at `t_a`): the
//! same zero-vibration conditions as a shaper's, with fixed amplitudes and
//! free times. The velocity condition is `a_max Σ_j ±(τ_{j+1} − τ_j) = v_f`.
//!
//! Newton's method solves them from a fixed grid of starting switch patterns
//! (stage lengths from `v_f/a_max` up to two swing periods more, `N` short
//! negative pulses spread over the stage). A solution counts if its times are
//! in order, the velocity never exceeds `v_f`, and both stages fit in `d`; the
//! shortest such `t_a` is kept. [`ToZv::stats`] says how many starts
//! converged, so that the failure rate can be reported.

use super::bounds::MAX_TOZV_WORK;
use super::error::{DesignError, WorkRefusal};
use super::impulses::Mode;
use super::maneuver::{Decel, cruise_length};
use super::msic::Limits;
use super::newton::{self, NewtonError};
use super::profile::{Command, Shape};
use super::zvmm::xorshift;
use nalgebra::{Complex, DMatrix, DVector};
use thiserror::Error;

/// Why no TO ZV stage was found.
#[derive(Clone, Debug, PartialEq, Error)]
pub enum ToZvError {
    #[error(
        "no bang–bang stage with {switches} switches brings the {modes} modes to rest at v_max = {v_max} m/s \
         with a_max = {a_max} m/s²: Newton converged from {converged} of {starts} starts \
         ({overshoot} of those leave [0, v_max], {too_long} exceed d = {d} m, {unordered} have switch \
         times out of order){last}",
        last = last.as_ref().map(|e| format!("; the last Newton failure: {e}")).unwrap_or_default()
    )]
    NotFound {
        modes: usize,
        switches: usize,
        v_max: f64,
        a_max: f64,
        d: f64,
        starts: usize,
        converged: usize,
        overshoot: usize,
        too_long: usize,
        unordered: usize,
        last: Option<NewtonError>,
    },
}

/// A bang–bang acceleration stage: `+a_max` from `switches[0] = 0`, the sign flipping
/// at every further switch, ending at `end`.
#[derive(Clone, Debug, PartialEq)]
pub struct BangBang {
    /// Acceleration magnitude [m/s²].
    pub a_max: f64,
    /// `τ_1 = 0, τ_2, …, τ_{2N+1}` \[s\].
    pub switches: Vec<f64>,
    /// End of the stage `t_a` \[s\].
    pub end: f64,
}

impl BangBang {
    /// Stage length `t_a` \[s\].
    pub fn duration(&self) -> f64 {
        self.end
    }

    /// The stage's `(duration, acceleration)` intervals.
    pub fn intervals(&self) -> Vec<(f64, f64)> {
        let mut bounds = self.switches.clone();
        bounds.push(self.end);
        bounds
            .windows(2)
            .enumerate()
            .map(|(i, w)| (w[1] - w[0], if i % 2 == 0 { self.a_max } else { -self.a_max }))
            .collect()
    }

    /// Velocity at the end of the stage [m/s].
    pub fn final_velocity(&self) -> f64 {
        self.intervals().iter().map(|(dt, a)| dt * a).sum()
    }

    /// Highest velocity reached during the stage [m/s] (at the end of a positive interval).
    pub fn peak_velocity(&self) -> f64 {
        self.velocity_range().1
    }

    /// Lowest and highest velocity during the stage from rest [m/s] (the velocity is
    /// piecewise linear: its extremes are at the switches).
    pub fn velocity_range(&self) -> (f64, f64) {
        let mut v: f64 = 0.0;
        let (mut low, mut high): (f64, f64) = (0.0, 0.0);
        for (dt, a) in self.intervals() {
            v += dt * a;
            low = low.min(v);
            high = high.max(v);
        }
        (low, high)
    }

    /// Distance covered by the stage from rest \[m\].
    pub fn distance(&self) -> f64 {
        let mut v = 0.0;
        let mut x = 0.0;
        for (dt, a) in self.intervals() {
            x += v * dt + 0.5 * a * dt * dt;
            v += a * dt;
        }
        x
    }

    /// Distance of the deceleration stage `decel` from the cruise velocity `v` [m].
    fn decel_distance(&self, decel: Decel, v: f64) -> f64 {
        match decel {
            // velocity v − v_a(s): v t_a − x_a
            Decel::Negated => v * self.end - self.distance(),
            // velocity v_a(t_a − s): x_a
            Decel::Mirrored => self.distance(),
        }
    }
}

/// The designed stage and how the search went.
#[derive(Clone, Debug, PartialEq)]
pub struct ToZv {
    pub stage: BangBang,
    pub stats: NewtonStats,
}

/// Counts of the multi-start Newton search.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct NewtonStats {
    /// Newton runs started.
    pub starts: usize,
    /// Runs that converged (to any root).
    pub converged: usize,
    /// Runs that did not converge, and the error of the first of them.
    pub failed: usize,
    pub first_failure: Option<NewtonError>,
    /// Converged roots rejected: out of order, outside `[0, v_f]` (above the cruise velocity
    /// or backwards), or too long for `d`.
    pub unordered: usize,
    pub overshoot: usize,
    pub too_long: usize,
    /// The least distance both stages of a root rejected as too long cover \[m\].
    pub shortest_rejected: Option<f64>,
}

const TOL: f64 = 1e-13;

/// The shortest TO ZV stage found for `modes` (the coupled modes of the design model)
/// within `limits` (`v_max`, `a_max`, `distance`, `decel`).
pub fn to_zv(modes: &[Mode], limits: &Limits) -> Result<ToZv, DesignError> {
    let (best, stats) = search(modes, limits)?;
    let n = modes.len();
    match best {
        Some(stage) => Ok(ToZv { stage, stats }),
        None => Err(ToZvError::NotFound {
            modes: n,
            switches: 2 * n + 1,
            v_max: limits.v_max,
            a_max: limits.a_max,
            d: limits.distance,
            starts: stats.starts,
            converged: stats.converged,
            overshoot: stats.overshoot,
            too_long: stats.too_long,
            unordered: stats.unordered,
            last: stats.first_failure,
        }
        .into()),
    }
}

/// The multi-start search of [`to_zv`]: the shortest admissible stage, if any, and the counts.
fn search(modes: &[Mode], limits: &Limits) -> Result<(Option<BangBang>, NewtonStats), DesignError> {
    if modes.is_empty() {
        return Err(DesignError::setting("shaper_modes", 0.0, "at least one mode to bring to rest"));
    }
    for m in modes {
        m.validate("mode")?;
    }
    let n = modes.len();
    let k = 2 * n + 1; // unknowns τ_2..τ_{2N+1}, t_a
    let lambdas: Vec<Complex<f64>> = modes.iter().map(Mode::eigenvalue).collect();
    let t_s = limits.v_max / limits.a_max;
    // jumps of ü/a_max at τ_1 = 0, τ_2.., t_a
    let jumps: Vec<f64> = (0..=k)
        .map(|i| match i {
            0 => 1.0,
            i if i == k => -1.0,
            i if i % 2 == 1 => -2.0,
            _ => 2.0,
        })
        .collect();
    let system = |y: &[f64], f: &mut DVector<f64>, j: &mut DMatrix<f64>| {
        let t_a = y[k - 1];
        let time = |i: usize| if i == 0 { 0.0 } else { y[i - 1] };
        j.fill(0.0);
        for (p, &l) in lambdas.iter().enumerate() {
            let mut sum = Complex::new(0.0, 0.0);
            for (i, &c) in jumps.iter().enumerate() {
                let term = c * (l * (t_a - time(i))).exp();
                sum += term;
                if i > 0 && i < k {
                    let d = -l * term;
                    j[(2 * p, i - 1)] = d.re;
                    j[(2 * p + 1, i - 1)] = d.im;
                }
            }
            let d = l * (sum - jumps[k]);
            j[(2 * p, k - 1)] = d.re;
            j[(2 * p + 1, k - 1)] = d.im;
            f[2 * p] = sum.re;
            f[2 * p + 1] = sum.im;
        }
        // velocity/a_max = ∫ü/a_max = −Σ c_i τ_i
        let mut v = 0.0;
        for (i, &c) in jumps.iter().enumerate().skip(1) {
            v -= c * time(i);
            j[(2 * n, i - 1)] = -c;
        }
        f[2 * n] = v - t_s;
    };
    let ordered = |y: &[f64]| y[0] > 0.0 && y.windows(2).all(|w| w[1] > w[0]);

    let swing_period = modes.iter().map(Mode::period).fold(0.0, f64::max);
    let mut stats = NewtonStats::default();
    let mut best: Option<BangBang> = None;
    // A converged full-system root: keep it if admissible and shorter than the best so far.
    let consider = |y: Vec<f64>, stats: &mut NewtonStats, best: &mut Option<BangBang>| {
        if !(y[0] > 1e-9 && y.windows(2).all(|w| w[1] - w[0] > 1e-9)) {
            stats.unordered += 1;
            return;
        }
        let mut switches = vec![0.0];
        switches.extend_from_slice(&y[..k - 1]);
        let stage = BangBang { a_max: limits.a_max, switches, end: y[k - 1] };
        // within [0, v_f]: with the negated deceleration (velocity v_f − v_a) either bound
        // broken would be the other broken there, i.e. the jib above v_f or backwards
        let (low, high) = stage.velocity_range();
        if high > limits.v_max * (1.0 + 1e-9) || low < -1e-9 * limits.v_max {
            stats.overshoot += 1;
            return;
        }
        let v = limits.v_max;
        let stages = stage.distance() + stage.decel_distance(limits.decel, v);
        if cruise_length(stages, limits.distance, v, String::new).is_err() {
            stats.too_long += 1;
            stats.shortest_rejected = Some(stats.shortest_rejected.map_or(stages, |s| s.min(stages)));
            return;
        }
        if best.as_ref().is_none_or(|b| stage.end < b.end - 1e-12) {
            *best = Some(stage);
        }
    };
    let run = |y0: &[f64], stats: &mut NewtonStats| {
        stats.starts += 1;
        match newton::solve(y0, &system, ordered, TOL, 100) {
            Ok(root) => {
                stats.converged += 1;
                Some(root.x)
            }
            Err(e) => {
                stats.failed += 1;
                stats.first_failure.get_or_insert(e);
                None
            }
        }
    };

    // Phase 1: symmetric roots of the undamped problem (at the damped frequencies), each
    // polished on the full damped system; for ζ = 0 the polish returns it unchanged.
    // Candidates come shortest first; damping moves a root by little, so the polish stops once
    // the undamped length exceeds the best polished one by 2 % of the longest period.
    for y0 in symmetric_candidates(modes, t_s, swing_period, &mut stats) {
        if best.as_ref().is_some_and(|b| y0[k - 1] > b.end + 0.02 * swing_period) {
            break;
        }
        if let Some(y) = run(&y0, &mut stats) {
            consider(y, &mut stats, &mut best);
        }
    }
    // Phase 2 (only if phase 1 found nothing): general starts, N negative pulses of equal
    // width centred at k t0/(N+1), jittered.
    if best.is_none() {
        let mut jitter = xorshift(0x9e37_79b9_7f4a_7c15);
        const LENGTHS: usize = 80;
        const VARIANTS: usize = 3;
        for i in 0..LENGTHS {
            let t0 = t_s + 2.0 * swing_period * (i + 1) as f64 / LENGTHS as f64;
            let width = (t0 - t_s) / (2 * n) as f64;
            let spacing = t0 / (n + 1) as f64;
            if width >= spacing {
                continue;
            }
            for variant in 0..VARIANTS {
                let mut y = Vec::with_capacity(k);
                for c in 1..=n {
                    let shift = if variant == 0 { 0.0 } else { 0.4 * (spacing - width) * jitter() };
                    let centre = c as f64 * spacing + shift;
                    y.push(centre - 0.5 * width);
                    y.push(centre + 0.5 * width);
                }
                y.push(t0);
                if let Some(y) = run(&y, &mut stats) {
                    consider(y, &mut stats, &mut best);
                }
            }
        }
    }
    Ok((best, stats))
}

/// Most cruise velocities the short-move search of [`to_zv_any_distance`] designs a stage for:
/// a downward scan in steps of 3 % (down to 0.16 v_max), then the bisection.
const SHORT_SCAN: usize = 60;
const SHORT_BISECTION: usize = 30;

/// [`to_zv`] for any `d > 0`: at `v_f = v_max` when its stages fit in `d`; else at the largest
/// `v_f < v_max` found whose stages do. `T = t_a(v_f) + d/v_f` with the negated deceleration,
/// and `t_a` grows more slowly than `v_f` (each interval lasts at most `v_f/a_max`, the swing
/// sets a floor), so the largest fitting `v_f` is the fastest. It is searched on
/// `v_max 0.97^k` and refined by bisection. Each of the `2N + 1` intervals at `±a_max` that
/// keep the velocity within `[0, v_f]` lasts at most `v_f/a_max`, so below some speed no stage
/// brings the modes to rest (for Table 1 below about 0.26 m/s): the scan stops at the first
/// speed with no stage at all, and the move is refused, naming the shortest distance a stage
/// found covers. A failure at `v_max` that is not about the distance is [`to_zv`]'s error.
pub fn to_zv_any_distance(modes: &[Mode], limits: &Limits) -> Result<ToZv, DesignError> {
    let (best, stats) = search(modes, limits)?;
    if let Some(stage) = best {
        return Ok(ToZv { stage, stats });
    }
    // only a move too short for the full-speed stages is tried at lower speeds
    let Some(mut d_min) = stats.shortest_rejected else {
        return to_zv(modes, limits);
    };
    // the work of the searches, Newton starts × unknowns³, bounded (`bounds::MAX_TOZV_WORK`): the
    // first search always fits (`bounds::MAX_TOZV_MODES`), the scan of lower speeds stops at it
    let per_start = ((2 * modes.len() + 1) as f64).powi(3);
    let mut work = stats.starts as f64 * per_start;
    let mut try_v = |v: f64| -> Result<(Option<ToZv>, bool), DesignError> {
        if work > MAX_TOZV_WORK {
            return Err(DesignError::Work(Box::new(WorkRefusal {
                command: "tozv",
                cause: format!(
                    "d = {} m is too short for the stage at v_max = {} m/s on {} modes, and the search \
                     for a lower cruise speed that fits",
                    limits.distance,
                    limits.v_max,
                    modes.len()
                ),
                size: format!("reached v_f = {v:.4} m/s with Newton starts × unknowns³"),
                amount: format!("{work:.4e}"),
                bound: format!("{MAX_TOZV_WORK:e}"),
                fix: "a longer d, fewer modes (shaper_modes), or a command that makes any d > 0 \
                      (msic, torb, robust, the shapers)"
                    .into(),
            })));
        }
        let (best, stats) = search(modes, &Limits { v_max: v, ..*limits })?;
        work += stats.starts as f64 * per_start;
        if let Some(s) = stats.shortest_rejected {
            d_min = d_min.min(s);
        }
        Ok((best.map(|stage| ToZv { stage, stats: stats.clone() }), stats.too_long > 0))
    };
    let (mut fail_v, mut found, mut lowest) = (limits.v_max, None, limits.v_max);
    for k in 1..=SHORT_SCAN {
        let v = limits.v_max * 0.97f64.powi(k as i32);
        lowest = v;
        match try_v(v)? {
            (Some(design), _) => {
                found = Some((v, design));
                break;
            }
            (None, true) => fail_v = v,
            // no stage at all at this speed (nor, the velocity bound says, below it)
            (None, false) => break,
        }
    }
    let Some((mut ok_v, mut best)) = found else {
        return Err(DesignError::ShortMove {
            command: "tozv",
            d: limits.distance,
            d_min,
            reason: format!(
                "its bang–bang stage at ±a_max = {} m/s² keeps the velocity within [0, v_f] only if each \
                 of its {} intervals lasts at most v_f/a_max, and no such stage with v_f from {lowest:.4} \
                 to {} m/s both brings the {} modes to rest and fits in d",
                limits.a_max,
                2 * modes.len() + 1,
                limits.v_max,
                modes.len()
            ),
        });
    };
    for _ in 0..SHORT_BISECTION {
        let mid = 0.5 * (ok_v + fail_v);
        match try_v(mid)? {
            (Some(design), _) => (ok_v, best) = (mid, design),
            (None, _) => fail_v = mid,
        }
    }
    Ok(best)
}

/// Roots of the undamped, time-symmetric problem (`τ_{2N+3−i} = t_a − τ_i`, modes at their
/// damped frequencies), as full unknown vectors `[τ_2..τ_{2N+1}, t_a]`, shortest first.
///
/// With the jumps antisymmetric about `t_a/2`, mode j is at rest iff
/// `G_j = Σ_{i≤N+1} c_i sin(ω_j(t_a/2 − τ_i)) = 0` (one real equation per mode), and the
/// velocity condition is `−2 Σ_{i≤N+1} c_i τ_i + t_a Σ_{i≤N+1} c_i = v_f/a_max`: `N + 1`
/// equations in `τ_2..τ_{N+1}, t_a`. Starts: stage lengths `t_s + 2T_1 i/L` (`T_1` the
/// longest period) and every choice of the first half's `⌊N/2⌋` notch centres on a grid
/// of `G` positions (plus the centre notch for odd N), all notches of the width that
/// gives `v_f`.
fn symmetric_candidates(modes: &[Mode], t_s: f64, t_1: f64, stats: &mut NewtonStats) -> Vec<Vec<f64>> {
    let n = modes.len();
    let omegas: Vec<f64> = modes.iter().map(Mode::damped).collect();
    // first-half jumps at τ_1 = 0, τ_2..τ_{N+1}
    let c: Vec<f64> = (0..=n)
        .map(|i| {
            if i == 0 {
                1.0
            } else if i % 2 == 1 {
                -2.0
            } else {
                2.0
            }
        })
        .collect();
    let c_sum: f64 = c.iter().sum();
    let system = |z: &[f64], f: &mut DVector<f64>, j: &mut DMatrix<f64>| {
        let t_a = z[n];
        let time = |i: usize| if i == 0 { 0.0 } else { z[i - 1] };
        j.fill(0.0);
        for (p, &w) in omegas.iter().enumerate() {
            let mut g = 0.0;
            let mut dg_dt = 0.0;
            for (i, &ci) in c.iter().enumerate() {
                let (sn, cs) = (w * (0.5 * t_a - time(i))).sin_cos();
                g += ci * sn;
                dg_dt += 0.5 * w * ci * cs;
                if i > 0 {
                    j[(p, i - 1)] = -ci * w * cs;
                }
            }
            f[p] = g;
            j[(p, n)] = dg_dt;
        }
        let mut v = t_a * c_sum - t_s;
        for (i, &ci) in c.iter().enumerate().skip(1) {
            v -= 2.0 * ci * time(i);
            j[(n, i - 1)] = -2.0 * ci;
        }
        f[n] = v;
        j[(n, n)] = c_sum;
    };
    let admissible =
        |z: &[f64]| z[0] > 0.0 && z[..n].windows(2).all(|w| w[1] > w[0]) && z[n - 1] < 0.5 * z[n];

    const LENGTHS: usize = 40;
    const GRID: usize = 8;
    let pairs = n / 2;
    let mut roots: Vec<Vec<f64>> = Vec::new();
    for combo in combinations(GRID, pairs) {
        for i in 1..=LENGTHS {
            let t_a = t_s + 2.0 * t_1 * i as f64 / LENGTHS as f64;
            let width = (t_a - t_s) / (2 * n) as f64;
            let half = 0.5 * t_a;
            let mut z = Vec::with_capacity(n + 1);
            for &g in &combo {
                let centre = (g as f64 + 0.5) / GRID as f64 * half;
                z.push(centre - 0.5 * width);
                z.push(centre + 0.5 * width);
            }
            if n % 2 == 1 {
                z.push(half - 0.5 * width);
            }
            z.push(t_a);
            if !admissible(&z) {
                continue;
            }
            stats.starts += 1;
            match newton::solve(&z, system, admissible, TOL, 100) {
                Ok(root) => {
                    stats.converged += 1;
                    let z = root.x;
                    if roots.iter().any(|r| (r[n] - z[n]).abs() < 1e-9 && (r[0] - z[0]).abs() < 1e-9) {
                        continue;
                    }
                    roots.push(z);
                }
                Err(e) => {
                    stats.failed += 1;
                    stats.first_failure.get_or_insert(e);
                }
            }
        }
    }
    roots.sort_by(|a, b| a[n].total_cmp(&b[n]));
    roots
        .into_iter()
        .map(|z| {
            let t_a = z[n];
            let mut y: Vec<f64> = z[..n].to_vec();
            y.extend(z[..n].iter().rev().map(|t| t_a - t));
            y.push(t_a);
            y
        })
        .collect()
}

/// All ascending `r`-element subsets of `0..g`.
fn combinations(g: usize, r: usize) -> Vec<Vec<usize>> {
    if r == 0 {
        return vec![Vec::new()];
    }
    let mut out = Vec::new();
    for first in 0..g {
        for mut rest in combinations(g - first - 1, r - 1) {
            for x in &mut rest {
                *x += first + 1;
            }
            rest.insert(0, first);
            out.push(rest);
        }
    }
    out
}

/// The rest-to-rest command: the bang–bang `stage`, cruise at its final velocity, and the
/// `decel` form of the stage (negated: the same intervals with the sign flipped; mirrored:
/// flipped and in reverse order).
pub fn bang_bang_rest_to_rest(stage: &BangBang, decel: Decel, d: f64) -> Result<Command, DesignError> {
    let v = stage.final_velocity();
    if v.is_nan() || v <= 0.0 {
        return Err(DesignError::setting("v_max", v, "a cruise velocity > 0 reached by the bang–bang stage"));
    }
    let stages = stage.distance() + stage.decel_distance(decel, v);
    let cruise = cruise_length(stages, d, v, || "; the TO ZV stage is too long for this distance".into())?;
    let up = stage.intervals();
    let down: Vec<(f64, f64)> = match decel {
        Decel::Negated => up.iter().map(|&(dt, a)| (dt, -a)).collect(),
        Decel::Mirrored => up.iter().rev().map(|&(dt, a)| (dt, -a)).collect(),
    };
    let pieces = up
        .iter()
        .map(|&(dt, a)| (dt, Shape::Const(a)))
        .chain(std::iter::once((cruise, Shape::Const(0.0))))
        .chain(down.into_iter().map(|(dt, a)| (dt, Shape::Const(a))));
    Ok(Command::from_pieces(pieces, stage.end))
}
