//! Load a transition file and report what loading costs: wall and on-CPU
//! time, MB/s, the states and facts stored, bytes per stored fact, peak
//! memory.
//!
//! `cargo run --release -p relkin-engine --example load -- SYMBOLS DATA`
//!
//! (`relkin gen --world chain --episodes 6700 -o chain.dat --symbols-out
//! symbols.dat` writes ≈ 10⁵ experiences, 46 MB.) Without arguments, loads
//! 10⁴ generated experiences written to a temporary directory.

#[path = "../benches/common/transitions.rs"]
mod transitions;

use relkin_engine::io;
use std::path::PathBuf;
use std::time::Instant;

/// On-CPU nanoseconds of this thread (0 where Linux does not report it).
fn on_cpu() -> u64 {
    std::fs::read_to_string("/proc/thread-self/schedstat")
        .ok()
        .and_then(|s| s.split_whitespace().next()?.parse().ok())
        .unwrap_or(0)
}

/// Peak resident memory of the process in kB (`VmHWM`), where Linux reports it.
fn peak_kb() -> Option<u64> {
    let status = std::fs::read_to_string("/proc/self/status").ok()?;
    let line = status.lines().find(|l| l.starts_with("VmHWM:"))?;
    line.split_whitespace().nth(1)?.parse().ok()
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let mut args: Vec<String> = std::env::args().skip(1).collect();
    let mut generated = None;
    if args.is_empty() {
        let dir = std::env::temp_dir().join(format!("relkin-load-{}", std::process::id()));
        std::fs::create_dir_all(&dir)?;
        let (s, d): (PathBuf, PathBuf) = (dir.join("symbols.dat"), dir.join("data.dat"));
        io::write_atomic(&s, transitions::SYMBOLS)?;
        io::write_atomic(&d, transitions::transitions(10_000, false, 5))?;
        args = vec![s.display().to_string(), d.display().to_string()];
        generated = Some(dir);
    }
    let [symbols, data] = args.as_slice() else {
        return Err("usage: load [SYMBOLS DATA]".into());
    };
    let (wall, cpu) = (Instant::now(), on_cpu());
    let mut vocab = io::load_symbols(symbols.as_ref(), None)?;
    let file = io::load_experiences(data.as_ref(), None, &mut vocab, None)?;
    let (wall, cpu) = (wall.elapsed().as_secs_f64(), (on_cpu() - cpu) as f64 / 1e9);
    let set = &file.experiences;
    let bytes = std::fs::metadata(data)?.len() as f64;
    let pool = set.pool();
    let stored: usize = pool.ids().map(|id| pool.view(id).num_facts()).sum();
    let listed: usize = (0..set.len())
        .map(|i| set.pre(i).num_facts() + set.post(i).num_facts())
        .sum();
    println!(
        "{}: {} experiences, {:.1} MB in {wall:.3} s wall, {cpu:.3} s on-CPU ({:.0} MB/s on-CPU)",
        data,
        set.len(),
        bytes / 1e6,
        bytes / 1e6 / cpu.max(1e-9)
    );
    println!(
        "  {} states stored for {} state references; {stored} facts stored ({:.1} bytes per stored fact), {listed} facts referenced",
        pool.len(),
        2 * set.len(),
        pool.heap_bytes() as f64 / stored.max(1) as f64
    );
    if let Some(kb) = peak_kb() {
        println!(
            "  peak resident memory {:.1} MB ({:.1} bytes per referenced fact)",
            kb as f64 / 1e3,
            kb as f64 * 1e3 / listed.max(1) as f64
        );
    }
    if let Some(dir) = generated {
        std::fs::remove_dir_all(dir)?;
    }
    Ok(())
}
