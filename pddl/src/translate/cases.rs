//! Equality cases: the ways the variables of a schema can denote the same
//! or different objects, where that matters.
//!
//! NID rules bind their deictic references to objects other than the
//! action's arguments, and a rule's outcome literals name atoms that are the
//! same or different depending on the binding (`(not (clear ?y)) (clear ?x)`
//! when `?x = ?y`). So a schema is split by the equalities that matter:
//! variables that are compared (`=`), a free parameter and an action
//! argument that could be the same object, and the arguments of an added
//! and a deleted atom of the same predicate. Each connected group of such
//! pairs is split into all its partitions into classes of equal variables
//! (types and constants permitting); every binding of the schema falls in
//! exactly one case.

use crate::ir::{TypeId, Types};
use relkin_engine::ObjectId;

/// What a variable of a schema is, for the rules.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Role {
    /// An argument of the action (at its first position in the pattern).
    Action(usize),
    /// A parameter bound from the state: a deictic reference.
    Free,
    /// A constant of the domain, as a variable with a guard.
    Const(ObjectId),
}

/// A variable of a schema at the rule level.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct RuleVar {
    /// Its type.
    pub ty: TypeId,
    /// Its role.
    pub role: Role,
}

/// One equality case: the class of every variable.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Case {
    /// Per variable: the representative of its class (itself if alone).
    pub rep: Vec<usize>,
    /// Per representative: the class's type (the most specific).
    pub ty: Vec<TypeId>,
    /// Per representative: the class's constant, if it holds one.
    pub constant: Vec<Option<ObjectId>>,
    /// Pairs of representatives that must differ (a `!=` literal).
    pub distinct: Vec<(usize, usize)>,
}

/// Can two variables denote the same object?
pub fn compatible(types: &Types, a: &RuleVar, b: &RuleVar) -> bool {
    match (a.role, b.role) {
        (Role::Const(x), Role::Const(y)) => x == y,
        (Role::Const(_), _) => types.is_subtype(a.ty, b.ty),
        (_, Role::Const(_)) => types.is_subtype(b.ty, a.ty),
        _ => types.meet(a.ty, b.ty).is_some(),
    }
}

fn find(parent: &mut [usize], x: usize) -> usize {
    let mut r = x;
    while parent[r] != r {
        r = parent[r];
    }
    parent[x] = r;
    r
}

/// All cases for the variables `vars` and the pairs that matter, at most
/// `cap` (`None` if there are more).
pub fn cases(
    types: &Types,
    vars: &[RuleVar],
    pairs: &[(usize, usize)],
    cap: usize,
) -> Option<Vec<Case>> {
    let n = vars.len();
    let mut parent: Vec<usize> = (0..n).collect();
    for &(a, b) in pairs {
        let (x, y) = (find(&mut parent, a), find(&mut parent, b));
        if x != y {
            parent[x.max(y)] = x.min(y);
        }
    }
    let mut components: Vec<Vec<usize>> = Vec::new();
    for v in 0..n {
        let r = find(&mut parent, v);
        if r == v {
            components.push(vec![v]);
        } else {
            components
                .iter_mut()
                .find(|c| c[0] == r)
                .expect("root first")
                .push(v);
        }
    }
    // Per component: its partitions, as class lists.
    let mut per: Vec<Vec<Vec<Vec<usize>>>> = Vec::new();
    let mut total = 1usize;
    for comp in &components {
        let mut parts = Vec::new();
        let mut classes: Vec<Vec<usize>> = Vec::new();
        partitions(types, vars, comp, 0, &mut classes, &mut parts, cap)?;
        total = total.checked_mul(parts.len()).filter(|&t| t <= cap)?;
        per.push(parts);
    }
    let _ = total;
    let mut out = Vec::new();
    let mut choice = vec![0usize; per.len()];
    loop {
        out.push(build(types, vars, &per, &choice));
        // Next combination.
        let mut k = 0;
        loop {
            if k == per.len() {
                return Some(out);
            }
            choice[k] += 1;
            if choice[k] < per[k].len() {
                break;
            }
            choice[k] = 0;
            k += 1;
        }
    }
}

/// Enumerate the partitions of `comp[k..]` extending `classes`.
fn partitions(
    types: &Types,
    vars: &[RuleVar],
    comp: &[usize],
    k: usize,
    classes: &mut Vec<Vec<usize>>,
    out: &mut Vec<Vec<Vec<usize>>>,
    cap: usize,
) -> Option<()> {
    let Some(&v) = comp.get(k) else {
        if out.len() >= cap {
            return None;
        }
        out.push(classes.clone());
        return Some(());
    };
    for i in 0..classes.len() {
        if classes[i]
            .iter()
            .all(|&u| compatible(types, &vars[u], &vars[v]))
        {
            classes[i].push(v);
            partitions(types, vars, comp, k + 1, classes, out, cap)?;
            classes[i].pop();
        }
    }
    classes.push(vec![v]);
    partitions(types, vars, comp, k + 1, classes, out, cap)?;
    classes.pop();
    Some(())
}

fn build(types: &Types, vars: &[RuleVar], per: &[Vec<Vec<Vec<usize>>>], choice: &[usize]) -> Case {
    let n = vars.len();
    let mut case = Case {
        rep: (0..n).collect(),
        ty: vars.iter().map(|v| v.ty).collect(),
        constant: vars
            .iter()
            .map(|v| match v.role {
                Role::Const(o) => Some(o),
                _ => None,
            })
            .collect(),
        distinct: Vec::new(),
    };
    for (parts, &c) in per.iter().zip(choice) {
        let classes = &parts[c];
        let mut reps = Vec::new();
        for class in classes {
            // The representative: the action argument first in the pattern,
            // else the constant, else the lowest variable.
            let rep = *class
                .iter()
                .min_by_key(|&&u| match vars[u].role {
                    Role::Action(p) => (0, p, u),
                    Role::Const(_) => (1, 0, u),
                    Role::Free => (2, 0, u),
                })
                .expect("non-empty class");
            let mut ty = vars[rep].ty;
            for &u in class {
                case.rep[u] = rep;
                if matches!(vars[u].role, Role::Const(_)) {
                    ty = vars[u].ty;
                    case.constant[rep] = case.constant[u];
                } else if let Some(m) = types.meet(ty, vars[u].ty)
                    && case.constant[rep].is_none()
                {
                    ty = m;
                }
            }
            case.ty[rep] = ty;
            reps.push(rep);
        }
        for (i, &a) in reps.iter().enumerate() {
            for &b in &reps[i + 1..] {
                let (va, vb) = (&vars[a], &vars[b]);
                let action_a = matches!(va.role, Role::Action(_));
                let action_b = matches!(vb.role, Role::Action(_));
                // A deictic reference differs from the action's arguments
                // by the semantics of NID rules; two constants differ; two
                // variables of unrelated types cannot meet.
                let implied = action_a != action_b
                    || (case.constant[a].is_some() && case.constant[b].is_some())
                    || !compatible(
                        types,
                        &RuleVar {
                            ty: case.ty[a],
                            role: va.role,
                        },
                        &RuleVar {
                            ty: case.ty[b],
                            role: vb.role,
                        },
                    );
                if !implied {
                    case.distinct.push((a.min(b), a.max(b)));
                }
            }
        }
    }
    case.distinct.sort();
    case
}

#[cfg(test)]
mod tests {
    use super::*;

    fn types() -> Types {
        // object, block < object, robot < object
        Types {
            names: vec!["object".into(), "block".into(), "robot".into()],
            parent: vec![None, Some(TypeId(0)), Some(TypeId(0))],
            predicate: vec![None; 3],
        }
    }

    #[test]
    fn three_compared_variables_have_five_cases() {
        let t = types();
        let b = |r| RuleVar {
            ty: TypeId(1),
            role: r,
        };
        let vars = [b(Role::Action(0)), b(Role::Action(1)), b(Role::Action(2))];
        let cs = cases(&t, &vars, &[(0, 1), (1, 2)], 100).unwrap();
        assert_eq!(cs.len(), 5);
        // All separate: every pair differs.
        let sep = cs.iter().find(|c| c.rep == vec![0, 1, 2]).unwrap();
        assert_eq!(sep.distinct, vec![(0, 1), (0, 2), (1, 2)]);
        assert!(cases(&t, &vars, &[(0, 1), (1, 2)], 4).is_none());
    }

    #[test]
    fn unrelated_types_never_meet_and_drefs_differ_from_action_arguments() {
        let t = types();
        let vars = [
            RuleVar {
                ty: TypeId(1),
                role: Role::Action(0),
            },
            RuleVar {
                ty: TypeId(2),
                role: Role::Free,
            },
            RuleVar {
                ty: TypeId(0),
                role: Role::Free,
            },
        ];
        // Block and robot cannot meet; the object-typed free variable may
        // be the action's block or the robot: {0}{1}{2}, {0,2}{1}, {0}{1,2}.
        let cs = cases(&t, &vars, &[(0, 1), (0, 2)], 100).unwrap();
        assert_eq!(cs.len(), 3);
        for c in &cs {
            assert!(c.distinct.iter().all(|&(a, b)| !(a == 0 && b != 0)));
        }
        let merged = cs.iter().find(|c| c.rep[2] == 0).unwrap();
        assert_eq!(merged.ty[0], TypeId(1));
    }
}
