//! The simulator against pddlgym itself: on pddlgym's own random walks
//! through pddlgym's domains, the same valid actions and the same successor
//! distributions (for these domains pddlgym's enumeration is right: their
//! probabilistic branches change one atom each).

mod common;

use relkin_engine::GroundAtom;
use relkin_pddl::{Domain, Instance, Simulator, State};
use std::collections::{BTreeMap, BTreeSet};
use std::process::Command;

/// Walks with pddlgym (seeded), one JSON record per step.
const SCRIPT: &str = r#"
import json, os, random, sys, warnings
warnings.filterwarnings("ignore")
import numpy as np
import pddlgym
from pddlgym.core import PDDLEnv, get_successor_states
base = os.path.join(os.path.dirname(pddlgym.__file__), "pddl")
def lits(ls):
    return sorted([l.predicate.name] + [v.name for v in l.variables] for l in ls if l.predicate.name != "=")
for name, ops in [("explodingblocks", False), ("tireworld", False), ("river", False),
                  ("blocks", False), ("rearrangement", False), ("hanoi", False), ("ferry", False),
                  ("tsp_operator_actions", True)]:
    env = PDDLEnv(os.path.join(base, name + ".pddl"), os.path.join(base, name),
                  operators_as_actions=ops)
    rng = random.Random(11)
    np.random.seed(11)
    for k in sorted({0, len(env.problems) - 1}):
        env.fix_problem_index(k)
        obs, _ = env.reset()
        for step in range(12):
            acts = sorted([a for a in env.action_space.all_ground_literals(obs, valid_only=False)
                           if env._action_valid_test(obs, a)], key=str)
            if not acts:
                break
            a = rng.choice(acts)
            outs = get_successor_states(obs, a, env.domain, return_probs=True)
            print(json.dumps({"domain": name, "problem": env.problems[k].problem_fname,
                              "state": lits(obs.literals), "valid": lits(acts),
                              "action": lits([a])[0],
                              "outcomes": sorted([[float(p), lits(s.literals)] for s, p in outs.items()])}))
            obs, _, done, _, _ = env.step(a)
            if done:
                break
"#;

fn names(d: &Domain, a: &GroundAtom) -> Vec<String> {
    let mut v = vec![d.vocab.symbol(a.symbol).name.clone()];
    v.extend(a.args.iter().map(|&o| d.vocab.object_name(o).to_string()));
    v
}

fn atom(d: &Domain, names: &[String]) -> GroundAtom {
    GroundAtom::new(
        d.vocab
            .lookup(&names[0])
            .unwrap_or_else(|| panic!("{names:?}")),
        names[1..].iter().map(|n| d.vocab.lookup_object(n).unwrap()),
    )
}

#[test]
fn the_simulator_agrees_with_pddlgym_on_its_own_walks() {
    let Some(dir) = common::pddlgym_dir() else {
        return;
    };
    let py = std::env::var("RELKIN_PYTHON").unwrap();
    let out = Command::new(py).args(["-c", SCRIPT]).output().unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let mut domains: BTreeMap<String, Domain> = BTreeMap::new();
    let mut instances: BTreeMap<String, Instance> = BTreeMap::new();
    let mut checked = 0;
    let mut stochastic = 0;
    for line in String::from_utf8(out.stdout).unwrap().lines() {
        let r: serde_json::Value = serde_json::from_str(line).unwrap();
        let name = r["domain"].as_str().unwrap().to_string();
        let problem = r["problem"].as_str().unwrap().to_string();
        let d = domains
            .entry(name.clone())
            .or_insert_with(|| Domain::load(&dir.join(format!("{name}.pddl"))).unwrap());
        if !instances.contains_key(&problem) {
            let i = Instance::load(d, std::path::Path::new(&problem)).unwrap();
            instances.insert(problem.clone(), i);
        }
        let inst = &instances[&problem];
        let list = |v: &serde_json::Value| -> Vec<Vec<String>> {
            v.as_array()
                .unwrap()
                .iter()
                .map(|x| {
                    x.as_array()
                        .unwrap()
                        .iter()
                        .map(|s| s.as_str().unwrap().to_string())
                        .collect()
                })
                .collect()
        };
        // pddlgym's state plus relkin's static facts (types, guards).
        let declared: BTreeSet<_> = d.ast.predicates.iter().map(|p| p.name.clone()).collect();
        let statics: Vec<GroundAtom> = inst
            .init
            .atoms()
            .iter()
            .filter(|a| !declared.contains(&d.vocab.symbol(a.symbol).name))
            .cloned()
            .collect();
        let with_statics = |ls: &[Vec<String>]| {
            let mut v = statics.clone();
            v.extend(ls.iter().map(|l| atom(d, l)));
            State::new(v)
        };
        let state = with_statics(&list(&r["state"]));
        let sim = Simulator::new(d, inst);
        let valid: BTreeSet<Vec<String>> = list(&r["valid"]).into_iter().collect();
        let mine: BTreeSet<Vec<String>> =
            sim.applicable(&state).iter().map(|a| names(d, a)).collect();
        assert_eq!(mine, valid, "{name} {problem}: valid actions");
        let action: Vec<String> = r["action"]
            .as_array()
            .unwrap()
            .iter()
            .map(|s| s.as_str().unwrap().to_string())
            .collect();
        let a = atom(d, &action);
        let mut theirs: Vec<(f64, State)> = r["outcomes"]
            .as_array()
            .unwrap()
            .iter()
            .map(|o| (o[0].as_f64().unwrap(), with_statics(&list(&o[1]))))
            .collect();
        theirs.sort_by(|x, y| x.1.cmp(&y.1));
        let ours = sim.outcomes(&state, &a).unwrap();
        assert_eq!(ours.len(), theirs.len(), "{name}: {action:?}");
        for ((p, s), (q, t)) in ours.iter().zip(&theirs) {
            assert_eq!(s, t, "{name}: {action:?}");
            assert!((p - q).abs() < 1e-9, "{name}: {action:?}: {p} vs {q}");
        }
        checked += 1;
        stochastic += usize::from(ours.len() > 1);
    }
    eprintln!("{checked} steps of pddlgym's walks agree ({stochastic} with several outcomes)");
    assert!(checked > 80 && stochastic > 5, "{checked} {stochastic}");
}
