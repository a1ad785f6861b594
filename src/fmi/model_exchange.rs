//! Model Exchange: the importer's integrator owns the continuous states, the unit gives their
//! derivatives and its time events.
//!
//! The state vector has a fixed length, [`STATES`], whatever `n_modes` is: FMI 2 fixes the
//! number of continuous states in `modelDescription.xml` (its `<Derivatives>`), so the 30
//! sloshing modes the unit exposes are all states and the modes beyond `n_modes` keep a zero
//! derivative (they stay at their start value 0). The order is the XML's:
//!
//! | index | state | derivative |
//! |---|---|---|
//! | 0 | θ | θ̇ |
//! | 1..=30 | q₁…q₃₀ | q̇₁…q̇₃₀ |
//! | 31 | θ̇ | θ̈ (eq. 3a) |
//! | 32..=61 | q̇₁…q̇₃₀ | q̈₁…q̈₃₀ (eq. 3b) |
//! | 62 | jib position x | v |
//! | 63 | jib velocity v | the command's acceleration (or `u_acc_ext`) |
//! | 64 | `psi_integral` = ∫δ² dt over the Ψ window | δ² in the window, else 0 |
//!
//! The derivatives are the core's right-hand side ([`crate::sim::Simulation::derivatives`]),
//! with the piece of the command and the plant chosen at the last event: every switch time
//! of the command and every level change of a maneuver is a time event (`nextEventTime`),
//! and the piece changes only in event mode, as FMI's discrete states do.

use super::error::FmuError;
use super::run::Run;
use super::settings::{FMU_MAX_MODES, Inputs};
use super::variables::{Causality, Variable, table};

/// Number of continuous states: θ, q₁…q₃₀, θ̇, q̇₁…q̇₃₀, x, v and the Ψ quadrature.
pub const STATES: usize = 2 * FMU_MAX_MODES + 5;

/// Index of the jib position in the state vector (the velocity follows, then the quadrature).
pub const JIB: usize = 2 * FMU_MAX_MODES + 2;

/// The nominal values of the states: 1 in SI units (an importer's absolute tolerance is then
/// its relative one), except `psi_integral`, whose scale is (1 mm)² over 1 s = 1e-6 m²·s:
/// with 1 it would be resolved to a few parts in 10⁶ only.
pub const NOMINALS: [f64; STATES] = {
    let mut n = [1.0; STATES];
    n[STATES - 1] = 1e-6;
    n
};

/// The state vector's index of entry `i` of the core's integrated vector
/// `[θ, q₁..qₙ, θ̇, q̇₁..q̇ₙ, ∫δ²]` of a plant with `n` modes.
fn index_of(i: usize, n: usize) -> usize {
    if i <= n {
        i
    } else if i <= 2 * n + 1 {
        FMU_MAX_MODES + 1 + (i - n - 1)
    } else {
        STATES - 1
    }
}

/// The name of state `k` (for messages): the variable the XML lists at that place.
pub fn state_name(k: usize) -> String {
    match k {
        0 => "theta".into(),
        k if k <= FMU_MAX_MODES => format!("q[{k}]"),
        k if k == FMU_MAX_MODES + 1 => "theta_dot".into(),
        k if k < JIB => format!("q_dot[{}]", k - FMU_MAX_MODES - 1),
        JIB => "x".into(),
        k if k == JIB + 1 => "v".into(),
        k if k == STATES - 1 => "psi_integral".into(),
        k => format!("state {k} (there is none: the states are 0 to {})", STATES - 1),
    }
}

/// The place in the state vector of `v`, if it is a continuous state (the variable a
/// derivative row names, in the order of the derivative rows: the XML's order).
pub fn state_of(v: &Variable) -> Option<usize> {
    // only outputs and locals are states: inputs and parameters, set on every step, skip the scan
    if !matches!(v.causality, Causality::Output | Causality::Local) {
        return None;
    }
    table().iter().filter_map(|d| d.derivative_of).position(|of| of == v.vr)
}

/// Checks the length of a state or derivative array given by the importer.
pub fn check_len(n: usize, what: &'static str) -> Result<(), FmuError> {
    if n == STATES { Ok(()) } else { Err(FmuError::StateCount { given: n, what, expected: STATES }) }
}

impl Run {
    /// The continuous states now, into `out` ([`STATES`] values).
    pub fn continuous_states(&self, out: &mut [f64]) {
        out.fill(0.0);
        let n = self.sim.plant().n();
        for (i, y) in self.sim.integrated().iter().enumerate() {
            out[index_of(i, n)] = *y;
        }
        let (_, v, x) = self.sim.jib();
        out[JIB] = x;
        out[JIB + 1] = v;
    }

    /// Places the run at time `t` (since the start) with the importer's states `x`
    /// ([`STATES`] finite values, checked by the caller); the states of modes beyond
    /// `n_modes` are not the plant's and are ignored.
    pub fn place(&mut self, t: f64, x: &[f64]) {
        let n = self.sim.plant().n();
        let mut y = [0.0; STATES];
        let y = &mut y[..2 * n + 3];
        for (i, yi) in y.iter_mut().enumerate() {
            *yi = x[index_of(i, n)];
        }
        self.sim.place(t, y, x[JIB + 1], x[JIB]);
    }

    /// Places the run at time `t` (since the start), keeping its states.
    pub fn place_time(&mut self, t: f64) {
        let mut x = [0.0; STATES];
        self.continuous_states(&mut x);
        self.place(t, &x);
    }

    /// The derivatives of the continuous states where the run is placed, into `out`
    /// ([`STATES`] values; 0 for the modes beyond `n_modes`).
    pub fn derivatives(&self, inputs: &Inputs, out: &mut [f64]) {
        out.fill(0.0);
        let n = self.sim.plant().n();
        let (accel, v, _) = self.jib(inputs);
        let mut dy = [0.0; STATES];
        let dy = &mut dy[..2 * n + 3];
        self.sim.derivatives(accel, dy);
        for (i, d) in dy.iter().enumerate() {
            out[index_of(i, n)] = *d;
        }
        out[JIB] = v;
        out[JIB + 1] = accel;
    }

    /// Sets continuous state `k` to `value` at time `t` (since the start), the others kept:
    /// what [`Run::place`] does with the states now and element `k` changed.
    pub fn set_state(&mut self, t: f64, k: usize, value: f64) {
        let mut x = [0.0; STATES];
        self.continuous_states(&mut x);
        x[k] = value;
        self.place(t, &x);
    }

    /// Whether state `k` belongs to a sloshing mode beyond the plant's `n_modes` (its value
    /// stays 0 and its derivative is 0 whatever the importer sets).
    pub fn beyond_the_plant(&self, k: usize) -> bool {
        let n = self.sim.plant().n();
        (k > n && k <= FMU_MAX_MODES) || (k > FMU_MAX_MODES + 1 + n && k < JIB)
    }

    /// Continuous state `k` now.
    pub fn state(&self, k: usize) -> f64 {
        let mut x = [0.0; STATES];
        self.continuous_states(&mut x);
        x[k]
    }

    /// The derivative of state `k` (a derivative variable's value).
    pub fn derivative(&self, inputs: &Inputs, k: usize) -> f64 {
        let mut d = [0.0; STATES];
        self.derivatives(inputs, &mut d);
        d[k]
    }

    /// An event at time `t` (since the start): the piece of the command and the plant in
    /// force from `t` on are chosen, a switch within `slack` after `t` counting as passed;
    /// returns the next event's time since the start.
    pub fn event(&mut self, t: f64, slack: f64) -> Option<f64> {
        let mut x = [0.0; STATES];
        self.continuous_states(&mut x);
        let next = self.sim.event(t, slack);
        self.place(t, &x);
        next
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_layout_is_the_xml_order() {
        // n = 2: [θ, q1, q2, θ̇, q̇1, q̇2, ∫]
        let at: Vec<usize> = (0..7).map(|i| index_of(i, 2)).collect();
        assert_eq!(at, vec![0, 1, 2, 31, 32, 33, 64]);
        let at: Vec<usize> = (0..63).map(|i| index_of(i, FMU_MAX_MODES)).collect();
        assert_eq!(at, (0..62).chain([64]).collect::<Vec<_>>());
        assert_eq!(state_name(0), "theta");
        assert_eq!(state_name(30), "q[30]");
        assert_eq!(state_name(31), "theta_dot");
        assert_eq!(state_name(32), "q_dot[1]");
        assert_eq!(state_name(61), "q_dot[30]");
        assert_eq!(state_name(62), "x");
        assert_eq!(state_name(63), "v");
        assert_eq!(state_name(64), "psi_integral");
        // the modes beyond a plant's n: q[n+1..30] and q_dot[n+1..30]
        // an index past the states names no variable
        assert!(state_name(STATES).starts_with("state 65 (there is none"), "{}", state_name(STATES));
    }
}
