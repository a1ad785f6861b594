//! `∫ p(s)² ds` of a step's dense output, where `p` is the sum of some of its components: the
//! Ψ quadrature `∫δ² dt` is read from it at every output inside a step (MODEL.md §6).
//!
//! Both integrators write their dense output in the nested form
//! `c₀ + s(c₁ + s₁(c₂ + s(c₃ + s₁(…))))` with `s₁ = 1 − s`, a polynomial of degree `D − 1`
//! in `s ∈ [0, 1]`. Its square is a polynomial of degree `2D − 2`, whose antiderivative is
//! exact in closed form. [`SquareIntegral`] forms that antiderivative's coefficients once per
//! step, on the first request, so that each output inside the step costs one Horner
//! evaluation of `2D − 1` terms (a Gauss–Legendre rule exact to the same degree evaluates the
//! polynomial at `D` points per output).

use std::ops::Range;

/// The nested form's coefficients `c` as monomial coefficients `a`: `p(s) = Σ aⱼ sʲ`.
fn monomial<const D: usize>(c: [f64; D]) -> [f64; D] {
    // from the innermost coefficient out: p ← cⱼ + m(s)·p, m(s) = s after an even j, 1 − s after
    // an odd one
    let mut a = [0.0; D];
    a[0] = c[D - 1];
    for j in (0..D - 1).rev() {
        let degree = D - 2 - j;
        // p ← s·p, then p ← (1 − s)·p = p − s·p for an odd j
        let mut shifted = [0.0; D];
        shifted[1..=degree + 1].copy_from_slice(&a[..=degree]);
        if j % 2 == 1 {
            for (s, x) in shifted.iter_mut().zip(&a).take(degree + 1) {
                *s = x - *s;
            }
            // the top coefficient: −(s · a_degree)
            shifted[degree + 1] = -a[degree];
        }
        shifted[0] += c[j];
        a = shifted;
    }
    a
}

/// The cached antiderivative of one step's squared dense output (`S = 2D − 1` coefficients
/// for `D` nested ones).
#[derive(Clone, Debug)]
pub(super) struct SquareIntegral<const S: usize> {
    /// The components summed into `p` for the coefficients below; None when they belong to no
    /// step (a new step's dense output, a restored one).
    sum: Option<Range<usize>>,
    /// `eₖ = bₖ/(k + 1)` with `p(s)² = Σ bₖ sᵏ`: `∫₀^θ p² ds = θ Σ eₖ θᵏ`.
    e: [f64; S],
}

impl<const S: usize> SquareIntegral<S> {
    pub fn new() -> Self {
        SquareIntegral { sum: None, e: [0.0; S] }
    }

    /// The dense output changed: the coefficients are formed again on the next request.
    pub fn forget(&mut self) {
        self.sum = None;
    }

    /// `∫₀^θ (Σ_{i ∈ sum} yᵢ(s))² ds` for the dense output with nested coefficient vectors
    /// `cont` (θ ∈ [0, 1], in units of the step).
    pub fn integral<const D: usize>(&mut self, cont: &[Vec<f64>; D], sum: Range<usize>, theta: f64) -> f64 {
        const { assert!(S == 2 * D - 1, "the square of a degree D − 1 polynomial has 2D − 1 coefficients") };
        if self.sum.as_ref() != Some(&sum) {
            // the interpolant is linear in its coefficients: the sum's interpolant has the summed ones
            let c: [f64; D] = std::array::from_fn(|j| cont[j][sum.clone()].iter().sum());
            let a = monomial(c);
            let mut b = [0.0; S];
            for (i, ai) in a.iter().enumerate() {
                for (j, aj) in a.iter().enumerate() {
                    b[i + j] += ai * aj;
                }
            }
            for (k, (e, b)) in self.e.iter_mut().zip(b).enumerate() {
                *e = b / (k + 1) as f64;
            }
            self.sum = Some(sum);
        }
        theta * self.e.iter().rev().fold(0.0, |acc, e| acc * theta + e)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn horner(a: &[f64], s: f64) -> f64 {
        a.iter().rev().fold(0.0, |acc, x| acc * s + x)
    }

    #[test]
    fn monomial_coefficients_are_the_nested_polynomial() {
        let c5 = [0.3, -1.2, 2.5, 0.7, -0.4];
        let c8 = [1.0, -0.5, 0.25, 3.0, -2.0, 0.125, 1.5, -0.75];
        for s in [0.0, 0.1, 0.37, 0.5, 0.81, 1.0] {
            let (s1, c) = (1.0 - s, c5);
            let p5 = c[0] + s * (c[1] + s1 * (c[2] + s * (c[3] + s1 * c[4])));
            assert!((horner(&monomial(c5), s) - p5).abs() <= 1e-14, "degree 4 at {s}");
            let c = c8;
            let p8 = c[0]
                + s * (c[1] + s1 * (c[2] + s * (c[3] + s1 * (c[4] + s * (c[5] + s1 * (c[6] + s * c[7]))))));
            assert!((horner(&monomial(c8), s) - p8).abs() <= 1e-14, "degree 7 at {s}");
        }
    }

    #[test]
    fn the_integral_is_exact_for_the_squared_polynomial() {
        // p(s) = 1 + s (c = [1, 1, 0, ...]): ∫₀^θ (1 + s)² ds = ((1 + θ)³ − 1)/3
        let cont: [Vec<f64>; 5] = [vec![1.0, 9.0], vec![1.0, 9.0], vec![0.0; 2], vec![0.0; 2], vec![0.0; 2]];
        let mut q = SquareIntegral::<9>::new();
        for theta in [0.0f64, 0.25, 0.5, 1.0] {
            let exact = ((1.0 + theta).powi(3) - 1.0) / 3.0;
            assert!((q.integral(&cont, 0..1, theta) - exact).abs() <= 1e-15, "θ = {theta}");
        }
        // another range forms the coefficients again: p = 10(1 + s)
        let exact = 100.0 * 7.0 / 3.0;
        assert!((q.integral(&cont, 0..2, 1.0) - exact).abs() <= 1e-12);
    }

    #[test]
    fn the_integral_of_a_degree_seven_square_matches_simpson() {
        // 2 000 Simpson intervals: the rule's error, h⁴/180 · max|(p²)⁗|, is far below 1e-11 here
        let c = [0.8, -0.5, 0.25, 3.0, -2.0, 0.125, 1.5, -0.75];
        let cont: [Vec<f64>; 8] = c.map(|x| vec![x, 0.5 * x]);
        let mut q = SquareIntegral::<15>::new();
        let p = |s: f64| {
            let s1 = 1.0 - s;
            1.5 * (c[0]
                + s * (c[1] + s1 * (c[2] + s * (c[3] + s1 * (c[4] + s * (c[5] + s1 * (c[6] + s * c[7])))))))
        };
        for theta in [0.2, 0.6, 1.0] {
            let m = 2000;
            let h = theta / m as f64;
            let simpson: f64 = (0..=m)
                .map(|k| {
                    let w = if k == 0 || k == m {
                        1.0
                    } else if k % 2 == 1 {
                        4.0
                    } else {
                        2.0
                    };
                    w * p(k as f64 * h).powi(2)
                })
                .sum::<f64>()
                * h
                / 3.0;
            let got = q.integral(&cont, 0..2, theta);
            assert!((got - simpson).abs() <= 1e-11 * simpson.abs(), "θ = {theta}: {got} vs {simpson}");
        }
    }
}
