//! Dormand–Prince 8(5,3), "DOP853" (Hairer, Nørsett & Wanner, "Solving ODEs I", §II.10,
//! and Hairer's published coefficients of `dop853.f`): 12 stages, FSAL, the error
//! estimate that blends the 5th- and 3rd-order embedded solutions, step-size control with
//! exponent 1/8. Like [`super::Dopri5`] it never steps across its stop time and allocates
//! nothing after `new`. It has no dense output: it is here to be measured against
//! Dormand–Prince 5(4) (see `benches/core.rs`, group `integrators`).

// The coefficients are written as Hairer published them (30 digits), so that they can be
// checked against the source digit by digit; the compiler rounds them to the nearest f64.
#![allow(clippy::excessive_precision)]
// Index loops: each runs over several parallel arrays (stages, scales, maps) at once.
#![allow(clippy::needless_range_loop)]

use super::dopri::{SimError, Tolerances};

const STAGES: usize = 12;

const C: [f64; STAGES] = [
    0.0,
    0.526001519587677318785587544488e-01,
    0.789002279381515978178381316732e-01,
    0.118350341907227396726757197510,
    0.281649658092772603273242802490,
    0.333333333333333333333333333333,
    0.25,
    0.307692307692307692307692307692,
    0.651282051282051282051282051282,
    0.6,
    0.857142857142857142857142857142,
    1.0,
];

/// The stage coefficients `a_sj`, row s (j < s); row 12 holds the weights `b_j`.
#[rustfmt::skip]
const A: [[f64; STAGES]; STAGES + 1] = [
    [0.0; STAGES],
    [5.26001519587677318785587544488e-2, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0],
    [1.97250569845378994544595329183e-2, 5.91751709536136983633785987549e-2, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0],
    [2.95875854768068491816892993775e-2, 0.0, 8.87627564304205475450678981324e-2, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0],
    [2.41365134159266685502369798665e-1, 0.0, -8.84549479328286085344864962717e-1, 9.24834003261792003115737966543e-1, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0],
    [3.7037037037037037037037037037e-2, 0.0, 0.0, 1.70828608729473871279604482173e-1, 1.25467687566822425016691814123e-1, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0],
    [3.7109375e-2, 0.0, 0.0, 1.70252211019544039314978060272e-1, 6.02165389804559606850219397283e-2, -1.7578125e-2, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0],
    [3.70920001185047927108779319836e-2, 0.0, 0.0, 1.70383925712239993810214054705e-1, 1.07262030446373284651809199168e-1, -1.53194377486244017527936158236e-2, 8.27378916381402288758473766002e-3, 0.0, 0.0, 0.0, 0.0, 0.0],
    [6.24110958716075717114429577812e-1, 0.0, 0.0, -3.36089262944694129406857109825, -8.68219346841726006818189891453e-1, 2.75920996994467083049415600797e1, 2.01540675504778934086186788979e1, -4.34898841810699588477366255144e1, 0.0, 0.0, 0.0, 0.0],
    [4.77662536438264365890433908527e-1, 0.0, 0.0, -2.48811461997166764192642586468, -5.90290826836842996371446475743e-1, 2.12300514481811942347288949897e1, 1.52792336328824235832596922938e1, -3.32882109689848629194453265587e1, -2.03312017085086261358222928593e-2, 0.0, 0.0, 0.0],
    [-9.3714243008598732571704021658e-1, 0.0, 0.0, 5.18637242884406370830023853209, 1.09143734899672957818500254654, -8.14978701074692612513997267357, -1.85200656599969598641566180701e1, 2.27394870993505042818970056734e1, 2.49360555267965238987089396762, -3.0467644718982195003823669022, 0.0, 0.0],
    [2.27331014751653820792359768449, 0.0, 0.0, -1.05344954667372501984066689879e1, -2.00087205822486249909675718444, -1.79589318631187989172765950534e1, 2.79488845294199600508499808837e1, -2.85899827713502369474065508674, -8.87285693353062954433549289258, 1.23605671757943030647266201528e1, 6.43392746015763530355970484046e-1, 0.0],
    [5.42937341165687622380535766363e-2, 0.0, 0.0, 0.0, 0.0, 4.45031289275240888144113950566, 1.89151789931450038304281599044, -5.8012039600105847814672114227, 3.1116436695781989440891606237e-1, -1.52160949662516078556178806805e-1, 2.01365400804030348374776537501e-1, 4.47106157277725905176885569043e-2],
];

/// Weights of the 5th-order error estimate, per stage.
const E5: [f64; STAGES] = [
    0.1312004499419488073250102996e-1,
    0.0,
    0.0,
    0.0,
    0.0,
    -0.1225156446376204440720569753e1,
    -0.4957589496572501915214079952,
    0.1664377182454986536961530415e1,
    -0.3503288487499736816886487290,
    0.3341791187130174790297318841,
    0.8192320648511571246570742613e-1,
    -0.2235530786388629525884427845e-1,
];

/// The 3rd-order error estimate is `Σ (b_j − b̂_j) k_j`: `b̂` differs from `b` on these stages.
const E3_CORRECTION: [(usize, f64); 3] = [
    (0, 0.244094488188976377952755905512),
    (8, 0.733846688281611857341361741547),
    (11, 0.220588235294117647058823529412e-1),
];

/// The integrator's memory (see the module docs).
#[derive(Clone, Debug)]
pub struct Dop853 {
    tol: Tolerances,
    controlled: usize,
    /// Stages 1..12 and the derivative at the step's end (FSAL).
    k: [Vec<f64>; STAGES + 1],
    stage: Vec<f64>,
    y_new: Vec<f64>,
    /// Proposed next step length (0: choose one).
    pub h: f64,
    fsal: bool,
    /// Accepted and rejected steps and right-hand-side evaluations so far.
    pub accepted: u64,
    pub rejected: u64,
    pub evaluations: u64,
}

impl Dop853 {
    pub fn new(dim: usize, controlled: usize, tol: Tolerances) -> Self {
        let v = || vec![0.0; dim];
        Dop853 {
            tol,
            controlled,
            k: std::array::from_fn(|_| v()),
            stage: v(),
            y_new: v(),
            h: 0.0,
            fsal: false,
            accepted: 0,
            rejected: 0,
            evaluations: 0,
        }
    }

    /// Forget the stored derivative: the right-hand side changed (a switch).
    pub fn restart(&mut self) {
        self.fsal = false;
    }

    /// Stages 2..12 of a step of length `h` from `(t, y)` (stage 1, the derivative at `t`,
    /// in `k[0]`) and the new state into `y_new`.
    fn try_step<F: FnMut(f64, &[f64], &mut [f64])>(&mut self, f: &mut F, t: f64, y: &[f64], h: f64) {
        let dim = y.len();
        for s in 1..STAGES {
            let (done, rest) = self.k.split_at_mut(s);
            let a = &A[s];
            for i in 0..dim {
                let mut acc = 0.0;
                for (j, kj) in done.iter().enumerate() {
                    if a[j] != 0.0 {
                        acc += a[j] * kj[i];
                    }
                }
                self.stage[i] = y[i] + h * acc;
            }
            f(t + C[s] * h, &self.stage, &mut rest[0]);
            self.evaluations += 1;
        }
        let b = &A[STAGES];
        for i in 0..dim {
            let acc: f64 = (0..STAGES).map(|j| b[j] * self.k[j][i]).sum();
            self.y_new[i] = y[i] + h * acc;
        }
    }

    /// One step of length `h` without error control (for the order test); `y` moves on.
    pub fn fixed_step<F: FnMut(f64, &[f64], &mut [f64])>(
        &mut self,
        f: &mut F,
        t: f64,
        y: &mut [f64],
        h: f64,
    ) {
        f(t, y, &mut self.k[0]);
        self.evaluations += 1;
        self.try_step(f, t, y, h);
        y.copy_from_slice(&self.y_new);
    }

    /// Takes one accepted step from `(t, y)` toward `t_stop`, landing exactly on `t_stop`
    /// when it is within reach. Returns the new time; `y` holds the new state.
    pub fn step<F: FnMut(f64, &[f64], &mut [f64])>(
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
            self.evaluations += 1;
            self.fsal = true;
        }
        if self.h <= 0.0 {
            // a cautious first step; the controller grows it by up to 10× per step
            self.h = (1e-3 * span).min(1e-3);
        }
        let mut rejected_now = false;
        loop {
            let last = self.h >= span * (1.0 - 1e-12);
            let h = if last { span } else { self.h };
            let h_min = 16.0 * f64::EPSILON * t.abs().max(1e-3);
            if h < h_min && !last {
                return Err(SimError::StepTooSmall { t, h, rtol: self.tol.rtol });
            }
            let t_end = if last { t_stop } else { t + h };
            self.try_step(f, t, y, h);
            let b = &A[STAGES];
            let (rtol, atol) = (self.tol.rtol, self.tol.atol);
            let (mut err5, mut err3) = (0.0, 0.0);
            for i in 0..self.controlled {
                let sc = atol + rtol * y[i].abs().max(self.y_new[i].abs());
                let e5: f64 = (0..STAGES).map(|j| E5[j] * self.k[j][i]).sum();
                let mut e3: f64 = (0..STAGES).map(|j| b[j] * self.k[j][i]).sum();
                for (j, w) in E3_CORRECTION {
                    e3 -= w * self.k[j][i];
                }
                err5 += (e5 / sc).powi(2);
                err3 += (e3 / sc).powi(2);
            }
            let deno = err5 + 0.01 * err3;
            let err = if deno > 0.0 { h * err5 / (deno * self.controlled.max(1) as f64).sqrt() } else { 0.0 };
            if !err.is_finite() {
                if self.y_new.iter().any(|v| !v.is_finite()) && h <= h_min {
                    return Err(SimError::NonFinite { t });
                }
                self.h = h * 0.2;
                self.rejected += 1;
                rejected_now = true;
                continue;
            }
            let fac = if err == 0.0 { 10.0 } else { (0.9 * err.powf(-1.0 / 8.0)).clamp(0.2, 10.0) };
            if err <= 1.0 {
                f(t_end, &self.y_new, &mut self.k[STAGES]);
                self.evaluations += 1;
                y.copy_from_slice(&self.y_new);
                self.k.swap(0, STAGES);
                self.accepted += 1;
                let h_next = h * if rejected_now { fac.min(1.0) } else { fac };
                self.h = if last { self.h.max(h_next) } else { h_next };
                if y.iter().any(|v| !v.is_finite()) {
                    return Err(SimError::NonFinite { t: t_end });
                }
                return Ok(t_end);
            }
            self.h = h * fac.min(1.0);
            self.rejected += 1;
            rejected_now = true;
        }
    }
}
