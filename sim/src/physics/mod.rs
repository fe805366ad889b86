//! rapier3d worlds: real rigid-body dynamics for both object kinds.
//!
//! # Scene
//! * Parts joined by rigid connections are merged into **one rigid body with
//!   several colliders** (docs/experiments.md §5.2, docs/lab-notes.md §8.1: no fixed joints that could bend).
//!   A chain is therefore three bodies (left group, middle group, end box), a
//!   door one body per plane+rigid handle, plus one body per lever and key.
//! * The non-rigid joints (prismatic / revolute) have
//!   **joint friction** (a zero-velocity motor with a force cap) and **locks as
//!   limits**: a locked joint has the range `[0, 0]`; after every step the
//!   unlocking joint's coordinate is checked and, once it has moved past its
//!   threshold (45°), the locked joint's limits are widened to the open range
//!   and both bodies are woken. Unlocks are permanent.
//! * Each action runs in a fresh small rapier world (see `scene`): the free
//!   bodies are dynamic, the braced bodies they hang from are fixed roots, and
//!   the joints are **multibody joints** (reduced coordinates, so no drift or
//!   creep of locked or fixed axes under load; impulse joints crept several
//!   degrees under a 20 N push). Idle bodies are not simulated at all.
//!   Gravity is −z (the robot frame), bodies never sleep, thin parts have CCD.
//!
//! # Actuation (why physics agrees with the symbolic tables)
//! * **Local actuation / bracing.** An action on X can only move the joints of
//!   [`World::local_joints`]`(X)`; the robot's second hand holds everything
//!   else: bodies on X's side of those joints are dynamic for the action, all
//!   other bodies are made *fixed* (rapier body type) for its duration. This is
//!   what makes, e.g., `pushLeft(L(k+2))` a no-op although `L(k+2)` is rigidly
//!   fused with `L(k+1)` (docs/experiments.md §3.3: "a joint moves only if the
//!   acted argument is one of the two bodies it connects"). Everything else is
//!   physics: whether the hand motion drives the free joint or pushes against
//!   its constraint or limit, whether a lock holds, how far the joint travels,
//!   and what perception makes of the recorded poses.
//! * **The hand** is a compliant velocity servo attached at X's centre: a
//!   rapier joint motor between a fixed base and X's body that drives the
//!   grasp point along the action direction at `push_speed` with at most
//!   `push_force` (or twists X about the action axis at `twist_speed` with at
//!   most `twist_torque`). Implicit motors stay stable for 10 g keys and 3 kg
//!   doors alike. Directions come from [`crate::geometry::actuation`].
//!   A twist is a torque: it turns a key (no friction) and swings a chain box
//!   about its hinge, but stays below the lever's friction (0.2 vs 0.5 N·m),
//!   which only `pushDown` (20 N at 7 cm from the pivot) overcomes.
//! * Magnitudes are chosen so that revealing actions travel past the detection
//!   threshold and wrong ones stay below the sensing threshold even with ±20 %
//!   force and ±0.1 direction jitter: joint friction (door hinge 3 N·m, drawer
//!   8 N, lever 0.5 N·m, chain prismatic 3 N, chain revolute
//!   0.2 N·m) exceeds the worst lateral component of a wrong push. Keys have no
//!   friction (nothing but a twist torques them about their axis; a friction
//!   motor on a 10 g body would fight the hand in the iterative solver).
//! * An action is `drive_steps` (45) steps of hand motion at 60 Hz followed by
//!   `settle_steps` (15) without it; all part poses are recorded at every step
//!   and classified by [`crate::perception`]. Before an action all velocities
//!   are zeroed (the robot waits for the object to come to rest).
//! * Actions whose first argument drives no joint (a plane, the frame, a box
//!   away from both joints) brace everything, so nothing is simulated.

mod scene;

use nalgebra::{Isometry3, Vector3};
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rapier3d::prelude::*;

use crate::error::SimError;
use crate::geometry::{Actuation, GeometrySnapshot, actuation};
use crate::perception::{Motion, Perception, PerceptionConfig, perceive};
use crate::sim::Simulator;
use crate::world::{
    Action, Belief, ConnId, JointKind, ObjectSpec, PartId, StepOutcome, World, WorldKind,
    WorldOptions,
};
use scene::{ActionWorld, Scene, axis_frame, to_pose};

/// Strength and speed of the robot's hand.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Actuator {
    /// Speed of the grasp point along the push direction (m/s).
    pub push_speed: f64,
    /// Force cap of a push (N).
    pub push_force: f64,
    /// Angular speed of a twist (rad/s).
    pub twist_speed: f64,
    /// Torque cap of a twist (N·m).
    pub twist_torque: f64,
}

impl Actuator {
    /// Defaults for the chain world.
    pub fn chain() -> Self {
        Self {
            push_speed: 0.3,
            push_force: 15.0,
            twist_speed: 3.0,
            twist_torque: 0.6,
        }
    }

    /// Defaults for the furniture world.
    pub fn furniture() -> Self {
        Self {
            push_speed: 0.6,
            push_force: 20.0,
            twist_speed: 4.0,
            twist_torque: 0.2,
        }
    }
}

/// Random perturbations for robustness trials (all uniform, seeded).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Jitter {
    /// Relative force/torque cap change per action (0.2 = ±20 %).
    pub force: f64,
    /// Added to each component of the action direction before renormalising.
    pub direction: f64,
    /// Relative density change per part at reset.
    pub density: f64,
    /// Initial position offset of every movable body per axis (m).
    pub position: f64,
}

impl Default for Jitter {
    /// ±20 % force, ±0.1 direction, ±10 % density, ±2 mm position.
    fn default() -> Self {
        Self {
            force: 0.2,
            direction: 0.1,
            density: 0.1,
            position: 0.002,
        }
    }
}

/// Configuration of a [`PhysicsSim`]: [`PhysicsConfig::with_seed`] and the
/// `with_*` builders.
#[derive(Clone, Copy, Debug, PartialEq)]
#[non_exhaustive]
pub struct PhysicsConfig {
    /// Seed of all random choices (jitter).
    pub seed: u64,
    /// Reward and domain options.
    pub options: WorldOptions,
    /// Perturbations (`None` = exact, deterministic nominal physics).
    pub jitter: Option<Jitter>,
    /// Perception thresholds.
    pub perception: PerceptionConfig,
    /// Steps (at 60 Hz) during which the hand acts.
    pub drive_steps: usize,
    /// Steps after the hand let go.
    pub settle_steps: usize,
    /// Hand in the chain world.
    pub chain: Actuator,
    /// Hand in the furniture world.
    pub furniture: Actuator,
    /// rapier solver iterations (substeps) per step.
    pub solver_iterations: usize,
    /// Internal PGS iterations per substep (joint accuracy under load).
    pub pgs_iterations: usize,
}

impl Default for PhysicsConfig {
    fn default() -> Self {
        Self {
            seed: 0,
            options: WorldOptions::default(),
            jitter: None,
            perception: PerceptionConfig::default(),
            drive_steps: 45,
            settle_steps: 15,
            chain: Actuator::chain(),
            furniture: Actuator::furniture(),
            solver_iterations: 4,
            pgs_iterations: 1,
        }
    }
}

impl PhysicsConfig {
    /// Default configuration with a seed.
    pub fn with_seed(seed: u64) -> Self {
        Self {
            seed,
            ..Self::default()
        }
    }

    /// Reward and domain options.
    pub fn with_options(mut self, options: WorldOptions) -> Self {
        self.options = options;
        self
    }

    /// Perturbations (`None` = exact, deterministic nominal physics).
    pub fn with_jitter(mut self, jitter: Option<Jitter>) -> Self {
        self.jitter = jitter;
        self
    }

    /// Perception thresholds.
    pub fn with_perception(mut self, perception: PerceptionConfig) -> Self {
        self.perception = perception;
        self
    }

    /// Steps (at 60 Hz) during which the hand acts, and after it let go.
    pub fn with_steps(mut self, drive: usize, settle: usize) -> Self {
        self.drive_steps = drive;
        self.settle_steps = settle;
        self
    }

    /// rapier solver iterations per step and PGS iterations per substep.
    pub fn with_solver(mut self, solver_iterations: usize, pgs_iterations: usize) -> Self {
        self.solver_iterations = solver_iterations;
        self.pgs_iterations = pgs_iterations;
        self
    }
}

/// What happened during the last action (for tests, pictures and logs).
#[derive(Clone, Debug)]
pub struct ActionRecord {
    /// The action.
    pub action: Action,
    /// The hand motion (`None` when every body was braced).
    pub actuation: Option<Actuation>,
    /// Parts that were free to move.
    pub free_parts: Vec<PartId>,
    /// Per part, the poses at the start and after every step.
    pub trajectories: Vec<Vec<Isometry3<f64>>>,
    /// Joint coordinates before the action, per connection (`None` = rigid).
    pub coords_before: Vec<Option<f64>>,
    /// Joint coordinates after the action.
    pub coords_after: Vec<Option<f64>>,
    /// Largest |change| of each joint coordinate during the action.
    pub coords_max_change: Vec<Option<f64>>,
    /// Perception of every attached pair.
    pub perception: Perception,
}

/// The rapier simulator.
pub struct PhysicsSim {
    config: PhysicsConfig,
    world: World,
    belief: Belief,
    scene: Scene,
    rng: ChaCha8Rng,
    unlocked: Vec<bool>,
    last: Option<ActionRecord>,
}

impl std::fmt::Debug for PhysicsSim {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("PhysicsSim")
            .field("world", &self.world.spec())
            .field("belief", &self.belief)
            .field("unlocked", &self.unlocked)
            .finish_non_exhaustive()
    }
}

impl PhysicsSim {
    /// A simulator for `object`.
    pub fn new(object: &ObjectSpec, config: PhysicsConfig) -> Self {
        let mut rng = ChaCha8Rng::seed_from_u64(config.seed);
        let world = World::new(object, config.options);
        let (scene, unlocked) = Self::build(&world, &config, &mut rng);
        Self {
            belief: Belief::new(&world),
            config,
            world,
            scene,
            rng,
            unlocked,
            last: None,
        }
    }

    fn build(world: &World, config: &PhysicsConfig, rng: &mut ChaCha8Rng) -> (Scene, Vec<bool>) {
        let unlocked: Vec<bool> = world
            .connections()
            .iter()
            .map(|c| c.locked_until.is_none())
            .collect();
        let solver = (config.solver_iterations, config.pgs_iterations);
        let scene = Scene::build(world, config.jitter.as_ref(), solver, rng);
        (scene, unlocked)
    }

    /// The configuration.
    pub fn config(&self) -> &PhysicsConfig {
        &self.config
    }

    /// Current pose of every part (indexed by `PartId`).
    pub fn part_poses(&self) -> Vec<Isometry3<f64>> {
        self.scene.part_poses()
    }

    /// Current coordinate of a joint (rad / m; 0 at rest; `None` for rigid connections).
    pub fn joint_coordinate(&self, c: ConnId) -> Option<f64> {
        self.scene.coordinate(c.index())
    }

    /// Whether a joint is unlocked (always true for joints without a lock).
    pub fn is_unlocked(&self, c: ConnId) -> bool {
        self.unlocked.get(c.index()).copied().unwrap_or(false)
    }

    /// Record of the last action.
    pub fn last_action(&self) -> Option<&ActionRecord> {
        self.last.as_ref()
    }

    /// Drawable geometry of the current configuration.
    pub fn snapshot(&self) -> GeometrySnapshot {
        GeometrySnapshot::new(&self.world, &self.part_poses())
    }

    fn actuator(&self) -> Actuator {
        match self.world.kind() {
            WorldKind::Chain => self.config.chain,
            WorldKind::Furniture => self.config.furniture,
        }
    }

    /// Bodies free to move for an action on `x` (see module docs).
    fn free_bodies(&self, x: PartId) -> Vec<bool> {
        let n = self.scene.body_count();
        let mut free = vec![false; n];
        let Some(&bx) = self.scene.body_of_part.get(x.index()) else {
            return free;
        };
        let edges: Vec<(ConnId, usize, usize)> = self
            .world
            .connections()
            .iter()
            .filter(|c| c.kind != JointKind::Rigid)
            .map(|c| {
                (
                    c.id,
                    self.scene.body_of_part[c.a.index()],
                    self.scene.body_of_part[c.b.index()],
                )
            })
            .collect();
        for j in self.world.local_joints(x) {
            let mut seen = vec![false; n];
            let mut stack = vec![bx];
            seen[bx] = true;
            while let Some(b) = stack.pop() {
                free[b] = true;
                for &(c, u, v) in &edges {
                    if c == j {
                        continue;
                    }
                    let next = if u == b {
                        v
                    } else if v == b {
                        u
                    } else {
                        continue;
                    };
                    if !seen[next] {
                        seen[next] = true;
                        stack.push(next);
                    }
                }
            }
        }
        for (f, g) in free.iter_mut().zip(&self.scene.grounded) {
            *f &= !g;
        }
        free
    }

    fn coords(&self) -> Vec<Option<f64>> {
        (0..self.world.connections().len())
            .map(|c| self.scene.coordinate(c))
            .collect()
    }

    /// Opens every lock whose unlocking joint has moved past its threshold in
    /// the configuration `bp` (body poses); returns the connections unlocked.
    fn check_unlocks(&mut self, bp: &[Isometry3<f64>]) -> Vec<usize> {
        let mut opened = Vec::new();
        for c in self.world.connections() {
            let i = c.id.index();
            if self.unlocked[i] {
                continue;
            }
            let Some(u) = c.locked_until else { continue };
            let threshold = self.world.layout().joints[u.index()]
                .as_ref()
                .map_or(f64::INFINITY, |j| j.unlock_threshold);
            if self
                .scene
                .coordinate_with(u.index(), bp)
                .is_some_and(|q| q.abs() >= threshold)
            {
                self.unlocked[i] = true;
                opened.push(i);
            }
        }
        opened
    }

    fn jittered(&mut self, act: Actuation) -> (Actuation, f64) {
        let Some(j) = self.config.jitter else {
            return (act, 1.0);
        };
        let mut jit = |v: Vector3<f64>| -> Vector3<f64> {
            if j.direction <= 0.0 {
                return v;
            }
            let d = Vector3::new(
                self.rng.random_range(-j.direction..=j.direction),
                self.rng.random_range(-j.direction..=j.direction),
                self.rng.random_range(-j.direction..=j.direction),
            );
            (v + d).try_normalize(1e-9).unwrap_or(v)
        };
        let act = match act {
            Actuation::Push { point, dir } => Actuation::Push {
                point,
                dir: jit(dir),
            },
            Actuation::Twist { point, axis } => Actuation::Twist {
                point,
                axis: jit(axis),
            },
        };
        let scale = if j.force > 0.0 {
            1.0 + self.rng.random_range(-j.force..=j.force)
        } else {
            1.0
        };
        (act, scale)
    }

    fn simulate(&mut self, a: &Action) -> ActionRecord {
        let poses0 = self.scene.part_poses();
        let coords_before = self.coords();
        let free = self.free_bodies(a.x);
        let free_parts: Vec<PartId> = self
            .world
            .parts()
            .iter()
            .filter(|p| free[self.scene.body_of_part[p.id.index()]])
            .map(|p| p.id)
            .collect();
        let mut trajectories: Vec<Vec<Isometry3<f64>>> = poses0.iter().map(|p| vec![*p]).collect();
        let mut max_change: Vec<Option<f64>> =
            coords_before.iter().map(|c| c.map(|_| 0.0)).collect();
        let mut actuation_used = None;
        if free.iter().any(|f| *f) {
            let locked: Vec<bool> = self.unlocked.iter().map(|u| !u).collect();
            let mut aw = ActionWorld::new(&self.scene, &free, &locked);
            let (act, scale) = self.jittered(actuation(&self.world, &poses0, a));
            actuation_used = Some(act);
            let hand = self.attach_hand(&mut aw, a.x, &act, scale);
            let steps = self.config.drive_steps + self.config.settle_steps;
            let mut bp = self.scene.body_pose.clone();
            for s in 0..steps {
                if s == self.config.drive_steps
                    && let Some(h) = hand
                {
                    aw.physics.remove_impulse_joint(h);
                }
                aw.physics.step();
                bp = aw.body_poses(&self.scene);
                for c in self.check_unlocks(&bp) {
                    aw.unlock(&self.scene, c);
                }
                for (t, p) in trajectories.iter_mut().zip(self.scene.part_poses_with(&bp)) {
                    t.push(p);
                }
                for (c, (m, before)) in max_change.iter_mut().zip(&coords_before).enumerate() {
                    if let (Some(m), Some(before), Some(now)) =
                        (m.as_mut(), before, self.scene.coordinate_with(c, &bp))
                    {
                        *m = f64::max(*m, (now - before).abs());
                    }
                }
            }
            self.scene.body_pose = bp;
        }
        let perception = perceive(&self.world, &trajectories, &self.config.perception);
        ActionRecord {
            action: *a,
            actuation: actuation_used,
            free_parts,
            trajectories,
            coords_after: self.coords(),
            coords_before,
            coords_max_change: max_change,
            perception,
        }
    }

    /// Attaches the hand (a motorised, otherwise free joint from a fixed base to
    /// X's body) that drives the grasp point.
    fn attach_hand(
        &self,
        aw: &mut ActionWorld,
        x: PartId,
        act: &Actuation,
        scale: f64,
    ) -> Option<ImpulseJointHandle> {
        let act_cfg = self.actuator();
        let body = self.scene.body_of_part[x.index()];
        let handle = aw.handles.get(body).copied().flatten()?;
        let (point, axis, joint_axis, speed, cap) = match *act {
            Actuation::Push { point, dir } => (
                point,
                dir,
                JointAxis::LinX,
                act_cfg.push_speed,
                act_cfg.push_force * scale,
            ),
            Actuation::Twist { point, axis } => (
                point,
                axis,
                JointAxis::AngX,
                act_cfg.twist_speed,
                act_cfg.twist_torque * scale,
            ),
        };
        let w = axis_frame(point.coords, &axis);
        let frame2 = self.scene.body_pose[body].inverse() * w;
        let joint = GenericJointBuilder::new(JointAxesMask::empty())
            .local_frame1(to_pose(&w))
            .local_frame2(to_pose(&frame2))
            .motor_velocity(joint_axis, speed as f32, scene::MOTOR_STIFFNESS)
            .motor_max_force(joint_axis, cap as f32)
            .contacts_enabled(false)
            .build();
        Some(aw.physics.insert_impulse_joint(aw.hand_base, handle, joint))
    }
}

impl Simulator for PhysicsSim {
    fn reset(&mut self, object: &ObjectSpec) {
        self.world = World::new(object, self.config.options);
        let (scene, unlocked) = Self::build(&self.world, &self.config, &mut self.rng);
        self.scene = scene;
        self.unlocked = unlocked;
        self.belief = Belief::new(&self.world);
        self.last = None;
    }

    fn world(&self) -> &World {
        &self.world
    }

    fn belief(&self) -> &Belief {
        &self.belief
    }

    fn step(&mut self, a: &Action) -> Result<StepOutcome, SimError> {
        self.world.validate(a)?;
        let record = self.simulate(a);
        let cfg = self.config.perception;
        let detections = record.perception.detections(&cfg);
        let moved = record.perception.moved();
        let out = self.belief.apply(&self.world, &detections, moved);
        self.last = Some(record);
        Ok(out)
    }
}

/// Classification of one connection's motion in the last action (helper for tests/logs).
pub fn motion_of(record: &ActionRecord, c: ConnId) -> Option<Motion> {
    record.perception.motions.get(c.index()).copied()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn physics_sim_is_send() {
        fn assert_send<T: Send>() {}
        assert_send::<PhysicsSim>();
    }
}
