//! Metrics of MODEL.md §6: the residual vibration amplitude (eq. 15) and its
//! percentage of TORB's, and Ψ from its quadrature. The simulation and the response read
//! them on their states ([`super::Simulation::psi`], [`super::Response`]).

pub use crate::model::residual_amplitude;

/// What "residual, % of TORB's" means in every interface (the command line, rhai, the
/// studies, the demo through the FMU's `vib_amp`).
pub const RESIDUAL_DEFINITION: &str = "eq. 15 on the plant state at the end T of the move, over eq. 15 \
     at the end of the same move made by TORB (its own T), same plant";

/// `100 · shaped / reference`: a residual in percent of TORB's ([`RESIDUAL_DEFINITION`]:
/// `shaped` read at the end of the move, `reference` at the end of TORB's).
pub fn percent_of(shaped: f64, reference: f64) -> f64 {
    100.0 * shaped / reference
}

/// Ψ \[mm\]: the RMS of the wall wave height δ over the window `[0, window]` (`window` = min(t, t_a)
/// \[s\]), from the quadrature `∫δ² dt` [m² s] over it; 0 before the window opens.
pub fn psi_mm(square_integral: f64, window: f64) -> f64 {
    if window > 0.0 { 1e3 * (square_integral / window).max(0.0).sqrt() } else { 0.0 }
}
