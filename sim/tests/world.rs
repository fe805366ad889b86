//! Physics-free world description: generators, counts, actions, vocabulary, rewards.

use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use relkin_engine::io::{Syntax, write_symbols};
use relkin_sim::relational::Relational;
use relkin_sim::world::*;
use relkin_sim::{SimError, Simulator, symbolic::SymbolicSim};

/// The world's vocabulary as the libPRADA symbols file `relkin gen
/// --symbols-out` writes, with runs of spaces collapsed.
fn vocabulary(kind: WorldKind) -> String {
    let rel = Relational::new(kind).unwrap();
    let text = write_symbols(rel.vocab(), Syntax::LibPrada).unwrap();
    text.lines()
        .map(|l| l.split_whitespace().collect::<Vec<_>>().join(" "))
        .collect::<Vec<_>>()
        .join("\n")
}

/// The enumeration itself, not the formula of `CUPBOARD_COUNT`: the element
/// count grows by one exactly at 36, 36 + 36², …; the last index is a
/// cupboard of four elements and the next one is refused; indices round-trip.
#[test]
fn cupboard_count_is_1727604() {
    assert_eq!(CUPBOARD_COUNT, 1_727_604, "the paper's number");
    assert_eq!(FurnitureSpec::count(), CUPBOARD_COUNT);
    let len = |i: u64| FurnitureSpec::from_index(i).unwrap().elements().len();
    let mut first = 0u64;
    for k in 1..=4usize {
        assert_eq!(len(first), k, "first cupboard with {k} elements at {first}");
        if first > 0 {
            assert_eq!(len(first - 1), k - 1);
        }
        // Every ordered sequence of k element kinds once: ELEMENT_KINDS^k.
        first += (ELEMENT_KINDS as u64).pow(k as u32);
    }
    assert_eq!(first, CUPBOARD_COUNT);
    assert_eq!(len(CUPBOARD_COUNT - 1), 4);
    assert!(FurnitureSpec::from_index(CUPBOARD_COUNT).is_err());
    let mut rng = ChaCha8Rng::seed_from_u64(5);
    for _ in 0..2000 {
        let i = rand::RngExt::random_range(&mut rng, 0..CUPBOARD_COUNT);
        assert_eq!(FurnitureSpec::from_index(i).unwrap().index(), i);
    }
}

#[test]
fn element_kinds_are_a_bijection() {
    let mut seen = std::collections::HashSet::new();
    for i in 0..ELEMENT_KINDS {
        let e = Element::from_index(i).unwrap();
        assert_eq!(e.index(), Some(i));
        assert!(seen.insert(e));
    }
    assert_eq!(seen.len(), 36);
    let doors = seen
        .iter()
        .filter(|e| matches!(e.kind, ElementKind::Door { .. }))
        .count();
    assert_eq!(doors, 24);
    assert!(Element::from_index(36).is_err());
}

#[test]
fn cupboard_index_is_a_bijection() {
    // Every index of the two short blocks, and a strided sweep over all.
    let mut seen = std::collections::HashSet::new();
    for i in 0..(36 + 36 * 36) {
        let f = FurnitureSpec::from_index(i).unwrap();
        assert_eq!(f.index(), i);
        assert!(seen.insert(f));
    }
    for i in (0..CUPBOARD_COUNT).step_by(997) {
        let f = FurnitureSpec::from_index(i).unwrap();
        assert_eq!(f.index(), i, "index {i}");
        let expected_len = match i {
            0..36 => 1,
            36..1332 => 2,
            1332..47988 => 3,
            _ => 4,
        };
        assert_eq!(f.elements().len(), expected_len);
    }
    let last = FurnitureSpec::from_index(CUPBOARD_COUNT - 1).unwrap();
    assert_eq!(last.elements().len(), 4);
    assert!(matches!(
        FurnitureSpec::from_index(CUPBOARD_COUNT),
        Err(SimError::CupboardIndexOutOfRange { .. })
    ));
}

#[test]
fn sampling_modes_differ_as_expected() {
    let mut rng = ChaCha8Rng::seed_from_u64(1);
    let n = 4000;
    let four = (0..n)
        .filter(|_| {
            FurnitureSpec::random(&mut rng, Sampling::UniformOverSet)
                .elements()
                .len()
                == 4
        })
        .count();
    // 36^4 / 1727604 = 97.2 %.
    assert!((four as f64 / n as f64 - 0.972).abs() < 0.015, "{four}");
    let mut counts = [0usize; 5];
    for _ in 0..n {
        counts[FurnitureSpec::random(&mut rng, Sampling::UniformElementCount)
            .elements()
            .len()] += 1;
    }
    for k in 1..=4 {
        assert!(
            (counts[k] as f64 / n as f64 - 0.25).abs() < 0.03,
            "{counts:?}"
        );
    }
}

#[test]
fn chain_generator_follows_the_spec() {
    let mut rng = ChaCha8Rng::seed_from_u64(2);
    let mut ks = std::collections::HashSet::new();
    for _ in 0..500 {
        let n = 4 + (ks.len() % 7);
        let c = ChainSpec::random(n, &mut rng).unwrap();
        let k = c.prismatic_k();
        assert!((1..=n - 2).contains(&k));
        ks.insert((n, k));
        for (i, col) in c.colours().iter().enumerate() {
            let expect = if i + 1 == k {
                Colour::Yellow
            } else if i + 2 == k + 1 + 1 && i == k {
                Colour::Red
            } else {
                Colour::White
            };
            assert_eq!(*col, expect, "box {} of {c:?}", i + 1);
        }
        let w = World::new(&c.clone().into(), WorldOptions::default());
        let rev: Vec<_> = w
            .joints()
            .filter(|j| j.kind == JointKind::Revolute)
            .collect();
        assert_eq!(rev.len(), 1);
        assert_eq!(
            (rev[0].a, rev[0].b),
            (PartId(n as u32 - 2), PartId(n as u32 - 1))
        );
        let pri: Vec<_> = w
            .joints()
            .filter(|j| j.kind == JointKind::Prismatic)
            .collect();
        assert_eq!(
            (pri[0].a, pri[0].b),
            (PartId(k as u32 - 1), PartId(k as u32))
        );
        assert_eq!(pri[0].locked_until, Some(rev[0].id));
    }
    // 4-box chains: k in {1, 2}; both occur.
    assert!(ks.contains(&(4, 1)) && ks.contains(&(4, 2)));
    assert!(matches!(
        ChainSpec::random(2, &mut rng),
        Err(SimError::ChainTooShort(2))
    ));
    assert!(ChainSpec::with_default_colours(vec![Size::Big; 5], 4).is_err());
    assert!(ChainSpec::new(vec![Colour::Blue; 4], vec![Size::Big; 4], 1).is_err());
}

#[test]
fn object_names_are_decimal_from_10() {
    let mut rng = ChaCha8Rng::seed_from_u64(3);
    let f = FurnitureSpec::random(&mut rng, Sampling::UniformOverSet);
    let w = World::new(&f.into(), WorldOptions::default());
    for (i, p) in w.parts().iter().enumerate() {
        assert_eq!(p.name, (10 + i).to_string());
        assert_eq!(w.part_by_name(&p.name).unwrap(), p.id);
    }
    assert!(w.part_by_name("9").is_err());
}

#[test]
fn action_counts() {
    for n in 3..=12 {
        let c = ChainSpec::with_default_colours(vec![Size::Small; n], 1).unwrap();
        let w = World::new(&c.clone().into(), WorldOptions::default());
        assert_eq!(w.legal_actions().len(), 6 * n + 12 * (n - 1), "n = {n}");
        let all = World::new(&c.into(), WorldOptions::default().with_all_pairs(true));
        assert_eq!(all.legal_actions().len(), 6 * n + 6 * n * (n - 1));
    }
    assert_eq!(
        World::new(
            &ChainSpec::with_default_colours(vec![Size::Big; 4], 2)
                .unwrap()
                .into(),
            WorldOptions::default()
        )
        .legal_actions()
        .len(),
        60
    );
    let mut rng = ChaCha8Rng::seed_from_u64(4);
    for _ in 0..50 {
        let f = FurnitureSpec::random(&mut rng, Sampling::UniformElementCount);
        let k = f.elements().len();
        let q = f
            .elements()
            .iter()
            .filter(|e| {
                matches!(
                    e.kind,
                    ElementKind::Door {
                        mechanism: DoorMechanism::KnobKey,
                        ..
                    }
                )
            })
            .count();
        let w = World::new(&f.into(), WorldOptions::default());
        assert_eq!(
            w.legal_actions().len(),
            6 * (1 + 2 * k + q) + 12 * (2 * k + q)
        );
        let mut v = w.legal_actions();
        v.sort();
        v.dedup();
        assert_eq!(v.len(), w.legal_actions().len(), "duplicates");
    }
}

#[test]
fn actions_validate_and_round_trip_as_literals() {
    let c = ChainSpec::with_default_colours(vec![Size::Middle; 4], 2).unwrap();
    let w = World::new(&c.into(), WorldOptions::default());
    for a in w.legal_actions() {
        let (name, args) = w.action_literal(&a).unwrap();
        assert_eq!(w.parse_action(&name, &args).unwrap(), a);
    }
    let (name, args) = w
        .action_literal(
            &Action::binary(ActionKind::PushPerpendicularForward, PartId(3), PartId(2)).unwrap(),
        )
        .unwrap();
    assert_eq!(
        (name.as_str(), args),
        (
            "pushPerpendicularForward",
            vec!["13".to_string(), "12".to_string()]
        )
    );
    // Not attached → illegal unless all_pairs.
    let far = Action::binary(ActionKind::PushTowards, PartId(0), PartId(3)).unwrap();
    assert!(matches!(w.validate(&far), Err(SimError::IllegalAction(_))));
    assert!(matches!(
        w.validate(&Action::unary(ActionKind::PushUp, PartId(9)).unwrap()),
        Err(SimError::UnknownPart(_))
    ));
    assert!(Action::unary(ActionKind::PullAway, PartId(0)).is_err());
    assert!(Action::binary(ActionKind::PushUp, PartId(0), PartId(1)).is_err());
    assert!(matches!(
        w.parse_action("jump", &[]),
        Err(SimError::UnknownAction(_))
    ));
    assert!(matches!(
        w.parse_action("pushUp", &["10".into(), "11".into()]),
        Err(SimError::Arity { .. })
    ));
    let mut sim = SymbolicSim::new(w.spec(), WorldOptions::default());
    assert!(sim.step(&far).is_err());
    assert_eq!(sim.belief().found_count(), 0);
}

#[test]
fn chain_vocabulary_is_a_libprada_symbols_file() {
    let v = vocabulary(WorldKind::Chain);
    let lines: Vec<&str> = v.lines().filter(|l| !l.starts_with('#')).collect();
    for l in &lines {
        let f: Vec<&str> = l.split_whitespace().collect();
        assert!(f.len() >= 4, "{l}");
        assert!(!f[0].chars().next().unwrap().is_uppercase());
        f[1].parse::<usize>().unwrap();
        assert!(
            [
                "action",
                "primitive",
                "conjunction",
                "transclosure",
                "count"
            ]
            .contains(&f[2]),
            "{l}"
        );
        assert!(["binary", "integers"].contains(&f[3]), "{l}");
    }
    let names: Vec<&str> = lines
        .iter()
        .map(|l| l.split_whitespace().next().unwrap())
        .collect();
    let mut uniq = names.clone();
    uniq.sort();
    uniq.dedup();
    assert_eq!(uniq.len(), names.len(), "duplicate symbols");
    assert_eq!(lines.iter().filter(|l| l.contains(" action ")).count(), 12);
    for must in [
        "pushUp 1 action binary",
        "rotateCounterClockwise 2 action binary",
        "right 2 primitive binary",
        "rightTC 2 transclosure binary <-- + right",
        "numLeft 1 count integers <-- Num Y rightTC(Y X)",
        "numRight 1 count integers <-- Num Y rightTC(X Y)",
        "leftMost 1 conjunction binary <-- numLeft(X)=0",
        "rightMost 1 conjunction binary <-- numRight(X)=0",
        "rightMostYellow 1 conjunction binary <-- rightMost(X) yellow(X)",
        "yellowBig 1 conjunction binary <-- yellow(X) big(X)",
        "leftMostSmall 1 conjunction binary <-- leftMost(X) small(X)",
        "isPrismatic 1 primitive binary",
        "revolute 2 primitive binary",
    ] {
        assert!(lines.contains(&must), "missing {must:?}");
    }
    assert_eq!(
        lines.iter().filter(|l| l.contains(" conjunction ")).count(),
        2 + 21
    );
}

#[test]
fn furniture_vocabulary_is_table_one() {
    let v = vocabulary(WorldKind::Furniture);
    for s in [
        "frame",
        "plane",
        "handle",
        "knob",
        "key",
        "keyAttached",
        "singleAttached",
        "doubleAttached",
        "vertical",
        "horizontal",
        "black",
        "red",
        "blue",
        "green",
        "isPrismatic",
        "isRevolute",
    ] {
        assert!(
            v.lines().any(|l| l == format!("{s} 1 primitive binary")),
            "{s}"
        );
    }
    for s in ["attached", "rigid", "prismatic", "revolute"] {
        assert!(
            v.lines().any(|l| l == format!("{s} 2 primitive binary")),
            "{s}"
        );
    }
    assert!(!v.contains("yellow"));
}

#[test]
fn primitive_literals_of_a_cupboard() {
    let f = FurnitureSpec::new(vec![Element {
        kind: ElementKind::Door {
            hinge: HingeSide::Left,
            mechanism: DoorMechanism::KnobKey,
        },
        colour: Colour::Green,
    }])
    .unwrap();
    let mut sim = SymbolicSim::new(&f.into(), WorldOptions::default());
    let lit = |p: &str, a: &[&str]| {
        (
            p.to_string(),
            a.iter().map(|s| s.to_string()).collect::<Vec<_>>(),
        )
    };
    let s = sim.primitive_literals();
    for l in [
        lit("frame", &["10"]),
        lit("plane", &["11"]),
        lit("green", &["11"]),
        lit("keyAttached", &["11"]),
        lit("handle", &["12"]),
        lit("knob", &["12"]),
        lit("singleAttached", &["12"]),
        lit("key", &["13"]),
        lit("attached", &["11", "10"]),
        lit("attached", &["10", "11"]),
        lit("rigid", &["13", "11"]),
        lit("rigid", &["11", "13"]),
    ] {
        assert!(s.contains(&l), "missing {l:?}");
    }
    assert_eq!(s.iter().filter(|l| l.0 == "rigid").count(), 6);
    // Turn the key: rigid → revolute in both orders, markers on both parts.
    let out = sim
        .step(&Action::binary(ActionKind::RotateClockwise, PartId(3), PartId(1)).unwrap())
        .unwrap();
    assert_eq!(out.reward, 1.0);
    let s = sim.primitive_literals();
    assert!(
        s.contains(&lit("revolute", &["13", "11"])) && s.contains(&lit("revolute", &["11", "13"]))
    );
    assert!(!s.contains(&lit("rigid", &["13", "11"])));
    assert!(s.contains(&lit("isRevolute", &["13"])) && s.contains(&lit("isRevolute", &["11"])));
    assert!(!s.contains(&lit("isRevolute", &["12"])));
}

#[test]
fn chain_literals_have_direct_right_neighbours() {
    let c =
        ChainSpec::with_default_colours(vec![Size::Small, Size::Big, Size::Middle, Size::Small], 2)
            .unwrap();
    let w = World::new(&c.into(), WorldOptions::default());
    let s = w.primitive_literals(&Belief::new(&w));
    let rights: Vec<_> = s
        .iter()
        .filter(|l| l.0 == "right")
        .map(|l| l.1.clone())
        .collect();
    assert_eq!(
        rights,
        vec![vec!["10", "11"], vec!["11", "12"], vec!["12", "13"]]
    );
    assert!(s.contains(&("yellow".into(), vec!["11".into()])));
    assert!(s.contains(&("red".into(), vec!["12".into()])));
    assert!(s.contains(&("big".into(), vec!["11".into()])));
    assert_eq!(s.iter().filter(|l| l.0 == "white").count(), 2);
}

#[test]
fn rewards_and_episode_reward() {
    let c = ChainSpec::with_default_colours(vec![Size::Small; 4], 1).unwrap();
    let w = World::new(&c.clone().into(), WorldOptions::default());
    // Optimum: two actions, (1 + 1 + 5) / 2 = 3.5.
    assert_eq!(episode_reward(&[1.0, 1.0], &w), 3.5);
    // One wasted action: (−0.1 + 1 + 1 + 5) / 3.
    assert!((episode_reward(&[-0.1, 1.0, 1.0], &w) - 6.9 / 3.0).abs() < 1e-12);
    // Not finished: no bonus.
    assert!((episode_reward(&[-0.1, 1.0], &w) - 0.45).abs() < 1e-12);
    assert_eq!(episode_reward(&[], &w), 0.0);
    // bonus_in_experience: the last step carries the bonus, episode reward adds nothing.
    let opts = WorldOptions::default().with_bonus_in_experience(true);
    let mut sim = SymbolicSim::new(&c.into(), opts);
    let r1 = sim
        .step(&Action::unary(ActionKind::PushBackward, PartId(3)).unwrap())
        .unwrap();
    let r2 = sim
        .step(&Action::unary(ActionKind::PushLeft, PartId(1)).unwrap())
        .unwrap();
    assert_eq!((r1.reward, r2.reward, r2.done), (1.0, 6.0, true));
    assert_eq!(episode_reward(&[r1.reward, r2.reward], sim.world()), 3.5);
    // Furniture: no bonus, optimum 1.0.
    let f = FurnitureSpec::from_index(0).unwrap();
    let wf = World::new(&f.into(), WorldOptions::default());
    assert_eq!(episode_reward(&[1.0], &wf), 1.0);
}
