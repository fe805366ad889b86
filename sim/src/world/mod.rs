//! Physics-free description of one articulated object, shared by the symbolic
//! twin ([`crate::symbolic`]) and the rapier worlds ([`crate::physics`]).
//!
//! * [`spec`]: what the object is (chain / cupboard) and seeded generators;
//! * [`World`]: the object built from a spec — parts with libPRADA object names
//!   (`"10"`, `"11"`, …), roles and labels, the *attached* connections with
//!   their true joint kinds and locks, and the rest-pose [`layout`];
//! * [`action`]: the 12 action symbols, argument domains, legal actions;
//! * [`belief`]: the robot's belief about the joints, rewards, episode reward;
//! * [`vocab`]: the primitive predicates and the primitive facts of a state
//!   (the engine vocabulary is built from them in [`crate::relational`]).
//!
//! # Frame convention
//! One right-handed frame for everything, the robot frame of docs/experiments.md §2.2:
//! **x = right, y = forward (away from the robot, towards the object), z = up**.
//! The physics worlds set rapier's gravity to `(0, 0, −9.81)` (rapier's own
//! default is −Y), so no conversion is ever needed. Lengths are metres, angles radians.

pub mod action;
pub mod belief;
pub mod layout;
pub mod spec;
pub mod vocab;

use serde::{Deserialize, Serialize};

pub use action::{Action, ActionKind};
pub use belief::{Belief, Detection, StepOutcome, episode_reward};
pub use layout::{BoxShape, JointLayout, Layout, PartLayout};
pub use spec::{
    CUPBOARD_COUNT, ChainSpec, DoorMechanism, DrawerHandle, ELEMENT_KINDS, Element, ElementKind,
    FurnitureSpec, HingeSide, ObjectSpec, Sampling, WorldKind,
};
pub use vocab::{Label, Pred, PrimFact};

use crate::error::SimError;

/// Index of a part (rigid object of the relational state) in [`World::parts`].
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
pub struct PartId(pub u32);

/// Index of a connection (an *attached* pair) in [`World::connections`].
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
pub struct ConnId(pub u32);

impl PartId {
    /// As a `usize` index.
    pub fn index(self) -> usize {
        self.0 as usize
    }
}

impl ConnId {
    /// As a `usize` index.
    pub fn index(self) -> usize {
        self.0 as usize
    }
}

/// Object colours of both worlds.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
pub enum Colour {
    /// Chain.
    Yellow,
    /// Chain and furniture.
    Red,
    /// Chain.
    White,
    /// Furniture.
    Black,
    /// Furniture.
    Blue,
    /// Furniture.
    Green,
}

impl Colour {
    /// Chain colours.
    pub const CHAIN: [Colour; 3] = [Colour::Yellow, Colour::Red, Colour::White];
    /// Furniture colours (Table I).
    pub const FURNITURE: [Colour; 4] = [Colour::Black, Colour::Red, Colour::Blue, Colour::Green];

    /// Predicate name (`yellow`, `red`, …).
    pub fn name(self) -> &'static str {
        match self {
            Colour::Yellow => "yellow",
            Colour::Red => "red",
            Colour::White => "white",
            Colour::Black => "black",
            Colour::Blue => "blue",
            Colour::Green => "green",
        }
    }

    /// True for yellow, red, white.
    pub fn is_chain_colour(self) -> bool {
        Self::CHAIN.contains(&self)
    }

    /// True for black, red, blue, green.
    pub fn is_furniture_colour(self) -> bool {
        Self::FURNITURE.contains(&self)
    }
}

/// Box sizes of the chain world.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
pub enum Size {
    /// 8 × 8 × 6 cm.
    Small,
    /// 10 × 10 × 8 cm.
    Middle,
    /// 12 × 12 × 10 cm.
    Big,
}

impl Size {
    /// All sizes.
    pub const ALL: [Size; 3] = [Size::Small, Size::Middle, Size::Big];

    /// Predicate name.
    pub fn name(self) -> &'static str {
        match self {
            Size::Small => "small",
            Size::Middle => "middle",
            Size::Big => "big",
        }
    }
}

/// Role of a part.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub enum Role {
    /// A box of a kinematic chain.
    Box,
    /// The cupboard frame (fixed).
    Frame,
    /// A door or drawer front.
    Plane,
    /// A handle (knob, lever, bar).
    Handle,
    /// A key.
    Key,
}

/// Handle types of the furniture world.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub enum HandleKind {
    /// Knob (`knob`, `singleAttached`).
    Knob,
    /// Lever handle of a door (`singleAttached`, `horizontal`), revolute about the door normal.
    Lever,
    /// Vertical bar (`doubleAttached`, `vertical`).
    VerticalBar,
    /// Horizontal bar (`doubleAttached`, `horizontal`).
    HorizontalBar,
}

/// Joint type of a connection (true type, or believed type).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
pub enum JointKind {
    /// No relative motion.
    Rigid,
    /// Translation along one axis.
    Prismatic,
    /// Rotation about one axis.
    Revolute,
}

impl JointKind {
    /// Predicate name (`rigid`, `prismatic`, `revolute`).
    pub fn name(self) -> &'static str {
        match self {
            JointKind::Rigid => "rigid",
            JointKind::Prismatic => "prismatic",
            JointKind::Revolute => "revolute",
        }
    }
}

/// One rigid object of the relational state.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Part {
    /// Its id (= index).
    pub id: PartId,
    /// libPRADA object name: a decimal number ≥ 10.
    pub name: String,
    /// Role.
    pub role: Role,
    /// Colour (chain boxes, furniture planes).
    pub colour: Option<Colour>,
    /// Size (chain boxes).
    pub size: Option<Size>,
    /// Handle type (handles).
    pub handle: Option<HandleKind>,
    /// A key is attached (planes of key doors).
    pub key_attached: bool,
    /// Furniture: index of the element this part belongs to (`None` for the frame and chain boxes).
    pub element: Option<u32>,
}

/// An attached pair of parts with its true joint.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Connection {
    /// Its id (= index).
    pub id: ConnId,
    /// First part (chain: the left box; furniture: handle/key/plane).
    pub a: PartId,
    /// Second part (chain: the right box; furniture: plane/plane/frame).
    pub b: PartId,
    /// True joint type.
    pub kind: JointKind,
    /// The joint is locked until this other joint has been actuated
    /// (turned ≥ 45° / pushed down).
    pub locked_until: Option<ConnId>,
}

impl Connection {
    /// The other end of the connection, if `p` is one of its ends.
    pub fn other(&self, p: PartId) -> Option<PartId> {
        if p == self.a {
            Some(self.b)
        } else if p == self.b {
            Some(self.a)
        } else {
            None
        }
    }

    /// Whether `p` is one of the two ends.
    pub fn touches(&self, p: PartId) -> bool {
        self.a == p || self.b == p
    }
}

/// Reward and argument-domain options (docs/experiments.md §2.2, §2.3, §9).
///
/// Build it from [`WorldOptions::default`] with the `with_*` methods.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[non_exhaustive]
pub struct WorldOptions {
    /// Binary actions on every ordered pair of distinct parts instead of attached pairs only.
    pub all_pairs: bool,
    /// Add the chain bonus to the reward of the experience that completes the
    /// episode (default false: the bonus is only part of [`episode_reward`]).
    pub bonus_in_experience: bool,
    /// Reward of a newly detected joint (+1).
    pub new_joint_reward: f64,
    /// Reward of an action that detects nothing new (−0.1).
    pub step_cost: f64,
    /// Chain bonus once all joints are found (+5).
    pub chain_bonus: f64,
}

impl Default for WorldOptions {
    fn default() -> Self {
        Self {
            all_pairs: false,
            bonus_in_experience: false,
            new_joint_reward: 1.0,
            step_cost: -0.1,
            chain_bonus: 5.0,
        }
    }
}

impl WorldOptions {
    /// Binary actions on every ordered pair of distinct parts.
    pub fn with_all_pairs(mut self, on: bool) -> Self {
        self.all_pairs = on;
        self
    }

    /// Add the chain bonus to the reward of the completing experience.
    pub fn with_bonus_in_experience(mut self, on: bool) -> Self {
        self.bonus_in_experience = on;
        self
    }

    /// The rewards: a newly detected joint, an action that detects nothing
    /// new, and the chain bonus.
    pub fn with_rewards(mut self, new_joint: f64, step_cost: f64, chain_bonus: f64) -> Self {
        self.new_joint_reward = new_joint;
        self.step_cost = step_cost;
        self.chain_bonus = chain_bonus;
        self
    }
}

/// One articulated object: parts, attached connections, joints, locks, layout.
#[derive(Clone, Debug, PartialEq)]
pub struct World {
    spec: ObjectSpec,
    options: WorldOptions,
    parts: Vec<Part>,
    connections: Vec<Connection>,
    layout: Layout,
}

/// First object name; libPRADA constants are integers ≥ 10.
pub const FIRST_OBJECT_NAME: u32 = 10;

impl World {
    /// Builds the object described by `spec`.
    pub fn new(spec: &ObjectSpec, options: WorldOptions) -> Self {
        let (parts, connections) = match spec {
            ObjectSpec::Chain(c) => build_chain(c),
            ObjectSpec::Furniture(f) => build_furniture(f),
        };
        let layout = Layout::new(spec, &parts, &connections);
        Self {
            spec: spec.clone(),
            options,
            parts,
            connections,
            layout,
        }
    }

    /// The spec this world was built from.
    pub fn spec(&self) -> &ObjectSpec {
        &self.spec
    }

    /// Chain or furniture.
    pub fn kind(&self) -> WorldKind {
        self.spec.kind()
    }

    /// Reward and domain options.
    pub fn options(&self) -> &WorldOptions {
        &self.options
    }

    /// All parts; `parts()[i].id == PartId(i)`.
    pub fn parts(&self) -> &[Part] {
        &self.parts
    }

    /// All attached connections; `connections()[i].id == ConnId(i)`.
    pub fn connections(&self) -> &[Connection] {
        &self.connections
    }

    /// Rest-pose geometry.
    pub fn layout(&self) -> &Layout {
        &self.layout
    }

    /// A part by id.
    pub fn part(&self, id: PartId) -> Result<&Part, SimError> {
        self.parts.get(id.index()).ok_or(SimError::UnknownPart(id))
    }

    /// A connection by id (panics never; `None` if out of range).
    pub fn connection(&self, id: ConnId) -> Option<&Connection> {
        self.connections.get(id.index())
    }

    /// The libPRADA object name of a part.
    pub fn object_name(&self, id: PartId) -> Result<&str, SimError> {
        Ok(&self.part(id)?.name)
    }

    /// The libPRADA object name of the part with index `p`: `"10"`, `"11"`, …
    pub fn object_name_of(p: PartId) -> String {
        (FIRST_OBJECT_NAME as usize + p.index()).to_string()
    }

    /// The part with a given object name.
    pub fn part_by_name(&self, name: &str) -> Result<PartId, SimError> {
        self.parts
            .iter()
            .find(|p| p.name == name)
            .map(|p| p.id)
            .ok_or_else(|| SimError::UnknownObject(name.to_string()))
    }

    /// The connection between two parts (either order).
    pub fn connection_between(&self, x: PartId, y: PartId) -> Option<ConnId> {
        self.connections
            .iter()
            .find(|c| (c.a == x && c.b == y) || (c.a == y && c.b == x))
            .map(|c| c.id)
    }

    /// The non-rigid connections (the joints the robot has to find).
    pub fn joints(&self) -> impl Iterator<Item = &Connection> {
        self.connections
            .iter()
            .filter(|c| c.kind != JointKind::Rigid)
    }

    /// Number of joints to find.
    pub fn joint_count(&self) -> usize {
        self.joints().count()
    }

    /// Whether `x` and `y` are attached.
    pub fn attached(&self, x: PartId, y: PartId) -> bool {
        self.connection_between(x, y).is_some()
    }

    /// **Local actuation** (docs/experiments.md §3.3): the joints that an action whose
    /// first argument is `x` can move at all. Everything else is held by the
    /// robot's second hand during the action (the physics world makes those
    /// bodies fixed, see [`crate::physics`]); *which* of these joints actually
    /// moves is decided by the action direction, the locks and the physics.
    ///
    /// * chain: the non-rigid connections incident to `x`, except that a
    ///   revolute joint is driven only from its distal box (`Ln`, not `L(n−1)`);
    /// * furniture: a handle drives its element's plane–frame joint and its own
    ///   joint (lever); a key drives its own joint; planes and the frame drive
    ///   nothing (a plane cannot be pulled without a handle).
    pub fn local_joints(&self, x: PartId) -> Vec<ConnId> {
        let Some(part) = self.parts.get(x.index()) else {
            return Vec::new();
        };
        match self.kind() {
            WorldKind::Chain => self
                .connections
                .iter()
                .filter(|c| c.kind != JointKind::Rigid && c.touches(x))
                // Connections run left → right: `b` is the distal box.
                .filter(|c| c.kind != JointKind::Revolute || c.b == x)
                .map(|c| c.id)
                .collect(),
            WorldKind::Furniture => match part.role {
                Role::Handle => {
                    let mut v: Vec<ConnId> = self
                        .connections
                        .iter()
                        .filter(|c| c.a == x && c.kind != JointKind::Rigid)
                        .map(|c| c.id)
                        .collect();
                    if let Some(pf) = self.element_joint(part.element) {
                        v.push(pf);
                    }
                    v
                }
                Role::Key => self
                    .connections
                    .iter()
                    .filter(|c| c.a == x)
                    .map(|c| c.id)
                    .collect(),
                _ => Vec::new(),
            },
        }
    }

    /// The (proximal, distal) ends of a connection: the joint coordinate
    /// ([`JointLayout`]) is the motion of the distal part relative to the
    /// proximal one. Chain: (left box, right box); furniture: (plane, handle/key)
    /// and (frame, plane).
    pub fn joint_sides(&self, c: &Connection) -> (PartId, PartId) {
        match self.kind() {
            WorldKind::Chain => (c.a, c.b),
            WorldKind::Furniture => (c.b, c.a),
        }
    }

    /// Furniture: the plane–frame connection of element `e`.
    pub fn element_joint(&self, e: Option<u32>) -> Option<ConnId> {
        let e = e?;
        self.connections
            .iter()
            .find(|c| {
                let a = &self.parts[c.a.index()];
                let b = &self.parts[c.b.index()];
                a.role == Role::Plane && a.element == Some(e) && b.role == Role::Frame
            })
            .map(|c| c.id)
    }

    /// Furniture: the plane of element `e`.
    pub fn element_plane(&self, e: u32) -> Option<PartId> {
        self.parts
            .iter()
            .find(|p| p.role == Role::Plane && p.element == Some(e))
            .map(|p| p.id)
    }

    /// The frame part (furniture).
    pub fn frame(&self) -> Option<PartId> {
        self.parts
            .iter()
            .find(|p| p.role == Role::Frame)
            .map(|p| p.id)
    }

    /// Parts grouped into rigid bodies: parts joined by rigid connections form one
    /// group. Returns, for every part, the index of its group; groups are numbered
    /// in order of their smallest part.
    pub fn rigid_groups(&self) -> Vec<usize> {
        let n = self.parts.len();
        let mut parent: Vec<usize> = (0..n).collect();
        fn find(p: &mut [usize], mut i: usize) -> usize {
            while p[i] != i {
                p[i] = p[p[i]];
                i = p[i];
            }
            i
        }
        for c in self
            .connections
            .iter()
            .filter(|c| c.kind == JointKind::Rigid)
        {
            let (ra, rb) = (
                find(&mut parent, c.a.index()),
                find(&mut parent, c.b.index()),
            );
            if ra != rb {
                let (lo, hi) = if ra < rb { (ra, rb) } else { (rb, ra) };
                parent[hi] = lo;
            }
        }
        let mut label = vec![usize::MAX; n];
        let mut next = 0;
        let mut out = vec![0; n];
        for (i, o) in out.iter_mut().enumerate() {
            let r = find(&mut parent, i);
            if label[r] == usize::MAX {
                label[r] = next;
                next += 1;
            }
            *o = label[r];
        }
        out
    }
}

fn name(i: usize) -> String {
    World::object_name_of(PartId(i as u32))
}

fn build_chain(c: &ChainSpec) -> (Vec<Part>, Vec<Connection>) {
    let n = c.len();
    let parts = (0..n)
        .map(|i| Part {
            id: PartId(i as u32),
            name: name(i),
            role: Role::Box,
            colour: Some(c.colours()[i]),
            size: Some(c.sizes()[i]),
            handle: None,
            key_attached: false,
            element: None,
        })
        .collect();
    let k = c.prismatic_k();
    let rev = ConnId((n - 2) as u32);
    let connections = (0..n - 1)
        .map(|i| {
            let (kind, locked_until) = if i == n - 2 {
                (JointKind::Revolute, None)
            } else if i + 1 == k {
                (JointKind::Prismatic, Some(rev))
            } else {
                (JointKind::Rigid, None)
            };
            Connection {
                id: ConnId(i as u32),
                a: PartId(i as u32),
                b: PartId(i as u32 + 1),
                kind,
                locked_until,
            }
        })
        .collect();
    (parts, connections)
}

fn build_furniture(f: &FurnitureSpec) -> (Vec<Part>, Vec<Connection>) {
    let mut parts = vec![Part {
        id: PartId(0),
        name: name(0),
        role: Role::Frame,
        colour: None,
        size: None,
        handle: None,
        key_attached: false,
        element: None,
    }];
    let mut conns: Vec<Connection> = Vec::new();
    let add_part = |parts: &mut Vec<Part>, mut p: Part| -> PartId {
        let id = PartId(parts.len() as u32);
        p.id = id;
        p.name = name(parts.len());
        parts.push(p);
        id
    };
    let blank = Part {
        id: PartId(0),
        name: String::new(),
        role: Role::Plane,
        colour: None,
        size: None,
        handle: None,
        key_attached: false,
        element: None,
    };
    for (e, el) in f.elements().iter().enumerate() {
        let e32 = e as u32;
        let has_key = matches!(
            el.kind,
            ElementKind::Door {
                mechanism: DoorMechanism::KnobKey,
                ..
            }
        );
        let plane = add_part(
            &mut parts,
            Part {
                role: Role::Plane,
                colour: Some(el.colour),
                key_attached: has_key,
                element: Some(e32),
                ..blank.clone()
            },
        );
        let handle_kind = match el.kind {
            ElementKind::Door {
                mechanism: DoorMechanism::Lever,
                ..
            } => HandleKind::Lever,
            ElementKind::Door { .. } => HandleKind::Knob,
            ElementKind::Drawer {
                handle: DrawerHandle::Knob,
            } => HandleKind::Knob,
            ElementKind::Drawer {
                handle: DrawerHandle::VerticalBar,
            } => HandleKind::VerticalBar,
            ElementKind::Drawer {
                handle: DrawerHandle::HorizontalBar,
            } => HandleKind::HorizontalBar,
        };
        let handle = add_part(
            &mut parts,
            Part {
                role: Role::Handle,
                handle: Some(handle_kind),
                element: Some(e32),
                ..blank.clone()
            },
        );
        let key = has_key.then(|| {
            add_part(
                &mut parts,
                Part {
                    role: Role::Key,
                    element: Some(e32),
                    ..blank.clone()
                },
            )
        });
        let pf_kind = match el.kind {
            ElementKind::Door { .. } => JointKind::Revolute,
            ElementKind::Drawer { .. } => JointKind::Prismatic,
        };
        let pf = ConnId(conns.len() as u32);
        conns.push(Connection {
            id: pf,
            a: plane,
            b: PartId(0),
            kind: pf_kind,
            locked_until: None,
        });
        let hp = ConnId(conns.len() as u32);
        conns.push(Connection {
            id: hp,
            a: handle,
            b: plane,
            kind: if handle_kind == HandleKind::Lever {
                JointKind::Revolute
            } else {
                JointKind::Rigid
            },
            locked_until: None,
        });
        if handle_kind == HandleKind::Lever {
            conns[pf.index()].locked_until = Some(hp);
        }
        if let Some(k) = key {
            let kp = ConnId(conns.len() as u32);
            conns.push(Connection {
                id: kp,
                a: k,
                b: plane,
                kind: JointKind::Revolute,
                locked_until: None,
            });
            conns[pf.index()].locked_until = Some(kp);
        }
    }
    (parts, conns)
}
