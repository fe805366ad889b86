//! Timed runs of the benchmark workloads ([`crate::workloads`]) without
//! criterion's statistics, for `relkin bench`: each function measures and
//! returns typed, serialisable rows; nothing is asserted and nothing printed.

mod plan;

pub use plan::plan;

use crate::workloads::{WorkloadError, coverage, learn as wl_learn, nn, physics};
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use relkin_agents::Agent;
use relkin_rules::{ScoreParams, learn, score_rules};
use relkin_sim::Simulator;
use serde::Serialize;
use std::time::Instant;

/// The machine the numbers were taken on.
#[derive(Clone, Debug, Serialize)]
pub struct Machine {
    /// Available cores.
    pub cores: usize,
    /// `/proc/loadavg` (1, 5, 15 minutes), where available.
    pub loadavg: Option<Vec<f64>>,
    /// The CPU model, where available.
    pub cpu: Option<String>,
    /// The operating system.
    pub os: &'static str,
    /// The architecture.
    pub arch: &'static str,
}

/// Describe this machine now.
pub fn machine() -> Machine {
    let loadavg = std::fs::read_to_string("/proc/loadavg").ok().and_then(|s| {
        s.split_whitespace()
            .take(3)
            .map(|x| x.parse().ok())
            .collect()
    });
    let cpu = std::fs::read_to_string("/proc/cpuinfo").ok().and_then(|s| {
        s.lines()
            .find(|l| l.starts_with("model name"))
            .and_then(|l| l.split_once(':'))
            .map(|(_, m)| m.trim().to_string())
    });
    Machine {
        cores: std::thread::available_parallelism().map_or(0, |n| n.get()),
        loadavg,
        cpu,
        os: std::env::consts::OS,
        arch: std::env::consts::ARCH,
    }
}

/// The process's user + system CPU time in seconds, from `/proc/self/stat`
/// (clock ticks of 1/100 s, Linux's USER_HZ); `None` where unavailable.
pub fn cpu_seconds() -> Option<f64> {
    let stat = std::fs::read_to_string("/proc/self/stat").ok()?;
    // Fields after the parenthesised command name; utime and stime are
    // fields 14 and 15 of the whole line, i.e. 12 and 13 after it.
    let rest = &stat[stat.rfind(')')? + 1..];
    let fields: Vec<&str> = rest.split_whitespace().collect();
    let utime: f64 = fields.get(11)?.parse().ok()?;
    let stime: f64 = fields.get(12)?.parse().ok()?;
    Some((utime + stime) / 100.0)
}

/// The covering test: ns per (rule, state) test.
#[derive(Clone, Debug, Serialize)]
pub struct CoverageRow {
    /// States in the pool.
    pub states: usize,
    /// Rules (queries).
    pub rules: usize,
    /// Mean facts per state.
    pub mean_facts_per_state: f64,
    /// (rule, state) tests per repetition.
    pub tests: usize,
    /// Tests with a unique solution.
    pub unique: usize,
    /// Repetitions timed.
    pub repetitions: usize,
    /// Seconds to build the workload.
    pub build_seconds: f64,
    /// Mean ns per test.
    pub ns_per_test: f64,
    /// Fastest repetition's ns per test.
    pub ns_per_test_min: f64,
}

/// Time the covering test (`quick`: 1,000 states, 3 repetitions).
pub fn coverage(quick: bool) -> Result<CoverageRow, WorkloadError> {
    let states = if quick { 1000 } else { coverage::STATES };
    let reps = if quick { 3 } else { 10 };
    let t = Instant::now();
    let w = coverage::Workload::build(states, coverage::RULES, coverage::SEED)?;
    let build_seconds = t.elapsed().as_secs_f64();
    let unique = w.run(); // warm-up
    let mut best = f64::INFINITY;
    let mut total = 0.0;
    for _ in 0..reps {
        let t = Instant::now();
        std::hint::black_box(w.run());
        let s = t.elapsed().as_secs_f64();
        best = best.min(s);
        total += s;
    }
    let tests = w.num_tests();
    let per_test = |s: f64| s * 1e9 / tests.max(1) as f64;
    Ok(CoverageRow {
        states: w.pool().len(),
        rules: w.num_rules(),
        mean_facts_per_state: w.mean_facts(),
        tests,
        unique,
        repetitions: reps,
        build_seconds,
        ns_per_test: per_test(total / reps as f64),
        ns_per_test_min: per_test(best),
    })
}

/// Learner sizes of a full run (the criterion bench's, and 800).
pub const LEARN_SIZES: [usize; 5] = [100, 400, 800, 1600, 6400];
/// Learner sizes of a quick run.
pub const LEARN_SIZES_QUICK: [usize; 2] = [100, 400];

/// One learner run on chain data.
#[derive(Clone, Debug, Serialize)]
pub struct LearnRow {
    /// Experiences.
    pub n: usize,
    /// `ts` or `pasula`.
    pub score_kind: &'static str,
    /// Wall seconds.
    pub wall_seconds: f64,
    /// CPU seconds (10 ms resolution), where available.
    pub cpu_seconds: Option<f64>,
    /// Non-default rules learned.
    pub rules: usize,
    /// Search rounds.
    pub rounds: usize,
    /// The learner's own score.
    pub score: f64,
    /// The rules under the task-sensitive score.
    pub ts_score: f64,
    /// The rules under Pasula's score.
    pub pasula_score: f64,
}

/// Time the learner on chain data of each size, both scores.
pub fn learn_rows(quick: bool) -> Result<Vec<LearnRow>, WorkloadError> {
    let sizes: &[usize] = if quick {
        &LEARN_SIZES_QUICK
    } else {
        &LEARN_SIZES
    };
    let world = wl_learn::world();
    let (ts, pasula) = (ScoreParams::paper_ts(), ScoreParams::paper_pasula());
    let mut rows = Vec::new();
    for &n in sizes {
        let data = world.generate(n, 1);
        for (name, score) in wl_learn::scores() {
            let cfg = wl_learn::config(&score);
            let cpu0 = cpu_seconds();
            let t = Instant::now();
            let r = learn(&world.vocab, &data, &cfg).map_err(|e| format!("n={n} {name}: {e}"))?;
            let wall_seconds = t.elapsed().as_secs_f64();
            rows.push(LearnRow {
                n,
                score_kind: name,
                wall_seconds,
                cpu_seconds: cpu0.zip(cpu_seconds()).map(|(a, b)| b - a),
                rules: r.rules.rules.len(),
                rounds: r.rounds,
                score: r.parts.score,
                ts_score: score_rules(&world.vocab, &data, &r.rules, &ts).score,
                pasula_score: score_rules(&world.vocab, &data, &r.rules, &pasula).score,
            });
        }
    }
    Ok(rows)
}

/// Milliseconds per physics action of one case.
#[derive(Clone, Debug, Serialize)]
pub struct PhysicsRow {
    /// The case.
    pub name: &'static str,
    /// Actions timed.
    pub actions: usize,
    /// Mean ms per action.
    pub ms_per_action: f64,
    /// Fastest action in ms.
    pub ms_min: f64,
}

#[cfg(feature = "physics")]
fn physics_row(name: &'static str, times: &[f64]) -> PhysicsRow {
    PhysicsRow {
        name,
        actions: times.len(),
        ms_per_action: times.iter().sum::<f64>() / times.len().max(1) as f64 * 1e3,
        ms_min: times.iter().copied().fold(f64::INFINITY, f64::min) * 1e3,
    }
}

/// Time single actions and random actions in the rapier worlds.
#[cfg(feature = "physics")]
pub fn physics_rows(quick: bool) -> Result<Vec<PhysicsRow>, WorkloadError> {
    use relkin_sim::physics::{PhysicsConfig, PhysicsSim};
    let reps = if quick { 2 } else { 20 };
    let random_steps = if quick { 10 } else { 200 };
    let mut rows = Vec::new();
    for case in physics::cases()? {
        let mut times = Vec::with_capacity(reps);
        for _ in 0..reps {
            let mut sim = PhysicsSim::new(&case.spec, PhysicsConfig::default());
            for a in &case.prefix {
                sim.step(a)?;
            }
            let t = Instant::now();
            std::hint::black_box(sim.step(&case.action)?);
            times.push(t.elapsed().as_secs_f64());
        }
        rows.push(physics_row(case.name, &times));
    }
    for (name, spec) in physics::random_cases()? {
        let mut sim = PhysicsSim::new(&spec, PhysicsConfig::default());
        let legal = sim.legal_actions();
        if legal.is_empty() {
            return Err(format!("{name}: no legal actions").into());
        }
        let mut rng = ChaCha8Rng::seed_from_u64(1);
        let mut times = Vec::with_capacity(random_steps);
        for _ in 0..random_steps {
            if sim.done() {
                sim.reset(&spec);
            }
            let a = legal[rng.random_range(0..legal.len())];
            let t = Instant::now();
            std::hint::black_box(sim.step(&a)?);
            times.push(t.elapsed().as_secs_f64());
        }
        rows.push(physics_row(name, &times));
    }
    Ok(rows)
}

/// The NN agent's greedy choice with a filled memory.
#[derive(Clone, Debug, Serialize)]
pub struct NnRow {
    /// `chain` or `furniture`.
    pub world: &'static str,
    /// Stored unique experiences.
    pub memory: usize,
    /// Random-policy steps it took to fill the memory.
    pub fill_steps: usize,
    /// Greedy choices timed (each in a fresh state).
    pub choices: usize,
    /// Mean legal actions per choice.
    pub actions_per_choice: f64,
    /// Mean ms per greedy choice.
    pub ms_per_choice: f64,
    /// Subgraph matches per choice.
    pub matches_per_choice: f64,
}

/// Time the NN agent's greedy choices: chain memories of 50–400 unique
/// experiences (`quick`: 50 and 100), and one furniture memory of ≈ 570
/// (the paper's size; `quick`: 100).
pub fn nn_rows(quick: bool) -> Result<Vec<NnRow>, WorkloadError> {
    let chain: &[usize] = if quick {
        &[50, 100]
    } else {
        &[50, 100, 200, 400]
    };
    let furniture: &[usize] = if quick { &[100] } else { &[570] };
    let mut rows = Vec::new();
    for (world, sizes) in [(nn::World::Chain, chain), (nn::World::Furniture, furniture)] {
        for &memory in sizes {
            let mut w = nn::Workload::build(world, memory, if quick { 20 } else { 100 }, 1)?;
            let before = w.agent().stats();
            let t = Instant::now();
            let choices = w.choose_all();
            let secs = t.elapsed().as_secs_f64();
            let after = w.agent().stats();
            rows.push(NnRow {
                world: world.name(),
                memory: w.agent().model_size(),
                fill_steps: w.fill_steps(),
                choices,
                actions_per_choice: w.mean_actions(),
                ms_per_choice: secs * 1e3 / choices.max(1) as f64,
                matches_per_choice: (after.matches - before.matches) as f64 / choices.max(1) as f64,
            });
        }
    }
    Ok(rows)
}
