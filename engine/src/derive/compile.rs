//! Validation and compilation of definitions into matcher queries.

use super::MAX_DEFINITION_VARS;
use super::plan::{AggOp, Check, Eval, Kind, Projected, Rule};
use crate::ids::{SymbolId, VarId};
use crate::literal::{Atom, Literal, Term};
use crate::matcher::{NegationMode, Query};
use crate::vocab::{Definition, Quantifier, SymbolKind, VocabError, Vocabulary};

fn bad(vocab: &Vocabulary, head: SymbolId, reason: impl Into<String>) -> VocabError {
    VocabError::BadDefinition {
        name: vocab.symbol(head).name.clone(),
        reason: reason.into(),
    }
}

/// Bit mask of the variables of some literals.
fn var_mask(lits: &[Literal]) -> u64 {
    let mut m = 0u64;
    for l in lits {
        for v in l.vars() {
            m |= 1 << v.0;
        }
    }
    m
}

fn check_atom(
    vocab: &Vocabulary,
    head: SymbolId,
    atom: &Atom,
    function: bool,
) -> Result<(), VocabError> {
    if atom.symbol.index() >= vocab.num_symbols() {
        return Err(bad(
            vocab,
            head,
            format!("unknown symbol id {}", atom.symbol.0),
        ));
    }
    let s = vocab.symbol(atom.symbol);
    if s.arity as usize != atom.args.len() {
        return Err(bad(
            vocab,
            head,
            format!(
                "`{}` has arity {} but is used with {} argument(s)",
                s.name,
                s.arity,
                atom.args.len()
            ),
        ));
    }
    if s.kind == SymbolKind::Action {
        return Err(bad(
            vocab,
            head,
            format!("`{}` is an action symbol", s.name),
        ));
    }
    if function && !s.is_function() {
        return Err(bad(
            vocab,
            head,
            format!(
                "`{}` is a predicate; compare it with a positive or negated literal",
                s.name
            ),
        ));
    }
    if !function && s.is_function() {
        return Err(bad(
            vocab,
            head,
            format!(
                "`{}` is a function; use a comparison such as `{}(..)=v`",
                s.name, s.name
            ),
        ));
    }
    for t in &atom.args {
        if let Some(v) = t.as_var()
            && v.index() >= MAX_DEFINITION_VARS
        {
            return Err(bad(
                vocab,
                head,
                format!(
                    "variable {} out of range (at most {MAX_DEFINITION_VARS} variables)",
                    v.0
                ),
            ));
        }
    }
    Ok(())
}

/// Check the literals of a body; returns the number of variables (at least
/// the head's arity).
fn check_body(vocab: &Vocabulary, head: SymbolId, lits: &[Literal]) -> Result<usize, VocabError> {
    for l in lits {
        match l {
            Literal::Pred { atom, .. } => check_atom(vocab, head, atom, false)?,
            Literal::Cmp { atom, .. } | Literal::AnyValue { atom } => {
                check_atom(vocab, head, atom, true)?
            }
            Literal::Offset { .. } => {
                return Err(bad(
                    vocab,
                    head,
                    "offset literals (`+=`) cannot appear in a definition",
                ));
            }
            Literal::Distinct(a, b) => {
                for t in [a, b] {
                    if t.as_var().is_some_and(|v| v.index() >= MAX_DEFINITION_VARS) {
                        return Err(bad(vocab, head, "variable out of range"));
                    }
                }
            }
        }
    }
    let arity = vocab.symbol(head).arity as usize;
    let m = var_mask(lits);
    Ok(arity.max(64 - m.leading_zeros() as usize))
}

fn query(
    vocab: &Vocabulary,
    head: SymbolId,
    lits: &[Literal],
    nv: usize,
    bound: &[VarId],
) -> Result<Query, VocabError> {
    Query::new(lits, nv, bound, NegationMode::Existential)
        .map_err(|e| bad(vocab, head, e.to_string()))
}

fn require_range(vocab: &Vocabulary, head: SymbolId, binary: bool) -> Result<(), VocabError> {
    let s = vocab.symbol(head);
    if binary && s.is_function() {
        return Err(bad(
            vocab,
            head,
            format!(
                "a {} defines a predicate; the range must be binary",
                s.definition.as_ref().map_or("definition", |d| d.keyword())
            ),
        ));
    }
    if !binary && !s.is_function() {
        return Err(bad(
            vocab,
            head,
            format!(
                "a {} defines a function; the range must not be binary",
                s.definition.as_ref().map_or("definition", |d| d.keyword())
            ),
        ));
    }
    Ok(())
}

fn check_base(vocab: &Vocabulary, head: SymbolId, base: SymbolId) -> Result<(), VocabError> {
    if base.index() >= vocab.num_symbols() {
        return Err(bad(
            vocab,
            head,
            format!("unknown base symbol id {}", base.0),
        ));
    }
    if vocab.symbol(base).kind == SymbolKind::Action {
        return Err(bad(
            vocab,
            head,
            format!("base `{}` is an action symbol", vocab.symbol(base).name),
        ));
    }
    Ok(())
}

fn pos2(s: SymbolId, a: u32, b: u32) -> Literal {
    Literal::pos(Atom::new(s, [Term::var(VarId(a)), Term::var(VarId(b))]))
}

/// The bodies (one per rule) of a conjunction-like definition, with the
/// arity-2 distinctness literals added for existential conjunctions.
fn rule_bodies(vocab: &Vocabulary, head: SymbolId) -> Result<Vec<Vec<Literal>>, VocabError> {
    let sym = vocab.symbol(head);
    let arity = sym.arity as usize;
    match sym.definition.as_ref() {
        Some(Definition::Conjunction {
            quantifier: Quantifier::Exists,
            body,
        }) => {
            require_range(vocab, head, true)?;
            check_body(vocab, head, body)?;
            let mut body = body.clone();
            if arity == 2 {
                let m = var_mask(&body) | 0b11;
                let vars: Vec<u32> = (0..64).filter(|i| m & (1u64 << i) != 0).collect();
                for (i, &a) in vars.iter().enumerate() {
                    for &b in &vars[i + 1..] {
                        body.push(Literal::Distinct(Term::var(VarId(a)), Term::var(VarId(b))));
                    }
                }
            }
            Ok(vec![body])
        }
        Some(Definition::Clauses(clauses)) => {
            require_range(vocab, head, true)?;
            for (k, c) in clauses.iter().enumerate() {
                check_body(vocab, head, c)?;
                let positive: Vec<Literal> = c
                    .iter()
                    .filter(|l| {
                        l.is_positive_pred()
                            || matches!(l, Literal::Cmp { .. } | Literal::AnyValue { .. })
                    })
                    .cloned()
                    .collect();
                let m = var_mask(&positive);
                if let Some(v) = (0..arity).find(|&v| m & (1 << v) == 0) {
                    return Err(bad(
                        vocab,
                        head,
                        format!(
                            "clause {} is not range-restricted: head variable {} occurs in no positive body literal",
                            k + 1,
                            var_name(v)
                        ),
                    ));
                }
            }
            Ok(clauses.clone())
        }
        Some(Definition::TransClosure { base }) => {
            require_range(vocab, head, true)?;
            check_closure(vocab, head, *base)?;
            if vocab.symbol(*base).is_function() {
                return Err(bad(
                    vocab,
                    head,
                    "a recursive transitive closure needs a binary base predicate",
                ));
            }
            Ok(vec![
                vec![pos2(*base, 0, 1)],
                vec![pos2(head, 0, 2), pos2(*base, 2, 1)],
            ])
        }
        Some(d) => Err(bad(
            vocab,
            head,
            format!(
                "a {} cannot be defined recursively (only existential conjunctions, Datalog clauses and transitive closures can)",
                d.keyword()
            ),
        )),
        None => Err(bad(vocab, head, "derived symbol without definition")),
    }
}

fn var_name(v: usize) -> String {
    const NAMES: [&str; 6] = ["X", "Y", "Z", "V", "W", "U"];
    NAMES
        .get(v)
        .map_or_else(|| v.to_string(), |s| s.to_string())
}

fn check_closure(vocab: &Vocabulary, head: SymbolId, base: SymbolId) -> Result<(), VocabError> {
    check_base(vocab, head, base)?;
    if vocab.symbol(head).arity != 2 || vocab.symbol(base).arity != 2 {
        return Err(bad(
            vocab,
            head,
            "a transitive closure and its base must have arity 2",
        ));
    }
    Ok(())
}

/// Compile a rule; `scc` are the symbols of its recursive component (empty if
/// not recursive), whose literals get delta queries over shadow ids.
fn compile_rule(
    vocab: &Vocabulary,
    head: SymbolId,
    body: &[Literal],
    scc: &[SymbolId],
) -> Result<Rule, VocabError> {
    let arity = vocab.symbol(head).arity as usize;
    let nv = check_body(vocab, head, body)?;
    let q = query(vocab, head, body, nv, &[])?;
    let m = var_mask(body);
    let unbound_own = (0..arity).filter(|&v| m & (1 << v) == 0).collect();
    let shadow_base = vocab.num_symbols() as u32;
    let mut deltas = Vec::new();
    for (i, l) in body.iter().enumerate() {
        let Some(atom) = l.atom() else { continue };
        if !scc.contains(&atom.symbol) {
            continue;
        }
        if !l.is_positive_pred() {
            return Err(bad(
                vocab,
                head,
                format!(
                    "recursive reference to `{}` must be a positive literal",
                    vocab.symbol(atom.symbol).name
                ),
            ));
        }
        let mut lits = Vec::with_capacity(body.len());
        lits.push(Literal::pos(Atom {
            symbol: SymbolId(shadow_base + atom.symbol.0),
            args: atom.args.clone(),
        }));
        lits.extend(
            body.iter()
                .enumerate()
                .filter(|&(j, _)| j != i)
                .map(|(_, l)| l.clone()),
        );
        deltas.push(query(vocab, head, &lits, nv, &[])?);
    }
    Ok(Rule {
        head,
        arity,
        query: q,
        unbound_own,
        deltas,
    })
}

pub(super) fn compile_recursive(
    vocab: &Vocabulary,
    scc: &[SymbolId],
) -> Result<Vec<Rule>, VocabError> {
    let mut rules = Vec::new();
    for &head in scc {
        for body in rule_bodies(vocab, head)? {
            rules.push(compile_rule(vocab, head, &body, scc)?);
        }
    }
    Ok(rules)
}

fn projected(
    vocab: &Vocabulary,
    head: SymbolId,
    body: &[Literal],
) -> Result<Projected, VocabError> {
    let arity = vocab.symbol(head).arity as usize;
    let nv = check_body(vocab, head, body)?;
    let m = var_mask(body);
    Ok(Projected {
        query: query(vocab, head, body, nv, &[])?,
        own: (0..arity).filter(|&v| m & (1 << v) != 0).collect(),
    })
}

pub(super) fn compile_once(vocab: &Vocabulary, head: SymbolId) -> Result<Eval, VocabError> {
    let sym = vocab.symbol(head);
    let arity = sym.arity as usize;
    let def = sym
        .definition
        .as_ref()
        .ok_or_else(|| bad(vocab, head, "derived symbol without definition"))?;
    let kind = match def {
        Definition::Conjunction {
            quantifier: Quantifier::Exists,
            ..
        }
        | Definition::Clauses(_) => {
            let rules = rule_bodies(vocab, head)?
                .iter()
                .map(|b| compile_rule(vocab, head, b, &[]))
                .collect::<Result<_, _>>()?;
            Kind::Rules(rules)
        }
        Definition::Conjunction {
            quantifier: Quantifier::All,
            body,
        } => {
            require_range(vocab, head, true)?;
            let nv = check_body(vocab, head, body)?;
            let own: Vec<VarId> = (0..arity as u32).map(VarId).collect();
            let mut checks = Vec::with_capacity(body.len());
            for l in body {
                let (lit, check) = match l {
                    Literal::Pred {
                        atom,
                        positive: false,
                    } => (Literal::pos(atom.clone()), Check::NoneHolds),
                    other => {
                        let m = var_mask(std::slice::from_ref(other)) >> arity;
                        (
                            other.clone(),
                            Check::AllHold {
                                free: m.count_ones(),
                            },
                        )
                    }
                };
                checks.push((
                    query(vocab, head, std::slice::from_ref(&lit), nv, &own)?,
                    check,
                ));
            }
            Kind::Universal {
                checks,
                has_free: var_mask(body) >> arity != 0,
            }
        }
        Definition::TransClosure { base } => {
            require_range(vocab, head, true)?;
            check_closure(vocab, head, *base)?;
            Kind::Closure { base: *base }
        }
        Definition::Count { body } => {
            require_range(vocab, head, false)?;
            Kind::Count(projected(vocab, head, std::slice::from_ref(body))?)
        }
        Definition::Sum { base } | Definition::Avg { base } | Definition::Max { base } => {
            require_range(vocab, head, false)?;
            check_base(vocab, head, *base)?;
            if arity != 0 {
                return Err(bad(
                    vocab,
                    head,
                    format!("a {} must have arity 0", def.keyword()),
                ));
            }
            let op = match def {
                Definition::Sum { .. } => AggOp::Sum,
                Definition::Avg { .. } => AggOp::Avg,
                _ => AggOp::Max,
            };
            Kind::Aggregate {
                base: *base,
                base_arity: vocab.symbol(*base).arity as usize,
                op,
            }
        }
        Definition::FunctionDifference {
            first,
            second,
            restriction,
        } => {
            require_range(vocab, head, false)?;
            check_atom(vocab, head, first, true)?;
            check_atom(vocab, head, second, true)?;
            let mut all = restriction.clone();
            all.push(Literal::AnyValue {
                atom: first.clone(),
            });
            all.push(Literal::AnyValue {
                atom: second.clone(),
            });
            let nv = check_body(vocab, head, &all)?;
            let m = var_mask(restriction);
            let needed = var_mask(&all[restriction.len()..]) | ((1u64 << arity) - 1);
            if needed & !m != 0 {
                let v = (needed & !m).trailing_zeros() as usize;
                return Err(bad(
                    vocab,
                    head,
                    format!(
                        "variable {} is not bound by the restriction literals",
                        var_name(v)
                    ),
                ));
            }
            Kind::Difference {
                query: query(vocab, head, restriction, nv, &[])?,
                first: first.clone(),
                second: second.clone(),
            }
        }
        Definition::FunctionReward { value, body } => {
            require_range(vocab, head, false)?;
            Kind::Reward {
                value: *value,
                body: projected(vocab, head, body)?,
            }
        }
        Definition::FunctionChange { base } => {
            require_range(vocab, head, false)?;
            check_base(vocab, head, *base)?;
            let b = vocab.symbol(*base);
            if !b.is_function() || b.arity as usize != arity {
                return Err(bad(
                    vocab,
                    head,
                    format!("the base of a function_change must be a function of arity {arity}"),
                ));
            }
            Kind::Change { base: *base }
        }
    };
    Ok(Eval { head, arity, kind })
}
