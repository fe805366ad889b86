//! The agents through their public API only, on hand-made relational 4-box
//! chains (docs/experiments.md §3.2, with the 21 pair conjunctions) and the §2.3
//! mechanism, independent of the simulator.
//!
//! The NN agent's timing is a benchmark: `benches/nn.rs`, `relkin bench nn`.

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use relkin_agents::fixtures::{Chain, run_episode};
use relkin_agents::{Agent, Epsilon, EpsilonGreedy, NnAgent, NnConfig, RandomAgent};

/// One episode of at most 1000 actions; returns (episode reward, actions).
fn episode(
    agent: &mut dyn Agent,
    c: &Chain,
    ep: usize,
    of: usize,
    rng: &mut dyn Rng,
) -> (f64, usize) {
    run_episode(agent, c, ep, of, rng, 1000)
}

fn agents() -> Vec<Box<dyn Agent>> {
    vec![
        Box::new(RandomAgent::new()),
        Box::new(EpsilonGreedy::new(NnAgent::default(), Epsilon::default())),
    ]
}

/// Experiment A in miniature: per agent, the mean final-5 reward and model
/// size over `runs` runs of 30 episodes, all agents on the same chains.
fn experiment(runs: u64) -> Vec<(String, f64, f64)> {
    let mut out: Vec<(String, f64, f64)> = agents()
        .iter()
        .map(|a| (a.name().to_string(), 0.0, 0.0))
        .collect();
    for run in 0..runs {
        for (i, mut agent) in agents().into_iter().enumerate() {
            let mut world = ChaCha8Rng::seed_from_u64(run);
            let mut rng = ChaCha8Rng::seed_from_u64(1000 * run + i as u64);
            let rewards: Vec<f64> = (0..30)
                .map(|ep| {
                    let c = Chain::random(&mut world, 4, 0);
                    episode(agent.as_mut(), &c, ep, 30, &mut rng).0
                })
                .collect();
            out[i].1 += rewards[25..].iter().sum::<f64>() / 5.0 / runs as f64;
            out[i].2 += agent.model_size() as f64 / runs as f64;
        }
    }
    out
}

#[test]
fn nn_beats_random_on_four_box_chains() {
    let r = experiment(3);
    eprintln!("{r:?}");
    assert_eq!(r[0].0, "random");
    assert_eq!(r[1].0, "nn");
    assert!(r[0].1 < 1.5, "random {r:?}");
    assert!(r[1].1 > 2.5, "nn {r:?}");
    assert_eq!(r[0].2, 0.0);
    // Unique experiences: far fewer than the steps taken, order of T10.
    assert!(r[1].2 > 30.0 && r[1].2 < 400.0, "{r:?}");
}

#[test]
fn agents_are_send_and_deterministic_across_threads() {
    let play = |seed: u64| {
        let mut agent: Box<dyn Agent> =
            Box::new(EpsilonGreedy::new(NnAgent::default(), Epsilon::default()));
        std::thread::spawn(move || {
            let mut world = ChaCha8Rng::seed_from_u64(seed);
            let mut rng = ChaCha8Rng::seed_from_u64(seed + 1);
            let log: Vec<usize> = (0..6)
                .map(|ep| {
                    episode(
                        agent.as_mut(),
                        &Chain::random(&mut world, 4, 0),
                        ep,
                        6,
                        &mut rng,
                    )
                    .1
                })
                .collect();
            (log, agent.model_size())
        })
        .join()
        .unwrap()
    };
    assert_eq!(play(3), play(3));
}

#[test]
fn positive_only_variant_learns_too() {
    let mut agent = EpsilonGreedy::new(
        NnAgent::new(NnConfig::default().with_positive_only(true)),
        Epsilon::default(),
    );
    let mut world = ChaCha8Rng::seed_from_u64(8);
    let mut rng = ChaCha8Rng::seed_from_u64(9);
    let rewards: Vec<f64> = (0..30)
        .map(|ep| {
            episode(
                &mut agent,
                &Chain::random(&mut world, 4, 0),
                ep,
                30,
                &mut rng,
            )
            .0
        })
        .collect();
    let last = rewards[20..].iter().sum::<f64>() / 10.0;
    assert!(last > 1.0, "{rewards:?}");
}
