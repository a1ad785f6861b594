//! Impulse sequences (input shapers) and their convolution with a command.
//!
//! A shaper is `Σ_k A_k δ(t − t_k)`, `0 = t_1 < t_2 < … < t_m` \[s\], amplitudes
//! `A_k` [-] normalised to `Σ A_k = 1`. Convolving it with a rest-to-rest
//! command keeps the final velocity and the distance and delays the end by
//! `t_m`. The paper's eq. (13) writes the same sequence with `Σ A_k = a_max`
//! and convolves it with a unit rigid-body command: the product is the same.
//!
//! A damped mode `λ = −ζω + iω√(1−ζ²)` (one of the coupled modes of the linear
//! model, see [`Mode::coupled`]) keeps, after the shaped command, the fraction
//! `V(ω, ζ) = e^{−ζωt_m} √(C² + S²)`, `C = Σ A_k e^{ζωt_k} cos(ω_d t_k)`,
//! `S = Σ A_k e^{ζωt_k} sin(ω_d t_k)` (Singer & Seering 1990) of the vibration
//! amplitude that the unshaped command leaves at its own end: the modal state
//! after the shaped command is the unshaped one times `Σ A_k e^{λ(t_m − t_k)}`.

use super::error::DesignError;
use super::profile::{Command, Shape};
use crate::model::Modal;
use nalgebra::Complex;
use serde::{Deserialize, Serialize};

/// One damped vibration mode: natural frequency `ω` [rad/s] and damping ratio `ζ` [-].
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Mode {
    pub omega: f64,
    pub zeta: f64,
}

impl Mode {
    /// The mode of the eigenvalue `λ` (upper half-plane): `ω = |λ|`, `ζ = −Re λ / |λ|`.
    /// A rounding-level `|ζ| < 1e-9` (an undamped model's eigenvalues) is taken as 0.
    pub fn from_eigenvalue(lambda: Complex<f64>) -> Self {
        let omega = lambda.norm();
        let zeta = -lambda.re / omega;
        Mode { omega, zeta: if zeta.abs() < 1e-9 { 0.0 } else { zeta } }
    }

    /// The coupled modes of a linear model, swing mode first (`n + 1` of them).
    pub fn coupled(modal: &Modal) -> Vec<Mode> {
        modal.lambda.iter().map(|&l| Mode::from_eigenvalue(l)).collect()
    }

    /// Damped frequency `ω_d = ω √(1 − ζ²)` [rad/s].
    pub fn damped(&self) -> f64 {
        self.omega * (1.0 - self.zeta * self.zeta).sqrt()
    }

    /// Damped period `T_d = 2π/ω_d` \[s\].
    pub fn period(&self) -> f64 {
        2.0 * std::f64::consts::PI / self.damped()
    }

    /// The eigenvalue `λ = −ζω + iω_d`.
    pub fn eigenvalue(&self) -> Complex<f64> {
        Complex::new(-self.zeta * self.omega, self.damped())
    }

    pub(crate) fn validate(&self, what: &'static str) -> Result<(), DesignError> {
        if !(self.omega.is_finite() && self.omega > 0.0) {
            return Err(DesignError::setting(what, self.omega, "a natural frequency > 0 rad/s"));
        }
        if !(self.zeta.is_finite() && (0.0..1.0).contains(&self.zeta)) {
            return Err(DesignError::setting(what, self.zeta, "a damping ratio with 0 <= zeta < 1"));
        }
        Ok(())
    }
}

/// An impulse sequence `Σ A_k δ(t − t_k)` with ascending times from 0.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Impulses {
    /// Impulse times `t_k` \[s\], ascending, `t_1 = 0`.
    pub times: Vec<f64>,
    /// Amplitudes `A_k` [-] (`Σ A_k = 1` for a shaper).
    pub amplitudes: Vec<f64>,
}

/// Times closer than this [s] are one impulse (convolution merges them).
const MERGE: f64 = 1e-12;

/// Most impulses a convolved shaper may have (counted before coincident times merge).
///
/// The shaped TORB command switches at every impulse time plus each TORB edge, and the
/// simulation stops at every switch: 4096 impulses are ~16 000 command segments, still a
/// design and a run of well under a second. It covers ZV on 12 modes, ZVD, MZV and EI on 7,
/// ZVDD and 2-hump EI on 6: more modes than a sloshing container has above the noise (the
/// slosh masses fall off as 1/j³). The count grows as `k^modes`, so without a cap 13 ZVDD
/// modes already ask for 2³² impulses: an allocation that aborts the host.
pub const MAX_IMPULSES: usize = 4096;

impl Impulses {
    /// A sequence from its times and amplitudes (sorted by time; coincident times merged).
    pub fn new(times: Vec<f64>, amplitudes: Vec<f64>) -> Result<Self, DesignError> {
        if times.len() != amplitudes.len() || times.is_empty() {
            return Err(DesignError::setting(
                "impulses",
                times.len() as f64,
                format!("as many times as amplitudes ({}), at least one", amplitudes.len()),
            ));
        }
        if let Some(&t) = times.iter().find(|t| !(t.is_finite() && **t >= 0.0)) {
            return Err(DesignError::setting("impulse time", t, "a finite time >= 0 s"));
        }
        if let Some(&a) = amplitudes.iter().find(|a| !a.is_finite()) {
            return Err(DesignError::setting("impulse amplitude", a, "a finite number"));
        }
        let mut pairs: Vec<(f64, f64)> = times.into_iter().zip(amplitudes).collect();
        pairs.sort_by(|a, b| a.0.total_cmp(&b.0));
        Ok(Self::merged(pairs))
    }

    /// The identity: one unit impulse at 0.
    pub fn identity() -> Self {
        Impulses { times: vec![0.0], amplitudes: vec![1.0] }
    }

    fn merged(sorted: Vec<(f64, f64)>) -> Self {
        let mut times: Vec<f64> = Vec::with_capacity(sorted.len());
        let mut amplitudes: Vec<f64> = Vec::with_capacity(sorted.len());
        for (t, a) in sorted {
            match times.last() {
                Some(&last) if t - last <= MERGE => *amplitudes.last_mut().unwrap() += a,
                _ => {
                    times.push(t);
                    amplitudes.push(a);
                }
            }
        }
        Impulses { times, amplitudes }
    }

    /// Number of impulses.
    pub fn len(&self) -> usize {
        self.times.len()
    }

    pub fn is_empty(&self) -> bool {
        self.times.is_empty()
    }

    /// Duration `t_m − t_1` \[s\]: the delay the shaper adds.
    pub fn duration(&self) -> f64 {
        self.times.last().copied().unwrap_or(0.0) - self.times.first().copied().unwrap_or(0.0)
    }

    /// `Σ A_k`.
    pub fn sum(&self) -> f64 {
        self.amplitudes.iter().sum()
    }

    /// The convolution of two sequences (every pair of impulses; coincident times merged).
    pub fn convolve(&self, other: &Impulses) -> Impulses {
        let mut pairs = Vec::with_capacity(self.len() * other.len());
        for (&t, &a) in self.times.iter().zip(&self.amplitudes) {
            for (&s, &b) in other.times.iter().zip(&other.amplitudes) {
                pairs.push((t + s, a * b));
            }
        }
        pairs.sort_by(|a, b| a.0.total_cmp(&b.0));
        Self::merged(pairs)
    }

    /// The convolution of all `shapers` (the identity for none), refused before any
    /// allocation when the product of their impulse counts exceeds [`MAX_IMPULSES`]
    /// (`what` names the shaper in the error).
    pub fn convolve_all(shapers: &[Impulses], what: &'static str) -> Result<Impulses, DesignError> {
        let count = shapers.iter().fold(1u128, |acc, s| acc.saturating_mul(s.len() as u128));
        if count > MAX_IMPULSES as u128 {
            // the most leading (lowest) modes whose product still fits
            let mut fits = 0;
            let mut product = 1u128;
            for s in shapers {
                product = product.saturating_mul(s.len() as u128);
                if product > MAX_IMPULSES as u128 {
                    break;
                }
                fits += 1;
            }
            return Err(DesignError::Impulses {
                shaper: what,
                modes: shapers.len(),
                count,
                limit: MAX_IMPULSES,
                max_modes: fits,
            });
        }
        Ok(shapers.iter().fold(Impulses::identity(), |acc, s| acc.convolve(s)))
    }

    /// `Σ_k A_k e^{λ(t_m − t_k)}`: the factor by which the shaper multiplies the modal state
    /// left by the unshaped command (at each command's own end) for the eigenvalue `λ`.
    pub fn modal_factor(&self, lambda: Complex<f64>) -> Complex<f64> {
        let t_m = self.times.last().copied().unwrap_or(0.0);
        self.times.iter().zip(&self.amplitudes).map(|(&t, &a)| a * (lambda * (t_m - t)).exp()).sum()
    }

    /// Residual vibration ratio `V(ω, ζ) = e^{−ζωt_m} √(C² + S²)` of the mode (see the module doc).
    pub fn vibration(&self, mode: Mode) -> f64 {
        self.modal_factor(mode.eigenvalue()).norm()
    }

    /// Smallest amplitude (a shaper with all `A_k > 0` never makes `|ü|` exceed the unshaped peak).
    pub fn min_amplitude(&self) -> f64 {
        self.amplitudes.iter().copied().fold(f64::INFINITY, f64::min)
    }

    /// The convolution `ü_s(t) = Σ_k A_k ü(t − t_k)` of a piecewise-constant `command`
    /// with the impulses. The shaped acceleration stage ends `t_m` after the original one.
    pub fn shape(&self, command: &Command) -> Result<Command, DesignError> {
        let mut edges = vec![0.0];
        for seg in command.segments() {
            if let Shape::Sines(_) = seg.shape {
                return Err(DesignError::setting(
                    "command",
                    seg.start,
                    "a piecewise-constant command to convolve with a shaper (a sine segment starts here)",
                ));
            }
            edges.push(seg.end);
        }
        let mut times: Vec<f64> =
            self.times.iter().flat_map(|&tk| edges.iter().map(move |&e| e + tk)).collect();
        times.sort_by(f64::total_cmp);
        times.dedup_by(|b, a| *b - *a <= MERGE);
        // At a piece's midpoint `mid` the copy delayed by `t_k` reads segment j of the command
        // when `start_j <= mid - t_k < end_j`, i.e. for the impulses with
        // `mid - end_j < t_k <= mid - start_j`: a contiguous run of k (the times ascend), whose
        // amplitudes sum to a difference of prefix sums. Both ends of each run only move forward
        // as the midpoints increase, so the whole command costs O(pieces · segments + impulses)
        // instead of a sum over every impulse per piece (a ZVDD on five modes has 1024).
        let segments = command.segments();
        let mut prefix = Vec::with_capacity(self.amplitudes.len() + 1);
        prefix.push(0.0);
        let mut total = 0.0;
        for &a in &self.amplitudes {
            total += a;
            prefix.push(total);
        }
        // Per segment: the first impulse with `t_k > mid - end_j` and with `t_k > mid - start_j`.
        let mut lo = vec![0usize; segments.len()];
        let mut hi = vec![0usize; segments.len()];
        let tk = &self.times;
        let pieces: Vec<(f64, Shape)> = times
            .windows(2)
            .map(|w| {
                let mid = 0.5 * (w[0] + w[1]);
                let mut a = 0.0;
                for (j, seg) in segments.iter().enumerate() {
                    let Shape::Const(accel) = seg.shape else { continue };
                    let start = if j == 0 { 0.0 } else { segments[j - 1].end };
                    while lo[j] < tk.len() && mid - tk[lo[j]] >= seg.end {
                        lo[j] += 1;
                    }
                    while hi[j] < tk.len() && mid - tk[hi[j]] >= start {
                        hi[j] += 1;
                    }
                    if hi[j] > lo[j] && accel != 0.0 {
                        a += accel * (prefix[hi[j]] - prefix[lo[j]]);
                    }
                }
                (w[1] - w[0], Shape::Const(a))
            })
            .collect();
        Ok(Command::from_pieces(pieces, command.accel_end() + self.duration()))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn convolution_merges_coincident_impulses() {
        let zv = Impulses::new(vec![0.0, 1.0], vec![0.5, 0.5]).unwrap();
        let zvd = zv.convolve(&zv);
        assert_eq!(zvd.times, vec![0.0, 1.0, 2.0]);
        assert_eq!(zvd.amplitudes, vec![0.25, 0.5, 0.25]);
    }

    /// Every piece of a shaped command holds the convolution's definition
    /// `Σ_k A_k ü(t − t_k)` at its midpoint, summed directly over all impulses.
    #[test]
    fn shaped_pieces_are_the_direct_convolution_sum() {
        let c = Command::from_pieces(
            [
                (0.4, Shape::Const(0.5)),
                (2.0, Shape::Const(0.0)),
                (0.3, Shape::Const(-0.7)),
                (0.1, Shape::Const(0.2)),
            ],
            0.4,
        );
        let modes = [
            Mode { omega: 2.1, zeta: 0.0 },
            Mode { omega: 9.3, zeta: 0.01 },
            Mode { omega: 17.0, zeta: 0.02 },
        ];
        let parts: Vec<Impulses> = modes
            .iter()
            .map(|&m| {
                let t = m.period();
                Impulses::new(vec![0.0, 0.5 * t, t, 1.5 * t], vec![0.125, 0.375, 0.375, 0.125]).unwrap()
            })
            .collect();
        let s = Impulses::convolve_all(&parts, "test").unwrap();
        assert_eq!(s.len(), 64);
        let shaped = s.shape(&c).unwrap();
        assert!(shaped.segments().len() > 100);
        for seg in shaped.segments() {
            let mid = 0.5 * (seg.start + seg.end);
            let direct: f64 = s.times.iter().zip(&s.amplitudes).map(|(&t, &a)| a * c.accel(mid - t)).sum();
            let Shape::Const(got) = seg.shape else { panic!("a constant piece") };
            assert!((got - direct).abs() < 1e-14, "at {mid}: {got} vs {direct}");
        }
    }

    #[test]
    fn shaping_keeps_distance_and_delays_the_end() {
        let c = Command::from_pieces(
            [(1.0, Shape::Const(1.0)), (2.0, Shape::Const(0.0)), (1.0, Shape::Const(-1.0))],
            1.0,
        );
        let s = Impulses::new(vec![0.0, 0.3, 0.7], vec![0.2, 0.5, 0.3]).unwrap();
        let shaped = s.shape(&c).unwrap();
        assert!((shaped.duration() - 4.7).abs() < 1e-12);
        assert!((shaped.accel_end() - 1.7).abs() < 1e-12);
        let (v, x) = shaped.kinematics(shaped.duration());
        assert!(v.abs() < 1e-12 && (x - 3.0).abs() < 1e-12, "v = {v}, x = {x}");
        assert!((shaped.accel(0.5) - 0.7).abs() < 1e-12);
    }
}
