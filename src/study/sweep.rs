//! Independent cases run on all cores (rayon), with an optional progress bar
//! on standard error (indicatif) showing cases done, rate and time left; the
//! process's bars ([`bars`]) and the spinner of a single long piece of work
//! ([`Spinner`]).

use indicatif::{MultiProgress, ProgressBar, ProgressStyle};
use rayon::prelude::*;
use std::sync::OnceLock;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::mpsc::{self, RecvTimeoutError};
use std::thread::JoinHandle;
use std::time::Duration;

/// Every progress line of the process, drawn together on standard error so that a script's
/// budget bar, a sweep's bar and a spinner stack instead of overwriting one another. Its
/// target is indicatif's stderr, which draws nothing when standard error is not a terminal
/// (a pipe or a file gets no control characters). Text printed while a bar may be shown
/// goes through [`MultiProgress::suspend`] so that it is not drawn over.
pub fn bars() -> &'static MultiProgress {
    static BARS: OnceLock<MultiProgress> = OnceLock::new();
    BARS.get_or_init(MultiProgress::new)
}

/// How long a design or a simulation runs before its spinner shows: a quicker one ends
/// before a line would flash up.
pub const SPINNER_DELAY: Duration = Duration::from_millis(500);

/// A spinner line of one piece of work (`designing robust`, `simulating`) and the time it has
/// taken, shown among [`bars`] only once the work has lasted longer than a delay; cleared by
/// [`Spinner::finish`] or when dropped.
pub struct Spinner {
    bar: ProgressBar,
    /// Dropped to tell the thread that would reveal the bar that the work is over.
    done: Option<mpsc::Sender<()>>,
    reveal: Option<JoinHandle<()>>,
    shown: std::sync::Arc<AtomicBool>,
}

impl Spinner {
    /// A spinner for `stage`, revealed after `delay` if not finished by then.
    pub fn after(delay: Duration, stage: &str) -> Spinner {
        let bar = ProgressBar::hidden();
        bar.set_style(
            ProgressStyle::with_template("{spinner} {msg} {elapsed}")
                .unwrap_or_else(|_| ProgressStyle::default_spinner()),
        );
        bar.set_message(stage.to_string());
        let (done, wait) = mpsc::channel::<()>();
        let shown = std::sync::Arc::new(AtomicBool::new(false));
        let (b, s) = (bar.clone(), shown.clone());
        let reveal = std::thread::spawn(move || {
            // a message or a closed channel: the work ended first
            if let Err(RecvTimeoutError::Timeout) = wait.recv_timeout(delay) {
                let b = bars().add(b);
                b.enable_steady_tick(Duration::from_millis(100));
                s.store(true, Ordering::Relaxed);
            }
        });
        Spinner { bar, done: Some(done), reveal: Some(reveal), shown }
    }

    /// The stage the work is in now.
    pub fn set_stage(&self, stage: &str) {
        self.bar.set_message(stage.to_string());
    }

    /// Whether the work lasted long enough for the spinner to be revealed.
    pub fn shown(&self) -> bool {
        self.shown.load(Ordering::Relaxed)
    }

    /// Ends the spinner: it is not revealed any more, and cleared if it was.
    pub fn finish(&mut self) {
        drop(self.done.take());
        if let Some(reveal) = self.reveal.take() {
            // the thread only waits and adds a bar: it does not panic
            let _joined = reveal.join();
        }
        self.bar.finish_and_clear();
        bars().remove(&self.bar);
    }
}

impl Drop for Spinner {
    fn drop(&mut self) {
        self.finish();
    }
}

/// Whether a sweep shows a progress bar.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Progress {
    #[default]
    Hidden,
    Bar,
}

impl From<bool> for Progress {
    fn from(show: bool) -> Self {
        if show { Progress::Bar } else { Progress::Hidden }
    }
}

/// `f` over every item in parallel, results in the items' order; `what` labels the bar.
pub fn sweep<T: Sync, R: Send>(
    what: &str,
    items: &[T],
    progress: Progress,
    f: impl Fn(&T) -> R + Sync,
) -> Vec<R> {
    let bar = match progress {
        Progress::Bar if items.len() > 1 => bars().add(ProgressBar::new(items.len() as u64)),
        _ => ProgressBar::hidden(),
    };
    bar.set_style(
        ProgressStyle::with_template(
            "{spinner} {msg} {pos}/{len} cases [{bar:40}] {per_sec} {elapsed} (eta {eta})",
        )
        .unwrap_or_else(|_| ProgressStyle::default_bar()),
    );
    bar.set_message(what.to_string());
    let out = items
        .par_iter()
        .map(|item| {
            let r = f(item);
            bar.inc(1);
            r
        })
        .collect();
    bar.finish_and_clear();
    bars().remove(&bar);
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn results_keep_the_order_of_the_items() {
        let items: Vec<u64> = (0..1000).collect();
        let squares = sweep("squares", &items, Progress::Hidden, |&k| k * k);
        assert!(squares.iter().enumerate().all(|(k, &s)| s == (k * k) as u64));
    }

    #[test]
    fn a_spinner_shows_only_for_work_that_outlasts_its_delay() {
        // finished long before its delay: never revealed
        let mut quick = Spinner::after(Duration::from_secs(3600), "designing");
        quick.finish();
        assert!(!quick.shown());
        // still working after its delay: revealed (waited for without a bound on the time)
        let slow = Spinner::after(Duration::from_millis(1), "simulating");
        let hang = std::time::Instant::now();
        while !slow.shown() {
            assert!(hang.elapsed() < Duration::from_secs(60), "the spinner was never revealed");
            std::thread::sleep(Duration::from_millis(5));
        }
        slow.set_stage("simulating again");
        assert_eq!(slow.bar.message(), "simulating again");
        drop(slow);
    }
}
