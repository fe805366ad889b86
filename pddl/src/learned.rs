//! Learned rules as a deterministic PDDL domain (what AMLGym's metrics
//! read): the input domain with each operator's precondition and effect
//! taken from the rules of its action.
//!
//! The domain's actions must be its operators
//! ([`crate::ActionMode::Operators`]); each keeps its name and its
//! parameters (names, order, types). For an action with rules:
//!
//! * **several rules**: the first of the action in the rule set is used,
//!   which in a learned set is the one that explains the most experiences
//!   (the learner orders them so);
//! * **precondition**: the rule's context literals over the action's
//!   arguments, negated ones as `(not …)`; literals with a deictic reference
//!   (a variable that is no argument) are dropped (a flat STRIPS operator has
//!   no quantifiers) — except a variable `Y` with `is-c(Y)` in the context,
//!   the guard of the domain's constant `c`, which is written `c` — and so
//!   are type literals (the parameters' types say them), guards, `X != Y`
//!   literals and symbols that are no predicate of the input;
//! * **effect**: the most probable outcome's literals over the arguments,
//!   negated ones as deletes (its other outcomes and the noise outcome are
//!   dropped).
//!
//! An action without rules (none of its experiences was learned from) gets
//! what [`Unseen`] says: `(and)` for both, or a precondition that never
//! holds. `:negative-preconditions` is added to the
//! requirements when a precondition needs it.

use crate::ast::{self, At, AtomF, Effect, Formula, Term};
use crate::domain::{ActionMode, Domain};
use crate::print;
use relkin_engine::{Literal, SymbolId, VarId, Vocabulary};
use relkin_rules::{Rule, RuleSet};

/// What [`deterministic_domain`] writes for an operator that its rules do
/// not mention (an action no experience showed).
#[derive(Copy, Clone, Debug, Default, PartialEq, Eq)]
pub enum Unseen {
    /// `(and)` for the precondition and the effect: applicable everywhere,
    /// changing nothing — what a search with a simplicity bias says of an
    /// action it has no data on.
    #[default]
    Empty,
    /// Never applicable, no effect. The precondition is the conservative
    /// context of no experiences — every positive literal of an input
    /// predicate over the operator's parameters (each parameter's type a
    /// subtype of the argument's; a parameter may fill several arguments),
    /// which is what held in all of the action's zero pre-states and the
    /// initial hypothesis of SAM and OffLAM — and the negation of its first
    /// literal, so that no planner applies an action nothing is known of.
    /// (Without the contradiction the operator would have no effect, which
    /// unified-planning writes without `:effect` and Fast Downward then
    /// refuses; unified-planning drops an operator whose precondition
    /// contradicts itself.)
    Never,
}

/// The precondition of [`Unseen::Never`] for `params`: per input predicate
/// (in declaration order) every well-typed tuple of parameters
/// (lexicographic over the parameter list), then the negation of the first
/// (none if no predicate fits the parameters).
fn never(domain: &Domain, params: &[ast::TypedName]) -> Formula {
    let types = &domain.types;
    let ty = |name: &str| types.lookup(name).unwrap_or(crate::ir::TypeId::OBJECT);
    let mut pre = Vec::new();
    for p in &domain.ast.predicates {
        // Per argument, the parameters that may fill it.
        let fits: Vec<Vec<&ast::TypedName>> = p
            .params
            .iter()
            .map(|a| {
                params
                    .iter()
                    .filter(|x| types.is_subtype(ty(&x.ty), ty(&a.ty)))
                    .collect()
            })
            .collect();
        let fits: Vec<&[&ast::TypedName]> = fits.iter().map(Vec::as_slice).collect();
        pre.extend(crate::sim::product(&fits).into_iter().map(|args| {
            Formula::Atom(AtomF {
                pred: p.name.clone(),
                args: args.iter().map(|x| Term::Var(x.name.clone())).collect(),
                at: At::default(),
            })
        }));
    }
    if let Some(first) = pre.first().cloned() {
        pre.push(Formula::Not(Box::new(first), At::default()));
    }
    Formula::And(pre, At::default())
}

/// The predicate atom of `l` with the variables renamed by `names`, if
/// every argument is a named variable and the symbol is a predicate of
/// `input` that is no type predicate.
fn atom_of(
    vocab: &Vocabulary,
    input: &ast::Domain,
    skip: &[SymbolId],
    names: &[Option<Term>],
    l: &Literal,
) -> Option<(AtomF, bool)> {
    let Literal::Pred { atom, positive } = l else {
        return None;
    };
    if skip.contains(&atom.symbol) {
        return None;
    }
    let name = &vocab.symbol(atom.symbol).name;
    input.predicates.iter().find(|p| &p.name == name)?;
    let args = atom
        .args
        .iter()
        .map(|t| {
            let v: VarId = t.as_var()?;
            names.get(v.index())?.clone()
        })
        .collect::<Option<Vec<_>>>()?;
    Some((
        AtomF {
            pred: name.clone(),
            args,
            at: At::default(),
        },
        *positive,
    ))
}

/// The precondition and effect of `rule` over an operator's parameters and
/// the domain's constants (named through their guards, `skip`ped with the
/// type predicates). A negated atom that is ill-typed — some argument's
/// type is no subtype of the predicate's argument type, which typed
/// planners (unified-planning, Fast Downward) refuse — is dropped from the
/// precondition (the safe method writes the negation of every atom over
/// the arguments that never held).
fn render(
    domain: &Domain,
    skip: &[SymbolId],
    params: &[ast::TypedName],
    rule: &Rule,
) -> (Formula, Effect) {
    let (vocab, input, types) = (&domain.vocab, &domain.ast, &domain.types);
    let ty = |name: &str| types.lookup(name).unwrap_or(crate::ir::TypeId::OBJECT);
    // Variable → parameter (the first argument a variable fills), or the
    // constant `c` of a deictic variable `Y` with `is-c(Y)` in the context;
    // and its type.
    let n = rule.num_vars().max(params.len());
    let mut names: Vec<Option<Term>> = vec![None; n];
    let mut of_type = vec![crate::ir::TypeId::OBJECT; n];
    for (t, p) in rule.action.args.iter().zip(params) {
        if let Some(v) = t.as_var()
            && names[v.index()].is_none()
        {
            names[v.index()] = Some(Term::Var(p.name.clone()));
            of_type[v.index()] = ty(&p.ty);
        }
    }
    for l in &rule.context {
        if let Literal::Pred {
            atom,
            positive: true,
        } = l
            && let Some(&(c, _)) = domain.constant_guards.iter().find(|g| g.1 == atom.symbol)
            && let Some(v) = atom.args.first().and_then(|t| t.as_var())
            && names[v.index()].is_none()
        {
            names[v.index()] = Some(Term::Name(vocab.object_name(c).to_string()));
            of_type[v.index()] = domain.constant_type(c).unwrap_or(crate::ir::TypeId::OBJECT);
        }
    }
    let well_typed = |l: &Literal| {
        let Literal::Pred { atom, .. } = l else {
            return true;
        };
        let name = &vocab.symbol(atom.symbol).name;
        let Some(p) = input.predicates.iter().find(|p| &p.name == name) else {
            return true;
        };
        atom.args.iter().zip(&p.params).all(|(t, a)| {
            let (want, got) = (
                ty(&a.ty),
                t.as_var()
                    .map_or(crate::ir::TypeId::OBJECT, |v| of_type[v.index()]),
            );
            types.is_subtype(got, want)
        })
    };
    let pre: Vec<Formula> = rule
        .context
        .iter()
        .filter(|l| !l.is_negated_pred() || well_typed(l))
        .filter_map(|l| atom_of(vocab, input, skip, &names, l))
        .map(|(a, positive)| {
            if positive {
                Formula::Atom(a)
            } else {
                Formula::Not(Box::new(Formula::Atom(a)), At::default())
            }
        })
        .collect();
    let best = rule
        .outcomes
        .iter()
        .enumerate()
        .max_by(|(i, a), (j, b)| a.probability.total_cmp(&b.probability).then(j.cmp(i)))
        .map(|(_, o)| o);
    let eff: Vec<Effect> = best
        .map(|o| {
            o.literals
                .iter()
                .filter_map(|l| atom_of(vocab, input, skip, &names, l))
                .map(|(a, positive)| {
                    if positive {
                        Effect::Add(a)
                    } else {
                        Effect::Del(a, At::default())
                    }
                })
                .collect()
        })
        .unwrap_or_default();
    (
        Formula::And(pre, At::default()),
        Effect::And(eff, At::default()),
    )
}

/// The deterministic domain of `rules` (over `domain.vocab`) as PDDL text,
/// or why there is none (the domain's actions are not its operators).
/// Operators the rules do not mention are written as `unseen` says.
///
/// ```
/// use relkin_pddl::{Domain, learned::{Unseen, deterministic_domain}};
///
/// let d = Domain::from_text(
///     "(define (domain d) (:types t) (:predicates (p ?x - t) (q ?x - t))
///        (:action go :parameters (?x - t) :precondition (p ?x) :effect (and (q ?x) (not (p ?x)))))",
/// )?;
/// // The domain's exact rules, rendered back.
/// let text = deterministic_domain(&d, d.rules.as_ref().unwrap(), Unseen::Empty).unwrap();
/// assert!(text.contains(":precondition (and (p ?x))"), "{text}");
/// assert!(text.contains(":effect (and (not (p ?x)) (q ?x))"), "{text}");
/// // No rules: an action nothing was learned of.
/// let none = relkin_rules::RuleSet::default();
/// let text = deterministic_domain(&d, &none, Unseen::Never).unwrap();
/// assert!(text.contains(":precondition (and (p ?x) (q ?x) (not (p ?x)))"), "{text}");
/// assert!(text.contains(":effect (and)"), "{text}");
/// # Ok::<(), relkin_pddl::PddlError>(())
/// ```
pub fn deterministic_domain(
    domain: &Domain,
    rules: &RuleSet,
    unseen: Unseen,
) -> Result<String, String> {
    if domain.mode != ActionMode::Operators {
        return Err(format!(
            "domain `{}`: its actions are not its operators, so the rules have no operator to fill",
            domain.name()
        ));
    }
    let vocab = &domain.vocab;
    let mut skip: Vec<SymbolId> = domain.types.predicate.iter().flatten().copied().collect();
    skip.extend(domain.constant_guards.iter().map(|&(_, s)| s));
    skip.extend(domain.object_predicate);
    let mut out = domain.ast.clone();
    let mut negative = false;
    for a in &mut out.actions {
        let rule = vocab
            .lookup(&a.name)
            .and_then(|sym| rules.rules_for(sym).next())
            .map(|(_, r)| r);
        let (pre, eff) = match rule {
            Some(r) => render(domain, &skip, &a.params, r),
            None => (
                match unseen {
                    Unseen::Empty => Formula::And(Vec::new(), At::default()),
                    Unseen::Never => never(domain, &a.params),
                },
                Effect::And(Vec::new(), At::default()),
            ),
        };
        if let Formula::And(xs, _) = &pre {
            negative |= xs.iter().any(|f| matches!(f, Formula::Not(..)));
        }
        a.precondition = Some(pre);
        a.effect = Some(eff);
    }
    let mut require = |r: &str| {
        if !out.requirements.iter().any(|x| x == r) {
            out.requirements.push(r.into());
        }
    };
    if negative {
        require(":negative-preconditions");
    }
    if !out.types.is_empty() {
        require(":typing");
    }
    Ok(print::domain(&out))
}

#[cfg(test)]
mod tests {
    use super::*;
    use relkin_engine::{Atom, Term as RTerm};
    use relkin_rules::Outcome;

    #[test]
    fn ill_typed_negations_are_dropped_from_the_precondition() {
        let d = Domain::from_text(
            "(define (domain g) (:requirements :typing) (:types rob loc - object dock - loc)
               (:predicates (at ?r - rob ?l - loc) (gold ?l - loc) (free ?d - dock))
               (:action move :parameters (?r - rob ?from - loc ?to - loc)
                 :precondition (at ?r ?from) :effect (and (at ?r ?to) (not (at ?r ?from)))))",
        )
        .unwrap();
        let sym = |n: &str| d.vocab.lookup(n).unwrap();
        let x = |i: u32| RTerm::var(VarId(i));
        let mut rule = Rule::empty(Rule::action_pattern(sym("move"), 3));
        rule.context = vec![
            Literal::pos(Atom::new(sym("at"), [x(0), x(1)])),
            Literal::neg(Atom::new(sym("gold"), [x(2)])),
            // A location where a robot belongs, and a robot as a location:
            // ill-typed.
            Literal::neg(Atom::new(sym("at"), [x(1), x(2)])),
            Literal::neg(Atom::new(sym("at"), [x(0), x(0)])),
            Literal::neg(Atom::new(sym("at"), [x(0), x(2)])),
            // A location may be a dock, but typed planners want a dock.
            Literal::neg(Atom::new(sym("free"), [x(2)])),
        ];
        rule.outcomes = vec![Outcome {
            literals: vec![
                Literal::pos(Atom::new(sym("at"), [x(0), x(2)])),
                Literal::neg(Atom::new(sym("at"), [x(0), x(1)])),
            ],
            probability: 1.0,
            reward: None,
        }];
        rule.noise = 0.0;
        let rules = RuleSet {
            rules: vec![rule],
            ..RuleSet::default()
        };
        let text = deterministic_domain(&d, &rules, Unseen::Never).unwrap();
        assert!(
            text.contains(":precondition (and (at ?r ?from) (not (gold ?to)) (not (at ?r ?to)))"),
            "{text}"
        );
        assert!(text.contains(":negative-preconditions"), "{text}");
        // What is written parses back.
        Domain::from_text(&text).unwrap();
    }
}
