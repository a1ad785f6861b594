//! The simulation's integrator: Dormand–Prince 5(4) or DOP853 behind one interface (steps with
//! a stop, the dense output, Ψ's square integral, the step a snapshot carries).

use super::dop853::{DENSE_COEFFICIENTS as DOP853_COEFFICIENTS, Dop853};
use super::dopri::{DENSE_COEFFICIENTS as DOPRI5_COEFFICIENTS, Dopri5, SimError, Tolerances};

/// Which Runge–Kutta pair integrates the plant.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Method {
    /// Dormand–Prince 5(4), 6 stages per step (FSAL), 4th-order dense output formed lazily.
    Dopri5,
    /// DOP853, 12 stages per step (FSAL), 7th-order dense output at 3 more stages.
    Dop853,
}

impl Method {
    /// The shortest piece of a command \[s\] that DOP853 integrates; shorter ones go to
    /// Dormand–Prince 5(4). A piece costs at least one step and a restart: 13 right-hand sides
    /// of DOP853 against 7, while on a long piece DOP853 takes about a fifth of the steps at
    /// twice the stages (docs/speed.md). At rtol = 1e-9 the two break even near 8 ms.
    pub const DOP853_SHORTEST_PIECE: f64 = 0.01;

    /// DOP853 holds each step to this fraction of the simulation's tolerances. Its steps are
    /// five times as long as Dormand–Prince's, and over a run at the same tolerances its
    /// global error came out twice as large: 1.7e-8 of q₁'s range at h/W = 0.6 (Table 3),
    /// where Dormand–Prince 5(4) reaches 5e-9 and both paths of a designed command must agree
    /// to 10 rtol. At a quarter it is 3.5e-9, for 17 % more steps.
    pub const DOP853_TOLERANCE_SCALE: f64 = 0.25;

    /// Number of dense-output coefficient vectors of a step.
    pub fn dense_coefficients(self) -> usize {
        match self {
            Method::Dopri5 => DOPRI5_COEFFICIENTS,
            Method::Dop853 => DOP853_COEFFICIENTS,
        }
    }

    /// The method for a piece of the drive `length` seconds long.
    pub fn for_piece(length: f64) -> Method {
        if length >= Self::DOP853_SHORTEST_PIECE { Method::Dop853 } else { Method::Dopri5 }
    }
}

/// An integrator of either [`Method`].
#[derive(Clone, Debug)]
pub enum Integrator {
    Dopri5(Dopri5),
    Dop853(Dop853),
}

macro_rules! both {
    ($self:expr, $m:ident => $e:expr) => {
        match $self {
            Integrator::Dopri5($m) => $e,
            Integrator::Dop853($m) => $e,
        }
    };
}

impl Integrator {
    /// `dim` integrated values of which the first `controlled` enter the error norm.
    pub fn new(method: Method, dim: usize, controlled: usize, tol: Tolerances) -> Self {
        match method {
            Method::Dopri5 => Integrator::Dopri5(Dopri5::new(dim, controlled, tol)),
            Method::Dop853 => {
                let f = Method::DOP853_TOLERANCE_SCALE;
                Integrator::Dop853(Dop853::new(
                    dim,
                    controlled,
                    Tolerances { rtol: tol.rtol * f, atol: tol.atol * f },
                ))
            }
        }
    }

    pub fn method(&self) -> Method {
        match self {
            Integrator::Dopri5(_) => Method::Dopri5,
            Integrator::Dop853(_) => Method::Dop853,
        }
    }

    /// One accepted step toward `t_stop` (landing on it when within reach); an output may be
    /// read inside the step when it ends after `dense_after`.
    #[inline]
    pub fn step<F: FnMut(f64, &[f64], &mut [f64])>(
        &mut self,
        f: &mut F,
        t: f64,
        y: &mut [f64],
        t_stop: f64,
        dense_after: f64,
    ) -> Result<f64, SimError> {
        match self {
            // its dense output is formed when read
            Integrator::Dopri5(m) => m.step(f, t, y, t_stop),
            Integrator::Dop853(m) => m.step_with(f, t, y, t_stop, dense_after),
        }
    }

    /// Forget the stored derivative: the right-hand side changed.
    pub fn restart(&mut self) {
        both!(self, m => m.restart())
    }

    /// The proposed next step (0: the integrator chooses).
    pub fn h(&self) -> f64 {
        both!(self, m => m.h)
    }

    pub fn set_h(&mut self, h: f64) {
        both!(self, m => m.h = h)
    }

    /// Accepted and rejected steps so far.
    pub fn counts(&self) -> (u64, u64) {
        both!(self, m => (m.accepted, m.rejected))
    }

    pub fn set_counts(&mut self, (accepted, rejected): (u64, u64)) {
        both!(self, m => { m.accepted = accepted; m.rejected = rejected; })
    }

    /// The last accepted step `(t_old, h_done, dense-output coefficients)`.
    pub fn last_step(&self) -> (f64, f64, Vec<f64>) {
        both!(self, m => m.last_step())
    }

    /// Restores a step saved by [`Integrator::last_step`].
    pub fn set_last_step(&mut self, t_old: f64, h_done: f64, cont: &[f64]) {
        both!(self, m => m.set_last_step(t_old, h_done, cont))
    }

    /// The time the last accepted step started at.
    pub fn last_step_start(&self) -> f64 {
        both!(self, m => m.last_step_start())
    }

    /// The value of component `i` at the start of the last accepted step.
    pub fn step_start(&self, i: usize) -> f64 {
        both!(self, m => m.step_start(i))
    }

    /// Dense output inside the last accepted step at `t`, into `out`.
    #[inline]
    pub fn dense(&mut self, t: f64, out: &mut [f64]) {
        both!(self, m => m.dense(t, out))
    }

    /// `∫ (Σ_{i ∈ sum} y_i)² ds` over the last accepted step up to `t`, from its dense output.
    #[inline]
    pub fn dense_square_integral(&mut self, t: f64, sum: std::ops::Range<usize>) -> f64 {
        both!(self, m => m.dense_square_integral(t, sum))
    }
}

/// Both integrators of a simulation: the one in force and the other, each with its proposed
/// step, so that every piece of the drive is integrated by the method that suits its length
/// ([`Method::for_piece`]) and a piece of either kind repeats the same steps.
#[derive(Clone, Debug)]
pub struct Solvers {
    active: Integrator,
    other: Integrator,
}

impl Solvers {
    pub fn new(dim: usize, controlled: usize, tol: Tolerances) -> Self {
        Solvers {
            active: Integrator::new(Method::Dopri5, dim, controlled, tol),
            other: Integrator::new(Method::Dop853, dim, controlled, tol),
        }
    }

    /// Puts `method` in force (restarted when it changes).
    pub fn select(&mut self, method: Method) {
        if self.active.method() != method {
            std::mem::swap(&mut self.active, &mut self.other);
            self.active.restart();
        }
    }

    fn of(&self, method: Method) -> &Integrator {
        if self.active.method() == method { &self.active } else { &self.other }
    }

    fn of_mut(&mut self, method: Method) -> &mut Integrator {
        if self.active.method() == method { &mut self.active } else { &mut self.other }
    }

    /// The proposed next step of each method, `[Dormand–Prince 5(4), DOP853]`.
    pub fn proposals(&self) -> [f64; 2] {
        [self.of(Method::Dopri5).h(), self.of(Method::Dop853).h()]
    }

    pub fn set_proposals(&mut self, [h5, h8]: [f64; 2]) {
        self.of_mut(Method::Dopri5).set_h(h5);
        self.of_mut(Method::Dop853).set_h(h8);
    }

    /// Accepted and rejected steps of both so far.
    pub fn counts(&self) -> (u64, u64) {
        let ((a1, r1), (a2, r2)) = (self.active.counts(), self.other.counts());
        (a1 + a2, r1 + r2)
    }

    /// Both with the tolerances `tol` from now on; proposed steps and counts carry over.
    pub fn set_tolerances(&mut self, tol: Tolerances, dim: usize, controlled: usize) {
        for m in [&mut self.active, &mut self.other] {
            let mut fresh = Integrator::new(m.method(), dim, controlled, tol);
            fresh.set_h(m.h());
            fresh.set_counts(m.counts());
            *m = fresh;
        }
    }

    /// Forgets both stored derivatives.
    pub fn restart(&mut self) {
        self.active.restart();
        self.other.restart();
    }
}

impl std::ops::Deref for Solvers {
    type Target = Integrator;
    fn deref(&self) -> &Integrator {
        &self.active
    }
}

impl std::ops::DerefMut for Solvers {
    fn deref_mut(&mut self) -> &mut Integrator {
        &mut self.active
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::{Equivalent, ModelKind, Params, Plant};

    impl Integrator {
        /// [`Integrator::step`] through each method's baseline copy of its step.
        fn step_plain<F: FnMut(f64, &[f64], &mut [f64])>(
            &mut self,
            f: &mut F,
            t: f64,
            y: &mut [f64],
            t_stop: f64,
        ) -> Result<f64, SimError> {
            match self {
                Integrator::Dopri5(m) => m.step_any(f, t, y, t_stop),
                Integrator::Dop853(m) => m.step_with_any(f, t, y, t_stop, f64::NEG_INFINITY),
            }
        }
    }

    /// Each method's step compiled for AVX (where the CPU has it) gives the bits of its
    /// baseline copy: the same states, step lengths and dense output over a swing of the
    /// five-mode plant with a switch of the jib acceleration.
    #[test]
    fn the_avx_steps_give_the_plain_bits() {
        crate::sim::simd::assert_the_host_has_avx();
        let plant =
            Plant::new(Equivalent::new(&Params { n_modes: 5, ..Params::default() }), ModelKind::Nonlinear);
        let dim = plant.state_len();
        let mut f = |t: f64, y: &[f64], dy: &mut [f64]| {
            plant.rhs(y, if t < 0.7 { 0.8 } else { -0.3 }, dy);
        };
        for method in [Method::Dopri5, Method::Dop853] {
            let mut a = Integrator::new(method, dim, dim, Tolerances::default());
            let mut b = a.clone();
            let (mut ya, mut yb) = (vec![0.0; dim], vec![0.0; dim]);
            let (mut ta, mut tb) = (0.0, 0.0);
            let (mut da, mut db) = (vec![0.0; dim], vec![0.0; dim]);
            for stop in [0.7, 3.0] {
                a.restart();
                b.restart();
                while ta < stop {
                    ta = a.step(&mut f, ta, &mut ya, stop, f64::NEG_INFINITY).unwrap();
                    tb = b.step_plain(&mut f, tb, &mut yb, stop).unwrap();
                    assert_eq!((ta, a.h(), &ya), (tb, b.h(), &yb), "{method:?}: the step to t = {ta}");
                    let mid = a.last_step_start() + 0.4 * (ta - a.last_step_start());
                    a.dense(mid, &mut da);
                    b.dense(mid, &mut db);
                    assert_eq!(da, db, "{method:?}: the dense output at t = {mid}");
                }
            }
            assert!(a.counts().0 > 5, "{method:?}: a run of several steps, {:?}", a.counts());
        }
    }
}
