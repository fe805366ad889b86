//! State rewards from goals: the engine's [`Goal`] (libPRADA reward files,
//! native `goal:` statements, PDDL problem goals) read as a reward function.

use crate::error::PlanError;
use relkin_engine::io::Goal;
use relkin_engine::{Literal, StateView, SymbolId, SymbolKind, Vocabulary};

/// What the state reward is.
#[derive(Clone, Debug, PartialEq)]
pub enum Target {
    /// No state reward (only the rules' outcome rewards count).
    Nothing,
    /// 1 in states where every literal holds (a goal), else 0.
    All(Vec<Literal>),
    /// The sum of the defined values of a function (its value for a 0-ary
    /// function).
    Maximize(SymbolId),
}

/// A compiled state reward.
#[derive(Clone, Debug, PartialEq)]
pub struct Reward {
    target: Target,
    /// The arity of the maximised function.
    arity: usize,
}

impl Reward {
    /// Compile a goal (`None`: no state reward). The literals of a goal must
    /// be ground state literals: positive or negated predicates, function
    /// comparisons or `f(..) =?`, over symbols that are not actions.
    pub fn new(vocab: &Vocabulary, goal: Option<&Goal>) -> Result<Reward, PlanError> {
        let mut arity = 0;
        let target = match goal {
            None => Target::Nothing,
            Some(Goal::Literal(l)) => Target::All(vec![check(vocab, l)?]),
            Some(Goal::All(ls)) => Target::All(
                ls.iter()
                    .map(|l| check(vocab, l))
                    .collect::<Result<_, _>>()?,
            ),
            Some(Goal::Maximize(f)) => {
                if f.index() >= vocab.num_symbols() || !vocab.symbol(*f).is_function() {
                    return Err(PlanError::BadGoal(format!(
                        "`maximize` needs a function symbol (id {})",
                        f.0
                    )));
                }
                arity = vocab.symbol(*f).arity as usize;
                Target::Maximize(*f)
            }
        };
        Ok(Reward { target, arity })
    }

    /// The target.
    pub fn target(&self) -> &Target {
        &self.target
    }

    /// The goal literals (empty without a goal conjunction).
    pub fn goal_literals(&self) -> &[Literal] {
        match &self.target {
            Target::All(ls) => ls,
            _ => &[],
        }
    }

    /// Are there goal states (a goal conjunction)?
    pub fn has_goal(&self) -> bool {
        matches!(self.target, Target::All(_))
    }

    /// Does the goal hold in `state` (always `false` without a goal)?
    pub fn goal_holds(&self, state: StateView<'_>) -> bool {
        match &self.target {
            Target::All(ls) => ls.iter().all(|l| holds(state, l)),
            _ => false,
        }
    }

    /// The state reward R(s).
    pub fn value(&self, state: StateView<'_>) -> f64 {
        match &self.target {
            Target::Nothing => 0.0,
            Target::All(_) => f64::from(u8::from(self.goal_holds(state))),
            Target::Maximize(f) => {
                let t = state.tuples(*f, self.arity);
                (0..t.len()).map(|i| t.value(i).get()).sum()
            }
        }
    }
}

fn check(vocab: &Vocabulary, l: &Literal) -> Result<Literal, PlanError> {
    let Some(a) = l.atom() else {
        return Err(PlanError::BadGoal(
            "`X != Y` is not a goal literal".to_string(),
        ));
    };
    if a.symbol.index() >= vocab.num_symbols() {
        return Err(PlanError::BadGoal(format!(
            "unknown symbol id {}",
            a.symbol.0
        )));
    }
    let s = vocab.symbol(a.symbol);
    if s.kind == SymbolKind::Action {
        return Err(PlanError::BadGoal(format!(
            "`{}` is an action, not a state literal",
            s.name
        )));
    }
    if !a.is_ground() {
        return Err(PlanError::BadGoal(format!(
            "goal literal over `{}` has variables",
            s.name
        )));
    }
    if a.args.len() != s.arity as usize {
        return Err(PlanError::BadGoal(format!(
            "`{}` has arity {}, the goal gives it {} arguments",
            s.name,
            s.arity,
            a.args.len()
        )));
    }
    if matches!(l, Literal::Offset { .. }) {
        return Err(PlanError::BadGoal(format!(
            "`{} +=` is a change, not a goal literal",
            s.name
        )));
    }
    Ok(l.clone())
}

/// Does the ground literal `l` hold in `state` (closed world)? Literals with
/// variables never hold.
pub fn holds(state: StateView<'_>, l: &Literal) -> bool {
    let ground =
        |a: &relkin_engine::Atom| -> Option<smallvec::SmallVec<[relkin_engine::ObjectId; 3]>> {
            a.args.iter().map(|t| t.as_obj()).collect()
        };
    match l {
        Literal::Pred { atom, positive } => {
            ground(atom).is_some_and(|args| state.contains(atom.symbol, &args) == *positive)
        }
        Literal::Cmp { atom, cmp, value } => ground(atom).is_some_and(|args| {
            state
                .value(atom.symbol, &args)
                .is_some_and(|v| cmp.holds(v, *value))
        }),
        Literal::AnyValue { atom } => {
            ground(atom).is_some_and(|args| state.value(atom.symbol, &args).is_some())
        }
        Literal::Distinct(a, b) => a.as_obj().is_some() && b.as_obj().is_some() && a != b,
        Literal::Offset { .. } => false,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use relkin_engine::{Atom, Cmp, Fact, Range, State, Term, Value};

    #[test]
    fn goals_hold_by_the_closed_world() {
        let mut v = Vocabulary::new();
        let on = v
            .declare("on", 2, SymbolKind::Primitive, Range::Binary)
            .unwrap();
        let size = v
            .declare("size", 1, SymbolKind::Primitive, Range::Integers)
            .unwrap();
        let act = v
            .declare("go", 0, SymbolKind::Action, Range::Binary)
            .unwrap();
        let (a, b) = (v.intern_object("a"), v.intern_object("b"));
        let s = State::new(vec![Fact::pred(on, [a, b]), Fact::func(size, [a], 3i64)]).unwrap();
        let at = |x, y| Atom::new(on, [Term::obj(x), Term::obj(y)]);
        let goal = Goal::All(vec![
            Literal::pos(at(a, b)),
            Literal::neg(at(b, a)),
            Literal::Cmp {
                atom: Atom::new(size, [Term::obj(a)]),
                cmp: Cmp::Ge,
                value: Value(2.0),
            },
        ]);
        let r = Reward::new(&v, Some(&goal)).unwrap();
        assert!(r.goal_holds(s.view()));
        assert_eq!(r.value(s.view()), 1.0);
        let r = Reward::new(&v, Some(&Goal::Literal(Literal::pos(at(b, a))))).unwrap();
        assert!(!r.goal_holds(s.view()));
        let m = Reward::new(&v, Some(&Goal::Maximize(size))).unwrap();
        assert_eq!(m.value(s.view()), 3.0);
        assert!(!m.has_goal());
        // Not goals: an action, a variable, a change.
        let bad = [
            Goal::Literal(Literal::pos(Atom::new(act, []))),
            Goal::Literal(Literal::pos(Atom::new(
                on,
                [Term::obj(a), Term::var(relkin_engine::VarId(0))],
            ))),
            Goal::Literal(Literal::Offset {
                atom: Atom::new(size, [Term::obj(a)]),
                delta: Value(1.0),
            }),
            Goal::Maximize(on),
        ];
        for g in bad {
            assert!(
                matches!(Reward::new(&v, Some(&g)), Err(PlanError::BadGoal(_))),
                "{g:?}"
            );
        }
    }
}
