//! PRADA's sequence sampler, without replacement.
//!
//! Sequences are drawn step by step, each action with probability
//! proportional to its weight under the current belief (the ψ of its
//! manipulating rules), as in the reference. The sequences drawn so far form
//! a prefix tree; a subtree all of whose sequences have been drawn is
//! *exhausted* and gets weight 0, so no sequence is scored twice and the
//! sampler stops early once every sequence with positive weight has been
//! scored. The tree also keeps each prefix's action weights, so only the
//! first visit of a prefix pays for weighing every ground action.

use super::frontier::{Belief, Frontier, FrontierValue};
use crate::domain::Step;
use crate::report::{Clock, StopReason};
use rand::{Rng, RngExt};
use relkin_engine::GroundAtom;

/// A choice at a prefix: an action of the grounding (`None`: wait).
struct Child {
    action: Option<u32>,
    weight: f64,
    node: Option<u32>,
    exhausted: bool,
}

struct Node {
    children: Vec<Child>,
    open: usize,
}

/// What sampling found.
pub(crate) struct Found {
    /// The best sequence (full horizon, waits included) and its value.
    pub best: Option<(Vec<Step>, FrontierValue)>,
    /// Sequences scored.
    pub samples: usize,
    /// Budget, time limit, or every sequence scored ([`StopReason::Exhausted`]).
    pub stop: StopReason,
}

/// Sampling parameters.
pub(crate) struct Sampler<'a> {
    /// Sequences to score at most.
    pub samples: usize,
    /// Weight of waiting at `t > 0`.
    pub wait_weight: f64,
    /// The actions allowed at `t = 0` (sorted).
    pub first: &'a [GroundAtom],
    /// Steps per sequence.
    pub horizon: usize,
}

impl Sampler<'_> {
    fn node(&self, f: &Frontier<'_>, bel: &Belief, t: usize, psi: &mut Vec<(u32, f64)>) -> Node {
        let g = f.grounding();
        let mut children = Vec::new();
        for (i, ar) in g.actions.iter().enumerate() {
            if t == 0 && self.first.binary_search(&ar.action).is_err() {
                continue;
            }
            f.psi(&bel.b, ar, psi);
            let w = f.weight(psi);
            if w > 0.0 {
                children.push(Child {
                    action: Some(i as u32),
                    weight: w,
                    node: None,
                    exhausted: false,
                });
            }
        }
        if t > 0 && self.wait_weight > 0.0 {
            children.push(Child {
                action: None,
                weight: self.wait_weight,
                node: None,
                exhausted: false,
            });
        }
        Node {
            open: children.len(),
            children,
        }
    }

    /// Draw and score sequences.
    pub fn run<R: Rng>(&self, f: &mut Frontier<'_>, rng: &mut R, clock: &Clock) -> Found {
        let bel0 = f.initial();
        let mut psi = Vec::new();
        let mut nodes = vec![self.node(f, &bel0, 0, &mut psi)];
        let mut best: Option<(Vec<Step>, FrontierValue)> = None;
        let mut samples = 0;
        let mut stop = StopReason::Budget;
        let mut path: Vec<(u32, usize)> = Vec::with_capacity(self.horizon);
        while samples < self.samples {
            if nodes[0].open == 0 && samples > 0 {
                stop = StopReason::Exhausted;
                break;
            }
            if clock.expired() {
                stop = StopReason::TimeLimit;
                break;
            }
            samples += 1;
            path.clear();
            let mut bel = bel0.clone();
            let mut score = f.start(&bel);
            let mut steps = Vec::with_capacity(self.horizon);
            let mut node = Some(0u32);
            for t in 0..self.horizon {
                let chosen = node.and_then(|n| pick(&nodes[n as usize], rng));
                let step = match (node, chosen) {
                    (Some(n), Some(c)) => {
                        path.push((n, c));
                        let child = &nodes[n as usize].children[c];
                        let step = match child.action {
                            Some(i) => Step::Act(f.grounding().actions[i as usize].action.clone()),
                            None => Step::Noop,
                        };
                        f.psi_of(&bel, &step, &mut psi);
                        f.advance(&mut score, &mut bel, &step, &psi);
                        node = if t + 1 < self.horizon {
                            let next = match nodes[n as usize].children[c].node {
                                Some(k) => k,
                                None => {
                                    let k = nodes.len() as u32;
                                    let fresh = self.node(f, &bel, t + 1, &mut psi);
                                    nodes.push(fresh);
                                    nodes[n as usize].children[c].node = Some(k);
                                    k
                                }
                            };
                            Some(next)
                        } else {
                            None
                        };
                        step
                    }
                    // Nothing has weight: wait to the end.
                    _ => {
                        node = None;
                        f.advance(&mut score, &mut bel, &Step::Noop, &[]);
                        Step::Noop
                    }
                };
                steps.push(step);
            }
            exhaust(&mut nodes, &path);
            let v = f.finish(&score);
            if best.as_ref().is_none_or(|(_, b)| v.value > b.value + 1e-12) {
                best = Some((steps, v));
            }
        }
        if samples >= self.samples && nodes[0].open == 0 {
            stop = StopReason::Exhausted;
        }
        Found {
            best,
            samples,
            stop,
        }
    }
}

/// A non-exhausted child, by weight.
fn pick<R: Rng>(n: &Node, rng: &mut R) -> Option<usize> {
    let total: f64 = n
        .children
        .iter()
        .filter(|c| !c.exhausted)
        .map(|c| c.weight)
        .sum();
    if total <= 0.0 {
        return None;
    }
    let mut x = rng.random::<f64>() * total;
    let mut last = None;
    for (i, c) in n.children.iter().enumerate() {
        if c.exhausted {
            continue;
        }
        last = Some(i);
        x -= c.weight;
        if x < 0.0 {
            return Some(i);
        }
    }
    last
}

/// Mark the sequence of `path` drawn: its last choice is exhausted, and
/// every prefix whose choices all are.
fn exhaust(nodes: &mut [Node], path: &[(u32, usize)]) {
    for &(n, c) in path.iter().rev() {
        let done = match nodes[n as usize].children[c].node {
            None => true,
            Some(k) => nodes[k as usize].open == 0,
        };
        let child = &mut nodes[n as usize].children[c];
        if !done || child.exhausted {
            return;
        }
        child.exhausted = true;
        nodes[n as usize].open -= 1;
        if nodes[n as usize].open > 0 {
            return;
        }
    }
}
