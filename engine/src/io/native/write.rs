//! Printing in the native syntax (canonical: `parse(print(x)) == x`).

use super::symbols::default_range;
use crate::experience::ExperienceSet;
use crate::ids::{ObjectId, VarId};
use crate::io::common::{Goal, var_name};
use crate::io::lexer::{fmt_f64, fmt_value, quote};
use crate::literal::{Atom, Fact, Literal, Term};
use crate::vocab::{Definition, Quantifier, Range, Symbol, SymbolKind, Vocabulary};
use std::fmt::Write as _;

/// An object name as written: bare when it is a lower-case word or starts
/// with a digit (`a`, `box_1`, `31`), quoted otherwise.
pub fn object_text(name: &str) -> std::borrow::Cow<'_, str> {
    let b = name.as_bytes();
    let simple = !b.is_empty()
        && (b[0].is_ascii_lowercase() || b[0].is_ascii_digit())
        && b.iter().all(|&c| c.is_ascii_alphanumeric() || c == b'_');
    if simple {
        std::borrow::Cow::Borrowed(name)
    } else {
        std::borrow::Cow::Owned(quote(name))
    }
}

/// Write a term: a variable by its canonical name, an object by name.
pub fn write_term(vocab: &Vocabulary, t: Term, out: &mut String) {
    match t.as_var() {
        Some(v) => out.push_str(&var_name(v)),
        None => out.push_str(&object_text(vocab.object_name(t.as_obj().expect("object")))),
    }
}

/// Write an atom `name(t, …)`.
pub fn write_atom(vocab: &Vocabulary, a: &Atom, out: &mut String) {
    out.push_str(&vocab.symbol(a.symbol).name);
    out.push('(');
    for (i, &t) in a.args.iter().enumerate() {
        if i > 0 {
            out.push_str(", ");
        }
        write_term(vocab, t, out);
    }
    out.push(')');
}

/// Write a literal in native syntax.
pub fn write_literal(vocab: &Vocabulary, l: &Literal, out: &mut String) {
    match l {
        Literal::Pred { atom, positive } => {
            if !positive {
                out.push('-');
            }
            write_atom(vocab, atom, out);
        }
        Literal::Cmp { atom, cmp, value } => {
            write_atom(vocab, atom, out);
            let _ = write!(out, " {} {}", cmp.as_str(), fmt_value(*value));
        }
        Literal::AnyValue { atom } => {
            write_atom(vocab, atom, out);
            out.push_str(" = ?");
        }
        Literal::Offset { atom, delta } => {
            write_atom(vocab, atom, out);
            let _ = write!(out, " += {}", fmt_value(*delta));
        }
        Literal::Distinct(a, b) => {
            write_term(vocab, *a, out);
            out.push_str(" != ");
            write_term(vocab, *b, out);
        }
    }
}

/// Write a comma-separated literal list (`true` when empty).
pub fn write_literals(vocab: &Vocabulary, ls: &[Literal], out: &mut String) {
    if ls.is_empty() {
        out.push_str("true");
    }
    for (i, l) in ls.iter().enumerate() {
        if i > 0 {
            out.push_str(", ");
        }
        write_literal(vocab, l, out);
    }
}

fn write_range(r: &Range, out: &mut String) {
    crate::io::common::write_range(r, ("{", ", ", "}"), out);
}

fn def_keyword(d: &Definition) -> &'static str {
    match d {
        Definition::Conjunction {
            quantifier: Quantifier::All,
            ..
        } => "all",
        Definition::Conjunction { .. } => "some",
        Definition::Clauses(_) => "",
        Definition::TransClosure { .. } => "closure",
        Definition::Count { .. } => "count",
        Definition::Sum { .. } => "sum",
        Definition::Avg { .. } => "avg",
        Definition::Max { .. } => "max",
        Definition::FunctionDifference { .. } => "difference",
        Definition::FunctionReward { .. } => "reward",
        Definition::FunctionChange { .. } => "change",
    }
}

fn write_head(s: &Symbol, out: &mut String) {
    out.push_str(&s.name);
    out.push('(');
    for i in 0..s.arity {
        if i > 0 {
            out.push_str(", ");
        }
        out.push_str(&var_name(VarId(i)));
    }
    out.push(')');
}

/// Write the `objects:` statement (nothing when there are no objects).
pub fn write_objects(vocab: &Vocabulary, out: &mut String) {
    if vocab.num_objects() == 0 {
        return;
    }
    out.push_str("objects: ");
    for i in 0..vocab.num_objects() {
        if i > 0 {
            out.push_str(", ");
        }
        out.push_str(&object_text(vocab.object_name(ObjectId::from(i))));
    }
    out.push_str(".\n\n");
}

/// Write the `symbols:` section, in declaration order.
pub fn write_symbols_section(vocab: &Vocabulary, out: &mut String) {
    out.push_str("symbols:\n");
    for (_, s) in vocab.symbols() {
        let decl = match (&s.kind, &s.definition) {
            (SymbolKind::Action, _) => Some("action"),
            (SymbolKind::Primitive, _) => Some("primitive"),
            (SymbolKind::Derived, None) => Some("derived"),
            (SymbolKind::Derived, Some(_)) => None,
        };
        if let Some(kw) = decl {
            let _ = write!(out, "  {kw} {}/{}", s.name, s.arity);
            if !s.range.is_binary() {
                out.push_str(": ");
                write_range(&s.range, out);
            }
            out.push_str(".\n");
            continue;
        }
        let d = s.definition.as_ref().expect("definition");
        let kw = def_keyword(d);
        let range_suffix = |out: &mut String| {
            if s.range != default_range(kw) {
                out.push_str(": ");
                write_range(&s.range, out);
            }
        };
        if let Definition::Clauses(cs) = d {
            if cs.is_empty() {
                out.push_str("  ");
                write_head(s, out);
                range_suffix(out);
                out.push_str(" :- false.\n");
            }
            for (k, c) in cs.iter().enumerate() {
                out.push_str("  ");
                write_head(s, out);
                if k == 0 {
                    range_suffix(out);
                }
                out.push_str(" :- ");
                write_literals(vocab, c, out);
                out.push_str(".\n");
            }
            continue;
        }
        out.push_str("  ");
        write_head(s, out);
        range_suffix(out);
        let _ = write!(out, " := {kw} ");
        match d {
            Definition::Conjunction { body, .. } => write_literals(vocab, body, out),
            Definition::TransClosure { base }
            | Definition::Sum { base }
            | Definition::Avg { base }
            | Definition::Max { base }
            | Definition::FunctionChange { base } => out.push_str(&vocab.symbol(*base).name),
            Definition::Count { body } => write_literal(vocab, body, out),
            Definition::FunctionDifference {
                first,
                second,
                restriction,
            } => {
                write_atom(vocab, first, out);
                out.push_str(", ");
                write_atom(vocab, second, out);
                if !restriction.is_empty() {
                    out.push_str(" where ");
                    write_literals(vocab, restriction, out);
                }
            }
            Definition::FunctionReward { value, body } => {
                out.push_str(&fmt_value(*value));
                if !body.is_empty() {
                    out.push_str(" if ");
                    write_literals(vocab, body, out);
                }
            }
            Definition::Clauses(_) => unreachable!(),
        }
        out.push_str(".\n");
    }
    out.push('\n');
}

/// Write a vocabulary: its objects and its symbols.
pub fn write_vocabulary(vocab: &Vocabulary) -> String {
    let mut out = String::from("# relkin native format\n");
    write_objects(vocab, &mut out);
    write_symbols_section(vocab, &mut out);
    out
}

fn preamble(vocab: &Vocabulary, with_symbols: bool) -> String {
    if with_symbols {
        write_vocabulary(vocab)
    } else {
        let mut out = String::from("# relkin native format\n");
        write_objects(vocab, &mut out);
        out
    }
}

/// Write facts as a comma-separated list (`true` when empty).
pub fn write_facts(vocab: &Vocabulary, facts: impl IntoIterator<Item = Fact>, out: &mut String) {
    let mut first = true;
    for f in facts {
        if !first {
            out.push_str(", ");
        }
        first = false;
        write_fact(vocab, &f, out);
    }
    if first {
        out.push_str("true");
    }
}

/// Write one fact: `on(a, b)` or `size(a) = 3`.
pub fn write_fact(vocab: &Vocabulary, f: &Fact, out: &mut String) {
    write_atom(vocab, &f.atom.to_atom(), out);
    if vocab.symbol(f.atom.symbol).is_function() {
        out.push_str(" = ");
        out.push_str(&fmt_value(f.value));
    }
}

/// Write an experience set (with the vocabulary's objects, and its symbols
/// when `with_symbols`). States are written with their primitive facts.
pub fn write_experiences(vocab: &Vocabulary, set: &ExperienceSet, with_symbols: bool) -> String {
    let mut out = preamble(vocab, with_symbols);
    out.push_str("experiences:\n");
    let prim = |f: &Fact| vocab.symbol(f.atom.symbol).kind == SymbolKind::Primitive;
    for (i, e) in set.iter().enumerate() {
        let _ = writeln!(out, "  experience {i}:");
        out.push_str("    pre: ");
        write_facts(vocab, set.pre(i).facts().filter(prim), &mut out);
        out.push_str(".\n    action: ");
        write_atom(vocab, &e.action.to_atom(), &mut out);
        out.push_str(".\n    post: ");
        write_facts(vocab, set.post(i).facts().filter(prim), &mut out);
        out.push_str(".\n");
        if !e.rewards.is_empty() {
            out.push_str("    reward: ");
            let r: Vec<String> = e.rewards.iter().map(|&r| fmt_f64(r)).collect();
            out.push_str(&r.join(", "));
            out.push_str(".\n");
        }
        if e.weight.to_bits() != 1.0f64.to_bits() {
            let _ = writeln!(out, "    weight: {}.", fmt_f64(e.weight));
        }
    }
    out
}

/// Write a state (its primitive facts).
pub fn write_state(vocab: &Vocabulary, facts: &[Fact], with_symbols: bool) -> String {
    let mut out = preamble(vocab, with_symbols);
    out.push_str("state: ");
    write_facts(
        vocab,
        facts
            .iter()
            .filter(|f| vocab.symbol(f.atom.symbol).kind == SymbolKind::Primitive)
            .cloned(),
        &mut out,
    );
    out.push_str(".\n");
    out
}

/// Write a goal.
pub fn write_goal(vocab: &Vocabulary, g: &Goal, with_symbols: bool) -> String {
    let mut out = preamble(vocab, with_symbols);
    match g {
        Goal::Literal(l) => {
            out.push_str("goal: ");
            write_literal(vocab, l, &mut out);
        }
        Goal::All(ls) => {
            out.push_str("goal all: ");
            write_literals(vocab, ls, &mut out);
        }
        Goal::Maximize(s) => {
            out.push_str("goal maximize: ");
            out.push_str(&vocab.symbol(*s).name);
        }
    }
    out.push_str(".\n");
    out
}
