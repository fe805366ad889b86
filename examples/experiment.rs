//! A short run of the paper's chain experiment and its generalisation test.
//!
//! Runs [`relkin::lab::experiment::Protocol::paper`] for the chain world on
//! the symbolic twin (`Backend::Symbolic`), shortened to 2 runs of 6
//! episodes and three of the four learners (random, nearest neighbour, the
//! task-sensitive rule learner), prints each learner's mean episode reward
//! per episode and its final reward, and then lets every trained agent act
//! on a few new, longer chains (6–8 boxes; the generalisation test,
//! [`relkin::lab::experiment::generalize`]).
//!
//! Run it with
//!
//! ```sh
//! cargo run --release --example experiment
//! ```

use relkin::lab::experiment::{Backend, Learner, Protocol, generalize, run_protocol};
use relkin::lab::report::EpisodeRecord;
use relkin::sim::world::WorldKind;
use std::collections::BTreeMap;
use std::error::Error;

/// Mean reward per learner and episode.
fn means(records: &[EpisodeRecord]) -> BTreeMap<&str, BTreeMap<usize, (f64, usize)>> {
    let mut m: BTreeMap<&str, BTreeMap<usize, (f64, usize)>> = BTreeMap::new();
    for r in records {
        let e = m
            .entry(r.learner.as_str())
            .or_default()
            .entry(r.episode)
            .or_default();
        e.0 += r.reward;
        e.1 += 1;
    }
    m
}

fn main() -> Result<(), Box<dyn Error>> {
    let mut p = Protocol::paper(WorldKind::Chain, 2014);
    p.backend = Backend::Symbolic;
    p.runs = 2;
    p.episodes = 6;
    p.learners = vec![Learner::Random, Learner::Nn, Learner::Ts];

    let start = std::time::Instant::now();
    let mut outcome = run_protocol(&p, &|_, _| {})?;
    println!(
        "chain, {} runs x {} episodes, symbolic: {} records in {:.2} s",
        p.runs,
        p.episodes,
        outcome.records.len(),
        start.elapsed().as_secs_f64()
    );
    println!("mean episode reward per episode (higher is better):");
    for (learner, per_episode) in means(&outcome.records) {
        let row: Vec<String> = per_episode
            .values()
            .map(|(sum, n)| format!("{:+.3}", sum / *n as f64))
            .collect();
        let last = per_episode
            .values()
            .last()
            .map_or(0.0, |(s, n)| s / *n as f64);
        println!("  {learner:<7} {}  final {last:+.3}", row.join(" "));
    }
    let sizes: Vec<String> = outcome
        .trained
        .iter()
        .map(|t| format!("{}#{}: {}", t.learner.name(), t.run, t.agent.model_size()))
        .collect();
    println!("model sizes: {}", sizes.join(", "));

    // Generalisation: every trained agent on 3 new chains of 6–8 boxes.
    let start = std::time::Instant::now();
    let records = generalize(&p, &mut outcome.trained, 3, 6..=8, &|_, _| {})?;
    println!(
        "\ngeneralisation to 6-8 box chains ({} chains per agent, {:.2} s):",
        3,
        start.elapsed().as_secs_f64()
    );
    for (learner, per_chain) in means(&records) {
        let (sum, n) = per_chain
            .values()
            .fold((0.0, 0), |(s, k), (x, m)| (s + x, k + m));
        let actions: usize = records
            .iter()
            .filter(|r| r.learner == learner)
            .map(|r| r.actions)
            .sum();
        println!(
            "  {learner:<7} mean reward {:+.3}, {:.1} actions per chain",
            sum / n as f64,
            actions as f64 / n as f64
        );
    }
    Ok(())
}
