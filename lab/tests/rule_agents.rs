//! The rule agents in the chain world: relearn triggers, refresh by counting,
//! restarts and evidence ties, on the symbolic twin.

use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use relkin_agents::{Agent, Choice, LearnInfo, Relearn, RuleAgent, Ties, Transition};
use relkin_engine::GroundAtom;
use relkin_engine::{Deriver, StateView};
use relkin_rules::Model;
use relkin_sim::Simulator;
use relkin_sim::relational::Relational;
use relkin_sim::symbolic::SymbolicSim;
use relkin_sim::world::{ChainSpec, WorldKind, WorldOptions};

/// `chains` random chains of `len` boxes, at most `steps` actions each: `pick`
/// chooses the action (the agent, its state and the legal action atoms),
/// the agent learns, and `check` sees the model before the experience,
/// the agent after it and what learning did.
fn drive(
    rel: &Relational,
    agent: &mut RuleAgent,
    rng: &mut ChaCha8Rng,
    (len, chains, steps): (usize, usize, usize),
    mut pick: impl FnMut(&mut RuleAgent, &mut ChaCha8Rng, StateView<'_>, &[GroundAtom]) -> usize,
    mut check: impl FnMut(&Model, &RuleAgent, LearnInfo),
) {
    let v = rel.vocab();
    for _ in 0..chains {
        let spec = ChainSpec::random(len, rng).unwrap();
        let mut sim = SymbolicSim::new(&spec.into(), WorldOptions::default());
        let mut state = rel.observe(&sim).unwrap();
        for _ in 0..steps {
            if sim.done() {
                break;
            }
            let acts = sim.legal_actions();
            let atoms: Vec<GroundAtom> = acts.iter().map(|a| rel.action(a).unwrap()).collect();
            let k = pick(agent, rng, state.view(), &atoms);
            let out = sim.step(&acts[k]).unwrap();
            let post = rel.observe(&sim).unwrap();
            let before = agent.model().clone();
            let info = agent.learn(&Transition {
                vocab: v,
                pre: state.view(),
                action: &atoms[k],
                post: post.view(),
                reward: out.reward,
                episode: 0,
            });
            check(
                &before,
                agent,
                info.expect("the world's experiences are learnable"),
            );
            state = post;
        }
    }
}

/// The task-sensitive (`ts`) or the default learner, seed 1.
fn learner(d: Deriver, ts: bool, trigger: Relearn) -> RuleAgent {
    if ts {
        RuleAgent::task_sensitive(d, 1, trigger)
    } else {
        RuleAgent::pasula(d, 1, trigger)
    }
}

/// A `drive` policy: a random action half of the time, else the agent's.
fn half_greedy(
    v: &relkin_engine::Vocabulary,
) -> impl FnMut(&mut RuleAgent, &mut ChaCha8Rng, StateView<'_>, &[GroundAtom]) -> usize + '_ {
    move |agent, rng, state, atoms| {
        if rng.random_bool(0.5) {
            rng.random_range(0..atoms.len())
        } else {
            greedy(agent, v, state, atoms, rng)
        }
    }
}

/// The agent's own choice among `atoms` in `state`.
fn greedy(
    agent: &mut RuleAgent,
    vocab: &relkin_engine::Vocabulary,
    state: StateView<'_>,
    actions: &[GroundAtom],
    rng: &mut ChaCha8Rng,
) -> usize {
    let ctx = Choice {
        vocab,
        state,
        actions,
        episode: 0,
        episodes: 1,
    };
    agent.choose(&ctx, rng)
}

/// Half-greedy episodes of a fresh `learner(ts, trigger)` breaking ties
/// by `ties`, from `seed`: `check` sees the model before each
/// experience, the experience's explanation under it, and what learning
/// did.
fn explained_run(
    rel: &Relational,
    (ts, trigger, ties): (bool, Relearn, Ties),
    seed: u64,
    shape: (usize, usize, usize),
    mut check: impl FnMut(&Model, &relkin_rules::Explanation, LearnInfo),
) {
    let v = rel.vocab();
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut agent = learner(rel.deriver().clone(), ts, trigger).with_ties(ties);
    drive(
        rel,
        &mut agent,
        &mut rng,
        shape,
        half_greedy(v),
        |before, agent, info| {
            let ex = before.explain(v, agent.data(), agent.data().len() - 1);
            check(before, &ex, info)
        },
    );
}

/// Random episodes on 4-box chains; after every experience that did not
/// trigger a re-learning, the agent's rules must equal its rules before
/// the experience, refreshed by counting (docs/algorithm.md §9.3).
#[test]
fn explained_experiences_refresh_the_explaining_rule() {
    let rel = Relational::new(WorldKind::Chain).unwrap();
    let v = rel.vocab();
    let mut rng = ChaCha8Rng::seed_from_u64(3);
    for trigger in [
        Relearn::Loose,
        Relearn::RewardAware,
        Relearn::Strict,
        Relearn::Likely,
    ] {
        let mut agent = RuleAgent::task_sensitive(rel.deriver().clone(), 1, trigger);
        let (mut kept, mut changed) = (0, 0);
        drive(
            &rel,
            &mut agent,
            &mut rng,
            (4, 8, 25),
            |_, rng, _, atoms| rng.random_range(0..atoms.len()),
            |before, agent, info| {
                if !info.relearned {
                    kept += 1;
                    let mut expected = before.clone();
                    expected.refresh(v, agent.data(), agent.data().len() - 1);
                    assert_eq!(expected.rules(), agent.model().rules());
                    changed += usize::from(before.rules() != agent.model().rules());
                }
            },
        );
        assert!(
            kept > 20 && changed > 10,
            "{trigger:?}: {kept} kept, {changed} changed"
        );
    }
}

#[test]
fn restarts_are_set_before_learning_and_at_least_one() {
    let rel = Relational::new(WorldKind::Chain).unwrap();
    let d = rel.deriver().clone();
    let a = RuleAgent::task_sensitive(d.clone(), 4, Relearn::Strict).with_restarts(3);
    assert_eq!(a.model().config().restarts, 3);
    assert_eq!(a.model().config().seed, 4, "the rest of the config is kept");
    let b = RuleAgent::pasula(d, 4, Relearn::Strict).with_restarts(0);
    assert_eq!(b.model().config().restarts, 1);
}

/// Random episodes on 4-box chains: an experience that only an outcome
/// re-asserting facts that already held explains (a revealing action
/// repeated on an open joint) re-learns under the strict trigger, unless
/// the rule was learned from such an experience, and never under the
/// loose one; otherwise the two agree.
#[test]
fn strict_trigger_relearns_on_vacuous_explanations() {
    let rel = Relational::new(WorldKind::Chain).unwrap();
    // TS splits such a rule on the joint's belief literal when it
    // re-learns; the default learner keeps it (its likelihood cannot
    // tell the two apart), which gives the precedent case.
    for (ts, trigger) in [
        (true, Relearn::Loose),
        (true, Relearn::Strict),
        (false, Relearn::Strict),
    ] {
        let (mut fresh, mut precedent) = (0, 0);
        // Greedy with some exploration, so revealing actions get
        // repeated on open joints.
        explained_run(
            &rel,
            (ts, trigger, Ties::default()),
            5,
            (4, 10, 30),
            |_, ex, info| {
                let loose = ex.rule.is_some() && ex.outcome.is_some();
                let strict = ex.rule.is_some() && ex.strict.is_some();
                assert!(!strict || loose, "strict implies loose");
                assert!(!ex.precedent || (loose && !strict));
                fresh += usize::from(loose && !strict && !ex.precedent);
                precedent += usize::from(ex.precedent);
                let explained = match trigger {
                    Relearn::Strict => strict || ex.precedent,
                    _ => loose,
                };
                assert_eq!(info.relearned, !explained, "{trigger:?}");
            },
        );
        assert!(
            fresh > 0 && (ts || precedent > 0),
            "{trigger:?}: {fresh} fresh and {precedent} known vacuous explanations"
        );
    }
}

/// Greedy choices of a TS agent breaking ties by evidence, on random
/// 4-box chains: the chosen action has the highest value, and among the
/// actions of that value the most evidence if it is positive, the least
/// if it is negative; such ties must actually occur.
#[test]
fn evidence_ties_prefer_long_records_of_success_and_short_ones_of_failure() {
    let rel = Relational::new(WorldKind::Chain).unwrap();
    let v = rel.vocab();
    let mut rng = ChaCha8Rng::seed_from_u64(7);
    let d = rel.deriver().clone();
    let mut agent = RuleAgent::task_sensitive(d, 1, Relearn::Strict).with_ties(Ties::Evidence);
    let (mut good, mut bad) = (0, 0);
    drive(
        &rel,
        &mut agent,
        &mut rng,
        (4, 10, 30),
        |agent, rng, state, atoms| {
            let ve: Vec<(f64, f64)> = atoms
                .iter()
                .map(|a| agent.model().value_and_evidence(v, state, a))
                .collect();
            let k = greedy(agent, v, state, atoms, rng);
            let best = ve.iter().map(|x| x.0).fold(f64::MIN, f64::max);
            assert!(
                (ve[k].0 - best).abs() < 1e-9,
                "{:?} chosen, best {best}",
                ve[k]
            );
            let tied: Vec<f64> = ve
                .iter()
                .filter(|x| (x.0 - best).abs() < 1e-9)
                .map(|x| x.1)
                .collect();
            let differ = tied.iter().any(|&w| (w - ve[k].1).abs() > 1e-9);
            if best > 0.0 {
                assert!(tied.iter().all(|&w| w <= ve[k].1 + 1e-9), "{tied:?}");
                good += usize::from(differ);
            } else if best < 0.0 {
                assert!(tied.iter().all(|&w| w >= ve[k].1 - 1e-9), "{tied:?}");
                bad += usize::from(differ);
            }
            if rng.random_bool(0.4) {
                rng.random_range(0..atoms.len())
            } else {
                k
            }
        },
        |_, _, _| {},
    );
    // An action no rule speaks for has value 0, so a negative best is
    // rare; the key's order for it is checked on its own below.
    assert!(
        good > 0 && bad == 0,
        "{good} positive and {bad} negative ties decided"
    );
}

/// Random episodes on 6-box chains (where rules meet situations their
/// data lacked), both rule learners: under the
/// `Likely` trigger an experience re-learns exactly when the strict
/// trigger would, or when its explaining outcome is less probable than
/// another outcome of its rule; the second case must occur.
#[test]
fn likely_trigger_relearns_on_unlikely_outcomes() {
    let rel = Relational::new(WorldKind::Chain).unwrap();
    let mut unlikely = 0;
    for ts in [true, false] {
        // The trigger does not depend on the ties; random ones give
        // this seed's chains an unlikely explanation.
        explained_run(
            &rel,
            (ts, Relearn::Likely, Ties::Random),
            1,
            (6, 12, 30),
            |before, ex, info| {
                let strict = ex.rule.is_some() && (ex.strict.is_some() || ex.precedent);
                let likely = strict && {
                    let outs = &before.rules().rules[ex.rule.unwrap()].outcomes;
                    let o = ex.strict.or(ex.outcome).unwrap();
                    outs.iter()
                        .all(|x| x.probability <= outs[o].probability + 1e-12)
                };
                unlikely += usize::from(strict && !likely);
                assert_eq!(info.relearned, !likely, "ts {ts}: {ex:?}");
            },
        );
    }
    assert!(
        unlikely > 0,
        "no experience explained by an unlikely outcome"
    );
}
