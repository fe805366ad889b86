//! Test fixtures: hand-made relational kinematic chains (docs/experiments.md §3)
//! with a tiny symbolic transition model (docs/experiments.md §3.3), independent of the
//! simulator.

use super::{Agent, Choice, Transition};
use rand::{Rng, RngExt};
use relkin_engine::{Fact, GroundAtom, ObjectId, Range, State, SymbolId, SymbolKind, Vocabulary};

/// The unary actions.
pub const UNARY: [&str; 6] = [
    "pushUp",
    "pushDown",
    "pushLeft",
    "pushRight",
    "pushForward",
    "pushBackward",
];
/// The binary actions.
pub const BINARY: [&str; 6] = [
    "pushTowards",
    "pullAway",
    "pushPerpendicularForward",
    "pushPerpendicularBackward",
    "rotateClockwise",
    "rotateCounterClockwise",
];
const COLOURS: [&str; 3] = ["yellow", "red", "white"];
const SIZES: [&str; 3] = ["small", "middle", "big"];
const ENDS: [&str; 2] = ["leftMost", "rightMost"];

/// The chain vocabulary in a fixed declaration order (so symbol ids agree
/// between chains built with separate vocabularies).
pub fn vocabulary(pairs: bool) -> Vocabulary {
    let mut v = Vocabulary::new();
    let p = SymbolKind::Primitive;
    let d = SymbolKind::Derived;
    for c in COLOURS.iter().chain(&SIZES) {
        v.declare(c, 1, p, Range::Binary).unwrap();
    }
    v.declare("right", 2, p, Range::Binary).unwrap();
    v.declare("numLeft", 1, d, Range::Integers).unwrap();
    v.declare("numRight", 1, d, Range::Integers).unwrap();
    v.declare("leftMost", 1, d, Range::Binary).unwrap();
    v.declare("rightMost", 1, d, Range::Binary).unwrap();
    for b in ["rigid", "prismatic", "revolute"] {
        v.declare(b, 2, p, Range::Binary).unwrap();
    }
    for b in ["isPrismatic", "isRevolute"] {
        v.declare(b, 1, p, Range::Binary).unwrap();
    }
    for a in UNARY {
        v.declare(a, 1, SymbolKind::Action, Range::Binary).unwrap();
    }
    for a in BINARY {
        v.declare(a, 2, SymbolKind::Action, Range::Binary).unwrap();
    }
    if pairs {
        for name in pair_names() {
            v.declare(&name, 1, d, Range::Binary).unwrap();
        }
    }
    v
}

fn pair_name(a: &str, b: &str) -> String {
    let mut s = a.to_string();
    let mut c = b.chars();
    if let Some(f) = c.next() {
        s.push(f.to_ascii_uppercase());
        s.extend(c);
    }
    s
}

fn pair_names() -> Vec<String> {
    let mut out = Vec::new();
    for e in ENDS {
        for c in COLOURS {
            out.push(pair_name(e, c));
        }
        for s in SIZES {
            out.push(pair_name(e, s));
        }
    }
    for c in COLOURS {
        for s in SIZES {
            out.push(pair_name(c, s));
        }
    }
    out
}

/// A chain of boxes: box 0 is the left end, the revolute joint connects the
/// last two boxes, the prismatic one boxes `k` and `k + 1`.
#[derive(Clone, Debug)]
pub struct Chain {
    /// The vocabulary (owns the object names).
    pub vocab: Vocabulary,
    /// The boxes from left to right.
    pub boxes: Vec<ObjectId>,
    /// Colour per box.
    pub colours: Vec<String>,
    /// Size per box.
    pub sizes: Vec<String>,
    /// The prismatic joint is between boxes `k` and `k + 1`.
    pub k: usize,
    /// The legal actions (unary on every box, binary on adjacent pairs in
    /// both orders).
    pub actions: Vec<GroundAtom>,
    /// Whether the 21 pair conjunctions are in the states.
    pub pairs: bool,
}

impl Chain {
    /// A chain with object ids `base, base + 1, …`; `k` = the yellow box.
    pub fn new(colours: &[&str], sizes: &[&str], base: u32) -> Chain {
        let ids: Vec<u32> = (0..colours.len() as u32).map(|i| base + i).collect();
        Chain::with_ids(colours, sizes, &ids, true)
    }

    /// A chain whose box `i` has object id `ids[i]`.
    pub fn with_ids(colours: &[&str], sizes: &[&str], ids: &[u32], pairs: bool) -> Chain {
        assert_eq!(colours.len(), sizes.len());
        assert_eq!(colours.len(), ids.len());
        let mut vocab = vocabulary(pairs);
        let max = *ids.iter().max().unwrap();
        for j in 0..=max {
            vocab.intern_object(&format!("o{j}"));
        }
        let boxes: Vec<ObjectId> = ids.iter().map(|&i| ObjectId(i)).collect();
        let k = colours
            .iter()
            .position(|&c| c == "yellow")
            .unwrap_or(0)
            .min(colours.len() - 2);
        let mut chain = Chain {
            vocab,
            boxes,
            colours: colours.iter().map(|s| s.to_string()).collect(),
            sizes: sizes.iter().map(|s| s.to_string()).collect(),
            k,
            actions: Vec::new(),
            pairs,
        };
        let n = chain.boxes.len();
        let mut actions = Vec::new();
        for a in UNARY {
            for i in 0..n {
                actions.push(chain.act(a, &[i]));
            }
        }
        for a in BINARY {
            for i in 0..n - 1 {
                actions.push(chain.act(a, &[i, i + 1]));
                actions.push(chain.act(a, &[i + 1, i]));
            }
        }
        chain.actions = actions;
        chain
    }

    /// A random chain of `n` boxes in the default generator (docs/experiments.md §3.1): random
    /// sizes, prismatic joint between a yellow and a red box at a random
    /// position except the last connection, every other box white.
    pub fn random(rng: &mut dyn Rng, n: usize, base: u32) -> Chain {
        let k = rng.random_range(0..n - 2);
        let colours: Vec<&str> = (0..n)
            .map(|i| match i {
                _ if i == k => "yellow",
                _ if i == k + 1 => "red",
                _ => "white",
            })
            .collect();
        let sizes: Vec<&str> = (0..n).map(|_| SIZES[rng.random_range(0..3)]).collect();
        Chain::new(&colours, &sizes, base)
    }

    /// The symbol called `name`.
    pub fn sym(&self, name: &str) -> SymbolId {
        self.vocab
            .lookup(name)
            .unwrap_or_else(|| panic!("no symbol {name}"))
    }

    /// The ground action `name(boxes[args…])`.
    pub fn act(&self, name: &str, args: &[usize]) -> GroundAtom {
        GroundAtom::new(self.sym(name), args.iter().map(|&i| self.boxes[i]))
    }

    /// Index of `a` in [`Chain::actions`].
    pub fn index(&self, a: &GroundAtom) -> usize {
        self.actions.iter().position(|b| b == a).expect("legal")
    }

    /// The facts of the state with the given joints found.
    pub fn facts(&self, revolute: bool, prismatic: bool) -> Vec<Fact> {
        let n = self.boxes.len();
        let b = &self.boxes;
        let mut f = Vec::new();
        #[allow(clippy::needless_range_loop)]
        for i in 0..n {
            f.push(Fact::pred(self.sym(&self.colours[i]), [b[i]]));
            f.push(Fact::pred(self.sym(&self.sizes[i]), [b[i]]));
            f.push(Fact::func(self.sym("numLeft"), [b[i]], i as i64));
            f.push(Fact::func(self.sym("numRight"), [b[i]], (n - 1 - i) as i64));
            let mut unary = vec![self.colours[i].clone(), self.sizes[i].clone()];
            if i == 0 {
                f.push(Fact::pred(self.sym("leftMost"), [b[i]]));
                unary.push("leftMost".into());
            }
            if i == n - 1 {
                f.push(Fact::pred(self.sym("rightMost"), [b[i]]));
                unary.push("rightMost".into());
            }
            if self.pairs {
                for x in 0..unary.len() {
                    for y in 0..unary.len() {
                        let name = pair_name(&unary[x], &unary[y]);
                        if let Some(s) = self.vocab.lookup(&name) {
                            f.push(Fact::pred(s, [b[i]]));
                        }
                    }
                }
            }
        }
        for i in 0..n - 1 {
            f.push(Fact::pred(self.sym("right"), [b[i], b[i + 1]]));
            let joint = if i == n - 2 && revolute {
                "revolute"
            } else if i == self.k && prismatic {
                "prismatic"
            } else {
                "rigid"
            };
            f.push(Fact::pred(self.sym(joint), [b[i], b[i + 1]]));
            f.push(Fact::pred(self.sym(joint), [b[i + 1], b[i]]));
        }
        if revolute {
            f.push(Fact::pred(self.sym("isRevolute"), [b[n - 2]]));
            f.push(Fact::pred(self.sym("isRevolute"), [b[n - 1]]));
        }
        if prismatic {
            f.push(Fact::pred(self.sym("isPrismatic"), [b[self.k]]));
            f.push(Fact::pred(self.sym("isPrismatic"), [b[self.k + 1]]));
        }
        f
    }

    /// The state with the given joints found.
    pub fn state(&self, revolute: bool, prismatic: bool) -> State {
        State::new(self.facts(revolute, prismatic)).unwrap()
    }

    /// The choice context in `state`.
    pub fn choice<'a>(&'a self, state: &'a State, episode: usize, episodes: usize) -> Choice<'a> {
        Choice {
            vocab: &self.vocab,
            state: state.view(),
            actions: &self.actions,
            episode,
            episodes,
        }
    }

    /// Which joints does `a` reveal from `(revolute, prismatic)` found?
    /// Returns the new joint state and the step reward.
    pub fn step(&self, joints: (bool, bool), a: &GroundAtom) -> ((bool, bool), f64) {
        let n = self.boxes.len();
        let name = self.vocab.symbol(a.symbol).name.as_str();
        let first = self.boxes.iter().position(|&o| o == a.args[0]).unwrap();
        let reveals_r = first == n - 1
            && matches!(
                name,
                "pushForward"
                    | "pushBackward"
                    | "pushPerpendicularForward"
                    | "pushPerpendicularBackward"
                    | "rotateClockwise"
                    | "rotateCounterClockwise"
            );
        let reveals_p = joints.0
            && (first == self.k || first == self.k + 1)
            && matches!(name, "pushLeft" | "pushRight" | "pushTowards" | "pullAway");
        let (mut r, mut p) = joints;
        let mut reward = -0.1;
        if reveals_r && !r {
            r = true;
            reward = 1.0;
        } else if reveals_p && !p {
            p = true;
            reward = 1.0;
        }
        ((r, p), reward)
    }
}

/// Run one episode of `agent` on `chain`; returns (episode reward, actions).
pub fn run_episode(
    agent: &mut dyn Agent,
    chain: &Chain,
    episode: usize,
    episodes: usize,
    rng: &mut dyn Rng,
    cap: usize,
) -> (f64, usize) {
    let mut joints = (false, false);
    let mut state = chain.state(false, false);
    let mut total = 0.0;
    let mut t = 0;
    while !(joints.0 && joints.1) && t < cap {
        let i = agent.choose(&chain.choice(&state, episode, episodes), rng);
        let a = &chain.actions[i];
        let (next, reward) = chain.step(joints, a);
        let post = chain.state(next.0, next.1);
        agent
            .learn(&Transition {
                vocab: &chain.vocab,
                pre: state.view(),
                action: a,
                post: post.view(),
                reward,
                episode,
            })
            .expect("the fixture's transitions fit its vocabulary");
        total += reward;
        t += 1;
        joints = next;
        state = post;
    }
    if joints.0 && joints.1 {
        total += 5.0;
    }
    (total / t.max(1) as f64, t)
}
