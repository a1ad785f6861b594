//! A crane carrying a suspended liquid container, and the shaped jib commands
//! that move it without residual sloshing (Alshaya & Alghanim 2020), with an
//! FMI 2.0 co-simulation interface.
//!
//! Layers, bottom up: [`model`] (the plant), [`command`] (jib commands),
//! [`sim`] (integration and metrics), then [`fmi`] (the FMI 2.0 C ABI) and
//! [`script`] (rhai maneuvers) on top. With the `cli` feature (a default one;
//! the FMU is built without it) also `study` (the paper's comparisons and
//! parameter studies, swept on all cores), `package` (the `crane.fmu`
//! archive), `report` (tables, CSV, plots) and the studies' script bindings;
//! with the `package` feature alone (part of `cli`) `package` and `report`'s
//! whole-file writes (`report::file`), for the packaging command line.

pub mod command;
pub mod digits;
pub mod fmi;
pub mod model;
#[cfg(feature = "package")]
pub mod package;
pub mod registry;
#[cfg(feature = "package")]
pub mod report;
pub mod script;
pub mod sim;
#[cfg(feature = "cli")]
pub mod study;
