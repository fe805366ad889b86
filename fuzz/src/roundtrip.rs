//! The round-trip properties: whatever a reader accepts, its writer prints
//! and the reader reads back to the same value. Native printing is exact
//! (and printing what was read back gives the same text); libPRADA printing
//! is exact for symbols, states, transitions and goals and keeps rules up to
//! the 3 significant digits of the reference's writer. A libPRADA value is
//! also printed natively, which must be exact.
//!
//! A value a writer refuses (a [`relkin_engine::io::WriteError`], e.g. an
//! object name libPRADA cannot express) ends the check; a printed text that
//! does not read back is a failure.

use crate::same;
use relkin_engine::Vocabulary;
use relkin_engine::io::common::experience_sets_equivalent;
use relkin_engine::io::{self, DataLayout, Syntax, experience_sets_equal, vocabularies_equal};
use relkin_rules::io as rules_io;
use relkin_rules::{DefaultRule, RuleSet};

/// What a round-trip input holds (the high nibble of its selector byte).
#[derive(Copy, Clone, Debug, PartialEq, Eq)]
pub enum Kind {
    /// A symbols file.
    Symbols,
    /// A state.
    State,
    /// Transitions (the layout detected).
    Transitions,
    /// A rule set.
    Rules,
    /// A goal.
    Goal,
}

impl Kind {
    /// The kind a selector byte names.
    pub fn of(selector: u8) -> Kind {
        [
            Kind::Symbols,
            Kind::State,
            Kind::Transitions,
            Kind::Rules,
            Kind::Goal,
        ][(selector >> 4) as usize % 5]
    }
}

fn reread_failed(what: &str, syntax: Syntax, text: &str, e: impl std::fmt::Display) -> ! {
    panic!("{what} printed as {syntax} does not read back: {e}\n--- printed ---\n{text}")
}

/// Print `v` natively and read it back: the same vocabulary, and printing
/// that gives the same text.
fn native_symbols(v: &Vocabulary) {
    let t = io::write_symbols(v, Syntax::Native).expect("native printing never fails");
    let back = io::read_symbols(&t, Syntax::Native, None)
        .unwrap_or_else(|e| reread_failed("a vocabulary", Syntax::Native, &t, e));
    assert!(vocabularies_equal(v, &back), "native symbols:\n{t}");
    assert_eq!(io::write_symbols(&back, Syntax::Native).unwrap(), t);
}

/// The libPRADA round trip of `text` read against the vocabulary `base`
/// (symbols files are read on their own).
pub fn libprada(kind: Kind, base: &Vocabulary, text: &str) {
    let lp = Syntax::LibPrada;
    match kind {
        Kind::Symbols => {
            let Ok(v) = io::read_symbols(text, lp, None) else {
                return;
            };
            native_symbols(&v);
            let Ok(t) = io::write_symbols(&v, lp) else {
                return;
            };
            let back = io::read_symbols(&t, lp, None)
                .unwrap_or_else(|e| reread_failed("a vocabulary", lp, &t, e));
            assert!(vocabularies_equal(&v, &back), "libPRADA symbols:\n{t}");
        }
        Kind::State => {
            let mut v = base.clone();
            let Ok(facts) = io::read_state(text, lp, &mut v, None) else {
                return;
            };
            native_state(&v, &facts);
            let Ok(t) = io::write_state(&v, &facts, lp) else {
                return;
            };
            let mut v2 = v.clone();
            let back = io::read_state(&t, lp, &mut v2, None)
                .unwrap_or_else(|e| reread_failed("a state", lp, &t, e));
            assert_eq!(back, facts, "libPRADA state:\n{t}");
        }
        Kind::Transitions => {
            let mut v = base.clone();
            let Ok(d) = io::read_experiences(text, lp, &mut v, None, None) else {
                return;
            };
            native_experiences(&v, &d.experiences);
            let Ok(t) = io::write_experiences(&v, &d.experiences, lp, d.layout) else {
                return;
            };
            let mut v2 = base.clone();
            let back = io::read_experiences(&t, lp, &mut v2, None, None)
                .unwrap_or_else(|e| reread_failed("transitions", lp, &t, e));
            assert_eq!(back.layout, d.layout, "layout of\n{t}");
            assert!(
                experience_sets_equivalent(&v, &d.experiences, &v2, &back.experiences),
                "libPRADA transitions:\n{t}"
            );
        }
        Kind::Rules => {
            let mut v = base.clone();
            let Ok(rs) = rules_io::read_rules(text, lp, &mut v, None) else {
                return;
            };
            native_rules(&v, &rs);
            let Ok(t) = rules_io::write_rules(&v, &rs, lp) else {
                return;
            };
            let mut v2 = v.clone();
            let back = rules_io::read_rules(&t, lp, &mut v2, None)
                .unwrap_or_else(|e| reread_failed("rules", lp, &t, e));
            assert_close(&rs, &back, &t);
        }
        Kind::Goal => {
            let mut v = base.clone();
            let Ok(g) = io::read_goal(text, lp, &mut v, None) else {
                return;
            };
            for syn in [lp, Syntax::Native] {
                let Ok(t) = io::write_goal(&v, &g, syn) else {
                    continue;
                };
                let mut v2 = if syn == lp {
                    v.clone()
                } else {
                    Vocabulary::new()
                };
                let back = io::read_goal(&t, syn, &mut v2, None)
                    .unwrap_or_else(|e| reread_failed("a goal", syn, &t, e));
                assert!(same(&back, &g), "{syn} goal:\n{t}");
            }
        }
    }
}

fn native_state(v: &Vocabulary, facts: &[relkin_engine::Fact]) {
    let t = io::write_state(v, facts, Syntax::Native).expect("native printing never fails");
    let mut v2 = Vocabulary::new();
    let back = io::read_state(&t, Syntax::Native, &mut v2, None)
        .unwrap_or_else(|e| reread_failed("a state", Syntax::Native, &t, e));
    assert!(same(&back.as_slice(), &facts), "native state:\n{t}");
    assert!(vocabularies_equal(v, &v2), "native state vocabulary:\n{t}");
    assert_eq!(io::write_state(&v2, &back, Syntax::Native).unwrap(), t);
}

fn native_experiences(v: &Vocabulary, set: &relkin_engine::ExperienceSet) {
    let t = io::write_experiences(v, set, Syntax::Native, DataLayout::SasSas)
        .expect("native printing never fails");
    let mut v2 = Vocabulary::new();
    let back = io::read_experiences(&t, Syntax::Native, &mut v2, None, None)
        .unwrap_or_else(|e| reread_failed("experiences", Syntax::Native, &t, e));
    assert!(
        experience_sets_equal(set, &back.experiences),
        "native experiences:\n{t}"
    );
    assert!(vocabularies_equal(v, &v2), "native data vocabulary:\n{t}");
    let again =
        io::write_experiences(&v2, &back.experiences, Syntax::Native, DataLayout::SasSas).unwrap();
    assert_eq!(again, t);
}

fn native_rules(v: &Vocabulary, rs: &RuleSet) {
    let t = rules_io::write_rules(v, rs, Syntax::Native).expect("native printing never fails");
    let mut v2 = Vocabulary::new();
    let back = rules_io::read_rules(&t, Syntax::Native, &mut v2, None)
        .unwrap_or_else(|e| reread_failed("rules", Syntax::Native, &t, e));
    assert!(
        same(&back, rs),
        "native rules {rs:?} read back as {back:?}:\n{t}"
    );
    assert!(vocabularies_equal(v, &v2), "native rules vocabulary:\n{t}");
    assert_eq!(
        rules_io::write_rules(&v2, &back, Syntax::Native).unwrap(),
        t
    );
}

/// The native round trip of `text` (read against `base`, if given, when it
/// has no `symbols:` section).
pub fn native(kind: Kind, base: Option<&Vocabulary>, text: &str) {
    let nat = Syntax::Native;
    let mut v = base.cloned().unwrap_or_default();
    match kind {
        Kind::Symbols => {
            if let Ok(v) = io::read_symbols(text, nat, None) {
                native_symbols(&v);
            }
        }
        Kind::State => {
            if let Ok(facts) = io::read_state(text, nat, &mut v, None) {
                native_state(&v, &facts);
            }
        }
        Kind::Transitions => {
            if let Ok(d) = io::read_experiences(text, nat, &mut v, None, None) {
                native_experiences(&v, &d.experiences);
            }
        }
        Kind::Rules => {
            if let Ok(rs) = rules_io::read_rules(text, nat, &mut v, None) {
                native_rules(&v, &rs);
            }
        }
        Kind::Goal => {
            if let Ok(g) = io::read_goal(text, nat, &mut v, None) {
                let t = io::write_goal(&v, &g, nat).expect("native printing never fails");
                let mut v2 = Vocabulary::new();
                let back = io::read_goal(&t, nat, &mut v2, None)
                    .unwrap_or_else(|e| reread_failed("a goal", nat, &t, e));
                assert!(same(&back, &g), "native goal:\n{t}");
                assert!(vocabularies_equal(&v, &v2), "native goal vocabulary:\n{t}");
            }
        }
    }
}

/// Two probabilities (or rewards) agree up to the libPRADA writer's 3
/// significant digits; probabilities below 0.001 are written as 0.
fn close(x: f64, y: f64) -> bool {
    (x - y).abs() <= 5e-3 * x.abs().max(y.abs()) + 2e-6 || (x < 1e-3 && y < 1e-3) || same(&x, &y)
}

fn close_opt(x: Option<f64>, y: Option<f64>) -> bool {
    match (x, y) {
        (None, None) => true,
        (Some(a), Some(b)) => close(a, b),
        _ => false,
    }
}

fn close_default(a: &DefaultRule, b: &DefaultRule) -> bool {
    close(a.no_change, b.no_change)
        && close(a.noise, b.noise)
        && close_opt(a.rewards.0, b.rewards.0)
        && close_opt(a.rewards.1, b.rewards.1)
}

/// The same rules (actions, contexts, outcome literals exactly), with
/// probabilities and rewards up to the writer's precision; per-action
/// default rules are written exactly.
fn assert_close(a: &RuleSet, b: &RuleSet, text: &str) {
    assert!(
        close_default(&a.default, &b.default),
        "default rule {:?} vs {:?}:\n{text}",
        a.default,
        b.default
    );
    assert!(
        same(&a.action_defaults, &b.action_defaults),
        "per-action default rules {:?} vs {:?}:\n{text}",
        a.action_defaults,
        b.action_defaults
    );
    assert_eq!(a.rules.len(), b.rules.len(), "number of rules:\n{text}");
    for (k, (x, y)) in a.rules.iter().zip(&b.rules).enumerate() {
        assert_eq!(x.action, y.action, "rule {k}:\n{text}");
        assert_eq!(x.context, y.context, "rule {k}:\n{text}");
        assert_eq!(x.outcomes.len(), y.outcomes.len(), "rule {k}:\n{text}");
        for (o, p) in x.outcomes.iter().zip(&y.outcomes) {
            assert_eq!(o.literals, p.literals, "rule {k}:\n{text}");
            assert!(
                close(o.probability, p.probability) && close_opt(o.reward, p.reward),
                "rule {k}: {o:?} vs {p:?}:\n{text}"
            );
        }
        assert!(
            close(x.noise, y.noise) && close_opt(x.noise_reward, y.noise_reward),
            "rule {k} noise {} {:?} vs {} {:?}:\n{text}",
            x.noise,
            x.noise_reward,
            y.noise,
            y.noise_reward
        );
    }
}
