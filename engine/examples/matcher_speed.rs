use relkin_engine::*;
use std::time::Instant;

fn main() {
    // symbols
    let names = [
        "yellow",
        "red",
        "white",
        "small",
        "middle",
        "big",
        "leftMost",
        "rightMost",
        "isRevolute",
        "isPrismatic",
        "right",
        "rightTC",
        "rigid",
        "revolute",
        "prismatic",
    ];
    let mut voc = Vocabulary::new();
    let ids: Vec<SymbolId> = names
        .iter()
        .map(|n| {
            voc.declare(
                n,
                if ["right", "rightTC", "rigid", "revolute", "prismatic"].contains(n) {
                    2
                } else {
                    1
                },
                SymbolKind::Primitive,
                Range::Binary,
            )
            .unwrap()
        })
        .collect();
    let s = |n: &str| ids[names.iter().position(|x| *x == n).unwrap()];
    let mut pool = StatePool::new();
    let mut seed = 12345u64;
    let mut rnd = || {
        seed ^= seed << 13;
        seed ^= seed >> 7;
        seed ^= seed << 17;
        seed
    };
    let n = 10u32;
    for _ in 0..10000 {
        let mut f = Vec::new();
        let k = (rnd() % (n as u64 - 2)) as u32;
        for i in 0..n {
            let o = ObjectId(i);
            f.push(Fact::pred(
                if i == k {
                    s("yellow")
                } else if i == k + 1 {
                    s("red")
                } else {
                    s("white")
                },
                [o],
            ));
            f.push(Fact::pred(
                [s("small"), s("middle"), s("big")][(rnd() % 3) as usize],
                [o],
            ));
            if i + 1 < n {
                f.push(Fact::pred(s("right"), [o, ObjectId(i + 1)]));
                let rel = if i == n - 2 && rnd() % 2 == 0 {
                    "revolute"
                } else {
                    "rigid"
                };
                f.push(Fact::pred(s(rel), [o, ObjectId(i + 1)]));
                f.push(Fact::pred(s(rel), [ObjectId(i + 1), o]));
                if rel == "revolute" {
                    f.push(Fact::pred(s("isRevolute"), [o]));
                    f.push(Fact::pred(s("isRevolute"), [ObjectId(i + 1)]));
                }
            }
            for j in i + 1..n {
                f.push(Fact::pred(s("rightTC"), [o, ObjectId(j)]));
            }
        }
        f.push(Fact::pred(s("leftMost"), [ObjectId(0)]));
        f.push(Fact::pred(s("rightMost"), [ObjectId(n - 1)]));
        pool.push(f).unwrap();
    }
    let v = |i| Term::var(VarId(i));
    let p = |n: &str, a: &[Term]| Literal::pos(Atom::new(s(n), a.iter().copied()));
    let q = |n: &str, a: &[Term]| Literal::neg(Atom::new(s(n), a.iter().copied()));
    let ctxs: Vec<(Vec<Literal>, usize)> = vec![
        (
            vec![
                p("yellow", &[v(0)]),
                p("right", &[v(0), v(1)]),
                p("red", &[v(1)]),
                p("rigid", &[v(0), v(1)]),
                p("isRevolute", &[v(2)]),
                q("rightMost", &[v(2)]),
            ],
            3,
        ),
        (
            vec![
                p("rightMost", &[v(0)]),
                p("right", &[v(1), v(0)]),
                p("rigid", &[v(0), v(1)]),
                q("revolute", &[v(0), v(1)]),
            ],
            2,
        ),
        (
            vec![
                p("white", &[v(0)]),
                p("rightTC", &[v(0), v(1)]),
                p("yellow", &[v(1)]),
                p("right", &[v(1), v(2)]),
                p("red", &[v(2)]),
                q("big", &[v(2)]),
                q("isRevolute", &[v(1)]),
                p("rigid", &[v(1), v(2)]),
            ],
            3,
        ),
        (
            vec![
                p("big", &[v(0)]),
                p("rightTC", &[v(1), v(0)]),
                p("leftMost", &[v(1)]),
                q("small", &[v(1)]),
            ],
            2,
        ),
    ];
    let mut total = 0usize;
    let mut tests = 0usize;
    let t0 = Instant::now();
    for (ctx, nv) in &ctxs {
        let mut lits = ctx.clone();
        for d in 1..*nv as u32 {
            lits.push(Literal::Distinct(v(d), v(0)));
        }
        let query = Query::with_stats(
            &lits,
            *nv,
            &[VarId(0)],
            NegationMode::Existential,
            &pool.view(StateId(0)),
        )
        .unwrap();
        let mut b = query.new_binding();
        let mut out = query.new_binding();
        for id in pool.ids() {
            for a in 0..n {
                b[0] = ObjectId(a);
                if query.unique(pool.view(id), &mut b, &mut out) == Unique::One {
                    total += 1;
                }
                tests += 1;
            }
        }
    }
    let dt = t0.elapsed();
    println!(
        "{} tests, {} unique, {:.1} ns/test, facts/state {}",
        tests,
        total,
        dt.as_nanos() as f64 / tests as f64,
        pool.view(StateId(0)).num_facts()
    );
}
