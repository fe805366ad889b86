//! Planning traces in AMLGym's format and the transitions they hold.
//!
//! A trace is one s-expression
//!
//! ```text
//! (:trajectory
//!   (:state (clear b2) (on b2 b1) (handempty) …)
//!   (:action (pick_up b3))
//!   (:state …)
//!   …)
//! ```
//!
//! states and actions alternating, first and last a state; a state lists
//! its true atoms (closed world). Traces name no objects and no types: the
//! type of an object is the most specific of the types of the predicate and
//! operator arguments it fills (as OffLAM's adapter infers them), which must
//! lie on one line of the type hierarchy. [`transitions`] turns traces into
//! the domain's [`Transition`]s, with the static facts of relkin's states
//! (type facts, see [`crate::instance`]).

use crate::ast::{AtomF, OBJECT, Problem, Term, TypedName};
use crate::domain::Domain;
use crate::error::{LoadError, PddlError, read_file};
use crate::explore::Transition;
use crate::instance::Instance;
use crate::ir::TypeId;
use crate::parse;
use crate::sexpr::{self, SExpr};
use relkin_engine::io::Pos;
use relkin_engine::{GroundAtom, SymbolKind};
use std::collections::BTreeMap;
use std::path::Path;

/// One trace: `states[i]`, then `actions[i]`, then `states[i + 1]`.
#[derive(Clone, Debug, PartialEq)]
pub struct Trace {
    /// The states' true atoms, as written.
    pub states: Vec<Vec<AtomF>>,
    /// The actions, as written.
    pub actions: Vec<AtomF>,
    /// Where the trace starts.
    pub pos: Pos,
}

fn syntax(e: &SExpr, message: impl Into<String>) -> PddlError {
    PddlError::syntax(e.pos(), &e.shown(), message)
}

/// Read a trace from its text.
///
/// ```
/// let t = relkin_pddl::traces::parse_trace(
///     "(:trajectory (:state (a x)) (:action (go x y)) (:state (a y)))",
/// )?;
/// assert_eq!((t.states.len(), t.actions.len()), (2, 1));
/// assert_eq!(t.actions[0].pred, "go");
/// # Ok::<(), relkin_pddl::PddlError>(())
/// ```
pub fn parse_trace(text: &str) -> Result<Trace, PddlError> {
    let doc = sexpr::parse(text)?;
    let Some(top) = doc.exprs.first() else {
        return Err(PddlError::syntax(
            doc.end,
            "end of file",
            "expected `(:trajectory (:state …) (:action …) …)`, the file is empty",
        ));
    };
    if let Some(extra) = doc.exprs.get(1) {
        return Err(syntax(extra, "text after the `(:trajectory …)`"));
    }
    let items = match top.list() {
        Some(items) if top.head() == Some(":trajectory") => &items[1..],
        _ => {
            return Err(syntax(
                top,
                "expected `(:trajectory (:state …) (:action …) …)`",
            ));
        }
    };
    let mut t = Trace {
        states: Vec::new(),
        actions: Vec::new(),
        pos: top.pos(),
    };
    for it in items {
        match it.head() {
            Some(":state") if t.states.len() == t.actions.len() => {
                let atoms = it.list().expect("list")[1..]
                    .iter()
                    .map(parse::atom)
                    .collect::<Result<Vec<_>, _>>()?;
                t.states.push(atoms);
            }
            Some(":action") if t.states.len() == t.actions.len() + 1 => {
                match &it.list().expect("list")[1..] {
                    [a] => t.actions.push(parse::atom(a)?),
                    _ => return Err(syntax(it, "`(:action …)` holds one action `(name args…)`")),
                }
            }
            Some(":state") => return Err(syntax(it, "two states in a row (an action is missing)")),
            Some(":action") => {
                return Err(syntax(it, "an action must follow a state"));
            }
            _ => return Err(syntax(it, "expected `(:state …)` or `(:action …)`")),
        }
    }
    if t.states.is_empty() || t.states.len() != t.actions.len() + 1 {
        return Err(syntax(top, "a trace starts and ends with a state"));
    }
    Ok(t)
}

/// Read a trace file.
pub fn load_trace(path: &Path) -> Result<Trace, LoadError> {
    let text = read_file(path)?;
    parse_trace(&text).map_err(|e| LoadError::Pddl(e.in_file(Some(path))))
}

/// The object types of `trace` over `domain`: per object the most specific
/// type among those of the arguments it fills.
fn object_types(domain: &Domain, trace: &Trace) -> Result<BTreeMap<String, TypeId>, PddlError> {
    let types = &domain.types;
    let mut out: BTreeMap<String, TypeId> = BTreeMap::new();
    let mut note = |a: &AtomF, params: &[TypedName], what: &str| -> Result<(), PddlError> {
        if params.len() != a.args.len() {
            return Err(PddlError::invalid(
                a.at.0,
                &a.pred,
                format!(
                    "wrong number of arguments: {what} `{}` takes {}, got {}",
                    a.pred,
                    params.len(),
                    a.args.len()
                ),
            ));
        }
        for (t, p) in a.args.iter().zip(params) {
            let Term::Name(o) = t else {
                return Err(PddlError::invalid(
                    a.at.0,
                    t.text(),
                    "variables are not allowed in a trace",
                ));
            };
            let ty = types.lookup(&p.ty).unwrap_or(TypeId(0));
            let merged = match out.get(o) {
                None => ty,
                Some(&old) => types.meet(old, ty).ok_or_else(|| {
                    PddlError::invalid(
                        a.at.0,
                        o,
                        format!(
                            "object `{o}` fills arguments of types `{}` and `{}`, neither a subtype of the other",
                            types.name(old),
                            types.name(ty)
                        ),
                    )
                })?,
            };
            out.insert(o.clone(), merged);
        }
        Ok(())
    };
    for s in &trace.states {
        for a in s {
            let Some(p) = domain.ast.predicates.iter().find(|p| p.name == a.pred) else {
                return Err(PddlError::invalid(
                    a.at.0,
                    &a.pred,
                    format!("unknown predicate `{}`", a.pred),
                ));
            };
            note(a, &p.params, "predicate")?;
        }
    }
    for a in &trace.actions {
        let Some(op) = domain.ast.actions.iter().find(|x| x.name == a.pred) else {
            return Err(PddlError::invalid(
                a.at.0,
                &a.pred,
                format!("unknown operator `{}`", a.pred),
            ));
        };
        note(a, &op.params, "operator")?;
    }
    Ok(out)
}

/// The transitions of `traces` over `domain`, whose actions must be its
/// operators ([`crate::ActionMode::Operators`], the case of AMLGym's input
/// domains); objects are interned into `domain.vocab`. Each state is
/// resolved as the initial state of a problem with the trace's objects, so
/// that it holds the same static facts (types) as a problem's states. Every
/// constant of the domain gets its guard `is-<c>` first
/// ([`Domain::guard_all_constants`]), so that learned rules can name it.
pub fn transitions(domain: &mut Domain, traces: &[Trace]) -> Result<Vec<Transition>, PddlError> {
    domain.guard_all_constants();
    let mut out = Vec::new();
    for trace in traces {
        let types = object_types(domain, trace)?;
        let objects: Vec<TypedName> = types
            .iter()
            // The domain's constants are objects of every problem already,
            // with their declared types.
            .filter(|(name, _)| {
                domain
                    .vocab
                    .lookup_object(name)
                    .is_none_or(|o| domain.constant_type(o).is_none())
            })
            .map(|(name, &t)| TypedName {
                name: name.clone(),
                ty: if t.index() == 0 {
                    OBJECT.to_string()
                } else {
                    domain.types.name(t).to_string()
                },
                at: Default::default(),
            })
            .collect();
        let mut states = Vec::with_capacity(trace.states.len());
        for atoms in &trace.states {
            let p = Problem {
                name: "trace".into(),
                domain: domain.ast.name.clone(),
                objects: objects.clone(),
                init: atoms.clone(),
                goal: None,
                at: Default::default(),
            };
            states.push(Instance::resolve(domain, &p)?.init);
        }
        for (i, a) in trace.actions.iter().enumerate() {
            let sym = domain
                .vocab
                .lookup(&a.pred)
                .filter(|&s| domain.vocab.symbol(s).kind == SymbolKind::Action)
                .ok_or_else(|| {
                    PddlError::invalid(
                        a.at.0,
                        &a.pred,
                        format!("`{}` is not an action of the domain", a.pred),
                    )
                })?;
            let args = a.args.iter().map(|t| domain.vocab.intern_object(t.text()));
            out.push(Transition {
                pre: states[i].clone(),
                action: GroundAtom::new(sym, args.collect::<Vec<_>>()),
                post: states[i + 1].clone(),
                reward: None,
            });
        }
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    const DOMAIN: &str = "(define (domain bw) (:requirements :strips :typing)
      (:types block)
      (:predicates (on ?x - block ?y - block) (ontable ?x - block) (clear ?x - block)
                   (handempty) (holding ?x - block))
      (:action pick_up :parameters (?x - block) :precondition (and) :effect (and))
      (:action stack :parameters (?x - block ?y - block) :precondition (and) :effect (and)))";

    #[test]
    fn a_trace_becomes_transitions_with_type_facts() {
        let mut d = Domain::from_text(DOMAIN).unwrap();
        let t = parse_trace(
            "(:trajectory
              (:state (clear b1) (clear b2) (ontable b1) (ontable b2) (handempty))
              (:action (pick_up b1))
              (:state (clear b2) (ontable b2) (holding b1))
              (:action (stack b1 b2))
              (:state (clear b1) (on b1 b2) (ontable b2) (handempty)))",
        )
        .unwrap();
        let ts = transitions(&mut d, &[t]).unwrap();
        assert_eq!(ts.len(), 2);
        let block = d.vocab.lookup("block").unwrap();
        let b1 = d.vocab.lookup_object("b1").unwrap();
        // The type fact is static: in every state.
        for x in &ts {
            assert!(x.pre.contains(&GroundAtom::new(block, [b1])));
            assert!(x.post.contains(&GroundAtom::new(block, [b1])));
        }
        assert_eq!(d.vocab.symbol(ts[1].action.symbol).name, "stack");
        assert_eq!(ts[0].post, ts[1].pre);
    }

    #[test]
    fn bad_traces_are_located_errors() {
        let bad = |text: &str| parse_trace(text).unwrap_err().to_string();
        assert_eq!(
            bad("(:trajectory (:state (a)) (:state (b)))"),
            "1:27: two states in a row (an action is missing)"
        );
        assert_eq!(
            bad("(:trajectory (:state (a)) (:action (go)))"),
            "1:1: a trace starts and ends with a state"
        );
        assert_eq!(
            bad("(:plan)"),
            "1:1: expected `(:trajectory (:state …) (:action …) …)`"
        );
        let mut d = Domain::from_text(DOMAIN).unwrap();
        let t = parse_trace("(:trajectory (:state (clear b1 b2)) (:action (pick_up b1)) (:state))")
            .unwrap();
        assert_eq!(
            transitions(&mut d, &[t]).unwrap_err().to_string(),
            "1:22: wrong number of arguments: predicate `clear` takes 1, got 2"
        );
        let t = parse_trace("(:trajectory (:state (lost b1)) (:action (pick_up b1)) (:state))")
            .unwrap();
        assert_eq!(
            transitions(&mut d, &[t]).unwrap_err().to_string(),
            "1:22: unknown predicate `lost`"
        );
    }
}
