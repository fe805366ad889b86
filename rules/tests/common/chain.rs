//! A seeded chain-world experience generator (experiments.md §2), for tests
//! and benchmarks only: 4 boxes in a row, a revolute joint between the last
//! two (revealed by push_forward/push_backward on the right end box), a
//! prismatic joint between a yellow and a red neighbour (revealed by
//! push_left/push_right on either of them, locked until the revolute joint
//! has been found); rewards +1 per new joint, −0.1 otherwise; random
//! exploration over the 24 unary push actions; a new chain when both joints
//! are found.

use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use relkin_engine::{
    Definition, Deriver, ExperienceSet, Fact, GroundAtom, Literal, ObjectId, Quantifier, Range,
    SymbolId, SymbolKind, Term, Value, VarId, Vocabulary,
};

/// Symbols of the chain world.
pub struct Chain {
    pub vocab: Vocabulary,
    pub actions: [SymbolId; 6],
    rig: SymbolId,
    rev: SymbolId,
    prism: SymbolId,
    colours: [SymbolId; 3],
    sizes: [SymbolId; 3],
    right: SymbolId,
    is_rev: Option<SymbolId>,
    is_prism: Option<SymbolId>,
    boxes: Vec<ObjectId>,
}

const N: usize = 4;

impl Chain {
    /// The vocabulary (formats.md's chain example; with `markers`, also the
    /// unary isRevolute/isPrismatic literals).
    pub fn new(markers: bool) -> Chain {
        let mut v = Vocabulary::new();
        let act = |v: &mut Vocabulary, n: &str| {
            v.declare(n, 1, SymbolKind::Action, Range::Binary).unwrap()
        };
        let actions = [
            act(&mut v, "push_left"),
            act(&mut v, "push_right"),
            act(&mut v, "push_forward"),
            act(&mut v, "push_backward"),
            act(&mut v, "push_up"),
            act(&mut v, "push_down"),
        ];
        let p = |v: &mut Vocabulary, n: &str, a: u32| {
            v.declare(n, a, SymbolKind::Primitive, Range::Binary)
                .unwrap()
        };
        let rig = p(&mut v, "rig", 2);
        let rev = p(&mut v, "rev", 2);
        let prism = p(&mut v, "prism", 2);
        let colours = [
            p(&mut v, "yellow", 1),
            p(&mut v, "red", 1),
            p(&mut v, "white", 1),
        ];
        let sizes = [
            p(&mut v, "small", 1),
            p(&mut v, "middle", 1),
            p(&mut v, "big", 1),
        ];
        let right = p(&mut v, "right", 2);
        let (is_rev, is_prism) = if markers {
            (
                Some(p(&mut v, "isRevolute", 1)),
                Some(p(&mut v, "isPrismatic", 1)),
            )
        } else {
            (None, None)
        };
        let tc = v
            .declare("rightTC", 2, SymbolKind::Derived, Range::Binary)
            .unwrap();
        v.set_definition(tc, Definition::TransClosure { base: right });
        let var = |i: u32| Term::var(VarId(i));
        let num_left = v
            .declare("numLeft", 1, SymbolKind::Derived, Range::Integers)
            .unwrap();
        v.set_definition(
            num_left,
            Definition::Count {
                body: Literal::pos(relkin_engine::Atom::new(tc, [var(1), var(0)])),
            },
        );
        let num_right = v
            .declare("numRight", 1, SymbolKind::Derived, Range::Integers)
            .unwrap();
        v.set_definition(
            num_right,
            Definition::Count {
                body: Literal::pos(relkin_engine::Atom::new(tc, [var(0), var(1)])),
            },
        );
        for (name, f) in [("leftMost", num_left), ("rightMost", num_right)] {
            let s = v
                .declare(name, 1, SymbolKind::Derived, Range::Binary)
                .unwrap();
            v.set_definition(
                s,
                Definition::Conjunction {
                    quantifier: Quantifier::Exists,
                    body: vec![Literal::Cmp {
                        atom: relkin_engine::Atom::new(f, [var(0)]),
                        cmp: relkin_engine::Cmp::Eq,
                        value: Value(0.0),
                    }],
                },
            );
        }
        let boxes = (0..N)
            .map(|i| v.intern_object(&format!("{}", 31 + i)))
            .collect();
        Chain {
            vocab: v,
            actions,
            rig,
            rev,
            prism,
            colours,
            sizes,
            right,
            is_rev,
            is_prism,
            boxes,
        }
    }

    /// `n` experiences of random exploration with this seed.
    pub fn generate(&self, n: usize, seed: u64) -> ExperienceSet {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let deriver = Deriver::new(&self.vocab).unwrap();
        let mut set = ExperienceSet::new();
        let b = &self.boxes;
        while set.len() < n {
            // A new chain.
            let k = rng.random_range(0..N - 2);
            let sizes: Vec<usize> = (0..N).map(|_| rng.random_range(0..3)).collect();
            let mut static_facts = Vec::new();
            for i in 0..N {
                let c = if i == k {
                    0
                } else if i == k + 1 {
                    1
                } else {
                    2
                };
                static_facts.push(Fact::pred(self.colours[c], [b[i]]));
                static_facts.push(Fact::pred(self.sizes[sizes[i]], [b[i]]));
                if i + 1 < N {
                    static_facts.push(Fact::pred(self.right, [b[i], b[i + 1]]));
                }
            }
            let (mut rev_found, mut prism_found) = (false, false);
            let joints = |rev_found: bool, prism_found: bool| -> Vec<Fact> {
                let mut f = Vec::new();
                for i in 0..N - 1 {
                    let sym = if i == N - 2 && rev_found {
                        self.rev
                    } else if i == k && prism_found {
                        self.prism
                    } else {
                        self.rig
                    };
                    f.push(Fact::pred(sym, [b[i], b[i + 1]]));
                    f.push(Fact::pred(sym, [b[i + 1], b[i]]));
                }
                if rev_found && let Some(s) = self.is_rev {
                    f.push(Fact::pred(s, [b[N - 2]]));
                    f.push(Fact::pred(s, [b[N - 1]]));
                }
                if prism_found && let Some(s) = self.is_prism {
                    f.push(Fact::pred(s, [b[k]]));
                    f.push(Fact::pred(s, [b[k + 1]]));
                }
                f
            };
            while !(rev_found && prism_found) && set.len() < n {
                let a = rng.random_range(0..6);
                let x = rng.random_range(0..N);
                let mut pre = static_facts.clone();
                pre.extend(joints(rev_found, prism_found));
                let mut reward = -0.1;
                match a {
                    2 | 3 if x == N - 1 && !rev_found => {
                        rev_found = true;
                        reward = 1.0;
                    }
                    0 | 1 if (x == k || x == k + 1) && rev_found && !prism_found => {
                        prism_found = true;
                        reward = 1.0;
                    }
                    _ => {}
                }
                let mut post = static_facts.clone();
                post.extend(joints(rev_found, prism_found));
                set.push(
                    &self.vocab,
                    &deriver,
                    pre,
                    GroundAtom::new(self.actions[a], [b[x]]),
                    post,
                    [reward],
                    1.0,
                )
                .unwrap();
            }
        }
        set
    }
}
