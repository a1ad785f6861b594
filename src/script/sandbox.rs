//! What a script may touch: the engine's limits and the one directory it may
//! write into.

use super::values::{RResult, fail};
use rhai::Engine;
use std::path::{Component, Path, PathBuf};
use std::sync::Arc;
use std::sync::atomic::{AtomicU64, Ordering};
use std::time::{Duration, Instant};

/// Bounds on a script's work; an endless loop ends with "too many operations".
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Limits {
    pub operations: u64,
    pub call_levels: usize,
    pub string_size: usize,
    pub array_size: usize,
    pub map_size: usize,
}

impl Default for Limits {
    fn default() -> Self {
        Limits {
            operations: 50_000_000,
            call_levels: 48,
            string_size: 1 << 20,
            array_size: 1 << 21,
            map_size: 10_000,
        }
    }
}

impl Limits {
    pub fn apply(&self, engine: &mut Engine) {
        engine
            .set_max_operations(self.operations)
            .set_max_call_levels(self.call_levels)
            .set_max_expr_depths(64, 64)
            .set_max_string_size(self.string_size)
            .set_max_array_size(self.array_size)
            .set_max_map_size(self.map_size)
            .set_max_modules(0);
    }
}

/// The native work one script may do in all: the time its calls of simulate, design, the
/// studies, tables, CSV files and plots spend. rhai counts its own operations
/// ([`Limits::operations`]), a call into the crate as one, so without this bound
/// `while true { simulate(c, msic(), #{}) }` would never end. 45 s, where the longest
/// script in scripts/ spends well under half of it.
pub const NATIVE_WORK: Duration = Duration::from_secs(45);

/// The native work of one engine's calls so far, against [`NATIVE_WORK`]: each binding that
/// works runs through [`WorkBudget::charge`], which refuses a call once the budget is used up.
#[derive(Clone, Debug)]
pub struct WorkBudget {
    limit: Duration,
    used_ns: Arc<AtomicU64>,
}

impl Default for WorkBudget {
    fn default() -> Self {
        WorkBudget::new(NATIVE_WORK)
    }
}

impl WorkBudget {
    /// A budget of `limit` of native work, none used yet.
    pub fn new(limit: Duration) -> Self {
        WorkBudget { limit, used_ns: Arc::default() }
    }

    /// The native work charged so far.
    pub fn used(&self) -> Duration {
        Duration::from_nanos(self.used_ns.load(Ordering::Relaxed))
    }

    /// Runs the binding `name`'s `work` and charges the time it takes; refused with an error
    /// naming the budget once the calls before it have used it up (a call is never cut short:
    /// each is bounded by its own arguments).
    pub fn charge<T>(&self, name: &str, work: impl FnOnce() -> RResult<T>) -> RResult<T> {
        let used = self.used();
        if used >= self.limit {
            return fail(format!(
                "{name}: this script has used up its budget of {} s of native work (the time spent \
                 in simulate, design, the studies, tables, CSV files and plots; {:.1} s so far), so the \
                 call is refused: does a loop never end? The budget is fixed (script::sandbox::NATIVE_WORK); \
                 split a longer study into several scripts",
                self.limit.as_secs_f64(),
                used.as_secs_f64()
            ));
        }
        let start = Instant::now();
        let out = work();
        let spent = u64::try_from(start.elapsed().as_nanos()).unwrap_or(u64::MAX);
        self.used_ns.fetch_add(spent, Ordering::Relaxed);
        out
    }
}

/// Where file output may go: nowhere, or below one directory.
#[derive(Clone, Debug, PartialEq)]
pub struct OutputDir(pub Option<PathBuf>);

impl OutputDir {
    /// The path a script's relative `name` stands for, refusing anything outside the directory.
    pub fn resolve(&self, name: &str) -> Result<PathBuf, String> {
        let Some(dir) = &self.0 else {
            return Err(format!(
                "cannot write {name:?}: this script may not write files (no output directory)"
            ));
        };
        let rel = Path::new(name);
        let escapes = rel.is_absolute()
            || name.is_empty()
            || rel.components().any(|c| !matches!(c, Component::Normal(_) | Component::CurDir));
        if escapes {
            return Err(format!(
                "cannot write {name:?}: a script writes only below its output directory {}; \
                 give a relative path without '..'",
                dir.display()
            ));
        }
        let path = dir.join(rel);
        if let Some(parent) = path.parent() {
            std::fs::create_dir_all(parent)
                .map_err(|e| format!("cannot create {}: {e}", parent.display()))?;
        }
        Ok(path)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_used_up_budget_refuses_the_next_call_and_names_itself() {
        let b = WorkBudget::new(Duration::from_millis(20));
        let sleep = || {
            std::thread::sleep(Duration::from_millis(15));
            Ok(1)
        };
        // the first two calls start within the budget, the second one crossing it
        assert_eq!(b.charge("simulate", sleep).unwrap(), 1);
        assert_eq!(b.charge("simulate", sleep).unwrap(), 1);
        assert!(b.used() >= Duration::from_millis(30));
        let mut ran = false;
        let err = b
            .charge("design", || {
                ran = true;
                Ok(())
            })
            .unwrap_err()
            .to_string();
        assert!(!ran, "a refused call does no work");
        assert!(err.contains("design") && err.contains("budget of 0.02 s of native work"), "{err}");
        // a clone shares the account: one budget per engine, whatever closure holds it
        assert!(b.clone().charge("plot", || Ok(())).is_err());
    }
}
