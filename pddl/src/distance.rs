//! Successor distributions of rules and of the simulator, and the exact
//! total-variation distance between them (the benchmark's metric).
//!
//! A rule set's prediction for `(state, action)` is the outcome
//! distribution of the explaining rule (or the default rule) on the state's
//! primitive facts, plus the mass of the noise outcome, which names no
//! successor: the distance counts that mass as wrong,
//! `TV = ½ (Σ_s |p(s) − q(s)| + q_noise)`.

use crate::domain::Domain;
use crate::instance::State;
use relkin_engine::{Deriver, GroundAtom, StatePool, StateView, Vocabulary};
use relkin_rules::RuleSet;
use relkin_rules::model::predict;

/// A distribution over successor states, sorted by state, equal states
/// merged, plus the probability of "some other state" (the noise outcome).
#[derive(Clone, Debug, PartialEq)]
pub struct Distribution {
    /// The successors with their probabilities.
    pub outcomes: Vec<(f64, State)>,
    /// The noise mass.
    pub noise: f64,
}

impl Distribution {
    /// From successors (merged and sorted here) and a noise mass.
    pub fn new(outcomes: impl IntoIterator<Item = (f64, State)>, noise: f64) -> Distribution {
        Distribution {
            outcomes: crate::changes::merge(outcomes),
            noise,
        }
    }

    /// Draw a successor (`None`: the noise outcome) with one uniform number.
    pub fn sample<R: rand::Rng + ?Sized>(&self, rng: &mut R) -> Option<&State> {
        let u: f64 = rand::RngExt::random(rng);
        let mut acc = 0.0;
        for (p, s) in &self.outcomes {
            acc += p;
            if u < acc {
                return Some(s);
            }
        }
        // Rounding: the last successor, unless noise is what is left.
        if self.noise > 0.0 {
            None
        } else {
            self.outcomes.last().map(|(_, s)| s)
        }
    }

    /// The probability of `s`.
    pub fn prob(&self, s: &State) -> f64 {
        self.outcomes
            .binary_search_by(|(_, x)| x.cmp(s))
            .map_or(0.0, |i| self.outcomes[i].0)
    }
}

/// The total-variation distance between a true distribution (without
/// noise) and a predicted one, the predicted noise counted as wrong.
pub fn total_variation(truth: &Distribution, predicted: &Distribution) -> f64 {
    let mut sum = 0.0;
    let (a, b) = (&truth.outcomes, &predicted.outcomes);
    let (mut i, mut j) = (0, 0);
    while i < a.len() || j < b.len() {
        match (a.get(i), b.get(j)) {
            (Some(x), Some(y)) if x.1 == y.1 => {
                sum += (x.0 - y.0).abs();
                i += 1;
                j += 1;
            }
            (Some(x), Some(y)) if x.1 < y.1 => {
                sum += x.0;
                i += 1;
            }
            (Some(_), Some(y)) | (None, Some(y)) => {
                sum += y.0;
                j += 1;
            }
            (Some(x), None) => {
                sum += x.0;
                i += 1;
            }
            (None, None) => unreachable!(),
        }
    }
    0.5 * (sum + truth.noise + predicted.noise)
}

/// Predicts successors with a rule set: holds the deriver of the
/// vocabulary (derived facts, auxiliary predicates included, are computed
/// for every state asked about).
pub struct Predictor<'a> {
    vocab: &'a Vocabulary,
    deriver: Deriver,
}

impl<'a> Predictor<'a> {
    /// A predictor over `vocab` (fails if its derived predicates cannot be
    /// evaluated).
    pub fn new(vocab: &'a Vocabulary) -> Result<Predictor<'a>, String> {
        Ok(Predictor {
            vocab,
            deriver: Deriver::new(vocab).map_err(|e| e.to_string())?,
        })
    }

    /// The predictor of a domain's vocabulary.
    pub fn of(domain: &'a Domain) -> Result<Predictor<'a>, String> {
        Predictor::new(&domain.vocab)
    }

    /// `state` with its derived facts, indexed, in a pool of its own.
    pub fn indexed(&self, state: &State) -> StatePool {
        let facts = self
            .deriver
            .derive(self.vocab, state.facts())
            .expect("a state of the vocabulary");
        let mut pool = StatePool::new();
        pool.push_sorted(&facts).expect("derived facts are sorted");
        pool
    }

    /// The distribution `rules` predict for `action` in `state`.
    pub fn predict(&self, rules: &RuleSet, state: &State, action: &GroundAtom) -> Distribution {
        let pool = self.indexed(state);
        let view: StateView = pool.view(relkin_engine::StateId(0));
        let p = predict(self.vocab, rules, view, action);
        Distribution::new(
            p.outcomes
                .into_iter()
                .map(|(q, facts)| (q, State::from_facts(&facts))),
            p.noise,
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use relkin_engine::{ObjectId, SymbolId};

    fn st(i: u32) -> State {
        State::new(vec![GroundAtom::new(SymbolId(0), [ObjectId(i)])])
    }

    #[test]
    fn distance_counts_noise_as_wrong_and_is_zero_on_equal_distributions() {
        let t = Distribution::new([(0.5, st(1)), (0.5, st(2))], 0.0);
        assert_eq!(total_variation(&t, &t), 0.0);
        let p = Distribution::new([(0.5, st(1)), (0.3, st(2))], 0.2);
        assert!((total_variation(&t, &p) - 0.2).abs() < 1e-12);
        let q = Distribution::new([(1.0, st(3))], 0.0);
        assert!((total_variation(&t, &q) - 1.0).abs() < 1e-12);
    }
}
