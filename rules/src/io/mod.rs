//! Reading and writing rule sets: libPRADA rules files (and the reference's
//! rule-set container dumps, read only) and the native `rules:` section.
//!
//! Entry points: [`read_rules`], [`write_rules`], [`load_rules`]. Literals,
//! the lexer and the error types come from [`relkin_engine::io`].

pub mod libprada;
pub mod native;

use crate::rule::{Rule, RuleSet};
use relkin_engine::io::{LoadError, ParseError, Pos, Syntax, WriteError, detect_syntax, read_text};
use relkin_engine::{Literal, SymbolKind, VarId, Vocabulary};
use std::path::Path;

/// Read a rule set against `vocab`. A native file with its own `symbols:`
/// section is read over that section: into an empty `vocab` it becomes the
/// vocabulary; into one with symbols the rules are moved by name
/// ([`RuleSet::translate`]: each symbol must be there with the same arity,
/// kind and range; objects are interned), so that rules written over another
/// numbering of the same symbols (a PDDL domain's, another data file's) read
/// into this one. libPRADA rules name their symbols and are read by name.
pub fn read_rules(
    text: &str,
    syntax: Syntax,
    vocab: &mut Vocabulary,
    file: Option<&Path>,
) -> Result<RuleSet, ParseError> {
    match syntax {
        Syntax::LibPrada => libprada::read_rules(text, vocab).map_err(|e| e.in_file(file)),
        Syntax::Native if vocab.num_symbols() > 0 && native_has_symbols(text) => {
            let (own, rs) = native::read_rules(text, None).map_err(|e| e.in_file(file))?;
            rs.translate(&own, vocab).map_err(|e| {
                let (line, column) = symbols_header(text);
                ParseError::new(Pos::new(line, column), "symbols", e.to_string()).in_file(file)
            })
        }
        Syntax::Native => {
            let (v, rs) = native::read_rules(text, Some(vocab)).map_err(|e| e.in_file(file))?;
            *vocab = v;
            Ok(rs)
        }
    }
}

fn native_has_symbols(text: &str) -> bool {
    relkin_engine::io::native::has_symbols_section(text)
}

/// Line and column (1-based) of a native file's `symbols:` header.
fn symbols_header(text: &str) -> (u32, u32) {
    text.lines()
        .enumerate()
        .find_map(|(i, l)| {
            let t = l.trim_start();
            t.starts_with("symbols:")
                .then(|| (i as u32 + 1, (l.len() - t.len()) as u32 + 1))
        })
        .unwrap_or((1, 1))
}

/// Write a rule set. Native output is self-contained (objects and symbols
/// included) and exact; libPRADA output is the reference's layout with
/// probabilities at 3 significant digits (lossy, see [`libprada::write_rules`]).
pub fn write_rules(
    vocab: &Vocabulary,
    rules: &RuleSet,
    syntax: Syntax,
) -> Result<String, WriteError> {
    match syntax {
        Syntax::LibPrada => libprada::write_rules(vocab, rules),
        Syntax::Native => Ok(native::write_rules(vocab, rules, true)),
    }
}

/// Load a rule set from a file (syntax detected unless given).
pub fn load_rules(
    path: &Path,
    syntax: Option<Syntax>,
    vocab: &mut Vocabulary,
) -> Result<RuleSet, LoadError> {
    let text = read_text(path)?;
    let syntax = syntax.unwrap_or_else(|| detect_syntax(Some(path), &text));
    Ok(read_rules(&text, syntax, vocab, Some(path))?)
}

/// Check a context literal: no actions, no offsets.
pub fn check_context_literal(vocab: &Vocabulary, l: &Literal) -> Result<(), String> {
    if let Some(a) = l.atom() {
        let s = vocab.symbol(a.symbol);
        if s.kind == SymbolKind::Action {
            return Err(format!("action `{}` in a context", s.name));
        }
    }
    if matches!(l, Literal::Offset { .. }) {
        return Err("an offset `+=` in a context (offsets belong to outcomes)".into());
    }
    Ok(())
}

/// Check an outcome literal: a primitive symbol, as a predicate literal, a
/// function `=v` or an offset `+=d`.
pub fn check_outcome_literal(vocab: &Vocabulary, l: &Literal) -> Result<(), String> {
    let Some(a) = l.atom() else {
        return Err("`X != Y` in an outcome".into());
    };
    let s = vocab.symbol(a.symbol);
    if s.kind != SymbolKind::Primitive {
        return Err(format!(
            "`{}` in an outcome: only primitive symbols change (it is {})",
            s.name,
            if s.kind == SymbolKind::Action {
                "an action"
            } else {
                "derived"
            }
        ));
    }
    match l {
        Literal::Pred { .. }
        | Literal::Offset { .. }
        | Literal::Cmp {
            cmp: relkin_engine::Cmp::Eq,
            ..
        } => Ok(()),
        _ => Err(format!("`{}` in an outcome must be `=v` or `+=d`", s.name)),
    }
}

/// The variables of the action and context of `r`.
pub fn bound_vars(r: &Rule) -> Vec<VarId> {
    let mut v: Vec<VarId> = r.action.vars().collect();
    for l in &r.context {
        v.extend(l.vars());
    }
    v.sort_unstable();
    v.dedup();
    v
}

/// Check a probability.
pub fn check_probability(p: f64) -> Result<(), String> {
    if p.is_finite() && (0.0..=1.0).contains(&p) {
        Ok(())
    } else {
        Err(format!("probability {p} is not between 0 and 1"))
    }
}

#[cfg(test)]
mod tests;
