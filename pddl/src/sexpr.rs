//! The lexer of PDDL: s-expressions with line and column positions.
//!
//! PDDL is case-insensitive: every atom is lower-cased (as pddlgym does), the
//! text as written is kept for messages. A `;` starts a comment that runs to
//! the end of the line; comments are kept aside because pddlgym declares its
//! action predicates in one (`; (:actions pickup putdown)`).

use crate::error::PddlError;
use relkin_engine::io::Pos;

/// An s-expression: an atom or a parenthesised list.
#[derive(Clone, Debug, PartialEq)]
pub enum SExpr {
    /// A word, number or variable, lower-cased.
    Atom {
        /// The lower-cased text.
        text: String,
        /// Where it starts.
        pos: Pos,
    },
    /// `( … )`.
    List {
        /// The elements.
        items: Vec<SExpr>,
        /// Where the `(` is.
        pos: Pos,
        /// Where the `)` is.
        end: Pos,
    },
}

impl SExpr {
    /// Where the expression starts.
    pub fn pos(&self) -> Pos {
        match self {
            SExpr::Atom { pos, .. } | SExpr::List { pos, .. } => *pos,
        }
    }
    /// The atom's text, if this is an atom.
    pub fn atom(&self) -> Option<&str> {
        match self {
            SExpr::Atom { text, .. } => Some(text),
            SExpr::List { .. } => None,
        }
    }
    /// The list's items, if this is a list.
    pub fn list(&self) -> Option<&[SExpr]> {
        match self {
            SExpr::List { items, .. } => Some(items),
            SExpr::Atom { .. } => None,
        }
    }
    /// The head atom of a list (`and` in `(and …)`), if there is one.
    pub fn head(&self) -> Option<&str> {
        self.list().and_then(|l| l.first()).and_then(SExpr::atom)
    }
    /// Move an expression parsed from a one-line text (a comment) to where
    /// that text starts in its file.
    pub fn relocate(&mut self, origin: Pos) {
        let fix = |p: &mut Pos| {
            p.line = origin.line;
            p.column += origin.column - 1;
        };
        match self {
            SExpr::Atom { pos, .. } => fix(pos),
            SExpr::List { items, pos, end } => {
                fix(pos);
                fix(end);
                for i in items {
                    i.relocate(origin);
                }
            }
        }
    }
    /// A short text for error messages: the atom, or `(head` for a list.
    pub fn shown(&self) -> String {
        match self {
            SExpr::Atom { text, .. } => text.clone(),
            SExpr::List { items, .. } => match items.first().and_then(SExpr::atom) {
                Some(h) => format!("({h}"),
                None => "(".to_string(),
            },
        }
    }
}

/// A comment: its text after the `;` characters and blanks, and where that
/// text starts.
#[derive(Clone, Debug, PartialEq)]
pub struct Comment {
    /// The text after the leading `;`s and blanks, lower-cased.
    pub text: String,
    /// Where the text starts.
    pub pos: Pos,
}

/// A parsed file: its top-level expressions and its comments.
#[derive(Clone, Debug, PartialEq)]
pub struct Document {
    /// The top-level expressions in order.
    pub exprs: Vec<SExpr>,
    /// The comments in order.
    pub comments: Vec<Comment>,
    /// Where the text ends.
    pub end: Pos,
    /// The `(` of the outermost list if the file ends before its `)` (the
    /// list is read as if it were closed).
    pub unclosed: Option<Pos>,
}

struct Cursor<'a> {
    chars: std::iter::Peekable<std::str::Chars<'a>>,
    line: u32,
    col: u32,
}

impl Cursor<'_> {
    fn pos(&self) -> Pos {
        Pos::new(self.line, self.col)
    }
    fn bump(&mut self) -> Option<char> {
        let c = self.chars.next()?;
        if c == '\n' {
            self.line += 1;
            self.col = 1;
        } else if c != '\r' {
            self.col += 1;
        }
        Some(c)
    }
}

fn is_delim(c: char) -> bool {
    c.is_whitespace() || c == '(' || c == ')' || c == ';'
}

/// Split `text` into s-expressions.
pub fn parse(text: &str) -> Result<Document, PddlError> {
    let mut c = Cursor {
        chars: text.chars().peekable(),
        line: 1,
        col: 1,
    };
    let mut comments = Vec::new();
    // Stack of open lists: (items, position of the `(`).
    let mut stack: Vec<(Vec<SExpr>, Pos)> = Vec::new();
    let mut top: Vec<SExpr> = Vec::new();
    while let Some(&ch) = c.chars.peek() {
        let pos = c.pos();
        if ch.is_whitespace() {
            c.bump();
        } else if ch == ';' {
            while c.chars.peek() == Some(&';') {
                c.bump();
            }
            while c
                .chars
                .peek()
                .is_some_and(|&x| x != '\n' && x.is_whitespace())
            {
                c.bump();
            }
            let pos = c.pos();
            let mut s = String::new();
            while let Some(&x) = c.chars.peek() {
                if x == '\n' {
                    break;
                }
                s.push(x);
                c.bump();
            }
            comments.push(Comment {
                text: s.trim_end().to_lowercase(),
                pos,
            });
        } else if ch == '(' {
            c.bump();
            stack.push((Vec::new(), pos));
        } else if ch == ')' {
            c.bump();
            let Some((items, open)) = stack.pop() else {
                return Err(PddlError::syntax(
                    pos,
                    ")",
                    "unbalanced `)`: no `(` is open here",
                ));
            };
            let e = SExpr::List {
                items,
                pos: open,
                end: pos,
            };
            match stack.last_mut() {
                Some((parent, _)) => parent.push(e),
                None => top.push(e),
            }
        } else {
            let mut s = String::new();
            while let Some(&x) = c.chars.peek() {
                if is_delim(x) {
                    break;
                }
                s.extend(x.to_lowercase());
                c.bump();
            }
            let e = SExpr::Atom { text: s, pos };
            match stack.last_mut() {
                Some((parent, _)) => parent.push(e),
                None => top.push(e),
            }
        }
    }
    // pddlgym reads a file whose outermost list is not closed (its
    // navigation10.pddl is one): so do we, with a note.
    let mut unclosed = None;
    if stack.len() == 1 && top.is_empty() {
        let (items, open) = stack.pop().expect("one");
        top.push(SExpr::List {
            items,
            pos: open,
            end: c.pos(),
        });
        unclosed = Some(open);
    }
    if let Some((_, open)) = stack.last() {
        return Err(PddlError::syntax(
            *open,
            "(",
            "unclosed `(`: the file ends before its `)`",
        ));
    }
    Ok(Document {
        exprs: top,
        comments,
        end: c.pos(),
        unclosed,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn atoms_are_lower_cased_and_positions_are_one_based() {
        let d = parse("; (:actions Pick)\n(define (Domain X)\n  ?v)").unwrap();
        assert_eq!(d.comments[0].text, "(:actions pick)");
        let items = d.exprs[0].list().unwrap();
        assert_eq!(items[0].atom(), Some("define"));
        assert_eq!(items[1].head(), Some("domain"));
        assert_eq!(items[2].atom(), Some("?v"));
        assert_eq!(items[2].pos(), Pos::new(3, 3));
        assert_eq!(d.exprs[0].pos(), Pos::new(2, 1));
    }

    #[test]
    fn unbalanced_parentheses_are_located() {
        let e = parse("(a\n (b").unwrap_err();
        assert_eq!(e.pos(), Pos::new(2, 2));
        let d = parse("(a\n (b)").unwrap();
        assert_eq!(d.unclosed, Some(Pos::new(1, 1)));
        assert!(e.to_string().contains("unclosed"));
        let e = parse("(a))").unwrap_err();
        assert_eq!(e.pos(), Pos::new(1, 4));
    }
}
