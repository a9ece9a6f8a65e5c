//! Progress of long work on the terminal: a bar of frames with the elapsed time and an ETA for
//! benchmarks and comparisons, a spinner for one long GPU frame. Either appears only once the
//! work has taken a second (short runs print nothing) and goes to stderr, so the tables on
//! stdout stay clean. Ctrl-C is honoured by the callers between frames (`crate::CANCEL`).
//!
//! Uses: nothing; used by: `crate`, `bench::presets`, `bench::sky_table`, `bench::soak`,
//! `bench::sweeps`, `compare`, `render`.

use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use std::time::{Duration, Instant};

/// How long work runs before its progress is drawn.
const SHOW_AFTER: Duration = Duration::from_secs(1);

/// A bar of `total` steps (frames, configurations), shown once a second has passed.
pub struct Steps {
    bar: ProgressBar,
    start: Instant,
    shown: bool,
    /// Whether [`Steps::next`] has begun an item (which its next call counts as done).
    begun: bool,
}

impl Steps {
    pub fn new(label: &str, total: u64) -> Steps {
        let bar = ProgressBar::with_draw_target(Some(total), ProgressDrawTarget::hidden());
        bar.set_style(
            ProgressStyle::with_template("{prefix} [{bar:30}] {pos}/{len}, {elapsed} elapsed, ETA {eta} ({msg})")
                .expect("a valid template")
                .progress_chars("=> "),
        );
        bar.set_prefix(label.to_string());
        Steps { bar, start: Instant::now(), shown: false, begun: false }
    }

    /// Says what runs now (`what`), before its frames.
    pub fn doing(&mut self, what: &str) {
        self.bar.set_message(what.to_string());
        self.show_if_long();
    }

    /// Begins the item `what`, counting the one begun before it (if any) as done: for loops
    /// whose items end where the next begins.
    pub fn next(&mut self, what: &str) {
        if std::mem::replace(&mut self.begun, true) {
            self.bar.inc(1);
        }
        self.doing(what);
    }

    /// One step done.
    pub fn step(&mut self) {
        self.bar.inc(1);
        self.show_if_long();
    }

    fn show_if_long(&mut self) {
        if !self.shown && self.start.elapsed() > SHOW_AFTER {
            self.shown = true;
            self.bar.set_draw_target(ProgressDrawTarget::stderr());
        }
    }
}

impl Drop for Steps {
    fn drop(&mut self) {
        self.bar.finish_and_clear();
    }
}

/// Runs `work` (one GPU frame, which cannot be cut into steps) with a spinner and the elapsed
/// time drawn once it has taken a second.
pub fn waiting<T>(label: &str, work: impl FnOnce() -> T) -> T {
    let bar = ProgressBar::with_draw_target(None, ProgressDrawTarget::hidden());
    bar.set_style(ProgressStyle::with_template("{spinner} {msg}, {elapsed}").expect("a valid template"));
    bar.set_message(label.to_string());
    let (done_tx, done_rx) = std::sync::mpsc::channel::<()>();
    let ticker = {
        let bar = bar.clone();
        std::thread::spawn(move || {
            use std::sync::mpsc::RecvTimeoutError::Timeout;
            if done_rx.recv_timeout(SHOW_AFTER) != Err(Timeout) {
                return; // done (or the work panicked)
            }
            bar.set_draw_target(ProgressDrawTarget::stderr());
            while done_rx.recv_timeout(Duration::from_millis(100)) == Err(Timeout) {
                bar.tick();
            }
        })
    };
    let out = work();
    let _ = done_tx.send(());
    let _ = ticker.join();
    bar.finish_and_clear();
    out
}
