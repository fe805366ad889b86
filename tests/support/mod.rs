//! Shared by the process-level tests (fault_kill, determinism, budgets,
//! resources): running the built `relkin` binary, scratch directories, and
//! generated inputs. Each test crate uses a part of it.
#![allow(dead_code)]

use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};
use std::time::{Duration, Instant};

/// The relkin binary of this build.
pub fn relkin() -> Command {
    let mut c = Command::new(env!("CARGO_BIN_EXE_relkin"));
    c.stdin(Stdio::null());
    c
}

/// Run relkin to completion; panics (with its stderr) unless it succeeds.
pub fn run_ok(args: &[&str]) -> Output {
    let out = relkin().args(args).output().expect("run relkin");
    assert!(
        out.status.success(),
        "relkin {}: {}\n{}",
        args.join(" "),
        out.status,
        String::from_utf8_lossy(&out.stderr)
    );
    out
}

/// Like [`run_ok`], also returning the wall time.
pub fn run_timed(args: &[&str]) -> (Output, Duration) {
    let t = Instant::now();
    let out = run_ok(args);
    (out, t.elapsed())
}

/// A scratch directory, removed when dropped.
pub struct Scratch(pub PathBuf);

impl Scratch {
    /// A new empty directory named after the test.
    pub fn new(name: &str) -> Scratch {
        let d = std::env::temp_dir().join(format!("relkin-{name}-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&d);
        std::fs::create_dir_all(&d).unwrap();
        Scratch(d)
    }
    /// A path in it, as a string.
    pub fn path(&self, file: &str) -> String {
        self.0.join(file).to_str().unwrap().to_string()
    }
}

impl Drop for Scratch {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.0);
    }
}

/// Random-exploration data of the chain world (`relkin gen`): writes
/// `data.dat` and `symbols.dat` into `dir`; returns their paths.
pub fn chain_data(dir: &Scratch, episodes: usize, seed: u64) -> (String, String) {
    let (data, syms) = (dir.path("data.dat"), dir.path("symbols.dat"));
    run_ok(&[
        "gen",
        "--world",
        "chain",
        "--episodes",
        &episodes.to_string(),
        "--seed",
        &seed.to_string(),
        "-o",
        &data,
        "--symbols-out",
        &syms,
    ]);
    (data, syms)
}

/// A libPRADA rules file with `n` rules over the symbols of `relkin gen
/// --world chain` (see [`chain_data`]): contexts over its primitives.
pub fn chain_rules(n: usize) -> String {
    let actions = ["pushLeft", "pushRight", "pushUp", "pushDown"];
    let preds = ["right", "rigid", "prismatic", "revolute"];
    let colors = ["yellow", "red", "white", "small", "middle", "big"];
    let vars = ["Y", "Z", "V", "W", "U"];
    let mut out = String::with_capacity(n * 120 + 100);
    out.push_str(&format!("#rules = {}\n", n + 1));
    out.push_str(
        "ACTION:\n  default()\nCONTEXT:\n  --\nOUTCOMES:\n  0.5 <no-change>\n  0.5 <noise>\n\n",
    );
    for i in 0..n {
        let a = actions[i % 4];
        let p = preds[(i / 4) % 4];
        let c = colors[(i / 16) % 6];
        let neg = if (i / 96) % 2 == 0 { "" } else { "-" };
        let v = vars[(i / 192) % 5];
        out.push_str(&format!(
            "ACTION:\n  {a}(X)\nCONTEXT:\n  {p}(X {v}) {neg}{c}({v})\nOUTCOMES:\n  0.7 -{p}(X {v})\n  0.2 <no-change>\n  0.1 <noise>\n\n"
        ));
    }
    out
}

/// An output file with its timing fields masked, so that two runs that
/// differ only in how long they took compare equal: the `learn_seconds`
/// column of CSV files, keys ending in `seconds` in JSON files, and in
/// Markdown reports the `N s)` of section titles and the `learning s`
/// column. Anything that does not parse stays as it is (a truncated file
/// never equals a complete one).
pub fn comparable(path: &Path, bytes: &[u8]) -> Vec<u8> {
    let Ok(text) = std::str::from_utf8(bytes) else {
        return bytes.to_vec();
    };
    match path.extension().and_then(|e| e.to_str()) {
        Some("csv") => {
            let mut lines = text.split_inclusive('\n');
            let Some(header) = lines.next() else {
                return bytes.to_vec();
            };
            let Some(col) = header
                .trim_end()
                .split(',')
                .position(|c| c == "learn_seconds")
            else {
                return bytes.to_vec();
            };
            std::iter::once(header)
                .chain(lines)
                .map(|l| {
                    let mut cells: Vec<&str> = l.split(',').collect();
                    if col < cells.len() {
                        cells[col] = "#";
                    }
                    cells.join(",")
                })
                .collect::<String>()
                .into_bytes()
        }
        Some("json") => match serde_json::from_str::<serde_json::Value>(text) {
            Ok(mut v) => {
                fn strip(v: &mut serde_json::Value) {
                    match v {
                        serde_json::Value::Object(m) => {
                            m.retain(|k, _| !k.ends_with("seconds"));
                            m.values_mut().for_each(strip);
                        }
                        serde_json::Value::Array(a) => a.iter_mut().for_each(strip),
                        _ => {}
                    }
                }
                strip(&mut v);
                v.to_string().into_bytes()
            }
            Err(_) => bytes.to_vec(),
        },
        Some("md") => {
            let mut out = String::new();
            let mut mask_last = false;
            for l in text.split_inclusive('\n') {
                let t = l.trim_end();
                if t.starts_with('|') && t.ends_with("learning s |") {
                    mask_last = true;
                } else if !t.starts_with('|') {
                    mask_last = false;
                }
                let l = if mask_last && t.starts_with("| ") {
                    let cut = t[..t.len() - 1].rfind('|').unwrap_or(0);
                    format!("{}| # |\n", &t[..cut])
                } else {
                    mask_title_seconds(l)
                };
                out.push_str(&l);
            }
            out.into_bytes()
        }
        _ => bytes.to_vec(),
    }
}

/// `…, 12 s)` → `…, # s)`.
fn mask_title_seconds(l: &str) -> String {
    match l.find(" s)") {
        Some(end) => {
            let start = l[..end].rfind(", ").map_or(end, |i| i + 2);
            if l[start..end].bytes().all(|b| b.is_ascii_digit()) {
                format!("{}#{}", &l[..start], &l[end..])
            } else {
                l.to_string()
            }
        }
        None => l.to_string(),
    }
}

/// Files under `dir` (recursively), as paths relative to it, sorted.
pub fn files_under(dir: &Path) -> Vec<PathBuf> {
    let mut out = Vec::new();
    let mut stack = vec![dir.to_path_buf()];
    while let Some(d) = stack.pop() {
        let Ok(rd) = std::fs::read_dir(&d) else {
            continue;
        };
        for e in rd.flatten() {
            let p = e.path();
            if p.is_dir() {
                stack.push(p);
            } else {
                out.push(p.strip_prefix(dir).unwrap().to_path_buf());
            }
        }
    }
    out.sort();
    out
}

/// Peak resident memory (VmHWM, bytes) of a running child, polled from
/// `/proc/<pid>/status` every few milliseconds until it exits; with its
/// exit status and output. `None` for the peak where `/proc` is missing.
pub fn run_measured(args: &[&str]) -> (std::process::ExitStatus, Vec<u8>, Option<u64>) {
    let mut child = relkin()
        .args(args)
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .expect("spawn relkin");
    // Drain stderr beside the polling, so that a chatty child never blocks.
    let mut pipe = child.stderr.take().unwrap();
    let reader = std::thread::spawn(move || {
        let mut err = Vec::new();
        use std::io::Read as _;
        let _ = pipe.read_to_end(&mut err);
        err
    });
    let status_file = PathBuf::from(format!("/proc/{}/status", child.id()));
    let mut peak: Option<u64> = None;
    let status = loop {
        if let Ok(s) = std::fs::read_to_string(&status_file)
            && let Some(kb) = s
                .lines()
                .find_map(|l| l.strip_prefix("VmHWM:"))
                .and_then(|v| v.trim().trim_end_matches("kB").trim().parse::<u64>().ok())
        {
            peak = Some(peak.unwrap_or(0).max(kb * 1024));
        }
        if let Some(st) = child.try_wait().unwrap() {
            break st;
        }
        std::thread::sleep(Duration::from_millis(2));
    };
    (status, reader.join().unwrap(), peak)
}
