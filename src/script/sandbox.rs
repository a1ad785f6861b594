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

/// The native work one script may do in all: the processor time its calls of simulate,
/// design, the studies, tables, CSV files and plots spend. rhai counts its own operations
/// ([`Limits::operations`]), a call into the crate as one, so without this bound
/// `while true { simulate(c, msic(), #{}) }` would never end. 45 s, where the longest
/// script in scripts/ (short_moves.rhai, 100 designs) spends about 16 s.
pub const NATIVE_WORK: Duration = Duration::from_secs(45);

/// Processor time of the whole process, on all its threads (a sweep's work is on rayon's):
/// what a call costs whatever the machine's load, where wall time would stretch with it. In
/// a host that runs several engines at once a call is also charged the others' work over
/// its span, which errs on the side of ending sooner. Wall time where the platform has no
/// such clock.
struct Stopwatch {
    #[cfg(unix)]
    cpu: Option<Duration>,
    wall: Instant,
}

impl Stopwatch {
    fn start() -> Self {
        Stopwatch {
            #[cfg(unix)]
            cpu: process_cpu_time(),
            wall: Instant::now(),
        }
    }

    fn elapsed(&self) -> Duration {
        #[cfg(unix)]
        if let (Some(start), Some(now)) = (self.cpu, process_cpu_time()) {
            return now.saturating_sub(start);
        }
        self.wall.elapsed()
    }
}

#[cfg(unix)]
fn process_cpu_time() -> Option<Duration> {
    let mut t = libc::timespec { tv_sec: 0, tv_nsec: 0 };
    // SAFETY: clock_gettime writes one timespec through the pointer, which points to a
    // local of that type; an unsupported clock is an error return, not undefined behaviour.
    let status = unsafe { libc::clock_gettime(libc::CLOCK_PROCESS_CPUTIME_ID, &mut t) };
    let secs = u64::try_from(t.tv_sec).ok()?;
    let nanos = u32::try_from(t.tv_nsec).ok()?;
    (status == 0).then(|| Duration::new(secs, nanos))
}

/// The native work of one engine's calls so far, against [`NATIVE_WORK`]: each binding that
/// works runs through [`WorkBudget::charge`], which refuses a call once the budget is used up.
#[derive(Clone, Debug)]
pub struct WorkBudget {
    limit: Duration,
    used_ns: Arc<AtomicU64>,
    /// The host's view of the budget: length the budget, position the work used [ms],
    /// message the native call under way.
    #[cfg(feature = "cli")]
    bar: Option<indicatif::ProgressBar>,
}

impl Default for WorkBudget {
    fn default() -> Self {
        WorkBudget::new(NATIVE_WORK)
    }
}

impl WorkBudget {
    /// A budget of `limit` of native work, none used yet.
    pub fn new(limit: Duration) -> Self {
        WorkBudget {
            limit,
            used_ns: Arc::default(),
            #[cfg(feature = "cli")]
            bar: None,
        }
    }

    /// A budget of `limit` shown on `bar`: its length is the budget and its position the work
    /// used, in ms, after each call; its message the name of the call under way.
    #[cfg(feature = "cli")]
    pub fn with_bar(limit: Duration, bar: indicatif::ProgressBar) -> Self {
        bar.set_length(u64::try_from(limit.as_millis()).unwrap_or(u64::MAX));
        WorkBudget { bar: Some(bar), ..WorkBudget::new(limit) }
    }

    /// The native work charged so far.
    pub fn used(&self) -> Duration {
        Duration::from_nanos(self.used_ns.load(Ordering::Relaxed))
    }

    /// Runs the binding `name`'s `work` and charges the processor time it takes (`Stopwatch`); refused with an error
    /// naming the budget once the calls before it have used it up (a call is never cut short:
    /// each is bounded by its own arguments).
    pub fn charge<T>(&self, name: &str, work: impl FnOnce() -> RResult<T>) -> RResult<T> {
        let used = self.used();
        if used >= self.limit {
            return fail(format!(
                "{name}: this script has used up its budget of {} s of native work (the processor time \
                 of simulate, design, the studies, tables, CSV files and plots; {:.1} s so far), so the \
                 call is refused: does a loop never end? A longer study takes a larger budget \
                 (crane run --budget SECONDS)",
                self.limit.as_secs_f64(),
                used.as_secs_f64()
            ));
        }
        #[cfg(feature = "cli")]
        if let Some(bar) = &self.bar {
            bar.set_message(name.to_string());
        }
        let watch = Stopwatch::start();
        let out = work();
        let spent = u64::try_from(watch.elapsed().as_nanos()).unwrap_or(u64::MAX);
        self.used_ns.fetch_add(spent, Ordering::Relaxed);
        #[cfg(feature = "cli")]
        if let Some(bar) = &self.bar {
            bar.set_position(u64::try_from(self.used().as_millis()).unwrap_or(u64::MAX));
        }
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
        // busy for 15 ms of processor time (a sleep would cost none)
        let busy = || {
            let watch = Stopwatch::start();
            let mut x = 0u64;
            while watch.elapsed() < Duration::from_millis(15) {
                x = std::hint::black_box(x.wrapping_add(1));
            }
            Ok(1)
        };
        // the first two calls start within the budget, the second one crossing it
        assert_eq!(b.charge("simulate", busy).unwrap(), 1);
        assert_eq!(b.charge("simulate", busy).unwrap(), 1);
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

    #[test]
    #[cfg(feature = "cli")]
    fn the_budget_bar_shows_the_work_used_of_the_budget() {
        // a hidden bar draws nothing but keeps its length, position and message
        let bar = indicatif::ProgressBar::hidden();
        let b = WorkBudget::with_bar(Duration::from_secs(45), bar.clone());
        assert_eq!(bar.length(), Some(45_000), "the budget in ms");
        let mut seen = String::new();
        b.charge("simulate", || {
            // the call under way is named while it works
            seen = bar.message();
            let watch = Stopwatch::start();
            let mut x = 0u64;
            while watch.elapsed() < Duration::from_millis(30) {
                x = std::hint::black_box(x.wrapping_add(1));
            }
            Ok(())
        })
        .unwrap();
        assert_eq!(seen, "simulate");
        assert_eq!(bar.position(), b.used().as_millis() as u64, "the work used, in ms");
        assert!(bar.position() >= 30, "{} ms", bar.position());
        b.charge("design", || Ok(())).unwrap();
        assert_eq!(bar.message(), "design");
        assert_eq!(bar.position(), b.used().as_millis() as u64);
    }
}
