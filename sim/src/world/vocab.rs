//! The relational description of the worlds, in typed form and free of the
//! engine: the primitive predicates ([`Pred`]) and the primitive facts of a
//! state ([`PrimFact`]). [`crate::relational`] maps them to engine symbols and
//! objects once per world; the derived symbols (`rightTC`, `numLeft`,
//! `leftMost`, the 21 pair conjunctions, …) are declared there.

use super::{ActionKind, Belief, Colour, HandleKind, JointKind, PartId, Role, Size, World};
use super::{WorldKind, action::Action};

/// A ground literal as plain strings: predicate name and object names (for
/// display and tests; the learner receives [`PrimFact`]s through
/// [`crate::relational::Relational`]).
pub type Literal = (String, Vec<String>);

/// A unary label that perception gives a part (static during an episode).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Label {
    /// The cupboard frame.
    Frame,
    /// A door or drawer front.
    Plane,
    /// A handle.
    Handle,
    /// A knob handle.
    Knob,
    /// A key.
    Key,
    /// A plane with a key.
    KeyAttached,
    /// A handle attached at one point (knob, lever).
    SingleAttached,
    /// A handle attached at two points (bars).
    DoubleAttached,
    /// A vertical bar.
    Vertical,
    /// A horizontal lever or bar.
    Horizontal,
    /// A colour.
    Colour(Colour),
    /// A chain box size.
    Size(Size),
}

impl Label {
    /// The furniture world's shape labels (Table I), in declaration order.
    pub const FURNITURE_SHAPES: [Label; 10] = [
        Label::Frame,
        Label::Plane,
        Label::Handle,
        Label::Knob,
        Label::Key,
        Label::KeyAttached,
        Label::SingleAttached,
        Label::DoubleAttached,
        Label::Vertical,
        Label::Horizontal,
    ];

    /// The predicate name (`frame`, `yellow`, `small`, …).
    pub fn name(self) -> &'static str {
        match self {
            Label::Frame => "frame",
            Label::Plane => "plane",
            Label::Handle => "handle",
            Label::Knob => "knob",
            Label::Key => "key",
            Label::KeyAttached => "keyAttached",
            Label::SingleAttached => "singleAttached",
            Label::DoubleAttached => "doubleAttached",
            Label::Vertical => "vertical",
            Label::Horizontal => "horizontal",
            Label::Colour(c) => c.name(),
            Label::Size(s) => s.name(),
        }
    }

    /// A dense index (`0..Label::COUNT`) for lookup tables.
    pub fn index(self) -> usize {
        match self {
            Label::Frame => 0,
            Label::Plane => 1,
            Label::Handle => 2,
            Label::Knob => 3,
            Label::Key => 4,
            Label::KeyAttached => 5,
            Label::SingleAttached => 6,
            Label::DoubleAttached => 7,
            Label::Vertical => 8,
            Label::Horizontal => 9,
            Label::Colour(c) => 10 + c as usize,
            Label::Size(s) => 16 + s as usize,
        }
    }

    /// The number of distinct labels.
    pub const COUNT: usize = 19;
}

/// A primitive predicate of the worlds.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Pred {
    /// A unary label.
    Label(Label),
    /// Chain: `right(X,Y)`, Y is the direct right neighbour of X.
    Right,
    /// Furniture: `attached(X,Y)`, in both argument orders.
    Attached,
    /// The believed joint type of a connection, in both argument orders.
    Joint(JointKind),
    /// The part has a prismatic joint found.
    IsPrismatic,
    /// The part has a revolute joint found.
    IsRevolute,
}

impl Pred {
    /// The predicate name.
    pub fn name(self) -> &'static str {
        match self {
            Pred::Label(l) => l.name(),
            Pred::Right => "right",
            Pred::Attached => "attached",
            Pred::Joint(k) => k.name(),
            Pred::IsPrismatic => "isPrismatic",
            Pred::IsRevolute => "isRevolute",
        }
    }

    /// The number of arguments.
    pub fn arity(self) -> usize {
        match self {
            Pred::Right | Pred::Attached | Pred::Joint(_) => 2,
            Pred::Label(_) | Pred::IsPrismatic | Pred::IsRevolute => 1,
        }
    }

    /// A dense index (`0..Pred::COUNT`) for lookup tables.
    pub fn index(self) -> usize {
        match self {
            Pred::Label(l) => l.index(),
            Pred::Right => Label::COUNT,
            Pred::Attached => Label::COUNT + 1,
            Pred::Joint(k) => Label::COUNT + 2 + k as usize,
            Pred::IsPrismatic => Label::COUNT + 5,
            Pred::IsRevolute => Label::COUNT + 6,
        }
    }

    /// The number of distinct primitive predicates.
    pub const COUNT: usize = Label::COUNT + 7;

    /// The primitive predicates of a world in declaration order: the
    /// connection predicate, the belief predicates, then the labels.
    pub fn of_world(kind: WorldKind) -> Vec<Pred> {
        let mut v = vec![match kind {
            WorldKind::Chain => Pred::Right,
            WorldKind::Furniture => Pred::Attached,
        }];
        v.extend([JointKind::Rigid, JointKind::Prismatic, JointKind::Revolute].map(Pred::Joint));
        v.extend([Pred::IsPrismatic, Pred::IsRevolute]);
        match kind {
            WorldKind::Chain => {
                v.extend(Colour::CHAIN.map(|c| Pred::Label(Label::Colour(c))));
                v.extend(Size::ALL.map(|s| Pred::Label(Label::Size(s))));
            }
            WorldKind::Furniture => {
                v.extend(Label::FURNITURE_SHAPES.map(Pred::Label));
                v.extend(Colour::FURNITURE.map(|c| Pred::Label(Label::Colour(c))));
            }
        }
        v
    }
}

/// A primitive fact of a state: a predicate and its parts (`y` for the
/// binary predicates).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct PrimFact {
    /// The predicate.
    pub pred: Pred,
    /// The first argument.
    pub x: PartId,
    /// The second argument of a binary predicate.
    pub y: Option<PartId>,
}

impl PrimFact {
    fn unary(pred: Pred, x: PartId) -> PrimFact {
        PrimFact { pred, x, y: None }
    }
    fn binary(pred: Pred, x: PartId, y: PartId) -> PrimFact {
        PrimFact {
            pred,
            x,
            y: Some(y),
        }
    }
}

impl super::Part {
    /// The unary labels that hold for this part (perception, static).
    pub fn labels(&self) -> Vec<Label> {
        let mut l = Vec::new();
        match self.role {
            Role::Box => {}
            Role::Frame => l.push(Label::Frame),
            Role::Plane => l.push(Label::Plane),
            Role::Handle => l.push(Label::Handle),
            Role::Key => l.push(Label::Key),
        }
        if let Some(c) = self.colour {
            l.push(Label::Colour(c));
        }
        if let Some(s) = self.size {
            l.push(Label::Size(s));
        }
        if self.key_attached {
            l.push(Label::KeyAttached);
        }
        match self.handle {
            Some(HandleKind::Knob) => l.extend([Label::Knob, Label::SingleAttached]),
            Some(HandleKind::Lever) => l.extend([Label::SingleAttached, Label::Horizontal]),
            Some(HandleKind::VerticalBar) => l.extend([Label::DoubleAttached, Label::Vertical]),
            Some(HandleKind::HorizontalBar) => l.extend([Label::DoubleAttached, Label::Horizontal]),
            None => {}
        }
        l
    }
}

impl World {
    /// The primitive facts of the state (perception + `belief`), sorted and
    /// without duplicates: the labels of every part, `right`/`attached`
    /// (both orders for `attached`), the believed joint of every connection
    /// in both argument orders, `isPrismatic`/`isRevolute`.
    pub fn primitive_facts(&self, belief: &Belief) -> Vec<PrimFact> {
        let mut out = Vec::new();
        for p in self.parts() {
            out.extend(
                p.labels()
                    .into_iter()
                    .map(|l| PrimFact::unary(Pred::Label(l), p.id)),
            );
        }
        for c in self.connections() {
            match self.kind() {
                WorldKind::Chain => out.push(PrimFact::binary(Pred::Right, c.a, c.b)),
                WorldKind::Furniture => {
                    out.push(PrimFact::binary(Pred::Attached, c.a, c.b));
                    out.push(PrimFact::binary(Pred::Attached, c.b, c.a));
                }
            }
            let k = Pred::Joint(belief.joint(c.id));
            out.push(PrimFact::binary(k, c.a, c.b));
            out.push(PrimFact::binary(k, c.b, c.a));
        }
        for p in self.parts() {
            if belief.is_prismatic(p.id) {
                out.push(PrimFact::unary(Pred::IsPrismatic, p.id));
            }
            if belief.is_revolute(p.id) {
                out.push(PrimFact::unary(Pred::IsRevolute, p.id));
            }
        }
        out.sort();
        out.dedup();
        out
    }

    /// The primitive facts as string literals, sorted (for display and tests).
    pub fn primitive_literals(&self, belief: &Belief) -> Vec<Literal> {
        let name = |p: PartId| self.parts()[p.index()].name.clone();
        let mut v: Vec<Literal> = self
            .primitive_facts(belief)
            .into_iter()
            .map(|f| {
                let mut args = vec![name(f.x)];
                args.extend(f.y.map(name));
                (f.pred.name().to_string(), args)
            })
            .collect();
        v.sort();
        v
    }

    /// Whether a part is the frame (convenience for callers building states).
    pub fn is_frame(&self, p: PartId) -> bool {
        self.parts()
            .get(p.index())
            .is_some_and(|p| p.role == Role::Frame)
    }

    /// The parts an action names, `x` first.
    pub fn action_parts(a: &Action) -> impl Iterator<Item = PartId> {
        std::iter::once(a.x).chain(a.y)
    }
}

impl ActionKind {
    /// A dense index (`0..12`) for lookup tables.
    pub fn index(self) -> usize {
        self as usize
    }
}
