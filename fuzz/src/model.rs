//! The structured target: a vocabulary, objects, experiences, a state and a
//! rule set generated from the fuzz input (via `arbitrary`), written as one
//! native document and parsed by the real readers, then fed to
//! [`cover`], [`score_rules`], [`predict`] and [`Model`].
//!
//! Checked properties:
//! * the matcher counts of [`cover`] equal a brute-force enumeration of the
//!   context's substitutions (deictic references avoid the action's
//!   arguments; negation is closed-world), also with the literals ordered by
//!   the state's statistics;
//! * [`cover`] and [`explaining_rule`] agree on the explaining rule, and
//!   [`predict`] uses it, with one successor per outcome, sorted facts;
//! * the scores are computed without panicking, and are the same when
//!   computed twice;
//! * a learned [`Model`]'s rules print and read back exactly, its
//!   explanations agree with [`explaining_rule`] before and after
//!   [`Model::refresh`].

use crate::same;
use arbitrary::Arbitrary;
use relkin_engine::io::{self, Syntax};
use relkin_engine::{
    GroundAtom, Literal, ObjectId, Range, StateView, SymbolKind, Term, Vocabulary,
};
use relkin_rules::coverage::{COVER_CAP, RuleQuery, explaining_rule};
use relkin_rules::model::predict;
use relkin_rules::{LearnConfig, Model, Rule, RuleSet, ScoreParams, cover, score_rules};
use std::fmt::Write as _;

/// A fact of a state: a primitive symbol, its arguments (objects), a value.
#[derive(Arbitrary, Debug)]
pub struct FactSpec {
    sym: u8,
    args: [u8; 3],
    value: i8,
}

/// An experience: two of the generated states and an action between them.
#[derive(Arbitrary, Debug)]
pub struct ExpSpec {
    pre: u8,
    post: u8,
    action: u8,
    args: [u8; 3],
    reward: i8,
    weight: u8,
}

/// A literal: a symbol, variables, a form.
#[derive(Arbitrary, Debug, Clone, Copy)]
pub struct LitSpec {
    sym: u8,
    args: [u8; 3],
    form: u8,
    value: i8,
}

/// An outcome: a relative weight, literals, a reward.
#[derive(Arbitrary, Debug)]
pub struct OutSpec {
    weight: u8,
    literals: Vec<LitSpec>,
    reward: Option<i8>,
}

/// A rule: an action symbol, a context, outcomes and a noise weight.
#[derive(Arbitrary, Debug)]
pub struct RuleSpec {
    action: u8,
    repeat_arg: bool,
    context: Vec<LitSpec>,
    outcomes: Vec<OutSpec>,
    noise: u8,
    noise_reward: Option<i8>,
}

/// The whole input.
#[derive(Arbitrary, Debug)]
pub struct Spec {
    vocab: u8,
    objects: u8,
    states: Vec<Vec<FactSpec>>,
    experiences: Vec<ExpSpec>,
    rules: Vec<RuleSpec>,
    defaults: Vec<(u8, u8)>,
    score: u8,
    learn: bool,
    seed: u8,
}

const MAX_OBJECTS: usize = 5;
const MAX_STATES: usize = 6;
const MAX_FACTS: usize = 14;
const MAX_EXPERIENCES: usize = 10;
const MAX_RULES: usize = 6;
const MAX_LITERALS: usize = 5;
/// Deictic references per rule (the brute force enumerates objects^this).
const MAX_DEICTIC: usize = 3;

fn object(k: u8, n: usize) -> String {
    format!("{}", 10 + k as usize % n)
}

fn var(i: usize) -> String {
    relkin_engine::io::common::var_name(relkin_engine::VarId(i as u32))
}

/// A value of `range` chosen by `x`.
fn value_in(range: &Range, x: i8) -> String {
    match range {
        Range::IntegerSet(vals) if !vals.is_empty() => {
            vals[x.unsigned_abs() as usize % vals.len()].to_string()
        }
        Range::Reals => format!("{}", f64::from(x) / 4.0),
        _ => (x % 6).to_string(),
    }
}

struct Gen<'a> {
    v: &'a Vocabulary,
    objects: usize,
    actions: Vec<relkin_engine::SymbolId>,
    primitives: Vec<relkin_engine::SymbolId>,
    non_actions: Vec<relkin_engine::SymbolId>,
}

impl Gen<'_> {
    fn fact(&self, f: &FactSpec, out: &mut String) -> bool {
        if self.primitives.is_empty() {
            return false;
        }
        let s = self
            .v
            .symbol(self.primitives[f.sym as usize % self.primitives.len()]);
        let args: Vec<String> = (0..s.arity as usize)
            .map(|i| object(f.args[i % 3], self.objects))
            .collect();
        let _ = write!(out, "{}({})", s.name, args.join(", "));
        if s.is_function() {
            let _ = write!(out, " = {}", value_in(&s.range, f.value));
        }
        true
    }

    fn state(&self, facts: &[FactSpec]) -> String {
        let mut out = String::new();
        for f in facts.iter().take(MAX_FACTS) {
            let mark = out.len();
            if !out.is_empty() {
                out.push_str(", ");
            }
            if !self.fact(f, &mut out) {
                out.truncate(mark);
            }
        }
        if out.is_empty() { "true".into() } else { out }
    }

    /// A literal over `syms` with variables below `nvars`, and its
    /// variables; outcome literals (`outcome`) are changes of primitives.
    fn literal(
        &self,
        l: &LitSpec,
        syms: &[relkin_engine::SymbolId],
        nvars: usize,
        outcome: bool,
    ) -> Option<(String, Vec<usize>)> {
        if !outcome && l.form >= 0xf0 && nvars >= 2 {
            let (a, b) = (l.args[0] as usize % nvars, l.args[1] as usize % nvars);
            return (a != b).then(|| (format!("{} != {}", var(a), var(b)), vec![a, b]));
        }
        let s = self
            .v
            .symbol(*syms.get(l.sym as usize % syms.len().max(1))?);
        if nvars == 0 && s.arity > 0 {
            return None;
        }
        let vars: Vec<usize> = (0..s.arity as usize)
            .map(|i| l.args[i % 3] as usize % nvars.max(1))
            .collect();
        let args: Vec<String> = vars.iter().map(|&i| var(i)).collect();
        let atom = format!("{}({})", s.name, args.join(", "));
        let text = if !s.is_function() {
            if l.form % 2 == 0 {
                atom
            } else {
                format!("-{atom}")
            }
        } else if outcome {
            match l.form % 2 {
                0 => format!("{atom} = {}", value_in(&s.range, l.value)),
                _ => format!("{atom} += {}", l.value % 3),
            }
        } else {
            let op = ["=", "!=", "<", "<=", ">", ">=", "= ?"][l.form as usize % 7];
            if op == "= ?" {
                format!("{atom} = ?")
            } else {
                format!("{atom} {op} {}", value_in(&s.range, l.value))
            }
        };
        Some((text, vars))
    }

    fn rule(&self, r: &RuleSpec) -> Option<String> {
        let a = self
            .v
            .symbol(*self.actions.get(r.action as usize % self.actions.len())?);
        let arity = a.arity as usize;
        let args: Vec<String> = (0..arity)
            .map(|i| var(if r.repeat_arg && i > 0 { 0 } else { i }))
            .collect();
        let mut out = format!("  rule {}({}):\n", a.name, args.join(", "));
        let nvars = arity + MAX_DEICTIC;
        let (ctx, ctx_vars): (Vec<String>, Vec<Vec<usize>>) = r
            .context
            .iter()
            .take(MAX_LITERALS)
            .filter_map(|l| self.literal(l, &self.non_actions, nvars, false))
            .unzip();
        if !ctx.is_empty() {
            let _ = writeln!(out, "    context: {}.", ctx.join(", "));
        }
        // Outcome variables must occur in the action or the context.
        let mut bound: Vec<usize> = (0..arity)
            .filter(|&i| !(r.repeat_arg && i > 0))
            .chain(ctx_vars.into_iter().flatten())
            .collect();
        bound.sort_unstable();
        bound.dedup();
        let total: f64 = r
            .outcomes
            .iter()
            .take(MAX_LITERALS)
            .map(|o| f64::from(o.weight))
            .sum::<f64>()
            + f64::from(r.noise);
        for o in r.outcomes.iter().take(MAX_LITERALS) {
            let p = if total > 0.0 {
                f64::from(o.weight) / total
            } else {
                0.0
            };
            let lits: Vec<String> = if bound.is_empty() {
                Vec::new()
            } else {
                o.literals
                    .iter()
                    .take(MAX_LITERALS)
                    .filter_map(|l| {
                        let l = LitSpec {
                            args: l.args.map(|k| bound[k as usize % bound.len()] as u8),
                            ..*l
                        };
                        self.literal(&l, &self.primitives, nvars, true).map(|x| x.0)
                    })
                    .collect()
            };
            let _ = write!(out, "    outcome {p}");
            if let Some(rw) = o.reward {
                let _ = write!(out, " reward {}", f64::from(rw) / 2.0);
            }
            if lits.is_empty() {
                out.push_str(": no-change.\n");
            } else {
                let _ = writeln!(out, ": {}.", lits.join(", "));
            }
        }
        let noise = if total > 0.0 {
            f64::from(r.noise) / total
        } else {
            1.0
        };
        let _ = write!(out, "    noise {noise}");
        if let Some(rw) = r.noise_reward {
            let _ = write!(out, " reward {}", f64::from(rw) / 2.0);
        }
        out.push_str(".\n");
        Some(out)
    }
}

/// The generated model: vocabulary, experiences, a state, rules.
pub struct Generated {
    /// The vocabulary (with the objects).
    pub vocab: Vocabulary,
    /// The experiences.
    pub data: relkin_engine::ExperienceSet,
    /// The rules.
    pub rules: RuleSet,
}

/// Write `spec` as native text and parse it. Rules that do not parse on
/// their own are left out; `None` if nothing usable remains.
pub fn generate(spec: &Spec) -> Option<Generated> {
    let fixtures = crate::vocabularies();
    let v = &fixtures[spec.vocab as usize % fixtures.len()];
    let kinds = |f: &dyn Fn(SymbolKind) -> bool| -> Vec<_> {
        v.symbols()
            .filter(|(_, s)| f(s.kind))
            .map(|(i, _)| i)
            .collect()
    };
    let g = Gen {
        v,
        objects: 1 + spec.objects as usize % MAX_OBJECTS,
        actions: kinds(&|k| k == SymbolKind::Action),
        primitives: kinds(&|k| k == SymbolKind::Primitive),
        non_actions: kinds(&|k| k != SymbolKind::Action),
    };
    if g.actions.is_empty() {
        return None;
    }
    let objs: Vec<String> = (0..g.objects as u8).map(|k| object(k, g.objects)).collect();
    let mut doc = format!("objects: {}.\n", objs.join(", "));
    let states: Vec<String> = spec
        .states
        .iter()
        .take(MAX_STATES)
        .map(|s| g.state(s))
        .collect();
    if states.is_empty() {
        return None;
    }
    doc.push_str("experiences:\n");
    for (i, e) in spec.experiences.iter().take(MAX_EXPERIENCES).enumerate() {
        let a = v.symbol(g.actions[e.action as usize % g.actions.len()]);
        let args: Vec<String> = (0..a.arity as usize)
            .map(|k| object(e.args[k % 3], g.objects))
            .collect();
        let _ = write!(
            doc,
            "  experience {i}:\n    pre: {}.\n    action: {}({}).\n    post: {}.\n    reward: {}.\n    weight: {}.\n",
            states[e.pre as usize % states.len()],
            a.name,
            args.join(", "),
            states[e.post as usize % states.len()],
            f64::from(e.reward) / 4.0,
            e.weight % 4,
        );
    }
    let mut data_vocab = v.clone();
    let data = io::read_experiences(&doc, Syntax::Native, &mut data_vocab, None, None)
        .ok()?
        .experiences;
    if data.is_empty() {
        return None;
    }
    let mut rules = String::from("rules:\n");
    for (a, p) in spec.defaults.iter().take(2) {
        let act = v.symbol(g.actions[*a as usize % g.actions.len()]);
        let q = f64::from(*p) / 255.0;
        let _ = writeln!(
            rules,
            "  default {}: {} no-change, {} noise.",
            act.name,
            q,
            1.0 - q
        );
    }
    for r in spec.rules.iter().take(MAX_RULES) {
        let Some(text) = g.rule(r) else { continue };
        // On its own: a rule names variables only, never the objects of
        // `doc` (whose parse, once per rule, was a sixth of an execution).
        let alone = format!("rules:\n{text}");
        if relkin_rules::io::native::read_rules(&alone, Some(v)).is_ok() {
            rules.push_str(&text);
        }
    }
    let all = format!("{doc}{rules}");
    if std::env::var_os("RELKIN_FUZZ_SHOW").is_some() {
        // For turning a finding into a regression case: the vocabulary and
        // the document the checks run on.
        eprintln!(
            "--- vocabulary {}:\n{}--- document:\n{all}--- score {}, learn {}, seed {}",
            spec.vocab as usize % fixtures.len(),
            relkin_engine::io::write_symbols(v, Syntax::Native).unwrap_or_default(),
            spec.score % 3,
            spec.learn,
            spec.seed
        );
    }
    let (vocab, rules) = relkin_rules::io::native::read_rules(&all, Some(v)).ok()?;
    Some(Generated { vocab, data, rules })
}

/// The number of substitutions of `rule`'s context in `state` with the
/// action's variables bound to `action` (capped at [`COVER_CAP`]), by
/// enumerating every assignment of the deictic references.
pub fn brute_count(rule: &Rule, state: StateView<'_>, action: &GroundAtom) -> usize {
    if rule.action.symbol != action.symbol || rule.action.args.len() != action.args.len() {
        return 0;
    }
    let n = rule.num_vars();
    let mut b = vec![ObjectId::NONE; n];
    for (t, &o) in rule.action.args.iter().zip(&action.args) {
        let Some(v) = t.as_var() else { return 0 };
        if b[v.index()] != ObjectId::NONE && b[v.index()] != o {
            return 0;
        }
        b[v.index()] = o;
    }
    let action_objs: Vec<ObjectId> = b.iter().copied().filter(|&o| o != ObjectId::NONE).collect();
    let mut drefs: Vec<usize> = rule
        .context
        .iter()
        .flat_map(|l| l.vars())
        .map(|v| v.index())
        .filter(|&i| b[i] == ObjectId::NONE)
        .collect();
    drefs.sort_unstable();
    drefs.dedup();
    let objs = state.objects();
    let total = objs.len().pow(drefs.len() as u32);
    let ground = |t: Term, b: &[ObjectId]| {
        t.as_var()
            .map_or_else(|| t.as_obj().unwrap(), |v| b[v.index()])
    };
    let mut count = 0;
    for mut code in 0..total {
        for &d in &drefs {
            b[d] = objs[code % objs.len()];
            code /= objs.len();
        }
        if drefs.iter().any(|&d| action_objs.contains(&b[d])) {
            continue;
        }
        let holds = rule.context.iter().all(|l| match l {
            Literal::Pred { atom, positive } => {
                let key: Vec<ObjectId> = atom.args.iter().map(|&t| ground(t, &b)).collect();
                state.contains(atom.symbol, &key) == *positive
            }
            Literal::Cmp { atom, cmp, value } => {
                let key: Vec<ObjectId> = atom.args.iter().map(|&t| ground(t, &b)).collect();
                state
                    .value(atom.symbol, &key)
                    .is_some_and(|x| cmp.holds(x, *value))
            }
            Literal::AnyValue { atom } => {
                let key: Vec<ObjectId> = atom.args.iter().map(|&t| ground(t, &b)).collect();
                state.value(atom.symbol, &key).is_some()
            }
            Literal::Distinct(x, y) => ground(*x, &b) != ground(*y, &b),
            Literal::Offset { .. } => false,
        });
        if holds {
            count += 1;
            if count == COVER_CAP {
                break;
            }
        }
    }
    count
}

/// Run every check on `spec`.
pub fn check(spec: &Spec) {
    let Some(Generated {
        vocab: v,
        data,
        rules,
    }) = generate(spec)
    else {
        return;
    };
    for i in 0..data.len() {
        let (pre, action) = (data.pre(i), &data.get(i).action);
        let c = cover(&v, &rules, pre, action);
        for (k, r) in rules.rules_for(action.symbol) {
            let want = brute_count(r, pre, action);
            let got = c.covering.iter().find(|x| x.0 == k).map_or(0, |x| x.1);
            assert_eq!(
                got, want,
                "rule {k} on experience {i}: matcher vs brute force"
            );
            let q = RuleQuery::new(r, false, &pre).expect("a parsed rule compiles");
            assert_eq!(
                q.count(pre, action, COVER_CAP),
                want,
                "with state statistics"
            );
        }
        let e = explaining_rule(&rules, pre, action);
        assert_eq!(
            c.explained_by,
            e.as_ref().map(|x| x.0),
            "cover vs explaining_rule"
        );
        let p = predict(&v, &rules, pre, action);
        assert_eq!(p.rule, c.explained_by, "predict's rule");
        match p.rule {
            Some(r) => {
                assert_eq!(p.outcomes.len(), rules.rules[r].outcomes.len());
                assert!(same(&p.noise, &rules.rules[r].noise));
            }
            None => assert_eq!(p.outcomes.len(), 1),
        }
        for (_, facts) in &p.outcomes {
            assert!(
                facts.windows(2).all(|w| w[0] < w[1]),
                "successor facts sorted"
            );
        }
    }
    let params = match spec.score % 3 {
        0 => ScoreParams::paper_pasula(),
        1 => ScoreParams::paper_ts(),
        _ => ScoreParams::libprada_demo(),
    };
    let s1 = score_rules(&v, &data, &rules, &params);
    let s2 = score_rules(&v, &data, &rules, &params);
    assert!(same(&s1, &s2), "score_rules is deterministic");
    let _ = relkin_rules::to_ppddl(&v, &rules);
    if spec.learn {
        learn(spec, &v, &data, params);
    }
}

fn learn(spec: &Spec, v: &Vocabulary, data: &relkin_engine::ExperienceSet, params: ScoreParams) {
    let mut cfg = LearnConfig::with_score(params);
    cfg.seed = u64::from(spec.seed);
    cfg.max_rounds = Some(8);
    // Two searches per action, not the default eight: the other six run
    // the same code with other seeds (they were half of an execution's
    // time); two still exercise the choice of the best search.
    cfg.restarts = 2;
    let mut m = Model::new(cfg);
    if m.update(v, data, 0..data.len()).is_err() {
        return;
    }
    roundtrip_learned(v, m.rules());
    let consistent = |m: &Model| {
        for i in 0..data.len() {
            let (pre, action) = (data.pre(i), &data.get(i).action);
            let want = explaining_rule(m.rules(), pre, action).map(|x| x.0);
            assert_eq!(
                m.explain(v, data, i).rule,
                want,
                "Model::explain vs explaining_rule"
            );
            let _ = m.value_and_evidence(v, pre, action);
        }
    };
    consistent(&m);
    for i in 0..data.len() {
        let _ = m.refresh(v, data, i);
    }
    consistent(&m);
}

/// Learned rules print natively and read back exactly.
fn roundtrip_learned(v: &Vocabulary, rules: &RuleSet) {
    let t = relkin_rules::io::write_rules(v, rules, Syntax::Native).expect("native");
    let mut v2 = Vocabulary::new();
    let back = relkin_rules::io::read_rules(&t, Syntax::Native, &mut v2, None)
        .unwrap_or_else(|e| panic!("learned rules do not read back: {e}\n{t}"));
    assert!(same(&back, rules), "learned rules round trip:\n{t}");
}
