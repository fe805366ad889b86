//! The planning agent on a hand-made two-step lock: a door must be unlocked
//! (no reward) before pulling opens it (reward 1), and wiggling the handle
//! pays a little more than unlocking right now. The greedy rule agent, which
//! looks one step ahead, wiggles for ever; the planning agent, with the same
//! rules, unlocks and pulls.

use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use relkin_agents::{
    Agent, Choice, PlannerKind, PlanningAgent, PlanningConfig, Relearn, RuleAgent, Ties, Transition,
};
use relkin_engine::io::{self, Goal, Syntax};
use relkin_engine::{Deriver, Fact, GroundAtom, ObjectId, State, SymbolId, Vocabulary};
use relkin_plan::{Step, parse_step};
use relkin_rules::RuleSet;

const SYMBOLS: &str = "unlock 1 action binary\npull 1 action binary\nwiggle 1 action binary\n\
                       door 1 primitive binary\nlocked 1 primitive binary\nopen 1 primitive binary\n";

const RULES: &str = "ACTION:\n  default()\nCONTEXT:\n  --\nOUTCOMES:\n  1 <no-change>\n  0 <noise>\n\n\
ACTION:\n  unlock(X)\nCONTEXT:\n  door(X) locked(X)\nOUTCOMES:\n  0.99999 -locked(X) = REWARD -0.1\n  0.00001 <noise>\n\n\
ACTION:\n  pull(X)\nCONTEXT:\n  door(X) -locked(X) -open(X)\nOUTCOMES:\n  0.99999 open(X) = REWARD 1\n  0.00001 <noise>\n\n\
ACTION:\n  pull(X)\nCONTEXT:\n  door(X) locked(X)\nOUTCOMES:\n  0.99999 <no-change> = REWARD -0.1\n  0.00001 <noise>\n\n\
ACTION:\n  wiggle(X)\nCONTEXT:\n  door(X)\nOUTCOMES:\n  0.99999 <no-change> = REWARD 0\n  0.00001 <noise>\n";

/// The lock: its vocabulary, the true rules, the goal `open(1)`.
struct Lock {
    vocab: Vocabulary,
    rules: RuleSet,
    goal: Goal,
    door: ObjectId,
    sym: [SymbolId; 3],
    actions: Vec<GroundAtom>,
}

impl Lock {
    fn new() -> Lock {
        let mut vocab = io::read_symbols(SYMBOLS, Syntax::LibPrada, None).unwrap();
        let rules =
            relkin_rules::io::read_rules(RULES, Syntax::LibPrada, &mut vocab, None).unwrap();
        let goal = io::read_goal("1\nopen(1)\n", Syntax::LibPrada, &mut vocab, None).unwrap();
        let door = vocab.lookup_object("1").unwrap();
        let sym = ["door", "locked", "open"].map(|n| vocab.lookup(n).unwrap());
        let actions = ["unlock(1)", "pull(1)", "wiggle(1)"]
            .iter()
            .map(|t| match parse_step(&vocab, t).unwrap() {
                Step::Act(a) => a,
                Step::Noop => unreachable!(),
            })
            .collect();
        Lock {
            vocab,
            rules,
            goal,
            door,
            sym,
            actions,
        }
    }

    fn state(&self, locked: bool, open: bool) -> State {
        let mut facts = vec![Fact::pred(self.sym[0], [self.door])];
        if locked {
            facts.push(Fact::pred(self.sym[1], [self.door]));
        }
        if open {
            facts.push(Fact::pred(self.sym[2], [self.door]));
        }
        State::new(facts).unwrap()
    }

    fn learner(&self, seed: u64) -> RuleAgent {
        let deriver = Deriver::new(&self.vocab).unwrap();
        RuleAgent::task_sensitive(deriver, seed, Relearn::default())
            .with_ties(Ties::Random)
            .with_rules(self.rules.clone())
    }

    /// One episode of at most `cap` actions from the locked door, learning
    /// from every step; the actions taken and whether the door opened.
    fn episode(&self, agent: &mut dyn Agent, seed: u64, cap: usize) -> (Vec<String>, bool) {
        self.episode_with(agent, seed, cap, &self.actions)
    }

    /// [`Lock::episode`] where the world offers only `actions`.
    fn episode_with(
        &self,
        agent: &mut dyn Agent,
        seed: u64,
        cap: usize,
        actions: &[GroundAtom],
    ) -> (Vec<String>, bool) {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        agent.begin_episode(Some(&self.goal));
        let (mut locked, mut open) = (true, false);
        let mut taken = Vec::new();
        while !open && taken.len() < cap {
            let pre = self.state(locked, open);
            let ctx = Choice {
                vocab: &self.vocab,
                state: pre.view(),
                actions,
                episode: 0,
                episodes: 1,
            };
            let chosen = &actions[agent.choose(&ctx, &mut rng)];
            let i = self.actions.iter().position(|a| a == chosen).unwrap();
            let reward = match i {
                0 if locked => {
                    locked = false;
                    -0.1
                }
                1 if !locked && !open => {
                    open = true;
                    1.0
                }
                2 => 0.0,
                _ => -0.1,
            };
            let post = self.state(locked, open);
            agent
                .learn(&Transition {
                    vocab: &self.vocab,
                    pre: pre.view(),
                    action: &self.actions[i],
                    post: post.view(),
                    reward,
                    episode: 0,
                })
                .unwrap();
            taken.push(["unlock", "pull", "wiggle"][i].to_string());
        }
        (taken, open)
    }
}

/// Every planner reaches the goal in the two steps it needs; the greedy
/// agent with the same rules and learner does not within ten.
#[test]
fn the_planning_agent_opens_the_lock_the_greedy_agent_does_not() {
    let lock = Lock::new();
    for seed in [1, 2014] {
        let mut greedy = lock.learner(seed);
        let (taken, open) = lock.episode(&mut greedy, seed, 10);
        assert!(!open, "greedy: {taken:?}");
        assert!(taken.iter().all(|a| a == "wiggle"), "greedy: {taken:?}");
        for kind in PlannerKind::BUDGETED {
            let cfg = PlanningConfig::default().with_planner(kind);
            let mut agent = PlanningAgent::new(lock.learner(seed), cfg);
            let (taken, open) = lock.episode(&mut agent, seed, 10);
            assert!(open, "{}: {taken:?}", kind.name());
            assert_eq!(taken, ["unlock", "pull"], "{}", kind.name());
            let s = agent.stats();
            assert_eq!((s.calls, s.planned, s.fallbacks), (2, 2, 0), "{s:?}");
            assert_eq!(agent.name(), "ts+plan");
        }
    }
}

/// A world that does not offer `unlock(1)`: the planners plan over the
/// legal actions only, so they never propose it (no illegal fallback), and
/// the door stays shut.
#[test]
fn the_planners_choose_among_the_legal_actions_only() {
    let lock = Lock::new();
    let offered = &lock.actions[1..];
    for kind in PlannerKind::BUDGETED {
        let cfg = PlanningConfig::default().with_planner(kind);
        let mut agent = PlanningAgent::new(lock.learner(8), cfg);
        let (taken, open) = lock.episode_with(&mut agent, 8, 4, offered);
        assert!(!open, "{}: {taken:?}", kind.name());
        let s = agent.stats();
        assert_eq!(s.illegal, 0, "{}: {s:?}", kind.name());
        assert_eq!(s.calls, 4, "{s:?}");
    }
}

/// With a horizon of one step the goal is out of the planner's sight: the
/// planning agent is no better than greedy (the test above can fail).
#[test]
fn a_horizon_too_short_for_the_lock_does_not_open_it() {
    let lock = Lock::new();
    let cfg = PlanningConfig::default()
        .with_planner(PlannerKind::Prada)
        .with_horizon(1);
    let mut agent = PlanningAgent::new(lock.learner(3), cfg);
    let (taken, open) = lock.episode(&mut agent, 3, 6);
    assert!(!open, "{taken:?}");
}

/// Without rules for the task the planner finds no plan: every choice is
/// the greedy fallback, and the agent still learns.
#[test]
fn without_rules_the_planning_agent_falls_back_to_the_greedy_choice() {
    let lock = Lock::new();
    for seed in [4, 5] {
        let deriver = Deriver::new(&lock.vocab).unwrap();
        let bare = RuleAgent::task_sensitive(deriver, seed, Relearn::default());
        let mut agent = PlanningAgent::new(bare, PlanningConfig::default());
        let (taken, _) = lock.episode(&mut agent, seed, 3);
        let s = agent.stats();
        assert_eq!((s.calls, s.planned), (taken.len(), 0), "{s:?}");
        assert_eq!(s.fallbacks, taken.len(), "{s:?}");
        assert!(agent.model_size() > 0, "it learned from its steps");
    }
}

/// The same seed gives the same choices and statistics, for every planner.
#[test]
fn the_planning_agent_is_deterministic_for_a_seed() {
    let lock = Lock::new();
    // Several episodes: the planners sample and keep state between calls.
    for kind in PlannerKind::BUDGETED {
        let run = |seed| {
            let cfg = PlanningConfig::default().with_planner(kind);
            let mut agent = PlanningAgent::new(lock.learner(seed), cfg);
            let mut out = Vec::new();
            for _ in 0..3 {
                out.push(lock.episode(&mut agent, seed, 4));
            }
            let s = agent.stats().clone();
            (out, s.calls, s.planned, s.fallbacks)
        };
        assert_eq!(run(7), run(7), "{}", kind.name());
    }
}
