//! libPRADA states: one literal list per line (primitive facts, derived
//! literals checked and dropped) and action lines.

use super::literal::{libprada_object, parse_raw_list, resolve_ground};
use super::{is_blank, is_comment};
use crate::io::error::{ParseError, WriteError};
use crate::io::lexer::{LineCursor, fmt_value, lines};
use crate::literal::{Fact, GroundAtom, Literal};
use crate::value::{Cmp, Value};
use crate::vocab::{SymbolKind, Vocabulary};
use hashbrown::HashMap;

/// Parse a state (a literal list on one line) into its primitive facts,
/// sorted. Derived literals are checked and dropped (they are recomputed);
/// action literals, negated literals and comparisons other than `=` are
/// errors.
///
/// Lines in the common form (plain literals `p(a b)` and `f(a)=v`, no
/// duplicates) take a fast path that allocates only the result; every other
/// line, and every error, goes through the checked parser, with the fast
/// path's object interning undone first, so the result, the interned objects
/// and the error are the same either way.
pub fn parse_state_line(
    c: &mut LineCursor<'_>,
    vocab: &mut Vocabulary,
) -> Result<Vec<Fact>, ParseError> {
    let (start, objects) = (c.offset(), vocab.num_objects());
    if let Some(facts) = super::fast::state_line(c, vocab) {
        return Ok(facts);
    }
    vocab.truncate_objects(objects);
    c.set_offset(start);
    parse_state_line_checked(c, vocab)
}

/// [`parse_state_line`] without the fast path: the reference the fast path
/// is tested against.
pub(super) fn parse_state_line_checked(
    c: &mut LineCursor<'_>,
    vocab: &mut Vocabulary,
) -> Result<Vec<Fact>, ParseError> {
    let raws = parse_raw_list(c)?;
    let mut facts: Vec<Fact> = Vec::with_capacity(raws.len());
    let mut seen: HashMap<GroundAtom, (Value, usize)> = HashMap::new();
    for r in &raws {
        let l = resolve_ground(c, vocab, r)?;
        let lit_text = &c.text()[r.start..r.end];
        let (atom, value) = match l {
            Literal::Pred {
                atom,
                positive: true,
            } => (atom, Value(1.0)),
            Literal::Pred {
                positive: false, ..
            } => {
                return Err(ParseError::new(
                    c.pos_of(r.start),
                    lit_text,
                    format!(
                        "negated literal `{lit_text}` in a state (states list only what is true)"
                    ),
                ));
            }
            Literal::Cmp {
                atom,
                cmp: Cmp::Eq,
                value,
            } => (atom, value),
            _ => {
                return Err(ParseError::new(
                    c.pos_of(r.start),
                    lit_text,
                    format!("`{lit_text}`: a state gives function values as `f(args)=v`"),
                ));
            }
        };
        let sym = vocab.symbol(atom.symbol);
        if sym.kind == SymbolKind::Action {
            return Err(ParseError::new(
                c.pos_of(r.name_at),
                r.name,
                format!("action `{}` in a state", r.name),
            ));
        }
        let ga = GroundAtom::new(
            atom.symbol,
            atom.args.iter().map(|t| t.as_obj().expect("ground")),
        );
        if let Some((v0, _)) = seen.get(&ga) {
            if *v0 != value {
                return Err(ParseError::new(
                    c.pos_of(r.start),
                    lit_text,
                    format!(
                        "`{lit_text}` contradicts an earlier value {} of the same atom",
                        v0
                    ),
                ));
            }
            continue;
        }
        seen.insert(ga.clone(), (value, r.start));
        if sym.kind == SymbolKind::Primitive {
            facts.push(Fact { atom: ga, value });
        }
    }
    crate::state::normalize_facts(&mut facts).map_err(|e| c.error(e.to_string()))?;
    Ok(facts)
}

/// Parse an action line: exactly one positive ground literal of an action
/// symbol; text after `#` is cut off.
pub fn parse_action_line(
    c: &mut LineCursor<'_>,
    vocab: &mut Vocabulary,
) -> Result<GroundAtom, ParseError> {
    let raws = parse_raw_list(c)?;
    let Some(r) = raws.first() else {
        return Err(c.error("expected an action literal"));
    };
    if let Some(r2) = raws.get(1) {
        return Err(ParseError::new(
            c.pos_of(r2.start),
            &c.text()[r2.start..r2.end],
            "an action line holds exactly one literal",
        ));
    }
    let l = resolve_ground(c, vocab, r)?;
    let lit_text = &c.text()[r.start..r.end];
    match l {
        Literal::Pred {
            atom,
            positive: true,
        } if vocab.symbol(atom.symbol).kind == SymbolKind::Action => Ok(GroundAtom::new(
            atom.symbol,
            atom.args.iter().map(|t| t.as_obj().expect("ground")),
        )),
        _ => Err(ParseError::new(
            c.pos_of(r.start),
            lit_text,
            format!("`{lit_text}` is not an action (expected an action literal like `grab(61)`)"),
        )),
    }
}

/// Read a state file: one literal list (possibly spread over several lines;
/// `#` comment lines are skipped). Returns the primitive facts, sorted.
pub fn read_state(text: &str, vocab: &mut Vocabulary) -> Result<Vec<Fact>, ParseError> {
    let mut facts = Vec::new();
    for (n, line) in lines(text) {
        if is_blank(line) || is_comment(line) {
            continue;
        }
        let mut c = LineCursor::new(line, n);
        facts.extend(parse_state_line(&mut c, vocab)?);
    }
    crate::state::normalize_facts(&mut facts).map_err(|e| ParseError::whole_file(e.to_string()))?;
    Ok(facts)
}

/// Write facts as one libPRADA state line (no newline), sorted by symbol and
/// object names.
pub fn write_state_line(
    vocab: &Vocabulary,
    facts: impl IntoIterator<Item = Fact>,
    out: &mut String,
) -> Result<(), WriteError> {
    // Sorted by symbol and then by object names (numerically for numbers),
    // so that the output does not depend on the order objects were interned.
    let mut facts: Vec<Fact> = facts.into_iter().collect();
    facts.sort_by_cached_key(|f| {
        let names: Vec<(usize, String)> = f
            .atom
            .args
            .iter()
            .map(|&o| {
                let n = vocab.object_name(o);
                (n.len(), n.to_string())
            })
            .collect();
        (f.atom.symbol, names)
    });
    let mut first = true;
    for f in facts {
        if !first {
            out.push(' ');
        }
        first = false;
        write_fact(vocab, &f, out)?;
    }
    Ok(())
}

/// Write one fact: `on(31 32)` or `size(31)=4`.
pub fn write_fact(vocab: &Vocabulary, f: &Fact, out: &mut String) -> Result<(), WriteError> {
    let s = vocab.symbol(f.atom.symbol);
    out.push_str(&s.name);
    out.push('(');
    for (i, &o) in f.atom.args.iter().enumerate() {
        if i > 0 {
            out.push(' ');
        }
        out.push_str(libprada_object(vocab, o)?);
    }
    out.push(')');
    if s.is_function() {
        out.push('=');
        out.push_str(&fmt_value(f.value));
    }
    Ok(())
}

/// Write a state file (primitive facts only).
pub fn write_state(vocab: &Vocabulary, facts: &[Fact]) -> Result<String, WriteError> {
    let mut out = String::new();
    let prim = facts
        .iter()
        .filter(|f| vocab.symbol(f.atom.symbol).kind == SymbolKind::Primitive)
        .cloned();
    write_state_line(vocab, prim, &mut out)?;
    out.push('\n');
    Ok(out)
}
