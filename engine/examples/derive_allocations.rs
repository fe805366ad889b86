//! Heap allocations and on-CPU time per derivation and per indexed state on
//! the 10-box chain world of the benchmarks (the measurement behind
//! "Memory: why the StatePool arena, not bumpalo" in docs/architecture.md).
//!
//! `cargo run --release -p relkin-engine --example derive_allocations [passes]`
//!
//! Counts every `alloc`/`realloc` through a counting global allocator; the
//! time is the thread's on-CPU time (`/proc/thread-self/schedstat`, Linux),
//! which a loaded machine disturbs less than wall-clock time.

#[path = "../benches/common/mod.rs"]
mod common;

use common::{BOXES, STATES, push_experiences, world};
use relkin_engine::{ExperienceSet, StatePool};
use std::alloc::{GlobalAlloc, Layout, System};
use std::sync::atomic::{AtomicUsize, Ordering::Relaxed};

/// The system allocator, counting allocations and allocated bytes.
struct Counting;

static CALLS: AtomicUsize = AtomicUsize::new(0);
static BYTES: AtomicUsize = AtomicUsize::new(0);

// SAFETY: forwards every call to the system allocator unchanged.
unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, l: Layout) -> *mut u8 {
        CALLS.fetch_add(1, Relaxed);
        BYTES.fetch_add(l.size(), Relaxed);
        // SAFETY: same contract as the caller's.
        unsafe { System.alloc(l) }
    }
    unsafe fn dealloc(&self, p: *mut u8, l: Layout) {
        // SAFETY: same contract as the caller's.
        unsafe { System.dealloc(p, l) }
    }
    unsafe fn realloc(&self, p: *mut u8, l: Layout, n: usize) -> *mut u8 {
        CALLS.fetch_add(1, Relaxed);
        BYTES.fetch_add(n, Relaxed);
        // SAFETY: same contract as the caller's.
        unsafe { System.realloc(p, l, n) }
    }
}

#[global_allocator]
static ALLOCATOR: Counting = Counting;

/// On-CPU nanoseconds of this thread (0 where Linux does not report it).
fn on_cpu() -> u64 {
    std::fs::read_to_string("/proc/thread-self/schedstat")
        .ok()
        .and_then(|s| s.split_whitespace().next()?.parse().ok())
        .unwrap_or(0)
}

/// Run `f` and report allocations, bytes and on-CPU time per item.
fn measure(what: &str, items: usize, f: impl FnOnce()) {
    let (c0, b0, t0) = (CALLS.load(Relaxed), BYTES.load(Relaxed), on_cpu());
    f();
    let (c, b, t) = (
        CALLS.load(Relaxed) - c0,
        BYTES.load(Relaxed) - b0,
        on_cpu() - t0,
    );
    let k = items as f64;
    println!(
        "{what}: {:.2} allocations, {:.0} bytes allocated, {:.2} µs on-CPU per item",
        c as f64 / k,
        b as f64 / k,
        t as f64 / k / 1e3
    );
}

fn main() {
    let passes: usize = std::env::args()
        .nth(1)
        .and_then(|a| a.parse().ok())
        .unwrap_or(20);
    let w = world();
    println!("chain world, {BOXES} boxes, {passes} passes over {STATES} states");
    let n = passes * w.states.len();
    measure("derive (input clone included)", n, || {
        for _ in 0..passes {
            for s in &w.states {
                std::hint::black_box(w.deriver.derive(&w.voc, s.clone()).expect("derivation"));
            }
        }
    });
    let mut pool = StatePool::new();
    measure("StatePool::push_sorted (growth included)", n, || {
        for _ in 0..passes {
            for s in &w.derived {
                pool.push_sorted(s).expect("state");
            }
        }
    });
    println!(
        "  {} bytes of pool per state of {} facts",
        pool.heap_bytes() / pool.len(),
        w.derived.iter().map(Vec::len).sum::<usize>() / w.derived.len()
    );
    let mut set = ExperienceSet::new();
    measure("ExperienceSet::push", n, || {
        for _ in 0..passes {
            push_experiences(&w, &mut set);
        }
    });
}
