//! The native `rules:` section:
//!
//! ```text
//! rules:
//!   default: 0.5 no-change, 0.5 noise.
//!   default grab: 0.9 no-change reward -0.01, 0.1 noise.
//!   rule grab(X):
//!     context: on(X, Y), clear(X).
//!     outcome 0.79: inhand(X), -on(X, Y), -upright(X).
//!     outcome 0.2 reward 1.5: no-change.
//!     noise 0.01.
//! ```
//!
//! Rules are numbered as in libPRADA files: the default rules are rule 0,
//! the `rule` blocks 1, 2, … in file order. A block may state its number
//! (`rule 3 grab(X):`), and so may the global default rule (`default 5:`),
//! as the writer does for rule sets read from files that numbered them
//! otherwise ([`RuleSet::number`]).
//!
//! Printing is exact: `parse(print(rules)) == rules`.

use super::{bound_vars, check_context_literal, check_outcome_literal, check_probability};
use crate::rule::{DefaultRule, Outcome, Rule, RuleNumbers, RuleSet};
use relkin_engine::io::error::ParseError;
use relkin_engine::io::lexer::{TokKind, fmt_f64};
use relkin_engine::io::native::{
    Parser, SectionHook, TermMode, VarScope, parse_document, write_literal, write_objects,
    write_symbols_section,
};
use relkin_engine::{Literal, SymbolKind, Vocabulary};
use std::fmt::Write as _;

/// Parses `rules:` sections into a rule set.
#[derive(Default)]
pub struct RulesHook {
    /// The rules read so far.
    pub rules: RuleSet,
    /// Whether a `rules:` section was seen.
    pub seen: bool,
    have_default: bool,
    /// The number each `rule` block states, if any.
    numbers: Vec<Option<u32>>,
    /// The number the global default rule states, if any.
    default_number: Option<u32>,
}

/// The optional number after `rule` or `default` (`rule 3 grab(X):`,
/// `default 5:`).
fn rule_number(p: &mut Parser<'_>) -> Result<Option<u32>, ParseError> {
    if p.peek().kind != TokKind::Number {
        return Ok(None);
    }
    let at = p.peek().clone();
    let v = p.number()?;
    if !(v >= 0.0 && v.fract() == 0.0 && v <= u32::MAX as f64) {
        return Err(p.error_at(&at, "a rule number must be a whole number ≥ 0"));
    }
    Ok(Some(v as u32))
}

fn prob(p: &mut Parser<'_>) -> Result<f64, ParseError> {
    let at = p.peek().clone();
    let v = p.number()?;
    check_probability(v).map_err(|m| p.error_at(&at, m))?;
    Ok(v)
}

fn opt_reward(p: &mut Parser<'_>) -> Result<Option<f64>, ParseError> {
    if p.eat_kw("reward") {
        Ok(Some(p.number()?))
    } else {
        Ok(None)
    }
}

fn at_rule_end(p: &Parser<'_>) -> bool {
    p.at_eof() || p.at_section_header() || p.peek().is_ident("rule") || p.peek().is_ident("default")
}

impl RulesHook {
    fn default_rule(&mut self, p: &mut Parser<'_>) -> Result<(), ParseError> {
        let kw = p.bump();
        // Only the global default rule has a number (`default 5:`).
        let number = rule_number(p)?;
        let action = if p.peek().is_punct(":") || number.is_some() {
            None
        } else {
            let at = p.peek().clone();
            let a = p.symbol_name()?;
            if p.vocab.symbol(a).kind != SymbolKind::Action {
                return Err(p.error_at(&at, format!("`{}` is not an action", at.text)));
            }
            Some(a)
        };
        p.expect_punct(":")?;
        let no_change = prob(p)?;
        p.expect_kw("no-change")?;
        let r0 = opt_reward(p)?;
        p.expect_punct(",")?;
        let noise = prob(p)?;
        p.expect_kw("noise")?;
        let r1 = opt_reward(p)?;
        p.expect_punct(".")?;
        let d = DefaultRule {
            no_change,
            noise,
            rewards: (r0, r1),
        };
        match action {
            None => {
                if self.have_default {
                    return Err(p.error_at(&kw, "a second global default rule"));
                }
                self.have_default = true;
                self.default_number = number;
                self.rules.default = d;
            }
            Some(a) => {
                if self.rules.action_defaults.insert(a, d).is_some() {
                    return Err(p.error_at(
                        &kw,
                        format!("a second default rule for `{}`", p.vocab.symbol(a).name),
                    ));
                }
            }
        }
        Ok(())
    }

    fn rule(&mut self, p: &mut Parser<'_>) -> Result<(), ParseError> {
        let kw = p.bump();
        let number = rule_number(p)?;
        self.numbers.push(number);
        let mut scope = VarScope::new();
        let at = p.peek().clone();
        let action = p.atom(TermMode::Abstract, &mut scope)?;
        if p.vocab.symbol(action.symbol).kind != SymbolKind::Action {
            return Err(p.error_at(&at, format!("`{}` is not an action", at.text)));
        }
        p.expect_punct(":")?;
        let mut context = Vec::new();
        if p.peek().is_ident("context") && p.peek_at(1).is_punct(":") {
            p.bump();
            p.bump();
            loop {
                if p.peek().is_punct(".")
                    || (p.peek().is_ident("true") && p.peek_at(1).is_punct("."))
                {
                    if p.peek().is_ident("true") {
                        p.bump();
                    }
                    break;
                }
                let lt = p.peek().clone();
                let l = p.literal(TermMode::Abstract, &mut scope)?;
                check_context_literal(&p.vocab, &l).map_err(|m| p.error_at(&lt, m))?;
                context.push(l);
                if !p.eat_punct(",") {
                    break;
                }
            }
            p.expect_punct(".")?;
        }
        let mut outcomes = Vec::new();
        let mut noise = None;
        let mut noise_reward = None;
        while !at_rule_end(p) {
            if p.eat_kw("outcome") {
                let probability = prob(p)?;
                let reward = opt_reward(p)?;
                p.expect_punct(":")?;
                let mut literals = Vec::new();
                if !p.eat_kw("no-change") {
                    loop {
                        if p.peek().is_punct(".") {
                            break;
                        }
                        let lt = p.peek().clone();
                        let l = p.literal(TermMode::Abstract, &mut scope)?;
                        check_outcome_literal(&p.vocab, &l).map_err(|m| p.error_at(&lt, m))?;
                        literals.push((l, lt));
                        if !p.eat_punct(",") {
                            break;
                        }
                    }
                }
                p.expect_punct(".")?;
                outcomes.push((literals, probability, reward));
            } else if p.peek().is_ident("noise") {
                let nt = p.bump();
                if noise.is_some() {
                    return Err(p.error_at(&nt, "a second `noise` statement in one rule"));
                }
                noise = Some(prob(p)?);
                noise_reward = opt_reward(p)?;
                p.expect_punct(".")?;
            } else {
                return Err(p.expected("`context:`, `outcome`, `noise`, `rule` or `default`"));
            }
        }
        // Outcome variables must be bound by the action or the context.
        let partial = Rule {
            action: action.clone(),
            context: context.clone(),
            outcomes: Vec::new(),
            noise: 0.0,
            noise_reward: None,
        };
        let bound = bound_vars(&partial);
        for (lits, _, _) in &outcomes {
            for (l, lt) in lits {
                if l.vars().iter().any(|v| !bound.contains(v)) {
                    return Err(p.error_at(
                        lt,
                        "an outcome variable that occurs in neither the action nor the context",
                    ));
                }
            }
        }
        let map = scope.finish();
        let noise =
            noise.unwrap_or_else(|| (1.0 - outcomes.iter().map(|o| o.1).sum::<f64>()).max(0.0));
        let _ = kw;
        // Exactly as many outcomes as read (collecting from `outcomes` would
        // keep its larger allocation: a large file's rules are most of its
        // memory).
        let mut outs = Vec::with_capacity(outcomes.len());
        outs.extend(
            outcomes
                .into_iter()
                .map(|(lits, probability, reward)| Outcome {
                    literals: lits.iter().map(|(l, _)| VarScope::remap(&map, l)).collect(),
                    probability,
                    reward,
                }),
        );
        self.rules.rules.push(Rule {
            action: VarScope::remap_atom(&map, &action),
            context: context.iter().map(|l| VarScope::remap(&map, l)).collect(),
            outcomes: outs,
            noise,
            noise_reward,
        });
        Ok(())
    }
}

impl SectionHook for RulesHook {
    fn handles(&self, name: &str) -> bool {
        name == "rules"
    }

    fn parse_section(&mut self, _name: &str, p: &mut Parser<'_>) -> Result<(), ParseError> {
        self.seen = true;
        while !p.at_eof() && !p.at_section_header() {
            if p.peek().is_ident("default") && p.peek().kind == TokKind::Ident {
                self.default_rule(p)?;
            } else if p.peek().is_ident("rule") {
                self.rule(p)?;
            } else {
                return Err(p.expected("`rule` or `default`"));
            }
        }
        Ok(())
    }
}

/// Read a native file holding a `rules:` section. Returns the file's
/// vocabulary (its `symbols:` section, or `base` with the file's objects)
/// and the rule set.
pub fn read_rules(
    text: &str,
    base: Option<&Vocabulary>,
) -> Result<(Vocabulary, RuleSet), ParseError> {
    let mut hook = RulesHook::default();
    let doc = parse_document(text, base, Some(&mut hook))?;
    if !hook.seen {
        return Err(ParseError::at_end(text, "no `rules:` section"));
    }
    // Blocks without a number keep their position's.
    let numbers: Vec<Option<u32>> = (hook.numbers.iter().zip(1..))
        .map(|(n, k)| Some(n.unwrap_or(k)))
        .collect();
    hook.rules.numbers = RuleNumbers::from_file(hook.default_number, &numbers);
    Ok((doc.vocab, hook.rules))
}

/// Write a default rule: the global one (`action` `None`) with its `number`
/// if it has one other than 0, or an action's.
fn write_default(action: Option<&str>, number: u32, d: &DefaultRule, out: &mut String) {
    out.push_str("  default");
    if let Some(a) = action {
        out.push(' ');
        out.push_str(a);
    } else if number != 0 {
        let _ = write!(out, " {number}");
    }
    let _ = write!(out, ": {} no-change", fmt_f64(d.no_change));
    if let Some(r) = d.rewards.0 {
        let _ = write!(out, " reward {}", fmt_f64(r));
    }
    let _ = write!(out, ", {} noise", fmt_f64(d.noise));
    if let Some(r) = d.rewards.1 {
        let _ = write!(out, " reward {}", fmt_f64(r));
    }
    out.push_str(".\n");
}

fn write_list(vocab: &Vocabulary, ls: &[Literal], out: &mut String) {
    for (i, l) in ls.iter().enumerate() {
        if i > 0 {
            out.push_str(", ");
        }
        write_literal(vocab, l, out);
    }
}

/// Write one rule as the `rules:` section shows it (`  rule [N] a(X):`,
/// its context, outcomes and noise, one per line); `number` is written when
/// given.
pub fn write_rule(vocab: &Vocabulary, r: &Rule, number: Option<u32>, out: &mut String) {
    out.push_str("  rule ");
    if let Some(n) = number {
        let _ = write!(out, "{n} ");
    }
    write_literal(vocab, &Literal::pos(r.action.clone()), out);
    out.push_str(":\n");
    if !r.context.is_empty() {
        out.push_str("    context: ");
        write_list(vocab, &r.context, out);
        out.push_str(".\n");
    }
    for o in &r.outcomes {
        let _ = write!(out, "    outcome {}", fmt_f64(o.probability));
        if let Some(rw) = o.reward {
            let _ = write!(out, " reward {}", fmt_f64(rw));
        }
        out.push_str(": ");
        if o.literals.is_empty() {
            out.push_str("no-change");
        } else {
            write_list(vocab, &o.literals, out);
        }
        out.push_str(".\n");
    }
    let _ = write!(out, "    noise {}", fmt_f64(r.noise));
    if let Some(rw) = r.noise_reward {
        let _ = write!(out, " reward {}", fmt_f64(rw));
    }
    out.push_str(".\n");
}

/// Write the `rules:` section.
pub fn write_rules_section(vocab: &Vocabulary, rs: &RuleSet, out: &mut String) {
    out.push_str("rules:\n");
    write_default(None, rs.number(None), &rs.default, out);
    for (a, d) in &rs.action_defaults {
        write_default(Some(&vocab.symbol(*a).name), 0, d, out);
    }
    for (k, r) in rs.rules.iter().enumerate() {
        let number = rs.numbers.is_some().then(|| rs.number(Some(k)));
        write_rule(vocab, r, number, out);
    }
}

/// Write a rule set in native syntax, preceded by the vocabulary's objects
/// and (when `with_symbols`) its symbols.
pub fn write_rules(vocab: &Vocabulary, rs: &RuleSet, with_symbols: bool) -> String {
    let mut out = String::from("# relkin native format\n");
    write_objects(vocab, &mut out);
    if with_symbols {
        write_symbols_section(vocab, &mut out);
    }
    write_rules_section(vocab, rs, &mut out);
    out
}
