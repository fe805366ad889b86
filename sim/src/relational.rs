//! The worlds' relational states in the engine's terms, typed end to end:
//! the engine vocabulary of a world is declared once through the engine's
//! API (actions, the primitive predicates of [`Pred::of_world`], the derived
//! symbols), with lookup tables from [`Pred`], [`ActionKind`] and part index
//! to engine ids; a state is then built from [`World::primitive_facts`] by
//! table lookups, without any text.

use crate::Simulator;
use crate::error::SimError;
use crate::world::{Action, ActionKind, Belief, Colour, Pred, Size, World, WorldKind};
use crate::world::{ConnId, JointKind, Label, PartId};
use relkin_engine::io::Goal;
use relkin_engine::{
    Atom, Cmp, Definition, Deriver, Fact, GroundAtom, Literal, ObjectId, Quantifier, Range, State,
    SymbolId, SymbolKind, Term, Value, VarId, VocabError, Vocabulary,
};
use thiserror::Error;

/// Largest number of parts of any object (a 4-element cupboard with keys has
/// 1 + 4·3 = 13; chains go up to 20 here): object names "10", "11", … up to
/// this many are interned when the vocabulary is built, so that it never
/// changes afterwards and can be shared between threads.
pub const MAX_OBJECTS: usize = 64;

/// Errors of the relational layer.
#[derive(Debug, Error)]
pub enum RelationalError {
    /// The world's vocabulary could not be declared or derived (a bug).
    #[error("world vocabulary: {0}")]
    Vocabulary(String),
    /// A fact or action the world's vocabulary has no symbol or object for.
    #[error("{0}")]
    Unknown(String),
    /// A state could not be built.
    #[error("state: {0}")]
    State(String),
    /// A simulator error.
    #[error(transparent)]
    Sim(#[from] SimError),
}

impl From<VocabError> for RelationalError {
    fn from(e: VocabError) -> Self {
        RelationalError::Vocabulary(e.to_string())
    }
}

/// A world's vocabulary and derivation, shared by every episode, with the
/// tables from the world's typed facts and actions to engine ids.
#[derive(Clone, Debug)]
pub struct Relational {
    kind: WorldKind,
    vocab: Vocabulary,
    deriver: Deriver,
    preds: [Option<SymbolId>; Pred::COUNT],
    actions: [SymbolId; 12],
    objects: Vec<ObjectId>,
}

/// The first conjunct of a chain pair conjunction.
enum First {
    /// A label (the colour of `yellowBig`).
    Label(Label),
    /// An end predicate (`leftMost`, `rightMost`).
    End(&'static str),
}

/// The 21 chain pair conjunctions `(name, first, second)` in declaration
/// order: 9 colour×size (`yellowBig`), 6 end×colour (`rightMostYellow`),
/// 6 end×size (`leftMostSmall`).
fn pair_conjunctions() -> Vec<(String, First, Label)> {
    fn cap(s: &str) -> String {
        let mut c = s.chars();
        c.next()
            .map(|f| f.to_ascii_uppercase().to_string() + c.as_str())
            .unwrap_or_default()
    }
    let mut v = Vec::new();
    for c in Colour::CHAIN {
        for s in Size::ALL {
            let name = format!("{}{}", c.name(), cap(s.name()));
            v.push((name, First::Label(Label::Colour(c)), Label::Size(s)));
        }
    }
    let colours = Colour::CHAIN.map(Label::Colour);
    let sizes = Size::ALL.map(Label::Size);
    for group in [&colours[..], &sizes[..]] {
        for end in ["leftMost", "rightMost"] {
            for &l in group {
                v.push((format!("{end}{}", cap(l.name())), First::End(end), l));
            }
        }
    }
    v
}

fn var(i: u32) -> Term {
    Term::var(VarId(i))
}

fn pos(s: SymbolId, args: impl IntoIterator<Item = Term>) -> Literal {
    Literal::pos(Atom::new(s, args))
}

/// Declare the chain world's derived symbols: `rightTC` (transitive closure
/// of `right`), `numLeft`/`numRight` (counts), `leftMost`/`rightMost`
/// (`numLeft(X)=0`, `numRight(X)=0`) and the 21 pair conjunctions.
fn declare_chain_derived(v: &mut Vocabulary) -> Result<(), RelationalError> {
    let sym = |v: &Vocabulary, n: &str| {
        v.lookup(n)
            .ok_or_else(|| RelationalError::Vocabulary(format!("no symbol `{n}`")))
    };
    let right = sym(v, "right")?;
    let tc = v.declare("rightTC", 2, SymbolKind::Derived, Range::Binary)?;
    v.set_definition(tc, Definition::TransClosure { base: right });
    let mut ends = Vec::new();
    for (count, end, (a, b)) in [
        ("numLeft", "leftMost", (1, 0)),
        ("numRight", "rightMost", (0, 1)),
    ] {
        let n = v.declare(count, 1, SymbolKind::Derived, Range::Integers)?;
        let body = pos(tc, [var(a), var(b)]);
        v.set_definition(n, Definition::Count { body });
        ends.push((end, n));
    }
    for (end, n) in ends {
        let e = v.declare(end, 1, SymbolKind::Derived, Range::Binary)?;
        let body = vec![Literal::Cmp {
            atom: Atom::new(n, [var(0)]),
            cmp: Cmp::Eq,
            value: Value::from(0i64),
        }];
        v.set_definition(
            e,
            Definition::Conjunction {
                quantifier: Quantifier::Exists,
                body,
            },
        );
    }
    for (name, first, second) in pair_conjunctions() {
        let first = match first {
            First::Label(l) => sym(v, l.name())?,
            First::End(end) => sym(v, end)?,
        };
        let second = sym(v, second.name())?;
        let s = v.declare(&name, 1, SymbolKind::Derived, Range::Binary)?;
        v.set_definition(
            s,
            Definition::Conjunction {
                quantifier: Quantifier::Exists,
                body: vec![pos(first, [var(0)]), pos(second, [var(0)])],
            },
        );
    }
    Ok(())
}

impl Relational {
    /// The relational layer of a world: its vocabulary (the 12 actions, the
    /// world's primitive predicates, the derived symbols; objects "10"…
    /// pre-interned) and the derivation.
    pub fn new(kind: WorldKind) -> Result<Relational, RelationalError> {
        let mut vocab = Vocabulary::new();
        let mut actions = [SymbolId(0); 12];
        for a in ActionKind::ALL {
            actions[a.index()] = vocab.declare(
                a.name(),
                a.arity() as u32,
                SymbolKind::Action,
                Range::Binary,
            )?;
        }
        let mut preds = [None; Pred::COUNT];
        for p in Pred::of_world(kind) {
            preds[p.index()] = Some(vocab.declare(
                p.name(),
                p.arity() as u32,
                SymbolKind::Primitive,
                Range::Binary,
            )?);
        }
        if kind == WorldKind::Chain {
            declare_chain_derived(&mut vocab)?;
        }
        let objects = (0..MAX_OBJECTS)
            .map(|i| vocab.intern_object(&World::object_name_of(PartId(i as u32))))
            .collect();
        let deriver =
            Deriver::new(&vocab).map_err(|e| RelationalError::Vocabulary(e.to_string()))?;
        Ok(Relational {
            kind,
            vocab,
            deriver,
            preds,
            actions,
            objects,
        })
    }

    /// The world kind.
    pub fn kind(&self) -> WorldKind {
        self.kind
    }

    /// The vocabulary (symbols and pre-interned objects).
    pub fn vocab(&self) -> &Vocabulary {
        &self.vocab
    }

    /// The derivation of the vocabulary's derived symbols.
    pub fn deriver(&self) -> &Deriver {
        &self.deriver
    }

    /// The engine symbol of a primitive predicate, if the world has it.
    pub fn symbol(&self, p: Pred) -> Option<SymbolId> {
        self.preds[p.index()]
    }

    /// The engine object of a part.
    pub fn object(&self, p: PartId) -> Result<ObjectId, RelationalError> {
        self.objects.get(p.index()).copied().ok_or_else(|| {
            RelationalError::Unknown(format!(
                "part {} is beyond the {MAX_OBJECTS} interned objects",
                p.index()
            ))
        })
    }

    /// The primitive facts of a world's state under `belief`.
    pub fn facts(&self, world: &World, belief: &Belief) -> Result<Vec<Fact>, RelationalError> {
        world
            .primitive_facts(belief)
            .into_iter()
            .map(|f| {
                let s = self.symbol(f.pred).ok_or_else(|| {
                    RelationalError::Unknown(format!(
                        "predicate `{}` is not in the {:?} vocabulary",
                        f.pred.name(),
                        self.kind
                    ))
                })?;
                let x = self.object(f.x)?;
                Ok(match f.y {
                    Some(y) => Fact::pred(s, [x, self.object(y)?]),
                    None => Fact::pred(s, [x]),
                })
            })
            .collect()
    }

    /// The full state (primitive and derived facts) of a world under `belief`.
    pub fn state(&self, world: &World, belief: &Belief) -> Result<State, RelationalError> {
        let facts = self.facts(world, belief)?;
        let all = self
            .deriver
            .derive(&self.vocab, facts)
            .map_err(|e| RelationalError::State(e.to_string()))?;
        State::new(all).map_err(|e| RelationalError::State(e.to_string()))
    }

    /// The primitive facts of a simulator's current state.
    pub fn observe_facts(&self, sim: &dyn Simulator) -> Result<Vec<Fact>, RelationalError> {
        self.facts(sim.world(), sim.belief())
    }

    /// The full state of a simulator's current state.
    pub fn observe(&self, sim: &dyn Simulator) -> Result<State, RelationalError> {
        self.state(sim.world(), sim.belief())
    }

    /// The goal "the joint of `world`'s connection `c` is believed":
    /// `prismatic(a, b)` or `revolute(a, b)` over its two parts (a task for
    /// a planning agent, e.g. the chain's prismatic joint, which opens only
    /// after the revolute one has moved). Errors for a rigid connection.
    pub fn joint_goal(&self, world: &World, c: ConnId) -> Result<Goal, RelationalError> {
        let conn = world
            .connection(c)
            .ok_or_else(|| RelationalError::Unknown(format!("no connection {}", c.index())))?;
        if conn.kind == JointKind::Rigid {
            return Err(RelationalError::Unknown(format!(
                "connection {} is rigid: there is no joint to reveal",
                c.index()
            )));
        }
        let s = self.symbol(Pred::Joint(conn.kind)).ok_or_else(|| {
            RelationalError::Unknown(format!("no `{}` predicate", conn.kind.name()))
        })?;
        let (a, b) = (self.object(conn.a)?, self.object(conn.b)?);
        Ok(Goal::Literal(Literal::pos(Atom::new(
            s,
            [Term::obj(a), Term::obj(b)],
        ))))
    }

    /// The ground atom of an action.
    pub fn action(&self, a: &Action) -> Result<GroundAtom, RelationalError> {
        let x = self.object(a.x)?;
        let s = self.actions[a.kind.index()];
        Ok(match a.y {
            Some(y) => GroundAtom::new(s, [x, self.object(y)?]),
            None => GroundAtom::new(s, [x]),
        })
    }

    /// The simulator action of a ground atom in `world` (validated).
    pub fn parse_action(&self, world: &World, g: &GroundAtom) -> Result<Action, RelationalError> {
        let unknown = || {
            RelationalError::Unknown(format!(
                "`{}` is not an action of the world",
                self.vocab.symbol(g.symbol).name
            ))
        };
        let kind = ActionKind::ALL
            .into_iter()
            .find(|k| self.actions[k.index()] == g.symbol)
            .ok_or_else(unknown)?;
        let part = |o: ObjectId| {
            self.objects
                .iter()
                .position(|&x| x == o)
                .map(|i| PartId(i as u32))
                .ok_or_else(|| {
                    RelationalError::Unknown(format!(
                        "object `{}` is not a part",
                        self.vocab.object_name(o)
                    ))
                })
        };
        if g.args.len() != kind.arity() {
            return Err(SimError::Arity {
                action: kind.name(),
                expected: kind.arity(),
                got: g.args.len(),
            }
            .into());
        }
        let x = part(g.args[0])?;
        let y = g.args.get(1).map(|&o| part(o)).transpose()?;
        let a = Action { kind, x, y };
        world.validate(&a)?;
        Ok(a)
    }
}
