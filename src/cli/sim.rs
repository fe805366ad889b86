//! `relkin sim` (run actions in a world and show what is perceived) and
//! `relkin gen` (random-exploration experiences for the learner).

use super::check::FormatArg;
use super::{CliError, CliResult};
use rand::SeedableRng;
use rand::seq::IndexedRandom;
use rand_chacha::ChaCha8Rng;
use relkin::engine::io::{self, DataLayout, Syntax, write_atomic};
use relkin::engine::{ExperienceSet, Fact};
use relkin::lab::experiment::{Backend, make_sim};
use relkin::sim::Simulator;
use relkin::sim::physics::{PhysicsConfig, PhysicsSim};
use relkin::sim::relational::Relational;
use relkin::sim::render::{ActionArrow, snapshot_png};
use relkin::sim::world::{
    Action, ChainSpec, FurnitureSpec, ObjectSpec, Sampling, WorldKind, WorldOptions, vocab,
};
use serde_json::json;
use std::path::{Path, PathBuf};

/// A world on the command line.
#[derive(clap::ValueEnum, Clone, Copy, Debug, PartialEq, Eq)]
pub enum WorldArg {
    /// Kinematic chains of boxes.
    Chain,
    /// Cupboards with doors and drawers.
    Furniture,
}

impl From<WorldArg> for WorldKind {
    fn from(w: WorldArg) -> WorldKind {
        match w {
            WorldArg::Chain => WorldKind::Chain,
            WorldArg::Furniture => WorldKind::Furniture,
        }
    }
}

/// Arguments of `relkin sim`.
#[derive(clap::Args, Debug)]
pub struct SimArgs {
    /// The world.
    #[arg(long, value_enum)]
    pub world: WorldArg,
    /// Chain length.
    #[arg(long, default_value_t = 4)]
    pub length: usize,
    /// Seed of the object and the physics.
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
    /// Actions to run, e.g. `pushForward(13);pushRight(11)`.
    #[arg(long, conflicts_with = "random")]
    pub actions: Option<String>,
    /// Run this many random legal actions instead.
    #[arg(long)]
    pub random: Option<usize>,
    /// Use the symbolic twin instead of physics.
    #[arg(long)]
    pub symbolic: bool,
    /// One JSON object per step.
    #[arg(long)]
    pub json: bool,
    /// Draw the object after the last step (PNG; physics only).
    #[arg(long)]
    pub snapshot: Option<PathBuf>,
    /// Draw one PNG per step into this directory (physics only).
    #[arg(long)]
    pub snapshots: Option<PathBuf>,
}

fn object(world: WorldKind, length: usize, rng: &mut ChaCha8Rng) -> Result<ObjectSpec, CliError> {
    Ok(match world {
        WorldKind::Chain => ChainSpec::random(length, rng)
            .map_err(CliError::input)?
            .into(),
        WorldKind::Furniture => FurnitureSpec::random(rng, Sampling::UniformOverSet).into(),
    })
}

fn parse_actions(sim: &dyn Simulator, text: &str) -> Result<Vec<Action>, CliError> {
    text.split(';')
        .map(str::trim)
        .filter(|s| !s.is_empty())
        .map(|a| {
            let (name, rest) = a
                .split_once('(')
                .ok_or_else(|| CliError::input(format!("action `{a}`: expected name(args)")))?;
            let inner = rest
                .strip_suffix(')')
                .ok_or_else(|| CliError::input(format!("action `{a}`: missing `)`")))?;
            let args: Vec<String> = inner
                .split(|c: char| c == ',' || c.is_whitespace())
                .filter(|s| !s.is_empty())
                .map(str::to_string)
                .collect();
            sim.world()
                .parse_action(name.trim(), &args)
                .map_err(|e| CliError::input(format!("action `{a}`: {e}")))
        })
        .collect()
}

fn literals_text(lits: &[vocab::Literal]) -> String {
    lits.iter()
        .map(|(p, a)| format!("{p}({})", a.join(" ")))
        .collect::<Vec<_>>()
        .join(" ")
}

type Draw<'a, S> =
    dyn FnMut(&S, usize, &Action, &str, &[relkin::sim::world::ConnId]) -> CliResult + 'a;

fn script<S: Simulator>(
    sim: &mut S,
    a: &SimArgs,
    rng: &mut ChaCha8Rng,
    draw: &mut Draw<'_, S>,
) -> CliResult {
    let acts = match (&a.actions, a.random) {
        (Some(t), _) => parse_actions(sim, t)?,
        (None, Some(k)) => (0..k)
            .map(|_| *sim.legal_actions().choose(rng).expect("legal actions"))
            .collect(),
        (None, None) => Vec::new(),
    };
    let mut found = Vec::new();
    if !a.json {
        println!(
            "object: {} parts, {} joints",
            sim.world().parts().len(),
            sim.world().joint_count()
        );
        println!("state: {}", literals_text(&sim.primitive_literals()));
    }
    for (step, act) in acts.iter().enumerate() {
        let (name, args) = sim.world().action_literal(act).map_err(CliError::input)?;
        let label = format!("{name}({})", args.join(" "));
        let out = sim.step(act).map_err(CliError::input)?;
        let mut new = Vec::new();
        for d in &out.detected {
            let c = &sim.world().connections()[d.conn.index()];
            let nm = |p: relkin::sim::world::PartId| sim.world().parts()[p.index()].name.clone();
            found.push(d.conn);
            new.push(format!("{}({} {})", d.kind.name(), nm(c.a), nm(c.b)));
        }
        let lits = sim.primitive_literals();
        if a.json {
            println!(
                "{}",
                json!({"step": step, "action": label, "reward": out.reward, "new_joints": new, "state": literals_text(&lits)})
            );
        } else {
            println!(
                "{step}: {label}: reward {} new joints [{}]",
                out.reward,
                new.join(", ")
            );
            println!("   state: {}", literals_text(&lits));
            if out.done {
                println!("all joints found");
            }
        }
        draw(sim, step, act, &label, &found)?;
    }
    Ok(())
}

/// Run `relkin sim`.
pub fn run_sim(a: &SimArgs) -> CliResult {
    let world: WorldKind = a.world.into();
    let mut rng = ChaCha8Rng::seed_from_u64(a.seed);
    let obj = object(world, a.length, &mut rng)?;
    if a.symbolic {
        if a.snapshot.is_some() || a.snapshots.is_some() {
            return Err(CliError::input(
                "--snapshot/--snapshots need the physics simulator (drop --symbolic)",
            ));
        }
        let mut sim = relkin::sim::symbolic::SymbolicSim::new(&obj, WorldOptions::default());
        return script(&mut sim, a, &mut rng, &mut |_, _, _, _, _| Ok(()));
    }
    if let Some(d) = &a.snapshots {
        std::fs::create_dir_all(d)
            .map_err(|e| CliError::other(format!("creating {}: {e}", d.display())))?;
    }
    let mut sim = PhysicsSim::new(&obj, PhysicsConfig::with_seed(a.seed));
    let draw_to = |path: &Path,
                   s: &PhysicsSim,
                   act: Option<&Action>,
                   label: &str,
                   found: &[relkin::sim::world::ConnId]|
     -> CliResult {
        let arrow = act.and_then(|act| {
            s.last_action()
                .and_then(|r| r.actuation.map(|x| ActionArrow::new(s.world(), act, x)))
        });
        snapshot_png(path, &s.snapshot(), found, arrow.as_ref(), label).map_err(CliError::other)
    };
    let mut last: Option<(Action, String, Vec<relkin::sim::world::ConnId>)> = None;
    script(&mut sim, a, &mut rng, &mut |s, step, act, label, found| {
        if let Some(d) = &a.snapshots {
            draw_to(
                &d.join(format!("step{step:03}.png")),
                s,
                Some(act),
                label,
                found,
            )?;
        }
        last = Some((*act, label.to_string(), found.to_vec()));
        Ok(())
    })?;
    if let Some(p) = &a.snapshot {
        match &last {
            Some((act, label, found)) => draw_to(p, &sim, Some(act), label, found)?,
            None => draw_to(p, &sim, None, "initial state", &[])?,
        }
    }
    Ok(())
}

/// How `relkin gen` picks actions in a PDDL problem.
#[derive(clap::ValueEnum, Clone, Copy, Debug, PartialEq, Eq)]
pub enum PolicyArg {
    /// Any ground action (invalid ones are no-ops), as GLIB explores.
    Random,
    /// Only applicable ground actions.
    Applicable,
}

/// Arguments of `relkin gen`.
#[derive(clap::Args, Debug)]
pub struct GenArgs {
    /// The world.
    #[arg(long, value_enum, required_unless_present = "domain")]
    pub world: Option<WorldArg>,
    /// A PDDL domain (instead of a world); needs --problem.
    #[arg(
        long,
        value_name = "D.pddl",
        requires = "problem",
        conflicts_with = "world"
    )]
    pub domain: Option<PathBuf>,
    /// The PDDL problem to explore.
    #[arg(long, value_name = "P.pddl", requires = "domain")]
    pub problem: Option<PathBuf>,
    /// PDDL: number of transitions.
    #[arg(long, default_value_t = 100)]
    pub n: usize,
    /// PDDL: how actions are picked.
    #[arg(long, value_enum, default_value_t = PolicyArg::Random)]
    pub policy: PolicyArg,
    /// PDDL: reward 1 for reaching the problem's goal (episodes end there).
    #[arg(long)]
    pub goal_reward: bool,
    /// PDDL: steps per episode before the problem restarts (0: no limit).
    #[arg(long, default_value_t = 25)]
    pub horizon: usize,
    /// Chain length.
    #[arg(long, default_value_t = 4)]
    pub length: usize,
    /// Episodes of random exploration (each a new object, until all joints are found).
    #[arg(long, required_unless_present = "domain")]
    pub episodes: Option<usize>,
    /// Seed.
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
    /// Action cap per episode.
    #[arg(long, default_value_t = 1000)]
    pub cap: usize,
    /// Use rapier physics (default: the symbolic twin, which gives the same transitions).
    #[arg(long)]
    pub physics: bool,
    /// Output data file (libPRADA SAS_SAS; `.rk` for native).
    #[arg(short = 'o', long)]
    pub output: PathBuf,
    /// Output syntax (default by extension).
    #[arg(long, value_enum)]
    pub to: Option<FormatArg>,
    /// Also write the world's symbols file here.
    #[arg(long)]
    pub symbols_out: Option<PathBuf>,
}

/// Run `relkin gen`.
pub fn run_gen(a: &GenArgs) -> CliResult {
    let syntax =
        a.to.map_or_else(|| Syntax::for_output(&a.output), Syntax::from);
    if let (Some(domain), Some(problem)) = (&a.domain, &a.problem) {
        use relkin::pddl::explore::{GenConfig, Policy};
        return super::pddl::gen_transitions(&super::pddl::GenOptions {
            domain,
            problem,
            config: GenConfig {
                n: a.n,
                policy: match a.policy {
                    PolicyArg::Random => Policy::Random,
                    PolicyArg::Applicable => Policy::Applicable,
                },
                goal_reward: a.goal_reward,
                horizon: (a.horizon > 0).then_some(a.horizon),
                seed: a.seed,
            },
            output: &a.output,
            syntax,
            symbols: a.symbols_out.as_deref(),
        });
    }
    let (Some(world), Some(episodes)) = (a.world, a.episodes) else {
        return Err(CliError::input(
            "gen needs --world and --episodes, or --domain and --problem",
        ));
    };
    let world: WorldKind = world.into();
    let rel = Relational::new(world).map_err(CliError::other)?;
    let mut vocab = rel.vocab().clone();
    let mut rng = ChaCha8Rng::seed_from_u64(a.seed);
    let mut set = ExperienceSet::new();
    let backend = if a.physics {
        Backend::Physics
    } else {
        Backend::Symbolic
    };
    for e in 0..episodes {
        let obj = object(world, a.length, &mut rng)?;
        let mut sim = make_sim(
            backend,
            &obj,
            a.seed.wrapping_add(e as u64),
            WorldOptions::default(),
        );
        let mut steps = 0;
        while !sim.done() && steps < a.cap {
            let pre: Vec<Fact> = rel.observe_facts(sim.as_ref()).map_err(CliError::other)?;
            let act = *sim.legal_actions().choose(&mut rng).expect("legal actions");
            let atom = rel.action(&act).map_err(CliError::other)?;
            let out = sim.step(&act).map_err(CliError::other)?;
            let post = rel.observe_facts(sim.as_ref()).map_err(CliError::other)?;
            set.push(&vocab, rel.deriver(), pre, atom, post, [out.reward], 1.0)
                .map_err(CliError::other)?;
            steps += 1;
        }
    }
    let text =
        io::write_experiences(&vocab, &set, syntax, DataLayout::SasSas).map_err(CliError::other)?;
    write_atomic(&a.output, text)
        .map_err(|e| CliError::other(format!("writing {}: {e}", a.output.display())))?;
    if let Some(s) = &a.symbols_out {
        vocab = rel.vocab().clone();
        let text = io::write_symbols(&vocab, Syntax::LibPrada).map_err(CliError::other)?;
        write_atomic(s, text)
            .map_err(|e| CliError::other(format!("writing {}: {e}", s.display())))?;
    }
    println!(
        "{} experiences from {} episodes written to {}",
        set.len(),
        episodes,
        a.output.display()
    );
    Ok(())
}
