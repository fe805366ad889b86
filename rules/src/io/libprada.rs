//! libPRADA rules files (`RuleSet::write` / `RuleSet::read` of the
//! reference) and, read only, the rule-set container dumps that its
//! per-action learner writes (`RuleSetContainer::write`).
//!
//! Reading follows the reference, with its repairs: a rule without a
//! `<noise>` outcome gets the remaining probability mass; a zero noise
//! probability becomes 1e-6, taken from the first outcome; a file without a
//! default rule gets the default 0.5 / 0.5 one. Rewards are read both from
//! `R r` lines and from `= REWARD r` suffixes. Writing uses the reference's
//! layout and its 3 significant digits (values below 0.001 are written `0`),
//! so it is lossy; per-action default rules, which the format lacks, are
//! written as `# relkin default rule: <action> <p_no_change> <p_noise>`
//! comments that the reference skips and this reader understands.

use super::{bound_vars, check_context_literal, check_outcome_literal, check_probability};
use crate::rule::{DefaultRule, Outcome, Rule, RuleNumbers, RuleSet};
use relkin_engine::io::error::{ParseError, Pos, WriteError};
use relkin_engine::io::lexer::{
    LineCursor, LineIndex, fmt_f64, fmt_g, parse_number, scan_number, token_at,
};
use relkin_engine::io::libprada::{parse_raw_list, resolve_abstract, write_literal};
use relkin_engine::{Atom, Literal, SymbolId, SymbolKind, Vocabulary};
use std::fmt::Write as _;

/// Marker of our per-action default-rule comments.
const DEFAULT_MARK: &str = "# relkin default rule:";

/// Zero noise is replaced by this (libPRADA).
pub const MIN_NOISE: f64 = 1e-6;

#[derive(Clone, Copy)]
struct Line<'a> {
    n: u32,
    text: &'a str,
}

/// The lines of a file, indexed (8 bytes per line, see [`LineIndex`]).
struct Lines<'a>(LineIndex<'a>);

impl<'a> Lines<'a> {
    fn len(&self) -> usize {
        self.0.len()
    }
    fn get(&self, i: usize) -> Option<Line<'a>> {
        self.0.get(i).map(|(n, text)| Line { n, text })
    }
    fn at(&self, i: usize) -> Line<'a> {
        let (n, text) = self.0.at(i);
        Line { n, text }
    }
    fn iter(&self) -> impl Iterator<Item = Line<'a>> + '_ {
        (0..self.len()).map(|i| self.at(i))
    }
}

impl<'a> Line<'a> {
    fn trimmed(&self) -> &'a str {
        self.text.trim()
    }
    fn cursor(&self) -> LineCursor<'a> {
        LineCursor::new(self.text, self.n)
    }
    fn error(&self, msg: impl Into<String>) -> ParseError {
        let off = self.text.len() - self.text.trim_start().len();
        ParseError::new(
            Pos::new(self.n, relkin_engine::io::lexer::column_of(self.text, off)),
            token_at(self.text, off),
            msg,
        )
    }
}

/// An outcome line as read.
enum OutLine {
    Outcome(Outcome),
    Noise(f64, Option<f64>),
}

fn parse_prob<'a>(c: &mut LineCursor<'a>) -> Result<f64, ParseError> {
    c.skip_ws();
    let at = c.offset();
    let n = scan_number(c.rest()).unwrap_or(0);
    let tok = token_at(c.text(), at);
    let p = if n > 0 {
        parse_number(&c.rest()[..n])
    } else {
        None
    };
    let follows = c.rest()[n..].chars().next();
    match p {
        Some(p) if follows.is_none_or(|ch| ch.is_whitespace() || ch == '<' || ch == '#') => {
            check_probability(p).map_err(|m| c.error_at(at, tok, m))?;
            c.set_offset(at + n);
            Ok(p)
        }
        _ => Err(c.error_at(
            at,
            tok,
            format!(
                "bad number `{}` (expected the outcome's probability)",
                relkin_engine::io::error::show_token(tok)
            ),
        )),
    }
}

/// Parse an outcome line `prob (literals | <no-change> | <noise>) [= REWARD r] [# …]`.
fn parse_outcome_line(line: &Line<'_>, vocab: &Vocabulary) -> Result<OutLine, ParseError> {
    // Cut the comment and the `= REWARD r` suffix first.
    let mut text = line.text;
    if let Some(h) = text.find('#') {
        text = &text[..h];
    }
    let mut reward = None;
    if let Some(k) = text.find("= REWARD") {
        let rt = text[k + "= REWARD".len()..].trim();
        let c = line.cursor();
        let at = k
            + "= REWARD".len()
            + (text[k + "= REWARD".len()..].len()
                - text[k + "= REWARD".len()..].trim_start().len());
        reward = Some(parse_number(rt).ok_or_else(|| {
            c.error_at(
                at,
                token_at(line.text, at),
                format!("bad reward `{}`", relkin_engine::io::error::show_token(rt)),
            )
        })?);
        text = &text[..k];
    }
    let mut c = LineCursor::new(text, line.n);
    let p = parse_prob(&mut c)?;
    c.skip_ws();
    if c.rest().starts_with('<') {
        let at = c.offset();
        let word = c.take_while(|ch| !ch.is_whitespace());
        let kind = match word {
            "<noise>" => Some(true),
            "<no-change>" => Some(false),
            _ => None,
        };
        let Some(noise) = kind else {
            return Err(c.error_at(
                at,
                word,
                format!("unknown outcome `{word}` (expected `<noise>`, `<no-change>` or literals)"),
            ));
        };
        if !c.at_end() {
            return Err(c.error(format!(
                "unexpected `{}` after `{word}`",
                relkin_engine::io::error::show_token(c.token())
            )));
        }
        return Ok(if noise {
            OutLine::Noise(p, reward)
        } else {
            OutLine::Outcome(Outcome {
                literals: Vec::new(),
                probability: p,
                reward,
            })
        });
    }
    let raws = parse_raw_list(&mut c)?;
    let mut lits = Vec::with_capacity(raws.len());
    for r in &raws {
        let l = resolve_abstract(&c, vocab, r)?;
        check_outcome_literal(vocab, &l)
            .map_err(|m| c.error_at(r.start, &c.text()[r.start..r.end], m))?;
        lits.push(l);
    }
    Ok(OutLine::Outcome(Outcome {
        literals: lits,
        probability: p,
        reward,
    }))
}

fn parse_context(
    line: &Line<'_>,
    text_from: usize,
    vocab: &Vocabulary,
) -> Result<Vec<Literal>, ParseError> {
    let mut c = line.cursor();
    c.set_offset(text_from);
    c.skip_ws();
    if c.rest().trim_start().starts_with("--") {
        c.eat_str("--");
        if !c.at_end() && c.peek() != Some('#') {
            return Err(c.error("unexpected text after `--` (the empty context)"));
        }
        return Ok(Vec::new());
    }
    let raws = parse_raw_list(&mut c)?;
    let mut out = Vec::with_capacity(raws.len());
    for r in &raws {
        let l = resolve_abstract(&c, vocab, r)?;
        check_context_literal(vocab, &l)
            .map_err(|m| c.error_at(r.start, &c.text()[r.start..r.end], m))?;
        out.push(l);
    }
    Ok(out)
}

/// The action of a rule: `default()` (`None`) or an action literal.
fn parse_action(
    line: &Line<'_>,
    from: usize,
    vocab: &Vocabulary,
) -> Result<Option<Atom>, ParseError> {
    let mut c = line.cursor();
    c.set_offset(from);
    c.skip_ws();
    if c.rest().split('#').next().unwrap_or("").trim() == "default()" {
        return Ok(None);
    }
    let raws = parse_raw_list(&mut c)?;
    if raws.len() != 1 {
        return Err(line.error(format!(
            "expected exactly one action literal, found {}",
            raws.len()
        )));
    }
    let r = &raws[0];
    let l = resolve_abstract(&c, vocab, r)?;
    match l {
        Literal::Pred {
            atom,
            positive: true,
        } if vocab.symbol(atom.symbol).kind == SymbolKind::Action => Ok(Some(atom)),
        _ => Err(c.error_at(
            r.start,
            &c.text()[r.start..r.end],
            format!("`{}` is not an action literal", &c.text()[r.start..r.end]),
        )),
    }
}

/// Assemble a rule from its outcome lines, applying the reference's repairs
/// (missing noise gets the remaining mass; zero noise becomes 1e-6).
fn assemble(
    header: &Line<'_>,
    action: Option<Atom>,
    context: Vec<Literal>,
    outs: Vec<(Line<'_>, OutLine)>,
) -> Result<Result<Rule, DefaultRule>, ParseError> {
    let noise_lines = outs
        .iter()
        .filter(|(_, o)| matches!(o, OutLine::Noise(..)))
        .count();
    let mut outcomes = Vec::with_capacity(outs.len() - noise_lines);
    let mut noise: Option<(f64, Option<f64>)> = None;
    for (line, o) in outs {
        if noise.is_some() {
            return Err(line.error("an outcome after `<noise>` (the noise outcome comes last)"));
        }
        match o {
            OutLine::Outcome(o) => outcomes.push(o),
            OutLine::Noise(p, r) => noise = Some((p, r)),
        }
    }
    let (mut pn, noise_reward) = match noise {
        Some(n) => n,
        None => {
            let rest = 1.0 - outcomes.iter().map(|o| o.probability).sum::<f64>();
            (if rest > 1e-12 { rest } else { 0.0 }, None)
        }
    };
    if pn == 0.0 {
        pn = MIN_NOISE;
        if let Some(o) = outcomes.first_mut() {
            o.probability = (o.probability - MIN_NOISE).max(0.0);
        }
    }
    match action {
        Some(action) => {
            let rule = Rule {
                action,
                context,
                outcomes,
                noise: pn,
                noise_reward,
            };
            let bound = bound_vars(&rule);
            for o in &rule.outcomes {
                for l in &o.literals {
                    if let Some(v) = l.vars().into_iter().find(|v| !bound.contains(v)) {
                        return Err(header.error(format!(
                            "outcome variable `{}` of this rule occurs in neither its action nor its context",
                            relkin_engine::io::common::libprada_var_name(v).unwrap_or("?")
                        )));
                    }
                }
            }
            Ok(Ok(rule))
        }
        None => {
            if !context.is_empty() {
                return Err(header.error("the default rule has an empty context"));
            }
            let mut d = DefaultRule {
                no_change: 0.0,
                noise: pn,
                rewards: (None, noise_reward),
            };
            let mut seen = false;
            for o in outcomes {
                if !o.literals.is_empty() || seen {
                    return Err(
                        header.error("the default rule has only a no-change and a noise outcome")
                    );
                }
                seen = true;
                d.no_change = o.probability;
                d.rewards.0 = o.reward;
            }
            Ok(Err(d))
        }
    }
}

fn parse_default_comment(
    line: &Line<'_>,
    vocab: &Vocabulary,
) -> Result<(SymbolId, DefaultRule), ParseError> {
    let rest = line.trimmed()[DEFAULT_MARK.len()..].trim();
    let words: Vec<&str> = rest.split_whitespace().collect();
    let bad = || {
        line.error(format!("bad default-rule comment (expected `{DEFAULT_MARK} <action> <p_no_change> <p_noise> [reward=r] [noise_reward=r]`)"))
    };
    if words.len() < 3 {
        return Err(bad());
    }
    let a = vocab
        .lookup(words[0])
        .filter(|&a| vocab.symbol(a).kind == SymbolKind::Action)
        .ok_or_else(|| {
            line.error(format!(
                "unknown action `{}` in a default-rule comment",
                words[0]
            ))
        })?;
    let p = parse_number(words[1]).ok_or_else(bad)?;
    let q = parse_number(words[2]).ok_or_else(bad)?;
    check_probability(p).map_err(|m| line.error(m))?;
    check_probability(q).map_err(|m| line.error(m))?;
    let mut d = DefaultRule {
        no_change: p,
        noise: q,
        rewards: (None, None),
    };
    for w in &words[3..] {
        if let Some(v) = w.strip_prefix("reward=") {
            d.rewards.0 = Some(parse_number(v).ok_or_else(bad)?);
        } else if let Some(v) = w.strip_prefix("noise_reward=") {
            d.rewards.1 = Some(parse_number(v).ok_or_else(bad)?);
        } else {
            return Err(bad());
        }
    }
    Ok((a, d))
}

fn is_outcome_line(t: &str) -> bool {
    t.starts_with(|c: char| c.is_ascii_digit() || c == '.')
}

fn is_reward_line(t: &str) -> bool {
    t.starts_with('R')
}

/// Read a libPRADA rules file (or a container dump) against `vocab`.
pub fn read_rules(text: &str, vocab: &Vocabulary) -> Result<RuleSet, ParseError> {
    let all = Lines(LineIndex::new(text));
    let has_action = all.iter().any(|l| l.trimmed().starts_with("ACTION:"));
    if !has_action && all.iter().any(|l| l.trimmed().starts_with("CONTEXT:")) {
        return read_dump(&all, vocab);
    }
    let mut rs = RuleSet::default();
    // One rule per `ACTION:` (reserved: a large file's rules are most of its memory).
    rs.rules.reserve(text.matches("ACTION:").count());
    let mut have_default = false;
    let mut i = 0;
    // The last `# Rule #N` header seen, and the numbers of the rules read.
    let mut header_no: Option<u32> = None;
    let mut numbers = FileNumbers::default();
    let skip = |i: &mut usize, rs: &mut RuleSet, no: &mut Option<u32>| -> Result<(), ParseError> {
        while *i < all.len() {
            let t = all.at(*i).trimmed();
            if t.starts_with(DEFAULT_MARK) {
                let (a, d) = parse_default_comment(&all.at(*i), vocab)?;
                rs.action_defaults.insert(a, d);
            } else if let Some(n) = rule_header(t) {
                *no = Some(n);
            } else if !(t.is_empty() || t.starts_with('#')) {
                break;
            }
            *i += 1;
        }
        Ok(())
    };
    loop {
        skip(&mut i, &mut rs, &mut header_no)?;
        if i >= all.len() {
            break;
        }
        let header = &all.at(i);
        // The header before `ACTION:` (later ones belong to the next rule).
        let number = header_no.take();
        let t = header.trimmed();
        if !t.starts_with("ACTION:") {
            return Err(header.error(format!(
                "expected `ACTION:`, found `{}`",
                relkin_engine::io::error::show_token(token_at(t, 0))
            )));
        }
        // The action: on the same line after `ACTION:` or on the next line.
        let after = header.text.find("ACTION:").expect("ACTION:") + "ACTION:".len();
        let action = if header.text[after..].trim().is_empty() {
            i += 1;
            skip(&mut i, &mut rs, &mut header_no)?;
            let Some(l) = all.get(i) else {
                return Err(header.error("unexpected end of file: `ACTION:` without an action"));
            };
            parse_action(&l, 0, vocab)?
        } else {
            parse_action(header, after, vocab)?
        };
        i += 1;
        skip(&mut i, &mut rs, &mut header_no)?;
        let Some(cl) = all.get(i) else {
            return Err(header.error("unexpected end of file: a rule without `CONTEXT:`"));
        };
        if !cl.trimmed().starts_with("CONTEXT:") {
            return Err(cl.error("expected `CONTEXT:`"));
        }
        let after = cl.text.find("CONTEXT:").expect("CONTEXT:") + "CONTEXT:".len();
        let context = if cl.text[after..].trim().is_empty() {
            i += 1;
            skip(&mut i, &mut rs, &mut header_no)?;
            match all.get(i) {
                Some(l) if l.trimmed().starts_with("OUTCOMES:") => {
                    i -= 1;
                    Vec::new()
                }
                Some(l) => parse_context(&l, 0, vocab)?,
                None => return Err(cl.error("unexpected end of file after `CONTEXT:`")),
            }
        } else {
            parse_context(&cl, after, vocab)?
        };
        i += 1;
        skip(&mut i, &mut rs, &mut header_no)?;
        match all.get(i) {
            Some(l) if l.trimmed().starts_with("OUTCOMES:") => {}
            Some(l) => return Err(l.error("expected `OUTCOMES:`")),
            None => return Err(header.error("unexpected end of file: a rule without `OUTCOMES:`")),
        }
        i += 1;
        let mut outs: Vec<(Line<'_>, OutLine)> = Vec::new();
        loop {
            skip(&mut i, &mut rs, &mut header_no)?;
            let Some(l) = all.get(i) else { break };
            let t = l.trimmed();
            if is_outcome_line(t) {
                outs.push((
                    Line {
                        n: l.n,
                        text: l.text,
                    },
                    parse_outcome_line(&l, vocab)?,
                ));
            } else if is_reward_line(t) {
                let num = t
                    .trim_start_matches(|c: char| c.is_alphabetic() || c == ':' || c == '=')
                    .trim();
                let r = parse_number(num).ok_or_else(|| {
                    l.error(format!(
                        "bad reward line `{}`",
                        relkin_engine::io::error::show_token(t)
                    ))
                })?;
                match outs.last_mut() {
                    Some((_, OutLine::Outcome(o))) => o.reward = Some(r),
                    Some((_, OutLine::Noise(_, nr))) => *nr = Some(r),
                    None => return Err(l.error("a reward line before any outcome")),
                }
            } else {
                break;
            }
            i += 1;
        }
        match assemble(header, action, context, outs)? {
            Ok(rule) => {
                rs.rules.push(rule);
                numbers.rules.push(number);
            }
            Err(d) => {
                if have_default {
                    return Err(header.error("a second default rule"));
                }
                have_default = true;
                rs.default = d;
                numbers.default = number;
            }
        }
    }
    rs.numbers = numbers.finish();
    Ok(rs)
}

/// The rule numbers a file shows, as read.
#[derive(Default)]
struct FileNumbers {
    default: Option<u32>,
    rules: Vec<Option<u32>>,
}

impl FileNumbers {
    fn finish(self) -> Option<RuleNumbers> {
        RuleNumbers::from_file(self.default, &self.rules)
    }
}

/// The number of a rules-file header `# Rule #N  (k out of n)`.
fn rule_header(t: &str) -> Option<u32> {
    let rest = t.strip_prefix('#')?.trim_start().strip_prefix("Rule #")?;
    let digits = rest.split(|c: char| !c.is_ascii_digit()).next()?;
    digits.parse().ok()
}

/// The number of a container dump's rule line `# N    (48%, 14/29)`.
fn dump_header(t: &str) -> Option<u32> {
    let rest = t.strip_prefix('#')?.trim_start();
    let end = rest.find(|c: char| !c.is_ascii_digit())?;
    let (digits, tail) = rest.split_at(end);
    if digits.is_empty() || !tail.trim_start().starts_with('(') {
        return None;
    }
    digits.parse().ok()
}

/// Read a rule-set container dump (`# *** RULES ***`, `##### action`,
/// `CONTEXT: …`, `OUT:` and outcome lines with `# [...]` comments; sections
/// `# ====…` followed by an action name hold one action's rules and its own
/// default rule).
fn read_dump(all: &Lines<'_>, vocab: &Vocabulary) -> Result<RuleSet, ParseError> {
    let mut rs = RuleSet::default();
    let mut section: Option<SymbolId> = None;
    let mut action: Option<Option<Atom>> = None;
    let mut i = 0;
    let mut expect_section_name = false;
    let mut dump_no: Option<u32> = None;
    let mut numbers = FileNumbers::default();
    while i < all.len() {
        let l = &all.at(i);
        let t = l.trimmed();
        if t.starts_with("# ====") {
            expect_section_name = true;
            i += 1;
            continue;
        }
        if t.starts_with("#####") {
            let off = l.text.find("#####").expect("#####") + 5;
            action = Some(parse_action(l, off, vocab)?);
            i += 1;
            continue;
        }
        if t.is_empty() || t.starts_with('#') || t.starts_with("ACHTUNG") {
            if let Some(n) = dump_header(t) {
                dump_no = Some(n);
            }
            i += 1;
            continue;
        }
        if expect_section_name {
            expect_section_name = false;
            let name = t;
            let a = vocab
                .lookup(name)
                .filter(|&a| vocab.symbol(a).kind == SymbolKind::Action)
                .ok_or_else(|| {
                    l.error(format!(
                        "expected an action name after the `# ====` line, found `{}`",
                        relkin_engine::io::error::show_token(name)
                    ))
                })?;
            section = Some(a);
            action = None;
            i += 1;
            continue;
        }
        if !t.starts_with("CONTEXT:") {
            return Err(l.error(format!(
                "expected `CONTEXT:`, found `{}`",
                relkin_engine::io::error::show_token(token_at(t, 0))
            )));
        }
        let Some(act) = action.clone() else {
            return Err(l.error("a rule before any `##### <action>` line"));
        };
        let number = dump_no.take();
        let off = l.text.find("CONTEXT:").expect("CONTEXT:") + "CONTEXT:".len();
        let context = parse_context(l, off, vocab)?;
        let header = Line {
            n: l.n,
            text: l.text,
        };
        i += 1;
        while i < all.len()
            && (all.at(i).trimmed().is_empty() || all.at(i).trimmed().starts_with('#'))
        {
            i += 1;
        }
        match all.get(i) {
            Some(o) if o.trimmed().starts_with("OUT:") => i += 1,
            Some(o) => return Err(o.error("expected `OUT:`")),
            None => return Err(header.error("unexpected end of file: a rule without `OUT:`")),
        }
        let mut outs = Vec::new();
        while let Some(o) = all.get(i) {
            if !is_outcome_line(o.trimmed()) {
                break;
            }
            outs.push((
                Line {
                    n: o.n,
                    text: o.text,
                },
                parse_outcome_line(&o, vocab)?,
            ));
            i += 1;
        }
        if let Some(a) = &act
            && let Some(s) = section
            && a.symbol != s
        {
            return Err(header.error(format!(
                "a rule for `{}` in the section of `{}`",
                vocab.symbol(a.symbol).name,
                vocab.symbol(s).name
            )));
        }
        match assemble(&header, act, context, outs)? {
            Ok(rule) => {
                rs.rules.push(rule);
                numbers.rules.push(number);
            }
            Err(d) => match section {
                Some(s) => {
                    rs.action_defaults.insert(s, d);
                }
                None => {
                    rs.default = d;
                    numbers.default = number;
                }
            },
        }
    }
    rs.numbers = numbers.finish();
    Ok(rs)
}

/// A probability as the reference writes it: 3 significant digits, `0`
/// below 0.001.
pub fn fmt_prob(p: f64) -> String {
    if p < 0.001 { "0".into() } else { fmt_g(p, 3) }
}

fn write_outcome(
    vocab: &Vocabulary,
    p: f64,
    lits: Option<&[Literal]>,
    reward: Option<f64>,
    out: &mut String,
) -> Result<(), WriteError> {
    let _ = write!(out, "  {} ", fmt_prob(p));
    match lits {
        None => out.push_str("<noise>"),
        Some([]) => out.push_str("<no-change>"),
        Some(ls) => {
            for l in ls {
                write_literal(vocab, l, out)?;
                out.push(' ');
            }
        }
    }
    if let Some(r) = reward {
        let _ = write!(out, "  = REWARD {}", fmt_g(r, 3));
    }
    out.push('\n');
    Ok(())
}

/// Write one rule's `ACTION:`, `CONTEXT:` and `OUTCOMES:` blocks (without
/// the `# Rule #N` header line), followed by an empty line.
pub fn write_rule(vocab: &Vocabulary, r: &Rule, out: &mut String) -> Result<(), WriteError> {
    out.push_str("ACTION:\n  ");
    write_literal(vocab, &Literal::pos(r.action.clone()), out)?;
    out.push_str("\nCONTEXT:\n  ");
    if r.context.is_empty() {
        out.push_str("--");
    }
    for l in &r.context {
        write_literal(vocab, l, out)?;
        out.push(' ');
    }
    out.push_str("\nOUTCOMES:\n");
    for o in &r.outcomes {
        write_outcome(vocab, o.probability, Some(&o.literals), o.reward, out)?;
    }
    write_outcome(vocab, r.noise, None, r.noise_reward, out)?;
    out.push('\n');
    Ok(())
}

/// Write a rule set in the reference's layout (`#rules = N`, `# Rule #i`,
/// `ACTION:` / `CONTEXT:` / `OUTCOMES:` blocks, default rule first, then the
/// rules in their order). Lossy: probabilities and rewards at 3 significant
/// digits (probabilities below 0.001 as `0`); per-action default rules are
/// written as `# relkin default rule: …` comments (exact).
pub fn write_rules(vocab: &Vocabulary, rs: &RuleSet) -> Result<String, WriteError> {
    let n = rs.rules.len() + 1;
    let mut out = String::new();
    let _ = writeln!(out, "#rules = {n}");
    for (a, d) in &rs.action_defaults {
        let _ = write!(
            out,
            "{DEFAULT_MARK} {} {} {}",
            vocab.symbol(*a).name,
            fmt_f64(d.no_change),
            fmt_f64(d.noise)
        );
        if let Some(r) = d.rewards.0 {
            let _ = write!(out, " reward={}", fmt_f64(r));
        }
        if let Some(r) = d.rewards.1 {
            let _ = write!(out, " noise_reward={}", fmt_f64(r));
        }
        out.push('\n');
    }
    let d = &rs.default;
    let _ = writeln!(
        out,
        "# Rule #{}  (1 out of {n})\nACTION:\n  default()\nCONTEXT:\n  --\nOUTCOMES:",
        rs.number(None)
    );
    write_outcome(vocab, d.no_change, Some(&[]), d.rewards.0, &mut out)?;
    write_outcome(vocab, d.noise, None, d.rewards.1, &mut out)?;
    out.push('\n');
    for (k, r) in rs.rules.iter().enumerate() {
        let _ = writeln!(
            out,
            "# Rule #{}  ({} out of {n})",
            rs.number(Some(k)),
            k + 2
        );
        write_rule(vocab, r, &mut out)?;
    }
    Ok(out)
}
