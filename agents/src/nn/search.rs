//! The match score: the largest connected common subgraph of a stored
//! experience graph `e` and a query state graph `q`, anchored at the action
//! arguments (docs/experiments.md §6.3, "value").
//!
//! A match is an injective partial map φ from e's nodes to q's nodes with
//! φ(args(a_e)) = args(a) whose domain is connected to the anchors through
//! edges of e that φ preserves (an edge pair is preserved when at least one
//! of its labels, in either direction, is present between the images). Its
//! score is one point per action mark (always preserved), per common graph
//! label, per node label of e present on the image node and per edge label
//! of e present between the images.
//!
//! The search is an exact branch and bound over partial maps. At every
//! search node the *frontier* is the set of unmapped nodes of e with a
//! *candidate*: an unused image, not yet declined for that node, reached
//! from the image of a mapped neighbour through a preserved edge. The node
//! with the fewest candidates is branched on: map it to each candidate (best
//! gain first), or decline all its current candidates (it may still be
//! mapped later to an image that a neighbour mapped later makes reachable).
//! Every connected anchored map is reached exactly once. The bound is the
//! score so far plus, for every unmapped node that can still be mapped, the
//! most labels it shares with any node of q, plus the labels of every edge
//! of e that can still be decided; a node whose neighbours are all mapped
//! and which has no candidate left can never be mapped.

use super::graph::{Graph, common, common_bits};

/// "Unmapped" / "unused".
pub(crate) const NONE: u32 = u32::MAX;

/// Label overlaps of the nodes of a stored graph e with those of a query
/// graph q (independent of the action, so computed once per state and
/// stored experience), borrowed from [`Overlaps`].
#[derive(Clone, Copy, Debug)]
pub(crate) struct Overlap<'a> {
    /// `l[v * q.n + w]` = labels of e's node v present on q's node w.
    pub l: &'a [u16],
    /// `max_l[v]` = the largest `l[v * q.n + w]` over w.
    pub max_l: &'a [u16],
    /// Common graph labels.
    pub global: u32,
    /// `global + Σ max_l + e's edge labels`: with the marks and the exact
    /// anchor overlaps (see [`Overlap::bound`]) an upper bound on any score.
    pub base: u32,
}

impl Overlap<'_> {
    /// An upper bound on the score of e against q anchored at
    /// `e_anchors ↦ q_anchors`.
    pub(crate) fn bound(&self, qn: usize, e_anchors: &[u32], q_anchors: &[u32]) -> u32 {
        let mut b = self.base + e_anchors.len() as u32;
        for (k, (&x, &y)) in e_anchors.iter().zip(q_anchors).enumerate() {
            if e_anchors[..k].contains(&x) {
                continue;
            }
            b = b - self.max_l[x as usize] as u32 + self.l[x as usize * qn + y as usize] as u32;
        }
        b
    }
}

/// An arena of [`Overlap`]s of stored graphs with one query graph.
#[derive(Clone, Debug, Default)]
pub(crate) struct Overlaps {
    l: Vec<u16>,
    max_l: Vec<u16>,
    /// Per overlap: offsets into `l` and `max_l`, their lengths, `global`,
    /// `base`.
    meta: Vec<[u32; 6]>,
}

impl Overlaps {
    /// Compute the overlap of `e` with `q`; returns its index.
    pub(crate) fn push(&mut self, e: &Graph, q: &Graph) -> u32 {
        let (l0, m0) = (self.l.len(), self.max_l.len());
        self.l.resize(l0 + e.n * q.n, 0);
        self.max_l.resize(m0 + e.n, 0);
        let mut sum = 0u32;
        for v in 0..e.n {
            let bv = e.bits(v as u32);
            if bv.iter().all(|&x| x == 0) {
                continue;
            }
            let row = &mut self.l[l0 + v * q.n..l0 + (v + 1) * q.n];
            let mut m = 0;
            for (w, c) in row.iter_mut().enumerate() {
                *c = common_bits(bv, q.bits(w as u32)) as u16;
                m = m.max(*c);
            }
            self.max_l[m0 + v] = m;
            sum += m as u32;
        }
        let global = common(&e.global, &q.global);
        let base = global + sum + e.num_edge_labels() as u32;
        self.meta.push([
            l0 as u32,
            (e.n * q.n) as u32,
            m0 as u32,
            e.n as u32,
            global,
            base,
        ]);
        (self.meta.len() - 1) as u32
    }

    /// Overlap `i`.
    #[inline]
    pub(crate) fn get(&self, i: u32) -> Overlap<'_> {
        let [l0, ln, m0, mn, global, base] = self.meta[i as usize];
        Overlap {
            l: &self.l[l0 as usize..(l0 + ln) as usize],
            max_l: &self.max_l[m0 as usize..(m0 + mn) as usize],
            global,
            base,
        }
    }
}

/// The unordered adjacent node pairs of a graph with their number of edge
/// labels (both directions).
pub(crate) fn edge_pairs(g: &Graph) -> Vec<(u32, u32, u32)> {
    let mut out = Vec::new();
    for v in 0..g.n as u32 {
        for &u in g.nbrs(v) {
            if u > v {
                let c = g.out(v, u).len() + g.out(u, v).len();
                out.push((v, u, c as u32));
            }
        }
    }
    out
}

/// Reusable buffers of the search.
#[derive(Clone, Debug, Default)]
pub(crate) struct Scratch {
    phi: Vec<u32>,
    inv: Vec<u32>,
    tried: Vec<u64>,
    words: usize,
    stamp: Vec<u32>,
    generation: u32,
    alive: Vec<bool>,
    cands: Vec<(u32, u32)>,
    saved: Vec<u64>,
    /// Search nodes visited since the scratch was created (statistics).
    pub nodes: u64,
}

/// One anchored match problem.
pub(crate) struct Problem<'a> {
    /// The stored experience's state graph.
    pub e: &'a Graph,
    /// Its [`edge_pairs`].
    pub pairs: &'a [(u32, u32, u32)],
    /// The query state graph.
    pub q: &'a Graph,
    /// Their [`Overlap`].
    pub ov: Overlap<'a>,
    /// The nodes of e of the stored action's arguments.
    pub e_anchors: &'a [u32],
    /// The nodes of q of the query action's arguments.
    pub q_anchors: &'a [u32],
}

/// The best score of `p` if it is at least `threshold`, else `None` (the
/// search stops as soon as it is clear that `threshold` cannot be reached).
/// `None` also when the anchors are inconsistent (an argument repeated in
/// one action and not in the other).
pub(crate) fn best_score(p: &Problem<'_>, threshold: u32, s: &mut Scratch) -> Option<u32> {
    let (ne, nq) = (p.e.n, p.q.n);
    s.phi.clear();
    s.phi.resize(ne, NONE);
    s.inv.clear();
    s.inv.resize(nq, NONE);
    s.words = nq.div_ceil(64).max(1);
    s.tried.clear();
    s.tried.resize(ne * s.words, 0);
    if s.stamp.len() < nq {
        s.stamp.resize(nq, 0);
    }
    s.alive.clear();
    s.alive.resize(ne, false);
    s.cands.clear();
    s.saved.clear();
    if p.e_anchors.len() != p.q_anchors.len() {
        return None;
    }
    let mut score = p.e_anchors.len() as u32 + p.ov.global;
    for (&x, &y) in p.e_anchors.iter().zip(p.q_anchors) {
        let (xi, yi) = (x as usize, y as usize);
        if s.phi[xi] == NONE && s.inv[yi] == NONE {
            s.phi[xi] = y;
            s.inv[yi] = x;
            score += p.ov.l[xi * nq + yi] as u32;
        } else if s.phi[xi] != y || s.inv[yi] != x {
            return None;
        }
    }
    let mut mapped: Vec<u32> = p.e_anchors.to_vec();
    mapped.sort_unstable();
    mapped.dedup();
    for (i, &x1) in mapped.iter().enumerate() {
        for &x2 in &mapped[i + 1..] {
            let (y1, y2) = (s.phi[x1 as usize], s.phi[x2 as usize]);
            score += common(p.e.out(x1, x2), p.q.out(y1, y2));
            score += common(p.e.out(x2, x1), p.q.out(y2, y1));
        }
    }
    let perfect = p.ov.bound(nq, p.e_anchors, p.q_anchors);
    if perfect < threshold {
        return None;
    }
    let mut search = Search {
        p,
        s,
        best: score,
        threshold,
        perfect,
    };
    search.rec(score);
    let best = search.best;
    (best >= threshold).then_some(best)
}

struct Search<'p, 'a> {
    p: &'p Problem<'a>,
    s: &'p mut Scratch,
    best: u32,
    threshold: u32,
    perfect: u32,
}

impl Search<'_, '_> {
    #[inline]
    fn tried(&self, v: u32, w: u32) -> bool {
        let i = v as usize * self.s.words + (w as usize >> 6);
        self.s.tried[i] >> (w & 63) & 1 == 1
    }

    /// Collect (or only count, with `push = false`) the candidates of v.
    /// Returns (number of candidates, whether v has an unmapped neighbour).
    fn candidates(&mut self, v: u32, push: bool) -> (u32, bool) {
        let (e, q) = (self.p.e, self.p.q);
        self.s.generation = self.s.generation.wrapping_add(1);
        if self.s.generation == 0 {
            self.s.stamp.iter_mut().for_each(|x| *x = 0);
            self.s.generation = 1;
        }
        let g = self.s.generation;
        let mut count = 0;
        let mut unmapped_nbr = false;
        for &u in e.nbrs(v) {
            let x = self.s.phi[u as usize];
            if x == NONE {
                unmapped_nbr = true;
                continue;
            }
            let (evu, euv) = (e.out(v, u), e.out(u, v));
            for &w in q.nbrs(x) {
                if self.s.inv[w as usize] != NONE
                    || self.s.stamp[w as usize] == g
                    || self.tried(v, w)
                {
                    continue;
                }
                if common(evu, q.out(w, x)) + common(euv, q.out(x, w)) > 0 {
                    self.s.stamp[w as usize] = g;
                    count += 1;
                    if push {
                        self.s.cands.push((w, 0));
                    }
                }
            }
        }
        (count, unmapped_nbr)
    }

    /// Score gained by mapping v to w given the current map.
    fn gain(&self, v: u32, w: u32) -> u32 {
        let (e, q) = (self.p.e, self.p.q);
        let mut g = self.p.ov.l[v as usize * q.n + w as usize] as u32;
        for &u in e.nbrs(v) {
            let x = self.s.phi[u as usize];
            if x != NONE {
                g += common(e.out(v, u), q.out(w, x)) + common(e.out(u, v), q.out(x, w));
            }
        }
        g
    }

    /// Returns `true` to stop the whole search (the perfect score is reached).
    fn rec(&mut self, score: u32) -> bool {
        self.s.nodes += 1;
        if score > self.best {
            self.best = score;
            if self.best >= self.perfect {
                return true;
            }
        }
        let ne = self.p.e.n as u32;
        let mut rest = 0u32;
        let (mut pick, mut pick_count) = (NONE, u32::MAX);
        for v in 0..ne {
            if self.s.phi[v as usize] != NONE {
                continue;
            }
            let (count, unmapped_nbr) = self.candidates(v, false);
            let alive = count > 0 || unmapped_nbr;
            self.s.alive[v as usize] = alive;
            if alive {
                rest += self.p.ov.max_l[v as usize] as u32;
            }
            if count > 0 && count < pick_count {
                pick = v;
                pick_count = count;
            }
        }
        for &(v, u, c) in self.p.pairs {
            let (mv, mu) = (
                self.s.phi[v as usize] != NONE,
                self.s.phi[u as usize] != NONE,
            );
            if (mv && mu)
                || (!mv && !self.s.alive[v as usize])
                || (!mu && !self.s.alive[u as usize])
            {
                continue;
            }
            rest += c;
        }
        let ub = score + rest;
        if ub <= self.best || ub < self.threshold || pick == NONE {
            return false;
        }
        let v = pick;
        let base = self.s.cands.len();
        self.candidates(v, true);
        for i in base..self.s.cands.len() {
            let w = self.s.cands[i].0;
            self.s.cands[i].1 = self.gain(v, w);
        }
        self.s.cands[base..].sort_unstable_by(|a, b| b.1.cmp(&a.1).then(a.0.cmp(&b.0)));
        let end = self.s.cands.len();
        for i in base..end {
            let (w, g) = self.s.cands[i];
            self.s.phi[v as usize] = w;
            self.s.inv[w as usize] = v;
            let stop = self.rec(score + g);
            self.s.phi[v as usize] = NONE;
            self.s.inv[w as usize] = NONE;
            if stop {
                self.s.cands.truncate(base);
                return true;
            }
        }
        // Decline every current candidate of v.
        let row = v as usize * self.s.words;
        let words = self.s.words;
        let s = &mut *self.s;
        s.saved.extend_from_slice(&s.tried[row..row + words]);
        for i in base..end {
            let w = self.s.cands[i].0 as usize;
            self.s.tried[row + (w >> 6)] |= 1 << (w & 63);
        }
        let stop = self.rec(score);
        let at = self.s.saved.len() - words;
        self.s.tried[row..row + words].copy_from_slice(&self.s.saved[at..]);
        self.s.saved.truncate(at);
        self.s.cands.truncate(base);
        stop
    }
}
