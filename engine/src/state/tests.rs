//! Unit tests of the state pool.

use super::*;
use crate::ids::SymbolId;

fn o(i: u32) -> ObjectId {
    ObjectId(i)
}

#[test]
fn index_slices_by_first_and_later_arguments() {
    let on = SymbolId(1);
    let size = SymbolId(3);
    let facts = vec![
        Fact::pred(on, [o(5), o(2)]),
        Fact::pred(on, [o(1), o(2)]),
        Fact::pred(on, [o(2), o(9)]),
        Fact::pred(on, [o(1), o(3)]),
        Fact::pred(SymbolId(0), []),
        Fact::func(size, [o(1)], 4i64),
        Fact::pred(on, [o(1), o(2)]),
    ];
    let mut pool = StatePool::new();
    let id = pool.push(facts).unwrap();
    let s = pool.view(id);
    assert_eq!(s.objects(), &[o(1), o(2), o(3), o(5), o(9)]);
    assert_eq!(s.num_facts(), 6);
    let t = s.tuples(on, 2);
    assert_eq!(t.len(), 4);
    let r = t.with_first(o(1));
    let firsts: Vec<_> = r.map(|i| t.get(i).to_vec()).collect();
    assert_eq!(firsts, vec![vec![o(1), o(2)], vec![o(1), o(3)]]);
    let seconds: Vec<_> = t
        .with_arg(1, o(2))
        .iter()
        .map(|&i| t.get(i as usize)[0])
        .collect();
    assert_eq!(seconds, vec![o(1), o(5)]);
    assert!(s.contains(on, &[o(2), o(9)]));
    assert!(!s.contains(on, &[o(9), o(2)]));
    assert!(s.contains(SymbolId(0), &[]));
    assert!(!s.contains(SymbolId(2), &[o(1)]));
    assert!(!s.contains(SymbolId(77), &[o(1)]));
    assert_eq!(s.value(size, &[o(1)]), Some(Value(4.0)));
    assert_eq!(s.value(size, &[o(2)]), None);
    assert_eq!(s.facts().count(), 6);
}

#[test]
fn conflicting_values_and_arities_are_errors_and_leave_the_pool_intact() {
    let f = SymbolId(0);
    let mut pool = StatePool::new();
    assert!(matches!(
        pool.push(vec![
            Fact::func(f, [o(1)], 1i64),
            Fact::func(f, [o(1)], 2i64)
        ]),
        Err(StateError::ConflictingValues { .. })
    ));
    assert!(matches!(
        pool.push(vec![Fact::pred(f, [o(1)]), Fact::pred(f, [o(1), o(2)])]),
        Err(StateError::ArityMismatch { .. })
    ));
    assert!(pool.is_empty());
    let id = pool.push(vec![Fact::pred(f, [o(1)])]).unwrap();
    assert!(pool.view(id).contains(f, &[o(1)]));
}
