//! Physics-free geometry shared by the physics world and the pictures: current
//! part poses, closest points on cuboids, the direction/axis of an action
//! (the local `(X, Y)` frame of docs/experiments.md §2.2) and a drawable snapshot.

use nalgebra::{Isometry3, Point3, Vector3};

use crate::world::{
    Action, ActionKind, BoxShape, Colour, ConnId, HandleKind, JointKind, PartId, Role, World,
    WorldKind,
};

/// What the robot's hand does for an action.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Actuation {
    /// Move the grasp point `point` (on X) along the unit vector `dir`.
    Push {
        /// Grasp point (X's centre of mass), world frame.
        point: Point3<f64>,
        /// Unit direction, world frame.
        dir: Vector3<f64>,
    },
    /// Twist X about the unit `axis` (right-hand rule), through `point`.
    Twist {
        /// X's centre of mass, world frame.
        point: Point3<f64>,
        /// Unit axis, world frame.
        axis: Vector3<f64>,
    },
}

/// Closest point to `p` on a set of cuboids (part frame `pose`). Returns `p`
/// itself when it lies inside one of them.
pub fn closest_point(boxes: &[BoxShape], pose: &Isometry3<f64>, p: &Point3<f64>) -> Point3<f64> {
    let mut best = *p;
    let mut best_d = f64::INFINITY;
    for b in boxes {
        let frame = pose * b.offset;
        let local = frame.inverse_transform_point(p);
        let h = b.half_extents;
        let clamped = Point3::new(
            local.x.clamp(-h.x, h.x),
            local.y.clamp(-h.y, h.y),
            local.z.clamp(-h.z, h.z),
        );
        let d = (local - clamped).norm();
        if d < best_d {
            best_d = d;
            best = frame.transform_point(&clamped);
        }
    }
    best
}

/// The hand motion of action `a` given the current part poses (indexed by `PartId`).
///
/// Unit `u` = X's centre → closest point of Y (falls back to the centre of Y
/// when X's centre lies inside Y). See [`crate::world::action`] for the table.
pub fn actuation(world: &World, poses: &[Isometry3<f64>], a: &Action) -> Actuation {
    let layout = world.layout();
    let px = poses[a.x.index()];
    let point = Point3::from(px.translation.vector);
    let unary = |dir: Vector3<f64>| Actuation::Push { point, dir };
    match a.kind {
        ActionKind::PushUp => return unary(Vector3::z()),
        ActionKind::PushDown => return unary(-Vector3::z()),
        ActionKind::PushLeft => return unary(-Vector3::x()),
        ActionKind::PushRight => return unary(Vector3::x()),
        ActionKind::PushForward => return unary(Vector3::y()),
        ActionKind::PushBackward => return unary(-Vector3::y()),
        _ => {}
    }
    let y = a.y.unwrap_or(a.x);
    let py = poses[y.index()];
    let q = closest_point(&layout.parts[y.index()].boxes, &py, &point);
    let mut u = q - point;
    if u.norm() < 1e-4 {
        u = py.translation.vector - point.coords;
    }
    let u = u.try_normalize(1e-9).unwrap_or_else(Vector3::x);
    let horiz = Vector3::new(u.x, u.y, 0.0);
    let perp = match horiz.try_normalize(1e-6) {
        Some(h) => {
            let p = Vector3::new(-h.y, h.x, 0.0);
            if p.y > 1e-9 || (p.y.abs() <= 1e-9 && p.x >= 0.0) {
                p
            } else {
                -p
            }
        }
        None => Vector3::y(),
    };
    let view = match world.kind() {
        WorldKind::Chain => -Vector3::z(),
        WorldKind::Furniture => u,
    };
    match a.kind {
        ActionKind::PushTowards => Actuation::Push { point, dir: u },
        ActionKind::PullAway => Actuation::Push { point, dir: -u },
        ActionKind::PushPerpendicularForward => Actuation::Push { point, dir: perp },
        ActionKind::PushPerpendicularBackward => Actuation::Push { point, dir: -perp },
        ActionKind::RotateClockwise => Actuation::Twist { point, axis: view },
        _ => Actuation::Twist { point, axis: -view },
    }
}

/// One part as drawn.
#[derive(Clone, Debug, PartialEq)]
pub struct SnapPart {
    /// Part id.
    pub id: PartId,
    /// Object name.
    pub name: String,
    /// Role.
    pub role: Role,
    /// Colour, if any.
    pub colour: Option<Colour>,
    /// Handle type, if any.
    pub handle: Option<HandleKind>,
    /// Current pose.
    pub pose: Isometry3<f64>,
    /// Cuboids in the part frame.
    pub boxes: Vec<BoxShape>,
}

/// A joint as drawn (current pose).
#[derive(Clone, Debug, PartialEq)]
pub struct SnapJoint {
    /// Connection.
    pub conn: ConnId,
    /// True joint type.
    pub kind: JointKind,
    /// Point on the axis, world.
    pub anchor: Point3<f64>,
    /// Unit axis, world.
    pub axis: Vector3<f64>,
    /// Object names of the two parts.
    pub names: (String, String),
}

/// Everything needed to draw an object in its current configuration.
#[derive(Clone, Debug, PartialEq)]
pub struct GeometrySnapshot {
    /// World kind.
    pub kind: WorldKind,
    /// Parts.
    pub parts: Vec<SnapPart>,
    /// Non-rigid joints.
    pub joints: Vec<SnapJoint>,
    /// Table (pose, half extents), chain world.
    pub table: Option<(Isometry3<f64>, Vector3<f64>)>,
}

impl GeometrySnapshot {
    /// Snapshot with parts at `poses` (indexed by `PartId`).
    pub fn new(world: &World, poses: &[Isometry3<f64>]) -> Self {
        let layout = world.layout();
        let parts = world
            .parts()
            .iter()
            .map(|p| SnapPart {
                id: p.id,
                name: p.name.clone(),
                role: p.role,
                colour: p.colour,
                handle: p.handle,
                pose: poses[p.id.index()],
                boxes: layout.parts[p.id.index()].boxes.clone(),
            })
            .collect();
        let joints = world
            .connections()
            .iter()
            .filter_map(|c| {
                let j = layout.joints[c.id.index()].as_ref()?;
                let rest = layout.parts[c.b.index()].pose;
                let now = poses[c.b.index()];
                let m = now * rest.inverse();
                Some(SnapJoint {
                    conn: c.id,
                    kind: c.kind,
                    anchor: m.transform_point(&j.anchor),
                    axis: m.transform_vector(&j.axis),
                    names: (
                        world.parts()[c.a.index()].name.clone(),
                        world.parts()[c.b.index()].name.clone(),
                    ),
                })
            })
            .collect();
        Self {
            kind: world.kind(),
            parts,
            joints,
            table: layout.table,
        }
    }

    /// Snapshot of the rest pose.
    pub fn rest(world: &World) -> Self {
        let poses: Vec<Isometry3<f64>> = world.layout().parts.iter().map(|p| p.pose).collect();
        Self::new(world, &poses)
    }
}
