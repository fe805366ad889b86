//! An agent that cannot learn: the episode goes on, and its record counts
//! the failures and keeps the first message (issue: no silent failures).

use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use relkin_agents::{Relearn, RuleAgent};
use relkin_lab::experiment::run_episode;
use relkin_lab::report::{summarize, write_csv};
use relkin_rules::{LearnConfig, ScoreParams};
use relkin_sim::relational::Relational;
use relkin_sim::symbolic::SymbolicSim;
use relkin_sim::world::{ChainSpec, Size, WorldKind, WorldOptions};

#[test]
fn learning_errors_are_counted_in_the_records_and_the_summary() {
    let rel = Relational::new(WorldKind::Chain).unwrap();
    let mut cfg = LearnConfig::classic(ScoreParams::paper_ts());
    cfg.score.p_min = 2.0; // out of [0, 1]: every re-learning fails
    let mut agent = RuleAgent::new("ts", cfg, rel.deriver().clone(), Relearn::Strict);
    let spec = ChainSpec::with_default_colours(vec![Size::Small; 4], 1).unwrap();
    let mut sim = SymbolicSim::new(&spec.into(), WorldOptions::default());
    let mut rng = ChaCha8Rng::seed_from_u64(3);
    let rec = run_episode(
        &mut sim, &rel, &mut agent, &mut rng, "chain", 0, 0, 1, 1.0, 40,
    )
    .unwrap();
    assert!(rec.actions > 0);
    assert_eq!(
        rec.learn_errors, rec.actions,
        "every experience failed to re-learn"
    );
    assert_eq!(rec.relearns, 0);
    let msg = rec.learn_error.as_deref().unwrap();
    assert!(
        msg.contains("re-learning") && msg.contains("p_min"),
        "{msg}"
    );
    let csv = write_csv(std::slice::from_ref(&rec));
    let header: Vec<&str> = csv.lines().next().unwrap().split(',').collect();
    let row: Vec<&str> = csv.lines().nth(1).unwrap().split(',').collect();
    let col = header.iter().position(|&h| h == "learn_errors").unwrap();
    assert_eq!(row[col], rec.actions.to_string());
    let s = summarize(std::slice::from_ref(&rec), 5);
    assert_eq!(s["ts"].learn_errors, rec.actions);
}

/// A rule agent's `learn` returns its errors: a re-learning that the search
/// refuses (the experience is kept), and an experience that cannot be stored.
#[test]
fn rule_agents_return_their_errors() {
    use relkin_agents::{Agent, AgentError, Transition};
    use relkin_engine::GroundAtom;
    use relkin_sim::Simulator;
    use relkin_sim::world::{Action, ActionKind, PartId};
    let rel = Relational::new(WorldKind::Chain).unwrap();
    let spec = ChainSpec::with_default_colours(vec![Size::Small; 4], 1).unwrap();
    let sim = SymbolicSim::new(&spec.into(), WorldOptions::default());
    let pre = rel.observe(&sim).unwrap();
    let push = Action::unary(ActionKind::PushForward, PartId(3)).unwrap();
    let mut after = sim.clone();
    let out = after.step(&push).unwrap();
    let post = rel.observe(&after).unwrap();
    let learn = |agent: &mut RuleAgent, action: &GroundAtom| {
        agent.learn(&Transition {
            vocab: rel.vocab(),
            pre: pre.view(),
            action,
            post: post.view(),
            reward: out.reward,
            episode: 0,
        })
    };
    let atom = rel.action(&push).unwrap();
    let mut cfg = LearnConfig::classic(ScoreParams::paper_ts());
    cfg.score.alpha = -1.0;
    let mut bad = RuleAgent::new("ts", cfg, rel.deriver().clone(), Relearn::Strict);
    match learn(&mut bad, &atom) {
        Err(AgentError::Learn(e)) => assert!(e.to_string().contains("alpha"), "{e}"),
        other => panic!("expected a learning error, got {other:?}"),
    }
    assert_eq!(
        (bad.data().len(), bad.relearns()),
        (1, 0),
        "kept, not learned"
    );
    let mut good = RuleAgent::task_sensitive(rel.deriver().clone(), 1, Relearn::Strict);
    let wrong = GroundAtom::new(atom.symbol, [atom.args[0], atom.args[0]]);
    assert!(matches!(
        learn(&mut good, &wrong),
        Err(AgentError::Experience(_))
    ));
    assert_eq!(good.data().len(), 0);
    let info = learn(&mut good, &atom).unwrap();
    assert!(info.stored && info.relearned);
}
