//! The progress bar of `sweep` and `reproduce`: the library tells a queue's progress to a
//! [`rgoal::sweep::Progress`], and this draws it with indicatif on stderr (nothing when stderr is not a
//! terminal, or under `--quiet`).

use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};

/// A bar of runs done out of the queue's runs, with the queue's speed and an estimate of the time left.
pub(crate) struct Bar(ProgressBar);

impl Bar {
    /// A bar on stderr, or one that draws nothing when `quiet`.
    pub(crate) fn new(quiet: bool) -> Bar {
        // The stderr target draws nothing when stderr is not a terminal.
        let target = if quiet {
            ProgressDrawTarget::hidden()
        } else {
            ProgressDrawTarget::stderr()
        };
        let bar = ProgressBar::with_draw_target(Some(0), target);
        bar.set_style(
            ProgressStyle::with_template("{bar:40} {pos}/{len} runs  {msg}  ETA {eta}").expect("the template is valid"),
        );
        Bar(bar)
    }
}

impl rgoal::sweep::Progress for Bar {
    fn start(&self, runs: u64) {
        self.0.set_length(runs);
    }

    fn run_done(&self) {
        self.0.inc(1);
    }

    fn rate(&self, steps_per_second: f64) {
        self.0.set_message(format!("{:.1} M steps/s", steps_per_second / 1e6));
    }

    fn finish(&self) {
        self.0.finish_and_clear();
    }
}
