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

/// [`residual_amplitude`] with the reciprocals `1/ω_{n,k}` and `1/h` given: the same sum with
/// products for the quotients (what an FMU evaluates at every communication point).
pub fn residual_amplitude_inv(x: &[f64], inv_omega_n: &[f64], inv_h: f64) -> f64 {
    let n = (x.len() - 2) / 2;
    let w = |k: usize| inv_omega_n[k.min(inv_omega_n.len() - 1)];
    let amp = |a: f64, b: f64| (a * a + b * b).sqrt();
    let swing = amp(x[0], x[n + 1] * w(0));
    let (q, q_dot) = (&x[1..=n], &x[n + 2..2 * n + 2]);
    let slosh: f64 = match inv_omega_n.get(1..=n) {
        // one frequency per mode (the usual case): zipped, without an index per term
        Some(inv) => q.iter().zip(q_dot).zip(inv).map(|((q, q_dot), w)| amp(*q, q_dot * w)).sum(),
        None => q.iter().zip(q_dot).enumerate().map(|(i, (q, q_dot))| amp(*q, q_dot * w(i + 1))).sum(),
    };
    swing + slosh * inv_h
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Both forms are eq. 15: they agree to rounding on a state with every term nonzero.
    #[test]
    fn reciprocal_form_is_the_same_amplitude() {
        let x = [0.01, -0.002, 0.003, 0.0005, 0.04, 0.01, -0.02, 0.007];
        let omega = [2.0, 9.0, 14.0, 17.5];
        let a = residual_amplitude(&x, &omega, 0.3);
        let inv: Vec<f64> = omega.iter().map(|w| 1.0 / w).collect();
        let b = residual_amplitude_inv(&x, &inv, 1.0 / 0.3);
        assert!((a - b).abs() <= 4.0 * f64::EPSILON * a, "{a} vs {b}");
        // by hand: sqrt(0.01² + (0.04/2)²) + (sqrt(0.002² + (0.01/9)²) + …)/0.3
        let hand = (0.01f64.powi(2) + 0.02f64.powi(2)).sqrt()
            + ((0.002f64.powi(2) + (0.01f64 / 9.0).powi(2)).sqrt()
                + (0.003f64.powi(2) + (0.02f64 / 14.0).powi(2)).sqrt()
                + (0.0005f64.powi(2) + (0.007f64 / 17.5).powi(2)).sqrt())
                / 0.3;
        assert!((a - hand).abs() < 1e-15, "{a} vs {hand}");
    }
}
