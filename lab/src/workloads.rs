//! The benchmark workloads, shared by the criterion benches in `benches/`
//! and by `relkin bench`: the matcher's covering test ([`coverage`]), the
//! rule learner on chain-world data ([`learn`]), one action in the rapier
//! worlds ([`physics`]) and planning ([`plan`]). Not a stable API: the workloads change with the
//! benchmarks.

/// Errors while building a workload (they indicate a bug, not bad input).
pub type WorkloadError = Box<dyn std::error::Error + Send + Sync>;

pub mod coverage {
    //! θ-subsumption tests of 4–8-literal contexts with 1–3 deictic
    //! references against states of 10-box chains in the chain vocabulary of
    //! docs/experiments.md §3.2 (primitive and derived literals), as the learner's
    //! covering test runs them (action variable bound, unique mode with
    //! "dref ≠ action object" constraints, stop at the second solution).

    use super::WorkloadError;
    use rand::seq::IndexedRandom;
    use rand::{RngExt, SeedableRng};
    use rand_chacha::ChaCha8Rng;
    use relkin_engine::{
        Atom, Literal, NegationMode, ObjectId, Query, StateId, StatePool, SymbolId, Term, Unique,
        VarId,
    };
    use relkin_sim::Simulator;
    use relkin_sim::relational::Relational;
    use relkin_sim::symbolic::SymbolicSim;
    use relkin_sim::world::{ChainSpec, WorldKind, WorldOptions};

    /// The states of the criterion bench.
    pub const STATES: usize = 10_000;
    /// The rules (queries) of the criterion bench.
    pub const RULES: usize = 16;
    /// The seed of the criterion bench.
    pub const SEED: u64 = 2014;

    /// States, the object the action variable is bound to in each, and the
    /// compiled rule contexts.
    pub struct Workload {
        pool: StatePool,
        action_objects: Vec<ObjectId>,
        queries: Vec<Query>,
    }

    fn pick<T: Copy>(xs: &[T], rng: &mut ChaCha8Rng, what: &str) -> Result<T, WorkloadError> {
        xs.choose(rng)
            .copied()
            .ok_or_else(|| format!("coverage workload: no {what}").into())
    }

    impl Workload {
        /// `states` random 10-box chains (after 0–5 random exploration steps,
        /// so beliefs vary) and `rules` contexts lifted from random states,
        /// as ExplainExperiences builds them, thinned to 4–8 literals.
        pub fn build(states: usize, rules: usize, seed: u64) -> Result<Workload, WorkloadError> {
            if states == 0 {
                return Err("coverage workload: needs at least one state".into());
            }
            let rel = Relational::new(WorldKind::Chain)?;
            let vocab = rel.vocab();
            let mut rng = ChaCha8Rng::seed_from_u64(seed);
            let mut pool = StatePool::new();
            let mut action_objects = Vec::with_capacity(states);
            for _ in 0..states {
                let spec = ChainSpec::random(10, &mut rng)?;
                let mut sim = SymbolicSim::new(&spec.into(), WorldOptions::default());
                for _ in 0..rng.random_range(0..6) {
                    let a = pick(&sim.legal_actions(), &mut rng, "legal actions")?;
                    sim.step(&a)?;
                }
                let facts = rel.observe_facts(&sim)?;
                let all = rel.deriver().derive(vocab, facts)?;
                let id = pool.push_sorted(&all)?;
                action_objects.push(pick(pool.view(id).objects(), &mut rng, "objects")?);
            }
            let unary: Vec<SymbolId> = vocab
                .symbols()
                .filter(|(_, sy)| sy.is_predicate() && sy.arity == 1)
                .map(|(i, _)| i)
                .collect();
            let mut queries = Vec::new();
            while queries.len() < rules {
                let sid = StateId(rng.random_range(0..states as u32));
                let s = pool.view(sid);
                let objs = s.objects().to_vec();
                let ndrefs = rng.random_range(1..=3usize);
                if objs.len() < 1 + ndrefs {
                    continue;
                }
                let mut chosen: Vec<ObjectId> = vec![pick(&objs, &mut rng, "objects")?];
                while chosen.len() < 1 + ndrefs {
                    let o = pick(&objs, &mut rng, "objects")?;
                    if !chosen.contains(&o) {
                        chosen.push(o);
                    }
                }
                let var_of = |o: ObjectId| {
                    chosen
                        .iter()
                        .position(|&c| c == o)
                        .map(|i| Term::var(VarId(i as u32)))
                };
                let mut pos: Vec<Literal> = Vec::new();
                for f in s.facts() {
                    if vocab.symbol(f.atom.symbol).is_function() {
                        continue;
                    }
                    let args: Option<Vec<Term>> = f.atom.args.iter().map(|&o| var_of(o)).collect();
                    if let Some(args) = args {
                        pos.push(Literal::pos(Atom::new(f.atom.symbol, args)));
                    }
                }
                // Keep a literal per dref that mentions it, then fill up to 4–8.
                let want = rng.random_range(4..=8usize);
                let mut ctx: Vec<Literal> = Vec::new();
                let mut ok = true;
                for d in 1..=ndrefs as u32 {
                    let with_d: Vec<&Literal> = pos
                        .iter()
                        .filter(|l| l.vars().contains(&VarId(d)))
                        .collect();
                    match with_d.choose(&mut rng) {
                        Some(l) => ctx.push((*l).clone()),
                        None => ok = false,
                    }
                }
                if !ok {
                    continue;
                }
                while ctx.len() < want {
                    if rng.random_bool(0.3) {
                        // A negated unary literal over a bound variable, false here.
                        let v = rng.random_range(0..=ndrefs as u32);
                        let sym = pick(&unary, &mut rng, "unary predicates")?;
                        if !s.contains(sym, &[chosen[v as usize]]) {
                            ctx.push(Literal::neg(Atom::new(sym, [Term::var(VarId(v))])));
                        }
                    } else if let Some(l) = pos.choose(&mut rng)
                        && !ctx.contains(l)
                    {
                        ctx.push(l.clone());
                    }
                }
                for d in 1..=ndrefs as u32 {
                    ctx.push(Literal::Distinct(Term::var(VarId(d)), Term::var(VarId(0))));
                }
                let q = Query::with_stats(
                    &ctx,
                    1 + ndrefs,
                    &[VarId(0)],
                    NegationMode::Existential,
                    &s,
                )?;
                queries.push(q);
            }
            Ok(Workload {
                pool,
                action_objects,
                queries,
            })
        }

        /// The states.
        pub fn pool(&self) -> &StatePool {
            &self.pool
        }

        /// The number of rules.
        pub fn num_rules(&self) -> usize {
            self.queries.len()
        }

        /// The number of (rule, state) tests of one [`Workload::run`].
        pub fn num_tests(&self) -> usize {
            self.queries.len() * self.pool.len()
        }

        /// Mean number of facts per state.
        pub fn mean_facts(&self) -> f64 {
            let facts: usize = self
                .pool
                .ids()
                .map(|id| self.pool.view(id).num_facts())
                .sum();
            facts as f64 / self.pool.len().max(1) as f64
        }

        /// Every rule against every state in unique mode; returns the
        /// number of tests with exactly one substitution.
        pub fn run(&self) -> usize {
            let mut unique = 0;
            let mut b = [ObjectId::NONE; 4];
            let mut out = [ObjectId::NONE; 4];
            for q in &self.queries {
                for (id, &a) in self.pool.ids().zip(&self.action_objects) {
                    b.fill(ObjectId::NONE);
                    b[0] = a;
                    if q.unique(self.pool.view(id), &mut b[..q.num_vars()], &mut out) == Unique::One
                    {
                        unique += 1;
                    }
                }
            }
            unique
        }
    }
}

pub mod learn {
    //! The learner on chain-world random-exploration data (docs/experiments.md
    //! §3; generated by the seeded generator [`relkin_rules::synthetic::chain`]),
    //! task-sensitive and Pasula scores with the ICRA parameters (α 1e-5,
    //! p_min 1e-7, β 30), one thread, one run.

    pub use relkin_rules::synthetic::chain::Chain;
    use relkin_rules::{LearnConfig, ScoreParams};

    /// The experience counts of the criterion bench.
    pub const SIZES: [usize; 4] = [100, 400, 1600, 6400];

    /// The two scores, with their names in the benches' output.
    pub fn scores() -> [(&'static str, ScoreParams); 2] {
        [
            ("ts", ScoreParams::paper_ts()),
            ("pasula", ScoreParams::paper_pasula()),
        ]
    }

    /// The learner configuration: `score`, one thread, one run with seed 1
    /// ([`LearnConfig::classic`]).
    pub fn config(score: &ScoreParams) -> LearnConfig {
        let mut cfg = LearnConfig::classic(score.clone());
        cfg.threads = Some(1);
        cfg.seed = 1;
        cfg
    }

    /// The world (without the isRevolute/isPrismatic markers).
    pub fn world() -> Chain {
        Chain::new(false)
    }
}

pub mod physics {
    //! One action in the rapier worlds: a 10-box chain and a 4-element
    //! cupboard.

    use relkin_sim::SimError;
    use relkin_sim::world::{
        Action, ActionKind, ChainSpec, Colour, DoorMechanism, DrawerHandle, Element, FurnitureSpec,
        HingeSide, ObjectSpec, PartId, Size,
    };

    /// A 10-box chain, the prismatic joint between L4 and L5.
    pub fn chain10() -> Result<ObjectSpec, SimError> {
        Ok(ChainSpec::with_default_colours(vec![Size::Big; 10], 4)?.into())
    }

    /// A cupboard: a lever door, a knob-and-key door, a drawer, a knob door.
    pub fn cupboard4() -> Result<ObjectSpec, SimError> {
        Ok(FurnitureSpec::new(vec![
            Element::door(HingeSide::Left, DoorMechanism::Lever, Colour::Red),
            Element::door(HingeSide::Right, DoorMechanism::KnobKey, Colour::Blue),
            Element::drawer(DrawerHandle::HorizontalBar, Colour::Green),
            Element::door(HingeSide::Right, DoorMechanism::Knob, Colour::Black),
        ])?
        .into())
    }

    /// One measured action: run `prefix` on a fresh simulator (not
    /// measured), then `action`.
    pub struct Case {
        /// The bench's name of the case.
        pub name: &'static str,
        /// The object.
        pub spec: ObjectSpec,
        /// Actions run before the measured one.
        pub prefix: Vec<Action>,
        /// The measured action.
        pub action: Action,
    }

    /// The single-action cases of the bench.
    pub fn cases() -> Result<Vec<Case>, SimError> {
        let u = |k, x| Action::unary(k, PartId(x));
        let b = |k, x, y| Action::binary(k, PartId(x), PartId(y));
        let case = |name, spec, prefix, action| Case {
            name,
            spec,
            prefix,
            action,
        };
        Ok(vec![
            // Chain: swing the end box (revolute), then slide the unlocked prismatic.
            case(
                "chain10/revolute pushForward(L10)",
                chain10()?,
                vec![],
                u(ActionKind::PushForward, 9)?,
            ),
            case(
                "chain10/prismatic pullAway(L5,L4)",
                chain10()?,
                vec![u(ActionKind::PushForward, 9)?],
                b(ActionKind::PullAway, 4, 3)?,
            ),
            case(
                "chain10/locked pushLeft(L4)",
                chain10()?,
                vec![],
                u(ActionKind::PushLeft, 3)?,
            ),
            // Cupboard: lever down, door pull, drawer push (parts: 10 frame, 11 P, 12 lever, …).
            case(
                "cupboard4/lever pushDown",
                cupboard4()?,
                vec![],
                u(ActionKind::PushDown, 2)?,
            ),
            case(
                "cupboard4/door pullAway",
                cupboard4()?,
                vec![u(ActionKind::PushDown, 2)?],
                b(ActionKind::PullAway, 2, 1)?,
            ),
            case(
                "cupboard4/drawer pushBackward",
                cupboard4()?,
                vec![],
                u(ActionKind::PushBackward, 7)?,
            ),
        ])
    }

    /// The objects on which the bench measures uniformly random legal
    /// actions (what a random policy costs), with the case names.
    pub fn random_cases() -> Result<Vec<(&'static str, ObjectSpec)>, SimError> {
        Ok(vec![
            ("chain10/random action", chain10()?),
            ("cupboard4/random action", cupboard4()?),
        ])
    }
}

pub mod nn {
    //! The nearest-neighbour agent's greedy choice with a filled memory:
    //! random-policy experiences in the symbolic worlds until the agent
    //! stores `memory` unique experiences, then greedy choices in fresh
    //! states of new objects (the experiments' NN configuration).

    use super::WorkloadError;
    use crate::experiment::nn_config;
    use rand::seq::IndexedRandom;
    use rand::{RngExt, SeedableRng};
    use rand_chacha::ChaCha8Rng;
    use relkin_agents::{Agent, Choice, NnAgent, Transition};
    use relkin_engine::{GroundAtom, State};
    use relkin_sim::Simulator;
    use relkin_sim::relational::Relational;
    use relkin_sim::symbolic::SymbolicSim;
    use relkin_sim::world::{
        ChainSpec, FurnitureSpec, ObjectSpec, Sampling, WorldKind, WorldOptions,
    };

    /// Which world.
    #[derive(Clone, Copy, Debug, PartialEq, Eq)]
    pub enum World {
        /// 4-box chains.
        Chain,
        /// Cupboards with up to four elements.
        Furniture,
    }

    impl World {
        /// The name in the benches' output.
        pub fn name(self) -> &'static str {
            match self {
                World::Chain => "chain",
                World::Furniture => "furniture",
            }
        }
        fn kind(self) -> WorldKind {
            match self {
                World::Chain => WorldKind::Chain,
                World::Furniture => WorldKind::Furniture,
            }
        }
        fn object(self, rng: &mut ChaCha8Rng) -> Result<ObjectSpec, WorkloadError> {
            Ok(match self {
                World::Chain => ChainSpec::random(4, rng)?.into(),
                World::Furniture => FurnitureSpec::random(rng, Sampling::UniformOverSet).into(),
            })
        }
    }

    /// A filled agent and the query states.
    pub struct Workload {
        rel: Relational,
        agent: NnAgent,
        queries: Vec<(State, Vec<GroundAtom>)>,
        fill_steps: usize,
    }

    impl Workload {
        /// Fill an agent's memory to `memory` unique experiences and draw
        /// `queries` fresh states (after 0–5 random steps on a new object).
        pub fn build(
            world: World,
            memory: usize,
            queries: usize,
            seed: u64,
        ) -> Result<Workload, WorkloadError> {
            let rel = Relational::new(world.kind())?;
            let mut rng = ChaCha8Rng::seed_from_u64(seed);
            let mut agent = NnAgent::new(nn_config());
            let mut fill_steps = 0;
            while agent.model_size() < memory {
                let mut sim = SymbolicSim::new(&world.object(&mut rng)?, WorldOptions::default());
                let mut state = rel.observe(&sim)?;
                while !sim.done() && agent.model_size() < memory {
                    let a = *sim
                        .legal_actions()
                        .choose(&mut rng)
                        .ok_or("nn workload: no legal actions")?;
                    let out = sim.step(&a)?;
                    let post = rel.observe(&sim)?;
                    agent.learn(&Transition {
                        vocab: rel.vocab(),
                        pre: state.view(),
                        action: &rel.action(&a)?,
                        post: post.view(),
                        reward: out.reward,
                        episode: 0,
                    })?;
                    fill_steps += 1;
                    state = post;
                }
            }
            let mut qs = Vec::with_capacity(queries);
            for _ in 0..queries {
                let mut sim = SymbolicSim::new(&world.object(&mut rng)?, WorldOptions::default());
                for _ in 0..rng.random_range(0..6) {
                    if let Some(&a) = sim.legal_actions().choose(&mut rng) {
                        sim.step(&a)?;
                    }
                }
                let atoms = sim
                    .legal_actions()
                    .iter()
                    .map(|a| rel.action(a))
                    .collect::<Result<Vec<_>, _>>()?;
                qs.push((rel.observe(&sim)?, atoms));
            }
            Ok(Workload {
                rel,
                agent,
                queries: qs,
                fill_steps,
            })
        }

        /// The filled agent.
        pub fn agent(&self) -> &NnAgent {
            &self.agent
        }

        /// Random-policy steps it took to fill the memory.
        pub fn fill_steps(&self) -> usize {
            self.fill_steps
        }

        /// Mean number of legal actions of the query states.
        pub fn mean_actions(&self) -> f64 {
            let n = self.queries.len().max(1) as f64;
            self.queries.iter().map(|q| q.1.len()).sum::<usize>() as f64 / n
        }

        /// One greedy choice in every query state; returns the number of
        /// choices.
        pub fn choose_all(&mut self) -> usize {
            let mut rng = ChaCha8Rng::seed_from_u64(0);
            for (state, actions) in &self.queries {
                let ctx = Choice {
                    vocab: self.rel.vocab(),
                    state: state.view(),
                    actions,
                    episode: 0,
                    episodes: 1,
                };
                std::hint::black_box(self.agent.choose(&ctx, &mut rng));
            }
            self.queries.len()
        }
    }
}

pub mod plan {
    //! Planning on the reference's planner demo (its files compiled in) and
    //! on blocks-world problems with 10, 20 and 50 objects generated over
    //! the same vocabulary and rules ([`relkin_plan::blocks`]).

    use super::WorkloadError;
    use relkin_engine::io::{self, Goal, Syntax};
    use relkin_engine::{Fact, Vocabulary};
    use relkin_plan::{Budget, Domain, Planner, PlannerKind, Semantics};
    use relkin_rules::RuleSet;
    use std::time::Duration;

    /// The blocks-world sizes.
    pub const SIZES: [usize; 3] = [10, 20, 50];

    const SYMBOLS: &str = include_str!("../../tests/fixtures/libprada/planner/symbols.dat");
    const RULES: &str = include_str!("../../tests/fixtures/libprada/planner/rules.dat");
    const STATE: &str = include_str!("../../tests/fixtures/libprada/planner/state.dat");
    const GOAL: &str = include_str!("../../tests/fixtures/libprada/planner/reward.dat");

    /// A planning problem.
    pub struct Problem {
        /// The vocabulary (with the problem's objects).
        pub vocab: Vocabulary,
        /// The rules.
        pub rules: RuleSet,
        /// The start state.
        pub start: Vec<Fact>,
        /// The goal.
        pub goal: Goal,
    }

    impl Problem {
        /// The domain under `semantics`.
        pub fn domain(&self, semantics: Semantics) -> Result<Domain<'_>, WorkloadError> {
            Ok(Domain::new(
                &self.vocab,
                &self.rules,
                Some(&self.goal),
                semantics,
            )?)
        }
    }

    fn base() -> Result<(Vocabulary, RuleSet), WorkloadError> {
        let mut vocab = io::read_symbols(SYMBOLS, Syntax::LibPrada, None)?;
        let rules = relkin_rules::io::read_rules(RULES, Syntax::LibPrada, &mut vocab, None)?;
        Ok((vocab, rules))
    }

    /// The reference's planner demo (goal `on(66 69) on(69 67)`).
    pub fn fixture() -> Result<Problem, WorkloadError> {
        let (mut vocab, rules) = base()?;
        let start = io::read_state(STATE, Syntax::LibPrada, &mut vocab, None)?;
        let goal = io::read_goal(GOAL, Syntax::LibPrada, &mut vocab, None)?;
        Ok(Problem {
            vocab,
            rules,
            start,
            goal,
        })
    }

    /// A blocks-world problem with `n` objects.
    pub fn blocks(n: usize, seed: u64) -> Result<Problem, WorkloadError> {
        let (mut vocab, rules) = base()?;
        let p = relkin_plan::blocks::problem(&mut vocab, n, seed)?;
        Ok(Problem {
            vocab,
            rules,
            start: p.start,
            goal: p.goal,
        })
    }

    /// The sampling and search planners at their defaults
    /// ([`PlannerKind::BUDGETED`]), each with a time limit per call
    /// (expectimax, exponential, is left out).
    pub fn planners(limit: Option<Duration>) -> Vec<Box<dyn Planner>> {
        PlannerKind::BUDGETED
            .into_iter()
            .map(|k| -> Box<dyn Planner> {
                k.build(Budget {
                    time_limit: limit,
                    ..Budget::default()
                })
            })
            .collect()
    }
}
