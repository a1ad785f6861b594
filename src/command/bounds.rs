//! The work bounds of the designs (MODEL.md, "Work bounds"): what each design allocates
//! and computes, estimated from its settings before it starts, and refused above
//! [`MAX_DESIGN_BYTES`] or [`MAX_DESIGN_SECONDS`] with a message that names the settings that
//! make it large and what would fit. A failed allocation aborts the host and a loop that runs
//! for minutes holds it, and `catch_unwind` covers neither: the size has to be known first.
//!
//! [`super::plan_detailed`] checks it, so every caller does: the FMU at
//! fmi2ExitInitializationMode and at the getters that design in initialization mode, the
//! command line, rhai, each leg of a maneuver. What each design is bounded by:
//!
//! - every command: the move lasts at least `d/v_max`, at most [`MAX_MOVE_SECONDS`];
//! - robust: its program of `m = t_a/dtau_grid` steps over the sampled plants (the maps,
//!   `m (2n + 2)` values a plant, and the program's `m(m − 1)` velocity rows whose factor is
//!   dense in the steps), estimated exactly in values and nonzeros;
//! - tozv: the multi-start Newton search on `2N + 1` switch times, `N` the coupled modes:
//!   at most [`MAX_TOZV_MODES`];
//! - msic, sine: the smallest-Δτ scan ([`super::msic::MAX_SCAN_POINTS`] points of one
//!   `(2n + 3)`-square system), the fit's sizes ([`super::sine::MAX_SINE_TERMS`],
//!   [`crate::model::MAX_MODES`]) and the sine stage's peak check (1 ms samples over `t_a`);
//! - the shapers and zvmm: the convolution's impulses ([`super::impulses::MAX_IMPULSES`],
//!   checked before it is formed) and ZVMM's Newton search ([`MAX_ZVMM_MODES`]);
//! - tozv for a short move: the scan of lower cruise speeds, at most [`MAX_TOZV_WORK`];
//! - auto: every candidate's own bound (each is checked as it is designed), and the
//!   candidates' work together within [`MAX_AUTO_SECONDS`]: the robust program's estimate
//!   beside those of TO ZV's and ZVMM's Newton searches and the sine fit's; a robust program
//!   larger than what the others leave is not designed (auto says so among its candidates).
//!
//! A designed command is checked too ([`check_plan`]): every time, amplitude, velocity and
//! position finite, the move within [`MAX_MOVE_SECONDS`], so that no caller is handed an
//! infinite `T` as a design.

use super::catalog::CommandKind;
use super::error::{DesignError, WorkRefusal};
use super::plan::{DesignSpec, Plan};
use super::profile::Shape;
use super::robust::{self, StageCounts};
use crate::model::Params;

/// Most memory one design may allocate \[bytes\] (256 MiB).
pub const MAX_DESIGN_BYTES: f64 = 256.0 * MIB;

/// Most time one design may take on the reference machine (2 cores, the one of
/// `docs/speed.md`) \[s\]: an FMU call that designs stays well within the 5 s an importer
/// may allow a call.
pub const MAX_DESIGN_SECONDS: f64 = 4.0;

/// Longest move a design may plan \[s\] (about 32 years): at 1e9 s an `f64` time resolves
/// 1.2e-7 s, still far below the shortest step of a command; a run of the FMU reaches at
/// most as far (its horizon is this bound).
pub const MAX_MOVE_SECONDS: f64 = 1e9;

/// Most coupled modes TO ZV brings to rest (`shaper_modes`, or `n_design + 1`): its search
/// runs Newton on `2N + 1` switch times from a fixed set of starts, `C(8, ⌊N/2⌋)·40`
/// symmetric ones and 240 general ones. Measured on the reference machine under load (wall
/// time at about 40 % of a core, Table 1's move): 8 modes 2.6 s, 10 modes 2.9 s, 12 modes
/// 1.7 s; 14 modes 4.6 s, 18 modes 6.7 s, 25 modes 10.7 s, 31 modes 16.7 s.
pub const MAX_TOZV_MODES: usize = 12;

/// Most work TO ZV's searches may do together, in Newton starts × unknowns³ (`(2N + 1)³`):
/// one search on [`MAX_TOZV_MODES`] modes has at most `C(8, 6)·40 + 240 = 1360` starts on 25
/// unknowns, 2.1e7, and always fits; a short move's scan of lower cruise speeds (up to 90 more
/// searches) stops here. About 3 s on the reference machine.
pub const MAX_TOZV_WORK: f64 = 3e7;

/// Most coupled modes ZVMM designs for: 600 Newton starts on `2N + 1` unknowns. Measured on
/// the reference machine (CPU time): 6 modes 0.3 s, 11 modes 1.1 s, 21 modes 2.9 s, 31 modes
/// 6.7 s, 41 modes 15 s.
pub const MAX_ZVMM_MODES: usize = 16;

/// Most time `command = auto` may take on the reference machine \[s\]: it designs every
/// other command, so its bound is its own, above one design's [`MAX_DESIGN_SECONDS`].
pub const MAX_AUTO_SECONDS: f64 = 5.0;

/// The sine fit's time on the reference machine \[s\]: its sizes are fixed by
/// [`super::sine::MAX_SINE_TERMS`] and [`crate::model::MAX_MODES`] (Table 1's default fit, 30
/// modes and 6 terms: 0.56 s of wall time, with the rest of its design).
const SINE_SECONDS: f64 = 1.0;

/// Seconds per Newton start × unknowns³ of TO ZV's and ZVMM's searches on the reference
/// machine (TO ZV on 8 modes, 3 040 starts on 17 unknowns: about 1.5 s of CPU).
const NEWTON_SECONDS_PER_WORK: f64 = 1e-7;

const MIB: f64 = 1024.0 * 1024.0;

/// What a design allocates and computes at most, estimated from its settings.
#[derive(Clone, Debug, PartialEq)]
pub struct Work {
    /// Memory \[bytes\].
    pub bytes: f64,
    /// Time on the reference machine \[s\].
    pub seconds: f64,
}

/// Seconds per multiply-add of the robust program's interior-point iterations on the reference
/// machine (CPU time; Clarabel's sparse LDL on a block that is dense): fitted to single solves
/// of 240 to 600 steps on 1, 3 and 5 modes (0.27 s of CPU for 240 steps, 1 mode).
const ROBUST_SECONDS_PER_FLOP: f64 = 2e-9;

/// Interior-point iterations of one cone program (22 to 42 measured, 25 typical).
const ROBUST_ITERATIONS: f64 = 25.0;

/// Bytes per nonzero of the cone program: the triplets (24), the sparse matrix (16), the
/// solver's copy of it and of its transpose in the KKT matrix (32).
const ROBUST_BYTES_PER_NONZERO: f64 = 72.0;

/// The robust design's size at `m_max` steps: the maps of every plant, the end maps and the
/// program of `m_max` steps, its factor's dense block in the steps (the velocity rows couple
/// every pair of steps: `m³/3` multiply-adds a factorization, and each sample's cone rows add
/// a dense rank-2 update per mode), `solves` programs of at most that size.
fn robust_work(p: &Params, spec: &DesignSpec, plants: f64, m_max: f64, solves: f64) -> Work {
    let n = p.n_modes;
    let dim = (2 * n + 2) as f64;
    let spill = spec.spill_max > 0.0;
    let mirrored = spec.decel == super::maneuver::Decel::Mirrored;
    let sampled = plants - 1.0;
    let columns = robust::column_values(n, plants, m_max);
    let ends = sampled * dim * m_max;
    let nonzeros = robust::program_nonzeros(n, sampled, m_max, spill, mirrored);
    let factor = 0.5 * m_max * m_max;
    let bytes = 8.0 * (columns + ends + factor) + ROBUST_BYTES_PER_NONZERO * nonzeros;
    let per_iteration = m_max.powi(3) / 3.0 + 2.0 * sampled * (n + 1) as f64 * m_max * m_max;
    let maps = plants * m_max * dim * dim * 2.0;
    Work { bytes, seconds: ROBUST_SECONDS_PER_FLOP * (solves * ROBUST_ITERATIONS * per_iteration + maps) }
}

/// Cone programs of `m_max` steps the robust design's work counts as: one (two with a spill
/// limit, when it cannot be met) for an explicit `t_a_target`; for the search, three: the
/// full-speed program, the doubling's last, and the bisection's, whose sizes mostly halve
/// (Table 1: 9 programs of up to 200 steps, 0.66 s of CPU, against 2.2 s estimated).
fn robust_solves(counts: &StageCounts, spill: bool) -> f64 {
    match counts.target {
        Some(_) => {
            if spill {
                2.0
            } else {
                1.0
            }
        }
        None => 3.0,
    }
}

/// Which settings make the robust stage long, in words.
fn robust_cause(p: &Params, spec: &DesignSpec, counts: &StageCounts) -> String {
    let grid = spec.dtau_grid;
    let t_max = counts.m_max * grid;
    if counts.target.is_some() {
        return format!("t_a_target = {} s makes the acceleration stage t_a = {t_max:.4} s", spec.t_a_target);
    }
    let t_min = counts.m_min * grid;
    let t_move = p.distance / p.v_max;
    if t_min >= t_max * (1.0 - 1e-9) {
        let why = if p.v_max / p.a_max <= (p.distance / p.a_max).sqrt() {
            format!("v_max/a_max = {:.4e} s", p.v_max / p.a_max)
        } else {
            format!("√(d/a_max) = {:.4e} s", (p.distance / p.a_max).sqrt())
        };
        format!("a_max = {} m/s² makes the acceleration stage t_a ≥ {why}", p.a_max)
    } else if t_move >= t_max * (1.0 - 1e-9) {
        format!(
            "d = {} m at v_max = {} m/s makes the fastest search try stages up to d/v_max = {t_move:.4e} s",
            p.distance, p.v_max
        )
    } else {
        format!(
            "the swing period (g = {} m/s², a = {} m) makes the fastest search try stages up to two \
             periods, {t_max:.4e} s",
            p.g, p.cable
        )
    }
}

fn robust_estimate(p: &Params, spec: &DesignSpec) -> Result<Work, DesignError> {
    robust_estimate_within(p, spec, "robust", MAX_DESIGN_SECONDS)
}

/// The robust design's work, refused above `seconds` (and [`MAX_DESIGN_BYTES`]) in the name of
/// `command` (robust itself, or auto designing it among the others).
fn robust_estimate_within(
    p: &Params,
    spec: &DesignSpec,
    command: &'static str,
    seconds: f64,
) -> Result<Work, DesignError> {
    let dp = spec.design_params(p);
    let rs = spec.robust_spec();
    robust::check(&dp, &rs)?;
    let counts = robust::stage_counts(&dp, &rs)?;
    let plants = robust::plant_count(&rs);
    let work = robust_work(&dp, spec, plants, counts.m_max, robust_solves(&counts, spec.spill_max > 0.0));
    if work.bytes <= MAX_DESIGN_BYTES && work.seconds <= seconds {
        return Ok(work);
    }
    // the most steps that fit both bounds (the work grows with m): what to ask for instead
    let fits = |m: f64| {
        let w = robust_work(
            &dp,
            spec,
            plants,
            m,
            robust_solves(&StageCounts { m_max: m, ..counts }, spec.spill_max > 0.0),
        );
        w.bytes <= MAX_DESIGN_BYTES && w.seconds <= seconds
    };
    let (mut lo, mut hi) = (1.0f64, counts.m_max);
    while hi - lo > 1.0 {
        let mid = (0.5 * (lo + hi)).floor();
        if fits(mid) { lo = mid } else { hi = mid }
    }
    let t_max = counts.m_max * spec.dtau_grid;
    let size = format!(
        "{} grid steps of dtau_grid = {} s × {} plants ({} sampled and the nominal) × {} values",
        counts.m_max,
        spec.dtau_grid,
        plants,
        plants - 1.0,
        2 * dp.n_modes + 2
    );
    Err(DesignError::Work(Box::new(WorkRefusal {
        command,
        cause: robust_cause(&dp, spec, &counts),
        size,
        amount: amount(&work),
        bound: bound(&work, seconds),
        fix: format!(
            "at most {lo} steps fit: raise dtau_grid to at least {:.3e} s, or shorten the stage (a larger \
             a_max, a shorter d, or t_a_target), or sample fewer plants (robust_samples)",
            t_max / lo
        ),
    })))
}

/// The figure that is above its bound, in words.
fn amount(w: &Work) -> String {
    if w.bytes > MAX_DESIGN_BYTES {
        format!("{:.4e} MiB", w.bytes / MIB)
    } else {
        format!("about {:.4e} s of work", w.seconds)
    }
}

fn bound(w: &Work, seconds: f64) -> String {
    if w.bytes > MAX_DESIGN_BYTES {
        format!("{} MiB", MAX_DESIGN_BYTES / MIB)
    } else {
        format!("{} s", crate::digits::significant(seconds, 4))
    }
}

/// TO ZV's and ZVMM's Newton searches on `modes` coupled modes \[s\], each counted where its
/// own bound lets it run: TO ZV's first search at most `C(8, ⌊N/2⌋)·40 + 240` starts, ZVMM's
/// 600, each on `2N + 1` unknowns.
fn newton_seconds(modes: usize) -> f64 {
    let choose = |n: u64, k: u64| (0..k).fold(1u64, |c, i| c * (n - i) / (i + 1));
    let cube = ((2 * modes + 1) as f64).powi(3);
    let tozv =
        if modes <= MAX_TOZV_MODES { (choose(8, (modes / 2).min(8) as u64) * 40 + 240) as f64 } else { 0.0 };
    let zvmm = if modes <= MAX_ZVMM_MODES { 600.0 } else { 0.0 };
    NEWTON_SECONDS_PER_WORK * (tozv + zvmm) * cube
}

/// `command = auto`'s robust candidate: its program within what the others leave of
/// [`MAX_AUTO_SECONDS`] (the others' own bounds are checked as each is designed). Refused,
/// auto leaves robust out and says why among its candidates.
pub(crate) fn auto_robust_fits(p: &Params, spec: &DesignSpec) -> Result<(), DesignError> {
    let others = SINE_SECONDS + newton_seconds(shaped_modes(p, spec));
    let robust = DesignSpec { command: CommandKind::Robust, ..spec.clone() };
    robust_estimate_within(p, &robust, "auto (designing robust among the others)", MAX_AUTO_SECONDS - others)
        .map(|_| ())
}

/// `command = auto`: its robust settings valid (they choose its sampled plants and its
/// tolerance); each candidate's work is bounded as it is designed, robust's within what the
/// others leave ([`auto_robust_fits`]).
fn auto_check(p: &Params, spec: &DesignSpec) -> Result<(), DesignError> {
    robust::check(&spec.design_params(p), &spec.robust_spec())
}

/// The coupled modes the shaped commands and TO ZV cancel (`shaper_modes`, else all).
fn shaped_modes(p: &Params, spec: &DesignSpec) -> usize {
    let all = spec.design_params(p).n_modes + 1;
    if spec.shaper_modes == 0 { all } else { spec.shaper_modes.min(all) }
}

/// Checks the work of the design `spec` on `p` (both checked) against the bounds before it
/// starts.
pub fn check(p: &Params, spec: &DesignSpec) -> Result<(), DesignError> {
    let t_move = p.distance / p.v_max;
    if t_move.is_nan() || t_move > MAX_MOVE_SECONDS {
        return Err(DesignError::Work(Box::new(WorkRefusal {
            command: spec.command.name(),
            cause: format!("d = {} m at v_max = {} m/s", p.distance, p.v_max),
            size: "makes the move last at least d/v_max".into(),
            amount: format!("{t_move:.4e} s"),
            bound: format!("{MAX_MOVE_SECONDS:e} s (about 32 years: an f64 time resolves 1.2e-7 s there)"),
            fix: format!("at most d = {:.4e} m at this v_max", MAX_MOVE_SECONDS * p.v_max),
        })));
    }
    match spec.command {
        CommandKind::Robust => robust_estimate(p, spec).map(|_| ()),
        CommandKind::ToZv => {
            let modes = shaped_modes(p, spec);
            if modes > MAX_TOZV_MODES {
                return Err(too_many_modes("tozv", modes, MAX_TOZV_MODES));
            }
            Ok(())
        }
        CommandKind::Zvmm => {
            let modes = shaped_modes(p, spec);
            if modes > MAX_ZVMM_MODES {
                return Err(too_many_modes("zvmm", modes, MAX_ZVMM_MODES));
            }
            Ok(())
        }
        CommandKind::Sine => sine_check(spec),
        CommandKind::Auto => auto_check(p, spec),
        CommandKind::Torb | CommandKind::Msic | CommandKind::Shaped(_) => Ok(()),
    }
}

fn too_many_modes(command: &'static str, modes: usize, max: usize) -> DesignError {
    DesignError::Work(Box::new(WorkRefusal {
        command,
        cause: format!("{modes} coupled modes (n_modes or n_design + 1, or shaper_modes)"),
        size: format!("make its multi-start Newton search on {} unknowns", 2 * modes + 1),
        amount: format!("{modes} modes"),
        bound: format!("{max}-mode"),
        fix: format!(
            "set shaper_modes to at most {max} (the lowest modes carry the residual), or n_design to \
             at most {}",
            max - 1
        ),
    }))
}

/// Samples of the sine command's peak check: every 1 ms over both sine stages, each at most
/// the fitted MSIC's `(2 sine_n + 3) sine_dtau` long.
pub(crate) fn sine_peak_samples(spec: &DesignSpec) -> f64 {
    2.0 * (2 * spec.sine_n + 3) as f64 * spec.sine_dtau / 1e-3
}

/// Most samples the sine command's peak check takes (about a tenth of a second).
pub const MAX_PEAK_SAMPLES: f64 = 1e7;

fn sine_check(spec: &DesignSpec) -> Result<(), DesignError> {
    let samples = sine_peak_samples(spec);
    if samples > MAX_PEAK_SAMPLES {
        let steps = (2 * spec.sine_n + 3) as f64;
        return Err(DesignError::Work(Box::new(WorkRefusal {
            command: "sine",
            cause: format!("sine_dtau = {} s with sine_n = {}", spec.sine_dtau, spec.sine_n),
            size: format!(
                "makes the sine stages {:.4e} s long, their peak check at 1 ms",
                steps * spec.sine_dtau
            ),
            amount: format!("{samples:.4e} samples"),
            bound: format!("{MAX_PEAK_SAMPLES:e}-sample"),
            fix: format!(
                "at most sine_dtau = {:.4} s with sine_n = {}",
                MAX_PEAK_SAMPLES * 1e-3 / (2.0 * steps),
                spec.sine_n
            ),
        })));
    }
    Ok(())
}

/// Checks a designed command: every segment's times, its acceleration and the jib's velocity
/// and position at its ends finite, every step amplitude finite, the move within
/// [`MAX_MOVE_SECONDS`].
pub fn check_plan(command: CommandKind, plan: &Plan) -> Result<(), DesignError> {
    let c = &plan.command;
    let bad = |what: String| DesignError::NonFinite { command: command.name(), what };
    for (k, s) in c.segments().iter().enumerate() {
        let (v, x) = c.kinematics(s.end);
        let accel = match &s.shape {
            Shape::Const(a) => a.is_finite(),
            Shape::Sines(terms) => {
                terms.iter().all(|t| t.amplitude.is_finite() && t.omega.is_finite() && t.phase.is_finite())
            }
        };
        if !(s.start.is_finite() && s.end.is_finite() && accel && v.is_finite() && x.is_finite()) {
            return Err(bad(format!(
                "its piece {k} from t = {} s to {} s has an acceleration {}, and ends at v = {v} m/s, \
                 x = {x} m",
                s.start,
                s.end,
                if accel { "finite" } else { "not finite" }
            )));
        }
    }
    if let Some((k, a)) = plan.amplitudes.iter().enumerate().find(|(_, a)| !a.is_finite()) {
        return Err(bad(format!("its step amplitude A_{} = {a} m/s²", k + 1)));
    }
    if !plan.dtau.is_finite() {
        return Err(bad(format!("its step length dtau = {} s", plan.dtau)));
    }
    let t = c.duration();
    if t > MAX_MOVE_SECONDS {
        return Err(DesignError::Work(Box::new(WorkRefusal {
            command: command.name(),
            cause: "the designed move".into(),
            size: "lasts T".into(),
            amount: format!("{t:.4e} s"),
            bound: format!("{MAX_MOVE_SECONDS:e} s"),
            fix: "a shorter d or a higher v_max".into(),
        })));
    }
    Ok(())
}
