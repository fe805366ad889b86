//! The match score of `search` computed by dynamic programming when both
//! graphs are trees around the anchors — the case of both worlds (a chain is
//! a path, a cupboard a tree through `attached`).
//!
//! Root the stored graph e at its anchors (one node, or two adjacent ones).
//! Every other node v then has a parent p(v) and children, and the part of a
//! connected anchored map below v depends only on the images of v and p(v):
//!
//! f(v, w, x) = L(v, w) + edges(v, p(v) → w, x)
//!              + best matching of the children of v to the neighbours of w
//!                other than x, child c to y worth f(c, y, w),
//!
//! defined when the edge between v and p(v) is preserved (some label of it
//! is present between w and x; otherwise v cannot be mapped to w and its
//! subtree, connected to the anchors only through v, stays unmapped). When q
//! is a forest, the images of different children's subtrees lie in different
//! branches of q, so the map is injective without further bookkeeping and the
//! recursion is exact. f depends on the query state but not on the query
//! action, so its table is shared by every action of the symbol in a state;
//! per action only the matching at the anchors is left.

use super::graph::{Graph, common};
use super::search::{NONE, Overlap};

/// The table entry of a value not computed yet.
pub(crate) const UNKNOWN: i32 = i32::MIN;

/// Largest number of neighbours of a query node the matching handles (its
/// table has 2^m entries).
pub(crate) const MAX_DEGREE: usize = 12;

/// A stored graph rooted at its anchors.
#[derive(Clone, Debug)]
pub(crate) struct Rooting {
    parent: Vec<u32>,
    ch_off: Vec<u32>,
    ch: Vec<u32>,
}

impl Rooting {
    /// Root `e` at `anchors`, if the component of the anchors is a tree and
    /// the anchors are one node or two adjacent ones.
    pub(crate) fn new(e: &Graph, anchors: &[u32]) -> Option<Rooting> {
        let mut roots: Vec<u32> = anchors.to_vec();
        roots.dedup();
        if roots.len() > 2 || roots.is_empty() {
            return None;
        }
        if roots.len() == 2 && (roots[0] == roots[1] || !e.nbrs(roots[0]).contains(&roots[1])) {
            return None;
        }
        let n = e.n;
        let mut parent = vec![NONE; n];
        let mut seen = vec![false; n];
        let mut children: Vec<Vec<u32>> = vec![Vec::new(); n];
        let mut queue: Vec<u32> = roots.clone();
        for &r in &roots {
            seen[r as usize] = true;
        }
        let mut i = 0;
        while i < queue.len() {
            let v = queue[i];
            i += 1;
            for &u in e.nbrs(v) {
                if u == parent[v as usize] || (roots.contains(&v) && roots.contains(&u)) {
                    continue;
                }
                if seen[u as usize] {
                    return None; // a cycle
                }
                seen[u as usize] = true;
                parent[u as usize] = v;
                children[v as usize].push(u);
                queue.push(u);
            }
        }
        let mut ch_off = Vec::with_capacity(n + 1);
        let mut ch = Vec::new();
        for c in children {
            ch_off.push(ch.len() as u32);
            ch.extend(c);
        }
        ch_off.push(ch.len() as u32);
        Some(Rooting { parent, ch_off, ch })
    }

    #[inline]
    fn children(&self, v: u32) -> &[u32] {
        &self.ch[self.ch_off[v as usize] as usize..self.ch_off[v as usize + 1] as usize]
    }
}

/// Can the DP score this problem exactly?
pub(crate) fn applicable(q: &Graph, e_anchors: &[u32], q_anchors: &[u32]) -> bool {
    if !q.forest || q.max_degree > MAX_DEGREE || e_anchors.len() != q_anchors.len() {
        return false;
    }
    match (e_anchors, q_anchors) {
        ([_], [_]) => true,
        ([a1, a2], [b1, b2]) => {
            if a1 == a2 || b1 == b2 {
                a1 == a2 && b1 == b2
            } else {
                q.nbrs(*b1).contains(b2)
            }
        }
        _ => false,
    }
}

/// The size of the table of f for `e` against `q`.
pub(crate) fn table_len(e: &Graph, q: &Graph) -> usize {
    e.n * q.nbr_slots()
}

/// The DP over one stored graph and one query graph.
pub(crate) struct TreeDp<'a> {
    /// The stored graph.
    pub e: &'a Graph,
    /// Its rooting at its anchors.
    pub root: &'a Rooting,
    /// The query graph.
    pub q: &'a Graph,
    /// Their overlaps.
    pub ov: Overlap<'a>,
    /// The table of f (`table_len` entries, [`UNKNOWN`] where not computed).
    pub memo: &'a mut [i32],
    /// Scratch for weights and matchings.
    pub buf: &'a mut Vec<i32>,
}

impl TreeDp<'_> {
    #[inline]
    fn preserved(&self, v: u32, u: u32, w: u32, x: u32) -> u32 {
        common(self.e.out(v, u), self.q.out(w, x)) + common(self.e.out(u, v), self.q.out(x, w))
    }

    /// f(v, w, x), or −1 where v cannot be mapped to w below x.
    fn f(&mut self, v: u32, w: u32, x: u32) -> i32 {
        let slot = self
            .q
            .nbrs(w)
            .binary_search(&x)
            .expect("x is a neighbour of w");
        let key = v as usize * self.q.nbr_slots() + self.q.nbr_offset(w) + slot;
        if self.memo[key] != UNKNOWN {
            return self.memo[key];
        }
        let p = self.root.parent[v as usize];
        let edges = self.preserved(v, p, w, x);
        let value = if edges == 0 {
            -1
        } else {
            self.ov.l[v as usize * self.q.n + w as usize] as i32
                + edges as i32
                + self.matching(v, w, &[x])
        };
        self.memo[key] = value;
        value
    }

    /// The best matching of the children of v (mapped to w) into the
    /// neighbours of w except `excl`.
    fn matching(&mut self, v: u32, w: u32, excl: &[u32]) -> i32 {
        let k = self.root.children(v).len();
        if k == 0 {
            return 0;
        }
        // Layout in buf: m candidates, then k × m weights (−1: not
        // allowed), then the 2^m subset table.
        let start = self.buf.len();
        let q = self.q;
        self.buf.extend(
            q.nbrs(w)
                .iter()
                .filter(|y| !excl.contains(y))
                .map(|&y| y as i32),
        );
        let m = self.buf.len() - start;
        if m == 0 {
            return 0;
        }
        let wts = start + m;
        for ci in 0..k {
            let c = self.root.children(v)[ci];
            for j in 0..m {
                let y = self.buf[start + j] as u32;
                let f = self.f(c, y, w);
                self.buf.push(f);
            }
        }
        // Single child: the best weight.
        if k == 1 {
            let best = self.buf[wts..].iter().copied().max().unwrap_or(-1).max(0);
            self.buf.truncate(start);
            return best;
        }
        // dp over subsets of used candidates, one child after the other.
        let size = 1usize << m;
        let dp0 = self.buf.len();
        self.buf.resize(dp0 + size, -1);
        self.buf[dp0] = 0;
        for ci in 0..k {
            for mask in (0..size).rev() {
                let cur = self.buf[dp0 + mask];
                if cur < 0 {
                    continue;
                }
                for j in 0..m {
                    if mask >> j & 1 == 1 {
                        continue;
                    }
                    let wgt = self.buf[wts + ci * m + j];
                    if wgt < 0 {
                        continue;
                    }
                    let t = dp0 + (mask | 1 << j);
                    if self.buf[t] < cur + wgt {
                        self.buf[t] = cur + wgt;
                    }
                }
            }
        }
        let best = self.buf[dp0..dp0 + size].iter().copied().max().unwrap_or(0);
        self.buf.truncate(start);
        best.max(0)
    }

    /// The exact score anchored at `e_anchors ↦ q_anchors` (see
    /// [`applicable`]).
    pub(crate) fn score(&mut self, e_anchors: &[u32], q_anchors: &[u32]) -> u32 {
        let qn = self.q.n;
        let (a1, b1) = (e_anchors[0], q_anchors[0]);
        let mut s = e_anchors.len() as i32
            + self.ov.global as i32
            + self.ov.l[a1 as usize * qn + b1 as usize] as i32;
        if e_anchors.len() == 2 && e_anchors[1] != a1 {
            let (a2, b2) = (e_anchors[1], q_anchors[1]);
            s += self.ov.l[a2 as usize * qn + b2 as usize] as i32;
            s += self.preserved(a1, a2, b1, b2) as i32;
            s += self.matching(a1, b1, &[b2]);
            s += self.matching(a2, b2, &[b1]);
        } else {
            s += self.matching(a1, b1, &[]);
        }
        s as u32
    }
}
