//! Simulation: the Dormand–Prince integrators (5(4) and DOP853) with stops at switch times, the
//! plant driven by a command, the one runner that assembles a run ([`Rig`]: plant,
//! designed legs, simulation) and the metrics of MODEL.md §6 (exact ZOH stepping of
//! the linear model is re-exported from `command` and `model`).

pub mod dop853;
pub mod dopri;
pub mod exact;
pub mod integrator;
pub mod legs;
pub mod live;
pub mod metrics;
pub mod response;
pub mod runner;
mod simd;
pub mod simulation;
mod square;

pub use crate::command::linear_state_at;
pub use crate::model::Zoh;
pub use dop853::Dop853;
pub use dopri::{Dopri5, SimError, Tolerances};
pub use exact::ExactLinear;
pub use integrator::{Integrator, Method, Solvers};
pub use legs::torb_legs;
pub use live::{LiveError, LiveRun, MAX_LIVE_SAMPLES, MAX_LIVE_SECONDS, MAX_SCHEDULE, Retarget};
pub use metrics::{RESIDUAL_DEFINITION, percent_of, residual_amplitude};
pub use response::Response;
pub use runner::{LegOutcome, Maneuver, Rig, RunError, Sampled, Sampling};
pub use simulation::{Ahead, Drive, MAX_RESPONSE_VALUES, MAX_STEPS_PER_CALL, Simulation, Snapshot, Stop};
