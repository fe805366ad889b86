//! Progress reporting. The learner and the search only *report* what they
//! do, through a [`Progress`] callback in the
//! [`LearnConfig`](crate::LearnConfig); rendering (a terminal progress bar,
//! a log line, nothing) is the caller's business.
//!
//! The callback is called from the worker threads (search runs of different
//! actions and restarts run in parallel), so it must be `Send + Sync`; the
//! events of one run arrive in order, those of different runs interleave.
//!
//! ```
//! use relkin_rules::{LearnConfig, Progress, ProgressEvent, ScoreParams};
//! use std::sync::atomic::{AtomicUsize, Ordering};
//! use std::sync::Arc;
//!
//! let rounds = Arc::new(AtomicUsize::new(0));
//! let seen = rounds.clone();
//! let cfg = LearnConfig::with_score(ScoreParams::paper_ts()).with_progress(Progress::new(
//!     move |e: &ProgressEvent| {
//!         if let ProgressEvent::Round { .. } = e {
//!             seen.fetch_add(1, Ordering::Relaxed);
//!         }
//!     },
//! ));
//! assert!(cfg.progress.is_some());
//! ```

use std::fmt;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};

/// Something the learner did.
#[derive(Clone, Copy, Debug, PartialEq)]
#[non_exhaustive]
pub enum ProgressEvent<'a> {
    /// Learning starts with this many (action, restart) search runs.
    Started {
        /// Search runs in all.
        runs: usize,
    },
    /// One search round finished.
    Round {
        /// The action symbol's name.
        action: &'a str,
        /// The run's restart number.
        restart: usize,
        /// Rounds done so far in this run (1-based).
        round: usize,
        /// The run's score after the round.
        score: f64,
    },
    /// One search run finished.
    RunFinished {
        /// The action symbol's name.
        action: &'a str,
        /// The run's restart number.
        restart: usize,
        /// Rounds of the run.
        rounds: usize,
        /// Its final score.
        score: f64,
    },
}

/// A progress callback (cheap to clone; shared by all search runs).
#[derive(Clone)]
pub struct Progress(Arc<dyn Fn(&ProgressEvent<'_>) + Send + Sync>);

impl Progress {
    /// A callback receiving every [`ProgressEvent`].
    pub fn new(f: impl Fn(&ProgressEvent<'_>) + Send + Sync + 'static) -> Progress {
        Progress(Arc::new(f))
    }

    /// Report one event.
    pub fn report(&self, e: &ProgressEvent<'_>) {
        (self.0)(e)
    }
}

impl fmt::Debug for Progress {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str("Progress(..)")
    }
}

/// A cancellation flag: set it (from any thread) and the learner stops at
/// the end of the current search round of every run, with
/// [`StopReason::Interrupted`](crate::StopReason::Interrupted) and the best
/// rules found so far. Cheap to clone; clones share the flag.
///
/// ```
/// use relkin_rules::{Cancel, LearnConfig};
///
/// let cancel = Cancel::new();
/// let cfg = LearnConfig::default().with_cancel(cancel.clone());
/// assert!(!cancel.is_cancelled());
/// cancel.cancel();
/// assert!(cfg.cancel.as_ref().is_some_and(Cancel::is_cancelled));
/// ```
#[derive(Clone, Debug, Default)]
pub struct Cancel(Arc<AtomicBool>);

impl Cancel {
    /// A flag that is not set.
    pub fn new() -> Cancel {
        Cancel::default()
    }

    /// Set the flag.
    pub fn cancel(&self) {
        self.0.store(true, Ordering::Relaxed);
    }

    /// Clear the flag (to reuse it for another call).
    pub fn reset(&self) {
        self.0.store(false, Ordering::Relaxed);
    }

    /// Is the flag set?
    pub fn is_cancelled(&self) -> bool {
        self.0.load(Ordering::Relaxed)
    }
}
