//! How a rule set is read as a stochastic model, and what a planner
//! optimises (`docs/planning.md`, "Semantics").

use crate::error::PlanError;

/// What the noise outcome of a rule (and of the default rule) does.
///
/// A learned rule's noise outcome stands for "something the rule cannot
/// describe happened". Planning needs a concrete reading of it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum NoiseModel {
    /// The state does not change (the reference's successor sampler). The
    /// value of everything that follows a noise outcome is multiplied by
    /// `kappa` (in `[0, 1]`; `1` = no penalty, the reference's
    /// `noise_scaling_factor` for values below 1). Goal probabilities are not
    /// affected by `kappa`.
    NoChange {
        /// The value factor below a noise outcome.
        kappa: f64,
    },
    /// The episode fails: nothing more is gained after a noise outcome and
    /// the goal is not reached.
    Fail,
    /// The noise outcome is dropped and the other outcomes renormalised (a
    /// rule without other outcomes, or the default rule, then changes
    /// nothing).
    Renormalise,
}

impl Default for NoiseModel {
    fn default() -> Self {
        NoiseModel::NoChange { kappa: 1.0 }
    }
}

/// What is optimised over the horizon.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum Objective {
    /// A goal state ends the episode: its reward is received once, when it is
    /// first reached (the reference's UCT). With a `maximize` goal or no
    /// goal there are no goal states and this is [`Objective::Cumulative`].
    #[default]
    Absorbing,
    /// The state reward is received at every step `t = 0..=H` (the
    /// reference's PRADA and SST).
    Cumulative,
}

/// The model semantics and the objective shared by every planner and by the
/// exact evaluation.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Semantics {
    /// The reading of noise outcomes.
    pub noise: NoiseModel,
    /// The discount γ in `(0, 1]`: rewards at step `t` are weighted `γ^t`.
    pub discount: f64,
    /// Absorbing goal states or cumulative rewards.
    pub objective: Objective,
    /// Whether the rules' outcome rewards (`R` lines, `reward r` in native
    /// files) are received when an outcome occurs (at the step of the action,
    /// weighted `γ^t`).
    pub outcome_rewards: bool,
}

impl Default for Semantics {
    /// Noise = no change (κ = 1), γ = 0.95 (the reference demo's), absorbing
    /// goals, outcome rewards on.
    fn default() -> Self {
        Semantics {
            noise: NoiseModel::default(),
            discount: 0.95,
            objective: Objective::Absorbing,
            outcome_rewards: true,
        }
    }
}

impl Semantics {
    /// Check the parameters.
    pub fn validate(&self) -> Result<(), PlanError> {
        if !(self.discount > 0.0 && self.discount <= 1.0) {
            return Err(PlanError::parameter(format!(
                "the discount must be in (0, 1], got {}",
                self.discount
            )));
        }
        if let NoiseModel::NoChange { kappa } = self.noise
            && !(0.0..=1.0).contains(&kappa)
        {
            return Err(PlanError::parameter(format!(
                "the noise factor kappa must be in [0, 1], got {kappa}"
            )));
        }
        Ok(())
    }
}
