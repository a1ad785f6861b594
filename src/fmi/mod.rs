//! The FMI 2.0 unit `crane.fmu` and the FMI 3.0 unit `crane-fmi3.fmu`, each Co-Simulation and
//! Model Exchange: the C ABI and nothing else. One library exports both the `fmi2*`
//! ([`abi`]) and the `fmi3*` ([`abi3`]) functions over the same instance, boundary, state
//! table and errors.
//! The physics is the core's ([`crate::model`], [`crate::command`],
//! [`crate::sim`]); this module only exposes it to an FMI importer.
//!
//! Call flow of one communication step:
//!
//! ```text
//! fmi2DoStep (abi.rs)
//!   └ boundary::guard        null check, state table, catch_unwind, status, logging
//!     └ Instance::do_step    communication point and stop time checks (instance.rs)
//!       └ Run::advance_to    held input for command = external (run.rs)
//!         └ sim::Simulation::advance_to   DOP853 / Dormand–Prince, stops at every switch time
//!           └ model::Plant::rhs           eqs. (3a), (3b) or (5a), (5b), O(n)
//! ```
//!
//! The command is designed once, when initialization ends
//! (fmi2ExitInitializationMode, or a first read of an output or calculated
//! parameter in initialization mode), by `command::plan`.
//!
//! Files: [`variables`] (the single variable table), [`description`] (the
//! generated modelDescription.xml and GUID), [`settings`] (parameter values
//! and their translation into the core's types), [`run`] (one simulation
//! run), [`instance`] (one instance), [`fmu_state`] (saved and serialized
//! states), [`state_machine`] (allowed calls per state), [`logger`] (the
//! importer's logger and log categories), [`error`] (typed errors),
//! `boundary` (the one FFI boundary), [`model_exchange`] (the continuous states and
//! their derivatives), [`resources`] (the resource location as a folder), [`abi`] (the 44
//! FMI 2.0 functions), [`abi3`] (the 75 FMI 3.0 functions), [`c_types`] (the FMI 2.0 and 3.0 C types).

pub mod abi;
pub mod abi3;
pub(crate) mod boundary;
pub mod c_types;
pub mod description;
pub mod error;
pub mod fmu_state;
pub mod instance;
pub mod live;
pub mod logger;
pub mod model_exchange;
pub mod resources;
pub mod run;
pub mod settings;
pub mod state_machine;
pub mod variables;

pub use error::FmuError;
