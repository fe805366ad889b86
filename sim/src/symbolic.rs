//! The pure-symbolic twin: the transition tables of docs/experiments.md §3.3
//! (chain) and §4.3 (furniture), no physics. Microseconds per action.
//!
//! A joint *moves* when an action in its "revealed by" row is applied and the
//! joint is unlocked; a lock opens permanently once the unlocking joint has
//! moved. A moving joint that is still believed rigid is detected (+1).
//!
//! Second arguments: in the chain every legal partner of the first argument
//! counts (the table's "any Y"). In the furniture world the second argument
//! of `pullAway(H, ·)` / `rotate…(K, ·)` must be the element's plane (with
//! `all_pairs`, the plane or the frame: both lie straight behind the handle).

use crate::sim::Simulator;
use crate::world::{
    Action, ActionKind, Belief, ConnId, HandleKind, ObjectSpec, PartId, Role, StepOutcome, World,
    WorldKind, WorldOptions,
};
use crate::{error::SimError, world::Detection};

/// The symbolic simulator.
#[derive(Clone, Debug)]
pub struct SymbolicSim {
    world: World,
    belief: Belief,
    /// Per connection: has this joint moved at least once (unlocks dependants).
    actuated: Vec<bool>,
}

impl SymbolicSim {
    /// A simulator for `object`.
    pub fn new(object: &ObjectSpec, options: WorldOptions) -> Self {
        let world = World::new(object, options);
        let belief = Belief::new(&world);
        let actuated = vec![false; world.connections().len()];
        Self {
            world,
            belief,
            actuated,
        }
    }

    /// Whether connection `c` is currently unlocked.
    pub fn unlocked(&self, c: ConnId) -> bool {
        self.world
            .connection(c)
            .and_then(|c| c.locked_until)
            .is_none_or(|u| self.actuated[u.index()])
    }

    /// The joint that `a` moves in the current state (the table lookup), if any.
    pub fn moved_joint(&self, a: &Action) -> Option<ConnId> {
        let j = table_joint(&self.world, a)?;
        self.unlocked(j).then_some(j)
    }
}

/// The row of the tables of docs/experiments.md §3.3/§4.3 that `a` belongs to, ignoring locks.
pub fn table_joint(world: &World, a: &Action) -> Option<ConnId> {
    use ActionKind::*;
    let x = world.parts().get(a.x.index())?;
    match world.kind() {
        WorldKind::Chain => {
            let n = world.parts().len();
            let ObjectSpec::Chain(spec) = world.spec() else {
                return None;
            };
            let k = spec.prismatic_k();
            let i = a.x.index() + 1; // 1-based box index
            if i == n
                && matches!(
                    a.kind,
                    PushForward
                        | PushBackward
                        | PushPerpendicularForward
                        | PushPerpendicularBackward
                        | RotateClockwise
                        | RotateCounterClockwise
                )
            {
                return Some(ConnId((n - 2) as u32));
            }
            if (i == k || i == k + 1)
                && matches!(a.kind, PushLeft | PushRight | PushTowards | PullAway)
            {
                return Some(ConnId((k - 1) as u32));
            }
            None
        }
        WorldKind::Furniture => {
            let e = x.element;
            let behind = |y: Option<PartId>| -> bool {
                let Some(y) = y else { return false };
                let plane = e.and_then(|e| world.element_plane(e));
                Some(y) == plane || (world.options().all_pairs && world.is_frame(y))
            };
            match x.role {
                Role::Handle => {
                    if x.handle == Some(HandleKind::Lever) && a.kind == PushDown {
                        return world
                            .connections()
                            .iter()
                            .find(|c| c.a == a.x)
                            .map(|c| c.id);
                    }
                    let opens = a.kind == PushBackward || (a.kind == PullAway && behind(a.y));
                    if opens { world.element_joint(e) } else { None }
                }
                Role::Key => {
                    let turns =
                        matches!(a.kind, RotateClockwise | RotateCounterClockwise) && behind(a.y);
                    if turns {
                        world
                            .connections()
                            .iter()
                            .find(|c| c.a == a.x)
                            .map(|c| c.id)
                    } else {
                        None
                    }
                }
                _ => None,
            }
        }
    }
}

impl Simulator for SymbolicSim {
    fn reset(&mut self, object: &ObjectSpec) {
        *self = SymbolicSim::new(object, *self.world.options());
    }

    fn world(&self) -> &World {
        &self.world
    }

    fn belief(&self) -> &Belief {
        &self.belief
    }

    fn step(&mut self, a: &Action) -> Result<StepOutcome, SimError> {
        self.world.validate(a)?;
        let mut detections = Vec::new();
        let mut moved = Vec::new();
        if let Some(j) = self.moved_joint(a) {
            self.actuated[j.index()] = true;
            moved.push(j);
            if let Some(c) = self.world.connection(j) {
                detections.push(Detection {
                    conn: j,
                    kind: c.kind,
                });
            }
        }
        Ok(self.belief.apply(&self.world, &detections, moved))
    }
}
