//! The planner's reward (goal) files.

use super::literal::{parse_raw_list, resolve_ground, write_literal};
use super::{is_blank, is_comment};
use crate::io::common::Goal;
use crate::io::error::{ParseError, Pos, WriteError};
use crate::io::lexer::{LineCursor, lines};
use crate::literal::Literal;
use crate::vocab::{SymbolKind, Vocabulary};
use std::fmt::Write as _;

/// Read a planner reward file: a type line (`0`, `1` or `2`), then one ground
/// literal (type 0), ground literals one per line (type 1), or the name of a
/// function to maximise (type 2).
pub fn read_goal(text: &str, vocab: &mut Vocabulary) -> Result<Goal, ParseError> {
    let content: Vec<(u32, &str)> = lines(text)
        .filter(|(_, l)| !is_blank(l) && !is_comment(l))
        .collect();
    let Some(&(n0, l0)) = content.first() else {
        return Err(ParseError::at_end(
            text,
            "empty reward file (expected a type line 0, 1 or 2)",
        ));
    };
    let ty = l0.trim();
    let lits = |vocab: &mut Vocabulary, rest: &[(u32, &str)]| -> Result<Vec<Literal>, ParseError> {
        let mut out = Vec::new();
        for &(n, l) in rest {
            let mut c = LineCursor::new(l, n);
            for r in parse_raw_list(&mut c)? {
                let lit = resolve_ground(&c, vocab, &r)?;
                if let Literal::Pred { atom, .. } = &lit
                    && vocab.symbol(atom.symbol).kind == SymbolKind::Action
                {
                    return Err(ParseError::new(
                        c.pos_of(r.name_at),
                        r.name,
                        format!("action `{}` in a goal", r.name),
                    ));
                }
                out.push(lit);
            }
        }
        Ok(out)
    };
    match ty {
        "0" => {
            let l = lits(vocab, &content[1..])?;
            if l.len() != 1 {
                let at = content.get(1).copied().unwrap_or((n0, l0));
                return Err(ParseError::new(
                    Pos::new(at.0, 1),
                    crate::io::lexer::token_at(at.1, 0),
                    format!(
                        "a type-0 reward file holds exactly one literal, found {}",
                        l.len()
                    ),
                ));
            }
            Ok(Goal::Literal(l.into_iter().next().expect("one")))
        }
        "1" => Ok(Goal::All(lits(vocab, &content[1..])?)),
        "2" => {
            let Some(&(n, l)) = content.get(1) else {
                return Err(ParseError::new(
                    Pos::new(n0, l0.chars().count() as u32 + 1),
                    "end of file",
                    "a type-2 reward file names a function on the next line",
                ));
            };
            let name = l.trim();
            let at = l.len() - l.trim_start().len();
            let c = LineCursor::new(l, n);
            let s = vocab
                .lookup(name)
                .ok_or_else(|| c.error_at(at, name, format!("unknown symbol `{name}`")))?;
            if !vocab.symbol(s).is_function() {
                return Err(c.error_at(at, name, format!("`{name}` is not a function")));
            }
            if let Some(&(n2, l2)) = content.get(2) {
                return Err(ParseError::new(
                    Pos::new(n2, 1),
                    crate::io::lexer::token_at(l2, 0),
                    "unexpected line after the function name",
                ));
            }
            Ok(Goal::Maximize(s))
        }
        _ => Err(ParseError::new(
            Pos::new(
                n0,
                crate::io::lexer::column_of(l0, l0.len() - l0.trim_start().len()),
            ),
            crate::io::lexer::token_at(l0, l0.len() - l0.trim_start().len()),
            format!(
                "bad reward type `{}` (expected 0, 1 or 2)",
                crate::io::error::show_token(ty)
            ),
        )),
    }
}

/// Write a goal as a planner reward file.
pub fn write_goal(vocab: &Vocabulary, g: &Goal) -> Result<String, WriteError> {
    let mut out = String::new();
    match g {
        Goal::Literal(l) => {
            out.push_str("0\n");
            write_literal(vocab, l, &mut out)?;
            out.push('\n');
        }
        Goal::All(ls) => {
            out.push_str("1\n");
            for l in ls {
                write_literal(vocab, l, &mut out)?;
                out.push('\n');
            }
        }
        Goal::Maximize(s) => {
            let _ = writeln!(out, "2\n{}", vocab.symbol(*s).name);
        }
    }
    Ok(out)
}
