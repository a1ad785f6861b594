//! Every file the command line and the scripts write appears whole or not at all: it is
//! written to a temporary file beside it and renamed over its final name when complete, so
//! an interrupted or failed write never leaves a truncated file under that name.

use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU64, Ordering};

/// Writes the file `path` by `write`, which is handed a temporary path in the same
/// directory with the same extension (a plotting backend picks the format by it). Once
/// `write` succeeds the temporary file is renamed to `path` (atomically on one file
/// system); if `write` or the rename fails it is removed, `path` is left as it was, and the
/// error is returned (the rename's through `io_error`).
pub fn replace_file<E>(
    path: &Path,
    write: impl FnOnce(&Path) -> Result<(), E>,
    io_error: impl FnOnce(std::io::Error) -> E,
) -> Result<(), E> {
    let tmp = temporary_beside(path);
    let written = write(&tmp).and_then(|()| std::fs::rename(&tmp, path).map_err(io_error));
    if written.is_err() {
        // nothing may be left behind; a temporary file that was never created is no error
        let _ = std::fs::remove_file(&tmp);
    }
    written
}

/// [`replace_file`] with `bytes` as the file's content.
pub fn write_file(path: &Path, bytes: &[u8]) -> std::io::Result<()> {
    replace_file(path, |tmp| std::fs::write(tmp, bytes), |e| e)
}

/// A name beside `path` that no other write of this process or another uses:
/// `.NAME.tmp-PID-K.EXT` (hidden, and with `path`'s extension last).
fn temporary_beside(path: &Path) -> PathBuf {
    static COUNT: AtomicU64 = AtomicU64::new(0);
    let k = COUNT.fetch_add(1, Ordering::Relaxed);
    let name = path.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default();
    let ext = path.extension().map(|e| format!(".{}", e.to_string_lossy())).unwrap_or_default();
    path.with_file_name(format!(".{name}.tmp-{}-{k}{ext}", std::process::id()))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn dir(name: &str) -> PathBuf {
        let d = std::env::temp_dir().join(format!("crane-file-{}-{name}", std::process::id()));
        let _ = std::fs::remove_dir_all(&d);
        std::fs::create_dir_all(&d).unwrap();
        d
    }

    fn entries(d: &Path) -> Vec<String> {
        let mut v: Vec<String> =
            std::fs::read_dir(d).unwrap().map(|e| e.unwrap().file_name().to_string_lossy().into()).collect();
        v.sort();
        v
    }

    #[test]
    fn a_failed_write_leaves_the_old_file_and_no_temporary() {
        let d = dir("fail");
        let path = d.join("r.csv");
        std::fs::write(&path, "old\n").unwrap();
        let err = replace_file(
            &path,
            |tmp| {
                assert_eq!(tmp.parent(), Some(d.as_path()));
                assert_eq!(tmp.extension().unwrap(), "csv");
                std::fs::write(tmp, "half").unwrap();
                Err("interrupted")
            },
            |_| "rename",
        );
        assert_eq!(err, Err("interrupted"));
        assert_eq!(std::fs::read_to_string(&path).unwrap(), "old\n");
        assert_eq!(entries(&d), vec!["r.csv".to_string()]);
        write_file(&path, b"new\n").unwrap();
        assert_eq!(std::fs::read_to_string(&path).unwrap(), "new\n");
        assert_eq!(entries(&d), vec!["r.csv".to_string()]);
        std::fs::remove_dir_all(&d).unwrap();
    }

    #[test]
    fn a_missing_directory_is_an_error_with_nothing_written() {
        let d = dir("missing");
        let path = d.join("no/such/dir/r.csv");
        assert_eq!(write_file(&path, b"x").unwrap_err().kind(), std::io::ErrorKind::NotFound);
        assert!(entries(&d).is_empty());
        std::fs::remove_dir_all(&d).unwrap();
    }
}
