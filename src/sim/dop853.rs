//! Dormand–Prince 8(5,3), "DOP853" (Hairer, Nørsett & Wanner, "Solving ODEs I", §II.10,
//! and Hairer's published coefficients of `dop853.f`): 12 stages, FSAL, the error
//! estimate that blends the 5th- and 3rd-order embedded solutions, step-size control with
//! exponent 1/8, and the 7th-order dense output that costs three more right-hand sides per
//! step. Like [`super::Dopri5`] it never steps across its stop time and allocates nothing
//! after `new`.
//!
//! The dense output of a step is formed only when the caller says an output may fall inside
//! it (`dense_after` of [`Dop853::step_with`]): the three extra stages are a quarter of a
//! step's cost, wasted on a step whose end is the only time read.

// The coefficients are written as Hairer published them (30 digits), so that they can be
// checked against the source digit by digit; the compiler rounds them to the nearest f64.
#![allow(clippy::excessive_precision)]
// Index loops: each runs over several parallel arrays (stages, scales, maps) at once.
#![allow(clippy::needless_range_loop)]

use super::dopri::{ErrorNorm, SimError, StepControl, Tolerances, load_coefficients, next_step};
use super::simd::{avx_dispatch, combine};
use super::square::SquareIntegral;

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

/// Weights of the 3rd-order error estimate `Σ (b_j − b̂_j) k_j`, per stage.
const E3: [f64; STAGES] = {
    let mut e = A[STAGES];
    let mut c = 0;
    while c < E3_CORRECTION.len() {
        let (j, w) = E3_CORRECTION[c];
        e[j] -= w;
        c += 1;
    }
    e
};

/// Nodes of the three extra stages of the dense output (`c_14`, `c_15`, `c_16`).
const C_DENSE: [f64; 3] = [0.1, 0.2, 0.777777777777777777777777777778];

/// Stage `s` (0-based: 13, 14, 15) of the dense output, `y + h Σ a_sj k_j`, as (j, a_sj): stage
/// 12 is the derivative at the step's end.
#[rustfmt::skip]
const A_DENSE: [[(usize, f64); 8]; 3] = [
    [(0, 5.61675022830479523392909219681e-2), (6, 2.53500210216624811088794765333e-1),
     (7, -2.46239037470802489917441475441e-1), (8, -1.24191423263816360469010140626e-1),
     (9, 1.5329179827876569731206322685e-1), (10, 8.20105229563468988491666602057e-3),
     (11, 7.56789766054569976138603589584e-3), (12, -8.298e-3)],
    [(0, 3.18346481635021405060768473261e-2), (5, 2.83009096723667755288322961402e-2),
     (6, 5.35419883074385676223797384372e-2), (7, -5.49237485713909884646569340306e-2),
     (10, -1.08347328697249322858509316994e-4), (11, 3.82571090835658412954920192323e-4),
     (12, -3.40465008687404560802977114492e-4), (13, 1.41312443674632500278074618366e-1)],
    [(0, -4.28896301583791923408573538692e-1), (5, -4.69762141536116384314449447206),
     (6, 7.68342119606259904184240953878), (7, 4.06898981839711007970213554331),
     (8, 3.56727187455281109270669543021e-1), (12, -1.39902416515901462129418009734e-3),
     (13, 2.9475147891527723389556272149), (14, -9.15095847217987001081870187138)],
];

/// The stages the dense output's last four coefficients combine: 1, 6..16 (0-based 0, 5..15).
const D_STAGES: [usize; 12] = [0, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15];

/// `d_{4..7, j}` over [`D_STAGES`].
#[rustfmt::skip]
const D: [[f64; 12]; 4] = [
    [-0.84289382761090128651353491142e+01, 0.56671495351937776962531783590e+00,
     -0.30689499459498916912797304727e+01, 0.23846676565120698287728149680e+01,
     0.21170345824450282767155149946e+01, -0.87139158377797299206789907490e+00,
     0.22404374302607882758541771650e+01, 0.63157877876946881815570249290e+00,
     -0.88990336451333310820698117400e-01, 0.18148505520854727256656404962e+02,
     -0.91946323924783554000451984436e+01, -0.44360363875948939664310572000e+01],
    [0.10427508642579134603413151009e+02, 0.24228349177525818288430175319e+03,
     0.16520045171727028198505394887e+03, -0.37454675472269020279518312152e+03,
     -0.22113666853125306036270938578e+02, 0.77334326684722638389603898808e+01,
     -0.30674084731089398182061213626e+02, -0.93321305264302278729567221706e+01,
     0.15697238121770843886131091075e+02, -0.31139403219565177677282850411e+02,
     -0.93529243588444783865713862664e+01, 0.35816841486394083752465898540e+02],
    [0.19985053242002433820987653617e+02, -0.38703730874935176555105901742e+03,
     -0.18917813819516756882830838328e+03, 0.52780815920542364900561016686e+03,
     -0.11573902539959630126141871134e+02, 0.68812326946963000169666922661e+01,
     -0.10006050966910838403183860980e+01, 0.77771377980534432092869265740e+00,
     -0.27782057523535084065932004339e+01, -0.60196695231264120758267380846e+02,
     0.84320405506677161018159903784e+02, 0.11992291136182789328035130030e+02],
    [-0.25693933462703749003312586129e+02, -0.15418974869023643374053993627e+03,
     -0.23152937917604549567536039109e+03, 0.35763911791061412378285349910e+03,
     0.93405324183624310003907691704e+02, -0.37458323136451633156875139351e+02,
     0.10409964950896230045147246184e+03, 0.29840293426660503123344363579e+02,
     -0.43533456590011143754432175058e+02, 0.96324553959188282948394950600e+02,
     -0.39177261675615439165231486172e+02, -0.14972683625798562581422125276e+03],
];

/// DOP853's step-size control: 0.09⁸ = 4.3047e-9, 4.5⁸ = 168151.25.
pub(super) const DOP853_CONTROL: StepControl = StepControl { exponent: -0.125, clamped: (4.3e-9, 168152.0) };

/// Number of dense-output coefficient vectors of a step.
pub const DENSE_COEFFICIENTS: usize = 8;

avx_dispatch! {
    /// The last four dense-output coefficient vectors `c_r = h Σ_j D[r][j] k_j` over the
    /// stages `k` ([`D_STAGES`]), component by component (four parameters, not an array, so
    /// that each is known to overlap nothing else).
    fn dense_sums(c4: &mut [f64], c5: &mut [f64], c6: &mut [f64], c7: &mut [f64], k: [&[f64]; 12], h: f64) =
        dense_sums_any;
}

#[inline(always)]
fn dense_sums_any(c4: &mut [f64], c5: &mut [f64], c6: &mut [f64], c7: &mut [f64], k: [&[f64]; 12], h: f64) {
    let dim = c4.len();
    let k: [&[f64]; 12] = k.map(|k| &k[..dim]);
    // one output at a time: each loop a row of sums over the stages, like a stage's `combine`
    for (r, c) in [c4, c5, c6, c7].into_iter().enumerate() {
        for (i, c) in c[..dim].iter_mut().enumerate() {
            let mut d = 0.0;
            for j in 0..12 {
                d += D[r][j] * k[j][i];
            }
            *c = h * d;
        }
    }
}

avx_dispatch! {
    /// The dense output `out` at `s` (`s1 = 1 − s`) from the coefficient vectors `c` (the
    /// first four) and `d` (the last four), component by component.
    fn dense_components(out: &mut [f64], c: [&[f64]; 4], d: [&[f64]; 4], s: f64, s1: f64) = dense_any;
}

#[inline(always)]
fn dense_any(out: &mut [f64], c: [&[f64]; 4], d: [&[f64]; 4], s: f64, s1: f64) {
    let head = c[0].iter().zip(c[1]).zip(c[2].iter().zip(c[3]));
    let tail = d[0].iter().zip(d[1]).zip(d[2].iter().zip(d[3]));
    for (o, (((a0, a1), (a2, a3)), ((a4, a5), (a6, a7)))) in out.iter_mut().zip(head.zip(tail)) {
        let tail = a4 + s * (a5 + s1 * (a6 + s * a7));
        *o = a0 + s * (a1 + s1 * (a2 + s * (a3 + s1 * tail)));
    }
}

/// The terms `(j, A[s][j])` of stage `s` over the listed `j`.
macro_rules! row {
    ($s:expr; $($j:expr),+) => { [$(($j, A[$s][$j])),+] };
}

/// The integrator's memory (see the module docs).
#[derive(Clone, Debug)]
pub struct Dop853 {
    /// The tolerances and the components of the error norm.
    control: ErrorNorm,
    /// Stages 1..12, the derivative at the step's end (FSAL) and the dense output's three.
    k: [Vec<f64>; 16],
    stage: Vec<f64>,
    y_new: Vec<f64>,
    /// The dense-output coefficients of the last accepted step, when formed.
    cont: [Vec<f64>; DENSE_COEFFICIENTS],
    cont_ready: bool,
    /// The antiderivative of the squared dense output, once per step.
    square: SquareIntegral<15>,
    /// Proposed next step length (0: choose one).
    pub h: f64,
    fsal: bool,
    /// Last accepted step `[t_old, t_old + h_done]`.
    t_old: f64,
    h_done: f64,
    /// Accepted and rejected steps and right-hand-side evaluations so far.
    pub accepted: u64,
    pub rejected: u64,
    pub evaluations: u64,
}

impl Dop853 {
    pub fn new(dim: usize, controlled: usize, tol: Tolerances) -> Self {
        let v = || vec![0.0; dim];
        Dop853 {
            control: ErrorNorm { tol, controlled, order: 8.0 },
            k: std::array::from_fn(|_| v()),
            stage: v(),
            y_new: v(),
            cont: std::array::from_fn(|_| v()),
            cont_ready: false,
            square: SquareIntegral::new(),
            h: 0.0,
            fsal: false,
            t_old: 0.0,
            h_done: 0.0,
            accepted: 0,
            rejected: 0,
            evaluations: 0,
        }
    }

    pub fn tolerances(&self) -> Tolerances {
        self.control.tol
    }

    /// Forget the stored derivative: the right-hand side changed (a switch).
    pub fn restart(&mut self) {
        self.fsal = false;
    }

    /// Stages 2..12 of a step of length `h` from `(t, y)` (stage 1, the derivative at `t`,
    /// in `k[0]`) and the new state into `y_new`.
    #[inline(always)]
    fn try_step<F: FnMut(f64, &[f64], &mut [f64])>(&mut self, f: &mut F, t: f64, y: &[f64], h: f64) {
        macro_rules! stage {
            ($s:expr; $($j:expr),+) => {{
                let (done, rest) = self.k.split_at_mut($s);
                combine(&mut self.stage, y, h, done, row!($s; $($j),+));
                f(t + C[$s] * h, &self.stage, &mut rest[0]);
            }};
        }
        stage!(1; 0);
        stage!(2; 0, 1);
        stage!(3; 0, 2);
        stage!(4; 0, 2, 3);
        stage!(5; 0, 3, 4);
        stage!(6; 0, 3, 4, 5);
        stage!(7; 0, 3, 4, 5, 6);
        stage!(8; 0, 3, 4, 5, 6, 7);
        stage!(9; 0, 3, 4, 5, 6, 7, 8);
        stage!(10; 0, 3, 4, 5, 6, 7, 8, 9);
        stage!(11; 0, 3, 4, 5, 6, 7, 8, 9, 10);
        self.evaluations += (STAGES - 1) as u64;
        combine(&mut self.y_new, y, h, &self.k, row!(STAGES; 0, 5, 6, 7, 8, 9, 10, 11));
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

    /// [`Dop853::step_with`] without dense output.
    pub fn step<F: FnMut(f64, &[f64], &mut [f64])>(
        &mut self,
        f: &mut F,
        t: f64,
        y: &mut [f64],
        t_stop: f64,
    ) -> Result<f64, SimError> {
        self.step_with(f, t, y, t_stop, f64::INFINITY)
    }

    avx_dispatch! {
        /// Takes one accepted step from `(t, y)` toward `t_stop`, landing exactly on `t_stop`
        /// when it is within reach, and forms its dense output when it ends after `dense_after`
        /// (an output may be read inside it). Returns the new time; `y` holds the new state.
        pub fn step_with<F: FnMut(f64, &[f64], &mut [f64])>(self: &mut Dop853, f: &mut F, t: f64, y: &mut [f64], t_stop: f64, dense_after: f64) -> Result<f64, SimError> =
            step_with_any;
    }

    /// [`Dop853::step_with`] as compiled for the baseline (the AVX copy compiles this).
    #[inline(always)]
    pub(super) fn step_with_any<F: FnMut(f64, &[f64], &mut [f64])>(
        &mut self,
        f: &mut F,
        t: f64,
        y: &mut [f64],
        t_stop: f64,
        dense_after: f64,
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
            self.h = self.control.initial_step(f, t, y, &mut self.k, &mut self.stage, span);
            self.evaluations += 1;
        }
        let mut rejected_now = false;
        loop {
            let last = self.h >= span * (1.0 - 1e-12);
            let h = if last { span } else { self.h };
            let h_min = 16.0 * f64::EPSILON * t.abs().max(1e-3);
            if h < h_min && !last {
                return Err(SimError::StepTooSmall { t, h, rtol: self.control.tol.rtol });
            }
            let t_end = if last { t_stop } else { t + h };
            self.try_step(f, t, y, h);
            let (rtol, atol) = (self.control.tol.rtol, self.control.tol.atol);
            let (mut err5, mut err3) = (0.0, 0.0);
            let k = &self.k;
            for i in 0..self.control.controlled {
                let sc = atol + rtol * y[i].abs().max(self.y_new[i].abs());
                let mut s5 = E5[0] * k[0][i];
                let mut s3 = E3[0] * k[0][i];
                for j in 5..STAGES {
                    s5 += E5[j] * k[j][i];
                    s3 += E3[j] * k[j][i];
                }
                err5 += (s5 / sc) * (s5 / sc);
                err3 += (s3 / sc) * (s3 / sc);
            }
            let deno = err5 + 0.01 * err3;
            let err = if deno > 0.0 {
                h * err5 / (deno * self.control.controlled.max(1) as f64).sqrt()
            } else {
                0.0
            };
            // a step that left the finite numbers is rejected (factor 0.2) until it is too short
            if !err.is_finite() && h <= h_min && self.y_new.iter().any(|v| !v.is_finite()) {
                return Err(SimError::NonFinite { t });
            }
            let fac = DOP853_CONTROL.factor(err);
            if err <= 1.0 {
                f(t_end, &self.y_new, &mut self.k[STAGES]);
                self.evaluations += 1;
                self.cont_ready = t_end > dense_after;
                self.square.forget();
                if self.cont_ready {
                    self.form_dense(f, t, y, h);
                }
                y.copy_from_slice(&self.y_new);
                self.k.swap(0, STAGES);
                self.t_old = t;
                self.h_done = h;
                self.accepted += 1;
                self.h = next_step(h, fac, rejected_now, last, self.h);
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

    /// The dense output of the accepted step `[t, t + h]` from `y` (the new state in `y_new`,
    /// the derivative there in `k[12]`): the three extra stages, then the eight coefficients.
    #[inline(always)]
    fn form_dense<F: FnMut(f64, &[f64], &mut [f64])>(&mut self, f: &mut F, t: f64, y: &[f64], h: f64) {
        for (s, (row, c)) in A_DENSE.iter().zip(C_DENSE).enumerate() {
            let (done, rest) = self.k.split_at_mut(STAGES + 1 + s);
            combine(&mut self.stage, y, h, done, *row);
            f(t + c * h, &self.stage, &mut rest[0]);
        }
        self.evaluations += 3;
        let dim = y.len();
        let k: [&[f64]; 12] = D_STAGES.map(|j| &self.k[j][..dim]);
        let (k1, k13) = (&self.k[0][..dim], &self.k[STAGES][..dim]);
        let [c0, c1, c2, c3, c4, c5, c6, c7] = &mut self.cont;
        let y_new = &self.y_new[..dim];
        for i in 0..dim {
            let dy = y_new[i] - y[i];
            let bspl = h * k1[i] - dy;
            c0[i] = y[i];
            c1[i] = dy;
            c2[i] = bspl;
            c3[i] = dy - h * k13[i] - bspl;
        }
        dense_sums(c4, c5, c6, c7, k, h);
    }

    /// The last accepted step `(t_old, h_done, dense-output coefficients)`, for a snapshot
    /// (the coefficients are zero when the step formed none).
    pub fn last_step(&self) -> (f64, f64, Vec<f64>) {
        (self.t_old, self.h_done, self.cont.concat())
    }

    /// Restores a step saved by [`Dop853::last_step`] (`cont` has eight times the dimension).
    pub fn set_last_step(&mut self, t_old: f64, h_done: f64, cont: &[f64]) {
        (self.t_old, self.h_done) = (t_old, h_done);
        load_coefficients(&mut self.cont, cont);
        self.cont_ready = true;
        self.square.forget();
    }

    /// The time the last accepted step started at.
    pub fn last_step_start(&self) -> f64 {
        self.t_old
    }

    /// The value of component `i` at the start of the last accepted step.
    pub fn step_start(&self, i: usize) -> f64 {
        self.cont[0][i]
    }

    /// Dense output inside the last accepted step at time `t`, into `out`.
    pub fn dense(&self, t: f64, out: &mut [f64]) {
        debug_assert!(self.cont_ready, "the step formed no dense output");
        let s = ((t - self.t_old) / self.h_done).clamp(0.0, 1.0);
        let s1 = 1.0 - s;
        let [c0, c1, c2, c3, c4, c5, c6, c7] = &self.cont;
        dense_components(out, [c0, c1, c2, c3], [c4, c5, c6, c7], s, s1)
    }

    /// `∫ (Σ_{i ∈ sum} y_i(s))² ds` from the start of the last accepted step to `t`, with
    /// `y(s)` its dense output: exact for the square of the 7th-degree interpolant (see
    /// [`super::Dopri5::dense_square_integral`]).
    pub fn dense_square_integral(&mut self, t: f64, sum: std::ops::Range<usize>) -> f64 {
        debug_assert!(self.cont_ready, "the step formed no dense output");
        let theta = ((t - self.t_old) / self.h_done).clamp(0.0, 1.0);
        self.square.integral(&self.cont, sum, theta) * self.h_done
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The dense-output loops compiled for AVX (where the CPU has it) give the bits of the
    /// plain ones, and those the sums written out in order, for every dimension up to a
    /// 30-mode state and beyond.
    #[test]
    fn the_avx_dense_loops_give_the_plain_bits() {
        crate::sim::simd::assert_the_host_has_avx();
        let mut rng = fastrand::Rng::with_seed(11);
        for dim in 1..=70 {
            let mut v = || -> Vec<f64> { (0..dim).map(|_| rng.f64() * 4.0 - 2.0).collect() };
            let k: Vec<Vec<f64>> = (0..16).map(|_| v()).collect();
            let h = 0.013;
            let stages: [&[f64]; 12] = D_STAGES.map(|j| &k[j][..]);
            let mut a: [Vec<f64>; 4] = std::array::from_fn(|_| vec![0.0; dim]);
            let mut b = a.clone();
            let [a4, a5, a6, a7] = &mut a;
            dense_sums(a4, a5, a6, a7, stages, h);
            let [b4, b5, b6, b7] = &mut b;
            dense_sums_any(b4, b5, b6, b7, stages, h);
            let d3: Vec<f64> =
                (0..dim).map(|i| h * (0..12).fold(0.0, |acc, j| acc + D[3][j] * stages[j][i])).collect();
            assert_eq!((&a, &a[3]), (&b, &d3), "dense sums, dim = {dim}");

            let c: [&[f64]; 4] = [&k[0], &k[1], &k[2], &k[3]];
            let d: [&[f64]; 4] = [&k[4], &k[5], &k[6], &k[7]];
            let (mut a, mut b) = (vec![0.0; dim], vec![0.0; dim]);
            dense_components(&mut a, c, d, 0.3, 0.7);
            dense_any(&mut b, c, d, 0.3, 0.7);
            assert_eq!(a, b, "dense output, dim = {dim}");
        }
    }

    #[test]
    fn the_stage_rows_list_every_nonzero_coefficient() {
        // the unrolled stages of `try_step` name these columns; every other entry must be 0
        let listed: [&[usize]; STAGES + 1] = [
            &[],
            &[0],
            &[0, 1],
            &[0, 2],
            &[0, 2, 3],
            &[0, 3, 4],
            &[0, 3, 4, 5],
            &[0, 3, 4, 5, 6],
            &[0, 3, 4, 5, 6, 7],
            &[0, 3, 4, 5, 6, 7, 8],
            &[0, 3, 4, 5, 6, 7, 8, 9],
            &[0, 3, 4, 5, 6, 7, 8, 9, 10],
            &[0, 5, 6, 7, 8, 9, 10, 11],
        ];
        for (s, cols) in listed.iter().enumerate() {
            for (j, a) in A[s].iter().enumerate() {
                assert_eq!(*a != 0.0, cols.contains(&j), "a[{s}][{j}] = {a}");
            }
        }
        for (j, e) in E5.iter().enumerate() {
            assert_eq!(*e != 0.0, j == 0 || j >= 5, "e5[{j}]");
        }
    }

    #[test]
    fn dense_output_is_seventh_order_and_interpolates_the_step() {
        // y' = y on one step of h: the interpolant's error at the midpoint falls as h^8
        let error = |h: f64| {
            // tolerances loose enough that the step is accepted at its proposed length
            let mut m = Dop853::new(1, 1, Tolerances { rtol: 0.5, atol: 1.0 });
            let mut f = |_: f64, y: &[f64], dy: &mut [f64]| dy[0] = y[0];
            m.h = h;
            let mut y = [1.0];
            let t = m.step_with(&mut f, 0.0, &mut y, 10.0, f64::NEG_INFINITY).unwrap();
            assert_eq!(t, h, "one step of the proposed length");
            let mut out = [0.0];
            m.dense(0.0, &mut out);
            assert_eq!(out[0], 1.0, "the interpolant starts at the step's start");
            m.dense(h, &mut out);
            assert!((out[0] - y[0]).abs() <= 1e-15, "and ends at its end");
            m.dense(0.4 * h, &mut out);
            (out[0] - (0.4 * h).exp()).abs()
        };
        let (coarse, fine) = (error(0.8), error(0.4));
        let order = (coarse / fine).log2();
        assert!((7.3..=8.7).contains(&order), "local order {order} (errors {coarse:e}, {fine:e})");
    }
}
