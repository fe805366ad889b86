//! Object specifications and their seeded generators: kinematic chains
//! (docs/experiments.md §3.1) and cupboards (§4.1).

use rand::{Rng, RngExt};
use serde::{Deserialize, Serialize};

use super::{Colour, Size};
use crate::error::SimError;

/// Which of the two worlds an object belongs to.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub enum WorldKind {
    /// Boxes in a row on a table (docs/experiments.md §3).
    Chain,
    /// A cupboard frame with 1–4 doors/drawers (docs/experiments.md §4).
    Furniture,
}

/// A kinematic chain: boxes `L1 … Ln` from left to right, a revolute joint
/// between `L(n−1)` and `Ln` (right end) and a prismatic joint between `Lk`
/// and `L(k+1)`, locked until the revolute joint has turned ≥ 45°.
#[derive(Clone, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub struct ChainSpec {
    colours: Vec<Colour>,
    sizes: Vec<Size>,
    prismatic_k: usize,
}

impl ChainSpec {
    /// A chain with explicit colours, sizes and prismatic position `k`
    /// (1-based: the prismatic joint connects `Lk` and `L(k+1)`, `1 ≤ k ≤ n−2`).
    pub fn new(colours: Vec<Colour>, sizes: Vec<Size>, k: usize) -> Result<Self, SimError> {
        let n = colours.len();
        if n != sizes.len() {
            return Err(SimError::ChainLengthMismatch {
                colours: n,
                sizes: sizes.len(),
            });
        }
        if n < 3 {
            return Err(SimError::ChainTooShort(n));
        }
        if k < 1 || k > n - 2 {
            return Err(SimError::PrismaticOutOfRange { k, max: n - 2 });
        }
        if let Some(c) = colours.iter().find(|c| !c.is_chain_colour()) {
            return Err(SimError::BadChainColour(*c));
        }
        Ok(Self {
            colours,
            sizes,
            prismatic_k: k,
        })
    }

    /// The default colouring of docs/experiments.md §3.1: `Lk` yellow, `L(k+1)` red, every other box white.
    pub fn with_default_colours(sizes: Vec<Size>, k: usize) -> Result<Self, SimError> {
        let n = sizes.len();
        if n < 3 {
            return Err(SimError::ChainTooShort(n));
        }
        if k < 1 || k > n - 2 {
            return Err(SimError::PrismaticOutOfRange { k, max: n - 2 });
        }
        let colours = (1..=n)
            .map(|i| match i {
                _ if i == k => Colour::Yellow,
                _ if i == k + 1 => Colour::Red,
                _ => Colour::White,
            })
            .collect();
        Self::new(colours, sizes, k)
    }

    /// The generator of docs/experiments.md §3.1: `n` boxes, `k` uniform in `1..=n−2`, default
    /// colours, sizes uniform over {small, middle, big}.
    pub fn random<R: Rng + ?Sized>(n: usize, rng: &mut R) -> Result<Self, SimError> {
        if n < 3 {
            return Err(SimError::ChainTooShort(n));
        }
        let k = rng.random_range(1..=n - 2);
        let sizes = (0..n).map(|_| Size::ALL[rng.random_range(0..3)]).collect();
        Self::with_default_colours(sizes, k)
    }

    /// Number of boxes.
    pub fn len(&self) -> usize {
        self.colours.len()
    }

    /// Always false (a chain has ≥ 3 boxes); present for clippy's `len_without_is_empty`.
    pub fn is_empty(&self) -> bool {
        self.colours.is_empty()
    }

    /// Box colours, left to right.
    pub fn colours(&self) -> &[Colour] {
        &self.colours
    }

    /// Box sizes, left to right.
    pub fn sizes(&self) -> &[Size] {
        &self.sizes
    }

    /// The prismatic joint connects `Lk` and `L(k+1)` (1-based `k`).
    pub fn prismatic_k(&self) -> usize {
        self.prismatic_k
    }
}

/// Side of a door's hinge, seen from the robot.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub enum HingeSide {
    /// Hinge on the left edge; the door swings open to the left.
    Left,
    /// Hinge on the right edge.
    Right,
}

/// Opening mechanism of a door (Fig. 3 of the paper).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub enum DoorMechanism {
    /// A knob; the door is never locked.
    Knob,
    /// A lever handle (revolute about the door normal); the door is locked until
    /// the lever has been pushed down.
    Lever,
    /// A knob and a key; the door is locked until the key has been turned.
    KnobKey,
}

/// Handle of a drawer.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub enum DrawerHandle {
    /// A knob.
    Knob,
    /// A vertical bar on two stand-offs.
    VerticalBar,
    /// A horizontal bar on two stand-offs.
    HorizontalBar,
}

/// What an element of a cupboard is.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub enum ElementKind {
    /// A hinged door.
    Door {
        /// Hinge side.
        hinge: HingeSide,
        /// Opening mechanism.
        mechanism: DoorMechanism,
    },
    /// A drawer on a prismatic slide.
    Drawer {
        /// Handle type.
        handle: DrawerHandle,
    },
}

/// One door or drawer with its colour.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub struct Element {
    /// Door or drawer, with mechanism.
    pub kind: ElementKind,
    /// Colour of the plane (black, red, blue or green).
    pub colour: Colour,
}

/// Number of distinct element kinds: 3 door mechanisms × 2 hinges × 4 colours
/// + 3 drawer handles × 4 colours.
pub const ELEMENT_KINDS: u32 = 36;

/// Number of distinct cupboards: ordered sequences of 1–4 elements,
/// 36 + 36² + 36³ + 36⁴ = 1 727 604.
pub const CUPBOARD_COUNT: u64 = 36 + 36 * 36 + 36 * 36 * 36 + 36 * 36 * 36 * 36;

const DOOR_MECHANISMS: [DoorMechanism; 3] = [
    DoorMechanism::Knob,
    DoorMechanism::Lever,
    DoorMechanism::KnobKey,
];
const HINGES: [HingeSide; 2] = [HingeSide::Left, HingeSide::Right];
const DRAWER_HANDLES: [DrawerHandle; 3] = [
    DrawerHandle::Knob,
    DrawerHandle::VerticalBar,
    DrawerHandle::HorizontalBar,
];

impl Element {
    /// A door hinged on `hinge` with `mechanism` and plane colour `colour`
    /// (checked by [`FurnitureSpec::new`]).
    pub const fn door(hinge: HingeSide, mechanism: DoorMechanism, colour: Colour) -> Self {
        Self {
            kind: ElementKind::Door { hinge, mechanism },
            colour,
        }
    }

    /// A drawer with `handle` and plane colour `colour` (checked by
    /// [`FurnitureSpec::new`]).
    pub const fn drawer(handle: DrawerHandle, colour: Colour) -> Self {
        Self {
            kind: ElementKind::Drawer { handle },
            colour,
        }
    }

    /// The element with kind index `i < 36`: indices 0–23 are doors
    /// (mechanism-major, then hinge, then colour), 24–35 drawers (handle, colour).
    pub fn from_index(i: u32) -> Result<Self, SimError> {
        if i >= ELEMENT_KINDS {
            return Err(SimError::ElementKindOutOfRange(i));
        }
        let colour = Colour::FURNITURE[(i % 4) as usize];
        let rest = i / 4;
        let kind = if rest < 6 {
            ElementKind::Door {
                mechanism: DOOR_MECHANISMS[(rest / 2) as usize],
                hinge: HINGES[(rest % 2) as usize],
            }
        } else {
            ElementKind::Drawer {
                handle: DRAWER_HANDLES[(rest - 6) as usize],
            }
        };
        Ok(Self { kind, colour })
    }

    /// Inverse of [`Element::from_index`]; `None` for a colour that is not a furniture colour.
    pub fn index(&self) -> Option<u32> {
        let c = Colour::FURNITURE.iter().position(|c| *c == self.colour)? as u32;
        let rest = match self.kind {
            ElementKind::Door { hinge, mechanism } => {
                let m = DOOR_MECHANISMS.iter().position(|m| *m == mechanism)? as u32;
                let h = HINGES.iter().position(|h| *h == hinge)? as u32;
                m * 2 + h
            }
            ElementKind::Drawer { handle } => {
                6 + DRAWER_HANDLES.iter().position(|d| *d == handle)? as u32
            }
        };
        Some(rest * 4 + c)
    }

    /// Number of joints of this element (knob door 1, key door 2, lever door 2, drawer 1).
    pub fn joint_count(&self) -> usize {
        match self.kind {
            ElementKind::Door {
                mechanism: DoorMechanism::Knob,
                ..
            } => 1,
            ElementKind::Door { .. } => 2,
            ElementKind::Drawer { .. } => 1,
        }
    }
}

/// How [`FurnitureSpec::random`] draws a cupboard.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub enum Sampling {
    /// Uniform over all 1 727 604 cupboards (97.2 % have four elements). Default.
    #[default]
    UniformOverSet,
    /// Number of elements uniform in 1..=4, then kinds uniform.
    UniformElementCount,
}

/// A cupboard: a fixed frame with an ordered row of 1–4 elements (left to right).
#[derive(Clone, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub struct FurnitureSpec {
    elements: Vec<Element>,
}

impl FurnitureSpec {
    /// A cupboard with the given elements (1–4, furniture colours only).
    pub fn new(elements: Vec<Element>) -> Result<Self, SimError> {
        if elements.is_empty() || elements.len() > 4 {
            return Err(SimError::BadElementCount(elements.len()));
        }
        if let Some(e) = elements.iter().find(|e| !e.colour.is_furniture_colour()) {
            return Err(SimError::BadFurnitureColour(e.colour));
        }
        Ok(Self { elements })
    }

    /// Number of distinct cupboards ([`CUPBOARD_COUNT`]).
    pub fn count() -> u64 {
        CUPBOARD_COUNT
    }

    /// The cupboard with enumeration index `i < 1 727 604`: first all
    /// 1-element cupboards, then 2-element ones, …; within a length the element
    /// kind indices are base-36 digits, leftmost element most significant.
    pub fn from_index(i: u64) -> Result<Self, SimError> {
        if i >= CUPBOARD_COUNT {
            return Err(SimError::CupboardIndexOutOfRange {
                index: i,
                count: CUPBOARD_COUNT,
            });
        }
        let mut rest = i;
        let mut len = 1u32;
        let mut block = 36u64;
        while rest >= block {
            rest -= block;
            len += 1;
            block *= 36;
        }
        let mut digits = vec![0u32; len as usize];
        for d in digits.iter_mut().rev() {
            *d = (rest % 36) as u32;
            rest /= 36;
        }
        let elements = digits
            .into_iter()
            .map(Element::from_index)
            .collect::<Result<Vec<_>, _>>()?;
        Self::new(elements)
    }

    /// Inverse of [`FurnitureSpec::from_index`].
    pub fn index(&self) -> u64 {
        let mut offset = 0u64;
        let mut block = 36u64;
        for _ in 1..self.elements.len() {
            offset += block;
            block *= 36;
        }
        let within = self.elements.iter().fold(0u64, |acc, e| {
            // Constructor guarantees furniture colours, so `index` is Some.
            acc * 36 + u64::from(e.index().unwrap_or(0))
        });
        offset + within
    }

    /// A random cupboard drawn with `sampling`.
    pub fn random<R: Rng + ?Sized>(rng: &mut R, sampling: Sampling) -> Self {
        let elements = match sampling {
            Sampling::UniformOverSet => {
                let i = rng.random_range(0..CUPBOARD_COUNT);
                return Self::from_index(i).unwrap_or_else(|_| unreachable_cupboard());
            }
            Sampling::UniformElementCount => {
                let k = rng.random_range(1..=4usize);
                (0..k)
                    .map(|_| {
                        Element::from_index(rng.random_range(0..ELEMENT_KINDS))
                            .unwrap_or_else(|_| unreachable_element())
                    })
                    .collect()
            }
        };
        Self { elements }
    }

    /// The elements, left to right.
    pub fn elements(&self) -> &[Element] {
        &self.elements
    }

    /// Number of joints (one per door/drawer plus one per key or lever).
    pub fn joint_count(&self) -> usize {
        self.elements.iter().map(Element::joint_count).sum()
    }
}

// Indices drawn in range always decode; these keep the generators panic-free
// without `unwrap` on a path clippy cannot prove.
fn unreachable_cupboard() -> FurnitureSpec {
    FurnitureSpec {
        elements: vec![Element {
            kind: ElementKind::Drawer {
                handle: DrawerHandle::Knob,
            },
            colour: Colour::Black,
        }],
    }
}

fn unreachable_element() -> Element {
    unreachable_cupboard().elements[0]
}

/// Either object.
#[derive(Clone, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub enum ObjectSpec {
    /// A kinematic chain.
    Chain(ChainSpec),
    /// A cupboard.
    Furniture(FurnitureSpec),
}

impl ObjectSpec {
    /// The world this object lives in.
    pub fn kind(&self) -> WorldKind {
        match self {
            ObjectSpec::Chain(_) => WorldKind::Chain,
            ObjectSpec::Furniture(_) => WorldKind::Furniture,
        }
    }
}

impl From<ChainSpec> for ObjectSpec {
    fn from(c: ChainSpec) -> Self {
        ObjectSpec::Chain(c)
    }
}

impl From<FurnitureSpec> for ObjectSpec {
    fn from(f: FurnitureSpec) -> Self {
        ObjectSpec::Furniture(f)
    }
}
