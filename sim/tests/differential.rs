//! Physics vs symbolic twin: the same action sequences give the same belief
//! states and rewards; runs are deterministic for a seed.

mod common;

use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use relkin_sim::Simulator;
use relkin_sim::physics::{Jitter, PhysicsConfig, PhysicsSim};
use relkin_sim::symbolic::SymbolicSim;
use relkin_sim::world::*;

fn random_object(rng: &mut ChaCha8Rng, i: u64) -> ObjectSpec {
    if i.is_multiple_of(2) {
        let n = rng.random_range(4..=10);
        ChainSpec::random(n, rng).unwrap().into()
    } else {
        let sampling = if i % 4 == 1 {
            Sampling::UniformOverSet
        } else {
            Sampling::UniformElementCount
        };
        FurnitureSpec::random(rng, sampling).into()
    }
}

/// Picks an action: with probability `p_move` one that the tables say moves a
/// joint now (if any), else uniform over the legal actions.
fn pick(sym: &SymbolicSim, rng: &mut ChaCha8Rng, p_move: f64) -> Action {
    let legal = sym.legal_actions();
    if rng.random_bool(p_move) {
        let moving: Vec<Action> = legal
            .iter()
            .copied()
            .filter(|a| sym.moved_joint(a).is_some())
            .collect();
        if !moving.is_empty() {
            return moving[rng.random_range(0..moving.len())];
        }
    }
    legal[rng.random_range(0..legal.len())]
}

fn compare(seed: u64, jitter: Option<Jitter>, steps: usize) -> (usize, usize) {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let object = random_object(&mut rng, seed);
    let config = PhysicsConfig::with_seed(seed).with_jitter(jitter);
    let mut phys = PhysicsSim::new(&object, config);
    let mut sym = SymbolicSim::new(&object, WorldOptions::default());
    let mut detections = 0;
    for t in 0..steps {
        let a = pick(&sym, &mut rng, 0.35);
        let s = sym.step(&a).unwrap();
        let p = phys.step(&a).unwrap();
        let what = format!(
            "seed {seed} step {t} {:?}: {}",
            object.kind(),
            common::lit(sym.world(), &a)
        );
        assert_eq!(p.reward, s.reward, "{what}: reward");
        assert_eq!(p.detected, s.detected, "{what}: detections");
        assert_eq!(p.done, s.done, "{what}: done");
        assert_eq!(phys.belief(), sym.belief(), "{what}: belief");
        assert_eq!(
            phys.primitive_literals(),
            sym.primitive_literals(),
            "{what}: literals"
        );
        detections += s.detected.len();
        if s.done {
            return (t + 1, detections);
        }
    }
    (steps, detections)
}

#[test]
fn random_sequences_agree_nominal_physics() {
    let mut total = 0;
    let mut found = 0;
    for seed in 0..40 {
        let (n, d) = compare(seed, None, 40);
        total += n;
        found += d;
    }
    // The sequences must actually exercise the joints.
    assert!(found >= 60, "only {found} detections in {total} steps");
}

#[test]
fn random_sequences_agree_jittered_physics() {
    let mut found = 0;
    for seed in 100..130 {
        found += compare(seed, Some(Jitter::default()), 40).1;
    }
    assert!(found >= 45, "only {found} detections");
}

#[test]
fn scripted_optimal_episodes_agree() {
    for n in [4, 7, 10] {
        for k in 1..=n - 2 {
            let spec: ObjectSpec = ChainSpec::with_default_colours(vec![Size::Middle; n], k)
                .unwrap()
                .into();
            let mut phys = PhysicsSim::new(&spec, PhysicsConfig::default());
            let mut sym = SymbolicSim::new(&spec, WorldOptions::default());
            let w = sym.world().clone();
            let jr = ConnId(n as u32 - 2);
            let jp = ConnId(k as u32 - 1);
            // Wrong order first: the prismatic is locked, then the right order.
            let script = [
                common::revealing(&w, jp)[0],
                common::revealing(&w, jr)[0],
                common::revealing(&w, jp)[1],
            ];
            let mut rewards = Vec::new();
            for a in script {
                let s = sym.step(&a).unwrap();
                let p = phys.step(&a).unwrap();
                // `moved` may differ: physics also sees an already-known joint
                // being dragged along (the end box swinging as its group slides).
                let what = format!("n={n} k={k} {}", common::lit(&w, &a));
                assert_eq!(
                    (p.reward, &p.detected, p.done),
                    (s.reward, &s.detected, s.done),
                    "{what}"
                );
                assert!(s.moved.iter().all(|c| p.moved.contains(c)), "{what}");
                rewards.push(p.reward);
            }
            assert_eq!(rewards, vec![-0.1, 1.0, 1.0]);
            assert!((episode_reward(&rewards, &w) - 6.9 / 3.0).abs() < 1e-12);
        }
    }
}

#[test]
fn same_seed_same_outcome_different_seed_different_poses() {
    let run = |seed: u64| {
        let mut rng = ChaCha8Rng::seed_from_u64(7);
        let object: ObjectSpec = FurnitureSpec::random(&mut rng, Sampling::UniformOverSet).into();
        let config = PhysicsConfig::with_seed(seed).with_jitter(Some(Jitter::default()));
        let mut phys = PhysicsSim::new(&object, config);
        let sym = SymbolicSim::new(&object, WorldOptions::default());
        let mut outs = Vec::new();
        for _ in 0..25 {
            let a = pick(&sym, &mut rng, 0.5);
            outs.push(phys.step(&a).unwrap());
        }
        (outs, phys.part_poses())
    };
    let (o1, p1) = run(11);
    let (o2, p2) = run(11);
    assert_eq!(o1, o2);
    assert_eq!(p1, p2, "poses must be bit-identical for the same seed");
    let (_, p3) = run(12);
    assert_ne!(p1, p3, "jitter must depend on the seed");
}

#[test]
fn simulators_run_in_parallel_threads() {
    let handles: Vec<_> = (0..2u64)
        .map(|s| {
            std::thread::spawn(move || {
                let mut rng = ChaCha8Rng::seed_from_u64(s);
                let spec: ObjectSpec = ChainSpec::random(5, &mut rng).unwrap().into();
                let mut sim: Box<dyn Simulator> =
                    Box::new(PhysicsSim::new(&spec, PhysicsConfig::with_seed(s)));
                let a = sim.legal_actions()[4];
                sim.step(&a).unwrap().reward
            })
        })
        .collect();
    for h in handles {
        assert_eq!(h.join().unwrap(), -0.1);
    }
}
