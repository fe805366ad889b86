//! PNG snapshots are written (atomically) and show something.

use relkin_sim::Simulator;
use relkin_sim::geometry::{GeometrySnapshot, actuation};
use relkin_sim::physics::{PhysicsConfig, PhysicsSim};
use relkin_sim::render::{ActionArrow, snapshot_png};
use relkin_sim::world::*;

fn out_dir() -> std::path::PathBuf {
    let d = std::env::temp_dir().join(format!("relkin-sim-render-{}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn png_size(path: &std::path::Path) -> (u32, u32) {
    let b = std::fs::read(path).unwrap();
    assert_eq!(&b[1..4], b"PNG");
    let w = u32::from_be_bytes([b[16], b[17], b[18], b[19]]);
    let h = u32::from_be_bytes([b[20], b[21], b[22], b[23]]);
    (w, h)
}

#[test]
fn chain_and_cupboard_snapshots() {
    let dir = out_dir();
    // A chain after the revolute joint swung, drawing the next action.
    let spec: ObjectSpec = ChainSpec::with_default_colours(
        vec![Size::Small, Size::Big, Size::Middle, Size::Small, Size::Big],
        2,
    )
    .unwrap()
    .into();
    let mut sim = PhysicsSim::new(&spec, PhysicsConfig::default());
    sim.step(&Action::unary(ActionKind::PushForward, PartId(4)).unwrap())
        .unwrap();
    let next = Action::binary(ActionKind::PullAway, PartId(1), PartId(2)).unwrap();
    let act = actuation(sim.world(), &sim.part_poses(), &next);
    let arrow = ActionArrow::new(sim.world(), &next, act);
    let found: Vec<ConnId> = sim
        .world()
        .joints()
        .filter(|c| sim.belief().joint(c.id) != JointKind::Rigid)
        .map(|c| c.id)
        .collect();
    assert_eq!(found, vec![ConnId(3)]);
    let chain_png = dir.join("chain.png");
    snapshot_png(
        &chain_png,
        &sim.snapshot(),
        &found,
        Some(&arrow),
        "after pushForward(14)",
    )
    .unwrap();
    assert_eq!(png_size(&chain_png), (1200, 620));

    // A cupboard with an open door and an open drawer.
    let f = FurnitureSpec::new(vec![
        Element::door(HingeSide::Left, DoorMechanism::Lever, Colour::Red),
        Element::drawer(DrawerHandle::HorizontalBar, Colour::Green),
        Element::door(HingeSide::Right, DoorMechanism::KnobKey, Colour::Blue),
    ])
    .unwrap();
    let mut sim = PhysicsSim::new(&f.into(), PhysicsConfig::default());
    let w = sim.world().clone();
    for (k, x, y) in [
        (ActionKind::PushDown, 2, None),
        (ActionKind::PullAway, 2, Some(1)),
        (ActionKind::PushBackward, 4, None),
        (ActionKind::RotateClockwise, 7, Some(5)),
    ] {
        let a = Action {
            kind: k,
            x: PartId(x),
            y: y.map(PartId),
        };
        assert!(sim.step(&a).unwrap().reward > 0.0, "{a:?}");
    }
    let found: Vec<ConnId> = w
        .joints()
        .filter(|c| sim.belief().joint(c.id) != JointKind::Rigid)
        .map(|c| c.id)
        .collect();
    assert_eq!(found.len(), 4);
    let next = Action::unary(ActionKind::PushBackward, PartId(6)).unwrap();
    let arrow = ActionArrow::new(&w, &next, actuation(&w, &sim.part_poses(), &next));
    let cup_png = dir.join("cupboard.png");
    snapshot_png(
        &cup_png,
        &sim.snapshot(),
        &found,
        Some(&arrow),
        "lever door and drawer open, key turned",
    )
    .unwrap();
    assert_eq!(png_size(&cup_png), (1200, 620));
    // The rest-pose snapshot differs from the open one.
    assert_ne!(GeometrySnapshot::rest(&w), sim.snapshot());
    // No temporary files are left behind.
    let leftovers: Vec<_> = std::fs::read_dir(&dir)
        .unwrap()
        .filter(|e| {
            e.as_ref()
                .unwrap()
                .file_name()
                .to_string_lossy()
                .contains("tmp")
        })
        .collect();
    assert!(leftovers.is_empty());
    if std::env::var_os("RELKIN_KEEP_PNG").is_none() {
        std::fs::remove_dir_all(&dir).unwrap();
    } else {
        eprintln!("pictures in {}", dir.display());
    }
}

#[test]
fn bad_path_is_an_error_not_a_panic() {
    let w = World::new(
        &FurnitureSpec::from_index(3).unwrap().into(),
        WorldOptions::default(),
    );
    let r = snapshot_png(
        std::path::Path::new("/nonexistent-dir/x.png"),
        &GeometrySnapshot::rest(&w),
        &[],
        None,
        "",
    );
    assert!(r.is_err());
}
