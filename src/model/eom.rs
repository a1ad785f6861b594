//! Equations of motion of the swinging container with sloshing liquid
//! (MODEL.md §3: the paper's eqs. (3a), (3b) and their linearisation (5a), (5b)).
//!
//! State `x = [θ, q_1..q_n, θ̇, q̇_1..q̇_n]`: swing angle θ \[rad\] positive when
//! the container lags behind a jib accelerating in +x, slosh displacements
//! `q_i` \[m\]. Input: jib acceleration `ü` [m/s²].
//!
//! The mass matrix is an arrow whose q-block is the identity, so the
//! accelerations come from one scalar division: the q rows give
//! `q̈_i = r_i + l_i θ̈`, and substituting into the θ row
//! `θ̈ = (r_0 + Σ m_i l_i r_i) / (I_eq − Σ m_i l_i² + Σ m_i q_i²)`.

use super::equivalent::{Equivalent, SloshMode};
use nalgebra::{DMatrix, DVector};
use serde::{Deserialize, Serialize};

/// The state `[θ, q_1..q_n, θ̇, q̇_1..q̇_n]` of `n` modes with swing `theta` \[rad\], swing rate
/// `theta_dot` [rad/s] and first slosh mode `q1` \[m\], the rest at rest.
pub fn initial_state(n: usize, theta: f64, theta_dot: f64, q1: f64) -> Vec<f64> {
    let mut x = vec![0.0; 2 * n + 2];
    x[0] = theta;
    x[1] = q1;
    x[n + 1] = theta_dot;
    x
}

/// `(sin θ, cos θ)`: Taylor polynomials for the swing angles the crane meets (|θ| ≤ 1/4 rad,
/// 14°), where the first omitted terms, `θ¹⁵/15!` and `θ¹⁴/14!`, are below 10⁻¹⁹; the
/// library's `sin_cos` beyond. The right-hand side needs both at every stage, and the
/// polynomials cost a fraction of the library's argument reduction.
#[inline]
pub fn sin_cos(theta: f64) -> (f64, f64) {
    if theta.abs() > 0.25 {
        return theta.sin_cos();
    }
    let x2 = theta * theta;
    // Horner in θ²: sin θ = θ (1 − θ²/3! + θ⁴/5! − …), cos θ = 1 − θ²/2! + θ⁴/4! − …
    const S: [f64; 6] =
        [-1.0 / 6.0, 1.0 / 120.0, -1.0 / 5040.0, 1.0 / 362880.0, -1.0 / 39916800.0, 1.0 / 6227020800.0];
    const C: [f64; 6] =
        [-1.0 / 2.0, 1.0 / 24.0, -1.0 / 720.0, 1.0 / 40320.0, -1.0 / 3628800.0, 1.0 / 479001600.0];
    let s = 1.0 + x2 * (S[0] + x2 * (S[1] + x2 * (S[2] + x2 * (S[3] + x2 * (S[4] + x2 * S[5])))));
    let c = 1.0 + x2 * (C[0] + x2 * (C[1] + x2 * (C[2] + x2 * (C[3] + x2 * (C[4] + x2 * C[5])))));
    (theta * s, c)
}

/// Which equations the plant integrates.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum ModelKind {
    /// Eqs. (3a), (3b).
    #[default]
    Nonlinear,
    /// Eqs. (5a), (5b).
    Linear,
}

/// The plant: an equivalent model plus the choice of equations.
#[derive(Clone, Debug, PartialEq)]
pub struct Plant {
    pub model: Equivalent,
    pub kind: ModelKind,
    /// `I_eq − Σ m_i l_i²`, the part of the solve's denominator that does not depend on the state.
    reduced_inertia: f64,
    /// Per mode, the constants of the right-hand side (computed once).
    coef: Vec<ModeCoef>,
}

/// What the right-hand side needs of mode i: `m_i`, `l_i`, `m_i l_i`, `2ζω_i`, `ω_i²`.
#[derive(Clone, Copy, Debug, PartialEq)]
struct ModeCoef {
    mass: f64,
    arm: f64,
    moment: f64,
    damp: f64,
    stiff: f64,
}

impl Plant {
    pub fn new(model: Equivalent, kind: ModelKind) -> Self {
        let reduced_inertia = model.i_eq - model.modes.iter().map(|m| m.mass * m.arm * m.arm).sum::<f64>();
        let coef = model
            .modes
            .iter()
            .map(|m| ModeCoef {
                mass: m.mass,
                arm: m.arm,
                moment: m.mass * m.arm,
                damp: 2.0 * model.zeta * m.omega,
                stiff: m.omega * m.omega,
            })
            .collect();
        Plant { model, kind, reduced_inertia, coef }
    }

    /// Number of sloshing modes `n`.
    pub fn n(&self) -> usize {
        self.model.n()
    }

    /// State length `2n + 2`.
    pub fn state_len(&self) -> usize {
        self.model.state_len()
    }

    /// Writes `ẋ = f(x, ü)` into `dx`. O(n), no allocation. Returns the wall wave height
    /// `δ = Σ q_i` at `x` ([`Plant::wave_height`]), summed on the way through the modes: the
    /// simulation integrates its square. Inlined into each stage of the integrators' steps, so
    /// that it is compiled with them for AVX and costs no call (the study's instructions −3 %).
    #[inline(always)]
    pub fn rhs(&self, x: &[f64], u: f64, dx: &mut [f64]) -> f64 {
        let n = self.n();
        let e = &self.model;
        let g = e.g;
        let (pos, vel) = x.split_at(n + 1);
        let (theta, q) = (pos[0], &pos[1..]);
        let (theta_dot, q_dot) = (vel[0], &vel[1..]);
        let (dpos, dvel) = dx.split_at_mut(n + 1);
        // the positions' derivatives are the velocities, copied in the loop over the modes
        // (a copy of its own is a call to memcpy, dearer than the few values it moves)
        let (d_theta, d_q) = dpos.split_at_mut(1);
        d_theta[0] = theta_dot;
        let (acc_theta, acc_q) = dvel.split_at_mut(1);

        let (s, c, tdot2) = match self.kind {
            ModelKind::Nonlinear => {
                let (s, c) = sin_cos(theta);
                (s, c, theta_dot * theta_dot)
            }
            ModelKind::Linear => (theta, 1.0, 0.0),
        };
        // r_i: the q rows with θ̈ moved over.
        let mut sum_mq = 0.0; // Σ m_i q_i
        let mut sum_mqqd = 0.0; // Σ m_i q_i q̇_i
        let mut sum_mq2 = 0.0; // Σ m_i q_i²
        let mut sum_mlr = 0.0; // Σ m_i l_i r_i
        let mut sum_q = 0.0; // δ = Σ q_i
        let forcing = g * s - c * u;
        for ((((r, dq), m), &qi), &qdi) in
            acc_q.iter_mut().zip(d_q.iter_mut()).zip(&self.coef).zip(q).zip(q_dot)
        {
            *dq = qdi;
            sum_q += qi;
            let r_i = (tdot2 - m.stiff) * qi - m.damp * qdi + forcing;
            *r = r_i;
            let mq = m.mass * qi;
            sum_mq += mq;
            sum_mqqd += mq * qdi;
            sum_mq2 += mq * qi;
            sum_mlr += m.moment * r_i;
        }
        let (r_0, denom) = match self.kind {
            ModelKind::Nonlinear => (
                (e.m_l * c + s * sum_mq) * u - 2.0 * sum_mqqd * theta_dot - (e.m_l * s - c * sum_mq) * g,
                self.reduced_inertia + sum_mq2,
            ),
            ModelKind::Linear => (e.m_l * u - e.m_l * g * theta + g * sum_mq, self.reduced_inertia),
        };
        let theta_dd = (r_0 + sum_mlr) / denom;
        acc_theta[0] = theta_dd;
        for (a, m) in acc_q.iter_mut().zip(&self.coef) {
            *a += m.arm * theta_dd;
        }
        sum_q
    }

    /// Accelerations `[θ̈, q̈_1..q̈_n]` from the full mass matrix and a dense LU
    /// solve: the reference the O(n) solve in [`Plant::rhs`] is tested against.
    pub fn dense_accelerations(&self, x: &[f64], u: f64) -> DVector<f64> {
        let n = self.n();
        let e = &self.model;
        let g = e.g;
        let (theta, theta_dot) = (x[0], x[n + 1]);
        let q = &x[1..n + 1];
        let q_dot = &x[n + 2..];
        let (s, c, tdot2, nonlinear) = match self.kind {
            ModelKind::Nonlinear => (theta.sin(), theta.cos(), theta_dot * theta_dot, 1.0),
            ModelKind::Linear => (theta, 1.0, 0.0, 0.0),
        };
        let mut mass = DMatrix::zeros(n + 1, n + 1);
        let mut rhs = DVector::zeros(n + 1);
        let sum_mq: f64 = e.modes.iter().zip(q).map(|(m, q)| m.mass * q).sum();
        let sum_mq2: f64 = e.modes.iter().zip(q).map(|(m, q)| m.mass * q * q).sum();
        let sum_mqqd: f64 = e.modes.iter().zip(q).zip(q_dot).map(|((m, q), qd)| m.mass * q * qd).sum();
        // (3a)/(5a): [I_eq + Σ m_i q_i²] θ̈ − Σ m_i l_i q̈_i + 2 [Σ m_i q_i q̇_i] θ̇
        //            + [M_l sin θ − cos θ Σ m_i q_i] g = [M_l cos θ + sin θ Σ m_i q_i] ü
        mass[(0, 0)] = e.i_eq + nonlinear * sum_mq2;
        rhs[0] = (e.m_l * c + nonlinear * s * sum_mq) * u
            - nonlinear * 2.0 * sum_mqqd * theta_dot
            - (e.m_l * s - c * sum_mq) * g;
        for (i, m) in e.modes.iter().enumerate() {
            mass[(0, i + 1)] = -m.mass * m.arm;
            // (3b)/(5b): −l_i θ̈ + q̈_i − q_i θ̇² + 2ζω_i q̇_i − g sin θ + ω_i² q_i = −cos θ ü
            mass[(i + 1, 0)] = -m.arm;
            mass[(i + 1, i + 1)] = 1.0;
            rhs[i + 1] =
                q[i] * tdot2 - 2.0 * e.zeta * m.omega * q_dot[i] + g * s - m.omega * m.omega * q[i] - c * u;
        }
        mass.lu().solve(&rhs).expect("the mass matrix is positive definite")
    }

    /// The linearised model `ẋ = F x + G ü` (eqs. 5a, 5b), whatever `kind` is.
    pub fn linear_matrices(&self) -> (DMatrix<f64>, DVector<f64>) {
        let lin = Plant { kind: ModelKind::Linear, ..self.clone() };
        let dim = self.state_len();
        let mut f = DMatrix::zeros(dim, dim);
        let mut x = vec![0.0; dim];
        let mut dx = vec![0.0; dim];
        for j in 0..dim {
            x[j] = 1.0;
            lin.rhs(&x, 0.0, &mut dx);
            f.set_column(j, &DVector::from_column_slice(&dx));
            x[j] = 0.0;
        }
        lin.rhs(&x, 1.0, &mut dx);
        (f, DVector::from_column_slice(&dx))
    }

    /// Wall wave height `δ = Σ q_i` \[m\] (eq. 2, mode-shape factor 1).
    pub fn wave_height(&self, x: &[f64]) -> f64 {
        x[1..self.n() + 1].iter().sum()
    }

    /// Wall force `F_x = m_f g sin θ + ½ Σ (k_i q_i + c_i q̇_i)` [N/m: per metre of container depth, as m_f = ρWh] (eq. 11).
    pub fn wall_force(&self, x: &[f64]) -> f64 {
        let n = self.n();
        let e = &self.model;
        let (q, q_dot) = (&x[1..=n], &x[n + 2..2 * n + 2]);
        let slosh: f64 =
            e.modes.iter().zip(q).zip(q_dot).map(|((m, q), q_dot)| spring_and_damper(m, *q, *q_dot)).sum();
        self.wall_force_of(x[0], slosh)
    }

    /// `F_x = m_f g sin θ + ½ slosh`, with `slosh = Σ (k_i q_i + c_i q̇_i)`.
    fn wall_force_of(&self, theta: f64, slosh: f64) -> f64 {
        self.model.m_f * self.model.g * sin_cos(theta).0 + 0.5 * slosh
    }

    /// The three outputs of the state `x` that sum over the modes, in one pass over them: the
    /// wave height ([`Plant::wave_height`]), the wall force ([`Plant::wall_force`]) and the
    /// residual vibration amplitude (eq. 15, [`residual_amplitude_inv`] with the reciprocals
    /// `1/ω_{n,k}` in `inv_omega_n` and `1/h` in `inv_h`). Each sum runs in the same order as
    /// in those, so the values are theirs bit for bit; an FMU forms them at every
    /// communication point, where three passes cost twice what one does.
    ///
    /// [`residual_amplitude_inv`]: super::residual_amplitude_inv
    pub fn mode_sums(&self, x: &[f64], inv_omega_n: &[f64], inv_h: f64) -> ModeSums {
        let n = self.n();
        let e = &self.model;
        let (Some(inv), Some(&w0)) = (inv_omega_n.get(1..=n), inv_omega_n.first()) else {
            // fewer frequencies than modes (the later modes take the last one): one by one
            return ModeSums {
                wave_height: self.wave_height(x),
                wall_force: self.wall_force(x),
                vibration_amplitude: super::residual_amplitude_inv(x, inv_omega_n, inv_h),
            };
        };
        let (q, q_dot) = (&x[1..=n], &x[n + 2..2 * n + 2]);
        // the radicand of an amplitude of eq. 15
        let sq = |a: f64, b: f64| a * a + b * b;
        // `Sum` of f64 starts from −0.0: so do these, for the same bits
        let (mut delta, mut slosh, mut spread) = (-0.0, -0.0, -0.0);
        // the modes two at a time, their amplitudes' square roots in one instruction (half the
        // square-root instructions); written out, not through a closure per mode, which
        // measured 1.5 % slower on the nonlinear maneuver
        for k in 0..n / 2 {
            let (i, j) = (2 * k, 2 * k + 1);
            delta += q[i];
            delta += q[j];
            slosh += spring_and_damper(&e.modes[i], q[i], q_dot[i]);
            slosh += spring_and_damper(&e.modes[j], q[j], q_dot[j]);
            let (a, b) = sqrt2(sq(q[i], q_dot[i] * inv[i]), sq(q[j], q_dot[j] * inv[j]));
            spread += a;
            spread += b;
        }
        // an odd mode out pairs with the swing
        let swing = sq(x[0], x[n + 1] * w0);
        let swing = if n % 2 == 1 {
            let i = n - 1;
            delta += q[i];
            slosh += spring_and_damper(&e.modes[i], q[i], q_dot[i]);
            let (a, s) = sqrt2(sq(q[i], q_dot[i] * inv[i]), swing);
            spread += a;
            s
        } else {
            swing.sqrt()
        };
        ModeSums {
            wave_height: delta,
            wall_force: self.wall_force_of(x[0], slosh),
            vibration_amplitude: swing + spread * inv_h,
        }
    }
}

/// Mode `m`'s spring and damper force `k q + c q̇` \[N/m\], its term of the wall force.
#[inline(always)]
fn spring_and_damper(m: &SloshMode, q: f64, q_dot: f64) -> f64 {
    m.stiffness * q + m.damping * q_dot
}

/// The square roots of `a` and `b`, both in one instruction on x86-64 (SSE2's `sqrtpd`, which
/// every x86-64 CPU has); correctly rounded, so the same bits as `f64::sqrt` of each.
#[inline(always)]
fn sqrt2(a: f64, b: f64) -> (f64, f64) {
    #[cfg(all(target_arch = "x86_64", target_feature = "sse2"))]
    {
        use std::arch::x86_64::{_mm_cvtsd_f64, _mm_set_pd, _mm_sqrt_pd, _mm_unpackhi_pd};
        // SAFETY: the intrinsics need SSE2, which this code is compiled with (the cfg above)
        unsafe {
            let r = _mm_sqrt_pd(_mm_set_pd(b, a));
            (_mm_cvtsd_f64(r), _mm_cvtsd_f64(_mm_unpackhi_pd(r, r)))
        }
    }
    #[cfg(not(all(target_arch = "x86_64", target_feature = "sse2")))]
    {
        (a.sqrt(), b.sqrt())
    }
}

/// What [`Plant::mode_sums`] forms.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ModeSums {
    /// Wave height at the wall `δ = Σ q_i` \[m\].
    pub wave_height: f64,
    /// Wall force `F_x` \[N/m\] (eq. 11).
    pub wall_force: f64,
    /// Residual vibration amplitude (eq. 15).
    pub vibration_amplitude: f64,
}

#[cfg(test)]
mod tests {
    use super::{ModelKind, Plant, sin_cos};
    use crate::model::{Equivalent, MAX_MODES, Params, residual_amplitude_inv};

    /// One pass over the modes gives each of the three outputs bit for bit as its own
    /// function does, on states with every term nonzero, with signed zeros, and with fewer
    /// frequencies than modes.
    #[test]
    fn mode_sums_are_the_three_outputs_bit_for_bit() {
        for n in [1, 2, 3, 5, 12, MAX_MODES] {
            let plant = Plant::new(
                Equivalent::new(&Params { n_modes: n, ..Params::default() }),
                ModelKind::Nonlinear,
            );
            let inv: Vec<f64> = (0..=n).map(|k| 1.0 / (1.7 + 3.1 * k as f64)).collect();
            let mixed: Vec<f64> =
                (0..2 * n + 2).map(|i| (0.37 * i as f64 + 0.1).sin() * 10f64.powi(-(i as i32 % 4))).collect();
            let zeros = vec![-0.0; 2 * n + 2];
            for x in [mixed, zeros] {
                for inv in [&inv[..], &inv[..1], &inv[..n]] {
                    let s = plant.mode_sums(&x, inv, 1.0 / 0.3);
                    let bits = |v: f64| v.to_bits();
                    assert_eq!(bits(s.wave_height), bits(plant.wave_height(&x)), "n = {n}, {x:?}");
                    assert_eq!(bits(s.wall_force), bits(plant.wall_force(&x)), "n = {n}, {x:?}");
                    let amp = residual_amplitude_inv(&x, inv, 1.0 / 0.3);
                    assert_eq!(bits(s.vibration_amplitude), bits(amp), "n = {n}, {x:?}");
                }
            }
        }
    }

    /// The polynomials agree with the library's sine and cosine to a few ulps over the
    /// whole range they are used in, and the library takes over beyond.
    #[test]
    fn sin_cos_matches_the_library() {
        for k in -3000..=3000 {
            let theta = k as f64 * 1e-4 + 1.234e-7;
            let (s, c) = sin_cos(theta);
            let (s0, c0) = theta.sin_cos();
            assert!((s - s0).abs() <= 4.0 * f64::EPSILON * s0.abs(), "sin {theta}: {s} vs {s0}");
            assert!((c - c0).abs() <= 2.0 * f64::EPSILON, "cos {theta}: {c} vs {c0}");
        }
        assert_eq!(sin_cos(0.0), (0.0, 1.0));
    }
}
