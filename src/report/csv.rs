//! Comma-separated files of a response's columns (written whole or not at all:
//! [`super::file::replace_file`]).

use crate::sim::Response;
use std::io::Write;
use std::path::Path;

/// Writes every column of `resp` (see [`Response::column_names`]) with a header line.
pub fn write_response(path: &Path, resp: &Response) -> std::io::Result<()> {
    let names = resp.column_names();
    let cols: Vec<Vec<f64>> = names.iter().map(|n| resp.column(n).unwrap_or_default()).collect();
    super::file::replace_file(
        path,
        |file| {
            let mut out = std::io::BufWriter::new(std::fs::File::create(file)?);
            writeln!(out, "{}", names.join(","))?;
            for k in 0..resp.len() {
                let row: Vec<String> = cols.iter().map(|c| format!("{}", c[k])).collect();
                writeln!(out, "{}", row.join(","))?;
            }
            out.flush()
        },
        |e| e,
    )
}

/// Writes a table of strings (already formatted cells) with a header line.
pub fn write_table(path: &Path, headers: &[String], rows: &[Vec<String>]) -> std::io::Result<()> {
    super::file::replace_file(
        path,
        |file| {
            let mut out = std::io::BufWriter::new(std::fs::File::create(file)?);
            writeln!(out, "{}", headers.join(","))?;
            for r in rows {
                writeln!(out, "{}", r.join(","))?;
            }
            out.flush()
        },
        |e| e,
    )
}
