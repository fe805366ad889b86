//! Pieces shared by the libPRADA and the native readers and writers: literal
//! construction and checking, variable names, vocabulary validation, the goal
//! type, and equality helpers for round-trip tests.

use crate::experience::ExperienceSet;
use crate::ids::{SymbolId, VarId};
use crate::literal::{Args, Atom, Literal, Term};
use crate::value::{Cmp, Value};
use crate::vocab::{Definition, SymbolKind, Vocabulary};

/// The comparison written after a literal's closing parenthesis.
#[derive(Copy, Clone, Debug, PartialEq)]
pub enum RawCmp {
    /// A comparison with a value (`=`, `==`, `!=`, `<`, `<=`, `>`, `>=`).
    Cmp(Cmp, Value),
    /// `+= d` (or `-= d`, stored negated).
    Offset(Value),
    /// `=?`.
    Any,
}

/// Build a literal on `symbol` from its parsed pieces, checking the arity and
/// that the form fits the symbol's range (predicates: plain or negated, or
/// `=1`/`=0`; functions: a comparison, `=?` or `+=`). The error is a message
/// about the literal, to be located by the caller.
pub fn build_literal(
    vocab: &Vocabulary,
    symbol: SymbolId,
    negated: bool,
    args: Args,
    cmp: Option<RawCmp>,
) -> Result<Literal, String> {
    let s = vocab.symbol(symbol);
    if args.len() != s.arity as usize {
        return Err(format!(
            "wrong number of arguments: `{}` takes {}, got {}",
            s.name,
            s.arity,
            args.len()
        ));
    }
    let atom = Atom { symbol, args };
    if s.range.is_binary() {
        let positive = match cmp {
            None => true,
            Some(RawCmp::Cmp(Cmp::Eq, Value(1.0))) => true,
            Some(RawCmp::Cmp(Cmp::Eq, Value(0.0))) => false,
            Some(_) => {
                return Err(format!(
                    "`{}` is binary: it can only be negated (`-{}(…)`) or compared with `=1`/`=0`",
                    s.name, s.name
                ));
            }
        };
        if negated && cmp.is_some() {
            return Err(format!(
                "`{}`: a negated literal cannot also be compared",
                s.name
            ));
        }
        Ok(Literal::Pred {
            atom,
            positive: positive != negated,
        })
    } else {
        if negated {
            return Err(format!(
                "`{}` is a function: it cannot be negated (compare its value instead)",
                s.name
            ));
        }
        match cmp {
            None => Err(format!(
                "`{}` is a function: a comparison must follow, e.g. `{}(…)=1`",
                s.name, s.name
            )),
            Some(RawCmp::Cmp(cmp, value)) => Ok(Literal::Cmp { atom, cmp, value }),
            Some(RawCmp::Any) => Ok(Literal::AnyValue { atom }),
            Some(RawCmp::Offset(delta)) => Ok(Literal::Offset { atom, delta }),
        }
    }
}

/// The canonical native name of variable `i`: `X Y Z V W U`, then `X6`, `X7`, ….
pub fn var_name(i: VarId) -> String {
    const NAMES: [&str; 6] = ["X", "Y", "Z", "V", "W", "U"];
    match NAMES.get(i.index()) {
        Some(n) => (*n).to_string(),
        None => format!("X{}", i.0),
    }
}

/// The index a canonical native variable name stands for (`X`=0 … `U`=5,
/// `X<n>`=n), if it is one.
pub fn canonical_var(name: &str) -> Option<u32> {
    match name {
        "X" => Some(0),
        "Y" => Some(1),
        "Z" => Some(2),
        "V" => Some(3),
        "W" => Some(4),
        "U" => Some(5),
        _ => {
            let d = name.strip_prefix('X')?;
            if d.is_empty()
                || !d.bytes().all(|b| b.is_ascii_digit())
                || (d.len() > 1 && d.starts_with('0'))
            {
                return None;
            }
            d.parse().ok().filter(|&n| n <= MAX_VAR)
        }
    }
}

/// Largest variable index the readers accept.
pub const MAX_VAR: u32 = 1023;

/// The libPRADA name of variable `i` (`X Y Z V W U 6 7 8 9`), if it has one.
pub fn libprada_var_name(i: VarId) -> Option<&'static str> {
    const NAMES: [&str; 10] = ["X", "Y", "Z", "V", "W", "U", "6", "7", "8", "9"];
    NAMES.get(i.index()).copied()
}

/// The variable a libPRADA argument denotes (`X`…`U`, or a digit 0–9).
pub fn libprada_var(token: &str) -> Option<u32> {
    match token {
        "X" => Some(0),
        "Y" => Some(1),
        "Z" => Some(2),
        "V" => Some(3),
        "W" => Some(4),
        "U" => Some(5),
        _ if token.len() == 1 && token.as_bytes()[0].is_ascii_digit() => {
            Some(u32::from(token.as_bytes()[0] - b'0'))
        }
        _ => None,
    }
}

/// A goal (the planner's reward file): one ground literal, a conjunction of
/// ground literals, or a function to maximise.
#[derive(Clone, Debug, PartialEq)]
pub enum Goal {
    /// libPRADA type 0: reward 1 when the literal holds.
    Literal(Literal),
    /// libPRADA type 1: reward 1 when all literals hold.
    All(Vec<Literal>),
    /// libPRADA type 2: maximise the function.
    Maximize(SymbolId),
}

/// How transitions are laid out in a libPRADA data file.
#[derive(Copy, Clone, Debug, PartialEq, Eq, Hash)]
pub enum DataLayout {
    /// Blocks `pre / action / post [/ reward]` (`read_SAS_SAS`).
    SasSas,
    /// One trajectory `state / action / state / action / … / state` (`read_SASAS`).
    Sasas,
}

/// The experiences of a data file and how the file laid them out.
#[derive(Clone, Debug)]
pub struct DataFile {
    /// The experiences.
    pub experiences: ExperienceSet,
    /// The layout of the file (native files: [`DataLayout::SasSas`]).
    pub layout: DataLayout,
}

/// Check a vocabulary's derived definitions: every cycle of definitions must
/// consist of Datalog clauses only (libPRADA kinds may not be recursive), and
/// the clauses must be stratifiable. On failure returns the first symbol (in
/// declaration order) on an offending cycle, and a message.
pub fn check_definitions(vocab: &Vocabulary) -> Result<(), (SymbolId, String)> {
    let n = vocab.num_symbols();
    let deps: Vec<Vec<usize>> = (0..n)
        .map(|i| {
            let s = vocab.symbol(SymbolId::from(i));
            match (&s.kind, &s.definition) {
                (SymbolKind::Derived, Some(d)) => d
                    .dependencies()
                    .into_iter()
                    .map(|(q, _)| q.index())
                    .filter(|&q| {
                        q < n && vocab.symbol(SymbolId::from(q)).kind == SymbolKind::Derived
                    })
                    .collect(),
                _ => Vec::new(),
            }
        })
        .collect();
    for (i, comp) in strongly_connected(&deps).into_iter().enumerate() {
        let _ = i;
        let cyclic = comp.len() > 1 || deps[comp[0]].contains(&comp[0]);
        if !cyclic {
            continue;
        }
        let first = *comp.iter().min().expect("non-empty");
        let all_clauses = comp.iter().all(|&s| {
            matches!(
                vocab.symbol(SymbolId::from(s)).definition,
                Some(Definition::Clauses(_))
            )
        });
        if !all_clauses {
            let mut names: Vec<usize> = comp.clone();
            names.sort_unstable();
            let names: Vec<&str> = names
                .iter()
                .map(|&s| vocab.symbol(SymbolId::from(s)).name.as_str())
                .collect();
            return Err((
                SymbolId::from(first),
                format!(
                    "cyclic definition of `{}` (through {}); only Datalog clauses (`:-`) may be recursive",
                    vocab.symbol(SymbolId::from(first)).name,
                    names.join(", ")
                ),
            ));
        }
    }
    if let Err(e) = vocab.strata() {
        let culprit = match &e {
            crate::vocab::VocabError::NotStratifiable(name) => vocab.lookup(name),
            crate::vocab::VocabError::BadDefinition { name, .. } => vocab.lookup(name),
            _ => None,
        };
        return Err((culprit.unwrap_or(SymbolId(0)), e.to_string()));
    }
    Ok(())
}

/// Tarjan's strongly connected components (iterative, so deep graphs cannot
/// overflow the stack).
fn strongly_connected(g: &[Vec<usize>]) -> Vec<Vec<usize>> {
    let n = g.len();
    let mut index = vec![usize::MAX; n];
    let mut low = vec![0usize; n];
    let mut on_stack = vec![false; n];
    let mut stack = Vec::new();
    let mut out = Vec::new();
    let mut next = 0usize;
    for root in 0..n {
        if index[root] != usize::MAX {
            continue;
        }
        let mut work: Vec<(usize, usize)> = vec![(root, 0)];
        index[root] = next;
        low[root] = next;
        next += 1;
        stack.push(root);
        on_stack[root] = true;
        while let Some(&mut (v, ref mut k)) = work.last_mut() {
            if *k < g[v].len() {
                let w = g[v][*k];
                *k += 1;
                if index[w] == usize::MAX {
                    index[w] = next;
                    low[w] = next;
                    next += 1;
                    stack.push(w);
                    on_stack[w] = true;
                    work.push((w, 0));
                } else if on_stack[w] {
                    low[v] = low[v].min(index[w]);
                }
            } else {
                work.pop();
                if let Some(&(u, _)) = work.last() {
                    low[u] = low[u].min(low[v]);
                }
                if low[v] == index[v] {
                    let mut comp = Vec::new();
                    loop {
                        let w = stack.pop().expect("stack");
                        on_stack[w] = false;
                        comp.push(w);
                        if w == v {
                            break;
                        }
                    }
                    out.push(comp);
                }
            }
        }
    }
    out
}

/// Do two vocabularies have the same symbols (in the same order, with the
/// same definitions) and the same objects (in the same order)?
pub fn vocabularies_equal(a: &Vocabulary, b: &Vocabulary) -> bool {
    a.num_symbols() == b.num_symbols()
        && a.symbols().zip(b.symbols()).all(|((_, x), (_, y))| x == y)
        && a.num_objects() == b.num_objects()
        && (0..a.num_objects()).all(|i| {
            let o = crate::ids::ObjectId::from(i);
            a.object_name(o) == b.object_name(o)
        })
}

/// Do two experience sets hold the same experiences (actions, rewards,
/// weights, changes) over the same states, in the same order?
pub fn experience_sets_equal(a: &ExperienceSet, b: &ExperienceSet) -> bool {
    a.len() == b.len()
        && (0..a.len()).all(|i| {
            let (x, y) = (a.get(i), b.get(i));
            x.action == y.action
                && x.rewards.len() == y.rewards.len()
                && x.rewards
                    .iter()
                    .zip(&y.rewards)
                    .all(|(p, q)| p.to_bits() == q.to_bits())
                && x.weight.to_bits() == y.weight.to_bits()
                && x.change == y.change
                && a.pre(i) == b.pre(i)
                && a.post(i) == b.post(i)
        })
}

/// Do two experience sets over possibly different vocabularies hold the same
/// experiences, comparing symbols and objects by name (object ids depend on
/// the order in which a reader meets the objects)?
pub fn experience_sets_equivalent(
    va: &Vocabulary,
    a: &ExperienceSet,
    vb: &Vocabulary,
    b: &ExperienceSet,
) -> bool {
    type Named = (String, Vec<String>, u64);
    let named = |v: &Vocabulary, f: &crate::literal::Fact| -> Named {
        (
            v.symbol(f.atom.symbol).name.clone(),
            f.atom
                .args
                .iter()
                .map(|&o| v.object_name(o).to_string())
                .collect(),
            f.value.0.to_bits(),
        )
    };
    let state = |v: &Vocabulary, s: crate::state::StateView<'_>| -> Vec<Named> {
        let mut out: Vec<Named> = s.facts().map(|f| named(v, &f)).collect();
        out.sort();
        out
    };
    a.len() == b.len()
        && (0..a.len()).all(|i| {
            let (x, y) = (a.get(i), b.get(i));
            let act = |v: &Vocabulary, g: &crate::literal::GroundAtom| {
                named(
                    v,
                    &crate::literal::Fact {
                        atom: g.clone(),
                        value: Value(1.0),
                    },
                )
            };
            act(va, &x.action) == act(vb, &y.action)
                && x.rewards.len() == y.rewards.len()
                && x.rewards
                    .iter()
                    .zip(&y.rewards)
                    .all(|(p, q)| p.to_bits() == q.to_bits())
                && x.weight.to_bits() == y.weight.to_bits()
                && state(va, a.pre(i)) == state(vb, b.pre(i))
                && state(va, a.post(i)) == state(vb, b.post(i))
        })
}

/// Terms of a literal as variables, or `None` if one is an object.
pub fn all_vars(l: &Literal) -> bool {
    l.terms().iter().all(|t| t.is_var())
}

/// A term for variable `i`.
pub fn var(i: u32) -> Term {
    Term::var(VarId(i))
}

/// Write a range's name; an integer set as its values between `open` and
/// `close`, separated by `sep` (the two syntaxes differ only there).
pub(crate) fn write_range(
    r: &crate::vocab::Range,
    (open, sep, close): (&str, &str, &str),
    out: &mut String,
) {
    use crate::vocab::Range;
    use std::fmt::Write as _;
    match r {
        Range::Binary => out.push_str("binary"),
        Range::Integers => out.push_str("integers"),
        Range::Reals => out.push_str("reals"),
        Range::IntegerSet(v) => {
            out.push_str(open);
            for (i, x) in v.iter().enumerate() {
                if i > 0 {
                    out.push_str(sep);
                }
                let _ = write!(out, "{x}");
            }
            out.push_str(close);
        }
    }
}
