//! Progress reports out of a planning run (a command line draws bars; library callers ignore them).

/// Receives the planner's progress: stages and steps. Called from the planner's worker threads.
pub trait Progress: Sync {
    /// A new stage called `name` with `len` steps.
    fn stage(&self, name: &'static str, len: u64);
    /// `n` steps of the current stage done.
    fn inc(&self, n: u64);
}

/// Progress that goes nowhere.
#[derive(Debug, Clone, Copy, Default)]
pub struct NoProgress;

impl Progress for NoProgress {
    fn stage(&self, _name: &'static str, _len: u64) {}
    fn inc(&self, _n: u64) {}
}
