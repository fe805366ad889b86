//! Fault tests with real processes: `relkin learn -o`, `convert -o`,
//! `export -o` and `experiment --out`, killed with SIGKILL at random
//! (seeded) moments, at least 50 times each. After every kill each output
//! file is either the previous complete file or the new complete one (byte
//! for byte the output of an uninterrupted run), never truncated or mixed;
//! after a later successful run no temporary file is left beside them.
//!
//! Each command alternates between two argument sets A and B with different
//! outputs (another output syntax, input or seed), so that "previous" and
//! "new" can be told apart (the experiment's timing fields are masked, see
//! `support::comparable`). The kill moments are drawn from the duration of
//! an uninterrupted run: half uniformly over the run, half near its end
//! (85–110 %), where the outputs are written. On a shared machine that
//! duration drifts, so it is re-estimated from every run that ends before
//! its kill.

use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::Stdio;
use std::time::Instant;

mod support;
use support::{Scratch, chain_data, chain_rules, comparable, files_under, relkin, run_timed};

/// Kills per command (of a process still running at the moment of the kill).
const KILLS: usize = 50;

/// The contents of the output files (relative to `root`, timing fields
/// masked), missing ones absent; temporary files are reported separately.
fn snapshot(root: &Path) -> (BTreeMap<PathBuf, Vec<u8>>, Vec<PathBuf>) {
    let mut files = BTreeMap::new();
    let mut temps = Vec::new();
    for rel in files_under(root) {
        let name = rel.file_name().unwrap().to_string_lossy();
        if name.contains(".tmp") {
            temps.push(rel);
        } else {
            let bytes = std::fs::read(root.join(&rel)).unwrap();
            files.insert(rel.clone(), comparable(&rel, &bytes));
        }
    }
    (files, temps)
}

struct Subject<'a> {
    name: &'a str,
    /// The two argument sets.
    args: [Vec<String>; 2],
    /// The directory holding the outputs (and nothing else).
    out_dir: PathBuf,
}

/// The file-by-file check: every output is the previous or the new version.
fn check_files(
    name: &str,
    kill: usize,
    now: &BTreeMap<PathBuf, Vec<u8>>,
    prev: &BTreeMap<PathBuf, Vec<u8>>,
    new: &BTreeMap<PathBuf, Vec<u8>>,
) {
    for (f, bytes) in now {
        let ok = prev.get(f) == Some(bytes) || new.get(f) == Some(bytes);
        assert!(
            ok,
            "{name}, kill {kill}: {} is neither the previous ({:?} bytes) nor the new output ({:?} bytes), but {} bytes",
            f.display(),
            prev.get(f).map(Vec::len),
            new.get(f).map(Vec::len),
            bytes.len()
        );
    }
    for f in prev.keys() {
        assert!(
            now.contains_key(f),
            "{name}, kill {kill}: {} disappeared",
            f.display()
        );
    }
}

fn kill_test(s: &Subject<'_>, seed: u64) {
    let args = |k: usize| -> Vec<&str> { s.args[k].iter().map(String::as_str).collect() };
    // Complete runs: the reference outputs of A and B; B's stay on disk.
    let (_, ta) = run_timed(&args(0));
    let (ref_a, _) = snapshot(&s.out_dir);
    let (_, tb) = run_timed(&args(1));
    let (ref_b, temps) = snapshot(&s.out_dir);
    assert!(temps.is_empty(), "{}: temporary files {temps:?}", s.name);
    assert_ne!(ref_a, ref_b, "{}: A and B must differ", s.name);
    let refs = [ref_a, ref_b];
    let mut duration = ta.max(tb);
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut current = refs[1].clone();
    let mut target = 0;
    let (mut kills, mut completed, mut temp_seen, mut mixed) = (0, 0, 0, 0);
    let start = Instant::now();
    for attempt in 0..KILLS * 10 {
        if kills >= KILLS {
            break;
        }
        let frac = if rng.random_bool(0.5) {
            rng.random_range(0.0..1.0)
        } else {
            rng.random_range(0.85..1.1)
        };
        let delay = duration.mul_f64(frac);
        let spawned = Instant::now();
        let mut child = relkin()
            .args(args(target))
            .stdout(Stdio::null())
            .stderr(Stdio::null())
            .spawn()
            .expect("spawn relkin");
        // Wait for the kill moment in small steps, noting an early end.
        let mut ended = None;
        while spawned.elapsed() < delay {
            if child.try_wait().unwrap().is_some() {
                ended = Some(spawned.elapsed());
                break;
            }
            std::thread::sleep(std::time::Duration::from_millis(1));
        }
        if ended.is_none() && child.try_wait().unwrap().is_none() {
            child.kill().unwrap();
            kills += 1;
        }
        child.wait().unwrap();
        match ended {
            // The run was shorter than thought: move the estimate halfway.
            Some(d) => duration = (duration + d) / 2,
            // Still running after the estimated end: longer than thought.
            None if frac > 1.0 => duration = duration.mul_f64(1.1),
            None => {}
        }
        let (now, temps) = snapshot(&s.out_dir);
        temp_seen += usize::from(!temps.is_empty());
        check_files(s.name, attempt, &now, &current, &refs[target]);
        if now == refs[target] {
            completed += 1;
            target = 1 - target;
        } else if now != current {
            mixed += 1;
        }
        current = now;
    }
    assert!(
        kills >= KILLS,
        "{}: only {kills} kills landed while relkin ran",
        s.name
    );
    // A later successful run leaves the new outputs and no temporary file.
    run_timed(&args(target));
    let (now, temps) = snapshot(&s.out_dir);
    assert_eq!(now, refs[target], "{}: the final run's outputs", s.name);
    assert!(
        temps.is_empty(),
        "{}: temporary files left after a successful run: {temps:?}",
        s.name
    );
    eprintln!(
        "{}: {kills} kills in {:.1} s (an uninterrupted run {:.0} ms, finally estimated {:.0} ms); \
         {completed} runs replaced every output, {mixed} some of them; temporary files seen after \
         {temp_seen} kills",
        s.name,
        start.elapsed().as_secs_f64(),
        ta.max(tb).as_secs_f64() * 1e3,
        duration.as_secs_f64() * 1e3
    );
}

#[test]
fn learn_output_survives_sigkill() {
    let d = Scratch::new("kill-learn");
    let (data, syms) = chain_data(&d, 2, 1);
    let out = Scratch::new("kill-learn-out");
    let rules = out.path("rules.rk");
    let a = |to: &str| -> Vec<String> {
        [
            "learn",
            "--symbols",
            &syms,
            "--data",
            &data,
            "--seed",
            "5",
            "--max-rounds",
            "60",
            "--json",
            "--to",
            to,
            "-o",
            &rules,
        ]
        .map(String::from)
        .to_vec()
    };
    kill_test(
        &Subject {
            name: "learn",
            args: [a("native"), a("libprada")],
            out_dir: out.0.clone(),
        },
        1,
    );
}

#[test]
fn convert_output_survives_sigkill() {
    let d = Scratch::new("kill-convert");
    let (data, syms) = chain_data(&d, 25, 2);
    let out = Scratch::new("kill-convert-out");
    let file = out.path("data.out");
    let a = |to: &str| -> Vec<String> {
        [
            "convert",
            &data,
            "--symbols",
            &syms,
            "--to",
            to,
            "-o",
            &file,
        ]
        .map(String::from)
        .to_vec()
    };
    kill_test(
        &Subject {
            name: "convert",
            args: [a("native"), a("libprada")],
            out_dir: out.0.clone(),
        },
        2,
    );
}

#[test]
fn export_output_survives_sigkill() {
    let d = Scratch::new("kill-export");
    let (_, syms) = chain_data(&d, 1, 3);
    let (ra, rb) = (d.path("a.dat"), d.path("b.dat"));
    std::fs::write(&ra, chain_rules(3000)).unwrap();
    std::fs::write(&rb, chain_rules(2000)).unwrap();
    let out = Scratch::new("kill-export-out");
    let file = out.path("domain.ppddl");
    let a = |rules: &str| -> Vec<String> {
        ["export", "--symbols", &syms, "--ppddl", rules, "-o", &file]
            .map(String::from)
            .to_vec()
    };
    kill_test(
        &Subject {
            name: "export",
            args: [a(&ra), a(&rb)],
            out_dir: out.0.clone(),
        },
        3,
    );
}

#[test]
fn experiment_outputs_survive_sigkill() {
    let out = Scratch::new("kill-experiment-out");
    let dir = out.path("results");
    let a = |seed: &str| -> Vec<String> {
        [
            "experiment",
            "chain",
            "--symbolic",
            "--runs",
            "1",
            "--episodes",
            "2",
            "--restarts",
            "1",
            "--seed",
            seed,
            "--out",
            &dir,
        ]
        .map(String::from)
        .to_vec()
    };
    kill_test(
        &Subject {
            name: "experiment",
            args: [a("1"), a("2")],
            out_dir: out.0.clone(),
        },
        4,
    );
}
