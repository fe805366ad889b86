//! One action in the rapier worlds: a 10-box chain and a 4-element cupboard.
//! Target: ≥ 150 actions/s per core.

use std::hint::black_box;

use criterion::{BatchSize, Criterion, criterion_group, criterion_main};
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use relkin_sim::Simulator;
use relkin_sim::physics::{PhysicsConfig, PhysicsSim};
use relkin_sim::world::*;

fn chain10() -> ObjectSpec {
    ChainSpec::with_default_colours(vec![Size::Big; 10], 4)
        .unwrap()
        .into()
}

fn cupboard4() -> ObjectSpec {
    let e = |kind, colour| Element { kind, colour };
    FurnitureSpec::new(vec![
        e(
            ElementKind::Door {
                hinge: HingeSide::Left,
                mechanism: DoorMechanism::Lever,
            },
            Colour::Red,
        ),
        e(
            ElementKind::Door {
                hinge: HingeSide::Right,
                mechanism: DoorMechanism::KnobKey,
            },
            Colour::Blue,
        ),
        e(
            ElementKind::Drawer {
                handle: DrawerHandle::HorizontalBar,
            },
            Colour::Green,
        ),
        e(
            ElementKind::Door {
                hinge: HingeSide::Right,
                mechanism: DoorMechanism::Knob,
            },
            Colour::Black,
        ),
    ])
    .unwrap()
    .into()
}

fn one_action(
    c: &mut Criterion,
    name: &str,
    spec: ObjectSpec,
    prefix: Vec<Action>,
    action: Action,
) {
    c.bench_function(name, |b| {
        b.iter_batched(
            || {
                let mut sim = PhysicsSim::new(&spec, PhysicsConfig::default());
                for a in &prefix {
                    sim.step(a).unwrap();
                }
                sim
            },
            |mut sim| black_box(sim.step(&action).unwrap()),
            BatchSize::SmallInput,
        )
    });
}

fn benches(c: &mut Criterion) {
    let u = |k, x| Action::unary(k, PartId(x)).unwrap();
    let b = |k, x, y| Action::binary(k, PartId(x), PartId(y)).unwrap();
    // Chain: swing the end box (revolute), then slide the unlocked prismatic.
    one_action(
        c,
        "chain10/revolute pushForward(L10)",
        chain10(),
        vec![],
        u(ActionKind::PushForward, 9),
    );
    one_action(
        c,
        "chain10/prismatic pullAway(L5,L4)",
        chain10(),
        vec![u(ActionKind::PushForward, 9)],
        b(ActionKind::PullAway, 4, 3),
    );
    one_action(
        c,
        "chain10/locked pushLeft(L4)",
        chain10(),
        vec![],
        u(ActionKind::PushLeft, 3),
    );
    // Cupboard: lever down, door pull, drawer pull (parts: 10 frame, 11 P, 12 lever, …).
    one_action(
        c,
        "cupboard4/lever pushDown",
        cupboard4(),
        vec![],
        u(ActionKind::PushDown, 2),
    );
    one_action(
        c,
        "cupboard4/door pullAway",
        cupboard4(),
        vec![u(ActionKind::PushDown, 2)],
        b(ActionKind::PullAway, 2, 1),
    );
    one_action(
        c,
        "cupboard4/drawer pushBackward",
        cupboard4(),
        vec![],
        u(ActionKind::PushBackward, 7),
    );
    // Mean over uniformly random legal actions (what a random policy costs).
    for (name, spec) in [
        ("chain10/random action", chain10()),
        ("cupboard4/random action", cupboard4()),
    ] {
        let mut sim = PhysicsSim::new(&spec, PhysicsConfig::default());
        let legal = sim.legal_actions();
        let mut rng = ChaCha8Rng::seed_from_u64(1);
        c.bench_function(name, |bch| {
            bch.iter(|| {
                if sim.done() {
                    sim.reset(&spec);
                }
                let a = legal[rng.random_range(0..legal.len())];
                black_box(sim.step(&a).unwrap())
            })
        });
    }
}

criterion_group! {
    name = physics;
    config = Criterion::default().sample_size(30).measurement_time(std::time::Duration::from_secs(3));
    targets = benches
}
criterion_main!(physics);
