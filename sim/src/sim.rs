//! The interface both simulators implement.

use crate::error::SimError;
use crate::world::{Action, Belief, ObjectSpec, PrimFact, StepOutcome, World, vocab::Literal};

/// A world the agent can act in: the symbolic twin ([`crate::symbolic::SymbolicSim`])
/// or the rapier world ([`crate::physics::PhysicsSim`]). Deterministic for a
/// given seed; `Send`, so independent runs can go on separate threads.
pub trait Simulator: Send {
    /// Starts a new episode with `object` (belief back to all-rigid, joints at rest).
    fn reset(&mut self, object: &ObjectSpec);

    /// The current object.
    fn world(&self) -> &World;

    /// The robot's current belief.
    fn belief(&self) -> &Belief;

    /// Executes one action and updates the belief. Errors (and changes nothing)
    /// for an action outside the world's argument domain.
    fn step(&mut self, a: &Action) -> Result<StepOutcome, SimError>;

    /// All legal ground actions.
    fn legal_actions(&self) -> Vec<Action> {
        self.world().legal_actions()
    }

    /// Whether every joint has been found.
    fn done(&self) -> bool {
        self.belief().all_found(self.world())
    }

    /// Primitive facts of the current state (perception + belief).
    fn primitive_facts(&self) -> Vec<PrimFact> {
        self.world().primitive_facts(self.belief())
    }

    /// Primitive facts of the current state as string literals (display).
    fn primitive_literals(&self) -> Vec<Literal> {
        self.world().primitive_literals(self.belief())
    }
}
