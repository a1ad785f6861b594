//! The robust, spill-limited command: an acceleration stage of many steps on
//! the actuator's sampling grid `Δ` (default 0.01 s, `m = t_a/Δ` steps),
//! designed by a second-order cone program (Clarabel).
//!
//! On the linear model every quantity is linear in the step amplitudes `A`:
//! the state at `t_a`, `x_a = Σ_k Φ^{m−k} Γ A_k`; the state at the end of the
//! move, `x(T) = e^{F(T−t_a)} x_a + M B` with `B` the deceleration steps
//! (`−A`, or `−A` reversed when mirrored); the wall wave height at every grid
//! instant, `δ_l = Σ_{k≤l} c Φ^{l−k} Γ A_k`. The columns `Φ^l Γ` come from one
//! recursion per sampled plant. The program is
//!
//! ```text
//! minimise  w
//! s.t.      residual_j(x_j(T)) ≤ w · residual_j(TORB)   every sampled plant j (eq. 15, a sum of 2-norms)
//!           x_nom(t_a) = 0   (x_nom(T) = 0 with the mirrored deceleration)   exact nominal rest
//!           Δ Σ A_k = v_f,   |A_k| ≤ a_max,   0 ≤ Δ Σ_{k≤l} A_k ≤ v_f   (every l)
//!           |δ_nom(t_l)| ≤ δ_max                                           (spill limit, optional)
//! ```
//!
//! over plants sampled at `h_a ∈ h_m [1 − ε_h, 1 + ε_h]` × `a_a ∈ a_m [1 − ε_a, 1 + ε_a]`.
//! The distance budget is `v_f t_a ≤ d` (both stages together cover `v_f t_a`; with the
//! mirrored deceleration an equality on the stage's distance makes it so): a short move
//! cruises at `v_f = min(v_max, d/t_a)`, and the TORB it is measured against is that of
//! the same move (triangular below `v_max²/a_max`). The jib's velocity stays within
//! `[0, v_f]` at every grid instant (linear constraints; it is piecewise linear, so
//! everywhere), which keeps the deceleration from running backwards.
//! With `t_a_target = 0` the shortest `t_a` on the grid whose worst case is within
//! the tolerance is found by bisection; an explicit `t_a_target` is designed as given.

use super::error::DesignError;
use super::maneuver::{Decel, StepStage};
use super::msic::velocity_range;
use super::profile::linear_state_at;
use super::torb::torb;
use crate::model::{Equivalent, Modal, ModelKind, Params, Plant, Zoh, residual_amplitude};
use clarabel::algebra::CscMatrix;
use clarabel::solver::{DefaultSettings, DefaultSolver, IPSolver, SolverStatus, SupportedConeT};
use nalgebra::{DMatrix, DVector};
use std::time::Instant;
use thiserror::Error;

/// Settings of the robust design.
#[derive(Clone, Debug, PartialEq)]
pub struct RobustSpec {
    /// Relative depth range `ε_h`: plants at `h_m (1 ± ε_h)` [-].
    pub eps_h: f64,
    /// Relative cable-length range `ε_a` [-].
    pub eps_a: f64,
    /// Samples per range (a range of 0 has one).
    pub samples: usize,
    /// Spill limit on `|δ|` of the nominal plant \[m\] (0: none).
    pub spill_max: f64,
    /// Acceleration stage length \[s\] (0: the shortest within `tol`).
    pub t_a_target: f64,
    /// Worst-case residual allowed when searching the shortest `t_a`, as a fraction of TORB's.
    pub tol: f64,
    /// Step length, the actuator's sampling grid `Δ` \[s\].
    pub grid: f64,
    pub decel: Decel,
}

/// Most sampled plants per range (`robust_samples`).
pub const MAX_ROBUST_SAMPLES: usize = 25;

impl Default for RobustSpec {
    /// The robust settings of `DesignSpec::default()` (the one place they are written).
    fn default() -> Self {
        crate::command::DesignSpec::default().robust_spec()
    }
}

/// The worst case of one sampled plant.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SampleResidual {
    /// Liquid level and cable length of the sampled plant \[m\].
    pub level: f64,
    pub cable: f64,
    /// Residual (eq. 15) at `T` on its linear model, in percent of TORB's there.
    pub percent: f64,
}

/// A robust design and what it achieves on the sampled linear plants.
#[derive(Clone, Debug, PartialEq)]
pub struct RobustDesign {
    pub stage: StepStage,
    /// Largest `percent` over the samples.
    pub worst_percent: f64,
    pub samples: Vec<SampleResidual>,
    /// Largest `|δ|` of the nominal linear plant at the grid instants of the move \[m\].
    pub peak_delta: f64,
    /// Cone programs solved (one, or those of the `t_a` search), their total time \[s\] and
    /// interior-point iterations.
    pub solves: usize,
    pub solve_seconds: f64,
    pub iterations: u32,
}

/// Why a robust command could not be designed.
#[derive(Clone, Debug, PartialEq, Error)]
pub enum RobustError {
    #[error(
        "t_a_target = {t_a} s is too short: reaching v_f = {v_f:.4} m/s with |A_k| <= a_max = {a_max} m/s² \
         takes at least {t_min} s"
    )]
    TooShort { t_a: f64, v_f: f64, a_max: f64, t_min: f64 },
    #[error(
        "spill_max = {spill_max} m cannot be met at t_a = {t_a} s: without it the design is feasible, \
         with it no stage reaches v_f with exact nominal rest and |A_k| <= a_max"
    )]
    Spill { spill_max: f64, t_a: f64 },
    #[error(
        "no stage of t_a = {t_a} s reaches v_f with exact nominal rest and |A_k| <= a_max \
         (the {constraints} rest conditions need more or longer steps)"
    )]
    Infeasible { t_a: f64, constraints: usize },
    #[error(
        "no t_a up to {t_max:.4} s (the longer of d/v_max and two swing periods) keeps the worst case \
         within robust_tol = {tol_percent} % of TORB's: the best tried is {best_percent:.3} %{spill}"
    )]
    NoFastest { t_max: f64, tol_percent: f64, best_percent: f64, spill: String },
    #[error("the cone solver stopped with {status} at t_a = {t_a} s")]
    Solver { status: String, t_a: f64 },
}

/// One sampled plant's linear maps.
struct Sample {
    level: f64,
    cable: f64,
    omega: Vec<f64>,
    zoh: Zoh,
    /// `Φ^l Γ` for `l = 0..m_max` (the columns of the stage map of any `m <= m_max` steps).
    columns: Vec<DVector<f64>>,
    /// `e^{F d/v_max}`, the free flight of the stage's end state to `T` at full speed
    /// (`T − t_a = d/v_f`).
    flight: DMatrix<f64>,
    /// The linear model's matrices, for the flight of a slower move.
    f: DMatrix<f64>,
    g: DVector<f64>,
    v_max: f64,
    distance: f64,
    torb_residual: f64,
}

fn linear_plant(p: &Params) -> Plant {
    Plant::new(Equivalent::new(p), ModelKind::Linear)
}

impl Sample {
    fn new(p: &Params, m_max: usize, grid: f64) -> Result<Self, DesignError> {
        let plant = linear_plant(p);
        let omega = Modal::new(&plant)?.natural_frequencies();
        let (f, g) = plant.linear_matrices();
        let zoh = Zoh::new(&f, &g, grid);
        let mut columns = Vec::with_capacity(m_max);
        let mut v = zoh.gamma.clone();
        for _ in 0..m_max {
            let next = &zoh.phi * &v;
            columns.push(std::mem::replace(&mut v, next));
        }
        let flight = Zoh::new(&f, &g, p.distance / p.v_max).phi;
        // the reference of the same move: triangular when d < v_max²/a_max
        let torb = torb(p.distance, p.v_max, p.a_max)?;
        let torb_end = linear_state_at(&plant, &torb, &vec![0.0; plant.state_len()], torb.duration());
        let torb_residual = residual_amplitude(&torb_end, &omega, p.level);
        Ok(Sample {
            level: p.level,
            cable: p.cable,
            omega,
            zoh,
            columns,
            flight,
            f,
            g,
            v_max: p.v_max,
            distance: p.distance,
            torb_residual,
        })
    }

    /// `x(T)` as a matrix acting on `m` stage amplitudes (dimension × m) for the cruise
    /// velocity `v_f` (`T − t_a = d/v_f`).
    fn end_map(&self, m: usize, decel: Decel, v_f: f64) -> DMatrix<f64> {
        let dim = self.columns[0].len();
        let mut stage = DMatrix::zeros(dim, m);
        for k in 0..m {
            stage.set_column(k, &self.columns[m - 1 - k]);
        }
        let mut end = if v_f == self.v_max {
            &self.flight * &stage
        } else {
            &Zoh::new(&self.f, &self.g, self.distance / v_f).phi * &stage
        };
        match decel {
            Decel::Negated => end -= &stage,
            Decel::Mirrored => {
                // B_k = −A_{m−1−k}: column k of M R is column m−1−k of M
                for k in 0..m {
                    let mut col = end.column_mut(k);
                    col -= stage.column(m - 1 - k);
                }
            }
        }
        end
    }

    /// Residual of the end state in percent of TORB's on this plant.
    fn percent(&self, end: &DVector<f64>) -> f64 {
        100.0 * residual_amplitude(end.as_slice(), &self.omega, self.level) / self.torb_residual
    }
}

/// The sampled values of `centre (1 ± eps)`.
pub(crate) fn range(centre: f64, eps: f64, samples: usize) -> Vec<f64> {
    if eps == 0.0 || samples == 1 {
        return vec![centre];
    }
    (0..samples).map(|k| centre * (1.0 - eps + 2.0 * eps * k as f64 / (samples - 1) as f64)).collect()
}

pub(crate) fn check(p: &Params, spec: &RobustSpec) -> Result<(), DesignError> {
    for (name, v) in [("robust_h", spec.eps_h), ("robust_a", spec.eps_a)] {
        if !(v.is_finite() && (0.0..0.9).contains(&v)) {
            return Err(DesignError::setting(name, v, "a relative range from 0 to below 0.9 (0.3: ±30 %)"));
        }
    }
    if !(1..=MAX_ROBUST_SAMPLES).contains(&spec.samples) {
        return Err(DesignError::setting(
            "robust_samples",
            spec.samples as f64,
            format!("an integer from 1 to {MAX_ROBUST_SAMPLES}"),
        ));
    }
    if !(spec.spill_max.is_finite() && spec.spill_max >= 0.0) {
        return Err(DesignError::setting(
            "spill_max",
            spec.spill_max,
            "a wave height limit >= 0 m (0: none)",
        ));
    }
    if !(spec.t_a_target.is_finite() && spec.t_a_target >= 0.0) {
        return Err(DesignError::setting(
            "t_a_target",
            spec.t_a_target,
            "a stage length >= 0 s (0: fastest)",
        ));
    }
    if !(spec.tol.is_finite() && spec.tol > 0.0 && spec.tol <= 1.0) {
        return Err(DesignError::setting(
            "robust_tol",
            spec.tol,
            "a fraction of TORB's residual in (0, 1] (0.05: 5 %)",
        ));
    }
    if !(spec.grid.is_finite() && spec.grid >= 1e-3) {
        return Err(DesignError::setting("dtau_grid", spec.grid, "a sampling grid >= 0.001 s"));
    }
    p.validate()?;
    Ok(())
}

/// The sparse cone program for `m` steps: variables `[A (m), w, s_{j,i}]`.
struct Program {
    a: CscMatrix<f64>,
    b: Vec<f64>,
    cones: Vec<SupportedConeT<f64>>,
    vars: usize,
    /// The nominal equalities `E A = e` (rows of the zero cone, `A` part only).
    equalities: (DMatrix<f64>, DVector<f64>),
}

#[derive(Default)]
struct Triplets {
    rows: Vec<usize>,
    cols: Vec<usize>,
    vals: Vec<f64>,
    b: Vec<f64>,
}

impl Triplets {
    /// Appends one row `Σ coef x_col (+ s) = b`; returns its index.
    fn row(&mut self, entries: impl IntoIterator<Item = (usize, f64)>, b: f64) -> usize {
        let r = self.b.len();
        for (c, v) in entries {
            if v != 0.0 {
                self.rows.push(r);
                self.cols.push(c);
                self.vals.push(v);
            }
        }
        self.b.push(b);
        r
    }
}

/// Per-mode eq. (15) weights of the state rows: mode 0 is the swing (θ, θ̇/ω_1), mode i the
/// slosh (q_i/h, q̇_i/(h ω_{i+1})).
fn weights(omega: &[f64], level: f64, n: usize) -> Vec<[(usize, f64); 2]> {
    (0..=n)
        .map(|i| {
            let scale = if i == 0 { 1.0 } else { 1.0 / level };
            [(i, scale), (n + 1 + i, scale / omega[i.min(omega.len() - 1)])]
        })
        .collect()
}

/// Margin of the velocity bounds in the program, relative to `v_max`: the interior-point
/// solution meets its inequalities to ~1e-8 of the program's scale (`a_max`, `v_max`), so
/// the bounds are drawn this much inside `[0, v_f]` (at most 1e-3 of `v_f`) and the steps it
/// returns keep the jib within them.
const VELOCITY_MARGIN: f64 = 1e-6;

/// The program for `m` steps and cruise velocity `v_f`; `ends[j]` is sample j's end map
/// (`Sample::end_map`).
fn build(
    nominal: &Sample,
    samples: &[Sample],
    ends: &[DMatrix<f64>],
    p: &Params,
    spec: &RobustSpec,
    m: usize,
    v_f: f64,
) -> Program {
    let n = p.n_modes;
    let w_col = m;
    let s_col = |j: usize, i: usize| m + 1 + j * (n + 1) + i;
    let vars = m + 1 + samples.len() * (n + 1);
    let mut t = Triplets::default();
    // Zero cone: exact nominal rest, the velocity. With the negated deceleration rest at t_a
    // is rest at T; the mirrored one's own response is not the stage's, so it asks for rest
    // at T. (Rest at t_a and of the mirrored stage together are nearly the same conditions
    // twice for lightly damped modes, and numerically inconsistent.)
    let mut eq_rows: Vec<(Vec<f64>, f64)> = Vec::new();
    let nominal_end = (spec.decel == Decel::Mirrored).then(|| nominal.end_map(m, Decel::Mirrored, v_f));
    for (r, scale) in weights(&nominal.omega, nominal.level, n).iter().flatten() {
        let row: Vec<f64> = match &nominal_end {
            Some(end) => (0..m).map(|k| scale * end[(*r, k)]).collect(),
            None => (0..m).map(|k| scale * nominal.columns[m - 1 - k][*r]).collect(),
        };
        eq_rows.push((row, 0.0));
    }
    eq_rows.push((vec![spec.grid; m], v_f));
    if spec.decel == Decel::Mirrored {
        // The mirrored stage covers what the acceleration stage does; fixing that at v_f t_a / 2
        // (as the negated deceleration does by itself) keeps T − t_a = d/v_f, and the flight
        // map a constant.
        let t_a = m as f64 * spec.grid;
        let g2 = spec.grid * spec.grid;
        eq_rows.push(((0..m).map(|k| g2 * (m as f64 - k as f64 - 0.5) / t_a).collect(), 0.5 * v_f));
    }
    for (row, b) in &eq_rows {
        t.row(row.iter().copied().enumerate(), *b);
    }
    let zeros = t.b.len();
    // Nonnegative cone: |A_k| <= a_max, the velocity bounds, the worst-case epigraph, the
    // spill limit.
    for k in 0..m {
        t.row([(k, 1.0)], p.a_max);
        t.row([(k, -1.0)], p.a_max);
    }
    // 0 <= v_l = Δ Σ_{k<=l} A_k <= v_f at every grid instant (the velocity is piecewise linear,
    // so nowhere else). The deceleration's velocity is v_f − v_l (negated) or v_l reversed
    // (mirrored): the same bounds. The last instant is the equality v_m = v_f.
    let margin = (VELOCITY_MARGIN * p.v_max).min(1e-3 * v_f);
    for l in 0..m.saturating_sub(1) {
        t.row((0..=l).map(|k| (k, spec.grid)), v_f - margin);
        t.row((0..=l).map(|k| (k, -spec.grid)), -margin);
    }
    for (j, s) in samples.iter().enumerate() {
        t.row((0..=n).map(|i| (s_col(j, i), 1.0)).chain([(w_col, -s.torb_residual)]), 0.0);
    }
    if spec.spill_max > 0.0 {
        // δ_l = Σ_{k<=l} r_{l−k} A_k with r_i = Σ_q (Φ^i Γ)_q; the negated deceleration's
        // wave is the same with the sign flipped, the mirrored one's runs on A reversed.
        let r: Vec<f64> = nominal.columns.iter().map(|c| c.rows(1, n).sum()).collect();
        let stages: &[bool] = if spec.decel == Decel::Mirrored { &[false, true] } else { &[false] };
        for &reversed in stages {
            for l in 0..m {
                let col = |k: usize| if reversed { m - 1 - k } else { k };
                let row: Vec<(usize, f64)> = (0..=l).map(|k| (col(k), r[l - k])).collect();
                t.row(row.iter().copied(), spec.spill_max);
                t.row(row.iter().map(|&(c, v)| (c, -v)), spec.spill_max);
            }
        }
    }
    let nonneg = t.b.len() - zeros;
    // Second-order cones: (s_{j,i}, weighted position, weighted velocity) of each mode at T.
    for (j, (s, end)) in samples.iter().zip(ends).enumerate() {
        for (i, pair) in weights(&s.omega, s.level, n).iter().enumerate() {
            t.row([(s_col(j, i), -1.0)], 0.0);
            for (r, scale) in pair {
                t.row((0..m).map(|k| (k, -scale * end[(*r, k)])), 0.0);
            }
        }
    }
    let mut cones = vec![SupportedConeT::ZeroConeT(zeros), SupportedConeT::NonnegativeConeT(nonneg)];
    cones.extend(std::iter::repeat_n(SupportedConeT::SecondOrderConeT(3), samples.len() * (n + 1)));
    let rows = t.b.len();
    let e = DMatrix::from_fn(eq_rows.len(), m, |r, k| eq_rows[r].0[k]);
    let e_rhs = DVector::from_iterator(eq_rows.len(), eq_rows.iter().map(|(_, b)| *b));
    Program {
        a: CscMatrix::new_from_triplets(rows, vars, t.rows, t.cols, t.vals),
        b: t.b,
        cones,
        vars,
        equalities: (e, e_rhs),
    }
}

/// The outcome of one cone program.
enum Solve {
    Solved { stage: StepStage, worst: f64, samples: Vec<SampleResidual>, peak_delta: f64 },
    Infeasible,
}

struct Designer<'a> {
    p: &'a Params,
    spec: &'a RobustSpec,
    /// The nominal plant and the sampled ones, their maps long enough for any `m` tried.
    nominal: Sample,
    samples: Vec<Sample>,
    solves: usize,
    seconds: f64,
    iterations: u32,
}

impl<'a> Designer<'a> {
    fn new(p: &'a Params, spec: &'a RobustSpec, m_max: usize) -> Result<Self, DesignError> {
        let nominal = Sample::new(p, m_max, spec.grid)?;
        let mut samples = Vec::new();
        for h in range(p.level, spec.eps_h, spec.samples) {
            for a in range(p.cable, spec.eps_a, spec.samples) {
                samples.push(Sample::new(&Params { level: h, cable: a, ..p.clone() }, m_max, spec.grid)?);
            }
        }
        Ok(Designer { p, spec, nominal, samples, solves: 0, seconds: 0.0, iterations: 0 })
    }

    fn solve(&mut self, m: usize, spill: bool) -> Result<Solve, DesignError> {
        let spec =
            RobustSpec { spill_max: if spill { self.spec.spill_max } else { 0.0 }, ..self.spec.clone() };
        let t_a = m as f64 * spec.grid;
        let v_f = cruise_velocity(self.p, spec.grid, m);
        let (nominal, samples) = (&self.nominal, &self.samples);
        let ends: Vec<DMatrix<f64>> = samples.iter().map(|s| s.end_map(m, spec.decel, v_f)).collect();
        let program = build(nominal, samples, &ends, self.p, &spec, m, v_f);
        let mut q = vec![0.0; program.vars];
        q[m] = 1.0;
        let empty = CscMatrix::new_from_triplets(program.vars, program.vars, vec![], vec![], vec![]);
        let settings = DefaultSettings { verbose: false, max_iter: 400, ..DefaultSettings::default() };
        let started = Instant::now();
        let mut solver = DefaultSolver::new(&empty, &q, &program.a, &program.b, &program.cones, settings)
            .map_err(|e| RobustError::Solver { status: format!("{e:?}"), t_a })?;
        solver.solve();
        self.solves += 1;
        self.seconds += started.elapsed().as_secs_f64();
        self.iterations += solver.solution.iterations;
        match solver.solution.status {
            SolverStatus::Solved | SolverStatus::AlmostSolved => {}
            SolverStatus::PrimalInfeasible | SolverStatus::AlmostPrimalInfeasible => {
                return Ok(Solve::Infeasible);
            }
            status => return Err(RobustError::Solver { status: format!("{status:?}"), t_a }.into()),
        }
        // The interior point meets the equalities to its tolerance; project the steps onto
        // them exactly (the least-norm correction), so the nominal rest holds to rounding.
        let (e, rhs) = &program.equalities;
        let mut a = DVector::from_column_slice(&solver.solution.x[..m]);
        let defect = e * &a - rhs;
        if let Ok(fix) = e.clone().svd(true, true).solve(&defect, 1e-14) {
            a -= fix;
        }
        let amplitudes: Vec<f64> = a.iter().map(|v| v.clamp(-self.p.a_max, self.p.a_max)).collect();
        // the program keeps the velocity VELOCITY_MARGIN inside [0, v_f]; what the projection
        // and the clamp move is far less, and a stage that left the bounds all the same is refused
        let (low, high) = velocity_range(0.0, spec.grid, &amplitudes);
        if low < -1e-12 || high > v_f + 1e-12 {
            return Err(DesignError::Velocity {
                what: format!("the robust stage of t_a = {t_a} s"),
                low,
                high,
                v_f,
            });
        }
        let steps = DVector::from_column_slice(&amplitudes);
        let mut per_sample: Vec<SampleResidual> = samples
            .iter()
            .zip(&ends)
            .map(|(s, end)| {
                let end = end * &steps;
                SampleResidual { level: s.level, cable: s.cable, percent: s.percent(&end) }
            })
            .collect();
        per_sample.sort_by(|x, y| (x.level, x.cable).partial_cmp(&(y.level, y.cable)).unwrap());
        let worst = per_sample.iter().fold(0.0, |w: f64, s| w.max(s.percent));
        let n = self.p.n_modes;
        // the nominal wave at the grid instants, by the ZOH recursion (the negated
        // deceleration's is its mirror image; the mirrored one's runs on the steps reversed)
        let mut peak_delta: f64 = 0.0;
        let reversed: Vec<f64> = amplitudes.iter().rev().copied().collect();
        let waves: &[&[f64]] =
            if spec.decel == Decel::Mirrored { &[&amplitudes, &reversed] } else { &[&amplitudes] };
        for steps in waves {
            let mut x = DVector::zeros(2 * n + 2);
            for a in steps.iter() {
                x = nominal.zoh.apply(&x, *a);
                peak_delta = peak_delta.max(x.rows(1, n).sum().abs());
            }
        }
        Ok(Solve::Solved {
            stage: StepStage { dtau: spec.grid, amplitudes },
            worst,
            samples: per_sample,
            peak_delta,
        })
    }

    /// The design of a solved program, with the solve counts so far.
    fn finish(&self, solved: Solve) -> Option<RobustDesign> {
        match solved {
            Solve::Solved { stage, worst, samples, peak_delta } => Some(RobustDesign {
                stage,
                worst_percent: worst,
                samples,
                peak_delta,
                solves: self.solves,
                solve_seconds: self.seconds,
                iterations: self.iterations,
            }),
            Solve::Infeasible => None,
        }
    }

    /// The design of `m` steps, or the error naming the constraint that cannot be met.
    fn design(&mut self, m: usize) -> Result<RobustDesign, DesignError> {
        let solved = self.solve(m, true)?;
        if let Some(design) = self.finish(solved) {
            return Ok(design);
        }
        let t_a = m as f64 * self.spec.grid;
        let spill_max = self.spec.spill_max;
        if spill_max > 0.0 && matches!(self.solve(m, false)?, Solve::Solved { .. }) {
            Err(RobustError::Spill { spill_max, t_a }.into())
        } else {
            Err(RobustError::Infeasible { t_a, constraints: 2 * self.p.n_modes + 2 }.into())
        }
    }

    /// The solved program of `m` steps if it meets the tolerance (and the spill limit), or
    /// else its worst case (infinite when infeasible).
    fn passes(&mut self, m: usize) -> Result<Result<Solve, f64>, DesignError> {
        Ok(match self.solve(m, true)? {
            Solve::Solved { worst, .. } if worst > 100.0 * self.spec.tol => Err(worst),
            Solve::Infeasible => Err(f64::INFINITY),
            solved => Ok(solved),
        })
    }
}

/// The cruise velocity of an `m`-step stage on `grid`: `v_max`, or, when both stages at
/// `v_max` (`v_max t_a`) would cover more than `d`, the `v_f = d/t_a` at which they cover `d`.
fn cruise_velocity(p: &Params, grid: f64, m: usize) -> f64 {
    p.v_max.min(p.distance / (m as f64 * grid))
}

/// How many swing periods of the nominal plant the fastest search may make the stage of a
/// short move last: far beyond what the tolerance needs (the worst case falls with `t_a`, and
/// with `v_f = d/t_a` the residual itself falls), and a bound on the program's size.
const SHORT_STAGE_PERIODS: f64 = 2.0;

/// The step counts of a robust design on its grid (see [`robust`]); as `f64`, so that an
/// absurd setting is a huge count, not a wrapped one (the work bound refuses it before any
/// allocation, [`super::bounds`]).
pub(crate) struct StageCounts {
    /// The fewest steps that reach `v_f` under `a_max`.
    pub m_min: f64,
    /// The most steps whose stages at `v_max` fit in `d`.
    pub m_long: f64,
    /// The most steps any program of the design has: the search's cap, or `t_a_target`'s.
    pub m_max: f64,
    /// The steps of an explicit `t_a_target`.
    pub target: Option<f64>,
}

/// [`StageCounts`] of the design of `p` and `spec` (checked settings).
pub(crate) fn stage_counts(p: &Params, spec: &RobustSpec) -> Result<StageCounts, DesignError> {
    let grid = spec.grid;
    let t_s = (p.v_max / p.a_max).min((p.distance / p.a_max).sqrt());
    let m_min = (t_s / grid - 1e-9).ceil().max(1.0);
    let m_long = (p.distance / (p.v_max * grid) + 1e-9).floor();
    if spec.t_a_target > 0.0 {
        let m = (spec.t_a_target / grid).round().max(1.0);
        return Ok(StageCounts { m_min, m_long, m_max: m, target: Some(m) });
    }
    let swing = Modal::new(&linear_plant(p))?.natural_frequencies()[0];
    let t_cap = (p.distance / p.v_max).max(SHORT_STAGE_PERIODS * 2.0 * std::f64::consts::PI / swing);
    let m_cap = (t_cap / grid + 1e-9).floor().max(m_min);
    Ok(StageCounts { m_min, m_long, m_max: m_cap, target: None })
}

/// The sampled plants of a design: the grid over both ranges (their maps) and the nominal plant.
pub(crate) fn plant_count(spec: &RobustSpec) -> f64 {
    let per = |eps: f64| if eps == 0.0 || spec.samples == 1 { 1.0 } else { spec.samples as f64 };
    per(spec.eps_h) * per(spec.eps_a) + 1.0
}

/// The values the maps of [`Designer::new`] hold: `Φ^l Γ`, `l < m_max`, for every plant
/// ([`plant_count`]), each `2n + 2` long.
pub(crate) fn column_values(n: usize, plants: f64, m_max: f64) -> f64 {
    plants * m_max * (2 * n + 2) as f64
}

/// The nonzeros of the cone program of `m` steps ([`build`]; `samples` the sampled plants,
/// `spill` whether the spill rows are in, `mirrored` the deceleration form): the nominal rest,
/// velocity (and, mirrored, distance) equalities, `|A_k| ≤ a_max`, the velocity bounds at
/// every grid instant (`m(m − 1)`, the term that grows fastest), the epigraph rows, the spill
/// rows (`m(m + 1)` per stage) and the cones' rows (`2m + 1` per sample and mode).
pub(crate) fn program_nonzeros(n: usize, samples: f64, m: f64, spill: bool, mirrored: bool) -> f64 {
    let modes = (n + 1) as f64;
    let equalities = 2.0 * modes * m + m + if mirrored { m } else { 0.0 };
    let velocity = m * (m - 1.0);
    let stages = if mirrored { 2.0 } else { 1.0 };
    let spill_rows = if spill { stages * m * (m + 1.0) } else { 0.0 };
    equalities + 2.0 * m + velocity + samples * (modes + 1.0) + spill_rows + samples * modes * (2.0 * m + 1.0)
}

/// [`StageCounts`] as step counts (within the work bound, they fit a `usize`).
struct StageSteps {
    m_min: usize,
    m_long: usize,
    m_max: usize,
    target: Option<usize>,
}

fn stage_steps(p: &Params, spec: &RobustSpec) -> Result<StageSteps, DesignError> {
    let c = stage_counts(p, spec)?;
    // as f64 → usize saturates; the work bound has refused any count near that
    Ok(StageSteps {
        m_min: c.m_min as usize,
        m_long: c.m_long as usize,
        m_max: c.m_max as usize,
        target: c.target.map(|m| m as usize),
    })
}

/// Designs the robust acceleration stage for the design model `p` (its `n_modes`, `h`, `a`
/// are the nominal model; `d`, `v_max`, `a_max` the move).
///
/// Any `d > 0`: a stage of `t_a = mΔ` cruises at `v_f = min(v_max, d/t_a)` (the program's
/// amplitudes scale with `v_f`), so `T = t_a + d/v_f` grows with `m`, and the fastest command
/// is the fewest steps that meet the tolerance. Those are searched from the fewest that can
/// reach `v_f` under `a_max` (`t_a ≥ min(v_max/a_max, √(d/a_max))`, TORB's stage) to
/// `max(d/v_max, SHORT_STAGE_PERIODS` swing periods`)`. An explicit `t_a_target` is honoured
/// as given (at the lower `v_f` if the move is short), and refused only when no stage that
/// long can reach its `v_f` under `a_max`.
pub fn robust(p: &Params, spec: &RobustSpec) -> Result<RobustDesign, DesignError> {
    check(p, spec)?;
    let grid = spec.grid;
    let StageSteps { m_min, m_long, m_max: m_cap, target } = stage_steps(p, spec)?;
    if let Some(m) = target {
        let t_a = m as f64 * grid;
        if m < m_min {
            return Err(RobustError::TooShort {
                t_a,
                v_f: cruise_velocity(p, grid, m),
                a_max: p.a_max,
                t_min: m_min as f64 * grid,
            }
            .into());
        }
        return Designer::new(p, spec, m)?.design(m);
    }
    let no_fastest = |best_percent: f64| RobustError::NoFastest {
        t_max: m_cap as f64 * grid,
        tol_percent: 100.0 * spec.tol,
        best_percent,
        spill: if spec.spill_max > 0.0 {
            format!(" with spill_max = {} m", spec.spill_max)
        } else {
            String::new()
        },
    };
    let mut designer = Designer::new(p, spec, m_cap)?;
    // `lo` fails (or is below m_min), `hi` passes with `best` its program
    let (mut lo, mut hi, mut best);
    let full_speed = if m_long >= m_min { Some(designer.passes(m_long)?) } else { None };
    match full_speed {
        Some(Ok(solved)) => (lo, hi, best) = (m_min - 1, m_long, solved),
        _ => {
            // the stages at v_max do not pass (or do not fit): longer stages at v_f = d/t_a
            lo = m_long.max(m_min - 1);
            let mut worst = match full_speed {
                Some(Err(w)) => w,
                _ => f64::INFINITY,
            };
            loop {
                let m = (2 * lo.max(1)).min(m_cap);
                match designer.passes(m)? {
                    Ok(solved) => {
                        (hi, best) = (m, solved);
                        break;
                    }
                    Err(w) if m == m_cap => return Err(no_fastest(w.min(worst)).into()),
                    Err(w) => (lo, worst) = (m, w.min(worst)),
                }
            }
        }
    }
    // bisection on the number of steps
    while hi - lo > 1 {
        let mid = lo + (hi - lo) / 2;
        match designer.passes(mid)? {
            Ok(solved) => (hi, best) = (mid, solved),
            Err(_) => lo = mid,
        }
    }
    Ok(designer.finish(best).expect("the kept program was solved"))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ranges_are_symmetric_about_the_nominal_value() {
        assert_eq!(range(2.0, 0.0, 7), vec![2.0]);
        let r = range(1.0, 0.3, 7);
        assert_eq!(r.len(), 7);
        assert!((r[0] - 0.7).abs() < 1e-15 && (r[3] - 1.0).abs() < 1e-15 && (r[6] - 1.3).abs() < 1e-15);
    }

    /// The work bound's counts (`bounds`) are what the design allocates: the maps' values and
    /// the program's nonzeros, exactly, for small designs of each deceleration form, with and
    /// without the spill rows and a cable range.
    #[test]
    fn the_estimated_sizes_are_the_allocated_sizes() {
        for (n, eps_a, spill_max, decel) in
            [(1, 0.0, 0.0, Decel::Negated), (2, 0.2, 0.01, Decel::Negated), (3, 0.1, 0.02, Decel::Mirrored)]
        {
            let p = Params { n_modes: n, ..Params::default() };
            let spec =
                RobustSpec { eps_a, samples: 3, spill_max, decel, t_a_target: 0.5, ..RobustSpec::default() };
            let counts = stage_counts(&p, &spec).unwrap();
            let m = counts.m_max as usize;
            assert_eq!(m, 50);
            let designer = Designer::new(&p, &spec, m).unwrap();
            let plants = std::iter::once(&designer.nominal).chain(&designer.samples);
            let allocated: usize = plants.map(|s| s.columns.iter().map(|c| c.len()).sum::<usize>()).sum();
            assert_eq!(allocated as f64, column_values(n, plant_count(&spec), counts.m_max));
            let v_f = cruise_velocity(&p, spec.grid, m);
            let ends: Vec<DMatrix<f64>> =
                designer.samples.iter().map(|s| s.end_map(m, spec.decel, v_f)).collect();
            let program = build(&designer.nominal, &designer.samples, &ends, &p, &spec, m, v_f);
            let expected = program_nonzeros(
                n,
                designer.samples.len() as f64,
                m as f64,
                spill_max > 0.0,
                decel == Decel::Mirrored,
            );
            assert_eq!(program.a.nnz() as f64, expected, "n = {n}, {decel:?}");
        }
    }

    #[test]
    fn bad_settings_are_named() {
        let p = Params::default();
        for (spec, name) in [
            (RobustSpec { eps_h: 1.0, ..RobustSpec::default() }, "robust_h"),
            (RobustSpec { samples: 0, ..RobustSpec::default() }, "robust_samples"),
            (RobustSpec { spill_max: -1.0, ..RobustSpec::default() }, "spill_max"),
            (RobustSpec { tol: 0.0, ..RobustSpec::default() }, "robust_tol"),
        ] {
            let err = robust(&p, &spec).unwrap_err().to_string();
            assert!(err.contains(name), "{err}");
        }
        let err =
            robust(&p, &RobustSpec { t_a_target: 0.2, ..RobustSpec::default() }).unwrap_err().to_string();
        assert!(err.contains("too short") && err.contains("0.34"), "{err}");
        // a short move reaches a lower v_f: 0.1 m needs t_a >= sqrt(d/a_max) = 0.34 s at v_f = d/t_a
        let short = Params { distance: 0.1, ..Params::default() };
        let err =
            robust(&short, &RobustSpec { t_a_target: 0.3, ..RobustSpec::default() }).unwrap_err().to_string();
        assert!(err.contains("too short") && err.contains("0.34"), "{err}");
    }
}
