//! Building the rapier scene from a [`World`] and reading it back.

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

/// One non-rigid joint in the scene.
#[derive(Debug)]
pub(crate) struct SceneJoint {
    pub handle: ImpulseJointHandle,
    /// Body index of the proximal side (rapier body1).
    pub body1: usize,
    /// Body index of the distal side (rapier body2).
    pub body2: usize,
    pub frame1: Isometry3<f64>,
    pub frame2: Isometry3<f64>,
    pub kind: JointKind,
    pub open_limits: [f32; 2],
}

/// The rapier world of one object.
pub(crate) struct Scene {
    pub physics: PhysicsWorld,
    /// Rapier body per rigid group.
    pub bodies: Vec<RigidBodyHandle>,
    /// Rigid group (body index) of every part.
    pub body_of_part: Vec<usize>,
    /// Pose of every part in its body's frame.
    pub part_offset: Vec<Isometry3<f64>>,
    /// Per connection: the joint, `None` for rigid connections.
    pub joints: Vec<Option<SceneJoint>>,
    /// A fixed body at the world origin that the robot's hand is attached to.
    pub hand_base: RigidBodyHandle,
    /// Bodies that are fixed by nature (the cupboard frame).
    pub grounded: Vec<bool>,
}

/// Table/part friction.
const FRICTION: f32 = 0.25;
/// Damping factor of velocity motors (joint friction, the hand): large, so
/// that the motor is a stiff velocity constraint limited only by its force cap.
pub(crate) const MOTOR_STIFFNESS: f32 = 1.0e5;

impl Scene {
    /// Builds the scene; `locked[c]` tells which joints start locked.
    pub fn build<R: rand::Rng + ?Sized>(
        world: &World,
        locked: &[bool],
        jitter: Option<&Jitter>,
        solver: (usize, usize),
        rng: &mut R,
    ) -> Self {
        use rand::RngExt;
        let layout = world.layout();
        let mut physics = PhysicsWorld::new();
        physics.gravity = Vector::new(0.0, 0.0, -9.81);
        physics.integration_parameters.num_solver_iterations = solver.0;
        physics.integration_parameters.num_internal_pgs_iterations = solver.1;
        let body_of_part = world.rigid_groups();
        let n_bodies = body_of_part.iter().copied().max().map_or(0, |m| m + 1);
        // Body frame = rest pose of the group's first part, plus position jitter.
        let mut body_pose = vec![Isometry3::identity(); n_bodies];
        let mut seen = vec![false; n_bodies];
        for (p, &g) in body_of_part.iter().enumerate() {
            if !seen[g] {
                seen[g] = true;
                body_pose[g] = layout.parts[p].pose;
            }
        }
        let part_offset: Vec<Isometry3<f64>> = body_of_part
            .iter()
            .enumerate()
            .map(|(p, &g)| body_pose[g].inverse() * layout.parts[p].pose)
            .collect();
        let grounded: Vec<bool> = (0..n_bodies)
            .map(|g| {
                world
                    .parts()
                    .iter()
                    .any(|p| body_of_part[p.id.index()] == g && world.is_frame(p.id))
            })
            .collect();
        let mut jittered_pose = body_pose.clone();
        if let Some(j) = jitter {
            for (g, pose) in jittered_pose.iter_mut().enumerate() {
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
        let object_groups =
            InteractionGroups::new(Group::GROUP_1, Group::GROUP_2, InteractionTestMode::And);
        let table_groups =
            InteractionGroups::new(Group::GROUP_2, Group::GROUP_1, InteractionTestMode::And);
        let mut bodies = Vec::with_capacity(n_bodies);
        for (g, pose) in jittered_pose.iter().enumerate() {
            let gravity_scale = layout
                .parts
                .iter()
                .zip(&body_of_part)
                .filter(|(_, b)| **b == g)
                .map(|(p, _)| p.gravity_scale)
                .fold(1.0f64, f64::min);
            let rb = if grounded[g] {
                RigidBodyBuilder::fixed()
            } else {
                RigidBodyBuilder::dynamic()
                    .linear_damping(0.5)
                    .angular_damping(1.0)
                    .gravity_scale(gravity_scale as f32)
                    .can_sleep(false)
            }
            .pose(to_pose(pose));
            let h = physics.insert_body(rb);
            bodies.push(h);
        }
        for (p, pl) in layout.parts.iter().enumerate() {
            let density = match jitter {
                Some(j) if j.density > 0.0 => {
                    pl.density * (1.0 + rng.random_range(-j.density..=j.density))
                }
                _ => pl.density,
            };
            // Thin parts (fronts, keys) get CCD; they only meet joint limits in
            // these actions, but a fast 2 cm door would tunnel through a contact.
            let thin = pl
                .boxes
                .iter()
                .any(|b| b.half_extents.min() < 0.012);
            for b in &pl.boxes {
                let h = b.half_extents;
                let c = ColliderBuilder::cuboid(h.x as f32, h.y as f32, h.z as f32)
                    .position(to_pose(&(part_offset[p] * b.offset)))
                    .density(density as f32)
                    .friction(FRICTION)
                    .collision_groups(object_groups);
                physics.insert_collider(c, Some(bodies[body_of_part[p]]));
            }
            if thin {
                if let Some(rb) = physics.bodies.get_mut(bodies[body_of_part[p]]) {
                    rb.enable_ccd(true);
                }
            }
        }
        if let Some((pose, half)) = &layout.table {
            let t = physics.insert_body(RigidBodyBuilder::fixed().pose(to_pose(pose)));
            physics.insert_collider(
                ColliderBuilder::cuboid(half.x as f32, half.y as f32, half.z as f32)
                    .friction(FRICTION)
                    .collision_groups(table_groups),
                Some(t),
            );
        }
        let hand_base = physics.insert_body(RigidBodyBuilder::fixed());
        let mut joints = Vec::with_capacity(world.connections().len());
        for c in world.connections() {
            let Some(jl) = layout.joints[c.id.index()].as_ref() else {
                joints.push(None);
                continue;
            };
            let (prox, dist) = world.joint_sides(c);
            let (b1, b2) = (body_of_part[prox.index()], body_of_part[dist.index()]);
            let w = axis_frame(jl.anchor.coords, &jl.axis);
            let frame1 = body_pose[b1].inverse() * w;
            let frame2 = body_pose[b2].inverse() * w;
            let (mask, axis) = match c.kind {
                JointKind::Prismatic => (JointAxesMask::LOCKED_PRISMATIC_AXES, JointAxis::LinX),
                _ => (JointAxesMask::LOCKED_REVOLUTE_AXES, JointAxis::AngX),
            };
            let open = [jl.open_limits[0] as f32, jl.open_limits[1] as f32];
            let limits = if locked[c.id.index()] { [0.0, 0.0] } else { open };
            let mut builder = GenericJointBuilder::new(mask)
                .local_frame1(to_pose(&frame1))
                .local_frame2(to_pose(&frame2))
                .limits(axis, limits)
                .contacts_enabled(false);
            if jl.friction > 0.0 {
                builder = builder
                    .motor_velocity(axis, 0.0, MOTOR_STIFFNESS)
                    .motor_max_force(axis, jl.friction as f32);
            }
            let joint = builder.build();
            let handle = physics.insert_impulse_joint(bodies[b1], bodies[b2], joint);
            joints.push(Some(SceneJoint {
                handle,
                body1: b1,
                body2: b2,
                frame1,
                frame2,
                kind: c.kind,
                open_limits: open,
            }));
        }
        Self {
            physics,
            bodies,
            body_of_part,
            part_offset,
            joints,
            hand_base,
            grounded,
        }
    }

    /// Current pose of body `b`.
    pub fn body_pose(&self, b: usize) -> Isometry3<f64> {
        self.physics
            .bodies
            .get(self.bodies[b])
            .map_or_else(Isometry3::identity, |rb| from_pose(rb.position()))
    }

    /// Current poses of all parts.
    pub fn part_poses(&self) -> Vec<Isometry3<f64>> {
        let bp: Vec<Isometry3<f64>> = (0..self.bodies.len()).map(|b| self.body_pose(b)).collect();
        self.body_of_part
            .iter()
            .zip(&self.part_offset)
            .map(|(&b, off)| bp[b] * off)
            .collect()
    }

    /// Joint coordinate (rad or m) of connection `c`; `None` for rigid ones.
    pub fn coordinate(&self, c: usize) -> Option<f64> {
        let j = self.joints.get(c)?.as_ref()?;
        let w1 = self.body_pose(j.body1) * j.frame1;
        let w2 = self.body_pose(j.body2) * j.frame2;
        let rel = w1.inv_mul(&w2);
        Some(match j.kind {
            JointKind::Prismatic => rel.translation.vector.x,
            _ => {
                let q = rel.rotation.quaternion();
                wrap_angle(2.0 * q.i.atan2(q.w))
            }
        })
    }

    /// Opens a locked joint (permanent) and wakes its bodies.
    pub fn unlock(&mut self, c: usize) {
        let Some(Some(j)) = self.joints.get(c) else {
            return;
        };
        let (h, open) = (j.handle, j.open_limits);
        let axis = match j.kind {
            JointKind::Prismatic => JointAxis::LinX,
            _ => JointAxis::AngX,
        };
        if let Some(joint) = self.physics.impulse_joints.get_mut(h, true) {
            joint.data.set_limits(axis, open);
        }
    }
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
