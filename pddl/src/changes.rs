//! Distributions of changes (atoms added and deleted), shared by the
//! simulator (over ground atoms) and the translation (over lifted atoms).

use crate::parse::PROBABILITY_TOLERANCE;
use std::collections::BTreeMap;

/// The atoms an outcome adds and deletes (sorted, without duplicates).
#[derive(Clone, Debug, PartialEq, Eq, PartialOrd, Ord)]
pub struct Change<A> {
    /// Added atoms.
    pub adds: Vec<A>,
    /// Deleted atoms.
    pub dels: Vec<A>,
}

impl<A> Default for Change<A> {
    fn default() -> Self {
        Change {
            adds: Vec::new(),
            dels: Vec::new(),
        }
    }
}

impl<A: Ord + Clone> Change<A> {
    /// Adding one atom.
    pub fn add(a: A) -> Change<A> {
        Change {
            adds: vec![a],
            dels: Vec::new(),
        }
    }
    /// Deleting one atom.
    pub fn del(a: A) -> Change<A> {
        Change {
            adds: Vec::new(),
            dels: vec![a],
        }
    }
    /// Both changes at once.
    pub fn union(&self, other: &Change<A>) -> Change<A> {
        let mut c = Change {
            adds: self.adds.iter().chain(&other.adds).cloned().collect(),
            dels: self.dels.iter().chain(&other.dels).cloned().collect(),
        };
        c.normalize();
        c
    }
    /// Sort and deduplicate.
    pub fn normalize(&mut self) {
        self.adds.sort();
        self.adds.dedup();
        self.dels.sort();
        self.dels.dedup();
    }
}

/// A distribution of changes.
pub type Dist<A> = Vec<(f64, Change<A>)>;

/// Sum the probabilities of equal keys; sorted by key.
pub fn merge<K: Ord>(d: impl IntoIterator<Item = (f64, K)>) -> Vec<(f64, K)> {
    let mut m: BTreeMap<K, f64> = BTreeMap::new();
    for (p, k) in d {
        *m.entry(k).or_insert(0.0) += p;
    }
    m.into_iter().map(|(k, p)| (p, k)).collect()
}

/// Two independent parts together (`None` if there would be more than `cap`
/// combinations).
pub fn combine<A: Ord + Clone>(a: &Dist<A>, b: &Dist<A>, cap: usize) -> Option<Dist<A>> {
    if a.len().saturating_mul(b.len()) > cap {
        return None;
    }
    let mut out = Vec::with_capacity(a.len() * b.len());
    for (p, x) in a {
        for (q, y) in b {
            out.push((p * q, x.union(y)));
        }
    }
    Some(merge(out))
}

/// One of the branches (each a probability and its distribution), or no
/// change with the remaining probability if it exceeds the tolerance
/// (`None` if there would be more than `cap` outcomes).
pub fn mix<A: Ord + Clone>(branches: Vec<(f64, Dist<A>)>, cap: usize) -> Option<Dist<A>> {
    let mut out = Vec::new();
    let mut sum = 0.0;
    for (p, d) in branches {
        sum += p;
        out.extend(d.into_iter().map(|(q, c)| (p * q, c)));
    }
    if 1.0 - sum > PROBABILITY_TOLERANCE {
        out.push((1.0 - sum, Change::default()));
    }
    (out.len() <= cap).then(|| merge(out))
}
