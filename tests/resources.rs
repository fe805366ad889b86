//! Resource bounds: a 200 MB transitions file and a rules file with 10⁵
//! rules load (or fail with a clear one-line error), and the loading
//! process's peak memory (VmHWM, polled from /proc) stays below 5× the
//! input size. The inputs are generated in a temporary directory.
//!
//! The transitions are what random exploration writes (each post-state the
//! next pre-state, one joint changed per action) over primitive symbols
//! only: every state is stored with its indexes (and its derived facts,
//! which a vocabulary with derived symbols adds), about 1.6 kB for a
//! 300-byte state line, so data whose pre- and post-states are unrelated
//! and vocabularies with many derived symbols take more than 5× their text.
//! The rules are the terse libPRADA form (about 120 bytes a rule, the
//! hardest case for the bound) and the same rules in native syntax.
//!
//! The 200 MB test runs in release builds only (`cargo test --release`, as
//! CI runs the tests): a debug build parses about ten times slower.

use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::io::Write as _;
use std::time::Instant;

mod support;
use support::{Scratch, chain_rules, run_measured};

/// A chain-world vocabulary without derived symbols (derivation would
/// dominate the time; the limit is on memory).
const SYMBOLS: &str = "\
pushLeft 1 action binary
pushRight 1 action binary
pushTowards 2 action binary
right 2 primitive binary
rigid 2 primitive binary
revolute 2 primitive binary
yellow 1 primitive binary
red 1 primitive binary
big 1 primitive binary
size 1 primitive integers
";

/// Write SAS_SAS blocks until `bytes` are written, as random exploration
/// writes them: episodes of a chain of 8 of the boxes 10..59, each action
/// turning one rigid joint revolute (or back), the post-state the next
/// pre-state; a new chain every 20 actions. Returns the number of
/// experiences.
fn write_transitions(path: &std::path::Path, bytes: u64) -> usize {
    let mut rng = ChaCha8Rng::seed_from_u64(200);
    let mut f = std::io::BufWriter::new(std::fs::File::create(path).unwrap());
    let chain = |rng: &mut ChaCha8Rng| -> Vec<String> {
        let base = rng.random_range(10..50u32);
        let mut s = Vec::new();
        for k in 0..8u32 {
            let (a, b) = (base + k, base + k + 1);
            s.push(format!("right({a} {b})"));
            s.push(format!("rigid({a} {b})"));
            s.push(format!(
                "{}({a})",
                ["yellow", "red", "big"][rng.random_range(0..3)]
            ));
            s.push(format!("size({a})={}", rng.random_range(1..5)));
        }
        s
    };
    let (mut written, mut n) = (0u64, 0usize);
    let mut state = chain(&mut rng);
    while written < bytes {
        if n % 20 == 0 {
            state = chain(&mut rng);
        }
        let pre = state.join(" ");
        let k = 4 * rng.random_range(0..8usize) + 1;
        let joint = state[k].clone();
        state[k] = match joint.strip_prefix("rigid") {
            Some(args) => format!("revolute{args}"),
            None => format!("rigid{}", joint.trim_start_matches("revolute")),
        };
        let post = state.join(" ");
        let a = 10 + rng.random_range(0..40);
        let block = format!(
            "#{n}\n{pre}\npushRight({a})\n{post}\n{}\n\n",
            rng.random_range(-10..10) as f64 / 10.0
        );
        f.write_all(block.as_bytes()).unwrap();
        written += block.len() as u64;
        n += 1;
    }
    f.flush().unwrap();
    n
}

/// Load `file` with `relkin check`, report time and peak memory, and check
/// the bound: loaded, or a one-line error; peak below 5× the file size.
fn check_load(name: &str, args: &[&str], file: &str) {
    let size = std::fs::metadata(file).unwrap().len();
    let t = Instant::now();
    let (status, stderr, peak) = run_measured(args);
    let secs = t.elapsed().as_secs_f64();
    let stderr = String::from_utf8_lossy(&stderr);
    eprintln!(
        "{name}: {:.1} MB in {secs:.1} s, peak RSS {} MB ({}), exit {status}; load {}",
        size as f64 / 1e6,
        peak.map_or("?".into(), |p| format!("{:.0}", p as f64 / 1e6)),
        peak.map_or("?".into(), |p| format!(
            "{:.2}x the input",
            p as f64 / size as f64
        )),
        std::fs::read_to_string("/proc/loadavg")
            .unwrap_or_default()
            .trim()
    );
    match status.code() {
        Some(0) => {}
        Some(2) => assert_eq!(
            stderr.trim_end().lines().count(),
            1,
            "{name}: not one clear line: {stderr}"
        ),
        c => panic!("{name}: exit {c:?}: {stderr}"),
    }
    if let Some(p) = peak {
        assert!(
            p < 5 * size,
            "{name}: peak memory {p} bytes, more than 5x the input ({size} bytes)"
        );
    }
}

#[test]
#[cfg_attr(debug_assertions, ignore = "200 MB: release builds only")]
fn a_200_mb_transitions_file_loads_within_5x_its_size() {
    let d = Scratch::new("res-200mb");
    let (syms, data) = (d.path("symbols.dat"), d.path("data.dat"));
    std::fs::write(&syms, SYMBOLS).unwrap();
    let n = write_transitions(std::path::Path::new(&data), 200_000_000);
    eprintln!("{n} experiences");
    check_load(
        "200 MB transitions",
        &["check", "--symbols", &syms, &data],
        &data,
    );
}

#[test]
fn a_rules_file_with_100_000_rules_loads_within_5x_its_size() {
    let d = Scratch::new("res-rules");
    let syms = d.path("symbols.dat");
    std::fs::write(
        &syms,
        "pushLeft 1 action binary\npushRight 1 action binary\npushUp 1 action binary\n\
         pushDown 1 action binary\nright 2 primitive binary\nrigid 2 primitive binary\n\
         prismatic 2 primitive binary\nrevolute 2 primitive binary\nyellow 1 primitive binary\n\
         red 1 primitive binary\nwhite 1 primitive binary\nsmall 1 primitive binary\n\
         middle 1 primitive binary\nbig 1 primitive binary\n",
    )
    .unwrap();
    let rules = d.path("rules.dat");
    std::fs::write(&rules, chain_rules(100_000)).unwrap();
    check_load(
        "100 000 rules (libPRADA)",
        &["check", "--symbols", &syms, &rules],
        &rules,
    );
    // The same rules in the native syntax.
    let native = d.path("rules.rk");
    support::run_ok(&[
        "convert",
        &rules,
        "--symbols",
        &syms,
        "--to",
        "native",
        "-o",
        &native,
    ]);
    check_load("100 000 rules (native)", &["check", &native], &native);
}
