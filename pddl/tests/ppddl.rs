//! The PPDDL export of learned rules ([`relkin_rules::to_ppddl`]) reads back
//! through the PDDL reader to the same rules: on every state of the data and
//! every ground action with distinct arguments, the rules read back predict
//! the learned rules' distribution, with the noise outcome read as "no
//! change" (PPDDL's meaning of the probability a `probabilistic` effect
//! leaves over, which is how the export renders noise).

use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use relkin_engine::{Deriver, ExperienceSet, Fact, GroundAtom, Vocabulary};
use relkin_pddl::explore::{self, GenConfig, Policy};
use relkin_pddl::{
    ActionMode, Distribution, Domain, Instance, Predictor, Simulator, State, total_variation,
};
use relkin_rules::model::predict;
use relkin_rules::{LearnConfig, RuleSet, ScoreParams, learn, to_ppddl};
use std::path::PathBuf;

fn repo(rel: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("..")
        .join(rel)
}

/// Facts of `from` as facts of `to` (by symbol and object names; symbols
/// `to` does not have are dropped).
fn translate(from: &Vocabulary, to: &Vocabulary, facts: &[Fact]) -> State {
    let mut out = Vec::new();
    for f in facts {
        let Some(s) = to.lookup(&from.symbol(f.atom.symbol).name) else {
            continue;
        };
        if !from.symbol(f.atom.symbol).range.is_binary() {
            continue;
        }
        let args: Vec<_> = f
            .atom
            .args
            .iter()
            .map(|&o| to.lookup_object(from.object_name(o)).expect("interned"))
            .collect();
        out.push(GroundAtom::new(s, args));
    }
    State::new(out)
}

/// Learn from `data`, export, read back, and compare the predictions on
/// every state of `data` and every action with distinct arguments, and
/// with repeated ones where the data has such actions (then the learned
/// rules must include one whose action repeats a variable). Returns the
/// comparisons made and how many of them repeat an object.
fn round_trip(vocab: &Vocabulary, data: &ExperienceSet) -> (usize, usize) {
    let cfg = LearnConfig::with_score(ScoreParams::pasula(0.5, 1e-8));
    let mut learned: RuleSet = learn(vocab, data, &cfg).unwrap().rules;
    assert!(!learned.rules.is_empty());
    let repeats = |args: &[relkin_engine::ObjectId]| {
        let mut s = args.to_vec();
        s.sort();
        s.dedup();
        s.len() != args.len()
    };
    let with_repeats = data.iter().any(|x| repeats(&x.action.args));
    if with_repeats
        && !learned
            .rules
            .iter()
            .any(|r| r.action_vars().len() < r.action.args.len())
    {
        // The learner explains a no-op `stack(a, a)` by the default rule:
        // add a rule `stack(X, X)` (no change 0.75, noise 0.25) for every
        // binary action the data repeats an object in.
        let mut syms: Vec<_> = data
            .iter()
            .filter(|x| x.action.args.len() == 2 && repeats(&x.action.args))
            .map(|x| x.action.symbol)
            .collect();
        syms.sort();
        syms.dedup();
        for sym in syms {
            let x = relkin_engine::Term::var(relkin_engine::VarId(0));
            learned.rules.push(relkin_rules::Rule {
                action: relkin_engine::Atom::new(sym, [x, x]),
                context: Vec::new(),
                outcomes: vec![relkin_rules::Outcome {
                    literals: Vec::new(),
                    probability: 0.75,
                    reward: None,
                }],
                noise: 0.25,
                noise_reward: None,
            });
        }
    }
    let text = to_ppddl(vocab, &learned);
    let mut back = Domain::from_text(&text).unwrap_or_else(|e| panic!("{e}\n{text}"));
    assert_eq!(back.mode, ActionMode::RelkinExport);
    let read = back.rules.clone().unwrap_or_else(|e| panic!("{e}\n{text}"));
    // Every learned rule comes back (a rule whose outcomes add and delete
    // atoms of two action arguments comes back split by their equality).
    assert!(read.rules.len() >= learned.rules.len(), "{text}");
    eprintln!(
        "learned {} rules, read back {}; {} with deictic references",
        learned.rules.len(),
        read.rules.len(),
        learned
            .rules
            .iter()
            .filter(|r| !r.deictic_vars().is_empty())
            .count()
    );
    let objects: Vec<String> = (0..vocab.num_objects())
        .map(|i| {
            vocab
                .object_name(relkin_engine::ObjectId::from(i))
                .to_string()
        })
        .collect();
    for o in &objects {
        back.vocab.intern_object(o);
    }
    let pred = Predictor::of(&back).unwrap();
    let deriver = Deriver::new(vocab).unwrap();
    let mut compared = 0;
    let mut repeated = 0;
    for i in 0..data.len() {
        let facts: Vec<Fact> = data.pre(i).facts().collect();
        let state = translate(vocab, &back.vocab, &facts);
        for a in vocab.actions() {
            let arity = vocab.symbol(a).arity as usize;
            let objs: Vec<_> = data.pre(i).objects().to_vec();
            let mut tuples: Vec<Vec<relkin_engine::ObjectId>> = vec![Vec::new()];
            for _ in 0..arity {
                tuples = tuples
                    .into_iter()
                    .flat_map(|t| objs.iter().map(move |&o| [t.clone(), vec![o]].concat()))
                    .filter(|t| with_repeats || !repeats(t))
                    .collect();
            }
            for args in tuples {
                let action = GroundAtom::new(a, args.clone());
                // The learned rules' prediction, noise read as no change.
                let p = predict(vocab, &learned, data.pre(i), &action);
                let pre_facts: Vec<Fact> = deriver
                    .derive(vocab, facts.clone())
                    .unwrap()
                    .into_iter()
                    .filter(|f| vocab.is_primitive(f.atom.symbol))
                    .collect();
                let mut outs: Vec<(f64, State)> = p
                    .outcomes
                    .iter()
                    .map(|(q, f)| (*q, translate(vocab, &back.vocab, f)))
                    .collect();
                outs.push((p.noise, translate(vocab, &back.vocab, &pre_facts)));
                let want = Distribution::new(outs, 0.0);
                // The read-back rules' prediction, on the original primitives.
                let ba = GroundAtom::new(
                    back.vocab.lookup(&vocab.symbol(a).name).unwrap(),
                    args.iter()
                        .map(|&o| back.vocab.lookup_object(&objects[o.index()]).unwrap()),
                );
                let prims: Vec<_> = back
                    .vocab
                    .symbols()
                    .filter(|(_, s)| vocab.lookup(&s.name).is_some_and(|x| vocab.is_primitive(x)))
                    .map(|(id, _)| id)
                    .collect();
                let got = pred.predict(&read, &state, &ba);
                let got = Distribution::new(
                    got.outcomes.into_iter().map(|(q, s)| {
                        (
                            q,
                            State::new(
                                s.atoms()
                                    .iter()
                                    .filter(|x| prims.contains(&x.symbol))
                                    .cloned()
                                    .collect(),
                            ),
                        )
                    }),
                    got.noise,
                );
                let tv = total_variation(&want, &got);
                assert!(
                    tv < 1e-9,
                    "{action:?} in state {i}: tv {tv}\n{want:?}\n{got:?}\n{text}"
                );
                compared += 1;
                repeated += usize::from(repeats(&args));
            }
        }
    }
    (compared, repeated)
}

#[test]
fn rules_learned_from_pddl_transitions_read_back_from_their_export() {
    let mut d = Domain::load(&repo("tests/fixtures/pddl/boom.pddl")).unwrap();
    let inst = Instance::load(&mut d, &repo("tests/fixtures/pddl/boom-p1.pddl")).unwrap();
    let mut ts = Vec::new();
    for (seed, policy) in [(1, Policy::Applicable), (2, Policy::Random)] {
        let cfg = GenConfig {
            n: 150,
            policy,
            goal_reward: false,
            horizon: Some(15),
            seed,
        };
        ts.extend(explore::generate(&d, &inst, &cfg).unwrap().0);
    }
    // Actions that repeat an object (`stack(a, a)`, a no-op here) in every
    // third state: the rules learned from them have the action
    // `stack(X, X)`, which the export writes with a fresh parameter equal
    // to `X`.
    let sim = Simulator::new(&d, &inst);
    let stack = d.vocab.lookup("stack").unwrap();
    let blocks: Vec<_> = (0..d.vocab.num_objects())
        .map(relkin_engine::ObjectId::from)
        .filter(|o| ["a", "b", "c"].contains(&d.vocab.object_name(*o)))
        .collect();
    assert_eq!(blocks.len(), 3);
    let mut rng = ChaCha8Rng::seed_from_u64(3);
    let walk = ts.clone();
    for (i, t) in walk.iter().enumerate().step_by(3) {
        let o = blocks[i % blocks.len()];
        let action = GroundAtom::new(stack, [o, o]);
        let post = sim.sample(&t.pre, &action, &mut rng).unwrap();
        ts.push(explore::Transition {
            pre: t.pre.clone(),
            action,
            post,
            reward: None,
        });
    }
    let data = explore::to_experiences(&d, &ts).unwrap();
    let (n, repeated) = round_trip(&d.vocab, &data);
    eprintln!("compared {n}, {repeated} with a repeated object");
    assert!(n > 1000, "{n}");
    assert!(repeated > 100, "{repeated}");
}

#[test]
fn rules_learned_from_the_blocks_fixture_read_back_from_their_export() {
    // The libPRADA blocks world without its function symbols (PPDDL export
    // of numeric fluents is not read back).
    let dir = repo("tests/fixtures/libprada/relational_learn");
    let symbols: String = std::fs::read_to_string(dir.join("symbols.dat"))
        .unwrap()
        .lines()
        .filter(|l| {
            !["size ", "height ", "sum_height "]
                .iter()
                .any(|p| l.starts_with(p))
        })
        .map(|l| format!("{l}\n"))
        .collect();
    let data_text: String = std::fs::read_to_string(dir.join("data.dat"))
        .unwrap()
        .lines()
        .map(|l| {
            l.split_whitespace()
                .filter(|t| !t.starts_with("size("))
                .collect::<Vec<_>>()
                .join(" ")
                + "\n"
        })
        .collect();
    let mut vocab = relkin_engine::io::libprada::read_symbols(&symbols).unwrap();
    let data = relkin_engine::io::read_experiences(
        &data_text,
        relkin_engine::io::Syntax::LibPrada,
        &mut vocab,
        None,
        None,
    )
    .unwrap()
    .experiences;
    assert!(data.len() > 20);
    let (n, _) = round_trip(&vocab, &data);
    eprintln!("compared {n}");
    assert!(n > 100, "{n}");
}
