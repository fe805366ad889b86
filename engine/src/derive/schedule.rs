//! The evaluation schedule: strongly connected components of the dependency
//! graph between derived symbols, grouped into levels.

use super::compile::{compile_once, compile_recursive};
use super::plan::{Kind, Level, Unit};
use crate::ids::SymbolId;
use crate::vocab::{VocabError, Vocabulary};

/// Compile every derived symbol of `vocab` (`derived[s]`: is `s` derived?)
/// into levels: every strongly connected component of the dependency graph
/// gets a level one above the highest level of the components it reads.
/// Also returns whether some definition uses `function_change`.
pub(super) fn schedule(
    vocab: &Vocabulary,
    derived: &[bool],
) -> Result<(Vec<Level>, bool), VocabError> {
    let n = vocab.num_symbols();
    // Dependency graph between derived symbols.
    let mut deps: Vec<Vec<usize>> = vec![Vec::new(); n];
    for (id, s) in vocab.symbols() {
        if let Some(def) = s.definition.as_ref().filter(|_| derived[id.index()]) {
            let mut d: Vec<usize> = def
                .dependencies()
                .into_iter()
                .map(|(q, _)| q.index())
                .filter(|&q| q < n && derived[q])
                .collect();
            d.sort_unstable();
            d.dedup();
            deps[id.index()] = d;
        }
    }
    let nodes: Vec<usize> = (0..n).filter(|&i| derived[i]).collect();
    let components = tarjan(n, &nodes, &deps);

    let mut comp_of = vec![usize::MAX; n];
    for (c, members) in components.iter().enumerate() {
        for &p in members {
            comp_of[p] = c;
        }
    }
    let mut level_of = vec![0usize; components.len()];
    let mut levels: Vec<Level> = Vec::new();
    let mut uses_previous = false;
    for (c, members) in components.iter().enumerate() {
        // Tarjan emits components after everything they depend on.
        let level = members
            .iter()
            .flat_map(|&p| deps[p].iter())
            .filter(|&&q| comp_of[q] != c)
            .map(|&q| level_of[comp_of[q]] + 1)
            .max()
            .unwrap_or(0);
        level_of[c] = level;
        let recursive = members.len() > 1 || deps[members[0]].contains(&members[0]);
        let unit = if recursive {
            let scc: Vec<SymbolId> = members.iter().map(|&p| SymbolId::from(p)).collect();
            Unit::Fixpoint(compile_recursive(vocab, &scc)?)
        } else {
            let head = SymbolId::from(members[0]);
            let eval = compile_once(vocab, head)?;
            uses_previous |= matches!(eval.kind, Kind::Change { .. });
            Unit::Once(eval)
        };
        if levels.len() <= level {
            levels.resize_with(level + 1, Level::default);
        }
        let l = &mut levels[level];
        l.units.push(unit);
        for &p in members {
            if let Some(def) = vocab.symbol(SymbolId::from(p)).definition.as_ref() {
                l.reads
                    .extend(def.dependencies().into_iter().map(|(q, _)| q));
            }
        }
    }
    for l in &mut levels {
        l.reads.sort_unstable();
        l.reads.dedup();
    }
    Ok((levels, uses_previous))
}

/// Strongly connected components (Tarjan), each emitted after all components
/// it has edges to.
fn tarjan(n: usize, nodes: &[usize], edges: &[Vec<usize>]) -> Vec<Vec<usize>> {
    struct T<'a> {
        edges: &'a [Vec<usize>],
        index: Vec<usize>,
        low: Vec<usize>,
        on_stack: Vec<bool>,
        stack: Vec<usize>,
        next: usize,
        out: Vec<Vec<usize>>,
    }
    fn visit(t: &mut T<'_>, v: usize) {
        t.index[v] = t.next;
        t.low[v] = t.next;
        t.next += 1;
        t.stack.push(v);
        t.on_stack[v] = true;
        for &w in &t.edges[v] {
            if t.index[w] == usize::MAX {
                visit(t, w);
                t.low[v] = t.low[v].min(t.low[w]);
            } else if t.on_stack[w] {
                t.low[v] = t.low[v].min(t.index[w]);
            }
        }
        if t.low[v] == t.index[v] {
            let mut comp = Vec::new();
            while let Some(w) = t.stack.pop() {
                t.on_stack[w] = false;
                comp.push(w);
                if w == v {
                    break;
                }
            }
            comp.sort_unstable();
            t.out.push(comp);
        }
    }
    let mut t = T {
        edges,
        index: vec![usize::MAX; n],
        low: vec![0; n],
        on_stack: vec![false; n],
        stack: Vec::new(),
        next: 0,
        out: Vec::new(),
    };
    for &v in nodes {
        if t.index[v] == usize::MAX {
            visit(&mut t, v);
        }
    }
    t.out
}
