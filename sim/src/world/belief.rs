//! The robot's belief about the joints (docs/experiments.md §2.1), step outcomes,
//! rewards and the episode reward (§2.3).

use serde::{Deserialize, Serialize};

use super::{ConnId, JointKind, PartId, World, WorldKind};

/// Belief state: for every attached pair the believed joint type (initially
/// rigid), plus the never-removed unary markers `isPrismatic`/`isRevolute`.
#[derive(Clone, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub struct Belief {
    joints: Vec<JointKind>,
    is_prismatic: Vec<bool>,
    is_revolute: Vec<bool>,
}

/// A joint newly detected by an action.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub struct Detection {
    /// The connection.
    pub conn: ConnId,
    /// The perceived joint type.
    pub kind: JointKind,
}

/// Result of one action.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct StepOutcome {
    /// ρ: +1 per newly detected joint, else −0.1 (plus the chain bonus when
    /// `bonus_in_experience` is set and this action completes the episode).
    pub reward: f64,
    /// Joints detected for the first time by this action.
    pub detected: Vec<Detection>,
    /// Connections whose relative motion exceeded the sensing threshold (known or not).
    pub moved: Vec<ConnId>,
    /// All joints of the object have been found.
    pub done: bool,
}

impl Belief {
    /// Initial belief for `world`: every connection rigid, no markers.
    pub fn new(world: &World) -> Self {
        Self {
            joints: vec![JointKind::Rigid; world.connections().len()],
            is_prismatic: vec![false; world.parts().len()],
            is_revolute: vec![false; world.parts().len()],
        }
    }

    /// Believed type of a connection (rigid for an unknown id).
    pub fn joint(&self, c: ConnId) -> JointKind {
        self.joints
            .get(c.index())
            .copied()
            .unwrap_or(JointKind::Rigid)
    }

    /// Believed types of all connections, indexed by `ConnId`.
    pub fn joints(&self) -> &[JointKind] {
        &self.joints
    }

    /// `isPrismatic(p)`.
    pub fn is_prismatic(&self, p: PartId) -> bool {
        self.is_prismatic.get(p.index()).copied().unwrap_or(false)
    }

    /// `isRevolute(p)`.
    pub fn is_revolute(&self, p: PartId) -> bool {
        self.is_revolute.get(p.index()).copied().unwrap_or(false)
    }

    /// Records a detection: `rigid(X,Y)` → `kind(X,Y)`, `isKind(X)`, `isKind(Y)`.
    /// Returns whether this was new (the pair was still believed rigid).
    pub fn record(&mut self, world: &World, d: Detection) -> bool {
        let Some(c) = world.connection(d.conn) else {
            return false;
        };
        if d.kind == JointKind::Rigid || self.joints[d.conn.index()] != JointKind::Rigid {
            return false;
        }
        self.joints[d.conn.index()] = d.kind;
        let marks = match d.kind {
            JointKind::Prismatic => &mut self.is_prismatic,
            _ => &mut self.is_revolute,
        };
        marks[c.a.index()] = true;
        marks[c.b.index()] = true;
        true
    }

    /// Number of connections believed non-rigid.
    pub fn found_count(&self) -> usize {
        self.joints
            .iter()
            .filter(|k| **k != JointKind::Rigid)
            .count()
    }

    /// Whether every true joint of `world` has been found.
    pub fn all_found(&self, world: &World) -> bool {
        world.joints().all(|c| self.joint(c.id) != JointKind::Rigid)
    }

    /// Applies detections, computes the reward and builds the outcome.
    pub fn apply(
        &mut self,
        world: &World,
        detections: &[Detection],
        moved: Vec<ConnId>,
    ) -> StepOutcome {
        let was_done = self.all_found(world);
        let detected: Vec<Detection> = detections
            .iter()
            .copied()
            .filter(|d| self.record(world, *d))
            .collect();
        let done = self.all_found(world);
        let o = world.options();
        let mut reward = if detected.is_empty() {
            o.step_cost
        } else {
            o.new_joint_reward * detected.len() as f64
        };
        if o.bonus_in_experience && world.kind() == WorldKind::Chain && done && !was_done {
            reward += o.chain_bonus;
        }
        StepOutcome {
            reward,
            detected,
            moved,
            done,
        }
    }
}

/// Episode reward (Σρ + bonus) / T over the step rewards of one episode.
///
/// The chain bonus (+5) is added when the rewards show that every joint was
/// found (the count of new-joint rewards equals the joint count), unless
/// `bonus_in_experience` is set (then it is already inside the rewards).
/// Returns 0 for an empty episode.
pub fn episode_reward(rewards: &[f64], world: &World) -> f64 {
    if rewards.is_empty() {
        return 0.0;
    }
    let o = world.options();
    let sum: f64 = rewards.iter().sum();
    let mut total = sum;
    if world.kind() == WorldKind::Chain && !o.bonus_in_experience {
        let found: f64 = rewards
            .iter()
            .filter(|r| **r > 0.0)
            .map(|r| (r / o.new_joint_reward).round())
            .sum();
        if found as usize >= world.joint_count() {
            total += o.chain_bonus;
        }
    }
    total / rewards.len() as f64
}
