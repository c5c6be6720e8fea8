//! Progress of the long native runs (the cart-pole sweeps, the walker's training and λ study) on
//! stderr: runs done out of all, each running run's iteration, and the time left.
//!
//! Drawn only when stderr is a terminal (indicatif hides a non-terminal target), so CI logs and
//! piped output stay exactly what they were.

use indicatif::{MultiProgress, ProgressBar, ProgressDrawTarget, ProgressStyle};
use std::io::IsTerminal;
use std::sync::atomic::{AtomicU64, Ordering};

/// Where the display goes: stderr when it is a terminal, nowhere otherwise (a CI log or a pipe
/// would fill with redraws).
fn draw_target(stderr_is_terminal: bool) -> ProgressDrawTarget {
    if stderr_is_terminal {
        ProgressDrawTarget::stderr()
    } else {
        ProgressDrawTarget::hidden()
    }
}

/// The progress display of one command: a total line, and one line per run under way.
pub struct Progress {
    multi: MultiProgress,
    total: ProgressBar,
    runs: u64,
    done: AtomicU64,
}

impl Progress {
    /// A display for `runs` runs of `iterations_per_run` iterations each; `what` names them
    /// ("cart-pole λ sweep").
    pub fn new(what: &str, runs: u64, iterations_per_run: u64) -> Self {
        let target = draw_target(std::io::stderr().is_terminal());
        Self::with_target(what, runs, iterations_per_run, target)
    }

    /// As [`Progress::new`], drawing nowhere: for tests.
    pub fn hidden(what: &str, runs: u64, iterations_per_run: u64) -> Self {
        Self::with_target(what, runs, iterations_per_run, ProgressDrawTarget::hidden())
    }

    fn with_target(what: &str, runs: u64, per_run: u64, target: ProgressDrawTarget) -> Self {
        let multi = MultiProgress::with_draw_target(target);
        // The total counts iterations, not runs, so that its time left moves smoothly.
        let total = multi.add(ProgressBar::new(runs * per_run));
        total.set_style(
            ProgressStyle::with_template(
                "{prefix} [{bar:30}] {msg}, {elapsed} so far, ~{eta} left",
            )
            .expect("a valid template")
            .progress_chars("=> "),
        );
        total.set_prefix(what.to_string());
        let p = Progress {
            multi,
            total,
            runs,
            done: AtomicU64::new(0),
        };
        p.show_done(0);
        p
    }

    fn show_done(&self, done: u64) {
        self.total
            .set_message(format!("{done}/{} runs done", self.runs));
    }

    /// A line for one run, `label` naming it ("λ = 0.96, seed 1003"); it goes when the run
    /// ends (drop), and the total counts the run as done.
    pub fn run(&self, label: String, iterations: u64) -> RunProgress<'_> {
        let bar = self.multi.add(ProgressBar::new(iterations));
        bar.set_style(
            ProgressStyle::with_template("  {prefix}: iteration {pos}/{len}")
                .expect("a valid template"),
        );
        bar.set_prefix(label);
        RunProgress { of: self, bar }
    }

    /// Runs finished so far.
    pub fn runs_done(&self) -> u64 {
        self.done.load(Ordering::Relaxed)
    }

    /// Iterations finished so far, over all runs.
    pub fn iterations_done(&self) -> u64 {
        self.total.position()
    }

    /// Runs `f` with the display lifted, so that what it prints to stdout on the same terminal
    /// is not drawn over.
    pub fn suspend<R>(&self, f: impl FnOnce() -> R) -> R {
        self.multi.suspend(f)
    }

    /// Clears the display (call before printing the results).
    pub fn finish(&self) {
        self.total.finish_and_clear();
    }
}

/// One run's line of a [`Progress`].
pub struct RunProgress<'a> {
    of: &'a Progress,
    bar: ProgressBar,
}

impl RunProgress<'_> {
    /// Marks one more iteration of this run as done.
    pub fn iteration_done(&self) {
        self.bar.inc(1);
        self.of.total.inc(1);
    }

    /// Ends this run's line (as dropping it does), counting the run as done.
    pub fn done(self) {}
}

impl Drop for RunProgress<'_> {
    fn drop(&mut self) {
        self.bar.finish_and_clear();
        self.of.multi.remove(&self.bar);
        let done = self.of.done.fetch_add(1, Ordering::Relaxed) + 1;
        self.of.show_done(done);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn counts_iterations_and_runs() {
        let p = Progress::hidden("test", 3, 4);
        for r in 0..2 {
            let run = p.run(format!("run {r}"), 4);
            for _ in 0..4 {
                run.iteration_done();
            }
            assert_eq!(p.runs_done(), r);
        }
        assert_eq!(p.runs_done(), 2);
        assert_eq!(p.iterations_done(), 8);
        let third = p.run("run 2".into(), 4);
        third.iteration_done();
        assert_eq!(p.iterations_done(), 9);
        drop(third);
        assert_eq!(p.runs_done(), 3);
    }

    #[test]
    fn nothing_is_drawn_unless_stderr_is_a_terminal() {
        assert!(draw_target(false).is_hidden());
    }
}
