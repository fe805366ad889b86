//! A naive fixpoint: the extension of every derived symbol straight from
//! the semantics in the module documentation, by enumerating every
//! assignment of every variable over C, one symbol at a time, stratum by
//! stratum, until nothing changes. Shares no code with the deriver.

use super::*;

/// The facts known so far: atom → value (1 for predicates).
pub(super) type Db = HashMap<GroundAtom, Value>;

/// For a `function_difference` atom with several admissible values (several
/// substitutions of the restriction with different differences), the
/// semantics says "the first one in the matcher's enumeration order", which
/// an independent oracle cannot know. The oracle asks the deriver's answer
/// through this callback and adopts it only if it is admissible; otherwise it
/// takes the smallest admissible value, so that the comparison fails.
pub(super) type Choose<'a> = &'a dyn Fn(&GroundAtom) -> Option<Value>;

fn obj(t: Term, b: &[ObjectId]) -> ObjectId {
    match t.as_var() {
        Some(v) => b[v.index()],
        None => t.as_obj().unwrap(),
    }
}

fn ground(a: &Atom, b: &[ObjectId]) -> GroundAtom {
    GroundAtom::new(a.symbol, a.args.iter().map(|&t| obj(t, b)))
}

fn holds(l: &Literal, b: &[ObjectId], db: &Db) -> bool {
    match l {
        Literal::Pred { atom, positive } => db.contains_key(&ground(atom, b)) == *positive,
        Literal::Cmp { atom, cmp, value } => db
            .get(&ground(atom, b))
            .is_some_and(|x| cmp.holds(*x, *value)),
        Literal::AnyValue { atom } => db.contains_key(&ground(atom, b)),
        Literal::Distinct(x, y) => obj(*x, b) != obj(*y, b),
        Literal::Offset { .. } => unreachable!(),
    }
}

/// Every assignment of `vars` to `objs` (the rest of `b` untouched).
fn assign(vars: &[usize], objs: &[ObjectId], b: &mut [ObjectId], f: &mut dyn FnMut(&[ObjectId])) {
    match vars.split_first() {
        None => f(b),
        Some((&v, rest)) => {
            for &o in objs {
                b[v] = o;
                assign(rest, objs, b, f);
            }
        }
    }
}

fn vars_of(lits: &[Literal]) -> BTreeSet<usize> {
    lits.iter()
        .flat_map(|l| l.vars())
        .map(|v| v.index())
        .collect()
}

fn distinct(xs: &[ObjectId]) -> bool {
    xs.iter().enumerate().all(|(i, x)| !xs[..i].contains(x))
}

/// The facts of `base` in atom order.
fn facts_of(db: &Db, base: SymbolId) -> BTreeMap<GroundAtom, Value> {
    db.iter()
        .filter(|(a, _)| a.symbol == base)
        .map(|(a, v)| (a.clone(), *v))
        .collect()
}

/// What one symbol's extension is computed from.
struct Env<'a> {
    voc: &'a Vocabulary,
    db: &'a Db,
    objs: &'a [ObjectId],
    previous: Option<&'a Db>,
    choose: Choose<'a>,
}

/// The extension of one derived symbol, straight from its definition.
fn naive_symbol(env: &Env<'_>, s: SymbolId) -> BTreeSet<(GroundAtom, Value)> {
    let (db, objs) = (env.db, env.objs);
    let sym = env.voc.symbol(s);
    let arity = sym.arity as usize;
    let own: BTreeSet<usize> = (0..arity).collect();
    let own_v: Vec<usize> = (0..arity).collect();
    let mut out = BTreeSet::new();
    let mut b = vec![ObjectId::NONE; MAX_DEFINITION_VARS];
    let head = |b: &[ObjectId]| GroundAtom::new(s, b[..arity].iter().copied());
    let one = Value(1.0);
    // Does some assignment of the body's free variables satisfy it (own
    // variables fixed in `b`)?
    let some = |body: &[Literal], b: &[ObjectId]| {
        let free: Vec<usize> = vars_of(body).difference(&own).copied().collect();
        let mut found = false;
        let mut bb = b.to_vec();
        assign(&free, objs, &mut bb, &mut |bb| {
            found |= body.iter().all(|l| holds(l, bb, db))
        });
        found
    };
    match sym.definition.as_ref().unwrap() {
        Definition::Conjunction {
            quantifier: Quantifier::Exists,
            body,
        } => {
            let vs: Vec<usize> = vars_of(body).union(&own).copied().collect();
            assign(&vs, objs, &mut b, &mut |b| {
                let d: Vec<ObjectId> = vs.iter().map(|&v| b[v]).collect();
                if (arity != 2 || distinct(&d)) && body.iter().all(|l| holds(l, b, db)) {
                    out.insert((head(b), one));
                }
            });
        }
        Definition::Clauses(clauses) => {
            for c in clauses {
                let vs: Vec<usize> = vars_of(c).union(&own).copied().collect();
                assign(&vs, objs, &mut b, &mut |b| {
                    if c.iter().all(|l| holds(l, b, db)) {
                        out.insert((head(b), one));
                    }
                });
            }
        }
        Definition::Conjunction {
            quantifier: Quantifier::All,
            body,
        } => {
            let free: Vec<usize> = vars_of(body).difference(&own).copied().collect();
            assign(&own_v, objs, &mut b, &mut |b| {
                if !distinct(&b[..arity]) {
                    return;
                }
                let mut ok = true;
                let mut bb = b.to_vec();
                assign(&free, objs, &mut bb, &mut |bb| {
                    ok &= body.iter().all(|l| holds(l, bb, db))
                });
                if ok {
                    out.insert((head(b), one));
                }
            });
        }
        Definition::TransClosure { base } => {
            let edges: BTreeSet<(ObjectId, ObjectId)> = db
                .keys()
                .filter(|a| a.symbol == *base)
                .map(|a| (a.args[0], a.args[1]))
                .collect();
            let mut r = edges.clone();
            loop {
                let more: Vec<_> = r
                    .iter()
                    .flat_map(|&(x, y)| {
                        edges
                            .iter()
                            .filter(move |e| e.0 == y)
                            .map(move |e| (x, e.1))
                    })
                    .filter(|p| !r.contains(p))
                    .collect();
                if more.is_empty() {
                    break;
                }
                r.extend(more);
            }
            for (x, y) in r {
                out.insert((GroundAtom::new(s, [x, y]), one));
            }
        }
        Definition::Count { body } => {
            let body = std::slice::from_ref(body);
            let free: Vec<usize> = vars_of(body).difference(&own).copied().collect();
            assign(&own_v, objs, &mut b, &mut |b| {
                let mut n = 0;
                let mut bb = b.to_vec();
                assign(&free, objs, &mut bb, &mut |bb| {
                    n += usize::from(holds(&body[0], bb, db))
                });
                out.insert((head(b), Value(n as f64)));
            });
        }
        Definition::Sum { base } => {
            let total = facts_of(db, *base).values().fold(0.0, |acc, v| acc + v.0);
            out.insert((GroundAtom::new(s, []), Value(total)));
        }
        Definition::Avg { base } => {
            let f = facts_of(db, *base);
            if !f.is_empty() {
                let total = f.values().fold(0.0, |acc, v| acc + v.0);
                out.insert((GroundAtom::new(s, []), Value(total / f.len() as f64)));
            }
        }
        Definition::Max { base } => {
            if let Some(m) = facts_of(db, *base).values().map(|v| v.0).reduce(f64::max) {
                out.insert((GroundAtom::new(s, []), Value(m)));
            }
        }
        Definition::FunctionReward { value, body } => {
            assign(&own_v, objs, &mut b, &mut |b| {
                let v = if some(body, b) { *value } else { Value(0.0) };
                out.insert((head(b), v));
            });
        }
        Definition::FunctionDifference {
            first,
            second,
            restriction,
        } => {
            // Every substitution of the restriction gives one admissible value
            // for its own-argument tuple; undefined values count as 0.
            let mut admissible: BTreeMap<GroundAtom, BTreeSet<Value>> = BTreeMap::new();
            let vs: Vec<usize> = vars_of(restriction).union(&own).copied().collect();
            let value = |a: &Atom, b: &[ObjectId]| db.get(&ground(a, b)).map_or(0.0, |v| v.0);
            assign(&vs, objs, &mut b, &mut |b| {
                if restriction.iter().all(|l| holds(l, b, db)) {
                    let d = value(second, b) - value(first, b);
                    admissible.entry(head(b)).or_default().insert(Value(d));
                }
            });
            for (atom, values) in admissible {
                let chosen = (env.choose)(&atom).filter(|v| values.contains(v));
                let v = chosen.unwrap_or_else(|| *values.first().expect("one value"));
                out.insert((atom, v));
            }
        }
        Definition::FunctionChange { base } => {
            for (atom, now) in facts_of(db, *base) {
                let before = env.previous.and_then(|p| p.get(&atom));
                let d = before.map_or(0.0, |b| now.0 - b.0);
                out.insert((GroundAtom::new(s, atom.args.iter().copied()), Value(d)));
            }
        }
    }
    out
}

/// All facts of the state with primitive facts `prims`: stratum by stratum,
/// re-evaluate every symbol until nothing changes. `previous` is the complete
/// previous state (for `function_change`); `choose` settles ambiguous
/// function differences (see [`Choose`]).
pub(super) fn naive_derive_with(
    voc: &Vocabulary,
    prims: &[Fact],
    previous: Option<&[Fact]>,
    choose: Choose<'_>,
) -> Vec<Fact> {
    let mut db: Db = prims
        .iter()
        .filter(|f| voc.symbol(f.atom.symbol).kind != SymbolKind::Derived)
        .map(|f| (f.atom.clone(), f.value))
        .collect();
    let previous: Option<Db> =
        previous.map(|p| p.iter().map(|f| (f.atom.clone(), f.value)).collect());
    let objs: Vec<ObjectId> = db
        .keys()
        .flat_map(|a| a.args.iter().copied())
        .collect::<BTreeSet<_>>()
        .into_iter()
        .collect();
    for stratum in voc.strata().unwrap() {
        loop {
            let mut changed = false;
            for &s in &stratum {
                let env = Env {
                    voc,
                    db: &db,
                    objs: &objs,
                    previous: previous.as_ref(),
                    choose,
                };
                let new = naive_symbol(&env, s);
                let old: BTreeSet<(GroundAtom, Value)> = db
                    .iter()
                    .filter(|(a, _)| a.symbol == s)
                    .map(|(a, v)| (a.clone(), *v))
                    .collect();
                if new != old {
                    changed = true;
                    db.retain(|a, _| a.symbol != s);
                    db.extend(new);
                }
            }
            if !changed {
                break;
            }
        }
    }
    let mut out: Vec<Fact> = db
        .into_iter()
        .map(|(atom, value)| Fact { atom, value })
        .collect();
    out.sort();
    out
}

/// [`naive_derive_with`] without a previous state, settling ambiguous
/// function differences by the smallest value.
pub(super) fn naive_derive(voc: &Vocabulary, prims: &[Fact]) -> Vec<Fact> {
    naive_derive_with(voc, prims, None, &|_| None)
}

/// A `choose` callback that proposes the value `facts` (the deriver's
/// output) gives an atom.
pub(super) fn proposed_by(facts: &[Fact]) -> impl Fn(&GroundAtom) -> Option<Value> + '_ {
    move |a| {
        facts
            .binary_search_by(|f| f.atom.cmp(a))
            .ok()
            .map(|i| facts[i].value)
    }
}
