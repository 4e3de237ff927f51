//! A request to stop, owned by whoever runs the work: the `qnav` binary makes one token and sets
//! it from its Ctrl-C/SIGTERM handler, a library caller makes its own and sets it when it likes.
//! Long work looks at it at its boundaries (a training run after an episode, an evaluation before
//! a run, a drive before an action, a sweep before a cell) and commits what it has, so that
//! `resume` continues exactly as if it had never stopped. A fresh token is never set: a stop in
//! one job leaves every later job with a token of its own alone.

use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};

/// A shared flag asking work to stop at its next boundary; clones share it.
#[derive(Debug, Clone, Default)]
pub struct StopToken(Arc<AtomicBool>);

impl StopToken {
    /// A token that nothing has set.
    pub fn new() -> Self {
        Self::default()
    }

    /// Asks every holder of this token (and its clones) to stop at its next boundary.
    pub fn request(&self) {
        self.0.store(true, Ordering::SeqCst);
    }

    /// Whether a stop was asked for.
    pub fn requested(&self) -> bool {
        self.0.load(Ordering::SeqCst)
    }
}
