//! The benchmark's model metrics on held-out pairs: the exact
//! total-variation distance between the true and the predicted successor
//! distribution (the noise outcome's mass counted as wrong), and GLIB's
//! sampled 0/1 estimate ("variational distance" in GLIB's code).

use super::protocol::TestPair;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use relkin_pddl::{Distribution, Predictor, State, total_variation};
use relkin_plan::online::mix_seed;
use relkin_rules::RuleSet;

/// A rule set's distances on a test set.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Distances {
    /// Mean exact total-variation distance over the pairs.
    pub exact: f64,
    /// Mean exact distance over the pairs whose action surely changes
    /// nothing (NaN if there are none).
    pub exact_no_op: f64,
    /// Mean exact distance over the other pairs (NaN if there are none).
    pub exact_change: f64,
    /// Mean exact distance when the noise mass is not counted as wrong
    /// but spread over the named successors in proportion ([`renormalised`];
    /// a prediction of noise only becomes "no change").
    pub exact_renorm: f64,
    /// GLIB's estimate: the fraction of pairs where a successor sampled
    /// from the prediction (the noise outcome counting as a miss) differs
    /// from the observed one.
    pub sampled: f64,
}

/// The mean of `xs` (NaN if empty).
fn mean(xs: impl IntoIterator<Item = f64>) -> f64 {
    let (s, n) = xs
        .into_iter()
        .fold((0.0, 0usize), |(s, n), x| (s + x, n + 1));
    if n == 0 { f64::NAN } else { s / n as f64 }
}

/// `q` without its noise mass: the named successors scaled to sum to 1, or
/// `state` unchanged with probability 1 if `q` names none.
pub fn renormalised(q: &Distribution, state: &State) -> Distribution {
    let named: f64 = q.outcomes.iter().map(|(p, _)| p).sum();
    if named <= 0.0 {
        return Distribution::new([(1.0, state.clone())], 0.0);
    }
    Distribution::new(q.outcomes.iter().map(|(p, s)| (p / named, s.clone())), 0.0)
}

/// The distances of `rules` on `pairs`. The sample for pair `i` is drawn
/// from a stream seeded by `(seed, i)`, so every rule set meets the same
/// uniform numbers.
pub fn distances(
    predictor: &Predictor<'_>,
    rules: &RuleSet,
    pairs: &[TestPair],
    seed: u64,
) -> Distances {
    let mut tv = Vec::with_capacity(pairs.len());
    let mut miss = Vec::with_capacity(pairs.len());
    let mut renorm = Vec::with_capacity(pairs.len());
    for (i, p) in pairs.iter().enumerate() {
        let q = predictor.predict(rules, &p.state, &p.action);
        tv.push(total_variation(&p.truth, &q));
        renorm.push(total_variation(&p.truth, &renormalised(&q, &p.state)));
        let mut rng = ChaCha8Rng::seed_from_u64(mix_seed(seed, i as u64, 0x5a));
        let hit = q.sample(&mut rng).is_some_and(|s| *s == p.observed);
        miss.push(if hit { 0.0 } else { 1.0 });
    }
    let part = |no_op: bool| {
        mean(
            pairs
                .iter()
                .zip(&tv)
                .filter(|(p, _)| p.is_no_op() == no_op)
                .map(|(_, &x)| x),
        )
    };
    Distances {
        exact: mean(tv.iter().copied()),
        exact_no_op: part(true),
        exact_change: part(false),
        exact_renorm: mean(renorm),
        sampled: mean(miss),
    }
}
