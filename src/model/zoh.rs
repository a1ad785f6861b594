//! Exact zero-order-hold discretisation of the linear model `ẋ = F x + G ü`:
//! `x(t + Δ) = Φ x + Γ ü` with `Φ = e^{FΔ}`, `Γ = ∫₀^Δ e^{Fs} G ds`, both read
//! off one matrix exponential of the augmented matrix `[[F, G], [0, 0]] Δ`
//! (Van Loan).

use nalgebra::{DMatrix, DVector};

/// The ZOH maps for one step length.
#[derive(Clone, Debug)]
pub struct Zoh {
    pub phi: DMatrix<f64>,
    pub gamma: DVector<f64>,
}

impl Zoh {
    pub fn new(f: &DMatrix<f64>, g: &DVector<f64>, dt: f64) -> Self {
        let n = f.nrows();
        let mut aug = DMatrix::zeros(n + 1, n + 1);
        aug.view_mut((0, 0), (n, n)).copy_from(&(f * dt));
        aug.view_mut((0, n), (n, 1)).copy_from(&(g * dt));
        let e = aug.exp();
        Zoh { phi: e.view((0, 0), (n, n)).into_owned(), gamma: e.view((0, n), (n, 1)).column(0).into_owned() }
    }

    pub fn apply(&self, x: &DVector<f64>, u: f64) -> DVector<f64> {
        &self.phi * x + &self.gamma * u
    }
}
