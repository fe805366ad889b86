//! Perception agrees with the joints' true coordinates in ≥ 99 % of 200
//! jittered trials per world (force ±20 %, direction ±0.1 per component,
//! density ±10 %, initial position ±2 mm; seeded).

mod common;

use common::*;
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use relkin_sim::Simulator;
use relkin_sim::physics::{Jitter, PhysicsConfig, PhysicsSim};
use relkin_sim::symbolic::SymbolicSim;
use relkin_sim::world::*;

#[derive(Default, Debug)]
struct Tally {
    trials: usize,
    agree: usize,
    revealed: usize,
    still: usize,
    band: usize,
}

/// One trial: a random object, a short random prefix (to reach unlocked and
/// open states), then the test action; every joint's perceived motion is
/// checked against its true coordinate change.
fn trial(world_kind: WorldKind, seed: u64, tally: &mut Tally) {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let object: ObjectSpec = match world_kind {
        WorldKind::Chain => ChainSpec::random(rng.random_range(4..=10), &mut rng)
            .unwrap()
            .into(),
        WorldKind::Furniture => {
            FurnitureSpec::random(&mut rng, Sampling::UniformElementCount).into()
        }
    };
    let config = PhysicsConfig::with_seed(seed).with_jitter(Some(Jitter::default()));
    let mut phys = PhysicsSim::new(&object, config);
    let mut sym = SymbolicSim::new(&object, WorldOptions::default());
    let prefix = rng.random_range(0..3);
    let pick = |sym: &SymbolicSim, rng: &mut ChaCha8Rng, p: f64| {
        let legal = sym.legal_actions();
        let moving: Vec<Action> = legal
            .iter()
            .copied()
            .filter(|a| sym.moved_joint(a).is_some())
            .collect();
        if !moving.is_empty() && rng.random_bool(p) {
            moving[rng.random_range(0..moving.len())]
        } else {
            legal[rng.random_range(0..legal.len())]
        }
    };
    for _ in 0..prefix {
        let a = pick(&sym, &mut rng, 0.8);
        sym.step(&a).unwrap();
        phys.step(&a).unwrap();
    }
    let a = pick(&sym, &mut rng, 0.5);
    phys.step(&a).unwrap();
    let rec = phys.last_action().unwrap();
    let cfg = phys.config().perception;
    let detected = rec.perception.detections(&cfg);
    let world = phys.world();
    let mut ok = true;
    for c in world.connections() {
        let det = detected.iter().find(|d| d.conn == c.id).map(|d| d.kind);
        match rec.coords_max_change[c.id.index()] {
            None => ok &= det.is_none(), // rigid: never a joint
            Some(m) if m >= detection(c.kind) => {
                tally.revealed += 1;
                ok &= det == Some(c.kind);
            }
            Some(m) if m < sensing(c.kind) => {
                tally.still += 1;
                ok &= det.is_none();
            }
            Some(_) => {
                tally.band += 1;
                ok &= det.is_none_or(|k| k == c.kind);
            }
        }
    }
    if !ok {
        eprintln!(
            "disagreement: seed {seed} {} {:?} {:?}",
            lit(world, &a),
            detected,
            rec.coords_max_change
        );
    }
    tally.trials += 1;
    tally.agree += usize::from(ok);
}

fn run(kind: WorldKind, base: u64) {
    let mut t = Tally::default();
    for i in 0..200 {
        trial(kind, base + i, &mut t);
    }
    eprintln!("{kind:?}: {t:?}");
    assert_eq!(t.trials, 200);
    assert!(t.agree * 100 >= 99 * t.trials, "{kind:?}: {t:?}");
    // The trials must contain real detections and real non-motions.
    assert!(t.revealed >= 60, "{t:?}");
    assert!(t.still >= 200, "{t:?}");
}

#[test]
fn chain_perception_agrees_with_joint_coordinates() {
    run(WorldKind::Chain, 1000);
}

#[test]
fn furniture_perception_agrees_with_joint_coordinates() {
    run(WorldKind::Furniture, 5000);
}
