//! Rest-pose geometry of an object (physics-free): cuboids per part, joint
//! anchors/axes/ranges/friction, the table. Both the physics scene and the
//! pictures are built from it. Robot frame: x right, y forward, z up; metres.
//!
//! **Chain** (docs/experiments.md §3): boxes in a row along +x on a table whose top is `z = 0`,
//! centred on `x = 0`; sizes (x × y × z) small 8×8×6 cm, middle 10×10×8 cm,
//! big 12×12×10 cm. The prismatic joint slides along x (±8 cm when unlocked);
//! the revolute joint sits at the `L(n−1)`/`Ln` interface, vertical axis,
//! positive = `Ln` swings forward (+y), range ±90° (both `pushForward` and
//! `pushBackward` reveal it, so the range must be two-sided).
//!
//! **Furniture** (docs/experiments.md §4): a carcass block (the frame) with its front face at
//! `y = 0`, elements in a row of 50 cm slots left to right, fronts 2 cm thick in
//! front of the carcass (`y ∈ [−0.02, 0]`). Doors 46 × 66 cm hinge on the front
//! face at their left/right edge and open towards the robot (0…100°); drawers
//! 46 × 30 cm slide towards the robot (0…30 cm). Knobs/bars/levers sit at
//! `y < −0.02`. Lever: a 14 cm bar pivoting about the door normal at the free
//! edge, positive = pushed down, 0…60°. Key: turns about its own axis (the
//! door normal), ±90°.

use nalgebra::{Isometry3, Point3, Translation3, UnitQuaternion, Vector3};

use super::{Connection, HandleKind, JointKind, ObjectSpec, Part, Role, Size, spec::ElementKind};
use super::{HingeSide, spec::FurnitureSpec};

/// A cuboid in a part's frame.
#[derive(Clone, Debug, PartialEq)]
pub struct BoxShape {
    /// Pose of the cuboid centre in the part frame.
    pub offset: Isometry3<f64>,
    /// Half extents (x, y, z).
    pub half_extents: Vector3<f64>,
}

/// Geometry and material of one part.
#[derive(Clone, Debug, PartialEq)]
pub struct PartLayout {
    /// Rest pose of the part frame in the world (origin at the part's centroid).
    pub pose: Isometry3<f64>,
    /// Cuboids, in the part frame.
    pub boxes: Vec<BoxShape>,
    /// Density (kg/m³).
    pub density: f64,
    /// Gravity scale of the part's body: 0 for the lever handle, whose return
    /// spring balances its weight (it rests horizontal and stays where it is
    /// pushed); 1 otherwise.
    pub gravity_scale: f64,
}

/// A non-rigid joint at rest.
#[derive(Clone, Debug, PartialEq)]
pub struct JointLayout {
    /// A point on the axis, world frame, rest pose.
    pub anchor: Point3<f64>,
    /// Unit axis, world frame, rest pose. The coordinate is the motion of the
    /// distal part relative to the proximal one ([`super::World::joint_sides`]);
    /// positive = opening sense.
    pub axis: Vector3<f64>,
    /// Joint range once unlocked (rad or m); the rest coordinate is 0.
    pub open_limits: [f64; 2],
    /// Coulomb joint friction (N·m or N).
    pub friction: f64,
    /// Moving this joint by at least this much (|q| ≥ threshold) unlocks the
    /// joints that wait for it.
    pub unlock_threshold: f64,
}

/// Geometry of a whole object.
#[derive(Clone, Debug, PartialEq)]
pub struct Layout {
    /// Per part, indexed by `PartId`.
    pub parts: Vec<PartLayout>,
    /// Per connection, indexed by `ConnId`; `None` for rigid connections.
    pub joints: Vec<Option<JointLayout>>,
    /// The table (chain world): world pose and half extents.
    pub table: Option<(Isometry3<f64>, Vector3<f64>)>,
}

/// Chain box dimensions (full lengths x, y, z) for a size.
pub fn box_dims(s: Size) -> Vector3<f64> {
    match s {
        Size::Small => Vector3::new(0.08, 0.08, 0.06),
        Size::Middle => Vector3::new(0.10, 0.10, 0.08),
        Size::Big => Vector3::new(0.12, 0.12, 0.10),
    }
}

/// Width of one cupboard slot (m).
pub const SLOT_WIDTH: f64 = 0.5;
/// Thickness of door and drawer fronts (m).
pub const FRONT_THICKNESS: f64 = 0.02;
const CARCASS_DEPTH: f64 = 0.4;
const CARCASS_HEIGHT: f64 = 0.74;
const DEG: f64 = std::f64::consts::PI / 180.0;

fn at(x: f64, y: f64, z: f64) -> Isometry3<f64> {
    Isometry3::from_parts(Translation3::new(x, y, z), UnitQuaternion::identity())
}

fn cuboid(hx: f64, hy: f64, hz: f64) -> BoxShape {
    BoxShape {
        offset: Isometry3::identity(),
        half_extents: Vector3::new(hx, hy, hz),
    }
}

fn cuboid_at(off: Vector3<f64>, hx: f64, hy: f64, hz: f64) -> BoxShape {
    BoxShape {
        offset: at(off.x, off.y, off.z),
        half_extents: Vector3::new(hx, hy, hz),
    }
}

impl Layout {
    /// Geometry for `spec` with the given parts and connections (as built by [`super::World::new`]).
    pub fn new(spec: &ObjectSpec, parts: &[Part], conns: &[Connection]) -> Self {
        match spec {
            ObjectSpec::Chain(_) => chain_layout(parts, conns),
            ObjectSpec::Furniture(f) => furniture_layout(f, parts, conns),
        }
    }
}

fn chain_layout(parts: &[Part], conns: &[Connection]) -> Layout {
    let dims: Vec<Vector3<f64>> = parts
        .iter()
        .map(|p| box_dims(p.size.unwrap_or(Size::Middle)))
        .collect();
    let total: f64 = dims.iter().map(|d| d.x).sum();
    let mut x = -total / 2.0;
    let mut right_faces = Vec::new();
    let mut layout_parts = Vec::new();
    for d in &dims {
        layout_parts.push(PartLayout {
            pose: at(x + d.x / 2.0, 0.0, d.z / 2.0),
            boxes: vec![cuboid(d.x / 2.0, d.y / 2.0, d.z / 2.0)],
            density: 200.0,
            gravity_scale: 1.0,
        });
        x += d.x;
        right_faces.push(x);
    }
    let joints = conns
        .iter()
        .map(|c| {
            let i = c.a.index();
            let xf = right_faces[i];
            let (da, db) = (dims[i], dims[c.b.index()]);
            match c.kind {
                JointKind::Rigid => None,
                JointKind::Prismatic => Some(JointLayout {
                    anchor: Point3::new(xf, 0.0, da.z.min(db.z) / 2.0),
                    axis: Vector3::x(),
                    open_limits: [-0.08, 0.08],
                    friction: 3.0,
                    unlock_threshold: 0.05,
                }),
                JointKind::Revolute => Some(JointLayout {
                    anchor: Point3::new(xf, 0.0, db.z / 2.0),
                    axis: Vector3::z(),
                    open_limits: [-90.0 * DEG, 90.0 * DEG],
                    friction: 0.2,
                    unlock_threshold: 45.0 * DEG,
                }),
            }
        })
        .collect();
    let table = (
        at(0.0, 0.0, -0.02),
        Vector3::new(total / 2.0 + 0.35, 0.4, 0.02),
    );
    Layout {
        parts: layout_parts,
        joints,
        table: Some(table),
    }
}

/// Centre x of slot `e` of a cupboard with `k` elements.
fn slot_x(e: usize, k: usize) -> f64 {
    (e as f64 - (k as f64 - 1.0) / 2.0) * SLOT_WIDTH
}

fn furniture_layout(f: &FurnitureSpec, parts: &[Part], conns: &[Connection]) -> Layout {
    let k = f.elements().len();
    let width = SLOT_WIDTH * k as f64 + 0.04;
    let t = FRONT_THICKNESS;
    let yf = -t / 2.0; // centre of the fronts
    let mut lp: Vec<PartLayout> = Vec::with_capacity(parts.len());
    let mut joints: Vec<Option<JointLayout>> = vec![None; conns.len()];
    for p in parts {
        let layout = match (p.role, p.element) {
            (Role::Frame, _) => PartLayout {
                pose: at(0.0, CARCASS_DEPTH / 2.0, CARCASS_HEIGHT / 2.0),
                boxes: vec![cuboid(
                    width / 2.0,
                    CARCASS_DEPTH / 2.0,
                    CARCASS_HEIGHT / 2.0,
                )],
                density: 500.0,
                gravity_scale: 1.0,
            },
            (_, Some(e)) => {
                let el = f.elements()[e as usize];
                let xc = slot_x(e as usize, k);
                element_part_layout(p, &el.kind, xc, yf)
            }
            (_, None) => PartLayout {
                pose: Isometry3::identity(),
                boxes: vec![],
                density: 500.0,
                gravity_scale: 1.0,
            },
        };
        lp.push(layout);
    }
    for c in conns {
        if c.kind == JointKind::Rigid {
            continue;
        }
        let a = &parts[c.a.index()];
        let Some(e) = a.element else { continue };
        let el = f.elements()[e as usize];
        let xc = slot_x(e as usize, k);
        let pa = &lp[c.a.index()];
        let j = match (a.role, el.kind) {
            (Role::Plane, ElementKind::Door { hinge, .. }) => {
                let (xh, axis) = match hinge {
                    HingeSide::Left => (xc - 0.23, -Vector3::z()),
                    HingeSide::Right => (xc + 0.23, Vector3::z()),
                };
                JointLayout {
                    anchor: Point3::new(xh, -t, pa.pose.translation.z),
                    axis,
                    open_limits: [0.0, 100.0 * DEG],
                    friction: 3.0,
                    unlock_threshold: 45.0 * DEG,
                }
            }
            (Role::Plane, ElementKind::Drawer { .. }) => JointLayout {
                anchor: Point3::from(pa.pose.translation.vector),
                axis: -Vector3::y(),
                open_limits: [0.0, 0.3],
                friction: 8.0,
                unlock_threshold: 0.05,
            },
            (Role::Handle, ElementKind::Door { hinge, .. }) => {
                // Lever: pivot at the free-edge end of the bar.
                let s_free = free_side(hinge);
                let c = pa.pose.translation.vector;
                JointLayout {
                    anchor: Point3::new(c.x + s_free * 0.07, c.y, c.z),
                    axis: Vector3::new(0.0, -s_free, 0.0),
                    open_limits: [0.0, 60.0 * DEG],
                    friction: 0.5,
                    unlock_threshold: 45.0 * DEG,
                }
            }
            (Role::Key, _) => JointLayout {
                anchor: Point3::from(pa.pose.translation.vector),
                axis: Vector3::y(),
                open_limits: [-90.0 * DEG, 90.0 * DEG],
                // No friction: nothing but a twist can torque a key about its own
                // axis, and a friction motor on a 10 g body fights the hand.
                friction: 0.0,
                unlock_threshold: 45.0 * DEG,
            },
            _ => continue,
        };
        joints[c.id.index()] = Some(j);
    }
    Layout {
        parts: lp,
        joints,
        table: None,
    }
}

/// +1 if the free (handle) edge of a door is on the right, −1 if on the left.
fn free_side(h: HingeSide) -> f64 {
    match h {
        HingeSide::Left => 1.0,
        HingeSide::Right => -1.0,
    }
}

fn element_part_layout(p: &Part, kind: &ElementKind, xc: f64, yf: f64) -> PartLayout {
    let t = FRONT_THICKNESS;
    let (front_z, front_hz) = match kind {
        ElementKind::Door { .. } => (0.37, 0.33),
        ElementKind::Drawer { .. } => (0.55, 0.15),
    };
    match p.role {
        Role::Plane => PartLayout {
            pose: at(xc, yf, front_z),
            boxes: vec![cuboid(0.23, t / 2.0, front_hz)],
            density: 500.0,
            gravity_scale: 1.0,
        },
        Role::Handle => {
            let hx = match kind {
                ElementKind::Door { hinge, .. } => xc + free_side(*hinge) * 0.18,
                ElementKind::Drawer { .. } => xc,
            };
            let hz = match kind {
                ElementKind::Door { .. } => front_z + 0.03,
                ElementKind::Drawer { .. } => front_z,
            };
            match p.handle {
                Some(HandleKind::Lever) => {
                    let s_free = match kind {
                        ElementKind::Door { hinge, .. } => free_side(*hinge),
                        ElementKind::Drawer { .. } => 1.0,
                    };
                    // Bar from the pivot (free edge) towards the hinge; stub at the pivot.
                    let cx = hx + s_free * 0.01 - s_free * 0.07;
                    PartLayout {
                        pose: at(cx, -t - 0.03, hz),
                        boxes: vec![
                            cuboid(0.07, 0.01, 0.01),
                            cuboid_at(Vector3::new(s_free * 0.06, 0.02, 0.0), 0.01, 0.01, 0.01),
                        ],
                        // A solid metal lever: a 1:10 mass ratio to the door keeps
                        // the iterative joint solver accurate under a 20 N push.
                        density: 6000.0,
                        gravity_scale: 0.0,
                    }
                }
                Some(HandleKind::VerticalBar) => PartLayout {
                    pose: at(hx, -t - 0.03, hz),
                    boxes: vec![
                        cuboid(0.01, 0.01, 0.07),
                        cuboid_at(Vector3::new(0.0, 0.02, 0.055), 0.01, 0.01, 0.01),
                        cuboid_at(Vector3::new(0.0, 0.02, -0.055), 0.01, 0.01, 0.01),
                    ],
                    density: 1000.0,
                    gravity_scale: 1.0,
                },
                Some(HandleKind::HorizontalBar) => PartLayout {
                    pose: at(hx, -t - 0.03, hz),
                    boxes: vec![
                        cuboid(0.09, 0.01, 0.01),
                        cuboid_at(Vector3::new(0.075, 0.02, 0.0), 0.01, 0.01, 0.01),
                        cuboid_at(Vector3::new(-0.075, 0.02, 0.0), 0.01, 0.01, 0.01),
                    ],
                    density: 1000.0,
                    gravity_scale: 1.0,
                },
                _ => PartLayout {
                    pose: at(hx, -t - 0.015, hz),
                    boxes: vec![cuboid(0.015, 0.015, 0.015)],
                    density: 1000.0,
                    gravity_scale: 1.0,
                },
            }
        }
        Role::Key => {
            let hx = match kind {
                ElementKind::Door { hinge, .. } => xc + free_side(*hinge) * 0.18,
                ElementKind::Drawer { .. } => xc,
            };
            PartLayout {
                pose: at(hx, -t - 0.015, front_z - 0.06),
                boxes: vec![cuboid(0.004, 0.015, 0.012)],
                density: 2000.0,
                gravity_scale: 1.0,
            }
        }
        _ => PartLayout {
            pose: Isometry3::identity(),
            boxes: vec![],
            density: 500.0,
            gravity_scale: 1.0,
        },
    }
}
