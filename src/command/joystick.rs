//! Shaping an operator's speed demand as it arrives, sample by sample.
//!
//! The demand `v_d` (one value per sample of length `Δ`, held over the sample) is
//! limited to `±v_max` and followed by a ramp at `a_max`: the ramped velocity `v_r`
//! moves towards the limited demand by at most `a_max Δ` per sample, so its acceleration
//! `a_r` is piecewise constant on the samples with `|a_r| ≤ a_max`. The jib acceleration
//! is that ramp convolved with a positive input shaper (`Σ A_j = 1`, `A_j > 0`, see
//! `impulses.rs`): `ü(t) = Σ_j A_j a_r(t − t_j)`, so `|ü| ≤ a_max` and `|u̇| ≤ v_max`.
//! The convolution is exact in continuous time: within a sample `ü` switches where
//! some `t − t_j` crosses a sample boundary, at the offsets `t_j mod Δ` fixed by the
//! shaper, so each sample is a few constant pieces. When the demand returns to 0 and the
//! ramp has stopped, every coupled mode keeps the fraction `V(ω, ζ)` of the vibration the
//! unshaped ramp leaves, `t_m` later (Singer & Seering 1990): 0 for ZV, ZVD, ZVDD and
//! MZV at their design frequencies, `v_tol` for EI.
//!
//! The history of `a_r` the convolution reads is a ring of `⌈t_m/Δ⌉ + 2` samples, and
//! the pieces of a sample at most one per impulse plus one: both sized when the shaper
//! is built, nothing is allocated per sample.

use super::error::DesignError;
use super::impulses::{Impulses, Mode};
use super::shapers::{ShaperKind, multi_mode_shaper};
use crate::model::{Equivalent, Modal, ModelKind, Params, Plant};

/// Most samples of ramp history a live shaper may keep (`t_m / Δ`).
pub const MAX_HISTORY: usize = 1 << 20;

/// A speed demand shaped live.
#[derive(Clone, Debug, PartialEq)]
pub struct LiveShaper {
    shaper: Impulses,
    /// Sample length `Δ` [s].
    dt: f64,
    v_max: f64,
    a_max: f64,
    /// Per impulse: whole samples of delay and the offset of its switch within a sample.
    delay: Vec<usize>,
    offset: Vec<f64>,
    /// The distinct switch offsets within a sample, ascending, starting at 0.
    cuts: Vec<f64>,
    /// Ramp accelerations of the last samples (ring, index `k mod len`).
    history: Vec<f64>,
    /// Samples pushed so far and the ramped velocity after them.
    samples: u64,
    v_ramp: f64,
    /// Jib velocity after the samples pushed so far (the shaped command's).
    v_jib: f64,
    /// The pieces `(duration, ü)` of the last sample.
    pieces: Vec<(f64, f64)>,
}

impl LiveShaper {
    /// A live shaper from a positive shaper (`Σ A_j = 1`, every `A_j > 0`) on samples of `dt`.
    pub fn new(shaper: Impulses, dt: f64, v_max: f64, a_max: f64) -> Result<Self, DesignError> {
        if !(dt.is_finite() && dt >= 1e-4) {
            return Err(DesignError::setting("live sample step", dt, "a sample length >= 0.0001 s"));
        }
        if !(v_max.is_finite() && v_max > 0.0) {
            return Err(DesignError::setting("v_max", v_max, "a speed limit > 0 m/s"));
        }
        if !(a_max.is_finite() && a_max > 0.0) {
            return Err(DesignError::setting("a_max", a_max, "an acceleration limit > 0 m/s²"));
        }
        if (shaper.sum() - 1.0).abs() > 1e-9 || shaper.min_amplitude() <= 0.0 {
            return Err(DesignError::setting(
                "live shaper",
                shaper.min_amplitude(),
                "a positive shaper: amplitudes > 0 summing to 1 (so |ü| <= a_max)",
            ));
        }
        let t_m = shaper.duration();
        let whole = (t_m / dt).floor();
        if whole >= MAX_HISTORY as f64 {
            return Err(DesignError::setting(
                "live sample step",
                dt,
                format!(
                    "at least t_m / {MAX_HISTORY} = {:.3e} s for a shaper of {t_m} s",
                    t_m / MAX_HISTORY as f64
                ),
            ));
        }
        let mut delay = Vec::with_capacity(shaper.len());
        let mut offset = Vec::with_capacity(shaper.len());
        for &t in &shaper.times {
            let mut d = (t / dt).floor();
            let mut o = t - d * dt;
            // an offset within rounding of a whole sample is that sample's boundary
            if dt - o < 1e-12 * dt.max(t) {
                d += 1.0;
                o = 0.0;
            }
            if o < 1e-12 * dt.max(t) {
                o = 0.0;
            }
            delay.push(d as usize);
            offset.push(o);
        }
        let mut cuts: Vec<f64> = std::iter::once(0.0).chain(offset.iter().copied()).collect();
        cuts.sort_by(f64::total_cmp);
        cuts.dedup_by(|a, b| (*a - *b).abs() < 1e-12 * dt);
        let len = whole as usize + 3;
        let pieces = Vec::with_capacity(cuts.len());
        Ok(LiveShaper {
            shaper,
            dt,
            v_max,
            a_max,
            delay,
            offset,
            cuts,
            history: vec![0.0; len],
            samples: 0,
            v_ramp: 0.0,
            v_jib: 0.0,
            pieces,
        })
    }

    /// The live shaper `kind` on the coupled modes of the linear model of `p` (its `v_max`,
    /// `a_max`), on samples of `dt`.
    pub fn for_plant(p: &Params, kind: ShaperKind, v_tol: f64, dt: f64) -> Result<Self, DesignError> {
        p.validate()?;
        let plant = Plant::new(Equivalent::new(p), ModelKind::Linear);
        let modes = Mode::coupled(&Modal::new(&plant)?);
        LiveShaper::new(multi_mode_shaper(kind, &modes, v_tol)?, dt, p.v_max, p.a_max)
    }

    /// The shaper in use.
    pub fn shaper(&self) -> &Impulses {
        &self.shaper
    }

    /// Sample length `Δ` \[s\].
    pub fn dt(&self) -> f64 {
        self.dt
    }

    /// Samples pushed so far.
    pub fn samples(&self) -> u64 {
        self.samples
    }

    /// Jib velocity after the samples pushed so far [m/s].
    pub fn velocity(&self) -> f64 {
        self.v_jib
    }

    /// Whether anything still moves: the ramp, or the shaped acceleration over the shaper's
    /// delay.
    pub fn moving(&self) -> bool {
        self.v_ramp != 0.0 || self.history.iter().any(|a| *a != 0.0)
    }

    fn ramp_at(&self, k: i64) -> f64 {
        if k < 0 || k as u64 >= self.samples {
            return 0.0;
        }
        self.history[(k as u64 % self.history.len() as u64) as usize]
    }

    /// Feeds the demand of the next sample (a non-finite demand is taken as 0, a stop) and
    /// returns the shaped acceleration over it, as consecutive `(duration, ü)` pieces that
    /// cover the sample.
    pub fn push(&mut self, v_demand: f64) -> &[(f64, f64)] {
        let target = if v_demand.is_finite() { v_demand.clamp(-self.v_max, self.v_max) } else { 0.0 };
        let dv = (target - self.v_ramp).clamp(-self.a_max * self.dt, self.a_max * self.dt);
        let a_r = dv / self.dt;
        // land exactly on the target (and on 0) rather than one rounding away from it
        self.v_ramp =
            if (self.v_ramp + dv - target).abs() <= 1e-15 * self.v_max { target } else { self.v_ramp + dv };
        let k = self.samples;
        let len = self.history.len() as u64;
        self.history[(k % len) as usize] = a_r;
        self.samples += 1;
        self.pieces.clear();
        let k = k as i64;
        for (c, &cut) in self.cuts.iter().enumerate() {
            let end = self.cuts.get(c + 1).copied().unwrap_or(self.dt);
            // t − t_j = (k − d_j) Δ + (τ − o_j): impulse j reads ramp sample k − d_j from its
            // offset o_j on, k − d_j − 1 before it
            let a: f64 = (0..self.delay.len())
                .map(|j| {
                    let d = self.delay[j] as i64;
                    let sample = if cut + 1e-12 * self.dt >= self.offset[j] { k - d } else { k - d - 1 };
                    self.shaper.amplitudes[j] * self.ramp_at(sample)
                })
                .sum();
            self.pieces.push((end - cut, a));
            self.v_jib += a * (end - cut);
        }
        &self.pieces
    }
}

/// What a [`LiveShaper`] carries from one sample to the next (its shaper, sample length and
/// limits are rebuilt from the parameters): the ramp history, the sample count, the ramped and
/// the jib velocity, and the pieces of the last sample. Every `f64` as its bits.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct LiveShaperState {
    pub history: Vec<f64>,
    pub samples: u64,
    pub v_ramp: f64,
    pub v_jib: f64,
    pub pieces: Vec<(f64, f64)>,
}

impl LiveShaper {
    /// The pieces `(duration, ü)` of the last sample pushed (empty before the first).
    pub fn pieces(&self) -> &[(f64, f64)] {
        &self.pieces
    }

    /// Samples of ramp history this shaper keeps.
    pub fn history_len(&self) -> usize {
        self.history.len()
    }

    /// The state that decides its future (see [`LiveShaperState`]).
    pub fn state(&self) -> LiveShaperState {
        LiveShaperState {
            history: self.history.clone(),
            samples: self.samples,
            v_ramp: self.v_ramp,
            v_jib: self.v_jib,
            pieces: self.pieces.clone(),
        }
    }

    /// Puts the shaper into state `s`, which may come from outside (a serialized FMU state):
    /// it must be one this shaper could have reached (its history length, every value finite,
    /// ramp accelerations within `a_max`, velocities within `v_max`, at most one piece per
    /// switch offset covering one sample). On an error nothing changes.
    pub fn restore(&mut self, s: &LiveShaperState) -> Result<(), String> {
        if s.history.len() != self.history.len() {
            return Err(format!(
                "the shaper's history has {} samples, this shaper keeps {}",
                s.history.len(),
                self.history.len()
            ));
        }
        let slack = 1.0 + 1e-9;
        if s.history.iter().any(|a| !(a.is_finite() && a.abs() <= self.a_max * slack)) {
            return Err(format!(
                "a ramp acceleration of the history is not finite or beyond a_max = {}",
                self.a_max
            ));
        }
        let within = |v: f64| v.is_finite() && v.abs() <= self.v_max * slack;
        if !(within(s.v_ramp) && within(s.v_jib)) {
            return Err(format!(
                "the ramped velocity {} m/s or the jib velocity {} m/s is not within v_max = {} m/s",
                s.v_ramp, s.v_jib, self.v_max
            ));
        }
        let covered: f64 = s.pieces.iter().map(|p| p.0).sum();
        let pieces_ok = s.pieces.len() <= self.cuts.len()
            && s.pieces
                .iter()
                .all(|&(d, a)| d.is_finite() && d >= 0.0 && a.is_finite() && a.abs() <= self.a_max * slack)
            && (s.pieces.is_empty() == (s.samples == 0))
            && (s.pieces.is_empty() || (covered - self.dt).abs() <= 1e-9 * self.dt);
        if !pieces_ok {
            return Err(format!(
                "the last sample's {} pieces are not a cover of one sample of {} s by at most {} pieces within a_max",
                s.pieces.len(),
                self.dt,
                self.cuts.len()
            ));
        }
        self.history.copy_from_slice(&s.history);
        self.samples = s.samples;
        self.v_ramp = s.v_ramp;
        self.v_jib = s.v_jib;
        self.pieces.clear();
        self.pieces.extend_from_slice(&s.pieces);
        Ok(())
    }
}
