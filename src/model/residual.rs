//! The residual vibration amplitude of MODEL.md §6 (eq. 15): how much swing and
//! slosh a state holds, each mode's amplitude from its position and velocity.

/// Residual vibration amplitude (eq. 15) of the state `x = [θ, q.., θ̇, q̇..]`:
/// `sqrt(θ² + (θ̇/ω_{n,1})²) + (1/h) Σ_i sqrt(q_i² + (q̇_i/ω_{n,i+1})²)`, with
/// `omega_n` the coupled natural frequencies and `h` the liquid level.
/// Modes beyond `omega_n.len() − 1` use the last frequency given.
pub fn residual_amplitude(x: &[f64], omega_n: &[f64], h: f64) -> f64 {
    let n = (x.len() - 2) / 2;
    let w = |k: usize| omega_n[k.min(omega_n.len() - 1)];
    // sqrt of the sum of squares, not hypot: the values are far from overflow, and hypot is
    // several times slower (an FMU reads this at every communication point)
    let amp = |a: f64, b: f64| (a * a + b * b).sqrt();
    let swing = amp(x[0], x[n + 1] / w(0));
    let slosh: f64 = (0..n).map(|i| amp(x[1 + i], x[n + 2 + i] / w(i + 1))).sum();
    swing + slosh / h
}
