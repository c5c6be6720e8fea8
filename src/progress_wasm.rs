//! The progress display's stand-in on wasm32, where there is no terminal: the same calls, drawing
//! nothing. Only `wasm-pack test`, which builds the command-line tools for wasm32 with the tests,
//! compiles them there; nothing runs them.

/// A display that draws nothing (see the native `Progress`).
pub struct Progress;

impl Progress {
    /// A display that draws nothing.
    pub fn new(_what: &str, _runs: u64, _iterations_per_run: u64) -> Self {
        Progress
    }

    /// A display that draws nothing.
    pub fn hidden(what: &str, runs: u64, iterations_per_run: u64) -> Self {
        Self::new(what, runs, iterations_per_run)
    }

    /// A run's line, drawing nothing.
    pub fn run(&self, _label: String, _iterations: u64) -> RunProgress<'_> {
        RunProgress { _of: self }
    }

    /// Runs `f` (there is no display to hide).
    pub fn suspend<R>(&self, f: impl FnOnce() -> R) -> R {
        f()
    }

    /// Nothing to clear.
    pub fn finish(&self) {}
}

/// One run's line of a [`Progress`], drawing nothing.
pub struct RunProgress<'a> {
    _of: &'a Progress,
}

impl RunProgress<'_> {
    /// Nothing to count.
    pub fn iteration_done(&self) {}

    /// Nothing to end.
    pub fn done(self) {}
}
