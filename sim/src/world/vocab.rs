//! The relational description for the learner: a libPRADA symbols file per
//! world (formats.md §4.1) and the primitive literals of a state.
//!
//! Derived symbols (`rightTC`, `numLeft`, `leftMost`, the 21 pair
//! conjunctions, …) are only *declared* here; the engine computes them from the
//! primitives.

use super::{ActionKind, Belief, Colour, JointKind, Role, Size, World, WorldKind};

/// A ground literal as plain strings: predicate name and object names.
pub type Literal = (String, Vec<String>);

fn line(out: &mut String, name: &str, arity: usize, kind: &str, range: &str, def: Option<&str>) {
    out.push_str(&format!("{name} {arity} {kind} {range}"));
    if let Some(d) = def {
        out.push_str(" <-- ");
        out.push_str(d);
    }
    out.push('\n');
}

fn capitalised(s: &str) -> String {
    let mut c = s.chars();
    match c.next() {
        Some(f) => f.to_ascii_uppercase().to_string() + c.as_str(),
        None => String::new(),
    }
}

fn belief_symbols(out: &mut String) {
    for k in [JointKind::Rigid, JointKind::Prismatic, JointKind::Revolute] {
        line(out, k.name(), 2, "primitive", "binary", None);
    }
    line(out, "isPrismatic", 1, "primitive", "binary", None);
    line(out, "isRevolute", 1, "primitive", "binary", None);
}

/// The libPRADA symbols file of a world: one line per symbol
/// `name arity kind range [<-- definition]`, actions first, then primitives,
/// then derived symbols in dependency order.
///
/// Chain: colours yellow/red/white, sizes small/middle/big, `right(X,Y)` (Y is
/// the direct right neighbour of X), `rightTC` (transitive closure),
/// `numLeft`/`numRight` (counts), `leftMost`/`rightMost`, the 21 pair
/// conjunctions (colour×size `yellowBig`, end×colour `rightMostYellow`,
/// end×size `leftMostSmall`) and the belief literals. Furniture: Table I.
pub fn vocabulary(kind: WorldKind) -> String {
    let mut out = String::new();
    out.push_str(match kind {
        WorldKind::Chain => "# relkin kinematic-chain world (experiments.md 2.2)\n",
        WorldKind::Furniture => "# relkin furniture world (experiments.md 3.2, Table I)\n",
    });
    for a in ActionKind::ALL {
        line(&mut out, a.name(), a.arity(), "action", "binary", None);
    }
    match kind {
        WorldKind::Chain => {
            line(&mut out, "right", 2, "primitive", "binary", None);
            belief_symbols(&mut out);
            for c in Colour::CHAIN {
                line(&mut out, c.name(), 1, "primitive", "binary", None);
            }
            for s in Size::ALL {
                line(&mut out, s.name(), 1, "primitive", "binary", None);
            }
            line(
                &mut out,
                "rightTC",
                2,
                "transclosure",
                "binary",
                Some("+ right"),
            );
            line(
                &mut out,
                "numLeft",
                1,
                "count",
                "integers",
                Some("Num Y rightTC(Y X)"),
            );
            line(
                &mut out,
                "numRight",
                1,
                "count",
                "integers",
                Some("Num Y rightTC(X Y)"),
            );
            line(
                &mut out,
                "leftMost",
                1,
                "conjunction",
                "binary",
                Some("numLeft(X)=0"),
            );
            line(
                &mut out,
                "rightMost",
                1,
                "conjunction",
                "binary",
                Some("numRight(X)=0"),
            );
            for (name, def) in pair_conjunctions() {
                line(&mut out, &name, 1, "conjunction", "binary", Some(&def));
            }
        }
        WorldKind::Furniture => {
            line(&mut out, "attached", 2, "primitive", "binary", None);
            belief_symbols(&mut out);
            for p in [
                "frame",
                "plane",
                "handle",
                "knob",
                "key",
                "keyAttached",
                "singleAttached",
                "doubleAttached",
                "vertical",
                "horizontal",
            ] {
                line(&mut out, p, 1, "primitive", "binary", None);
            }
            for c in Colour::FURNITURE {
                line(&mut out, c.name(), 1, "primitive", "binary", None);
            }
        }
    }
    out
}

/// The 21 chain pair conjunctions (name, definition): 9 colour×size,
/// 6 end×colour, 6 end×size; names position·colour·size.
pub fn pair_conjunctions() -> Vec<(String, String)> {
    let mut v = Vec::new();
    for c in Colour::CHAIN {
        for s in Size::ALL {
            v.push((
                format!("{}{}", c.name(), capitalised(s.name())),
                format!("{}(X) {}(X)", c.name(), s.name()),
            ));
        }
    }
    for end in ["leftMost", "rightMost"] {
        for c in Colour::CHAIN {
            v.push((
                format!("{end}{}", capitalised(c.name())),
                format!("{end}(X) {}(X)", c.name()),
            ));
        }
    }
    for end in ["leftMost", "rightMost"] {
        for s in Size::ALL {
            v.push((
                format!("{end}{}", capitalised(s.name())),
                format!("{end}(X) {}(X)", s.name()),
            ));
        }
    }
    v
}

impl World {
    /// The primitive literals of the state (perception + `belief`), sorted:
    /// unary labels, `right`/`attached` (both orders for `attached`), belief
    /// literals (binary ones in both argument orders), `isPrismatic`/`isRevolute`.
    pub fn primitive_literals(&self, belief: &Belief) -> Vec<Literal> {
        let mut out: Vec<Literal> = Vec::new();
        let name = |p: super::PartId| self.parts()[p.index()].name.clone();
        for p in self.parts() {
            for l in p.labels() {
                out.push((l.to_string(), vec![p.name.clone()]));
            }
        }
        for c in self.connections() {
            match self.kind() {
                WorldKind::Chain => out.push(("right".into(), vec![name(c.a), name(c.b)])),
                WorldKind::Furniture => {
                    out.push(("attached".into(), vec![name(c.a), name(c.b)]));
                    out.push(("attached".into(), vec![name(c.b), name(c.a)]));
                }
            }
            let k = belief.joint(c.id).name().to_string();
            out.push((k.clone(), vec![name(c.a), name(c.b)]));
            out.push((k, vec![name(c.b), name(c.a)]));
        }
        for p in self.parts() {
            if belief.is_prismatic(p.id) {
                out.push(("isPrismatic".into(), vec![p.name.clone()]));
            }
            if belief.is_revolute(p.id) {
                out.push(("isRevolute".into(), vec![p.name.clone()]));
            }
        }
        out.sort();
        out.dedup();
        out
    }

    /// Whether a part is the frame (convenience for callers building states).
    pub fn is_frame(&self, p: super::PartId) -> bool {
        self.parts()
            .get(p.index())
            .is_some_and(|p| p.role == Role::Frame)
    }
}
