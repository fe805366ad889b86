//! The step budget of one derivation ([`super::MAX_DERIVATION_WORK`]).

/// The steps left to one derivation.
pub(super) struct Budget {
    left: u64,
}

/// The derivation ran out of steps.
pub(super) struct Exhausted;

impl Budget {
    /// A budget of `steps` steps.
    pub(super) fn new(steps: u64) -> Self {
        Budget { left: steps }
    }

    /// Take `k` steps; `false` (and nothing left) if fewer remain.
    #[inline]
    pub(super) fn spend(&mut self, k: u64) -> bool {
        match self.left.checked_sub(k) {
            Some(l) => {
                self.left = l;
                true
            }
            None => {
                self.left = 0;
                false
            }
        }
    }

    /// Take the steps of `n^k` tuples or facts of `width` arguments each.
    pub(super) fn spend_facts(
        &mut self,
        n: usize,
        k: usize,
        width: usize,
    ) -> Result<(), Exhausted> {
        let t = u32::try_from(k)
            .ok()
            .and_then(|k| (n as u64).checked_pow(k))
            .and_then(|t| t.checked_mul((width as u64).saturating_add(1)))
            .unwrap_or(u64::MAX);
        if self.spend(t) {
            Ok(())
        } else {
            Err(Exhausted)
        }
    }

    /// Take the steps of enumerating `C^k` (`n` objects).
    pub(super) fn spend_tuples(&mut self, n: usize, k: usize) -> Result<(), Exhausted> {
        self.spend_facts(n, k, k)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn spending_more_than_is_left_empties_the_budget() {
        let mut b = Budget::new(10);
        assert!(b.spend(4));
        assert!(b.spend_facts(2, 2, 0).is_ok()); // 4 steps, 2 left
        assert!(b.spend_tuples(2, 1).is_err()); // 2 · 2 = 4 > 2
        assert!(!b.spend(1));
        assert!(b.spend(0));
    }

    #[test]
    fn overflowing_counts_are_refused() {
        let mut b = Budget::new(u64::MAX - 1);
        assert!(b.spend_tuples(1 << 20, 4).is_err());
        assert!(
            Budget::new(u64::MAX - 1)
                .spend_facts(usize::MAX, 1, usize::MAX)
                .is_err()
        );
    }
}
