//! How much work a plan may still do: a deadline and a cancel flag that every
//! planner, the tour search and the coverage-rate computation poll.
//!
//! A request that times out or whose client goes away must stop using CPU
//! and memory within milliseconds, and a `spawn_blocking` job cannot be
//! killed from outside: so the work itself asks its [`Budget`] at every
//! step that can take longer than a few microseconds, and gives up with
//! [`Cancelled`].
//!
//! # Examples
//!
//! ```
//! use stepstare::budget::Budget;
//! use std::time::Duration;
//!
//! let (budget, guard) = Budget::within(Duration::from_secs(5)).guarded();
//! assert!(budget.check().is_ok());
//! drop(guard); // the caller gave up: the work sees it at its next check
//! assert!(budget.check().is_err());
//! ```

use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::{Duration, Instant};

/// The budget ran out: the deadline passed or the caller cancelled.
#[derive(Debug, Clone, Copy, PartialEq, Eq, thiserror::Error)]
#[error("the planning budget ran out (deadline passed or request abandoned)")]
pub struct Cancelled;

/// A deadline and a cancel flag, cheap to clone and to poll (one relaxed
/// atomic load, and one clock read when a deadline is set).
#[derive(Debug, Clone, Default)]
pub struct Budget {
    deadline: Option<Instant>,
    flag: Option<Arc<AtomicBool>>,
}

impl Budget {
    /// No deadline, no flag: the work runs to its end (the CLI, tests, benches).
    pub fn unlimited() -> Self {
        Budget::default()
    }

    /// A budget that ends at `deadline`.
    pub fn until(deadline: Instant) -> Self {
        Budget { deadline: Some(deadline), flag: None }
    }

    /// A budget that ends `d` from now.
    pub fn within(d: Duration) -> Self {
        Budget::until(Instant::now() + d)
    }

    /// This budget plus a cancel flag, and the guard that raises the flag
    /// when it is dropped (so a dropped request future cancels its job).
    pub fn guarded(mut self) -> (Self, CancelGuard) {
        let flag = self.flag.get_or_insert_with(|| Arc::new(AtomicBool::new(false))).clone();
        (self, CancelGuard { flag })
    }

    /// The earlier of this budget's deadline and `other`, with the same flag.
    pub fn at_most(&self, other: Instant) -> Self {
        Budget { deadline: Some(self.deadline.map_or(other, |d| d.min(other))), flag: self.flag.clone() }
    }

    /// Time left, `None` without a deadline.
    pub fn remaining(&self) -> Option<Duration> {
        self.deadline.map(|d| d.saturating_duration_since(Instant::now()))
    }

    /// Whether the work should stop now.
    #[inline]
    pub fn is_spent(&self) -> bool {
        self.flag.as_ref().is_some_and(|f| f.load(Ordering::Relaxed)) || self.deadline.is_some_and(|d| Instant::now() >= d)
    }

    /// `Err(Cancelled)` when the work should stop now.
    #[inline]
    pub fn check(&self) -> Result<(), Cancelled> {
        if self.is_spent() { Err(Cancelled) } else { Ok(()) }
    }

    /// [`check`](Self::check) at `step` 0 and then once every so many steps
    /// of about `work` elementary operations each, so that about
    /// [`CHECK_WORK`] operations run between checks: a clock read costs as
    /// much as some hundred operations (29 ns on the 2-core machine), and
    /// on small steps one check each adds up — the 100 subgradient
    /// iterations of an exact tour came to about 3 µs, beside the 17 µs
    /// a 12-cell tour takes.
    #[inline]
    pub fn check_every(&self, step: usize, work: usize) -> Result<(), Cancelled> {
        if step.is_multiple_of((CHECK_WORK / work.max(1)).max(1)) { self.check() } else { Ok(()) }
    }
}

/// Elementary operations between two clock reads of [`Budget::check_every`]
/// (a few microseconds of work).
pub const CHECK_WORK: usize = 4096;

/// Raises its budget's cancel flag when dropped or [`cancel`](Self::cancel)led.
#[derive(Debug)]
pub struct CancelGuard {
    flag: Arc<AtomicBool>,
}

impl CancelGuard {
    /// Cancel now.
    pub fn cancel(&self) {
        self.flag.store(true, Ordering::Relaxed);
    }
}

impl Drop for CancelGuard {
    fn drop(&mut self) {
        self.cancel();
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn deadline_and_flag_both_end_the_budget() {
        assert!(Budget::unlimited().check().is_ok());
        assert!(Budget::until(Instant::now()).is_spent());
        let (b, g) = Budget::unlimited().guarded();
        let clone = b.clone();
        assert!(!clone.is_spent());
        g.cancel();
        assert!(clone.is_spent() && b.is_spent());
        let later = Budget::within(Duration::from_secs(60));
        assert!(later.at_most(Instant::now()).is_spent());
        assert!(later.remaining().unwrap() > Duration::from_secs(59));
    }

    #[test]
    fn checks_every_few_steps_by_their_work() {
        let spent = Budget::until(Instant::now());
        // Steps of 64 operations: one check in 64 steps, the first at 0.
        let checked: Vec<usize> = (0..200).filter(|&i| spent.check_every(i, 64).is_err()).collect();
        assert_eq!(checked, [0, 64, 128, 192]);
        // A step larger than the work between checks is checked every time.
        assert!((0..10).all(|i| spent.check_every(i, 10 * CHECK_WORK).is_err()));
        assert!((0..10).all(|i| spent.check_every(i, 0).is_err() == i.is_multiple_of(CHECK_WORK)));
        assert!((0..1000).all(|i| Budget::unlimited().check_every(i, 1).is_ok()));
    }
}
