//! The plant: parameters, the equivalent mechanical model of the liquid and
//! the equations of motion, their linearisation and its exact ZOH
//! discretisation. Nothing here knows about commands, FMI or scripts.

pub mod eom;
pub mod equivalent;
pub mod modal;
pub mod params;
pub mod residual;
pub mod zoh;

pub use eom::{ModeSums, ModelKind, Plant, initial_state};
pub use equivalent::{Equivalent, SloshMode};
pub use modal::{Modal, ModalError};
pub use params::{MAX_MODES, ParamError, Params};
pub use residual::{residual_amplitude, residual_amplitude_inv};
pub use zoh::Zoh;
