//! What planners return, as something that can be executed and evaluated:
//! a [`Policy`] chooses a [`Step`] in a state at a time step.

use crate::domain::Step;
use crate::error::PlanError;
use crate::space::{NodeId, Space};
use hashbrown::HashMap;
use std::rc::Rc;

/// A (possibly stateful) rule for choosing steps. Evaluation clones the
/// policy at every outcome branch, so internal state (e.g. the rest of a
/// plan) follows each branch separately.
pub trait Policy: Clone {
    /// The step to take in `node` at step `t` (may update internal state).
    fn act(&mut self, space: &mut Space<'_, '_>, node: NodeId, t: usize)
    -> Result<Step, PlanError>;

    /// Does the choice depend on `(node, t)` only? Evaluation then memoises
    /// values on `(node, t)`.
    fn markov(&self) -> bool {
        false
    }
}

/// An open-loop plan: step `t` of the list whatever happened (waiting after
/// its end). An action that no rule explains in the state it meets is still
/// executed, by the default rule.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Sequence(pub Vec<Step>);

impl Policy for Sequence {
    fn act(&mut self, _: &mut Space<'_, '_>, _: NodeId, t: usize) -> Result<Step, PlanError> {
        Ok(self.0.get(t).cloned().unwrap_or(Step::Noop))
    }
    fn markov(&self) -> bool {
        true
    }
}

/// A contingent plan: a step per `(state, t)`; waiting elsewhere. UCT's tree
/// and expectimax's optimum are returned as one.
#[derive(Clone, Debug, Default)]
pub struct Table {
    steps: Rc<HashMap<(NodeId, u32), Step>>,
}

impl Table {
    /// A table from its entries.
    pub fn new(steps: HashMap<(NodeId, u32), Step>) -> Table {
        Table {
            steps: Rc::new(steps),
        }
    }

    /// The step at `(node, t)`, if the table has one.
    pub fn get(&self, node: NodeId, t: usize) -> Option<&Step> {
        self.steps.get(&(node, t as u32))
    }

    /// Number of entries.
    pub fn len(&self) -> usize {
        self.steps.len()
    }

    /// Is the table empty?
    pub fn is_empty(&self) -> bool {
        self.steps.is_empty()
    }

    /// The steps along the most likely outcomes from `node` at step `t`, up
    /// to `horizon` (stopping at a terminal state or a missing entry;
    /// trailing waits dropped): the table's "plan" for display.
    pub fn principal(
        &self,
        space: &mut Space<'_, '_>,
        mut node: NodeId,
        mut t: usize,
        horizon: usize,
    ) -> Result<Vec<Step>, PlanError> {
        let mut out = Vec::new();
        while !space.terminal(node, t, horizon) {
            let Some(step) = self.get(node, t).cloned() else {
                break;
            };
            let branches = space.step(node, &step)?;
            out.push(step);
            let best =
                branches
                    .iter()
                    .filter(|b| !b.fail)
                    .fold(None::<crate::space::Branch>, |m, b| match m {
                        Some(m) if m.prob >= b.prob => Some(m),
                        _ => Some(*b),
                    });
            let Some(b) = best else { break };
            node = b.next;
            t += 1;
        }
        while out.last() == Some(&Step::Noop) {
            out.pop();
        }
        Ok(out)
    }
}

impl Policy for Table {
    fn act(&mut self, _: &mut Space<'_, '_>, node: NodeId, t: usize) -> Result<Step, PlanError> {
        Ok(self.get(node, t).cloned().unwrap_or(Step::Noop))
    }
    fn markov(&self) -> bool {
        true
    }
}
