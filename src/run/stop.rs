//! A request to stop, made from a signal handler and honoured by long runs at their next episode
//! boundary: the run commits what it has (policy, curve, summary), so that `resume` continues it
//! exactly as if it had never stopped.

use std::sync::atomic::{AtomicBool, Ordering};

static REQUESTED: AtomicBool = AtomicBool::new(false);

/// Asks every running protocol to stop at its next episode boundary.
pub fn request() {
    REQUESTED.store(true, Ordering::SeqCst);
}

/// Whether a stop was asked for.
pub fn requested() -> bool {
    REQUESTED.load(Ordering::SeqCst)
}
