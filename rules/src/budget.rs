//! Sharing a learn's time limit among its actions.
//!
//! [`learn`](crate::learn) learns the actions one after the other on each
//! worker thread. One deadline for the whole call lets a search that does not
//! converge (many `kicks`, a large data set) spend the budget on the first
//! action while the later ones keep only their default rules. A [`Budget`]
//! instead gives each action, when it starts, a fair share of the time that
//! is left: with `w` workers and `n` actions not yet started (this one
//! included), `left / ⌈n / w⌉`. An action that finishes early leaves its
//! unused time to the ones after it; the last wave gets everything that is
//! left, so the call still ends at the deadline.

use std::sync::atomic::{AtomicUsize, Ordering};
use std::time::Instant;

/// A deadline shared fairly among a fixed number of actions.
#[derive(Debug)]
pub struct Budget {
    deadline: Option<Instant>,
    /// Actions not yet started.
    pending: AtomicUsize,
    /// Actions that run at the same time (at least 1).
    workers: usize,
}

impl Budget {
    /// A budget ending at `deadline` (`None`: no limit) for `actions`
    /// actions run `workers` at a time.
    pub fn new(deadline: Option<Instant>, actions: usize, workers: usize) -> Budget {
        Budget {
            deadline,
            pending: AtomicUsize::new(actions),
            workers: workers.clamp(1, actions.max(1)),
        }
    }

    /// The deadline of the action starting now: its share of the time left.
    pub fn start_action(&self) -> Option<Instant> {
        self.start_action_at(Instant::now())
    }

    /// [`Budget::start_action`] at time `now`.
    pub fn start_action_at(&self, now: Instant) -> Option<Instant> {
        let deadline = self.deadline?;
        let n = self
            .pending
            .fetch_update(Ordering::SeqCst, Ordering::SeqCst, |n| {
                Some(n.saturating_sub(1))
            })
            .unwrap_or(1)
            .max(1);
        let left = deadline.saturating_duration_since(now);
        let waves = n.div_ceil(self.workers) as u32;
        Some(now.min(deadline) + left / waves.max(1))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::time::Duration;

    #[test]
    fn one_worker_shares_the_time_left_and_unused_time_flows_on() {
        let t0 = Instant::now();
        let b = Budget::new(Some(t0 + Duration::from_secs(12)), 3, 1);
        // The first of 3 gets a third.
        assert_eq!(b.start_action_at(t0), Some(t0 + Duration::from_secs(4)));
        // It finished after 1 s: the second gets half of the 11 s left.
        let t1 = t0 + Duration::from_secs(1);
        assert_eq!(
            b.start_action_at(t1),
            Some(t1 + Duration::from_millis(5500))
        );
        // The last gets all that is left.
        let t2 = t0 + Duration::from_secs(7);
        assert_eq!(b.start_action_at(t2), Some(t0 + Duration::from_secs(12)));
    }

    #[test]
    fn workers_start_a_wave_together_and_late_starts_get_nothing() {
        let t0 = Instant::now();
        let end = t0 + Duration::from_secs(10);
        let b = Budget::new(Some(end), 4, 2);
        let half = Some(t0 + Duration::from_secs(5));
        assert_eq!(b.start_action_at(t0), half);
        assert_eq!(b.start_action_at(t0), half);
        assert_eq!(b.start_action_at(t0 + Duration::from_secs(3)), Some(end));
        // Past the deadline: the deadline itself (the search stops at once).
        assert_eq!(b.start_action_at(end + Duration::from_secs(1)), Some(end));
        // More starts than actions (never by `learn`) stay at the deadline.
        assert_eq!(b.start_action_at(t0), Some(end));
        assert_eq!(Budget::new(None, 2, 1).start_action(), None);
    }
}
