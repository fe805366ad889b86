//! Generated chain-world transitions as SAS_SAS text, for the loading
//! benchmark and the `load` example: 4-box chains in the symbols `relkin gen
//! --world chain` writes (with their derived predicates).

use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::fmt::Write as _;

/// The symbols (libPRADA).
pub const SYMBOLS: &str = "pushLeft 1 action binary
pushRight 1 action binary
pushForward 1 action binary
pushBackward 1 action binary
right 2 primitive binary
rigid 2 primitive binary
prismatic 2 primitive binary
revolute 2 primitive binary
isPrismatic 1 primitive binary
isRevolute 1 primitive binary
yellow 1 primitive binary
red 1 primitive binary
white 1 primitive binary
small 1 primitive binary
middle 1 primitive binary
big 1 primitive binary
rightTC 2 transclosure binary  <-- + right
numLeft 1 count integers  <-- Num Y  rightTC(Y X)
numRight 1 count integers  <-- Num Y  rightTC(X Y)
leftMost 1 conjunction binary  <-- numLeft(X)=0
rightMost 1 conjunction binary  <-- numRight(X)=0
yellowSmall 1 conjunction binary  <-- yellow(X) small(X)
yellowBig 1 conjunction binary  <-- yellow(X) big(X)
redSmall 1 conjunction binary  <-- red(X) small(X)
redBig 1 conjunction binary  <-- red(X) big(X)
leftMostYellow 1 conjunction binary  <-- leftMost(X) yellow(X)
rightMostRed 1 conjunction binary  <-- rightMost(X) red(X)
";

/// `n` experiences of random exploration: 4-box chains, a revolute joint at
/// the right end found by pushing the last box forward or backward, then a
/// prismatic joint between the yellow and the red box.
pub fn transitions(n: usize, fresh_objects: bool, seed: u64) -> String {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let actions = ["pushLeft", "pushRight", "pushForward", "pushBackward"];
    let mut out = String::new();
    let mut i = 0;
    let mut episode = 0;
    while i < n {
        let base = if fresh_objects { 10 + 4 * episode } else { 10 };
        episode += 1;
        let o: Vec<usize> = (base..base + 4).collect();
        let k = rng.random_range(0..2);
        let sizes: Vec<&str> = (0..4)
            .map(|_| ["small", "middle", "big"][rng.random_range(0..3)])
            .collect();
        let state = |rev: bool, prism: bool| {
            let mut s = String::new();
            for j in 0..3 {
                let joint = if j == 2 && rev {
                    "revolute"
                } else if j == k && prism {
                    "prismatic"
                } else {
                    "rigid"
                };
                let _ = write!(
                    s,
                    "right({} {}) {joint}({} {}) {joint}({} {}) ",
                    o[j],
                    o[j + 1],
                    o[j],
                    o[j + 1],
                    o[j + 1],
                    o[j]
                );
            }
            if rev {
                let _ = write!(s, "isRevolute({}) isRevolute({}) ", o[2], o[3]);
            }
            if prism {
                let _ = write!(s, "isPrismatic({}) isPrismatic({}) ", o[k], o[k + 1]);
            }
            for (j, size) in sizes.iter().enumerate() {
                let colour = ["yellow", "red", "white"][if j == k {
                    0
                } else if j == k + 1 {
                    1
                } else {
                    2
                }];
                let _ = write!(s, "{colour}({}) {size}({}) ", o[j], o[j]);
            }
            s.pop();
            s
        };
        let (mut rev, mut prism) = (false, false);
        while !(rev && prism) && i < n {
            let a = rng.random_range(0..4);
            let x = rng.random_range(0..4);
            let pre = state(rev, prism);
            let mut reward = -0.1;
            if a >= 2 && x == 3 && !rev {
                rev = true;
                reward = 1.0;
            } else if a < 2 && (x == k || x == k + 1) && rev && !prism {
                prism = true;
                reward = 1.0;
            }
            let post = state(rev, prism);
            let _ = write!(
                out,
                "#{i}\n{pre}\n{}({})\n{post}\n{reward}\n\n",
                actions[a], o[x]
            );
            i += 1;
        }
    }
    out
}
