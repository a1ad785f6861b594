//! A jib acceleration command `ü(t)` as a sequence of contiguous segments.
//!
//! Every shaped command of the project is piecewise: constant steps (TORB,
//! MSIC, shapers, bang–bang) or a smooth sum of sines over a stage. Segment
//! boundaries are the switch times at which the integrator must stop. The
//! jib velocity and position are integrated in closed form per segment, so
//! `x(T) = d` holds to rounding. Time starts at 0; after the last segment
//! the acceleration is 0 and the jib coasts at its final velocity.

use crate::model::{Modal, Plant, Zoh};
use nalgebra::{Complex, DVector};
use serde::{Deserialize, Serialize};

/// One term `A sin(Ω t + φ)` of a smooth command (eq. 12), `t` from 0.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Sine {
    /// Amplitude `A` [m/s²].
    pub amplitude: f64,
    /// Angular frequency `Ω` [rad/s].
    pub omega: f64,
    /// Phase `φ` \[rad\].
    pub phase: f64,
}

/// What the acceleration does over one segment.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub enum Shape {
    /// Constant acceleration [m/s²].
    Const(f64),
    /// `Σ A_k sin(Ω_k t + φ_k)` [m/s²], `t` the time from the command's start.
    Sines(Vec<Sine>),
}

impl Shape {
    /// The same shape scaled by `k` (k = −1: the move in the other direction).
    pub fn scaled(&self, k: f64) -> Shape {
        match self {
            Shape::Const(a) => Shape::Const(k * a),
            Shape::Sines(s) => {
                Shape::Sines(s.iter().map(|s| Sine { amplitude: k * s.amplitude, ..*s }).collect())
            }
        }
    }

    /// The same shape delayed by `dt`: `delayed(dt).accel(t) == accel(t − dt)`.
    pub fn delayed(&self, dt: f64) -> Shape {
        match self {
            Shape::Const(a) => Shape::Const(*a),
            Shape::Sines(s) => {
                Shape::Sines(s.iter().map(|s| Sine { phase: s.phase - s.omega * dt, ..*s }).collect())
            }
        }
    }

    /// Acceleration at absolute time `t` [m/s²].
    pub fn accel(&self, t: f64) -> f64 {
        match self {
            Shape::Const(a) => *a,
            Shape::Sines(s) => s.iter().map(|s| s.amplitude * (s.omega * t + s.phase).sin()).sum(),
        }
    }

    /// Velocity and position gained from `t0` to `t1` starting at velocity `v0`.
    fn integrate(&self, t0: f64, t1: f64, v0: f64) -> (f64, f64) {
        let dt = t1 - t0;
        match self {
            Shape::Const(a) => (v0 + a * dt, v0 * dt + 0.5 * a * dt * dt),
            Shape::Sines(s) => {
                // ∫ A sin(Ωt+φ) = −A/Ω cos(Ωt+φ); ∫∫ = −A/Ω² sin(Ωt+φ) − A/Ω cos(Ωt0+φ)(t−t0)
                let mut dv = 0.0;
                let mut dx = 0.0;
                for s in s {
                    let (a, w, p) = (s.amplitude, s.omega, s.phase);
                    let c0 = (w * t0 + p).cos();
                    dv += -a / w * ((w * t1 + p).cos() - c0);
                    dx += -a / (w * w) * ((w * t1 + p).sin() - (w * t0 + p).sin()) + a / w * c0 * dt;
                }
                (v0 + dv, v0 * dt + dx)
            }
        }
    }
}

/// A segment `[start, end)` of a command.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Segment {
    pub start: f64,
    pub end: f64,
    pub shape: Shape,
    /// Jib velocity and position at `start`.
    v0: f64,
    x0: f64,
}

/// How far, relative to `max(1, |t|)`, an acceleration stage's given end may lie from a
/// switch time and be taken as it (the nearest, when several are that close): the sum of
/// thousands of pieces (a shaped command's) rounds to well under this of its length.
const SWITCH_ROUNDING: f64 = 1e-12;

/// A complete jib command from rest at x = 0.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Command {
    segments: Vec<Segment>,
    /// End of the acceleration stage `t_a` [s] (the window of Ψ).
    accel_end: f64,
}

impl Command {
    /// Builds a command from consecutive `(duration, shape)` pieces starting at t = 0;
    /// `accel_end` is the end of the acceleration stage. Zero-length pieces are dropped.
    ///
    /// The stage ends at a switch time, and the Ψ window with it: an `accel_end` within
    /// `SWITCH_ROUNDING` (relative) of the start or of a piece's end is taken as that time exactly. A
    /// stage's length given as `m·Δτ` differs from the sum of its `m` pieces in the last
    /// bits; a window that ended a few ulps after the switch would take the next piece, a
    /// cruise or a deceleration, as inside it.
    pub fn from_pieces(pieces: impl IntoIterator<Item = (f64, Shape)>, accel_end: f64) -> Self {
        let mut segments = Vec::new();
        let (mut t, mut v, mut x) = (0.0, 0.0, 0.0);
        for (duration, shape) in pieces {
            if duration <= 0.0 {
                continue;
            }
            let end = t + duration;
            let (v1, dx) = shape.integrate(t, end, v);
            segments.push(Segment { start: t, end, shape, v0: v, x0: x });
            t = end;
            v = v1;
            x += dx;
        }
        let slack = SWITCH_ROUNDING * accel_end.abs().max(1.0);
        let nearest = std::iter::once(0.0)
            .chain(segments.iter().map(|s| s.end))
            .min_by(|a, b| (a - accel_end).abs().total_cmp(&(b - accel_end).abs()));
        let accel_end = match nearest {
            Some(switch) if (switch - accel_end).abs() <= slack => switch,
            _ => accel_end,
        };
        Command { segments, accel_end }
    }

    /// The pieces `(duration, shape)` this command was built from (zero-length ones dropped).
    pub fn pieces(&self) -> impl Iterator<Item = (f64, Shape)> + '_ {
        self.segments.iter().map(|s| (s.end - s.start, s.shape.clone()))
    }

    /// Commands one after the other: each starts where the previous one ended
    /// (delayed by the durations before it), scaled by its factor (±1 for the
    /// direction of a move). `accel_end` is that of the first command that has an
    /// acceleration stage (a dwell has none).
    pub fn concatenate<'a>(parts: impl IntoIterator<Item = (&'a Command, f64)>) -> Command {
        let mut pieces = Vec::new();
        let mut offset = 0.0;
        let mut accel_end = None;
        for (c, k) in parts {
            if accel_end.is_none() && c.accel_end > 0.0 {
                accel_end = Some(offset + c.accel_end);
            }
            pieces.extend(c.pieces().map(|(d, s)| (d, s.scaled(k).delayed(offset))));
            offset += c.duration();
        }
        Command::from_pieces(pieces, accel_end.unwrap_or(0.0))
    }

    /// A command that holds the jib still for `duration` seconds.
    pub fn dwell(duration: f64) -> Command {
        Command::from_pieces([(duration, Shape::Const(0.0))], 0.0)
    }

    /// Total duration `T` \[s\]: the end of the last segment.
    pub fn duration(&self) -> f64 {
        self.segments.last().map_or(0.0, |s| s.end)
    }

    /// End of the acceleration stage `t_a` \[s\].
    pub fn accel_end(&self) -> f64 {
        self.accel_end
    }

    /// The segments in time order.
    pub fn segments(&self) -> &[Segment] {
        &self.segments
    }

    /// Every switch time (segment boundary), in order, the last one `T`.
    pub fn switch_times(&self) -> impl Iterator<Item = f64> + '_ {
        self.segments.iter().map(|s| s.end)
    }

    /// Index of the segment in force at `t` (`start ≤ t < end`), if any.
    fn index_at(&self, t: f64) -> Option<usize> {
        if t < 0.0 {
            return None;
        }
        let k = self.segments.partition_point(|s| s.end <= t);
        (k < self.segments.len()).then_some(k)
    }

    /// [`Command::index_at`] searched forward from `hint` (an index a previous search
    /// returned, or the segment count): one comparison when the time moved on by less than a
    /// segment. Any hint gives the same answer.
    #[inline]
    fn index_from(&self, hint: usize, t: f64) -> Option<usize> {
        let segs = &self.segments;
        if t >= 0.0 && hint <= segs.len() && (hint == 0 || segs[hint - 1].end <= t) {
            // every segment before the hint ended by t (the ends ascend)
            let mut k = hint;
            while k < segs.len() && segs[k].end <= t {
                k += 1;
            }
            (k < segs.len()).then_some(k)
        } else {
            self.index_at(t)
        }
    }

    /// [`Command::piece_at`] searched forward from the segment index `hint`, which it updates
    /// (see `Command::index_from`): a run that moves from piece to piece finds the next one
    /// in one comparison.
    pub fn piece_from(&self, hint: &mut usize, t: f64) -> (f64, Option<&Shape>) {
        let idx = self.index_from(*hint, t);
        *hint = idx.unwrap_or(self.segments.len());
        match idx {
            Some(k) => (self.segments[k].end, Some(&self.segments[k].shape)),
            None if t < 0.0 => (0.0, None),
            None => (f64::INFINITY, None),
        }
    }

    /// The shape in force on `[t, end)` and that `end` (infinite after the last switch).
    pub fn piece_at(&self, t: f64) -> (f64, Option<&Shape>) {
        match self.index_at(t) {
            Some(k) => (self.segments[k].end, Some(&self.segments[k].shape)),
            None if t < 0.0 => (0.0, None),
            None => (f64::INFINITY, None),
        }
    }

    /// Jib acceleration `ü(t)` [m/s²].
    pub fn accel(&self, t: f64) -> f64 {
        self.index_at(t).map_or(0.0, |k| self.segments[k].shape.accel(t))
    }

    /// Jib velocity and position `(u̇(t), u(t))`, exact.
    pub fn kinematics(&self, t: f64) -> (f64, f64) {
        let (_, v, x) = self.motion(t);
        (v, x)
    }

    /// Jib acceleration, velocity and position `(ü, u̇, u)` at `t`, exact.
    pub fn motion(&self, t: f64) -> (f64, f64, f64) {
        self.motion_in(self.index_at(t), t)
    }

    /// [`Command::motion`] with the segment searched forward from `hint` (see
    /// [`Command::piece_from`]), which it updates: the same value for any hint.
    #[inline]
    pub fn motion_from(&self, hint: &mut usize, t: f64) -> (f64, f64, f64) {
        let idx = self.index_from(*hint, t);
        *hint = idx.unwrap_or(self.segments.len());
        self.motion_in(idx, t)
    }

    /// [`Command::motion`] at each of the ascending times `ts`, with one walk over the segments
    /// (and the motion after the last switch formed once).
    pub fn motions(&self, ts: &[f64]) -> Vec<(f64, f64, f64)> {
        let after = self.after_end();
        let mut k = 0;
        ts.iter()
            .map(|&t| {
                while k < self.segments.len() && self.segments[k].end <= t {
                    k += 1;
                }
                match self.segments.get(k) {
                    _ if t < 0.0 => (0.0, 0.0, 0.0),
                    Some(s) => s.motion(t),
                    None => after(t),
                }
            })
            .collect()
    }

    // always inline: returned through memory, its three values were read back by a wider
    // load than the stores that wrote them, which stalls the store forwarding
    #[inline(always)]
    fn motion_in(&self, idx: Option<usize>, t: f64) -> (f64, f64, f64) {
        match idx {
            _ if t < 0.0 => (0.0, 0.0, 0.0),
            Some(k) => self.segments[k].motion(t),
            None => self.after_end()(t),
        }
    }

    /// The motion after the last switch: at rest in acceleration, coasting at the final
    /// velocity from the final position.
    fn after_end(&self) -> impl Fn(f64) -> (f64, f64, f64) {
        let (v_end, x_end) = self.segments.last().map_or((0.0, 0.0), |s| {
            let (v, dx) = s.shape.integrate(s.start, s.end, s.v0);
            (v, s.x0 + dx)
        });
        let duration = self.duration();
        move |t| (0.0, v_end, x_end + v_end * (t - duration))
    }
}

impl Segment {
    /// Acceleration, velocity and position at `t` inside the segment.
    #[inline]
    fn motion(&self, t: f64) -> (f64, f64, f64) {
        let (v, dx) = self.shape.integrate(self.start, t, self.v0);
        (self.shape.accel(t), v, self.x0 + dx)
    }
}

/// The linear model's state at `t_end` under a piecewise-constant `command` from `x0`,
/// stepped exactly segment by segment. Panics on a smooth (sine) segment.
pub fn linear_state_at(plant: &Plant, command: &Command, x0: &[f64], t_end: f64) -> Vec<f64> {
    let (f, g) = plant.linear_matrices();
    let mut x = DVector::from_column_slice(x0);
    let mut t = 0.0;
    for seg in command.segments() {
        if t >= t_end {
            break;
        }
        let Shape::Const(u) = seg.shape else { panic!("ZOH stepping needs a piecewise-constant command") };
        let t1 = seg.end.min(t_end);
        x = Zoh::new(&f, &g, t1 - t).apply(&x, u);
        t = t1;
    }
    if t < t_end {
        x = Zoh::new(&f, &g, t_end - t).apply(&x, 0.0);
    }
    x.as_slice().to_vec()
}

/// The linear model's state at the end of `command` from rest, exact for both kinds of
/// segment (constant, and sums of sines), in the modal form of `modal`: mode `p` ends at
/// `z_p(T) = b_p ∫₀ᵀ e^{λ_p (T − t)} u(t) dt`, integrated in closed form piece by piece
/// (each `sin(Ωt + φ)` is `(e^{i(Ωt+φ)} − e^{−i(Ωt+φ)}) / 2i`), and `x(T) = 2 Re Σ_p V_p z_p`.
/// The exponents are written as `λ (T − t)`, `T − t ≥ 0`, so a damped mode never overflows.
pub fn linear_end_state(modal: &Modal, command: &Command) -> Vec<f64> {
    type C = Complex<f64>;
    let t_end = command.duration();
    let (_, v, _) = modal.eigensystem();
    let i = C::new(0.0, 1.0);
    let mut x = vec![0.0; v.nrows()];
    for (p, (&lambda, &b)) in modal.lambda.iter().zip(modal.input_gains()).enumerate() {
        // ∫_{t0}^{t1} e^{λ(T−t) + iκt} dt, its limit when λ = iκ (an undamped mode driven at resonance)
        let integral = |kappa: f64, t0: f64, t1: f64| -> C {
            let mu = i * kappa - lambda;
            let at = |t: f64| (lambda * (t_end - t) + i * (kappa * t)).exp();
            if mu.norm() * (t1 - t0) < 1e-8 {
                at(0.5 * (t0 + t1)) * (t1 - t0)
            } else {
                (at(t1) - at(t0)) / mu
            }
        };
        let mut z = C::new(0.0, 0.0);
        // a constant piece adds a (e^{λ(T−t0)} − e^{λ(T−t1)}) / λ; the pieces are contiguous, so
        // each switch time's exponential is formed once
        let decay = |t: f64| (lambda * (t_end - t)).exp();
        let mut last: Option<(f64, C)> = None;
        for seg in command.segments() {
            match &seg.shape {
                Shape::Const(a) if *a == 0.0 => {}
                Shape::Const(a) => {
                    let start = match last {
                        Some((t, e)) if t == seg.start => e,
                        _ => decay(seg.start),
                    };
                    let end = decay(seg.end);
                    z += (start - end) * (*a / lambda);
                    last = Some((seg.end, end));
                }
                Shape::Sines(sines) => {
                    for w in sines {
                        let (up, down) = (C::from_polar(1.0, w.phase), C::from_polar(1.0, -w.phase));
                        let both = up * integral(w.omega, seg.start, seg.end)
                            - down * integral(-w.omega, seg.start, seg.end);
                        z += both * (w.amplitude / 2.0) / i;
                    }
                }
            }
        }
        z *= b;
        for (k, xk) in x.iter_mut().enumerate() {
            *xk += 2.0 * (v[(k, p)] * z).re;
        }
    }
    x
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A stage of m steps of Δτ given as ending at m·Δτ ends at the m-th switch time exactly
    /// (the sum of the m steps, which differs from m·Δτ in the last bits for many m); an end
    /// far from every switch stays as given, and one within rounding of the start is 0.
    #[test]
    fn the_acceleration_stage_ends_at_a_switch_time() {
        let dtau = 0.1;
        let mut differed = 0;
        for m in 1..=40 {
            let pieces = (0..m).map(|_| (dtau, Shape::Const(1.0))).chain([(2.0, Shape::Const(0.0))]);
            let given = m as f64 * dtau;
            let c = Command::from_pieces(pieces, given);
            let switch = c.switch_times().nth(m - 1).unwrap();
            assert_eq!(c.accel_end().to_bits(), switch.to_bits(), "m = {m}");
            differed += usize::from(switch != given);
        }
        assert!(differed > 0, "some m·Δτ differ from the sum of their steps");
        let c = Command::from_pieces([(0.3, Shape::Const(1.0)), (1.0, Shape::Const(0.0))], 0.25);
        assert_eq!(c.accel_end(), 0.25);
        let c = Command::from_pieces([(0.3, Shape::Const(1.0))], 1e-17);
        assert_eq!(c.accel_end(), 0.0);
    }
}
