//! What a person reads or looks at: text tables, CSV files and the paper's
//! four-panel response plots. Used by the scripts and the command line; every file is
//! written whole or not at all ([`file::replace_file`]).

pub mod csv;
pub mod file;
pub mod plot;
pub mod table;

pub use plot::{Panel, PlotError, Series, four_panels, panels};
pub use table::format_table;
