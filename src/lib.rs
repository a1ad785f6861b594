//! A crane carrying a suspended liquid container, and the shaped jib commands
//! that move it without residual sloshing (Alshaya & Alghanim 2020), with an
//! FMI 2.0 co-simulation interface.
//!
//! Layers, bottom up: [`model`] (the plant), [`command`] (jib commands),
//! [`sim`] (integration and metrics), [`study`] (the paper's comparisons and
//! parameter studies, swept on all cores), then [`fmi`] (the FMI 2.0 C ABI),
//! [`package`] (the `crane.fmu` archive), [`script`] (rhai) and [`report`]
//! (tables, CSV, plots) on top.

pub mod command;
pub mod fmi;
pub mod model;
pub mod package;
pub mod report;
pub mod script;
pub mod sim;
pub mod study;
