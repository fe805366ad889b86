//! The typed bridge to the engine against a name-by-name lookup of the
//! world's string literals: the same facts, and actions that round-trip.

use rand::seq::IndexedRandom;
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use relkin_engine::Fact;
use relkin_sim::relational::Relational;
use relkin_sim::symbolic::SymbolicSim;
use relkin_sim::world::*;
use relkin_sim::{Simulator, world::vocab::Literal};

/// The facts of string literals, looked up by name in the vocabulary.
fn by_name(rel: &Relational, lits: &[Literal]) -> Vec<Fact> {
    let v = rel.vocab();
    let mut facts: Vec<Fact> = lits
        .iter()
        .map(|(p, args)| {
            let s = v.lookup(p).unwrap_or_else(|| panic!("no symbol {p}"));
            Fact::pred(s, args.iter().map(|a| v.lookup_object(a).unwrap()))
        })
        .collect();
    facts.sort();
    facts
}

fn object(kind: WorldKind, rng: &mut ChaCha8Rng) -> ObjectSpec {
    match kind {
        WorldKind::Chain => ChainSpec::random(rng.random_range(3..=10), rng)
            .unwrap()
            .into(),
        WorldKind::Furniture => FurnitureSpec::random(rng, Sampling::UniformOverSet).into(),
    }
}

#[test]
fn typed_facts_equal_the_named_literals_and_actions_round_trip() {
    let mut rng = ChaCha8Rng::seed_from_u64(11);
    for kind in [WorldKind::Chain, WorldKind::Furniture] {
        let rel = Relational::new(kind).unwrap();
        let (mut states, mut actions) = (0, 0);
        for _ in 0..20 {
            let mut sim = SymbolicSim::new(&object(kind, &mut rng), WorldOptions::default());
            for _ in 0..15 {
                let mut typed = rel.observe_facts(&sim).unwrap();
                typed.sort();
                assert_eq!(typed, by_name(&rel, &sim.primitive_literals()));
                states += 1;
                let legal = sim.legal_actions();
                for a in &legal {
                    let g = rel.action(a).unwrap();
                    let (name, args) = sim.world().action_literal(a).unwrap();
                    assert_eq!(rel.vocab().symbol(g.symbol).name, name);
                    let names: Vec<&str> =
                        g.args.iter().map(|&o| rel.vocab().object_name(o)).collect();
                    assert_eq!(names, args);
                    assert_eq!(rel.parse_action(sim.world(), &g).unwrap(), *a);
                    actions += 1;
                }
                let a = *legal.choose(&mut rng).unwrap();
                sim.step(&a).unwrap();
                if sim.done() {
                    break;
                }
            }
        }
        assert!(
            states > 100 && actions > 1000,
            "{states} states, {actions} actions"
        );
    }
}

#[test]
fn actions_beyond_the_world_are_refused() {
    let rel = Relational::new(WorldKind::Chain).unwrap();
    let c = ChainSpec::with_default_colours(vec![Size::Small; 4], 1).unwrap();
    let w = World::new(&c.into(), WorldOptions::default());
    // Box 7 does not exist in a 4-box chain.
    let far = Action::unary(ActionKind::PushLeft, PartId(7)).unwrap();
    let g = rel.action(&far).unwrap();
    assert!(rel.parse_action(&w, &g).is_err());
    // A furniture predicate has no chain symbol.
    assert!(rel.symbol(Pred::Attached).is_none());
    assert!(rel.symbol(Pred::Right).is_some());
}

/// `joint_goal`: the goal literal holds exactly once the joint is believed,
/// for every joint of chains and cupboards; rigid connections have none.
#[test]
fn joint_goals_hold_exactly_when_the_joint_is_found() {
    use relkin_engine::io::Goal;
    let mut rng = ChaCha8Rng::seed_from_u64(5);
    for kind in [WorldKind::Chain, WorldKind::Furniture] {
        let rel = Relational::new(kind).unwrap();
        for _ in 0..10 {
            let mut sim = SymbolicSim::new(&object(kind, &mut rng), WorldOptions::default());
            let world = sim.world().clone();
            for c in world.connections() {
                let goal = rel.joint_goal(&world, c.id);
                if c.kind == JointKind::Rigid {
                    assert!(goal.is_err(), "{c:?}");
                    continue;
                }
                let Ok(Goal::Literal(l)) = goal else {
                    panic!("{goal:?}")
                };
                let a = l.atom().unwrap();
                assert_eq!(rel.vocab().symbol(a.symbol).name, c.kind.name());
            }
            let holds = |sim: &SymbolicSim, c: &Connection| {
                let Ok(Goal::Literal(l)) = rel.joint_goal(&world, c.id) else {
                    unreachable!()
                };
                let a = l.atom().unwrap();
                let args: Vec<_> = a.args.iter().map(|t| t.as_obj().unwrap()).collect();
                rel.observe(sim).unwrap().view().contains(a.symbol, &args)
            };
            for _ in 0..40 {
                for c in world.joints() {
                    assert_eq!(holds(&sim, c), sim.belief().joint(c.id) == c.kind, "{c:?}");
                }
                let a = *sim.legal_actions().choose(&mut rng).unwrap();
                sim.step(&a).unwrap();
            }
        }
    }
}
