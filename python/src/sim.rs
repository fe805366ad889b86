//! `relkin.sim`: the kinematic-chain and furniture worlds with a
//! gymnasium-style interface (relational observations), and the agents of
//! the experiments.

use crate::errors::value_error;
use crate::vocab::{State, Unknown, Vocabulary, action_text, facts};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use relkin_agents::{Agent as EAgent, Choice, Transition};
use relkin_engine::{Deriver, GroundAtom, State as EState};
use relkin_lab::experiment::{Backend, Learner, Protocol, make_agent, make_sim};
use relkin_sim::Simulator;
use relkin_sim::relational::Relational;
use relkin_sim::world::{ChainSpec, FurnitureSpec, ObjectSpec, Sampling, WorldKind, WorldOptions};
use std::sync::Mutex;

/// A world: an object generator, a simulator of the current object and
/// the relational view of both.
struct Core {
    kind: WorldKind,
    length: usize,
    backend: Backend,
    rel: Relational,
    vocab: Py<Vocabulary>,
    sim: Mutex<Option<Box<dyn Simulator>>>,
    rng: Mutex<ChaCha8Rng>,
}

impl Core {
    fn new(
        py: Python<'_>,
        kind: WorldKind,
        length: usize,
        physics: bool,
        seed: u64,
    ) -> PyResult<Core> {
        let rel = Relational::new(kind).map_err(value_error)?;
        let vocab = Py::new(py, Vocabulary::wrap(rel.vocab().clone()))?;
        Ok(Core {
            kind,
            length,
            backend: if physics {
                Backend::Physics
            } else {
                Backend::Symbolic
            },
            rel,
            vocab,
            sim: Mutex::new(None),
            rng: Mutex::new(ChaCha8Rng::seed_from_u64(seed)),
        })
    }

    fn sim(&self) -> std::sync::MutexGuard<'_, Option<Box<dyn Simulator>>> {
        self.sim.lock().unwrap_or_else(|e| e.into_inner())
    }

    fn observe(&self, py: Python<'_>, sim: &dyn Simulator) -> PyResult<State> {
        let f = self.rel.observe_facts(sim).map_err(value_error)?;
        State::from_facts(self.vocab.clone_ref(py), f)
    }

    fn info<'py>(&self, py: Python<'py>, sim: &dyn Simulator) -> PyResult<Bound<'py, PyDict>> {
        let d = PyDict::new(py);
        d.set_item("actions", self.actions_of(sim)?)?;
        d.set_item("joints", sim.world().joint_count())?;
        d.set_item("parts", sim.world().parts().len())?;
        Ok(d)
    }

    fn actions_of(&self, sim: &dyn Simulator) -> PyResult<Vec<String>> {
        let v = self.vocab.get().read();
        sim.legal_actions()
            .iter()
            .map(|a| Ok(action_text(&v, &self.rel.action(a).map_err(value_error)?)))
            .collect()
    }

    fn reset<'py>(
        &self,
        py: Python<'py>,
        seed: Option<u64>,
    ) -> PyResult<(State, Bound<'py, PyDict>)> {
        let mut rng = self.rng.lock().unwrap_or_else(|e| e.into_inner());
        if let Some(s) = seed {
            *rng = ChaCha8Rng::seed_from_u64(s);
        }
        let obj: ObjectSpec = match self.kind {
            WorldKind::Chain => ChainSpec::random(self.length, &mut *rng)
                .map_err(value_error)?
                .into(),
            WorldKind::Furniture => {
                FurnitureSpec::random(&mut *rng, Sampling::UniformOverSet).into()
            }
        };
        let sim_seed = rand::RngExt::random::<u64>(&mut *rng);
        drop(rng);
        let sim = make_sim(self.backend, &obj, sim_seed, WorldOptions::default());
        let obs = self.observe(py, sim.as_ref())?;
        let info = self.info(py, sim.as_ref())?;
        *self.sim() = Some(sim);
        Ok((obs, info))
    }

    fn step<'py>(
        &self,
        py: Python<'py>,
        action: &Bound<'py, PyAny>,
    ) -> PyResult<(State, f64, bool, bool, Bound<'py, PyDict>)> {
        let g = {
            let mut v = self.vocab.get().write();
            crate::vocab::action(py, &mut v, action, Unknown::Refuse)?
        };
        let mut guard = self.sim();
        let sim = guard
            .as_mut()
            .ok_or_else(|| value_error("call reset() before step()"))?;
        let a = self
            .rel
            .parse_action(sim.world(), &g)
            .map_err(value_error)?;
        let out = py.detach(|| sim.step(&a)).map_err(value_error)?;
        let obs = self.observe(py, sim.as_ref())?;
        let info = self.info(py, sim.as_ref())?;
        let names: Vec<String> = out
            .detected
            .iter()
            .map(|d| {
                let c = &sim.world().connections()[d.conn.index()];
                let nm = |p: relkin_sim::world::PartId| sim.world().parts()[p.index()].name.clone();
                format!("{}({}, {})", d.kind.name(), nm(c.a), nm(c.b))
            })
            .collect();
        info.set_item("new_joints", names)?;
        Ok((obs, out.reward, out.done, false, info))
    }

    fn actions(&self) -> PyResult<Vec<String>> {
        let guard = self.sim();
        let sim = guard
            .as_ref()
            .ok_or_else(|| value_error("call reset() first"))?;
        self.actions_of(sim.as_ref())
    }
}

macro_rules! world_class {
    ($(#[$doc:meta])* $name:ident, $pyname:literal, { $($ctor:tt)* }) => {
        $(#[$doc])*
        #[pyclass(module = "relkin.sim", frozen)]
        pub struct $name {
            core: Core,
        }

        #[pymethods]
        impl $name {
            $($ctor)*

            /// The world's vocabulary (its predicates and actions; objects
            /// are the parts, named as in libPRADA: `"10"`, `"11"`, …).
            #[getter]
            fn vocabulary(&self, py: Python<'_>) -> Py<Vocabulary> {
                self.core.vocab.clone_ref(py)
            }

            /// Start an episode with a new object drawn from the world's
            /// random stream (re-seeded by `seed`). Returns `(observation,
            /// info)`: the relational state and `{"actions", "joints",
            /// "parts"}`.
            #[pyo3(signature = (seed = None))]
            fn reset<'py>(&self, py: Python<'py>, seed: Option<u64>) -> PyResult<(State, Bound<'py, PyDict>)> {
                self.core.reset(py, seed)
            }

            /// Execute one action (a string like `"pushRight(11)"`, a tuple
            /// or a legal action from `info["actions"]`). Returns
            /// `(observation, reward, terminated, truncated, info)`;
            /// terminated when every joint is found; `info["new_joints"]`
            /// names the joints found by this action.
            fn step<'py>(
                &self,
                py: Python<'py>,
                action: &Bound<'py, PyAny>,
            ) -> PyResult<(State, f64, bool, bool, Bound<'py, PyDict>)> {
                self.core.step(py, action)
            }

            /// The legal actions of the current object.
            fn actions(&self) -> PyResult<Vec<String>> {
                self.core.actions()
            }

            fn __repr__(&self) -> String {
                format!(
                    "<relkin.sim.{} ({})>",
                    $pyname,
                    if self.core.backend == Backend::Physics { "physics" } else { "symbolic" }
                )
            }
        }
    };
}

world_class!(
    /// Kinematic chains of `length` boxes (ICRA 2014, Fig. 4): joints are
    /// found by pushing boxes. `physics=True` simulates them with rapier3d
    /// and perceives the motion; the default is the symbolic twin (the same
    /// transitions, much faster). `seed` seeds the object generator.
    ChainWorld,
    "ChainWorld",
    {
        #[new]
        #[pyo3(signature = (length = 4, *, physics = false, seed = 0))]
        fn py_new(py: Python<'_>, length: usize, physics: bool, seed: u64) -> PyResult<ChainWorld> {
            Ok(ChainWorld {
                core: Core::new(py, WorldKind::Chain, length, physics, seed)?,
            })
        }
    }
);

world_class!(
    /// Cupboards with doors and drawers (ICRA 2014, Fig. 5).
    /// `physics=True` simulates them with rapier3d; the default is the
    /// symbolic twin. `seed` seeds the object generator.
    FurnitureWorld,
    "FurnitureWorld",
    {
        #[new]
        #[pyo3(signature = (*, physics = false, seed = 0))]
        fn py_new(py: Python<'_>, physics: bool, seed: u64) -> PyResult<FurnitureWorld> {
            Ok(FurnitureWorld {
                core: Core::new(py, WorldKind::Furniture, 0, physics, seed)?,
            })
        }
    }
);

/// One of the experiments' learners for a world: `"random"`, `"nn"`
/// (nearest neighbour by subgraph isomorphism), `"pasula"` (Pasula's rule
/// learner) or `"ts"` (the task-sensitive rule learner), ε-greedy as in the
/// paper's protocol; `seed` seeds its choices and learning.
#[pyclass(module = "relkin.sim")]
pub struct Agent {
    agent: Mutex<Box<dyn EAgent>>,
    vocab: Py<Vocabulary>,
    deriver: Deriver,
    rng: ChaCha8Rng,
}

fn world_core<'a>(world: &'a Bound<'_, PyAny>) -> PyResult<&'a Core> {
    if let Ok(w) = world.cast::<ChainWorld>() {
        return Ok(&w.get().core);
    }
    if let Ok(w) = world.cast::<FurnitureWorld>() {
        return Ok(&w.get().core);
    }
    Err(value_error(
        "world must be a relkin.sim.ChainWorld or FurnitureWorld",
    ))
}

impl Agent {
    fn lock(&self) -> std::sync::MutexGuard<'_, Box<dyn EAgent>> {
        self.agent.lock().unwrap_or_else(|e| e.into_inner())
    }
    fn derived(&self, py: Python<'_>, state: &Bound<'_, PyAny>) -> PyResult<EState> {
        let prims = {
            let mut v = self.vocab.get().write();
            facts(py, &mut v, &self.vocab, state, Unknown::Refuse)?
        };
        let v = self.vocab.get().read();
        let all = self.deriver.derive(&v, prims).map_err(value_error)?;
        EState::new(all).map_err(value_error)
    }
    fn ground(&self, py: Python<'_>, a: &Bound<'_, PyAny>) -> PyResult<GroundAtom> {
        let mut v = self.vocab.get().write();
        crate::vocab::action(py, &mut v, a, Unknown::Refuse)
    }
}

#[pymethods]
impl Agent {
    #[new]
    #[pyo3(signature = (world, learner = None, *, seed = 0))]
    fn py_new(world: &Bound<'_, PyAny>, learner: Option<String>, seed: u64) -> PyResult<Agent> {
        let core = world_core(world)?;
        let l = match learner.as_deref().unwrap_or("ts") {
            "random" => Learner::Random,
            "nn" => Learner::Nn,
            "pasula" | "default" => Learner::Default,
            "ts" => Learner::Ts,
            other => {
                return Err(value_error(format!(
                    "learner must be random, nn, pasula or ts, got {other:?}"
                )));
            }
        };
        let rel = Relational::new(core.kind).map_err(value_error)?;
        let protocol = Protocol::paper(core.kind, seed);
        let agent = make_agent(l, &rel, seed, &protocol);
        Ok(Agent {
            agent: Mutex::new(agent),
            deriver: rel.deriver().clone(),
            vocab: core.vocab.clone_ref(world.py()),
            rng: ChaCha8Rng::seed_from_u64(seed),
        })
    }

    /// The learner's name.
    #[getter]
    fn name(&self) -> String {
        self.lock().name().to_string()
    }

    /// Choose one of `actions` (strings, e.g. `info["actions"]`) in
    /// `state`; `episode` of `episodes` sets the exploration rate.
    #[pyo3(signature = (state, actions, episode = 0, episodes = 1))]
    fn choose(
        &mut self,
        py: Python<'_>,
        state: &Bound<'_, PyAny>,
        actions: Vec<Bound<'_, PyAny>>,
        episode: usize,
        episodes: usize,
    ) -> PyResult<String> {
        if actions.is_empty() {
            return Err(value_error("no actions to choose from"));
        }
        let s = self.derived(py, state)?;
        let acts: Vec<GroundAtom> = actions
            .iter()
            .map(|a| self.ground(py, a))
            .collect::<PyResult<_>>()?;
        let v = self.vocab.get().read();
        let ctx = Choice {
            vocab: &v,
            state: s.view(),
            actions: &acts,
            episode,
            episodes: episodes.max(1),
        };
        let agent = self.agent.get_mut().unwrap_or_else(|e| e.into_inner());
        let i = agent.choose(&ctx, &mut self.rng);
        Ok(action_text(&v, &acts[i]))
    }

    /// Learn from one transition; returns whether the model stored it and
    /// whether it re-learned.
    #[pyo3(signature = (pre, action, post, reward, episode = 0))]
    fn learn(
        &mut self,
        py: Python<'_>,
        pre: &Bound<'_, PyAny>,
        action: &Bound<'_, PyAny>,
        post: &Bound<'_, PyAny>,
        reward: f64,
        episode: usize,
    ) -> PyResult<(bool, bool)> {
        let pre = self.derived(py, pre)?;
        let post = self.derived(py, post)?;
        let a = self.ground(py, action)?;
        let v = self.vocab.get().read().clone();
        let t = Transition {
            vocab: &v,
            pre: pre.view(),
            action: &a,
            post: post.view(),
            reward,
            episode,
        };
        let agent = self.agent.get_mut().unwrap_or_else(|e| e.into_inner());
        let info = py.detach(|| agent.learn(&t)).map_err(value_error)?;
        Ok((info.stored, info.relearned))
    }

    /// The model's size: stored experiences (nn), rules (rule learners).
    #[getter]
    fn model_size(&self) -> usize {
        self.lock().model_size()
    }

    fn __repr__(&self) -> String {
        format!("<relkin.sim.Agent {}>", self.lock().name())
    }
}
