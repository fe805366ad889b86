//! Cartesian products of small domains: the argument tuples that
//! enumerations of ground actions and lifted atoms walk through.

/// Every tuple with its `k`-th element from `doms[k]`, in lexicographic
/// order (one empty tuple for no domains, none if a domain is empty).
///
/// ```
/// use relkin_engine::tuples::product;
/// let t = product(&[&[1, 2][..], &[7][..], &[3, 4][..]]);
/// assert_eq!(t, vec![vec![1, 7, 3], vec![1, 7, 4], vec![2, 7, 3], vec![2, 7, 4]]);
/// assert_eq!(product::<u32>(&[]), vec![Vec::<u32>::new()]);
/// assert!(product(&[&[1][..], &[][..]]).is_empty());
/// ```
pub fn product<T: Copy>(doms: &[&[T]]) -> Vec<Vec<T>> {
    let mut out: Vec<Vec<T>> = vec![Vec::new()];
    for d in doms {
        let mut next = Vec::with_capacity(out.len() * d.len());
        for p in &out {
            for &o in d.iter() {
                let mut q = p.clone();
                q.push(o);
                next.push(q);
            }
        }
        out = next;
    }
    out
}
