//! The agents through their public API only, on hand-made relational 4-box
//! chains (experiments.md §2, with the 21 pair conjunctions) and the §2.3
//! mechanism, independent of the simulator.
//!
//! `cargo test -p relkin-sim --release --test agents -- --ignored --nocapture`
//! prints the NN timing figures.

use rand::{Rng, RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use relkin_engine::{Fact, GroundAtom, ObjectId, Range, State, SymbolKind, Vocabulary};
use relkin_sim::agent::fixtures::{BINARY, Chain, UNARY, run_episode};
use relkin_sim::agent::{
    Agent, Choice, Epsilon, EpsilonGreedy, NnAgent, NnConfig, RandomAgent, Transition,
};
use std::time::Instant;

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
        NnAgent::new(NnConfig {
            positive_only: true,
            ..NnConfig::default()
        }),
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

/// CPU seconds of this thread (user + system, from /proc; 10 ms ticks), so
/// that timings are not inflated by other processes on a loaded machine.
fn thread_cpu() -> Option<f64> {
    let stat = std::fs::read_to_string("/proc/thread-self/stat").ok()?;
    let rest = &stat[stat.rfind(')')? + 2..];
    let f: Vec<&str> = rest.split_whitespace().collect();
    let ticks: f64 = f.get(11)?.parse::<f64>().ok()? + f.get(12)?.parse::<f64>().ok()?;
    Some(ticks / 100.0)
}

/// Timing: greedy choices with ≈ 200 stored unique experiences on 4-box
/// chains (60 actions).
#[test]
#[ignore]
fn nn_timing() {
    let mut rng = ChaCha8Rng::seed_from_u64(1);
    let mut world = ChaCha8Rng::seed_from_u64(2);
    for target in [50, 100, 200, 400] {
        let mut nn = NnAgent::default();
        let mut random = RandomAgent::new();
        // Fill the memory with random-policy experiences.
        let mut learn_s = 0.0;
        let mut steps = 0;
        while nn.model_size() < target {
            let c = Chain::random(&mut world, 4, 0);
            let (mut joints, mut state) = ((false, false), c.state(false, false));
            while joints != (true, true) && nn.model_size() < target {
                let ctx = c.choice(&state, 0, 1);
                let a = &c.actions[random.choose(&ctx, &mut rng)];
                let (next, reward) = c.step(joints, a);
                let post = c.state(next.0, next.1);
                learn_s += nn
                    .learn(&Transition {
                        vocab: &c.vocab,
                        pre: state.view(),
                        action: a,
                        post: post.view(),
                        reward,
                        episode: 0,
                    })
                    .seconds;
                steps += 1;
                (joints, state) = (next, post);
            }
        }
        // Greedy choices in fresh states (cache misses).
        let queries: Vec<(Chain, State)> = (0..200)
            .map(|i| {
                let c = Chain::random(&mut world, 4, 100);
                let s = c.state(i % 2 == 1, false);
                (c, s)
            })
            .collect();
        let before = nn.stats();
        let passes = 20;
        let (t0, c0) = (Instant::now(), thread_cpu());
        for _ in 0..passes {
            for (c, s) in &queries {
                let ctx = c.choice(s, 0, 1);
                std::hint::black_box(nn.choose(&ctx, &mut rng));
            }
        }
        let n = (passes * queries.len()) as f64;
        let miss = t0.elapsed().as_secs_f64() / n;
        let miss_cpu = thread_cpu().zip(c0).map_or(f64::NAN, |(b, a)| (b - a) / n);
        let after = nn.stats();
        // Same state again (cache hit, nothing new stored).
        let (c, s) = &queries[0];
        let ctx = c.choice(s, 0, 1);
        let t1 = Instant::now();
        for _ in 0..200 {
            std::hint::black_box(nn.choose(&ctx, &mut rng));
        }
        let hit = t1.elapsed().as_secs_f64() / 200.0;
        let q = n;
        eprintln!(
            "memory {:4} (from {steps} steps, learn {:.1} µs/step): greedy choice {:7.1} µs \
             wall, {:7.1} µs cpu (cache miss), {:5.1} µs (same state); per choice {:.0} \
             matches scored, {:.0} pruned by bound, {:.0} search nodes",
            nn.model_size(),
            learn_s / steps as f64 * 1e6,
            miss * 1e6,
            miss_cpu * 1e6,
            hit * 1e6,
            (after.matches - before.matches) as f64 / q,
            (after.pruned - before.pruned) as f64 / q,
            (after.search_nodes - before.search_nodes) as f64 / q,
        );
    }
}

/// A cupboard in the furniture vocabulary (experiments.md §3.2): frame,
/// per element a plane (colour, maybe `keyAttached`), a handle (knob, lever
/// or bar) and maybe a key; `attached` and `rigid` on H–P, K–P, P–F.
struct Cupboard {
    vocab: Vocabulary,
    facts: Vec<Fact>,
    attached: Vec<(ObjectId, ObjectId)>,
    actions: Vec<GroundAtom>,
}

impl Cupboard {
    fn random(rng: &mut dyn Rng, elements: usize, base: u32) -> Cupboard {
        let mut vocab = Vocabulary::new();
        let p = SymbolKind::Primitive;
        let unary = [
            "frame",
            "plane",
            "handle",
            "key",
            "knob",
            "singleAttached",
            "doubleAttached",
            "horizontal",
            "vertical",
            "keyAttached",
            "black",
            "red",
            "blue",
            "green",
            "isPrismatic",
            "isRevolute",
        ];
        for u in unary {
            vocab.declare(u, 1, p, Range::Binary).unwrap();
        }
        for b in ["attached", "rigid", "prismatic", "revolute"] {
            vocab.declare(b, 2, p, Range::Binary).unwrap();
        }
        for a in UNARY {
            vocab
                .declare(a, 1, SymbolKind::Action, Range::Binary)
                .unwrap();
        }
        for a in BINARY {
            vocab
                .declare(a, 2, SymbolKind::Action, Range::Binary)
                .unwrap();
        }
        let mut next = base;
        let mut obj = |vocab: &mut Vocabulary| {
            while vocab.num_objects() <= next as usize {
                let n = vocab.num_objects();
                vocab.intern_object(&format!("o{n}"));
            }
            next += 1;
            ObjectId(next - 1)
        };
        let s = |v: &Vocabulary, n: &str| v.lookup(n).unwrap();
        let frame = obj(&mut vocab);
        let mut facts = vec![Fact::pred(s(&vocab, "frame"), [frame])];
        let mut attached = Vec::new();
        let mut objects = vec![frame];
        for _ in 0..elements {
            let (plane, handle) = (obj(&mut vocab), obj(&mut vocab));
            objects.extend([plane, handle]);
            let colour = ["black", "red", "blue", "green"][rng.random_range(0..4)];
            facts.push(Fact::pred(s(&vocab, "plane"), [plane]));
            facts.push(Fact::pred(s(&vocab, colour), [plane]));
            facts.push(Fact::pred(s(&vocab, "handle"), [handle]));
            let labels: &[&str] = match rng.random_range(0..5) {
                0 | 1 => &["knob", "singleAttached"],
                2 => &["singleAttached", "horizontal"],
                3 => &["doubleAttached", "vertical"],
                _ => &["doubleAttached", "horizontal"],
            };
            for l in labels {
                facts.push(Fact::pred(s(&vocab, l), [handle]));
            }
            attached.push((handle, plane));
            attached.push((plane, frame));
            if labels[0] == "knob" && rng.random_bool(0.5) {
                let key = obj(&mut vocab);
                objects.push(key);
                facts.push(Fact::pred(s(&vocab, "key"), [key]));
                facts.push(Fact::pred(s(&vocab, "keyAttached"), [plane]));
                attached.push((key, plane));
            }
        }
        for &(a, b) in &attached {
            for r in ["attached", "rigid"] {
                facts.push(Fact::pred(s(&vocab, r), [a, b]));
                facts.push(Fact::pred(s(&vocab, r), [b, a]));
            }
        }
        let mut actions = Vec::new();
        for a in UNARY {
            actions.extend(objects.iter().map(|&o| GroundAtom::new(s(&vocab, a), [o])));
        }
        for a in BINARY {
            for &(x, y) in &attached {
                actions.push(GroundAtom::new(s(&vocab, a), [x, y]));
                actions.push(GroundAtom::new(s(&vocab, a), [y, x]));
            }
        }
        Cupboard {
            vocab,
            facts,
            attached,
            actions,
        }
    }

    /// A made-up step: a binary action on an attached pair opens it as a
    /// revolute joint with probability 0.1 (timing only).
    fn step(&self, facts: &[Fact], a: &GroundAtom, rng: &mut dyn Rng) -> (Vec<Fact>, f64) {
        let mut post = facts.to_vec();
        let s = |n: &str| self.vocab.lookup(n).unwrap();
        if a.args.len() == 2 && rng.random_bool(0.1) {
            let (x, y) = (a.args[0], a.args[1]);
            if !post.contains(&Fact::pred(s("revolute"), [x, y])) {
                post.retain(|f| {
                    f.atom.symbol != s("rigid") || !f.atom.args.iter().all(|o| [x, y].contains(o))
                });
                for (u, v) in [(x, y), (y, x)] {
                    post.push(Fact::pred(s("revolute"), [u, v]));
                }
                post.push(Fact::pred(s("isRevolute"), [x]));
                post.push(Fact::pred(s("isRevolute"), [y]));
                return (post, 1.0);
            }
        }
        (post, -0.1)
    }
}

/// Timing in the furniture vocabulary: four-element cupboards (≈ 180
/// actions), ≈ 570 stored experiences (the paper's T12).
#[test]
#[ignore]
fn nn_timing_furniture() {
    let mut rng = ChaCha8Rng::seed_from_u64(1);
    let mut world = ChaCha8Rng::seed_from_u64(2);
    for tree_dp in [true, false] {
        let mut nn = NnAgent::new(NnConfig {
            tree_dp,
            ..NnConfig::default()
        });
        let mut random = RandomAgent::new();
        let mut steps = 0;
        while nn.model_size() < 570 {
            let c = Cupboard::random(&mut world, 4, 0);
            let mut facts = c.facts.clone();
            for _ in 0..60 {
                let state = State::new(facts.clone()).unwrap();
                let ctx = Choice {
                    vocab: &c.vocab,
                    state: state.view(),
                    actions: &c.actions,
                    episode: 0,
                    episodes: 1,
                };
                let a = &c.actions[random.choose(&ctx, &mut rng)];
                let (post, reward) = c.step(&facts, a, &mut world);
                let post_state = State::new(post.clone()).unwrap();
                nn.learn(&Transition {
                    vocab: &c.vocab,
                    pre: state.view(),
                    action: a,
                    post: post_state.view(),
                    reward,
                    episode: 0,
                });
                steps += 1;
                facts = post;
            }
        }
        let queries: Vec<Cupboard> = (0..if tree_dp { 100 } else { 20 })
            .map(|_| Cupboard::random(&mut world, 4, 50))
            .collect();
        let before = nn.stats();
        let (t0, c0) = (Instant::now(), thread_cpu());
        for c in &queries {
            let state = State::new(c.facts.clone()).unwrap();
            let ctx = Choice {
                vocab: &c.vocab,
                state: state.view(),
                actions: &c.actions,
                episode: 0,
                episodes: 1,
            };
            std::hint::black_box(nn.choose(&ctx, &mut rng));
        }
        let per = t0.elapsed().as_secs_f64() / queries.len() as f64;
        let per_cpu = thread_cpu()
            .zip(c0)
            .map_or(f64::NAN, |(b, a)| (b - a) / queries.len() as f64);
        let after = nn.stats();
        let q = queries.len() as f64;
        eprintln!(
            "furniture (tree DP {tree_dp}): memory {} (from {steps} steps), {:.0} actions: greedy choice {:.1} ms wall, \
         {:.1} ms cpu; per choice {:.0} matches, {:.0} pruned, {:.0} search nodes; {:.1} objects",
            nn.model_size(),
            queries.iter().map(|c| c.actions.len()).sum::<usize>() as f64 / q,
            per * 1e3,
            per_cpu * 1e3,
            (after.matches - before.matches) as f64 / q,
            (after.pruned - before.pruned) as f64 / q,
            (after.search_nodes - before.search_nodes) as f64 / q,
            queries.iter().map(|c| c.attached.len() + 1).sum::<usize>() as f64 / q,
        );
    }
}
