//! Modal decomposition of the linearised plant `ẋ = F x + G ü` (MODEL.md §3).
//!
//! The eigenvalues come from a real Schur decomposition of `F`; the
//! eigenvectors follow in closed form from the q rows of (5b): for an
//! eigenvalue λ, `φ_i = (l_i λ² + g) φ_0 / (λ² + 2ζω_iλ + ω_i²)`, and the
//! state eigenvector is `[φ; λφ]`. With `V` the eigenvector matrix, the modal
//! coordinates are `z = V⁻¹ x` and every mode evolves on its own,
//! `ż_p = λ_p z_p + b_p ü`, which is what makes the MSIC design and the
//! step-length scan cheap: one decomposition per model, none per Δτ.
//!
//! The coupled natural frequencies `ω_{n,1} < ω_{n,2} < …` are the moduli of
//! the eigenvalues in the upper half-plane; `ω_{n,1}` is the swing mode.

use super::eom::Plant;
use nalgebra::{Complex, DMatrix, DVector, Schur};
use thiserror::Error;

type C64 = Complex<f64>;

/// Why a linear model has no usable modal decomposition.
#[derive(Clone, Debug, PartialEq, Error)]
pub enum ModalError {
    #[error(
        "the linear model has {found} oscillating modes, expected {expected} (n_modes + 1): \
         some mode is overdamped, lower zeta"
    )]
    Overdamped { found: usize, expected: usize },
    #[error("the eigenvectors of the linear model are linearly dependent (repeated eigenvalues)")]
    Defective,
    /// An entry of the linear model's matrix `F` is not finite (parameters too extreme).
    #[error(
        "the linear model's matrix F has the non-finite entry {value} at row {row}, column {col}: \
         the parameters are too extreme for its eigen-decomposition"
    )]
    NonFinite { row: usize, col: usize, value: f64 },
    /// The real Schur iteration did not converge within its iteration limit.
    #[error(
        "the eigen-decomposition of the linear model ({dim}×{dim}) did not converge within its \
         limit of {limit} QR iterations"
    )]
    NoConvergence { dim: usize, limit: usize },
}

/// QR iterations the Schur decomposition of a `dim × dim` matrix may take: LAPACK's
/// `dlahqr` bound, `30·max(10, dim)` (a few per eigenvalue converge in practice; 30 per
/// eigenvalue means it never will).
pub fn schur_iteration_limit(dim: usize) -> usize {
    30 * dim.max(10)
}

/// Eigen-decomposition of the linear model.
#[derive(Clone, Debug)]
pub struct Modal {
    /// Eigenvalues in the upper half-plane, sorted by modulus (swing mode first).
    pub lambda: Vec<C64>,
    /// Inverse of the eigenvector matrix `V` (column `p` of `V` belongs to `lambda[p]`,
    /// column `N + p` to its conjugate).
    v_inv: DMatrix<C64>,
    /// The eigenvector matrix `V` itself (for stepping the linear model exactly).
    v: DMatrix<C64>,
    /// `V⁻¹ G`: how the jib acceleration drives each mode.
    b: DVector<C64>,
}

impl Modal {
    pub fn new(plant: &Plant) -> Result<Self, ModalError> {
        let (f, g) = plant.linear_matrices();
        let dim = f.nrows();
        let expected = dim / 2;
        // nalgebra's unbounded Schur iteration never ends on a matrix with inf or NaN in it.
        if let Some((k, &value)) = f.iter().enumerate().find(|(_, x)| !x.is_finite()) {
            return Err(ModalError::NonFinite { row: k % dim, col: k / dim, value });
        }
        let scale = f.amax().max(1.0);
        let limit = schur_iteration_limit(dim);
        let schur =
            Schur::try_new(f.clone(), f64::EPSILON, limit).ok_or(ModalError::NoConvergence { dim, limit })?;
        let mut lambda: Vec<C64> =
            schur.complex_eigenvalues().iter().copied().filter(|l| l.im > 1e-9 * scale).collect();
        if lambda.len() != expected {
            return Err(ModalError::Overdamped { found: lambda.len(), expected });
        }
        lambda.sort_by(|a, b| a.norm().total_cmp(&b.norm()));

        let e = &plant.model;
        let n = e.n();
        let mut v = DMatrix::<C64>::zeros(dim, dim);
        for (p, &l) in lambda.iter().enumerate() {
            let mut phi = vec![C64::new(1.0, 0.0); n + 1];
            for (i, m) in e.modes.iter().enumerate() {
                let d = l * l + l * (2.0 * e.zeta * m.omega) + m.omega * m.omega;
                phi[i + 1] = (l * l * m.arm + e.g) / d;
            }
            // unit length of [φ; λφ]
            let norm = (phi.iter().map(|a| a.norm_sqr()).sum::<f64>() * (1.0 + l.norm_sqr())).sqrt();
            for (k, &ph) in phi.iter().enumerate() {
                let ph = ph / norm;
                v[(k, p)] = ph;
                v[(n + 1 + k, p)] = l * ph;
                v[(k, expected + p)] = ph.conj();
                v[(n + 1 + k, expected + p)] = (l * ph).conj();
            }
        }
        let v_inv = v.clone().try_inverse().ok_or(ModalError::Defective)?;
        let b = &v_inv * g.map(|x| C64::new(x, 0.0));
        Ok(Modal { lambda, v_inv, v, b })
    }

    /// Coupled natural frequencies `ω_{n,1} < … < ω_{n,n+1}` [rad/s].
    pub fn natural_frequencies(&self) -> Vec<f64> {
        self.lambda.iter().map(|l| l.norm()).collect()
    }

    /// Modal coordinates `z = V⁻¹ x` of the upper-half-plane modes (the others are their conjugates).
    pub fn coordinates(&self, x: &[f64]) -> Vec<C64> {
        let half = self.lambda.len();
        (0..half).map(|p| (0..x.len()).map(|k| self.v_inv[(p, k)] * x[k]).sum()).collect()
    }

    /// Every eigenvalue (the upper-half-plane ones, then their conjugates), the eigenvector
    /// matrix `V` (column `p` belongs to eigenvalue `p`) and its inverse.
    pub fn eigensystem(&self) -> (Vec<C64>, &DMatrix<C64>, &DMatrix<C64>) {
        let all = self.lambda.iter().copied().chain(self.lambda.iter().map(|l| l.conj())).collect();
        (all, &self.v, &self.v_inv)
    }

    /// Input gains `b_p` of the upper-half-plane modes.
    pub fn input_gains(&self) -> &[C64] {
        &self.b.as_slice()[..self.lambda.len()]
    }
}
