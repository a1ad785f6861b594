//! What a person reads or looks at: text tables, CSV files and figures (PNG, SVG or PDF),
//! the paper's response plots among them. Used by the scripts and the command line; every
//! file is written whole or not at all ([`file::replace_file`]).
//!
//! With the `package` feature alone only [`mod@file`] is here (the packaging writes its units with it).

#[cfg(feature = "cli")]
pub mod csv;
pub mod file;
#[cfg(feature = "cli")]
pub mod plot;
#[cfg(feature = "cli")]
pub mod table;

#[cfg(feature = "cli")]
pub use plot::{Format, Panel, PlotError, Series, panels, response_figure};
#[cfg(feature = "cli")]
pub use table::format_table;
