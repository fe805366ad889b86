//! The random learner (docs/experiments.md §6.2): uniform over the legal actions
//! at every step, no learning, model size 0.

use super::{Agent, AgentError, Choice, LearnInfo, Transition};
use rand::{Rng, RngExt};

/// Chooses uniformly among the legal actions.
#[derive(Clone, Debug)]
pub struct RandomAgent {
    name: String,
}

impl RandomAgent {
    /// A random agent named `random`.
    pub fn new() -> RandomAgent {
        RandomAgent::named("random")
    }

    /// A random agent with another name.
    pub fn named(name: &str) -> RandomAgent {
        RandomAgent {
            name: name.to_string(),
        }
    }
}

impl Default for RandomAgent {
    fn default() -> Self {
        RandomAgent::new()
    }
}

impl Agent for RandomAgent {
    fn name(&self) -> &str {
        &self.name
    }

    fn choose(&mut self, ctx: &Choice<'_>, rng: &mut dyn Rng) -> usize {
        assert!(!ctx.actions.is_empty(), "no legal action to choose from");
        rng.random_range(0..ctx.actions.len())
    }

    fn learn(&mut self, _t: &Transition<'_>) -> Result<LearnInfo, AgentError> {
        Ok(LearnInfo::default())
    }

    fn model_size(&self) -> usize {
        0
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::fixtures::Chain;
    use crate::{Epsilon, EpsilonGreedy};
    use rand::SeedableRng;
    use rand_chacha::ChaCha8Rng;

    #[test]
    fn uniform_over_the_legal_actions() {
        let chain = Chain::new(&["yellow", "red", "white", "white"], &["small"; 4], 10);
        let state = chain.state(false, false);
        let ctx = chain.choice(&state, 0, 30);
        let n = ctx.actions.len();
        assert_eq!(n, 60);
        let mut agent = RandomAgent::new();
        let mut rng = ChaCha8Rng::seed_from_u64(7);
        let draws = 60_000;
        let mut counts = vec![0usize; n];
        for _ in 0..draws {
            counts[agent.choose(&ctx, &mut rng)] += 1;
        }
        let expect = draws as f64 / n as f64;
        let chi2: f64 = counts
            .iter()
            .map(|&c| (c as f64 - expect).powi(2) / expect)
            .sum();
        // 59 degrees of freedom: the 99.9 % quantile is 98.3.
        assert!(chi2 < 98.3, "chi-square {chi2}");
        assert!(counts.iter().all(|&c| c > 0));
        assert_eq!(agent.model_size(), 0);
    }

    #[test]
    fn same_seed_same_choices_and_wrapping_keeps_it_random() {
        let chain = Chain::new(&["white", "yellow", "red", "white"], &["big"; 4], 20);
        let state = chain.state(false, false);
        let ctx = chain.choice(&state, 3, 30);
        let run = |seed| {
            let mut agent = EpsilonGreedy::new(RandomAgent::new(), Epsilon::default());
            let mut rng = ChaCha8Rng::seed_from_u64(seed);
            (0..200)
                .map(|_| agent.choose(&ctx, &mut rng))
                .collect::<Vec<_>>()
        };
        assert_eq!(run(5), run(5));
        assert_ne!(run(5), run(6));
    }
}
