//! Shared helpers for the simulator tests.
#![allow(dead_code)]

use relkin_sim::physics::{PhysicsConfig, PhysicsSim};
use relkin_sim::symbolic::table_joint;
use relkin_sim::world::*;

pub const DEG: f64 = std::f64::consts::PI / 180.0;

/// Every kind of single-element cupboard we test (all mechanisms, both hinges).
pub fn all_element_kinds() -> Vec<ElementKind> {
    let mut v = Vec::new();
    for mechanism in [
        DoorMechanism::Knob,
        DoorMechanism::Lever,
        DoorMechanism::KnobKey,
    ] {
        for hinge in [HingeSide::Left, HingeSide::Right] {
            v.push(ElementKind::Door { hinge, mechanism });
        }
    }
    for handle in [
        DrawerHandle::Knob,
        DrawerHandle::VerticalBar,
        DrawerHandle::HorizontalBar,
    ] {
        v.push(ElementKind::Drawer { handle });
    }
    v
}

pub fn cupboard(kinds: &[ElementKind]) -> ObjectSpec {
    let colours = Colour::FURNITURE;
    FurnitureSpec::new(
        kinds
            .iter()
            .enumerate()
            .map(|(i, k)| Element {
                kind: *k,
                colour: colours[i % 4],
            })
            .collect(),
    )
    .unwrap()
    .into()
}

/// Legal actions that the symbolic tables associate with joint `j`.
pub fn revealing(world: &World, j: ConnId) -> Vec<Action> {
    world
        .legal_actions()
        .into_iter()
        .filter(|a| table_joint(world, a) == Some(j))
        .collect()
}

/// Legal actions that the tables associate with no joint.
pub fn inert(world: &World) -> Vec<Action> {
    world
        .legal_actions()
        .into_iter()
        .filter(|a| table_joint(world, a).is_none())
        .collect()
}

pub fn physics(object: &ObjectSpec) -> PhysicsSim {
    PhysicsSim::new(object, PhysicsConfig::default())
}

/// Sensing threshold in joint coordinates (3° or 2 cm).
pub fn sensing(kind: JointKind) -> f64 {
    match kind {
        JointKind::Prismatic => 0.02,
        _ => 3.0 * DEG,
    }
}

/// Detection threshold (45° or 5 cm).
pub fn detection(kind: JointKind) -> f64 {
    match kind {
        JointKind::Prismatic => 0.05,
        _ => 45.0 * DEG,
    }
}

pub fn lit(world: &World, a: &Action) -> String {
    let (n, args) = world.action_literal(a).unwrap();
    format!("{n}({})", args.join(","))
}
