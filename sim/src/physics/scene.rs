//! The persistent state of an object (body poses) and the small rapier world
//! built for each action.
//!
//! Between actions the object is just a pose per rigid body. For an action, a
//! fresh [`PhysicsWorld`] is built with the free bodies (dynamic) and the
//! braced bodies they are jointed to (fixed roots), connected by **multibody
//! joints** (reduced coordinates: no joint drift or creep under load). Joint
//! frames are taken in the current configuration, so the multibody coordinate
//! starts at 0 and the limits are shifted by the current joint coordinate.
//!
//! Every free set hangs from a fixed root on exact joints, so the chain's
//! boxes stay level without support: the table of the layout (drawn in the
//! pictures) carries no load and is not simulated. (Resting contact between a
//! multibody link and a fixed box at zero gap also produced spurious impulses
//! in rapier 0.36 — another reason to leave it out.) Object parts never
//! collide with each other (collision groups).

use nalgebra::{Isometry3, Quaternion, Translation3, UnitQuaternion, Vector3};
use rapier3d::prelude::*;

use super::Jitter;
use crate::world::{JointKind, World};

/// f64 nalgebra isometry → f32 rapier pose.
pub(crate) fn to_pose(i: &Isometry3<f64>) -> Pose {
    let t = i.translation.vector;
    let q = i.rotation.quaternion();
    Pose::from_parts(
        Vector::new(t.x as f32, t.y as f32, t.z as f32),
        Rotation::from_xyzw(q.i as f32, q.j as f32, q.k as f32, q.w as f32).normalize(),
    )
}

/// f32 rapier pose → f64 nalgebra isometry.
pub(crate) fn from_pose(p: &Pose) -> Isometry3<f64> {
    let t = p.translation;
    let q = p.rotation;
    Isometry3::from_parts(
        Translation3::new(f64::from(t.x), f64::from(t.y), f64::from(t.z)),
        UnitQuaternion::from_quaternion(Quaternion::new(
            f64::from(q.w),
            f64::from(q.x),
            f64::from(q.y),
            f64::from(q.z),
        )),
    )
}

/// A world frame whose x axis is `axis`, at `origin`.
pub(crate) fn axis_frame(origin: Vector3<f64>, axis: &Vector3<f64>) -> Isometry3<f64> {
    let rot = UnitQuaternion::rotation_between(&Vector3::x(), axis).unwrap_or_else(|| {
        // Antiparallel to x: half a turn about z.
        UnitQuaternion::from_axis_angle(&Vector3::z_axis(), std::f64::consts::PI)
    });
    Isometry3::from_parts(Translation3::from(origin), rot)
}

/// Wraps an angle into (−π, π].
fn wrap_angle(a: f64) -> f64 {
    let pi = std::f64::consts::PI;
    if a > pi {
        a - 2.0 * pi
    } else if a <= -pi {
        a + 2.0 * pi
    } else {
        a
    }
}

/// Table/part friction.
const FRICTION: f32 = 0.25;
/// Damping factor of velocity motors (joint friction, the hand): large, so
/// that the motor is a stiff velocity constraint limited only by its force cap.
pub(crate) const MOTOR_STIFFNESS: f32 = 1.0e5;

/// One non-rigid joint, in rest-pose body frames.
#[derive(Clone, Debug)]
pub(crate) struct SceneJoint {
    /// Body index of the proximal side.
    pub body1: usize,
    /// Body index of the distal side.
    pub body2: usize,
    /// Joint frame (x = axis) in body1's frame.
    pub frame1: Isometry3<f64>,
    /// Joint frame in body2's frame (coincides with `frame1` at rest).
    pub frame2: Isometry3<f64>,
    pub kind: JointKind,
    pub open_limits: [f64; 2],
    pub friction: f64,
}

impl SceneJoint {
    fn axis(&self) -> JointAxis {
        match self.kind {
            JointKind::Prismatic => JointAxis::LinX,
            _ => JointAxis::AngX,
        }
    }

    fn mask(&self) -> JointAxesMask {
        match self.kind {
            JointKind::Prismatic => JointAxesMask::LOCKED_PRISMATIC_AXES,
            _ => JointAxesMask::LOCKED_REVOLUTE_AXES,
        }
    }
}

/// A collider of a body.
#[derive(Clone, Debug)]
struct BodyCollider {
    local: Isometry3<f64>,
    half: Vector3<f64>,
    density: f64,
}

/// Persistent state of an object between actions.
pub(crate) struct Scene {
    /// Current pose per rigid body (group of rigidly connected parts).
    pub body_pose: Vec<Isometry3<f64>>,
    /// Rigid group (body index) of every part.
    pub body_of_part: Vec<usize>,
    /// Pose of every part in its body's frame.
    pub part_offset: Vec<Isometry3<f64>>,
    /// Per connection: the joint, `None` for rigid connections.
    pub joints: Vec<Option<SceneJoint>>,
    /// Bodies that are fixed by nature (the cupboard frame).
    pub grounded: Vec<bool>,
    colliders: Vec<Vec<BodyCollider>>,
    gravity_scale: Vec<f64>,
    ccd: Vec<bool>,
    solver: (usize, usize),
}

impl Scene {
    /// Builds the scene (jittering densities and initial positions if asked).
    pub fn build<R: rand::Rng + ?Sized>(
        world: &World,
        jitter: Option<&Jitter>,
        solver: (usize, usize),
        rng: &mut R,
    ) -> Self {
        use rand::RngExt;
        let layout = world.layout();
        let body_of_part = world.rigid_groups();
        let n_bodies = body_of_part.iter().copied().max().map_or(0, |m| m + 1);
        // Body frame = rest pose of the group's first part.
        let mut rest_pose = vec![Isometry3::identity(); n_bodies];
        let mut seen = vec![false; n_bodies];
        for (p, &g) in body_of_part.iter().enumerate() {
            if !seen[g] {
                seen[g] = true;
                rest_pose[g] = layout.parts[p].pose;
            }
        }
        let part_offset: Vec<Isometry3<f64>> = body_of_part
            .iter()
            .enumerate()
            .map(|(p, &g)| rest_pose[g].inverse() * layout.parts[p].pose)
            .collect();
        let grounded: Vec<bool> = (0..n_bodies)
            .map(|g| {
                world
                    .parts()
                    .iter()
                    .any(|p| body_of_part[p.id.index()] == g && world.is_frame(p.id))
            })
            .collect();
        let mut colliders = vec![Vec::new(); n_bodies];
        let mut gravity_scale = vec![1.0f64; n_bodies];
        let mut ccd = vec![false; n_bodies];
        for (p, pl) in layout.parts.iter().enumerate() {
            let g = body_of_part[p];
            let density = match jitter {
                Some(j) if j.density > 0.0 => {
                    pl.density * (1.0 + rng.random_range(-j.density..=j.density))
                }
                _ => pl.density,
            };
            gravity_scale[g] = gravity_scale[g].min(pl.gravity_scale);
            // Thin parts (fronts, keys) get CCD.
            ccd[g] |= pl.boxes.iter().any(|b| b.half_extents.min() < 0.012);
            for b in &pl.boxes {
                colliders[g].push(BodyCollider {
                    local: part_offset[p] * b.offset,
                    half: b.half_extents,
                    density,
                });
            }
        }
        let mut body_pose = rest_pose.clone();
        if let Some(j) = jitter {
            for (g, pose) in body_pose.iter_mut().enumerate() {
                if !grounded[g] && j.position > 0.0 {
                    let d = Vector3::new(
                        rng.random_range(-j.position..=j.position),
                        rng.random_range(-j.position..=j.position),
                        rng.random_range(-j.position..=j.position),
                    );
                    pose.translation.vector += d;
                }
            }
        }
        let joints = world
            .connections()
            .iter()
            .map(|c| {
                let jl = layout.joints[c.id.index()].as_ref()?;
                let (prox, dist) = world.joint_sides(c);
                let (b1, b2) = (body_of_part[prox.index()], body_of_part[dist.index()]);
                let w = axis_frame(jl.anchor.coords, &jl.axis);
                Some(SceneJoint {
                    body1: b1,
                    body2: b2,
                    frame1: rest_pose[b1].inverse() * w,
                    frame2: rest_pose[b2].inverse() * w,
                    kind: c.kind,
                    open_limits: jl.open_limits,
                    friction: jl.friction,
                })
            })
            .collect();
        Self {
            body_pose,
            body_of_part,
            part_offset,
            joints,
            grounded,
            colliders,
            gravity_scale,
            ccd,
            solver,
        }
    }

    /// Number of bodies.
    pub fn body_count(&self) -> usize {
        self.body_pose.len()
    }

    /// Poses of all parts given body poses.
    pub fn part_poses_with(&self, body_pose: &[Isometry3<f64>]) -> Vec<Isometry3<f64>> {
        self.body_of_part
            .iter()
            .zip(&self.part_offset)
            .map(|(&b, off)| body_pose[b] * off)
            .collect()
    }

    /// Current poses of all parts.
    pub fn part_poses(&self) -> Vec<Isometry3<f64>> {
        self.part_poses_with(&self.body_pose)
    }

    /// Joint coordinate (rad or m, 0 at rest) of connection `c` for the given body poses.
    pub fn coordinate_with(&self, c: usize, body_pose: &[Isometry3<f64>]) -> Option<f64> {
        let j = self.joints.get(c)?.as_ref()?;
        let w1 = body_pose[j.body1] * j.frame1;
        let w2 = body_pose[j.body2] * j.frame2;
        let rel = w1.inv_mul(&w2);
        Some(match j.kind {
            JointKind::Prismatic => rel.translation.vector.x,
            _ => {
                let q = rel.rotation.quaternion();
                wrap_angle(2.0 * q.i.atan2(q.w))
            }
        })
    }

    /// Current joint coordinate of connection `c`.
    pub fn coordinate(&self, c: usize) -> Option<f64> {
        self.coordinate_with(c, &self.body_pose)
    }
}

/// A joint of the action world.
struct ActionJoint {
    handle: MultibodyJointHandle,
    /// The multibody parent is the distal side (coordinate sign flipped).
    reversed: bool,
    /// Joint coordinate when the world was built.
    start: f64,
}

/// The rapier world of one action.
pub(crate) struct ActionWorld {
    pub physics: PhysicsWorld,
    /// Rapier handle per scene body (`None`: not part of this action).
    pub handles: Vec<Option<RigidBodyHandle>>,
    joints: Vec<Option<ActionJoint>>,
    /// A fixed body at the world origin that the robot's hand is attached to.
    pub hand_base: RigidBodyHandle,
}

impl ActionWorld {
    /// Builds the world for an action in which the bodies with `free[b]` move;
    /// `locked[c]` tells which joints are still locked.
    pub fn new(scene: &Scene, free: &[bool], locked: &[bool]) -> Self {
        let mut physics = PhysicsWorld::new();
        physics.gravity = Vector::new(0.0, 0.0, -9.81);
        physics.integration_parameters.num_solver_iterations = scene.solver.0;
        physics.integration_parameters.num_internal_pgs_iterations = scene.solver.1;
        let object_groups =
            InteractionGroups::new(Group::GROUP_1, Group::GROUP_2, InteractionTestMode::And);
        let n = scene.body_count();
        // Braced bodies jointed to a free body become fixed roots.
        let mut include = free.to_vec();
        for j in scene.joints.iter().flatten() {
            if free[j.body1] || free[j.body2] {
                include[j.body1] = true;
                include[j.body2] = true;
            }
        }
        let mut handles = vec![None; n];
        for b in (0..n).filter(|b| include[*b]) {
            let rb = if free[b] {
                RigidBodyBuilder::dynamic()
                    .linear_damping(0.5)
                    .angular_damping(1.0)
                    .gravity_scale(scene.gravity_scale[b] as f32)
                    .ccd_enabled(scene.ccd[b])
                    .can_sleep(false)
            } else {
                RigidBodyBuilder::fixed()
            }
            .pose(to_pose(&scene.body_pose[b]));
            let h = physics.insert_body(rb);
            if free[b] {
                for c in &scene.colliders[b] {
                    let col =
                        ColliderBuilder::cuboid(c.half.x as f32, c.half.y as f32, c.half.z as f32)
                            .position(to_pose(&c.local))
                            .density(c.density as f32)
                            .friction(FRICTION)
                            .collision_groups(object_groups);
                    physics.insert_collider(col, Some(h));
                }
            }
            handles[b] = Some(h);
        }
        // Multibody tree: breadth-first from the fixed roots into the free bodies.
        let mut joints: Vec<Option<ActionJoint>> = (0..scene.joints.len()).map(|_| None).collect();
        let mut attached = vec![false; n];
        let mut frontier: Vec<usize> = (0..n).filter(|b| include[*b] && !free[*b]).collect();
        for &b in &frontier {
            attached[b] = true;
        }
        while let Some(parent) = frontier.pop() {
            for (c, j) in scene.joints.iter().enumerate() {
                let Some(j) = j else { continue };
                let (child, reversed) = if j.body1 == parent {
                    (j.body2, false)
                } else if j.body2 == parent {
                    (j.body1, true)
                } else {
                    continue;
                };
                if !free[child] || attached[child] || joints[c].is_some() {
                    continue;
                }
                let start = scene.coordinate(c).unwrap_or(0.0);
                let (f_parent, lo_hi) = {
                    let [lo, hi] = if locked[c] { [0.0, 0.0] } else { j.open_limits };
                    if reversed {
                        (j.frame2, [start - hi, start - lo])
                    } else {
                        (j.frame1, [lo - start, hi - start])
                    }
                };
                let world_frame = scene.body_pose[parent] * f_parent;
                let f_child = scene.body_pose[child].inverse() * world_frame;
                let mut builder = GenericJointBuilder::new(j.mask())
                    .local_frame1(to_pose(&f_parent))
                    .local_frame2(to_pose(&f_child))
                    .limits(j.axis(), [lo_hi[0] as f32, lo_hi[1] as f32])
                    .contacts_enabled(false);
                if j.friction > 0.0 {
                    builder = builder
                        .motor_velocity(j.axis(), 0.0, MOTOR_STIFFNESS)
                        .motor_max_force(j.axis(), j.friction as f32);
                }
                let (Some(hp), Some(hc)) = (handles[parent], handles[child]) else {
                    continue;
                };
                if let Some(h) = physics.insert_multibody_joint(hp, hc, builder.build()) {
                    joints[c] = Some(ActionJoint {
                        handle: h,
                        reversed,
                        start,
                    });
                    attached[child] = true;
                    frontier.push(child);
                }
            }
        }
        let hand_base = physics.insert_body(RigidBodyBuilder::fixed());
        Self {
            physics,
            handles,
            joints,
            hand_base,
        }
    }

    /// Current body poses: from rapier for bodies in this world, else the scene's.
    pub fn body_poses(&self, scene: &Scene) -> Vec<Isometry3<f64>> {
        self.handles
            .iter()
            .zip(&scene.body_pose)
            .map(|(h, p)| {
                h.and_then(|h| self.physics.bodies.get(h))
                    .map_or(*p, |rb| from_pose(rb.position()))
            })
            .collect()
    }

    /// Opens the limits of joint `c` (if it is part of this world) and wakes the bodies.
    pub fn unlock(&mut self, scene: &Scene, c: usize) {
        let (Some(Some(aj)), Some(Some(sj))) = (self.joints.get(c), scene.joints.get(c)) else {
            return;
        };
        let [lo, hi] = sj.open_limits;
        let lim = if aj.reversed {
            [aj.start - hi, aj.start - lo]
        } else {
            [lo - aj.start, hi - aj.start]
        };
        let axis = sj.axis();
        if let Some((mb, id)) = self.physics.multibody_joints.get_mut(aj.handle)
            && let Some(link) = mb.link_mut(id)
        {
            link.joint
                .data
                .set_limits(axis, [lim[0] as f32, lim[1] as f32]);
        }
        let hs: Vec<RigidBodyHandle> = self.handles.iter().flatten().copied().collect();
        for h in hs {
            self.physics.wake_up(h, true);
        }
    }
}
