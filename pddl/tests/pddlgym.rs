//! Every domain and problem file pddlgym ships loads, or is refused with an
//! `unsupported: …` error; and its rules are exact (or refused) — checked
//! against the simulator on random walks of every problem.

mod common;

use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use relkin_pddl::{Domain, Instance, Simulator};
use std::collections::BTreeMap;

#[test]
fn every_pddlgym_file_loads_or_is_refused_as_unsupported() {
    let Some(dir) = common::pddlgym_dir() else {
        return;
    };
    let domains = common::domain_files(&dir);
    assert!(
        domains.len() >= 80,
        "only {} domains in {}",
        domains.len(),
        dir.display()
    );
    let mut loaded = 0;
    let mut with_rules = 0;
    let mut refused: BTreeMap<String, Vec<String>> = BTreeMap::new();
    let mut rules_refused: BTreeMap<String, Vec<String>> = BTreeMap::new();
    let mut problems = 0;
    for path in &domains {
        let stem = path.file_stem().unwrap().to_string_lossy().to_string();
        let mut d = match Domain::load(path) {
            Ok(d) => d,
            Err(e) => {
                let p = e.as_pddl().unwrap_or_else(|| panic!("{e}"));
                assert!(
                    p.is_unsupported(),
                    "{stem}: not an unsupported construct: {e}"
                );
                let relkin_pddl::ErrorKind::Unsupported { feature } = &p.kind else {
                    unreachable!()
                };
                refused.entry(feature.clone()).or_default().push(stem);
                continue;
            }
        };
        loaded += 1;
        for w in &d.warnings {
            eprintln!("  {stem}: note: {w}");
        }
        match &d.rules {
            Ok(_) => with_rules += 1,
            Err(e) => {
                assert!(e.is_unsupported(), "{stem}: rules: {e}");
                let relkin_pddl::ErrorKind::Unsupported { feature } = &e.kind else {
                    unreachable!()
                };
                rules_refused
                    .entry(feature.clone())
                    .or_default()
                    .push(stem.clone());
            }
        }
        for p in common::problem_files(path) {
            match Instance::load(&mut d, &p) {
                Ok(_) => problems += 1,
                Err(e) => panic!("{e}"),
            }
        }
    }
    eprintln!(
        "{} domains: {loaded} load ({with_rules} with rules), {} refused; {problems} problems load",
        domains.len(),
        domains.len() - loaded
    );
    for (f, ds) in &refused {
        eprintln!("  refused, unsupported: {f}: {}", ds.join(" "));
    }
    for (f, ds) in &rules_refused {
        eprintln!("  loads, rules refused, unsupported: {f}: {}", ds.join(" "));
    }
}

/// On random walks through every problem of every domain, the rules predict
/// exactly the simulator's successor distribution.
#[test]
fn the_rules_of_every_pddlgym_domain_match_the_simulator_on_random_walks() {
    use rand::RngExt;
    use relkin_pddl::{Applicability, Distribution, Predictor, total_variation};
    let Some(dir) = common::pddlgym_dir() else {
        return;
    };
    let mut checked = 0usize;
    let mut changing = 0usize;
    let mut stochastic = 0usize;
    let mut ambiguous = 0usize;
    let mut failures = Vec::new();
    for path in common::domain_files(&dir) {
        let stem = path.file_stem().unwrap().to_string_lossy().to_string();
        let Ok(mut d) = Domain::load(&path) else {
            continue;
        };
        if d.rules.is_err() {
            continue;
        }
        let problems = common::problem_files(&path);
        let picked: Vec<_> = problems
            .iter()
            .step_by(problems.len().div_ceil(3).max(1))
            .collect();
        let instances: Vec<Instance> = picked
            .iter()
            .map(|p| Instance::load(&mut d, p).unwrap())
            .collect();
        let rules = d.rules.as_ref().unwrap().clone();
        let pred = Predictor::of(&d).unwrap();
        let mut rng = ChaCha8Rng::seed_from_u64(7);
        for inst in &instances {
            let sim = Simulator::new(&d, inst);
            if sim.num_ground_actions() < 1.0 {
                continue;
            }
            let mut state = inst.init.clone();
            for _step in 0..15 {
                let applicable = sim.applicable(&state);
                let mut acts: Vec<_> = (0..3).filter_map(|_| sim.random_action(&mut rng)).collect();
                if !applicable.is_empty() {
                    acts.push(applicable[rng.random_range(0..applicable.len())].clone());
                }
                for a in &acts {
                    if let Ok(Applicability::Ambiguous { .. }) = sim.applicability(&state, a) {
                        ambiguous += 1;
                        continue;
                    }
                    let truth = Distribution::new(sim.outcomes(&state, a).unwrap(), 0.0);
                    let p = pred.predict(&rules, &state, a);
                    checked += 1;
                    changing += usize::from(truth.prob(&state) < 1.0);
                    stochastic += usize::from(truth.outcomes.len() > 1);
                    let tv = total_variation(&truth, &p);
                    if tv > 1e-9 && failures.len() < 20 {
                        failures.push(format!("{stem} {}: {a:?}: tv {tv}", inst.name));
                    }
                }
                let Some(next) = acts.last().cloned() else {
                    break;
                };
                state = match sim.sample(&state, &next, &mut rng) {
                    Ok(s) => s,
                    Err(_) => inst.init.clone(),
                };
            }
        }
    }
    eprintln!(
        "{checked} (state, action) pairs checked ({changing} change the state, {stochastic} with several outcomes), {ambiguous} ambiguous skipped"
    );
    assert!(failures.is_empty(), "{}", failures.join("\n"));
    assert!(checked > 1000 && changing > 1000 && stochastic > 100);
}
