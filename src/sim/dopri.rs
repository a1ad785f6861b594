//! Dormand–Prince 5(4) with FSAL, step-size control and Hairer's 4th-order
//! dense output (Hairer, Nørsett & Wanner, "Solving ODEs I", §II.5–6).
//!
//! The integrator never steps across the `t_stop` it is given: the last step
//! is shortened to land on it exactly, and the proposed step length survives
//! the shortening. All buffers are allocated in `new`; a step allocates nothing.
//!
//! The dense-output coefficients of a step are formed only when an output inside it is
//! asked for ([`Dopri5::prepare_dense`]): an accepted step keeps its stages aside (a swap of
//! buffers, no arithmetic), and a run that only needs the state at the steps' ends (every
//! stop of a study's run at a switch time) never forms them.

use super::simd::{avx_dispatch, combine, scaled_errors};
use super::square::SquareIntegral;
use thiserror::Error;

/// Why integration failed.
#[derive(Clone, Debug, PartialEq, Error)]
pub enum SimError {
    #[error("the step size fell to {h:e} s at t = {t} s: the plant is too stiff for rtol = {rtol}")]
    StepTooSmall { t: f64, h: f64, rtol: f64 },
    #[error(
        "the state became non-finite at t = {t} s: the plant diverged (swing angle or slosh beyond the model's range)"
    )]
    NonFinite { t: f64 },
    #[error("tolerance {name} = {value} is not allowed: it must be {allowed}")]
    Tolerance { name: &'static str, value: f64, allowed: &'static str },
    /// The output step of a sampled response: a spacing of samples, not a tolerance.
    #[error("output step dt_out = {value} s is not allowed: it must be a finite step > 0 s")]
    OutputStep { value: f64 },
    #[error("cannot integrate backwards from t = {from} s to t = {to} s")]
    Backwards { from: f64, to: f64 },
    /// One call took more integrator steps than [`super::simulation::MAX_STEPS_PER_CALL`].
    #[error(
        "the integration from t = {from} s to t = {to} s used its limit of {limit} steps per call \
         and stopped at t = {reached} s: ask for a shorter interval per call (a smaller \
         communication step, a shorter t_end)"
    )]
    StepLimit { limit: u64, from: f64, to: f64, reached: f64 },
    /// A response would hold more values than [`super::simulation::MAX_RESPONSE_VALUES`].
    #[error(
        "a response from t = {from} s to t_end = {t_end} s every dt_out = {dt} s has {samples} \
         samples of {width} values, above the limit of {limit} values: at most {max_samples} \
         samples for this model (a larger dt_out or a shorter t_end)"
    )]
    Samples { from: f64, t_end: f64, dt: f64, samples: f64, width: usize, limit: usize, max_samples: usize },
    /// The response buffer could not be allocated.
    #[error("cannot allocate a response of {samples} samples of {width} values: {reason}")]
    Allocation { samples: usize, width: usize, reason: String },
}

/// Relative and absolute tolerances of the error control.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Tolerances {
    pub rtol: f64,
    pub atol: f64,
}

impl Default for Tolerances {
    /// The tolerances MODEL.md's reference values were computed with.
    fn default() -> Self {
        Tolerances { rtol: 1e-9, atol: 1e-12 }
    }
}

impl Tolerances {
    pub fn validate(&self) -> Result<(), SimError> {
        if !(self.rtol.is_finite() && self.rtol >= 1e-14 && self.rtol < 1.0) {
            return Err(SimError::Tolerance { name: "rtol", value: self.rtol, allowed: "in [1e-14, 1)" });
        }
        if !(self.atol.is_finite() && self.atol > 0.0) {
            return Err(SimError::Tolerance {
                name: "atol",
                value: self.atol,
                allowed: "a finite number > 0",
            });
        }
        Ok(())
    }
}

const C: [f64; 7] = [0.0, 1.0 / 5.0, 3.0 / 10.0, 4.0 / 5.0, 8.0 / 9.0, 1.0, 1.0];
const A: [[f64; 6]; 7] = [
    [0.0; 6],
    [1.0 / 5.0, 0.0, 0.0, 0.0, 0.0, 0.0],
    [3.0 / 40.0, 9.0 / 40.0, 0.0, 0.0, 0.0, 0.0],
    [44.0 / 45.0, -56.0 / 15.0, 32.0 / 9.0, 0.0, 0.0, 0.0],
    [19372.0 / 6561.0, -25360.0 / 2187.0, 64448.0 / 6561.0, -212.0 / 729.0, 0.0, 0.0],
    [9017.0 / 3168.0, -355.0 / 33.0, 46732.0 / 5247.0, 49.0 / 176.0, -5103.0 / 18656.0, 0.0],
    [35.0 / 384.0, 0.0, 500.0 / 1113.0, 125.0 / 192.0, -2187.0 / 6784.0, 11.0 / 84.0],
];
/// 5th-order weights minus 4th-order weights.
const E: [f64; 7] =
    [71.0 / 57600.0, 0.0, -71.0 / 16695.0, 71.0 / 1920.0, -17253.0 / 339200.0, 22.0 / 525.0, -1.0 / 40.0];
/// Dense-output coefficients.
const D: [f64; 7] = [
    -12715105075.0 / 11282082432.0,
    0.0,
    87487479700.0 / 32700410799.0,
    -10690763975.0 / 1880347072.0,
    701980252875.0 / 199316789632.0,
    -1453857185.0 / 822651844.0,
    69997945.0 / 29380423.0,
];

/// Copies saved dense-output coefficients, one vector after the other in `saved`, into `cont`.
pub(super) fn load_coefficients(cont: &mut [Vec<f64>], saved: &[f64]) {
    let dim = cont[0].len();
    for (c, v) in cont.iter_mut().zip(saved.chunks_exact(dim)) {
        c.copy_from_slice(v);
    }
}

/// The step-size control of a Runge–Kutta pair of order q: the factor `0.9 err^(−1/q)`
/// clamped to [0.2, 10].
#[derive(Clone, Copy, Debug)]
pub(super) struct StepControl {
    /// `−1/q`.
    pub exponent: f64,
    /// The errors at or beyond which the clamp decides whatever pow rounds to: `0.09^q`
    /// rounded down and `4.5^q` rounded up.
    pub clamped: (f64, f64),
}

impl StepControl {
    /// The factor for the error `err`; pow is skipped where the clamp decides (the common case
    /// of a step cut short by a switch time), and an error that is not finite gives 0.2.
    #[inline(always)]
    pub fn factor(self, err: f64) -> f64 {
        if err <= self.clamped.0 {
            10.0
        } else if err >= self.clamped.1 || err.is_nan() {
            0.2
        } else {
            (0.9 * err.powf(self.exponent)).clamp(0.2, 10.0)
        }
    }
}

/// Dormand–Prince 5(4)'s control: 0.09⁵ = 5.9049e-6, 4.5⁵ = 1845.28.
pub(super) const DOPRI5_CONTROL: StepControl = StepControl { exponent: -0.2, clamped: (5.9e-6, 1846.0) };

/// The step proposed after an accepted step `h` whose factor is `fac`: after a rejection the
/// step may not grow at once (HNW I, II.4), and a step shortened to land on the stop (`last`)
/// does not shrink the proposal `proposed` it was cut from.
#[inline(always)]
pub(super) fn next_step(h: f64, fac: f64, rejected_now: bool, last: bool, proposed: f64) -> f64 {
    let h_next = h * if rejected_now { fac.min(1.0) } else { fac };
    if last { proposed.max(h_next) } else { h_next }
}

/// The error norm of an integrator and its starting step.
#[derive(Clone, Debug)]
pub(super) struct ErrorNorm {
    pub tol: Tolerances,
    /// Components `0..controlled` enter the norm.
    pub controlled: usize,
    /// Order of the method (the starting step's exponent is its reciprocal).
    pub order: f64,
}

impl ErrorNorm {
    /// RMS over the controlled components of `err_i / (atol + rtol·max(|y_i|, |ref_i|))`.
    pub fn norm(&self, y: &[f64], reference: &[f64], err: impl Fn(usize) -> f64) -> f64 {
        let (rtol, atol) = (self.tol.rtol, self.tol.atol);
        self.rms((0..self.controlled).map(|i| err(i) / (atol + rtol * y[i].abs().max(reference[i].abs()))))
    }

    /// RMS of the controlled components' scaled errors (see [`ErrorNorm::norm`]), their
    /// squares summed in order.
    pub fn rms(&self, scaled: impl Iterator<Item = f64>) -> f64 {
        let mut s = 0.0;
        for e in scaled {
            s += e * e;
        }
        (s / self.controlled.max(1) as f64).sqrt()
    }

    /// Hairer's starting step guess (HNW I, II.4) from `(t, y)`, the derivative there in
    /// `k[0]`: one right-hand side more, into `k[1]` (`stage` is scratch).
    pub fn initial_step<F: FnMut(f64, &[f64], &mut [f64])>(
        &self,
        f: &mut F,
        t: f64,
        y: &[f64],
        k: &mut [Vec<f64>],
        stage: &mut [f64],
        span: f64,
    ) -> f64 {
        let d0 = self.norm(y, y, |i| y[i]);
        let d1 = self.norm(y, y, |i| k[0][i]);
        let h0 = if d0 < 1e-5 || d1 < 1e-5 { 1e-6 } else { 0.01 * d0 / d1 }.min(span);
        for ((st, yi), ki) in stage.iter_mut().zip(y).zip(&k[0]) {
            *st = yi + h0 * ki;
        }
        let (k1, rest) = k.split_at_mut(1);
        f(t + h0, stage, &mut rest[0]);
        let (k1, k2) = (&k1[0], &rest[0]);
        let d2 = self.norm(y, y, |i| k2[i] - k1[i]) / h0;
        let h1 = if d1.max(d2) <= 1e-15 {
            (h0 * 1e-3).max(1e-6)
        } else {
            (0.01 / d1.max(d2)).powf(1.0 / self.order)
        };
        (100.0 * h0).min(h1).min(span)
    }
}

/// Number of dense-output coefficient vectors of a step.
pub const DENSE_COEFFICIENTS: usize = 5;

/// The integrator's memory. `h` (the proposed next step) is part of the
/// integration state: restoring it restores the exact same future steps.
#[derive(Clone, Debug)]
pub struct Dopri5 {
    /// The tolerances and the components `0..controlled` of the error norm (the rest,
    /// quadratures, do not enter it).
    control: ErrorNorm,
    k: [Vec<f64>; 7],
    /// The stages of the last accepted step (`k_1..k_7`), and the state at its start and end:
    /// what its dense output is formed from.
    k_last: [Vec<f64>; 7],
    y_old: Vec<f64>,
    y_last: Vec<f64>,
    stage: Vec<f64>,
    y_new: Vec<f64>,
    cont: [Vec<f64>; DENSE_COEFFICIENTS],
    /// Whether `cont` holds the last accepted step's dense-output coefficients.
    cont_ready: bool,
    /// The antiderivative of the squared dense output, once per step.
    square: SquareIntegral<9>,
    /// Proposed next step length (0: choose one).
    pub h: f64,
    fsal: bool,
    /// Last accepted step `[t_old, t_old + h_done]`, for dense output.
    t_old: f64,
    h_done: f64,
    /// Number of accepted and rejected steps so far.
    pub accepted: u64,
    pub rejected: u64,
}

impl Dopri5 {
    pub fn new(dim: usize, controlled: usize, tol: Tolerances) -> Self {
        let v = || vec![0.0; dim];
        Dopri5 {
            control: ErrorNorm { tol, controlled, order: 5.0 },
            k: [v(), v(), v(), v(), v(), v(), v()],
            k_last: [v(), v(), v(), v(), v(), v(), v()],
            y_old: v(),
            y_last: v(),
            stage: v(),
            y_new: v(),
            cont: [v(), v(), v(), v(), v()],
            cont_ready: true,
            square: SquareIntegral::new(),
            h: 0.0,
            fsal: false,
            t_old: 0.0,
            h_done: 0.0,
            accepted: 0,
            rejected: 0,
        }
    }

    pub fn tolerances(&self) -> Tolerances {
        self.control.tol
    }

    /// Forget the stored derivative: the right-hand side changed (a switch).
    pub fn restart(&mut self) {
        self.fsal = false;
    }

    avx_dispatch! {
        /// Takes one accepted step from `(t, y)` toward `t_stop`, landing exactly on
        /// `t_stop` when it is within reach. `f(t, y, dy)` is the right-hand side,
        /// smooth on `[t, t_stop]`. Returns the new time; `y` holds the new state.
        pub fn step<F: FnMut(f64, &[f64], &mut [f64])>(self: &mut Dopri5, f: &mut F, t: f64, y: &mut [f64], t_stop: f64) -> Result<f64, SimError> =
            step_any;
    }

    /// [`Dopri5::step`] as compiled for the baseline (the AVX copy compiles this).
    #[inline(always)]
    pub(super) fn step_any<F: FnMut(f64, &[f64], &mut [f64])>(
        &mut self,
        f: &mut F,
        t: f64,
        y: &mut [f64],
        t_stop: f64,
    ) -> Result<f64, SimError> {
        let span = t_stop - t;
        if span < 0.0 {
            return Err(SimError::Backwards { from: t, to: t_stop });
        }
        if !self.fsal {
            f(t, y, &mut self.k[0]);
            self.fsal = true;
        }
        if self.h <= 0.0 {
            self.h = self.control.initial_step(f, t, y, &mut self.k, &mut self.stage, span);
        }
        let mut rejected_now = false;
        loop {
            let last = self.h >= span * (1.0 - 1e-12);
            let h = if last { span } else { self.h };
            let h_min = 16.0 * f64::EPSILON * t.abs().max(1e-3);
            if h < h_min && !last {
                return Err(SimError::StepTooSmall { t, h, rtol: self.control.tol.rtol });
            }
            for s in 1..7 {
                // stage_i = y_i + h Σ_{j<s} a_sj k_j,i, summed in registers per component
                let (done, rest) = self.k.split_at_mut(s);
                let target = if s == 6 { &mut self.y_new } else { &mut self.stage };
                let target = &mut target[..y.len()];
                let a = &A[s];
                match s {
                    1 => combine(target, y, h, done, [(0, a[0])]),
                    2 => combine(target, y, h, done, [(0, a[0]), (1, a[1])]),
                    3 => combine(target, y, h, done, [(0, a[0]), (1, a[1]), (2, a[2])]),
                    4 => combine(target, y, h, done, [(0, a[0]), (1, a[1]), (2, a[2]), (3, a[3])]),
                    5 => combine(target, y, h, done, [(0, a[0]), (1, a[1]), (2, a[2]), (3, a[3]), (4, a[4])]),
                    // a_62 = 0
                    _ => combine(target, y, h, done, [(0, a[0]), (2, a[2]), (3, a[3]), (4, a[4]), (5, a[5])]),
                }
                // The last stage sits at the step's end: evaluate it at exactly t_stop so that the
                // FSAL derivative equals a fresh evaluation there, bit for bit.
                let ts = if s == 6 && last { t_stop } else { t + C[s] * h };
                f(ts, target, &mut rest[0]);
            }
            let tol = (self.control.tol.atol, self.control.tol.rtol);
            let terms = [(0, E[0]), (2, E[2]), (3, E[3]), (4, E[4]), (5, E[5]), (6, E[6])];
            // the stages are formed: their scratch takes the scaled estimates
            let scaled = &mut self.stage[..self.control.controlled];
            scaled_errors(scaled, y, &self.y_new, h, &self.k, terms, tol);
            let err = self.control.rms(scaled.iter().copied());
            // a step that left the finite numbers is rejected (factor 0.2) until it is too short
            if !err.is_finite() && h <= h_min && self.y_new.iter().any(|v| !v.is_finite()) {
                return Err(SimError::NonFinite { t });
            }
            let fac = DOPRI5_CONTROL.factor(err);
            if err <= 1.0 {
                // keep the step's stages and ends for its dense output; the FSAL derivative
                // k_7 starts the next step
                self.y_old.copy_from_slice(y);
                y.copy_from_slice(&self.y_new);
                std::mem::swap(&mut self.y_last, &mut self.y_new);
                std::mem::swap(&mut self.k, &mut self.k_last);
                self.k[0].copy_from_slice(&self.k_last[6]);
                self.cont_ready = false;
                self.square.forget();
                self.t_old = t;
                self.h_done = h;
                self.accepted += 1;
                self.h = next_step(h, fac, rejected_now, last, self.h);
                let t_new = if last { t_stop } else { t + h };
                if y.iter().any(|v| !v.is_finite()) {
                    return Err(SimError::NonFinite { t: t_new });
                }
                return Ok(t_new);
            }
            self.h = h * fac.min(1.0);
            self.rejected += 1;
            rejected_now = true;
        }
    }

    /// The dense-output coefficients of component `i` of the last accepted step, from its stages.
    #[inline(always)]
    fn coefficients(&self, i: usize) -> [f64; 5] {
        let h = self.h_done;
        let [k1, _, k3, k4, k5, k6, k7] = &self.k_last;
        let (y, y_new) = (self.y_old[i], self.y_last[i]);
        let dy = y_new - y;
        let bspl = h * k1[i] - dy;
        let c5 =
            h * (D[0] * k1[i] + D[2] * k3[i] + D[3] * k4[i] + D[4] * k5[i] + D[5] * k6[i] + D[6] * k7[i]);
        [y, dy, bspl, dy - h * k7[i] - bspl, c5]
    }

    /// Forms the dense-output coefficients of the last accepted step (once per step: the dense
    /// readers below call it).
    pub fn prepare_dense(&mut self) {
        if self.cont_ready {
            return;
        }
        // one pass over the components with `coefficients` inlined (the snapshot's
        // `last_step` forms the same numbers through it)
        for i in 0..self.y_old.len() {
            let c = self.coefficients(i);
            for (cont, v) in self.cont.iter_mut().zip(c) {
                cont[i] = v;
            }
        }
        self.cont_ready = true;
    }

    /// The last accepted step `(t_old, h_done, dense-output coefficients)`, for a snapshot.
    pub fn last_step(&self) -> (f64, f64, Vec<f64>) {
        if self.cont_ready {
            return (self.t_old, self.h_done, self.cont.concat());
        }
        let dim = self.y_old.len();
        let mut cont = vec![0.0; 5 * dim];
        for i in 0..dim {
            for (j, v) in self.coefficients(i).into_iter().enumerate() {
                cont[j * dim + i] = v;
            }
        }
        (self.t_old, self.h_done, cont)
    }

    /// Restores a step saved by [`Dopri5::last_step`] (`cont` has five times the dimension).
    pub fn set_last_step(&mut self, t_old: f64, h_done: f64, cont: &[f64]) {
        (self.t_old, self.h_done) = (t_old, h_done);
        load_coefficients(&mut self.cont, cont);
        self.cont_ready = true;
        self.square.forget();
    }

    /// `∫ (Σ_{i ∈ sum} y_i(s))² ds` from the start of the last accepted step to `t`, with
    /// `y(s)` its dense output: exact for the square of the quartic interpolant, from its
    /// antiderivative formed once per step (`SquareIntegral`). A quadrature integrated along
    /// (such as `∫δ² dt`) is read from this inside a step rather than from its own
    /// interpolant: the error control does not watch it, and this makes it as accurate as the
    /// components it integrates.
    pub fn dense_square_integral(&mut self, t: f64, sum: std::ops::Range<usize>) -> f64 {
        self.prepare_dense();
        let theta = ((t - self.t_old) / self.h_done).clamp(0.0, 1.0);
        self.square.integral(&self.cont, sum, theta) * self.h_done
    }

    /// The time the last accepted step started at.
    pub fn last_step_start(&self) -> f64 {
        self.t_old
    }

    /// The value of component `i` at the start of the last accepted step.
    pub fn step_start(&self, i: usize) -> f64 {
        if self.cont_ready { self.cont[0][i] } else { self.y_old[i] }
    }

    /// Dense output inside the last accepted step at time `t`, into `out`.
    pub fn dense(&mut self, t: f64, out: &mut [f64]) {
        self.prepare_dense();
        let s = ((t - self.t_old) / self.h_done).clamp(0.0, 1.0);
        let s1 = 1.0 - s;
        for (i, o) in out.iter_mut().enumerate() {
            *o = self.cont[0][i]
                + s * (self.cont[1][i]
                    + s1 * (self.cont[2][i] + s * (self.cont[3][i] + s1 * self.cont[4][i])));
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Where each method skips pow, the clamp decides anyway: its thresholds lie beyond
    /// `0.09^q` and `4.5^q`, and there and beyond them the factor is what `0.9 err^(−1/q)`
    /// clamped to [0.2, 10] gives; an error that is not finite gives the smallest factor.
    #[test]
    fn the_step_factor_skips_pow_only_where_the_clamp_decides() {
        for (q, control) in [(5, DOPRI5_CONTROL), (8, crate::sim::dop853::DOP853_CONTROL)] {
            assert_eq!(control.exponent, -1.0 / q as f64, "q = {q}");
            let (low, high) = control.clamped;
            assert!(low <= 0.09f64.powi(q) && high >= 4.5f64.powi(q), "q = {q}: {:?}", control.clamped);
            let clamp = |err: f64| (0.9 * f64::powf(err, control.exponent)).clamp(0.2, 10.0);
            for err in [0.0, 1e-300, low * 1e-3, low, high, high * 1e3, 1e300] {
                assert_eq!(control.factor(err), clamp(err), "q = {q}, err = {err}");
            }
            for err in [f64::NAN, f64::INFINITY] {
                assert_eq!(control.factor(err), 0.2, "q = {q}, err = {err}");
            }
        }
    }

    /// After a rejection a step does not grow, and a step cut short to land on the stop keeps
    /// the longer proposal it was cut from.
    #[test]
    fn the_next_step_after_a_rejection_or_a_landing() {
        assert_eq!(next_step(0.1, 2.0, false, false, 0.3), 0.2);
        assert_eq!(next_step(0.1, 2.0, true, false, 0.3), 0.1);
        assert_eq!(next_step(0.1, 0.5, true, false, 0.3), 0.05);
        assert_eq!(next_step(0.1, 2.0, false, true, 0.3), 0.3);
        assert_eq!(next_step(0.1, 4.0, false, true, 0.3), 0.4);
    }
}
