//! The 12 action symbols (docs/experiments.md §2.2), their argument domains and the
//! legal ground actions of a world.
//!
//! Directions (robot frame x right, y forward, z up):
//! * unary: `pushUp` +z, `pushDown` −z, `pushLeft` −x, `pushRight` +x,
//!   `pushForward` +y (away from the robot), `pushBackward` −y (a pull towards the robot);
//! * binary `(X, Y)`: `u` = unit vector from the centre of mass of X to the
//!   closest point on Y. `pushTowards` +u, `pullAway` −u,
//!   `pushPerpendicularForward/Backward` ±p with p the horizontal unit vector
//!   perpendicular to u whose y component is ≥ 0 (ties: x ≥ 0);
//!   `rotateClockwise/CounterClockwise`: a twist of X about the view axis `v`,
//!   clockwise as seen looking along `v` (i.e. +v / −v by the right-hand rule).
//!   The view axis is world-specific as in docs/experiments.md §3.3/§4.3: chain — from above
//!   (`v = −z`, yaw); furniture — along the X→Y line (`v = u`, the key axis).

use serde::{Deserialize, Serialize};

use super::{PartId, World};
use crate::error::SimError;

/// An action symbol.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
pub enum ActionKind {
    /// +z.
    PushUp,
    /// −z.
    PushDown,
    /// −x.
    PushLeft,
    /// +x.
    PushRight,
    /// +y (away from the robot).
    PushForward,
    /// −y (towards the robot).
    PushBackward,
    /// Along X → closest point of Y.
    PushTowards,
    /// Opposite of `pushTowards`.
    PullAway,
    /// Horizontal, perpendicular to X→Y, forward-pointing.
    PushPerpendicularForward,
    /// Opposite of `pushPerpendicularForward`.
    PushPerpendicularBackward,
    /// Clockwise twist of X (see module docs for the axis).
    RotateClockwise,
    /// Counter-clockwise twist of X.
    RotateCounterClockwise,
}

impl ActionKind {
    /// All 12 symbols, unary first, in the order of docs/experiments.md §2.2.
    pub const ALL: [ActionKind; 12] = [
        ActionKind::PushUp,
        ActionKind::PushDown,
        ActionKind::PushLeft,
        ActionKind::PushRight,
        ActionKind::PushForward,
        ActionKind::PushBackward,
        ActionKind::PushTowards,
        ActionKind::PullAway,
        ActionKind::PushPerpendicularForward,
        ActionKind::PushPerpendicularBackward,
        ActionKind::RotateClockwise,
        ActionKind::RotateCounterClockwise,
    ];

    /// libPRADA symbol name (camelCase).
    pub fn name(self) -> &'static str {
        match self {
            ActionKind::PushUp => "pushUp",
            ActionKind::PushDown => "pushDown",
            ActionKind::PushLeft => "pushLeft",
            ActionKind::PushRight => "pushRight",
            ActionKind::PushForward => "pushForward",
            ActionKind::PushBackward => "pushBackward",
            ActionKind::PushTowards => "pushTowards",
            ActionKind::PullAway => "pullAway",
            ActionKind::PushPerpendicularForward => "pushPerpendicularForward",
            ActionKind::PushPerpendicularBackward => "pushPerpendicularBackward",
            ActionKind::RotateClockwise => "rotateClockwise",
            ActionKind::RotateCounterClockwise => "rotateCounterClockwise",
        }
    }

    /// The symbol with this name.
    pub fn from_name(name: &str) -> Result<Self, SimError> {
        Self::ALL
            .into_iter()
            .find(|k| k.name() == name)
            .ok_or_else(|| SimError::UnknownAction(name.to_string()))
    }

    /// 1 for the six pushes in the robot frame, 2 for the local-frame actions.
    pub fn arity(self) -> usize {
        if (self as usize) < 6 { 1 } else { 2 }
    }

    /// Whether this is a twist (rotation) rather than a push.
    pub fn is_rotation(self) -> bool {
        matches!(
            self,
            ActionKind::RotateClockwise | ActionKind::RotateCounterClockwise
        )
    }
}

/// A ground action: symbol and arguments.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
pub struct Action {
    /// The symbol.
    pub kind: ActionKind,
    /// First argument (the acted part).
    pub x: PartId,
    /// Second argument (binary actions only).
    pub y: Option<PartId>,
}

impl Action {
    /// A unary action; errors for a binary symbol.
    pub fn unary(kind: ActionKind, x: PartId) -> Result<Self, SimError> {
        if kind.arity() != 1 {
            return Err(SimError::Arity {
                action: kind.name(),
                expected: 2,
                got: 1,
            });
        }
        Ok(Self { kind, x, y: None })
    }

    /// A binary action; errors for a unary symbol.
    pub fn binary(kind: ActionKind, x: PartId, y: PartId) -> Result<Self, SimError> {
        if kind.arity() != 2 {
            return Err(SimError::Arity {
                action: kind.name(),
                expected: 1,
                got: 2,
            });
        }
        Ok(Self {
            kind,
            x,
            y: Some(y),
        })
    }
}

impl World {
    /// Checks that `a` is a legal action here: arity, known parts, and for
    /// binary actions an attached ordered pair (any distinct pair with `all_pairs`).
    pub fn validate(&self, a: &Action) -> Result<(), SimError> {
        self.part(a.x)?;
        let got = 1 + usize::from(a.y.is_some());
        if got != a.kind.arity() {
            return Err(SimError::Arity {
                action: a.kind.name(),
                expected: a.kind.arity(),
                got,
            });
        }
        if let Some(y) = a.y {
            self.part(y)?;
            let ok = y != a.x && (self.options().all_pairs || self.attached(a.x, y));
            if !ok {
                return Err(SimError::IllegalAction(format!("{a:?}")));
            }
        }
        Ok(())
    }

    /// All legal ground actions, deterministic order: for each symbol (in
    /// [`ActionKind::ALL`] order) every part (unary) or every ordered pair of
    /// the domain (binary; connection order, `(a,b)` before `(b,a)`; with
    /// `all_pairs`, lexicographic). Chain of n boxes: `6n + 12(n−1)` actions.
    pub fn legal_actions(&self) -> Vec<Action> {
        let pairs = self.binary_domain();
        let mut out = Vec::with_capacity(6 * self.parts().len() + 6 * pairs.len());
        for kind in ActionKind::ALL {
            if kind.arity() == 1 {
                out.extend(self.parts().iter().map(|p| Action {
                    kind,
                    x: p.id,
                    y: None,
                }));
            } else {
                out.extend(pairs.iter().map(|&(x, y)| Action {
                    kind,
                    x,
                    y: Some(y),
                }));
            }
        }
        out
    }

    /// Ordered pairs on which binary actions are defined.
    pub fn binary_domain(&self) -> Vec<(PartId, PartId)> {
        if self.options().all_pairs {
            let ids: Vec<PartId> = self.parts().iter().map(|p| p.id).collect();
            ids.iter()
                .flat_map(|&x| ids.iter().filter(move |&&y| y != x).map(move |&y| (x, y)))
                .collect()
        } else {
            self.connections()
                .iter()
                .flat_map(|c| [(c.a, c.b), (c.b, c.a)])
                .collect()
        }
    }

    /// The action as a libPRADA literal: symbol name and object names.
    pub fn action_literal(&self, a: &Action) -> Result<(String, Vec<String>), SimError> {
        let mut args = vec![self.object_name(a.x)?.to_string()];
        if let Some(y) = a.y {
            args.push(self.object_name(y)?.to_string());
        }
        Ok((a.kind.name().to_string(), args))
    }

    /// Parses a literal produced by [`World::action_literal`] back into a legal action.
    pub fn parse_action(&self, name: &str, args: &[String]) -> Result<Action, SimError> {
        let kind = ActionKind::from_name(name)?;
        if args.len() != kind.arity() {
            return Err(SimError::Arity {
                action: kind.name(),
                expected: kind.arity(),
                got: args.len(),
            });
        }
        let x = self.part_by_name(&args[0])?;
        let y = match args.get(1) {
            Some(n) => Some(self.part_by_name(n)?),
            None => None,
        };
        let a = Action { kind, x, y };
        self.validate(&a)?;
        Ok(a)
    }
}
