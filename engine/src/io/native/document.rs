//! The structure of a native file (sections), the data sections
//! (`objects:`, `experiences:`, `state:`, `goal:`) and the hook through which
//! other crates parse their own sections.

use super::parser::{Parser, TermMode, VarScope};
use super::symbols::read_symbols_section;
use crate::derive::Deriver;
use crate::experience::ExperienceSet;
use crate::io::common::{DataFile, DataLayout, Goal};
use crate::io::error::ParseError;
use crate::io::lexer::{TokKind, fmt_f64};
use crate::literal::{Fact, Literal};
use crate::vocab::{SymbolKind, Vocabulary};

/// `rules:` section).
pub trait SectionHook {
    /// Does this hook parse sections called `name`?
    fn handles(&self, name: &str) -> bool;
    /// Parse the statements of one such section: called just after its
    /// header; must stop at the next section header or the end of the input
    /// ([`Parser::at_section_header`], [`Parser::at_eof`]).
    fn parse_section(&mut self, name: &str, p: &mut Parser<'_>) -> Result<(), ParseError>;
}

/// What a native file holds.
#[derive(Clone, Debug, Default)]
pub struct NativeDocument {
    /// The vocabulary: the file's `symbols:` section if it has one, else the
    /// one given to the parser; objects of the file interned.
    pub vocab: Vocabulary,
    /// Whether the file has a `symbols:` section.
    pub has_symbols: bool,
    /// The `experiences:` sections, if any.
    pub experiences: Option<ExperienceSet>,
    /// The `state:` statement, if any (primitive facts, sorted).
    pub state: Option<Vec<Fact>>,
    /// The `goal:` statement, if any.
    pub goal: Option<Goal>,
    /// The section names in order of appearance.
    pub sections: Vec<String>,
}

/// Does `text` have a `symbols:` section?
pub fn has_symbols_section(text: &str) -> bool {
    match Parser::new(text, Vocabulary::new()) {
        Ok(mut p) => {
            while !p.at_eof() {
                if p.peek().is_ident("symbols") && p.peek_at(1).is_punct(":") {
                    return true;
                }
                p.bump();
            }
            false
        }
        Err(_) => false,
    }
}

/// Why the symbols of `new` do not extend those of `old` (each symbol of
/// `old` the same in `new` under the same id), if they do not: what was
/// read over `old` would change meaning over `new`.
fn symbols_conflict(old: &Vocabulary, new: &Vocabulary) -> Option<String> {
    let show = |s: &crate::vocab::Symbol| format!("`{}/{}` ({:?})", s.name, s.arity, s.kind);
    let mut theirs = new.symbols();
    for (i, (_, a)) in old.symbols().enumerate() {
        match theirs.next() {
            None => return Some(format!("it lacks {}", show(a))),
            Some((_, b)) if a != b => {
                return Some(format!(
                    "symbol {} is {} here but {} before",
                    i + 1,
                    show(b),
                    show(a)
                ));
            }
            Some(_) => {}
        }
    }
    None
}

/// Parse a native file. Without a `symbols:` section the vocabulary `base`
/// is used (an error if there is none and a section needs one); with one,
/// the file's symbols must extend `base`'s (the same symbols under the same
/// ids, more after them), and `base`'s objects keep their ids. `hook`
/// parses the sections the engine does not know.
pub fn parse_document(
    text: &str,
    base: Option<&Vocabulary>,
    mut hook: Option<&mut dyn SectionHook>,
) -> Result<NativeDocument, ParseError> {
    let own = has_symbols_section(text);
    let start_vocab = match (own, base) {
        // The file's own symbols, over the objects read before (so that
        // they keep their ids; the file's `objects:` interns by name).
        (true, Some(b)) => {
            let mut v = Vocabulary::new();
            for i in 0..b.num_objects() {
                v.intern_object(b.object_name(crate::ids::ObjectId::from(i)));
            }
            v
        }
        (true, None) => Vocabulary::new(),
        (false, b) => b.cloned().unwrap_or_default(),
    };
    let have_vocab = !own && base.is_some();
    let mut p = Parser::new(text, start_vocab)?;
    let mut doc = NativeDocument {
        has_symbols: own,
        ..NativeDocument::default()
    };
    let mut symbols_done = have_vocab;
    let mut deriver: Option<Deriver> = None;
    let mut sections = || -> Result<(), ParseError> {
        while !p.at_eof() {
            if !p.at_section_header() {
                return Err(p.expected("a section header (`symbols:`, `objects:`, `experiences:`, `state:`, `goal:` or `rules:`)"));
            }
            let header = p.bump();
            let name = header.text;
            doc.sections.push(name.to_string());
            let needs_vocab = |symbols_done: bool, p: &Parser<'_>| -> Result<(), ParseError> {
                if symbols_done {
                    Ok(())
                } else {
                    Err(p.error_at(
                    &header,
                    format!("section `{name}` needs a vocabulary: add a `symbols:` section before it, or give a symbols file"),
                ))
                }
            };
            match name {
                "objects" => {
                    p.expect_punct(":")?;
                    if !p.peek().is_punct(".") {
                        loop {
                            p.object()?;
                            if !p.eat_punct(",") {
                                break;
                            }
                        }
                    }
                    p.expect_punct(".")?;
                }
                "symbols" => {
                    p.expect_punct(":")?;
                    if symbols_done {
                        return Err(p.error_at(&header, "a second `symbols:` section (or one after data): a file has at most one, before its data"));
                    }
                    read_symbols_section(&mut p)?;
                    if let Some(b) = base
                        && let Some(why) = symbols_conflict(b, &p.vocab)
                    {
                        return Err(p.error_at(&header, format!("this `symbols:` section does not agree with the vocabulary read before this file ({why}); read the files over one symbols file (--symbols), or write them from one vocabulary")));
                    }
                    symbols_done = true;
                }
                "experiences" => {
                    p.expect_punct(":")?;
                    needs_vocab(symbols_done, &p)?;
                    if deriver.is_none() {
                        deriver = Some(
                            Deriver::new(&p.vocab)
                                .map_err(|e| p.error_at(&header, format!("vocabulary: {e}")))?,
                        );
                    }
                    let set = doc.experiences.get_or_insert_with(ExperienceSet::new);
                    read_experiences_section(&mut p, set, deriver.as_ref().expect("deriver"))?;
                }
                "state" => {
                    p.expect_punct(":")?;
                    needs_vocab(symbols_done, &p)?;
                    if doc.state.is_some() {
                        return Err(p.error_at(
                            &header,
                            "a second `state:` statement (a file holds at most one state)",
                        ));
                    }
                    doc.state = Some(p.state()?);
                }
                "goal" => {
                    needs_vocab(symbols_done, &p)?;
                    if doc.goal.is_some() {
                        return Err(p.error_at(&header, "a second `goal` statement"));
                    }
                    doc.goal = Some(read_goal_statement(&mut p)?);
                }
                _ => {
                    p.expect_punct(":")?;
                    needs_vocab(symbols_done, &p)?;
                    match hook.as_deref_mut() {
                        Some(h) if h.handles(name) => h.parse_section(name, &mut p)?,
                        _ => {
                            return Err(p.error_at(
                                &header,
                                format!("section `{name}` is not expected in this file"),
                            ));
                        }
                    }
                }
            }
        }
        Ok(())
    };
    let result = sections();
    p.finish(result)?;
    doc.vocab = p.vocab;
    Ok(doc)
}

fn read_goal_statement(p: &mut Parser<'_>) -> Result<Goal, ParseError> {
    let mut scope = VarScope::new();
    let goal = if p.eat_kw("maximize") {
        p.expect_punct(":")?;
        let at = p.peek().clone();
        let s = p.symbol_name()?;
        if !p.vocab.symbol(s).is_function() {
            return Err(p.error_at(&at, format!("`{}` is not a function", at.text)));
        }
        Goal::Maximize(s)
    } else if p.eat_kw("all") {
        p.expect_punct(":")?;
        Goal::All(p.literal_list(TermMode::Ground, &mut scope)?)
    } else {
        p.expect_punct(":")?;
        Goal::Literal(p.literal(TermMode::Ground, &mut scope)?)
    };
    let lits: Vec<&Literal> = match &goal {
        Goal::Literal(l) => vec![l],
        Goal::All(ls) => ls.iter().collect(),
        Goal::Maximize(_) => vec![],
    };
    for l in lits {
        if let Some(a) = l.atom()
            && p.vocab.symbol(a.symbol).kind == SymbolKind::Action
        {
            return Err(p.error(format!(
                "action `{}` in a goal",
                p.vocab.symbol(a.symbol).name
            )));
        }
    }
    p.expect_punct(".")?;
    Ok(goal)
}

fn read_experiences_section(
    p: &mut Parser<'_>,
    set: &mut ExperienceSet,
    deriver: &Deriver,
) -> Result<(), ParseError> {
    while !p.at_eof() && !p.at_section_header() {
        let hdr = p.peek().clone();
        p.expect_kw("experience")?;
        if !p.peek().is_punct(":") {
            match p.peek().kind {
                TokKind::Number | TokKind::Ident | TokKind::Word | TokKind::Quoted => {
                    p.bump();
                }
                _ => return Err(p.expected("`:` after `experience` (or a label)")),
            }
        }
        p.expect_punct(":")?;
        let (mut pre, mut action, mut post, mut rewards, mut weight) =
            (None, None, None, None, None);
        loop {
            let f = p.peek().clone();
            if f.kind != TokKind::Ident || !p.peek_at(1).is_punct(":") {
                break;
            }
            let dup = |p: &Parser<'_>| {
                p.error_at(&f, format!("`{}` given twice in one experience", f.text))
            };
            match f.text {
                "pre" => {
                    p.bump();
                    p.bump();
                    if pre.is_some() {
                        return Err(dup(p));
                    }
                    pre = Some(p.state()?);
                }
                "post" => {
                    p.bump();
                    p.bump();
                    if post.is_some() {
                        return Err(dup(p));
                    }
                    post = Some(p.state()?);
                }
                "action" => {
                    p.bump();
                    p.bump();
                    if action.is_some() {
                        return Err(dup(p));
                    }
                    action = Some(p.action()?);
                    p.expect_punct(".")?;
                }
                "reward" => {
                    p.bump();
                    p.bump();
                    if rewards.is_some() {
                        return Err(dup(p));
                    }
                    let mut r = Vec::new();
                    if !p.peek().is_punct(".") {
                        loop {
                            r.push(p.number()?);
                            if !p.eat_punct(",") {
                                break;
                            }
                        }
                    }
                    p.expect_punct(".")?;
                    rewards = Some(r);
                }
                "weight" => {
                    p.bump();
                    p.bump();
                    if weight.is_some() {
                        return Err(dup(p));
                    }
                    let at = p.peek().clone();
                    let w = p.number()?;
                    if w.is_nan() || w < 0.0 {
                        return Err(p.error_at(
                            &at,
                            format!("bad weight `{}` (weights are ≥ 0)", fmt_f64(w)),
                        ));
                    }
                    p.expect_punct(".")?;
                    weight = Some(w);
                }
                _ => break,
            }
        }
        let missing = |what: &str| {
            p.error(format!(
                "experience without `{what}:` (expected `{what}: …` here)"
            ))
        };
        let pre = pre.ok_or_else(|| missing("pre"))?;
        let action = action.ok_or_else(|| missing("action"))?;
        let post = post.ok_or_else(|| missing("post"))?;
        set.push(
            &p.vocab,
            deriver,
            pre,
            action,
            post,
            rewards.unwrap_or_default(),
            weight.unwrap_or(1.0),
        )
        .map_err(|e| p.error_at(&hdr, e.to_string()))?;
    }
    Ok(())
}

/// The experiences of a native file, as a [`DataFile`].
pub fn data_file(doc: NativeDocument) -> DataFile {
    DataFile {
        experiences: doc.experiences.unwrap_or_default(),
        layout: DataLayout::SasSas,
    }
}
