//! libPRADA transition files: SAS_SAS blocks and SASAS trajectories.

use super::literal::parse_raw_list;
use super::state::{parse_action_line, parse_state_line, write_fact, write_state_line};
use super::{is_blank, is_comment};
use crate::derive::Deriver;
use crate::experience::ExperienceSet;
use crate::io::common::{DataFile, DataLayout};
use crate::io::error::{ParseError, Pos, WriteError};
use crate::io::lexer::{LineCursor, LineIndex, fmt_f64, lines, parse_number};
use crate::literal::{Fact, GroundAtom};
use crate::value::Value;
use crate::vocab::{SymbolKind, Vocabulary};
use std::fmt::Write as _;

#[derive(Copy, Clone, PartialEq, Eq, Debug)]
enum Class {
    Blank,
    Comment,
    Reward,
    Action,
    State,
}

fn reward_of(line: &str) -> Option<f64> {
    let t = line.split('#').next().unwrap_or("").trim();
    if t.is_empty() { None } else { parse_number(t) }
}

fn classify(vocab: &Vocabulary, line: &str) -> Class {
    if is_blank(line) {
        return Class::Blank;
    }
    if is_comment(line) {
        return Class::Comment;
    }
    if reward_of(line).is_some() {
        return Class::Reward;
    }
    // An action line is exactly one literal, which has one `)` and no `#`:
    // a line with two `)` before its first `#` is a state (no need to parse
    // it, which is most of the cost of detecting the layout of a big file).
    let code = line.split('#').next().unwrap_or("");
    if code.bytes().filter(|&b| b == b')').nth(1).is_some() {
        return Class::State;
    }
    let mut c = LineCursor::new(line, 0);
    match parse_raw_list(&mut c) {
        Ok(raws) if raws.len() == 1 => match vocab.lookup(raws[0].name) {
            Some(s) if vocab.symbol(s).kind == SymbolKind::Action => Class::Action,
            _ => Class::State,
        },
        _ => Class::State,
    }
}

/// Guess the layout of a transition file: a strict alternation
/// `state action state action … state` with at least two actions and no
/// reward lines is a SASAS trajectory; anything else is SAS_SAS.
pub fn detect_layout(text: &str, vocab: &Vocabulary) -> DataLayout {
    let seq: Vec<Class> = lines(text)
        .map(|(_, l)| classify(vocab, l))
        .filter(|c| !matches!(c, Class::Blank | Class::Comment))
        .collect();
    let actions = seq.iter().filter(|&&c| c == Class::Action).count();
    let alternating = seq.len() % 2 == 1
        && seq.iter().enumerate().all(|(i, &c)| {
            if i % 2 == 0 {
                c == Class::State
            } else {
                c == Class::Action
            }
        });
    if alternating && actions >= 2 {
        DataLayout::Sasas
    } else {
        DataLayout::SasSas
    }
}

/// Header comment of a block: `#<index>` optionally with `weight=<w>` and
/// `rewards=<r1>,<r2>,…` (written by our writer where libPRADA has no syntax).
fn header_extras(line: &str) -> (Option<f64>, Option<Vec<f64>>) {
    let t = line.trim_start().trim_start_matches('#');
    let mut words = t.split_whitespace();
    let Some(first) = words.next() else {
        return (None, None);
    };
    if !first.bytes().all(|b| b.is_ascii_digit()) {
        return (None, None);
    }
    let (mut w, mut r) = (None, None);
    for word in words {
        if let Some(v) = word.strip_prefix("weight=") {
            w = parse_number(v);
        } else if let Some(v) = word.strip_prefix("rewards=") {
            let vals: Option<Vec<f64>> = v.split(',').map(parse_number).collect();
            r = vals;
        }
    }
    (w, r)
}

/// Read a transition file (SAS_SAS blocks or one SASAS trajectory, detected
/// unless `layout` is given) against `vocab`, interning its objects.
pub fn read_transitions(
    text: &str,
    vocab: &mut Vocabulary,
    layout: Option<DataLayout>,
) -> Result<DataFile, ParseError> {
    let layout = layout.unwrap_or_else(|| detect_layout(text, vocab));
    let deriver =
        Deriver::new(vocab).map_err(|e| ParseError::whole_file(format!("vocabulary: {e}")))?;
    let all = LineIndex::new(text);
    let mut set = ExperienceSet::new();
    let push = |vocab: &Vocabulary,
                set: &mut ExperienceSet,
                at: (u32, &str),
                pre: Vec<Fact>,
                action: GroundAtom,
                post: Vec<Fact>,
                rewards: Vec<f64>,
                weight: f64|
     -> Result<(), ParseError> {
        set.push(vocab, &deriver, pre, action, post, rewards, weight)
            .map(|_| ())
            .map_err(|e| {
                ParseError::new(
                    Pos::new(at.0, 1),
                    crate::io::lexer::token_at(at.1, 0),
                    e.to_string(),
                )
            })
    };
    match layout {
        DataLayout::SasSas => {
            let mut i = 0;
            let mut header: Option<&str> = None;
            loop {
                // Pre-state.
                while i < all.len() && (is_blank(all.at(i).1) || is_comment(all.at(i).1)) {
                    if is_comment(all.at(i).1) {
                        header = Some(all.at(i).1);
                    }
                    i += 1;
                }
                if i >= all.len() {
                    break;
                }
                let (pre_n, pre_line) = all.at(i);
                let (weight, rewards_override) = header.map_or((None, None), header_extras);
                header = None;
                let pre = parse_state_line(&mut LineCursor::new(pre_line, pre_n), vocab)?;
                i += 1;
                // Action.
                while i < all.len() && (is_blank(all.at(i).1) || is_comment(all.at(i).1)) {
                    i += 1;
                }
                if i >= all.len() {
                    let last = all.at(all.len() - 1);
                    return Err(ParseError::new(
                        Pos::new(last.0, last.1.chars().count() as u32 + 1),
                        "end of file",
                        format!(
                            "unexpected end of file: the block starting at line {pre_n} has no action line"
                        ),
                    ));
                }
                let (act_n, act_line) = all.at(i);
                let action = parse_action_line(&mut LineCursor::new(act_line, act_n), vocab)?;
                i += 1;
                // Post-state: the next line that is not a comment (blank = empty state).
                while i < all.len() && is_comment(all.at(i).1) {
                    i += 1;
                }
                if i >= all.len() {
                    return Err(ParseError::new(
                        Pos::new(act_n, act_line.chars().count() as u32 + 1),
                        "end of file",
                        format!(
                            "unexpected end of file: the block starting at line {pre_n} has no post-state line"
                        ),
                    ));
                }
                let (post_n, post_line) = all.at(i);
                let post = parse_state_line(&mut LineCursor::new(post_line, post_n), vocab)?;
                i += 1;
                // Optional reward.
                let mut j = i;
                while j < all.len() && (is_blank(all.at(j).1) || is_comment(all.at(j).1)) {
                    j += 1;
                }
                let mut rewards = Vec::new();
                if j < all.len()
                    && let Some(r) = reward_of(all.at(j).1)
                {
                    rewards.push(r);
                    i = j + 1;
                }
                if let Some(r) = rewards_override {
                    rewards = r;
                }
                push(
                    vocab,
                    &mut set,
                    (pre_n, pre_line),
                    pre,
                    action,
                    post,
                    rewards,
                    weight.unwrap_or(1.0),
                )?;
            }
        }
        DataLayout::Sasas => {
            let content: Vec<(u32, &str)> = all
                .iter()
                .filter(|(_, l)| !is_blank(l) && !is_comment(l))
                .collect();
            if content.is_empty() {
                return Ok(DataFile {
                    experiences: set,
                    layout,
                });
            }
            let (n0, l0) = content[0];
            let mut state = parse_state_line(&mut LineCursor::new(l0, n0), vocab)?;
            let mut k = 1;
            while k < content.len() {
                let (an, al) = content[k];
                let action = parse_action_line(&mut LineCursor::new(al, an), vocab)?;
                let Some(&(sn, sl)) = content.get(k + 1) else {
                    return Err(ParseError::new(
                        Pos::new(an, al.chars().count() as u32 + 1),
                        "end of file",
                        "unexpected end of file: a trajectory ends with a state, not an action",
                    ));
                };
                let next = parse_state_line(&mut LineCursor::new(sl, sn), vocab)?;
                push(
                    vocab,
                    &mut set,
                    (an, al),
                    state,
                    action,
                    next.clone(),
                    Vec::new(),
                    1.0,
                )?;
                state = next;
                k += 2;
            }
        }
    }
    Ok(DataFile {
        experiences: set,
        layout,
    })
}

fn primitive_facts(vocab: &Vocabulary, v: crate::state::StateView<'_>) -> std::vec::IntoIter<Fact> {
    v.facts()
        .filter(|f| vocab.symbol(f.atom.symbol).kind == SymbolKind::Primitive)
        .collect::<Vec<_>>()
        .into_iter()
}

fn write_action(vocab: &Vocabulary, a: &GroundAtom, out: &mut String) -> Result<(), WriteError> {
    let f = Fact {
        atom: a.clone(),
        value: Value(1.0),
    };
    write_fact(vocab, &f, out)
}

/// Can `set` be written as one SASAS trajectory: at least two experiences,
/// each starting where the previous one ended, without rewards or weights?
pub fn is_trajectory(set: &ExperienceSet) -> bool {
    set.len() >= 2
        && set
            .iter()
            .all(|e| e.rewards.is_empty() && e.weight.to_bits() == 1.0f64.to_bits())
        && (1..set.len()).all(|i| set.post(i - 1) == set.pre(i))
}

/// Write experiences as a libPRADA transition file. SAS_SAS: one block per
/// experience with a `#<index>` header (carrying `weight=` and `rewards=`
/// where libPRADA has no syntax for them) and a reward line when there is a
/// reward. SASAS: only possible when every post-state is the next pre-state
/// and there are no rewards or weights.
pub fn write_transitions(
    vocab: &Vocabulary,
    set: &ExperienceSet,
    layout: DataLayout,
) -> Result<String, WriteError> {
    let mut out = String::new();
    let empty_check = |v: crate::state::StateView<'_>, i: usize| -> Result<(), WriteError> {
        if primitive_facts(vocab, v).next().is_none() {
            Err(WriteError::new(format!(
                "experience {i} has an empty state, which libPRADA cannot represent"
            )))
        } else {
            Ok(())
        }
    };
    match layout {
        DataLayout::SasSas => {
            for (i, e) in set.iter().enumerate() {
                empty_check(set.pre(i), i)?;
                let _ = write!(out, "#{i}");
                if e.weight.to_bits() != 1.0f64.to_bits() {
                    let _ = write!(out, " weight={}", fmt_f64(e.weight));
                }
                if e.rewards.len() > 1 {
                    let r: Vec<String> = e.rewards.iter().map(|&r| fmt_f64(r)).collect();
                    let _ = write!(out, " rewards={}", r.join(","));
                }
                out.push('\n');
                write_state_line(vocab, primitive_facts(vocab, set.pre(i)), &mut out)?;
                out.push('\n');
                write_action(vocab, &e.action, &mut out)?;
                out.push('\n');
                write_state_line(vocab, primitive_facts(vocab, set.post(i)), &mut out)?;
                out.push('\n');
                if let Some(r) = e.rewards.first() {
                    out.push_str(&fmt_f64(*r));
                    out.push('\n');
                }
                out.push('\n');
            }
        }
        DataLayout::Sasas => {
            for (i, e) in set.iter().enumerate() {
                if !e.rewards.is_empty() || e.weight.to_bits() != 1.0f64.to_bits() {
                    return Err(WriteError::new(format!(
                        "experience {i} has a reward or weight, which a SASAS trajectory cannot hold"
                    )));
                }
                if i > 0 && set.post(i - 1) != set.pre(i) {
                    return Err(WriteError::new(format!(
                        "experience {i} does not start where experience {} ended: not a trajectory (write SAS_SAS instead)",
                        i - 1
                    )));
                }
                empty_check(set.pre(i), i)?;
                empty_check(set.post(i), i)?;
                if i == 0 {
                    out.push_str("# t=0\n");
                    write_state_line(vocab, primitive_facts(vocab, set.pre(0)), &mut out)?;
                    out.push('\n');
                }
                write_action(vocab, &e.action, &mut out)?;
                let _ = write!(out, "\n# t={}\n", i + 1);
                write_state_line(vocab, primitive_facts(vocab, set.post(i)), &mut out)?;
                out.push('\n');
            }
        }
    }
    Ok(out)
}
