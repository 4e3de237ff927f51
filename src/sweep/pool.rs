//! The worker pool of every sweep: work items taken in a given order by the first free thread,
//! until a stop is asked for; the first failure does not cancel the rest, so one bad cell does
//! not waste the others.

use crate::error::{Error, Result};
use crate::run::stop::StopToken;
use std::sync::Mutex;
use std::sync::atomic::{AtomicUsize, Ordering};

/// Runs `work(i)` for every index in `order` on `threads` threads, taking no new index once
/// `stop` is set; returns the failures by index.
pub fn pool(
    order: &[usize],
    threads: usize,
    stop: &StopToken,
    work: &(dyn Fn(usize) -> Result<()> + Sync),
) -> Vec<(usize, Error)> {
    let next = AtomicUsize::new(0);
    let failures = Mutex::new(Vec::new());
    std::thread::scope(|scope| {
        for _ in 0..threads.min(order.len()).max(1) {
            scope.spawn(|| {
                while !stop.requested() {
                    let Some(&i) = order.get(next.fetch_add(1, Ordering::Relaxed)) else {
                        break;
                    };
                    if let Err(e) = work(i) {
                        failures
                            .lock()
                            .unwrap_or_else(std::sync::PoisonError::into_inner)
                            .push((i, e));
                    }
                }
            });
        }
    });
    let mut failures = failures
        .into_inner()
        .unwrap_or_else(std::sync::PoisonError::into_inner);
    failures.sort_by_key(|(i, _)| *i);
    failures
}
