//! Progress bars that appear only when a run takes over a second and stderr is a terminal.

use std::io::IsTerminal;
use std::sync::Mutex;
use std::time::{Duration, Instant};

use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};

use grasp_planner::Progress;

/// Runs shorter than this never show a bar.
const DELAY: Duration = Duration::from_secs(1);

/// indicatif bars behind the planner's [`Progress`] reports.
pub struct Bars {
    enabled: bool,
    start: Instant,
    bar: Mutex<Option<(ProgressBar, bool)>>,
}

impl Bars {
    /// Bars for a run; `quiet` or a non-terminal stderr disables them.
    pub fn new(quiet: bool) -> Self {
        Self {
            enabled: !quiet && std::io::stderr().is_terminal(),
            start: Instant::now(),
            bar: Mutex::new(None),
        }
    }

    /// Removes the last bar from the terminal.
    pub fn finish(&self) {
        if let Ok(mut guard) = self.bar.lock()
            && let Some((bar, _)) = guard.take()
        {
            bar.finish_and_clear();
        }
    }
}

impl Progress for Bars {
    fn stage(&self, name: &'static str, len: u64) {
        if !self.enabled {
            return;
        }
        let bar = ProgressBar::with_draw_target(Some(len), ProgressDrawTarget::hidden());
        if let Ok(style) =
            ProgressStyle::with_template("{msg:>10} [{bar:40}] {pos}/{len} {elapsed}")
        {
            bar.set_style(style.progress_chars("=> "));
        }
        bar.set_message(name);
        if let Ok(mut guard) = self.bar.lock() {
            if let Some((old, _)) = guard.take() {
                old.finish_and_clear();
            }
            *guard = Some((bar, false));
        }
    }

    fn inc(&self, n: u64) {
        if !self.enabled {
            return;
        }
        if let Ok(mut guard) = self.bar.lock()
            && let Some((bar, shown)) = guard.as_mut()
        {
            if !*shown && self.start.elapsed() > DELAY {
                bar.set_draw_target(ProgressDrawTarget::stderr());
                *shown = true;
            }
            bar.inc(n);
        }
    }
}
