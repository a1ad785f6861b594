//! Independent cases run on all cores (rayon), with an optional progress bar
//! on standard error (indicatif) showing cases done, rate and time left.

use indicatif::{ProgressBar, ProgressStyle};
use rayon::prelude::*;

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
        Progress::Bar if items.len() > 1 => ProgressBar::new(items.len() as u64),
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
}
