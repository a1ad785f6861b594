//! What a person reads or looks at: text tables, CSV files and figures (PNG, SVG or PDF),
//! the paper's response plots among them. Used by the scripts and the command line; every
//! file is written whole or not at all ([`file::replace_file`]).

pub mod csv;
pub mod file;
pub mod plot;
pub mod table;

pub use plot::{Format, Panel, PlotError, Series, panels, response_figure};
pub use table::format_table;
