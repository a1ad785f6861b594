//! Metrics of SPEC §6: the residual vibration amplitude (eq. 15) and its
//! percentage of TORB's. Ψ and the maxima come with the simulation and the
//! response ([`super::Simulation::psi`], [`super::Response`]).

pub use crate::model::residual_amplitude;

/// `100 · shaped / reference`: a residual in percent of TORB's.
pub fn percent_of(shaped: f64, reference: f64) -> f64 {
    100.0 * shaped / reference
}
