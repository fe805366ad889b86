//! Labelled graphs of relational states and experiences, Weisfeiler–Lehman
//! colours and an exact labelled-isomorphism check.
//!
//! A graph has one node per object. Every node carries a sorted list of
//! labels (its unary literals, `numLeft=2` for integer functions, plus — in
//! experience graphs — the action marks and the unary change literals);
//! every ordered pair of nodes a sorted list of edge labels (its binary
//! literals, directed; commutative relations appear in both orders because
//! the data stores both). 0-ary literals are graph-level ("global") labels.
//! Labels are interned to `u32` by [`Labels`], one id space for all roles, so
//! labels of different roles never compare equal.

use relkin_engine::{Fact, ObjectId, StateView, SymbolId, SymbolKind, Value, Vocabulary};
use std::collections::HashMap;

/// An interned label.
pub(crate) type Label = u32;

/// What a label stands for.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub(crate) enum Role {
    /// A unary literal of a state (node label).
    Unary,
    /// A binary literal `r(x, x)` (node label).
    Loop,
    /// A binary literal `r(x, y)`, x ≠ y (edge label).
    Edge,
    /// A 0-ary literal (graph label).
    Global,
    /// The action mark `@pos:sym` (node label).
    Mark(u8),
    /// A literal of the post-state that is not in the pre-state, in the role
    /// it has in a state.
    Added(Shape),
    /// A literal of the pre-state that is not in the post-state.
    Removed(Shape),
}

/// Where a literal sits in the graph.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub(crate) enum Shape {
    /// Node label.
    Node,
    /// Node label of a binary literal on one object twice.
    Loop,
    /// Edge label.
    Edge,
    /// Graph label.
    Global,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
struct LabelKey {
    role: Role,
    symbol: SymbolId,
    /// The function value (`None` for predicates) or the mark position.
    value: Option<Value>,
}

/// The label interner of one agent.
#[derive(Clone, Debug, Default)]
pub(crate) struct Labels {
    map: HashMap<LabelKey, Label>,
}

impl Labels {
    pub(crate) fn intern(&mut self, role: Role, symbol: SymbolId, value: Option<Value>) -> Label {
        let n = self.map.len() as Label;
        *self
            .map
            .entry(LabelKey {
                role,
                symbol,
                value,
            })
            .or_insert(n)
    }

    /// Number of distinct labels seen.
    pub(crate) fn len(&self) -> usize {
        self.map.len()
    }
}

/// Which literals of a state become graph features.
#[derive(Clone, Debug)]
pub(crate) struct FeatureFilter {
    keep: Vec<bool>,
}

impl FeatureFilter {
    /// Keep every non-action symbol (derived ones only if `derived`), except
    /// the excluded names.
    pub(crate) fn new(vocab: &Vocabulary, derived: bool, exclude: &[String]) -> FeatureFilter {
        let keep = vocab
            .symbols()
            .map(|(_, s)| match s.kind {
                SymbolKind::Action => false,
                SymbolKind::Derived if !derived => false,
                _ => !exclude.contains(&s.name),
            })
            .collect();
        FeatureFilter { keep }
    }

    #[inline]
    pub(crate) fn keeps(&self, f: &Fact) -> bool {
        self.keep
            .get(f.atom.symbol.index())
            .copied()
            .unwrap_or(false)
            && f.atom.args.len() <= 2
    }

    /// The kept facts of a state, in the state's (sorted) order.
    pub(crate) fn facts(&self, s: StateView<'_>) -> Vec<Fact> {
        s.facts().filter(|f| self.keeps(f)).collect()
    }
}

/// Collects nodes, labels and edges before they are frozen into a [`Graph`].
#[derive(Clone, Debug, Default)]
pub(crate) struct Builder {
    objects: Vec<ObjectId>,
    unary: Vec<(u32, Label)>,
    edges: Vec<(u32, u32, Label)>,
    global: Vec<Label>,
}

impl Builder {
    /// A builder with these objects as nodes (sorted and deduplicated here).
    pub(crate) fn new(mut objects: Vec<ObjectId>) -> Builder {
        objects.sort_unstable();
        objects.dedup();
        Builder {
            objects,
            ..Builder::default()
        }
    }

    /// The node of an object (it must be one of the builder's objects).
    #[inline]
    pub(crate) fn node(&self, o: ObjectId) -> u32 {
        self.objects.binary_search(&o).expect("object is a node") as u32
    }

    /// Add a node label (tests build graphs by hand).
    #[cfg(test)]
    pub(crate) fn node_label(&mut self, v: u32, l: Label) {
        self.unary.push((v, l));
    }

    /// Add an edge label (tests build graphs by hand).
    #[cfg(test)]
    pub(crate) fn edge(&mut self, a: u32, b: u32, l: Label) {
        self.edges.push((a, b, l));
    }

    /// Add a literal of a state (`change` = `None`) or of a change set.
    pub(crate) fn fact(
        &mut self,
        vocab: &Vocabulary,
        labels: &mut Labels,
        f: &Fact,
        change: Option<bool>,
    ) {
        let sym = f.atom.symbol;
        let value = vocab.symbol(sym).is_function().then_some(f.value);
        let args = &f.atom.args;
        let shape = match args.len() {
            0 => Shape::Global,
            1 => Shape::Node,
            2 if args[0] == args[1] => Shape::Loop,
            2 => Shape::Edge,
            _ => return,
        };
        let role = match (change, shape) {
            (Some(true), s) => Role::Added(s),
            (Some(false), s) => Role::Removed(s),
            (None, Shape::Global) => Role::Global,
            (None, Shape::Node) => Role::Unary,
            (None, Shape::Loop) => Role::Loop,
            (None, Shape::Edge) => Role::Edge,
        };
        let l = labels.intern(role, sym, value);
        match shape {
            Shape::Global => self.global.push(l),
            Shape::Node | Shape::Loop => {
                let v = self.node(args[0]);
                self.unary.push((v, l));
            }
            Shape::Edge => {
                let (a, b) = (self.node(args[0]), self.node(args[1]));
                self.edges.push((a, b, l));
            }
        }
    }

    /// The action marks `@1:sym`, `@2:sym`, … on the action's arguments.
    pub(crate) fn marks(&mut self, labels: &mut Labels, symbol: SymbolId, args: &[ObjectId]) {
        for (i, &o) in args.iter().enumerate() {
            let l = labels.intern(Role::Mark(i as u8 + 1), symbol, None);
            let v = self.node(o);
            self.unary.push((v, l));
        }
    }

    /// Freeze into a graph.
    pub(crate) fn build(mut self) -> Graph {
        let n = self.objects.len();
        self.unary.sort_unstable();
        self.unary.dedup();
        self.edges.sort_unstable();
        self.edges.dedup();
        self.global.sort_unstable();
        self.global.dedup();
        let mut lab_off = Vec::with_capacity(n + 1);
        let mut labs = Vec::with_capacity(self.unary.len());
        let mut i = 0;
        for v in 0..n as u32 {
            lab_off.push(labs.len() as u32);
            while i < self.unary.len() && self.unary[i].0 == v {
                labs.push(self.unary[i].1);
                i += 1;
            }
        }
        lab_off.push(labs.len() as u32);
        let words = (labs.iter().max().map_or(0, |&l| l as usize) + 1).div_ceil(64);
        let mut bits = vec![0u64; n * words];
        for v in 0..n {
            for &l in &labs[lab_off[v] as usize..lab_off[v + 1] as usize] {
                bits[v * words + (l as usize >> 6)] |= 1 << (l & 63);
            }
        }
        let mut pair = vec![(0u32, 0u32); n * n];
        let mut pool = Vec::with_capacity(self.edges.len());
        let mut adj: Vec<Vec<u32>> = vec![Vec::new(); n];
        let mut i = 0;
        while i < self.edges.len() {
            let (a, b, _) = self.edges[i];
            let start = pool.len() as u32;
            while i < self.edges.len() && (self.edges[i].0, self.edges[i].1) == (a, b) {
                pool.push(self.edges[i].2);
                i += 1;
            }
            pair[a as usize * n + b as usize] = (start, pool.len() as u32 - start);
            adj[a as usize].push(b);
            adj[b as usize].push(a);
        }
        let mut nbr_off = Vec::with_capacity(n + 1);
        let mut nbrs = Vec::new();
        for mut a in adj {
            a.sort_unstable();
            a.dedup();
            nbr_off.push(nbrs.len() as u32);
            nbrs.extend(a);
        }
        nbr_off.push(nbrs.len() as u32);
        // Forest: undirected simple edges = nodes − components.
        let mut root: Vec<u32> = (0..n as u32).collect();
        fn find(root: &mut [u32], mut v: u32) -> u32 {
            while root[v as usize] != v {
                root[v as usize] = root[root[v as usize] as usize];
                v = root[v as usize];
            }
            v
        }
        let mut components = n;
        for v in 0..n {
            for &u in &nbrs[nbr_off[v] as usize..nbr_off[v + 1] as usize] {
                if (u as usize) > v {
                    let (a, b) = (find(&mut root, v as u32), find(&mut root, u));
                    if a != b {
                        root[a as usize] = b;
                        components -= 1;
                    }
                }
            }
        }
        let forest = nbrs.len() / 2 == n - components;
        let max_degree = (0..n)
            .map(|v| (nbr_off[v + 1] - nbr_off[v]) as usize)
            .max()
            .unwrap_or(0);
        Graph {
            forest,
            max_degree,
            n,
            objects: self.objects,
            lab_off,
            labs,
            words,
            bits,
            global: self.global,
            pair,
            pool,
            nbr_off,
            nbrs,
        }
    }
}

/// A frozen labelled graph (see the module documentation).
#[derive(Clone, Debug)]
pub(crate) struct Graph {
    /// Number of nodes.
    pub n: usize,
    /// Is the undirected simple graph of the neighbour relation a forest?
    pub forest: bool,
    /// The largest number of neighbours of a node.
    pub max_degree: usize,
    /// The object of each node, sorted.
    pub objects: Vec<ObjectId>,
    lab_off: Vec<u32>,
    labs: Vec<Label>,
    /// The node labels as bit sets of `words` words each.
    words: usize,
    bits: Vec<u64>,
    /// Graph labels, sorted.
    pub global: Vec<Label>,
    pair: Vec<(u32, u32)>,
    pool: Vec<Label>,
    nbr_off: Vec<u32>,
    nbrs: Vec<u32>,
}

impl Graph {
    /// The sorted labels of node `v`.
    #[inline]
    pub(crate) fn labels(&self, v: u32) -> &[Label] {
        &self.labs[self.lab_off[v as usize] as usize..self.lab_off[v as usize + 1] as usize]
    }

    /// The labels of node `v` as a bit set.
    #[inline]
    pub(crate) fn bits(&self, v: u32) -> &[u64] {
        &self.bits[v as usize * self.words..(v as usize + 1) * self.words]
    }

    /// The sorted labels of the edges from `a` to `b`.
    #[inline]
    pub(crate) fn out(&self, a: u32, b: u32) -> &[Label] {
        let (s, l) = self.pair[a as usize * self.n + b as usize];
        &self.pool[s as usize..(s + l) as usize]
    }

    /// The neighbours of `v` (either direction), sorted.
    #[inline]
    pub(crate) fn nbrs(&self, v: u32) -> &[u32] {
        &self.nbrs[self.nbr_off[v as usize] as usize..self.nbr_off[v as usize + 1] as usize]
    }

    /// The position of the neighbour lists of `v` among all neighbour
    /// lists (`nbrs(v)[i]` is neighbour slot `nbr_offset(v) + i`).
    #[inline]
    pub(crate) fn nbr_offset(&self, v: u32) -> usize {
        self.nbr_off[v as usize] as usize
    }

    /// Total number of neighbour slots (twice the number of adjacent pairs).
    #[inline]
    pub(crate) fn nbr_slots(&self) -> usize {
        self.nbrs.len()
    }

    /// The node of an object.
    #[inline]
    pub(crate) fn node(&self, o: ObjectId) -> Option<u32> {
        self.objects.binary_search(&o).ok().map(|i| i as u32)
    }

    /// Number of node labels.
    pub(crate) fn num_node_labels(&self) -> usize {
        self.labs.len()
    }

    /// Number of edge labels (directed literals).
    pub(crate) fn num_edge_labels(&self) -> usize {
        self.pool.len()
    }
}

/// Number of common elements of two sorted, duplicate-free lists.
#[inline]
pub(crate) fn common(a: &[Label], b: &[Label]) -> u32 {
    if a.is_empty() || b.is_empty() {
        return 0;
    }
    let (mut i, mut j, mut n) = (0, 0, 0);
    while i < a.len() && j < b.len() {
        match a[i].cmp(&b[j]) {
            std::cmp::Ordering::Less => i += 1,
            std::cmp::Ordering::Greater => j += 1,
            std::cmp::Ordering::Equal => {
                n += 1;
                i += 1;
                j += 1;
            }
        }
    }
    n
}

/// Number of common labels of two label bit sets (of any lengths).
#[inline]
pub(crate) fn common_bits(a: &[u64], b: &[u64]) -> u32 {
    a.iter().zip(b).map(|(x, y)| (x & y).count_ones()).sum()
}

#[inline]
fn mix(h: u64, x: u64) -> u64 {
    // splitmix64 finaliser over an FNV-style combination: fast, stable
    // across runs and platforms.
    let mut z = (h ^ x)
        .wrapping_mul(0x9E37_79B9_7F4A_7C15)
        .wrapping_add(0x6A09_E667_F3BC_C909);
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

fn mix_all(seed: u64, xs: impl IntoIterator<Item = u64>) -> u64 {
    xs.into_iter().fold(seed, mix)
}

/// Weisfeiler–Lehman colour refinement: node colours after the partition
/// has become stable (at most `n` rounds). Isomorphic graphs get the same
/// multiset of colours and isomorphisms map nodes to nodes of equal colour.
pub(crate) fn wl_colours(g: &Graph) -> Vec<u64> {
    let n = g.n;
    let mut c: Vec<u64> = (0..n as u32)
        .map(|v| mix_all(0x5eed, g.labels(v).iter().map(|&l| l as u64)))
        .collect();
    let mut classes = distinct(&c);
    let mut sig: Vec<u64> = Vec::new();
    for _ in 0..n {
        let next: Vec<u64> = (0..n as u32)
            .map(|v| {
                sig.clear();
                for &u in g.nbrs(v) {
                    let cu = c[u as usize];
                    for &l in g.out(v, u) {
                        sig.push(mix(mix(l as u64, 1), cu));
                    }
                    for &l in g.out(u, v) {
                        sig.push(mix(mix(l as u64, 2), cu));
                    }
                }
                sig.sort_unstable();
                mix_all(c[v as usize], sig.iter().copied())
            })
            .collect();
        let k = distinct(&next);
        c = next;
        if k == classes {
            break;
        }
        classes = k;
    }
    c
}

fn distinct(c: &[u64]) -> usize {
    let mut s = c.to_vec();
    s.sort_unstable();
    s.dedup();
    s.len()
}

/// A hash of the graph from its WL colours, invariant under renaming the
/// objects: isomorphic graphs (with equal `extra`) hash equally.
pub(crate) fn graph_hash(g: &Graph, colours: &[u64], extra: u64) -> u64 {
    let mut c = colours.to_vec();
    c.sort_unstable();
    let h = mix_all(
        mix(extra, g.n as u64),
        [g.num_node_labels() as u64, g.num_edge_labels() as u64],
    );
    let h = mix_all(h, g.global.iter().map(|&l| l as u64));
    mix_all(mix(h, 0xc0105), c)
}

/// Exact labelled isomorphism: a bijection of nodes preserving node labels
/// and, for every ordered pair, the edge labels; global labels equal. The
/// colours must be those of [`wl_colours`] (they restrict the candidates).
pub(crate) fn isomorphic(a: &Graph, ca: &[u64], b: &Graph, cb: &[u64]) -> bool {
    if a.n != b.n
        || a.num_node_labels() != b.num_node_labels()
        || a.num_edge_labels() != b.num_edge_labels()
        || a.global != b.global
    {
        return false;
    }
    let n = a.n;
    let (mut sa, mut sb) = (ca.to_vec(), cb.to_vec());
    sa.sort_unstable();
    sb.sort_unstable();
    if sa != sb {
        return false;
    }
    // Order a's nodes: rarest colour first, then grow along edges so that
    // every node after the first of a component has a mapped neighbour.
    let class_size = |c: u64| sa.iter().filter(|&&x| x == c).count();
    let mut order: Vec<u32> = Vec::with_capacity(n);
    let mut placed = vec![false; n];
    while order.len() < n {
        let seed = (0..n as u32)
            .filter(|&v| !placed[v as usize])
            .min_by_key(|&v| (class_size(ca[v as usize]), v))
            .expect("unplaced node");
        placed[seed as usize] = true;
        let start = order.len();
        order.push(seed);
        let mut i = start;
        while i < order.len() {
            let v = order[i];
            for &u in a.nbrs(v) {
                if !placed[u as usize] {
                    placed[u as usize] = true;
                    order.push(u);
                }
            }
            i += 1;
        }
    }
    let mut phi = vec![u32::MAX; n];
    let mut used = vec![false; n];
    iso_rec(a, ca, b, cb, &order, 0, &mut phi, &mut used)
}

#[allow(clippy::too_many_arguments)]
fn iso_rec(
    a: &Graph,
    ca: &[u64],
    b: &Graph,
    cb: &[u64],
    order: &[u32],
    k: usize,
    phi: &mut [u32],
    used: &mut [bool],
) -> bool {
    let Some(&v) = order.get(k) else {
        return true;
    };
    for w in 0..b.n as u32 {
        if used[w as usize] || cb[w as usize] != ca[v as usize] || a.labels(v) != b.labels(w) {
            continue;
        }
        let consistent = order[..k].iter().all(|&u| {
            let x = phi[u as usize];
            a.out(v, u) == b.out(w, x) && a.out(u, v) == b.out(x, w)
        });
        if !consistent {
            continue;
        }
        phi[v as usize] = w;
        used[w as usize] = true;
        if iso_rec(a, ca, b, cb, order, k + 1, phi, used) {
            return true;
        }
        used[w as usize] = false;
        phi[v as usize] = u32::MAX;
    }
    false
}
