//! The libPRADA transition loader (fast line parser, interned states) against
//! a straightforward reference on generated chain-world data: the reference
//! keeps the generator's records (names, not text), derives every state on
//! its own with `Deriver::derive` / `derive_with_previous`, and the loaded
//! set must agree experience by experience, state by state, fact by fact
//! (value bits included), with the objects interned in the order of the
//! file and every distinct state stored exactly once.

use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use relkin_engine::io::{self, DataLayout, Syntax};
use relkin_engine::{
    Change, Deriver, ExperienceSet, Fact, GroundAtom, ObjectId, State, StateId, SymbolKind,
    Vocabulary,
};
use std::collections::HashMap;
use std::fmt::Write as _;

/// The chain world's symbols: primitives, derived predicates of several
/// kinds and, with `change`, a `function_change` (which makes a post-state
/// depend on its pre-state).
fn symbols(change: bool) -> String {
    let mut s = String::from(
        "push 1 action binary
pull 2 action binary
right 2 primitive binary
rigid 2 primitive binary
revolute 2 primitive binary
yellow 1 primitive binary
red 1 primitive binary
small 1 primitive binary
big 1 primitive binary
pos 1 primitive integers
rightTC 2 transclosure binary <-- + right
numLeft 1 count integers <-- Num Y rightTC(Y X)
leftMost 1 conjunction binary <-- numLeft(X)=0
yellowSmall 1 conjunction binary <-- yellow(X) small(X)
sumPos 0 sum integers <-- Sum pos
",
    );
    if change {
        s.push_str("move 1 function_change integers <-- Change pos\n");
    }
    s
}

/// A literal as generated: name, arguments, value (functions only).
type Lit = (&'static str, Vec<String>, Option<f64>);

/// One generated experience.
struct Record {
    pre: Vec<Lit>,
    action: (&'static str, Vec<String>),
    post: Vec<Lit>,
    rewards: Vec<f64>,
    weight: f64,
}

/// Episodes of a random walk on 4-box chains: joints revealed one by one,
/// positions flipping between 0 and 1; mostly the same four objects (so states repeat
/// across episodes), sometimes fresh ones; states sometimes list derived
/// literals (dropped by the loader).
fn generate(n: usize, seed: u64) -> Vec<Record> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut out = Vec::new();
    let mut episode = 0;
    while out.len() < n {
        episode += 1;
        let objs: Vec<String> = if rng.random_bool(0.9) {
            (10..14).map(|i| i.to_string()).collect()
        } else {
            (0..4)
                .map(|i| format!("{}", 1000 + 4 * episode + i))
                .collect()
        };
        let k = rng.random_range(0..2);
        let sizes: Vec<bool> = (0..4).map(|_| rng.random_bool(0.5)).collect();
        let mut pos: Vec<i64> = (0..4).map(|_| rng.random_range(0..2)).collect();
        let mut revealed = 0;
        let state = |revealed: usize, pos: &[i64], rng: &mut ChaCha8Rng| -> Vec<Lit> {
            let mut s: Vec<Lit> = Vec::new();
            for i in 0..3 {
                s.push(("right", vec![objs[i].clone(), objs[i + 1].clone()], None));
                let j = if i >= 3 - revealed {
                    "revolute"
                } else {
                    "rigid"
                };
                s.push((j, vec![objs[i].clone(), objs[i + 1].clone()], None));
                s.push((j, vec![objs[i + 1].clone(), objs[i].clone()], None));
            }
            s.push(("yellow", vec![objs[k].clone()], None));
            s.push(("red", vec![objs[k + 1].clone()], None));
            for (i, &small) in sizes.iter().enumerate() {
                s.push((
                    if small { "small" } else { "big" },
                    vec![objs[i].clone()],
                    None,
                ));
                s.push(("pos", vec![objs[i].clone()], Some(pos[i] as f64)));
            }
            if rng.random_bool(0.2) {
                s.push(("leftMost", vec![objs[0].clone()], None));
                s.push(("rightTC", vec![objs[0].clone(), objs[2].clone()], None));
            }
            // The file's literal order is not the sorted one.
            let r = rng.random_range(0..s.len());
            s.rotate_left(r);
            s
        };
        for _ in 0..rng.random_range(1..12) {
            if out.len() == n {
                break;
            }
            let pre = state(revealed, &pos, &mut rng);
            let x = rng.random_range(0..4);
            let action = if rng.random_bool(0.7) {
                ("push", vec![objs[x].clone()])
            } else {
                ("pull", vec![objs[x].clone(), objs[(x + 1) % 4].clone()])
            };
            let mut reward = -0.1;
            if action.0 == "push" && x == 3 && revealed < 3 {
                revealed += 1;
                reward = 1.0;
            }
            if rng.random_bool(0.1) {
                pos[x] = 1 - pos[x];
            }
            let post = state(revealed, &pos, &mut rng);
            let (rewards, weight) = match rng.random_range(0..10) {
                0 => (vec![], 1.0),
                1 => (vec![reward, 0.5], 1.0),
                2 => (vec![reward], 0.25),
                _ => (vec![reward], 1.0),
            };
            out.push(Record {
                pre,
                action,
                post,
                rewards,
                weight,
            });
        }
    }
    out
}

fn lit_text(l: &Lit, annotate: bool) -> String {
    let args: Vec<String> =
        l.1.iter()
            .map(|a| {
                if annotate {
                    format!("{a}/box")
                } else {
                    a.clone()
                }
            })
            .collect();
    match l.2 {
        Some(v) => format!("{}({})={v}", l.0, args.join(" ")),
        None => format!("{}({})", l.0, args.join(" ")),
    }
}

/// The records as a SAS_SAS file; some lines use commas, some type
/// annotations (which the fast line parser leaves to the checked one).
fn write(records: &[Record], rng: &mut ChaCha8Rng) -> String {
    let mut out = String::new();
    let line = |lits: &[Lit], out: &mut String, rng: &mut ChaCha8Rng| {
        let annotate = rng.random_bool(0.05);
        let sep = if rng.random_bool(0.1) { ", " } else { " " };
        let parts: Vec<String> = lits.iter().map(|l| lit_text(l, annotate)).collect();
        out.push_str(&parts.join(sep));
        out.push('\n');
    };
    for (i, r) in records.iter().enumerate() {
        let _ = write!(out, "#{i}");
        if r.weight != 1.0 {
            let _ = write!(out, " weight={}", r.weight);
        }
        if r.rewards.len() > 1 {
            let rs: Vec<String> = r.rewards.iter().map(f64::to_string).collect();
            let _ = write!(out, " rewards={}", rs.join(","));
        }
        out.push('\n');
        line(&r.pre, &mut out, rng);
        let _ = writeln!(out, "{}({})", r.action.0, r.action.1.join(" "));
        line(&r.post, &mut out, rng);
        if r.rewards.len() == 1 {
            let _ = writeln!(out, "{}", r.rewards[0]);
        }
        out.push('\n');
    }
    out
}

/// The primitive facts of a generated state, by the loaded vocabulary's ids,
/// sorted.
fn primitives(v: &Vocabulary, lits: &[Lit]) -> Vec<Fact> {
    let mut facts: Vec<Fact> = lits
        .iter()
        .filter(|l| v.symbol(v.lookup(l.0).expect("symbol")).kind == SymbolKind::Primitive)
        .map(|l| {
            let s = v.lookup(l.0).expect("symbol");
            let args = l.1.iter().map(|a| v.lookup_object(a).expect("object"));
            match l.2 {
                Some(x) => Fact::func(s, args, x),
                None => Fact::pred(s, args),
            }
        })
        .collect();
    facts.sort();
    facts
}

fn bits(facts: &[Fact]) -> Vec<(GroundAtom, u64)> {
    facts
        .iter()
        .map(|f| (f.atom.clone(), f.value.0.to_bits()))
        .collect()
}

/// Load `records` and compare with the reference; returns the set.
fn check(records: &[Record], change: bool, seed: u64) -> ExperienceSet {
    let mut vocab = io::read_symbols(&symbols(change), Syntax::LibPrada, None).expect("symbols");
    let text = write(records, &mut ChaCha8Rng::seed_from_u64(seed));
    let data = io::read_experiences(&text, Syntax::LibPrada, &mut vocab, None, None)
        .unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(data.layout, DataLayout::SasSas);
    let set = data.experiences;
    assert_eq!(set.len(), records.len());

    // Objects are interned in the order the file mentions them.
    let mut order: Vec<&str> = Vec::new();
    for r in records {
        let lits = r.pre.iter().map(|l| &l.1).chain([&r.action.1]);
        for args in lits.chain(r.post.iter().map(|l| &l.1)) {
            for a in args {
                if !order.contains(&a.as_str()) {
                    order.push(a);
                }
            }
        }
    }
    let loaded: Vec<&str> = (0..vocab.num_objects())
        .map(|i| vocab.object_name(ObjectId::from(i)))
        .collect();
    assert_eq!(loaded, order);

    let deriver = Deriver::new(&vocab).expect("deriver");
    assert_eq!(deriver.needs_previous(), change);
    // Distinct states: a pre-state by its primitive facts, a post-state by
    // its facts and (with `function_change`) its pre-state.
    type Key = (Vec<(GroundAtom, u64)>, Option<usize>);
    let mut distinct: HashMap<Key, usize> = HashMap::new();
    let mut ids: HashMap<Key, StateId> = HashMap::new();
    for (i, r) in records.iter().enumerate() {
        let e = set.get(i);
        let action = GroundAtom::new(
            vocab.lookup(r.action.0).expect("action"),
            r.action
                .1
                .iter()
                .map(|a| vocab.lookup_object(a).expect("object")),
        );
        assert_eq!(e.action, action, "experience {i}");
        let rb = |x: &[f64]| x.iter().map(|v| v.to_bits()).collect::<Vec<_>>();
        assert_eq!(rb(&e.rewards), rb(&r.rewards), "experience {i}");
        assert_eq!(e.weight.to_bits(), r.weight.to_bits(), "experience {i}");
        let (pre, post) = (primitives(&vocab, &r.pre), primitives(&vocab, &r.post));
        assert_eq!(
            e.change,
            Change::between(&vocab, &pre, &post),
            "experience {i}"
        );
        let want_pre = deriver.derive(&vocab, pre.clone()).expect("derive");
        let prev = State::new(want_pre.clone()).expect("state");
        let want_post = deriver
            .derive_with_previous(&vocab, post.clone(), Some(prev.view()))
            .expect("derive");
        let got_pre: Vec<Fact> = set.pre(i).facts().collect();
        let got_post: Vec<Fact> = set.post(i).facts().collect();
        assert_eq!(
            bits(&got_pre),
            bits(&want_pre),
            "pre-state of experience {i}"
        );
        assert_eq!(
            bits(&got_post),
            bits(&want_post),
            "post-state of experience {i}"
        );

        let n = distinct.len();
        let pre_key = (bits(&pre), None);
        let pre_n = *distinct.entry(pre_key.clone()).or_insert(n);
        let post_key = (bits(&post), change.then_some(pre_n));
        let n = distinct.len();
        distinct.entry(post_key.clone()).or_insert(n);
        // Equal keys, one state; different keys, different states.
        for (key, id) in [(pre_key, e.pre), (post_key, e.post)] {
            assert_eq!(*ids.entry(key).or_insert(id), id, "experience {i}");
        }
    }
    assert_eq!(set.pool().len(), distinct.len());
    set
}

#[test]
fn loaded_transitions_equal_the_reference_fact_by_fact() {
    let records = generate(3000, 7);
    for change in [false, true] {
        let set = check(&records, change, 11);
        // The data repeat states: far fewer stored than the 2 per
        // experience (post-states after different pre-states differ when
        // `function_change` reads the pre-state).
        let bound = if change {
            records.len()
        } else {
            records.len() / 2
        };
        assert!(set.pool().len() < bound, "{} states", set.pool().len());
    }
}

#[test]
fn small_files_equal_the_reference_for_many_seeds() {
    for seed in 0..40 {
        let records = generate(1 + seed as usize % 17, seed);
        check(&records, seed % 2 == 0, seed);
    }
}

#[test]
fn errors_in_later_lines_are_reported_as_before() {
    let records = generate(50, 3);
    let mut vocab = io::read_symbols(&symbols(true), Syntax::LibPrada, None).expect("symbols");
    let mut text = write(&records, &mut ChaCha8Rng::seed_from_u64(1));
    // Block 40's pre-state gets a contradiction (a fast-path line until then).
    let at = text.find("#40\n").expect("block 40") + 4;
    let eol = at + text[at..].find('\n').expect("line");
    text.insert_str(eol, " pos(999)=1 pos(999)=2");
    let err = io::read_experiences(&text, Syntax::LibPrada, &mut vocab, None, None)
        .expect_err("contradiction");
    let line = text[..at].matches('\n').count() + 1;
    assert!(
        err.to_string().starts_with(&format!("{line}:")),
        "{err} (line {line})"
    );
    assert!(
        err.to_string().contains("contradicts an earlier value 1"),
        "{err}"
    );
}
