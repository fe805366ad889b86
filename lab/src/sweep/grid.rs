//! The grid's cells: their order, stable ids and folders.
//!
//! A cell's id hashes the parameters the spec sets for it (fixed and swept,
//! not the defaults), so it does not depend on the order of the file, on the
//! other cells or on the cell's index: growing a grid keeps the results of
//! the cells it had. Changing a fixed parameter makes new cells.

use super::spec::{EXPERIMENT, Spec};
use super::value::Value;
use std::collections::BTreeMap;

/// Index of a cell in the grid's order (the first axis varies slowest);
/// the Slurm array index.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub struct CellIndex(pub u32);

/// One cell of a sweep.
#[derive(Clone, Debug, PartialEq)]
pub struct Cell {
    /// Position in the grid.
    pub index: CellIndex,
    /// Stable id, `<experiment>-<12 hex digits>`; the cell's folder name.
    pub id: String,
    /// The parameters the spec sets for this cell (fixed and swept).
    pub params: BTreeMap<String, Value>,
}

impl Cell {
    /// The experiment the cell runs.
    pub fn experiment(&self) -> &str {
        self.params
            .get(EXPERIMENT)
            .and_then(Value::as_str)
            .unwrap_or("")
    }
}

/// 64-bit FNV-1a: a fixed, documented hash, so ids never change with the
/// compiler or platform.
pub fn fnv1a(bytes: &[u8]) -> u64 {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for &b in bytes {
        h ^= u64::from(b);
        h = h.wrapping_mul(0x0000_0100_0000_01b3);
    }
    h
}

/// SplitMix64's finaliser: spreads FNV's weak last bytes over every bit,
/// so ids of neighbouring cells do not look alike.
fn mix64(mut z: u64) -> u64 {
    z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
    z ^ (z >> 31)
}

/// The id of a cell with these parameters: `<experiment>-` and 12 hex
/// digits of [`fnv1a`] (finalised) over the lines `name=canonical value`
/// in name order.
pub fn cell_id(params: &BTreeMap<String, Value>) -> String {
    let mut text = String::new();
    for (k, v) in params {
        text.push_str(k);
        text.push('=');
        text.push_str(&v.canonical());
        text.push('\n');
    }
    let exp: String = params
        .get(EXPERIMENT)
        .map(|v| v.to_string())
        .unwrap_or_default()
        .chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() || c == '_' {
                c
            } else {
                '_'
            }
        })
        .collect();
    format!("{exp}-{:012x}", mix64(fnv1a(text.as_bytes())) >> 16)
}

/// Every cell of a spec, in grid order.
pub fn cells(spec: &Spec) -> Vec<Cell> {
    let n = spec.cell_count();
    let mut out = Vec::with_capacity(n);
    for i in 0..n {
        let mut params: BTreeMap<String, Value> = spec.fixed.iter().cloned().collect();
        // Mixed radix, the last axis fastest.
        let mut rest = i;
        for axis in spec.grid.iter().rev() {
            let len = axis.values.len();
            params.insert(axis.name.clone(), axis.values[rest % len].clone());
            rest /= len;
        }
        out.push(Cell {
            index: CellIndex(i as u32),
            id: cell_id(&params),
            params,
        });
    }
    out
}

/// A digest of the cell list (ids in order): a job array submitted for one
/// list refuses to run a spec that has since changed.
pub fn fingerprint(cells: &[Cell]) -> String {
    let mut text = String::new();
    for c in cells {
        text.push_str(&c.id);
        text.push('\n');
    }
    format!("{:016x}", fnv1a(text.as_bytes()))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sweep::kind::Kinds;
    use crate::sweep::spec::parse;
    use std::path::Path;

    fn spec(text: &str) -> Spec {
        parse(text, Path::new("s.toml"), &Kinds::builtin()).unwrap()
    }

    #[test]
    fn the_first_axis_varies_slowest() {
        let s = spec("name='t'\n[grid]\nexperiment=['chain','furniture']\nseed=[1,2,3]\n");
        let c = cells(&s);
        assert_eq!(c.len(), 6);
        let v: Vec<(String, i64)> = c
            .iter()
            .map(|c| {
                (
                    c.experiment().to_string(),
                    c.params["seed"].as_i64().unwrap(),
                )
            })
            .collect();
        assert_eq!(v[0], ("chain".into(), 1));
        assert_eq!(v[2], ("chain".into(), 3));
        assert_eq!(v[3], ("furniture".into(), 1));
        assert!(
            c.iter()
                .enumerate()
                .all(|(i, c)| c.index == CellIndex(i as u32))
        );
    }

    #[test]
    fn ids_depend_on_the_parameters_only() {
        let a = cells(&spec(
            "name='a'\n[fixed]\nepisodes=4\n[grid]\nexperiment=['chain','furniture']\nseed=[1,2]\n",
        ));
        // Other order, another name, a longer grid, the seed as a range.
        let b = cells(&spec(
            "name='b'\n[grid]\nseed={from=0,to=2}\nexperiment=['furniture','chain']\n[fixed]\nepisodes=4\n",
        ));
        for c in &a {
            let twin = b.iter().find(|x| x.params == c.params).unwrap();
            assert_eq!(twin.id, c.id);
        }
        let mut ids: Vec<&str> = b.iter().map(|c| c.id.as_str()).collect();
        ids.sort_unstable();
        ids.dedup();
        assert_eq!(ids.len(), b.len(), "distinct cells, distinct ids");
        // A changed fixed parameter makes new cells.
        let c = cells(&spec(
            "name='a'\n[fixed]\nepisodes=5\n[grid]\nexperiment=['chain','furniture']\nseed=[1,2]\n",
        ));
        assert!(c.iter().all(|x| a.iter().all(|y| y.id != x.id)));
    }

    #[test]
    fn ids_are_fixed_forever() {
        // A golden value: changing the id scheme orphans every stored result.
        let mut p = BTreeMap::new();
        p.insert("experiment".to_string(), Value::Str("chain".into()));
        p.insert("seed".to_string(), Value::Int(3));
        p.insert("alpha".to_string(), Value::Float(1e-5));
        assert_eq!(fnv1a(b"a"), 0xaf63_dc4c_8601_ec8c);
        // Computed independently (Python) from the documented scheme.
        assert_eq!(cell_id(&p), "chain-a8497f2d39fc");
    }
}
