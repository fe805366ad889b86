//! Tests of the NN agent: graphs, isomorphism, match scores, choices.

use super::graph::{Builder, Graph, Labels, Role, common, graph_hash, isomorphic, wl_colours};
use super::search::{Overlaps, Problem, Scratch, best_score, edge_pairs};
use super::tree::{Rooting, TreeDp, UNKNOWN, applicable, table_len};
use super::*;
use crate::fixtures::{Chain, run_episode};
use crate::{Epsilon, EpsilonGreedy};
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use relkin_engine::SymbolId;

// ---------------------------------------------------------------- helpers

/// Learn `(s, a, s', ρ)` on `chain` from the joint state `joints`.
fn learn(agent: &mut NnAgent, chain: &Chain, joints: (bool, bool), a: &GroundAtom) -> LearnInfo {
    let (next, reward) = chain.step(joints, a);
    learn_with(agent, chain, joints, a, next, reward)
}

fn learn_with(
    agent: &mut NnAgent,
    chain: &Chain,
    joints: (bool, bool),
    a: &GroundAtom,
    next: (bool, bool),
    reward: f64,
) -> LearnInfo {
    let pre = chain.state(joints.0, joints.1);
    let post = chain.state(next.0, next.1);
    agent
        .learn(&Transition {
            vocab: &chain.vocab,
            pre: pre.view(),
            action: a,
            post: post.view(),
            reward,
            episode: 0,
        })
        .unwrap()
}

fn encode(
    agent: &mut NnAgent,
    chain: &Chain,
    joints: (bool, bool),
    a: &GroundAtom,
) -> (Graph, Graph, Vec<u64>, u64) {
    let (next, reward) = chain.step(joints, a);
    let pre = chain.state(joints.0, joints.1);
    let post = chain.state(next.0, next.1);
    let e = agent.encode(&Transition {
        vocab: &chain.vocab,
        pre: pre.view(),
        action: a,
        post: post.view(),
        reward,
        episode: 0,
    });
    (e.graph, e.iso, e.colours, e.hash)
}

/// The match score of the experience `(e_chain, e_joints, e_action)` for the
/// query `(q_chain, q_joints, q_action)`.
fn score(
    agent: &mut NnAgent,
    (ec, ej, ea): (&Chain, (bool, bool), &GroundAtom),
    (qc, qj, qa): (&Chain, (bool, bool), &GroundAtom),
) -> Option<u32> {
    let (eg, ..) = encode(agent, ec, ej, ea);
    let qs = qc.state(qj.0, qj.1);
    let filter = agent.filter(&qc.vocab);
    let mut b = Builder::new(qs.view().objects().to_vec());
    for f in filter.facts(qs.view()) {
        b.fact(&qc.vocab, &mut agent.labels, &f, None);
    }
    let qg = b.build();
    let node = |g: &Graph, a: &GroundAtom| -> Vec<u32> {
        a.args.iter().map(|&o| g.node(o).unwrap()).collect()
    };
    let mut ovs = Overlaps::default();
    let i = ovs.push(&eg, &qg);
    let ov = ovs.get(i);
    let pairs = edge_pairs(&eg);
    let (e_anchors, q_anchors) = (node(&eg, ea), node(&qg, qa));
    let p = Problem {
        e: &eg,
        pairs: &pairs,
        q: &qg,
        ov,
        e_anchors: &e_anchors,
        q_anchors: &q_anchors,
    };
    best_score(&p, 0, &mut Scratch::default())
}

fn primitive() -> NnConfig {
    NnConfig {
        features: Features::Primitive,
        ..NnConfig::default()
    }
}

const Y: &str = "yellow";
const R: &str = "red";
const W: &str = "white";

// ------------------------------------------------------ unique experiences

#[test]
fn renamed_objects_give_one_stored_experience() {
    let mut nn = NnAgent::default();
    let a = Chain::new(&[Y, R, W, W], &["small", "big", "middle", "small"], 10);
    let b = Chain::with_ids(
        &[Y, R, W, W],
        &["small", "big", "middle", "small"],
        &[7, 3, 12, 5],
        true,
    );
    assert!(learn(&mut nn, &a, (false, false), &a.act("pushForward", &[3])).stored);
    assert!(!learn(&mut nn, &b, (false, false), &b.act("pushForward", &[3])).stored);
    assert!(!learn(&mut nn, &a, (false, false), &a.act("pushForward", &[3])).stored);
    assert_eq!(nn.model_size(), 1);
    // The same for a binary action and a state with a joint found.
    let (j, a2, b2) = (
        (true, false),
        a.act("pullAway", &[0, 1]),
        b.act("pullAway", &[0, 1]),
    );
    assert!(learn(&mut nn, &a, j, &a2).stored);
    assert!(!learn(&mut nn, &b, j, &b2).stored);
    assert_eq!(nn.model_size(), 2);
}

#[test]
fn different_reward_change_labels_or_anchor_are_distinct() {
    let mut nn = NnAgent::default();
    let c = Chain::new(&[Y, R, W, W], &["small"; 4], 0);
    let a = c.act("pushRight", &[0]);
    // Locked prismatic joint: no change, −0.1.
    assert!(learn(&mut nn, &c, (false, false), &a).stored);
    // Same graph and change, different reward.
    assert!(learn_with(&mut nn, &c, (false, false), &a, (false, false), 1.0).stored);
    // Same graph and reward, different change (a revolute joint found
    // instead of none).
    assert!(learn_with(&mut nn, &c, (false, false), &a, (true, false), -0.1).stored);
    // Same as the first: a duplicate.
    assert!(!learn_with(&mut nn, &c, (false, false), &a, (false, false), -0.1).stored);
    // Other anchor, same symbol.
    assert!(learn(&mut nn, &c, (false, false), &c.act("pushRight", &[1])).stored);
    // Other symbol, same anchor.
    assert!(learn(&mut nn, &c, (false, false), &c.act("pushLeft", &[0])).stored);
    // Binary action with swapped arguments.
    assert!(learn(&mut nn, &c, (false, false), &c.act("pullAway", &[0, 1])).stored);
    assert!(learn(&mut nn, &c, (false, false), &c.act("pullAway", &[1, 0])).stored);
    // One size differs.
    let d = Chain::new(&[Y, R, W, W], &["small", "small", "small", "big"], 0);
    assert!(learn(&mut nn, &d, (false, false), &d.act("pushRight", &[0])).stored);
    assert_eq!(nn.model_size(), 8);
}

#[test]
fn mirror_symmetric_chain_actions_on_either_end_are_distinct_but_not_twice() {
    // All boxes alike except the `right` direction: the two ends differ, and
    // only that tells them apart (no derived literals).
    let mut nn = NnAgent::new(primitive());
    let c = Chain::with_ids(&[W, W, W, W], &["small"; 4], &[0, 1, 2, 3], false);
    let r = Chain::with_ids(&[W, W, W, W], &["small"; 4], &[3, 2, 1, 0], false);
    assert!(learn(&mut nn, &c, (false, false), &c.act("pushUp", &[0])).stored);
    assert!(learn(&mut nn, &c, (false, false), &c.act("pushUp", &[3])).stored);
    assert!(!learn(&mut nn, &r, (false, false), &r.act("pushUp", &[0])).stored);
    assert_eq!(nn.model_size(), 2);
}

#[test]
fn wl_hash_is_invariant_under_renaming() {
    let mut rng = ChaCha8Rng::seed_from_u64(3);
    let mut nn = NnAgent::default();
    for _ in 0..30 {
        let n = 4 + rng.random_range(0..4);
        let base = Chain::random(&mut rng, n, 0);
        let n = base.boxes.len();
        let mut ids: Vec<u32> = (0..n as u32).map(|i| i * 3 + 1).collect();
        for i in (1..n).rev() {
            ids.swap(i, rng.random_range(0..=i));
        }
        let colours: Vec<&str> = base.colours.iter().map(|s| s.as_str()).collect();
        let sizes: Vec<&str> = base.sizes.iter().map(|s| s.as_str()).collect();
        let renamed = Chain::with_ids(&colours, &sizes, &ids, true);
        let joints = (rng.random_bool(0.5), false);
        let i = rng.random_range(0..base.actions.len());
        let (_, g1, c1, h1) = encode(&mut nn, &base, joints, &base.actions[i]);
        let (_, g2, c2, h2) = encode(&mut nn, &renamed, joints, &renamed.actions[i]);
        assert_eq!(h1, h2);
        assert!(isomorphic(&g1, &c1, &g2, &c2));
        // Another action on the same chain: different graph (the action
        // marks or the change differ), so at least not isomorphic.
        let j = (i + 1 + rng.random_range(0..base.actions.len() - 1)) % base.actions.len();
        let (_, g3, c3, h3) = encode(&mut nn, &base, joints, &base.actions[j]);
        assert!(!isomorphic(&g1, &c1, &g3, &c3));
        assert_ne!(h1, h3, "hash collision (possible, but not with this seed)");
    }
}

/// A random small labelled graph, as (nodes, node labels, edges).
type Raw = (usize, Vec<(u32, u32)>, Vec<(u32, u32, u32)>);

fn random_raw(rng: &mut ChaCha8Rng, n: usize, labels: u32, edge_labels: u32, p: f64) -> Raw {
    let mut nl = Vec::new();
    for v in 0..n as u32 {
        for l in 0..labels {
            if rng.random_bool(0.4) {
                nl.push((v, l));
            }
        }
    }
    let mut el = Vec::new();
    for a in 0..n as u32 {
        for b in 0..n as u32 {
            for l in 0..edge_labels {
                if a != b && rng.random_bool(p) {
                    el.push((a, b, l));
                }
            }
        }
    }
    (n, nl, el)
}

fn build_raw(labels: &mut Labels, raw: &Raw, perm: &[u32]) -> Graph {
    let mut b = Builder::new((0..raw.0 as u32).map(ObjectId).collect());
    for &(v, l) in &raw.1 {
        let l = labels.intern(Role::Unary, SymbolId(l), None);
        b.node_label(perm[v as usize], l);
    }
    for &(a, c, l) in &raw.2 {
        let l = labels.intern(Role::Edge, SymbolId(l), None);
        b.edge(perm[a as usize], perm[c as usize], l);
    }
    b.build()
}

fn permutations(n: usize) -> Vec<Vec<u32>> {
    if n == 0 {
        return vec![Vec::new()];
    }
    let mut out = Vec::new();
    for p in permutations(n - 1) {
        for i in 0..n {
            let mut q = p.clone();
            q.insert(i, (n - 1) as u32);
            out.push(q);
        }
    }
    out
}

fn brute_isomorphic(a: &Graph, b: &Graph) -> bool {
    a.n == b.n
        && a.global == b.global
        && permutations(a.n).iter().any(|p| {
            (0..a.n as u32).all(|v| {
                a.labels(v) == b.labels(p[v as usize])
                    && (0..a.n as u32).all(|u| a.out(v, u) == b.out(p[v as usize], p[u as usize]))
            })
        })
}

#[test]
fn isomorphism_check_agrees_with_brute_force() {
    let mut rng = ChaCha8Rng::seed_from_u64(11);
    let mut labels = Labels::default();
    let (mut positives, mut negatives) = (0, 0);
    for round in 0..400 {
        let n = 1 + rng.random_range(0..6);
        // Few labels: many automorphisms and near-misses.
        let raw = random_raw(&mut rng, n, 2, 2, 0.3);
        let mut perm: Vec<u32> = (0..n as u32).collect();
        for i in (1..n).rev() {
            perm.swap(i, rng.random_range(0..=i));
        }
        let id: Vec<u32> = (0..n as u32).collect();
        let g = build_raw(&mut labels, &raw, &id);
        let other = if round % 2 == 0 {
            build_raw(&mut labels, &raw, &perm)
        } else {
            // A different random graph of the same size, or a small edit.
            let mut r2 = raw.clone();
            if rng.random_bool(0.5) && !r2.2.is_empty() {
                let k = rng.random_range(0..r2.2.len());
                let (a, b, l) = r2.2[k];
                r2.2[k] = (b, a, l);
            } else {
                r2 = random_raw(&mut rng, n, 2, 2, 0.3);
            }
            build_raw(&mut labels, &r2, &perm)
        };
        let (cg, co) = (wl_colours(&g), wl_colours(&other));
        let fast = isomorphic(&g, &cg, &other, &co);
        assert_eq!(fast, brute_isomorphic(&g, &other), "round {round}: {raw:?}");
        if fast {
            positives += 1;
            assert_eq!(graph_hash(&g, &cg, 0), graph_hash(&other, &co, 0));
        } else {
            negatives += 1;
        }
    }
    assert!(positives > 200 && negatives > 50, "{positives} {negatives}");
}

// ------------------------------------------------------------ match scores

/// The best anchored connected score by enumerating every partial map.
fn brute_score(e: &Graph, q: &Graph, ea: &[u32], qa: &[u32]) -> u32 {
    fn rec(
        v: usize,
        phi: &mut Vec<u32>,
        used: &mut Vec<bool>,
        fixed: &[bool],
        f: &mut dyn FnMut(&[u32]),
    ) {
        if v == phi.len() {
            f(phi);
            return;
        }
        if fixed[v] {
            return rec(v + 1, phi, used, fixed, f);
        }
        rec(v + 1, phi, used, fixed, f);
        for w in 0..used.len() {
            if !used[w] {
                used[w] = true;
                phi[v] = w as u32;
                rec(v + 1, phi, used, fixed, f);
                phi[v] = u32::MAX;
                used[w] = false;
            }
        }
    }
    let mut phi = vec![u32::MAX; e.n];
    let mut used = vec![false; q.n];
    let mut fixed = vec![false; e.n];
    for (&x, &y) in ea.iter().zip(qa) {
        phi[x as usize] = y;
        used[y as usize] = true;
        fixed[x as usize] = true;
    }
    let mut best = 0;
    let preserved = |phi: &[u32], v: u32, u: u32| {
        let (x, y) = (phi[v as usize], phi[u as usize]);
        common(e.out(v, u), q.out(x, y)) + common(e.out(u, v), q.out(y, x))
    };
    rec(0, &mut phi, &mut used, &fixed, &mut |phi: &[u32]| {
        // Connected to the anchors through preserved edges?
        let mut seen = fixed.clone();
        let mut stack: Vec<u32> = ea.to_vec();
        while let Some(v) = stack.pop() {
            for u in 0..e.n as u32 {
                if !seen[u as usize] && phi[u as usize] != u32::MAX && preserved(phi, v, u) > 0 {
                    seen[u as usize] = true;
                    stack.push(u);
                }
            }
        }
        if (0..e.n).any(|v| phi[v] != u32::MAX && !seen[v]) {
            return;
        }
        let mut s = ea.len() as u32 + common(&e.global, &q.global);
        for v in 0..e.n as u32 {
            if phi[v as usize] == u32::MAX {
                continue;
            }
            s += common(e.labels(v), q.labels(phi[v as usize]));
            for u in 0..e.n as u32 {
                if u != v && phi[u as usize] != u32::MAX {
                    s += common(e.out(v, u), q.out(phi[v as usize], phi[u as usize]));
                }
            }
        }
        best = best.max(s);
    });
    best
}

#[test]
fn branch_and_bound_score_equals_brute_force() {
    let mut rng = ChaCha8Rng::seed_from_u64(5);
    let mut labels = Labels::default();
    let mut scratch = Scratch::default();
    let mut distinct = std::collections::BTreeSet::new();
    for round in 0..1500 {
        let (ne, nq) = (1 + rng.random_range(0..5), 1 + rng.random_range(0..6));
        let p = [0.15, 0.3, 0.5][round % 3];
        let e = build_raw(
            &mut labels,
            &random_raw(&mut rng, ne, 3, 2, p),
            &(0..ne as u32).collect::<Vec<_>>(),
        );
        let q = build_raw(
            &mut labels,
            &random_raw(&mut rng, nq, 3, 2, p),
            &(0..nq as u32).collect::<Vec<_>>(),
        );
        let arity = if ne >= 2 && nq >= 2 { 1 + round % 2 } else { 1 };
        let pick = |rng: &mut ChaCha8Rng, n: usize| -> Vec<u32> {
            let a = rng.random_range(0..n as u32);
            let mut v = vec![a];
            if arity == 2 {
                v.push((a + 1 + rng.random_range(0..n as u32 - 1)) % n as u32);
            }
            v
        };
        let (ea, qa) = (pick(&mut rng, ne), pick(&mut rng, nq));
        let mut ovs = Overlaps::default();
        let i = ovs.push(&e, &q);
        let ov = ovs.get(i);
        let pairs = edge_pairs(&e);
        let prob = Problem {
            e: &e,
            pairs: &pairs,
            q: &q,
            ov,
            e_anchors: &ea,
            q_anchors: &qa,
        };
        let want = brute_score(&e, &q, &ea, &qa);
        distinct.insert(want);
        assert_eq!(
            best_score(&prob, 0, &mut scratch),
            Some(want),
            "round {round}"
        );
        assert!(ov.bound(q.n, &ea, &qa) >= want);
        // Thresholds: the score if it reaches the threshold, else None.
        for t in [want.saturating_sub(1), want, want + 1] {
            assert_eq!(
                best_score(&prob, t, &mut scratch),
                (want >= t).then_some(want)
            );
        }
    }
    assert!(distinct.len() > 8, "{distinct:?}");
}

/// A random forest on `n` nodes (each node but the first attaches to an
/// earlier one with probability `p`), every tree edge carrying 1–2 random
/// labels in random directions.
fn random_forest(rng: &mut ChaCha8Rng, n: usize, p: f64) -> Raw {
    let (_, nl, _) = random_raw(rng, n, 3, 0, 0.0);
    let mut el = Vec::new();
    for v in 1..n as u32 {
        if rng.random_bool(p) {
            let u = rng.random_range(0..v);
            let (a, b) = if rng.random_bool(0.5) { (u, v) } else { (v, u) };
            el.push((a, b, rng.random_range(0..2)));
            if rng.random_bool(0.5) {
                el.push((b, a, rng.random_range(0..2)));
            }
        }
    }
    (n, nl, el)
}

#[test]
fn tree_dp_equals_brute_force_on_forests() {
    let mut rng = ChaCha8Rng::seed_from_u64(17);
    let mut labels = Labels::default();
    let mut buf = Vec::new();
    let (mut used, mut skipped) = (0, 0);
    for round in 0..1500 {
        let (ne, nq) = (1 + rng.random_range(0..6), 1 + rng.random_range(0..7));
        let p = [0.7, 0.9, 1.0][round % 3];
        let e = build_raw(
            &mut labels,
            &random_forest(&mut rng, ne, p),
            &(0..ne as u32).collect::<Vec<_>>(),
        );
        let q = build_raw(
            &mut labels,
            &random_forest(&mut rng, nq, p),
            &(0..nq as u32).collect::<Vec<_>>(),
        );
        assert!(e.forest && q.forest);
        // Anchors: one node, or an adjacent pair (else the DP does not
        // apply).
        let pick = |rng: &mut ChaCha8Rng, g: &Graph| -> Vec<u32> {
            let a = rng.random_range(0..g.n as u32);
            match g.nbrs(a) {
                nb if !nb.is_empty() && round % 2 == 1 => {
                    vec![a, nb[rng.random_range(0..nb.len())]]
                }
                _ => vec![a],
            }
        };
        let (ea, qa) = (pick(&mut rng, &e), pick(&mut rng, &q));
        let Some(root) = Rooting::new(&e, &ea) else {
            panic!("a forest roots at one node or an edge");
        };
        if !applicable(&q, &ea, &qa) {
            skipped += 1;
            continue;
        }
        used += 1;
        let mut ovs = Overlaps::default();
        let i = ovs.push(&e, &q);
        let ov = ovs.get(i);
        let mut memo = vec![UNKNOWN; table_len(&e, &q)];
        let mut dp = TreeDp {
            e: &e,
            root: &root,
            q: &q,
            ov,
            memo: &mut memo,
            buf: &mut buf,
        };
        let want = brute_score(&e, &q, &ea, &qa);
        assert_eq!(dp.score(&ea, &qa), want, "round {round}");
        // The table is reusable for another anchoring in the same q.
        let qb = pick(&mut rng, &q);
        if applicable(&q, &ea, &qb) {
            assert_eq!(
                dp.score(&ea, &qb),
                brute_score(&e, &q, &ea, &qb),
                "round {round}"
            );
        }
        assert!(buf.is_empty());
    }
    assert!(used > 1000, "{used} used, {skipped} skipped");
    // Not a tree: a triangle does not root.
    let tri = build_raw(
        &mut labels,
        &(3, vec![], vec![(0, 1, 0), (1, 2, 0), (2, 0, 0)]),
        &[0, 1, 2],
    );
    assert!(!tri.forest);
    assert!(Rooting::new(&tri, &[0]).is_none());
}

#[test]
fn tree_dp_and_branch_and_bound_agree_on_chain_runs() {
    let mut rng = ChaCha8Rng::seed_from_u64(23);
    let mut dp = NnAgent::default();
    let mut bb = NnAgent::new(NnConfig {
        tree_dp: false,
        ..NnConfig::default()
    });
    let mut joints = (false, false);
    let mut c = Chain::random(&mut rng, 4, 0);
    for step in 0..300 {
        if step % 25 == 0 {
            let n = 4 + rng.random_range(0..4);
            c = Chain::random(&mut rng, n, 0);
            joints = (false, false);
        }
        let s = c.state(joints.0, joints.1);
        let ctx = c.choice(&s, 0, 1);
        assert_eq!(dp.evaluate(&ctx), bb.evaluate(&ctx), "step {step}");
        let a = c.actions[rng.random_range(0..c.actions.len())].clone();
        learn(&mut dp, &c, joints, &a);
        learn(&mut bb, &c, joints, &a);
        joints = c.step(joints, &a).0;
        if joints == (true, true) {
            joints = (false, false);
        }
    }
    assert!(dp.stats().tree_matches > 0);
    assert_eq!(dp.stats().tree_matches, dp.stats().matches);
    assert_eq!(bb.stats().tree_matches, 0);
}

#[test]
fn hand_computed_scores_on_four_box_chains() {
    let mut nn = NnAgent::default();
    let sizes = ["small"; 4];
    let c = Chain::with_ids(&[Y, R, W, W], &sizes, &[0, 1, 2, 3], false);
    let a = c.act("pushRight", &[0]);
    // Node labels without the pair conjunctions: colour, size, numLeft,
    // numRight, and leftMost/rightMost on the ends: 5 + 4 + 4 + 5 = 18;
    // edges: right + rigid both ways on 3 connections = 9; one mark.
    let init = (false, false);
    assert_eq!(score(&mut nn, (&c, init, &a), (&c, init, &a)), Some(28));
    // One box of another size: one label fewer.
    let d = Chain::with_ids(
        &[Y, R, W, W],
        &["big", "small", "small", "small"],
        &[9, 8, 7, 6],
        false,
    );
    assert_eq!(
        score(
            &mut nn,
            (&c, init, &a),
            (&d, init, &d.act("pushRight", &[0]))
        ),
        Some(27)
    );
    // Anchored one box to the right: box 1 of e on box 2 of q shares the
    // size (1); e's box 2 on q's box 3: the three edges and the size (4);
    // e's box 3 on q's box 4: three edges, white and small (5); e's box 4
    // has no partner left. 1 (mark) + 1 + 4 + 5 = 11.
    assert_eq!(
        score(
            &mut nn,
            (&c, init, &a),
            (&c, init, &c.act("pushRight", &[1]))
        ),
        Some(11)
    );
    // Binary action anchored on both arguments, with the revolute joint
    // found in the query only: e's boxes 3, 4 keep white, small, numLeft,
    // numRight (and rightMost on 4) but not the rigid edges (2 lost) nor
    // isRevolute. 28 − 2 (rigid) + 1 (second mark) = 27.
    let b = c.act("pullAway", &[0, 1]);
    assert_eq!(
        score(&mut nn, (&c, init, &b), (&c, (true, false), &b)),
        Some(27)
    );
}

#[test]
fn a_revolute_joint_far_from_the_anchor_does_not_contribute() {
    // Primitive literals only: colour, size, isRevolute; right, rigid,
    // revolute.
    let mut nn = NnAgent::new(primitive());
    let e = Chain::with_ids(&[Y, R, W, W], &["small"; 4], &[0, 1, 2, 3], false);
    let ea = e.act("pullAway", &[0, 1]);
    let found = (true, false);
    // Self match: 2 marks + labels 2 + 2 + 3 + 3 + edges 3 · 3 = 21.
    assert_eq!(score(&mut nn, (&e, found, &ea), (&e, found, &ea)), Some(21));
    // Six boxes, revolute joint between boxes 5 and 6: the connected match
    // runs along boxes 1–4, where e's revolute part (2 isRevolute labels and
    // 2 revolute edges) is not preserved.
    let q = Chain::with_ids(
        &[Y, R, W, W, W, W],
        &["small"; 6],
        &[10, 11, 12, 13, 14, 15],
        false,
    );
    let qa = q.act("pullAway", &[0, 1]);
    let far = score(&mut nn, (&e, found, &ea), (&q, found, &qa));
    assert_eq!(far, Some(17));
    // Exactly what it scores without any revolute joint found.
    assert_eq!(
        far,
        score(&mut nn, (&e, found, &ea), (&q, (false, false), &qa))
    );
    // Unanchored, e's boxes 3–4 would map onto q's boxes 5–6 for 21 − 3:
    // connectivity is what rules that out. With the joint adjacent again
    // (a 4-box query) everything is preserved.
    let q4 = Chain::with_ids(&[Y, R, W, W], &["big"; 4], &[20, 21, 22, 23], false);
    let q4a = q4.act("pullAway", &[0, 1]);
    assert_eq!(
        score(&mut nn, (&e, found, &ea), (&q4, found, &q4a)),
        Some(21 - 4)
    );
}

// ------------------------------------------------------------------ choices

/// Show the agent the revealing actions (and some failures) on a few chains.
fn train(nn: &mut NnAgent, chains: &[Chain]) {
    for c in chains {
        let n = c.boxes.len();
        let s0 = (false, false);
        for a in [
            c.act("pushRight", &[c.k]),
            c.act("pullAway", &[c.k, c.k + 1]),
            c.act("pushForward", &[1]),
            c.act("pushUp", &[n - 1]),
            c.act("pushForward", &[n - 1]),
        ] {
            learn(nn, c, s0, &a);
        }
        let s1 = (true, false);
        for a in [
            c.act("pushUp", &[0]),
            c.act("pullAway", &[n - 1, n - 2]),
            c.act("pullAway", &[c.k, c.k + 1]),
        ] {
            learn(nn, c, s1, &a);
        }
    }
}

#[test]
fn picks_the_revealing_actions_on_a_new_chain_with_other_sizes() {
    for features in [Features::All, Features::Primitive] {
        let mut nn = NnAgent::new(NnConfig {
            features,
            ..NnConfig::default()
        });
        train(
            &mut nn,
            &[
                Chain::new(&[Y, R, W, W], &["small", "small", "big", "middle"], 0),
                Chain::new(&[W, Y, R, W], &["big", "middle", "small", "small"], 10),
            ],
        );
        let mut rng = ChaCha8Rng::seed_from_u64(1);
        // Sizes differ from both training chains at every position. (Where
        // a query's sizes happen to line up with the *other* layout's
        // training chain, the positional match — numLeft, numRight, the
        // end and size conjunctions — can outscore the colour match; NN
        // then tries the wrong pair once and is steered by that failure.)
        for (colours, sizes) in [
            ([Y, R, W, W], ["middle", "big", "middle", "big"]),
            ([W, Y, R, W], ["middle", "big", "middle", "big"]),
        ] {
            let c = Chain::new(&colours, &sizes, 40);
            // Initial state: the revolute joint first.
            let s0 = c.state(false, false);
            for _ in 0..5 {
                let i = nn.choose(&c.choice(&s0, 0, 30), &mut rng);
                assert_eq!(c.actions[i], c.act("pushForward", &[3]), "{features:?}");
            }
            // After it: the prismatic joint, on the yellow–red pair.
            let s1 = c.state(true, false);
            let i = nn.choose(&c.choice(&s1, 0, 30), &mut rng);
            assert_eq!(
                c.actions[i],
                c.act("pullAway", &[c.k, c.k + 1]),
                "{features:?}"
            );
            // Values: +1 for the revealing action, −0.1 for the locked one,
            // 0 for a symbol never tried.
            let v = nn.evaluate(&c.choice(&s0, 0, 30));
            assert_eq!(v[c.index(&c.act("pushForward", &[3]))].value, 1.0);
            assert!((v[c.index(&c.act("pushRight", &[c.k]))].value + 0.1).abs() < 1e-12);
            assert_eq!(v[c.index(&c.act("rotateClockwise", &[3, 2]))].value, 0.0);
            assert_eq!(v[c.index(&c.act("rotateClockwise", &[3, 2]))].score, None);
        }
    }
}

#[test]
fn ties_in_score_average_the_rewards() {
    let mut nn = NnAgent::new(primitive());
    let c = Chain::with_ids(&[Y, R, W, W], &["small"; 4], &[0, 1, 2, 3], false);
    let a = c.act("pushDown", &[2]);
    // The same situation with two rewards: both score the same.
    learn_with(&mut nn, &c, (false, false), &a, (false, false), 1.0);
    learn_with(&mut nn, &c, (false, false), &a, (false, false), -0.1);
    let s = c.state(false, false);
    let v = nn.evaluate(&c.choice(&s, 0, 1));
    let x = v[c.index(&a)];
    assert_eq!(x.ties, 2);
    assert!((x.value - 0.45).abs() < 1e-12);
}

/// Once every action is predicted to fail, NN must not repeat the action
/// whose own failure it just stored (it matches that failure exactly, so a
/// "higher match score wins" tie-break would pick it again forever).
#[test]
fn all_failing_predictions_do_not_repeat_the_last_failure() {
    let mut nn = NnAgent::new(primitive());
    // Every action fails once on one chain (nothing is revealed here)...
    let c1 = Chain::with_ids(&[Y, R, W, W], &["small"; 4], &[0, 1, 2, 3], false);
    for a in c1.actions.clone() {
        learn_with(&mut nn, &c1, (false, false), &a, (false, false), -0.1);
    }
    // ... and on another chain every action matches those failures only
    // partially (other sizes), until it fails there too.
    let c = Chain::with_ids(&[Y, R, W, W], &["big"; 4], &[4, 5, 6, 7], false);
    let s = c.state(false, false);
    let mut rng = ChaCha8Rng::seed_from_u64(5);
    let mut tried = std::collections::BTreeSet::new();
    for step in 0..12 {
        let ctx = c.choice(&s, 0, 1);
        let v = nn.evaluate(&ctx);
        assert!(v.iter().all(|x| (x.value + 0.1).abs() < 1e-12));
        let i = nn.choose(&ctx, &mut rng);
        assert!(tried.insert(i), "step {step}: repeated a stored failure");
        learn_with(
            &mut nn,
            &c,
            (false, false),
            &c.actions[i],
            (false, false),
            -0.1,
        );
    }
}

#[test]
fn cached_values_equal_fresh_values() {
    let mut rng = ChaCha8Rng::seed_from_u64(9);
    let mut cached = NnAgent::default();
    let mut fresh = NnAgent::new(NnConfig {
        cache: false,
        ..NnConfig::default()
    });
    let c = Chain::random(&mut rng, 4, 0);
    let mut joints = (false, false);
    for step in 0..120 {
        if step % 40 == 0 {
            joints = (false, false);
        }
        let s = c.state(joints.0, joints.1);
        let ctx = c.choice(&s, 0, 1);
        assert_eq!(cached.evaluate(&ctx), fresh.evaluate(&ctx), "step {step}");
        let a = c.actions[rng.random_range(0..c.actions.len())].clone();
        learn(&mut cached, &c, joints, &a);
        learn(&mut fresh, &c, joints, &a);
        joints = c.step(joints, &a).0;
        if joints == (true, true) {
            joints = (false, false);
        }
    }
    assert!(cached.stats().states < fresh.stats().states);
    assert!(cached.stats().matches < fresh.stats().matches);
}

#[test]
fn positive_only_follows_the_best_positive_match_and_skips_failures() {
    let mut nn = NnAgent::new(NnConfig {
        positive_only: true,
        ..NnConfig::default()
    });
    train(
        &mut nn,
        &[Chain::new(
            &[Y, R, W, W],
            &["small", "big", "big", "small"],
            0,
        )],
    );
    // Only the two +1 experiences are matched. On the same chain (renamed),
    // the perfect match of the revealing push wins over the unlocked pull,
    // whose revolute part is not in the initial state.
    let c = Chain::new(&[Y, R, W, W], &["small", "big", "big", "small"], 30);
    let mut rng = ChaCha8Rng::seed_from_u64(4);
    let s0 = c.state(false, false);
    let i = nn.choose(&c.choice(&s0, 3, 30), &mut rng);
    assert_eq!(c.actions[i], c.act("pushForward", &[3]));
    // Say it failed here (a broken sensor): it is skipped in this state and
    // episode, and the next best positive match is taken.
    let a = c.actions[i].clone();
    nn.learn(&Transition {
        vocab: &c.vocab,
        pre: s0.view(),
        action: &a,
        post: s0.view(),
        reward: -0.1,
        episode: 3,
    })
    .unwrap();
    let j = nn.choose(&c.choice(&s0, 3, 30), &mut rng);
    assert_ne!(j, i);
    assert!(nn.evaluate(&c.choice(&s0, 3, 30))[j].score.is_some());
    // Not skipped in another episode.
    assert_eq!(nn.choose(&c.choice(&s0, 4, 30), &mut rng), i);
}

#[test]
fn same_seed_same_run() {
    let run = |seed: u64| {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let mut world = ChaCha8Rng::seed_from_u64(100);
        let mut agent = EpsilonGreedy::new(NnAgent::default(), Epsilon::default());
        let mut log = Vec::new();
        for ep in 0..8 {
            let chain = Chain::random(&mut world, 4, 0);
            let (r, t) = run_episode(&mut agent, &chain, ep, 8, &mut rng, 200);
            log.push((r.to_bits(), t, agent.model_size()));
        }
        log
    };
    assert_eq!(run(1), run(1));
    assert_ne!(run(1), run(2));
}

#[test]
fn learns_four_box_chains() {
    // A short version of experiment A (NN only): 30 episodes, ε = exp(−3n/N).
    let mut finals = Vec::new();
    for seed in 0..3 {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let mut world = ChaCha8Rng::seed_from_u64(1000 + seed);
        let mut agent = EpsilonGreedy::new(NnAgent::default(), Epsilon::default());
        let mut rewards = Vec::new();
        for ep in 0..30 {
            let chain = Chain::random(&mut world, 4, 0);
            rewards.push(run_episode(&mut agent, &chain, ep, 30, &mut rng, 500).0);
        }
        finals.push(rewards[25..].iter().sum::<f64>() / 5.0);
        assert!(agent.model_size() > 20 && agent.model_size() < 400);
    }
    let mean = finals.iter().sum::<f64>() / finals.len() as f64;
    // The ε-limited ceiling is ≈ 3.37; random gets ≈ 0.5–0.7.
    assert!(mean > 2.5, "final-5 reward {finals:?}");
}
