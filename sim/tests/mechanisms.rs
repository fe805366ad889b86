//! Every mechanism in the rapier worlds: the opening sequence reveals each
//! joint, locked joints stay shut, actions on the wrong part reveal nothing.

mod common;

use common::*;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use relkin_sim::Simulator;
use relkin_sim::physics::PhysicsSim;
use relkin_sim::world::*;

/// Applies every inert action in turn: nothing is detected and no joint moves
/// beyond the sensing threshold (measured on the joint coordinates).
fn assert_inert(sim: &mut PhysicsSim, what: &str) {
    let world = sim.world().clone();
    let start: Vec<Option<f64>> = world
        .connections()
        .iter()
        .map(|c| sim.joint_coordinate(c.id))
        .collect();
    let found_before = sim.belief().clone();
    for a in inert(&world) {
        let out = sim.step(&a).unwrap();
        assert!(
            out.detected.is_empty(),
            "{what}: {} detected {:?}",
            lit(&world, &a),
            out.detected
        );
        assert_eq!(out.reward, -0.1);
        let rec = sim.last_action().unwrap();
        for c in world.joints() {
            let m = rec.coords_max_change[c.id.index()].unwrap();
            assert!(
                m < sensing(c.kind),
                "{what}: {} moved joint {:?} by {m}",
                lit(&world, &a),
                c.id
            );
        }
    }
    assert_eq!(sim.belief(), &found_before);
    for c in world.joints() {
        let (s, e) = (
            start[c.id.index()].unwrap(),
            sim.joint_coordinate(c.id).unwrap(),
        );
        assert!(
            (e - s).abs() < sensing(c.kind),
            "{what}: joint {:?} drifted {s} → {e}",
            c.id
        );
    }
}

/// Every revealing action of a locked joint: the joint stays shut (< 5 mm, < 1°).
fn assert_locked(sim: &mut PhysicsSim, j: ConnId, what: &str) {
    let world = sim.world().clone();
    assert!(!sim.is_unlocked(j));
    let kind = world.connection(j).unwrap().kind;
    for a in revealing(&world, j) {
        let out = sim.step(&a).unwrap();
        assert!(
            out.detected.is_empty(),
            "{what}: locked joint revealed by {}",
            lit(&world, &a)
        );
        let m = sim.last_action().unwrap().coords_max_change[j.index()].unwrap();
        let tol = if kind == JointKind::Prismatic {
            0.005
        } else {
            1.0 * DEG
        };
        assert!(
            m < tol,
            "{what}: locked joint moved {m} under {}",
            lit(&world, &a)
        );
        // Every other pair stays put as well.
        for c in world.joints().filter(|c| c.id != j) {
            let m = sim.last_action().unwrap().coords_max_change[c.id.index()].unwrap();
            assert!(
                m < sensing(c.kind),
                "{what}: {} moved {:?} by {m}",
                lit(&world, &a),
                c.id
            );
        }
    }
}

fn assert_reveals(sim: &mut PhysicsSim, a: &Action, j: ConnId, what: &str) {
    let world = sim.world().clone();
    let c = world.connection(j).unwrap().clone();
    let out = sim.step(a).unwrap();
    assert_eq!(
        out.detected,
        vec![Detection {
            conn: j,
            kind: c.kind
        }],
        "{what}: {} should reveal {:?}",
        lit(&world, a),
        c
    );
    assert_eq!(out.reward, 1.0);
    let m = sim.last_action().unwrap().coords_max_change[j.index()].unwrap();
    assert!(m >= detection(c.kind), "{what}: travel {m} below detection");
}

#[test]
fn furniture_mechanisms_open_lock_and_ignore_wrong_parts() {
    for kind in all_element_kinds() {
        let spec = cupboard(&[kind]);
        let what = format!("{kind:?}");
        let mut sim = physics(&spec);
        let world = sim.world().clone();
        let pf = world.element_joint(Some(0)).unwrap();
        // Wrong parts first (also exercises locked doors under every inert action).
        assert_inert(&mut sim, &what);
        // Locked doors stay shut under their opening actions.
        let unlocker = world.connection(pf).unwrap().locked_until;
        if unlocker.is_some() {
            assert_locked(&mut sim, pf, &what);
        }
        // The opening sequence: unlocker first, then the door/drawer.
        if let Some(u) = unlocker {
            let a = revealing(&world, u)[0];
            assert_reveals(&mut sim, &a, u, &what);
            assert!(sim.is_unlocked(pf));
        }
        let a = revealing(&world, pf)[0];
        assert_reveals(&mut sim, &a, pf, &what);
        assert!(sim.done());
        // Every individual revealing action works from the unlocked state.
        for a in revealing(&world, pf) {
            let mut s = physics(&spec);
            if let Some(u) = unlocker {
                let ua = revealing(&world, u);
                for b in &ua {
                    // Every unlocking action (both key directions) works too.
                    let mut t = physics(&spec);
                    assert_reveals(&mut t, b, u, &what);
                }
                s.step(&ua[0]).unwrap();
            }
            assert_reveals(&mut s, &a, pf, &what);
        }
    }
}

#[test]
fn four_element_cupboard_elements_are_independent() {
    let kinds = [
        ElementKind::Door {
            hinge: HingeSide::Right,
            mechanism: DoorMechanism::Lever,
        },
        ElementKind::Drawer {
            handle: DrawerHandle::VerticalBar,
        },
        ElementKind::Door {
            hinge: HingeSide::Left,
            mechanism: DoorMechanism::KnobKey,
        },
        ElementKind::Door {
            hinge: HingeSide::Left,
            mechanism: DoorMechanism::Knob,
        },
    ];
    let spec = cupboard(&kinds);
    let mut sim = physics(&spec);
    let world = sim.world().clone();
    assert_inert(&mut sim, "4 elements");
    let mut rewards = Vec::new();
    for e in 0..4u32 {
        let pf = world.element_joint(Some(e)).unwrap();
        if let Some(u) = world.connection(pf).unwrap().locked_until {
            rewards.push(sim.step(&revealing(&world, u)[0]).unwrap().reward);
        }
        rewards.push(sim.step(&revealing(&world, pf)[0]).unwrap().reward);
    }
    assert_eq!(rewards, vec![1.0; 6]);
    assert!(sim.done());
    assert_eq!(episode_reward(&rewards, &world), 1.0);
}

fn chain(n: usize, k: usize, seed: u64) -> ObjectSpec {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let sizes = (0..n)
        .map(|_| Size::ALL[rand::RngExt::random_range(&mut rng, 0..3)])
        .collect();
    ChainSpec::with_default_colours(sizes, k).unwrap().into()
}

#[test]
fn chains_4_to_10_reveal_revolute_then_prismatic() {
    for n in 4..=10 {
        for k in [1, (n - 1) / 2, n - 2] {
            let spec = chain(n, k, (n * 100 + k) as u64);
            let what = format!("n={n} k={k}");
            let mut sim = physics(&spec);
            let world = sim.world().clone();
            let jr = ConnId(n as u32 - 2);
            let jp = ConnId(k as u32 - 1);
            assert_inert(&mut sim, &what);
            assert_locked(&mut sim, jp, &what);
            let rev = revealing(&world, jr);
            assert_eq!(rev.len(), 2 + 4, "{what}: J_R revealing actions");
            // Each revealing action of J_R, from rest.
            for a in &rev {
                let mut s = physics(&spec);
                assert_reveals(&mut s, a, jr, &what);
                assert!(
                    s.is_unlocked(jp),
                    "{what}: J_P not unlocked by {}",
                    lit(&world, a)
                );
            }
            // Then each revealing action of J_P.
            let pri = revealing(&world, jp);
            let degree = |i: usize| if i == 1 || i == n { 1 } else { 2 };
            assert_eq!(
                pri.len(),
                4 + 2 * (degree(k) + degree(k + 1)),
                "{what}: J_P revealing actions"
            );
            for a in &pri {
                let mut s = physics(&spec);
                s.step(&rev[0]).unwrap();
                assert_reveals(&mut s, a, jp, &what);
                assert!(s.done());
            }
            // The optimal episode.
            let r1 = sim.step(&rev[0]).unwrap().reward;
            let r2 = sim.step(&pri[0]).unwrap().reward;
            assert_eq!(episode_reward(&[r1, r2], &world), 3.5, "{what}");
        }
    }
}
