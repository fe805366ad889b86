//! Typed errors for bad input (specs, actions, object names, file output).

use crate::world::PartId;

/// Everything that can go wrong when a caller hands the simulator bad input.
#[derive(Debug, thiserror::Error)]
pub enum SimError {
    /// A kinematic chain needs at least three boxes (one prismatic and one
    /// revolute joint on different connections).
    #[error("a chain needs at least 3 boxes, got {0}")]
    ChainTooShort(usize),
    /// The prismatic joint index `k` (between `Lk` and `L(k+1)`) is outside `1..=n-2`.
    #[error("prismatic joint position k={k} outside 1..={max}")]
    PrismaticOutOfRange {
        /// The requested position.
        k: usize,
        /// The largest allowed position (n − 2).
        max: usize,
    },
    /// Per-box vectors of a chain spec differ in length.
    #[error("chain spec has {colours} colours but {sizes} sizes")]
    ChainLengthMismatch {
        /// Number of colours given.
        colours: usize,
        /// Number of sizes given.
        sizes: usize,
    },
    /// A chain colour outside {yellow, red, white}.
    #[error("colour {0:?} is not a chain colour (yellow, red, white)")]
    BadChainColour(crate::world::Colour),
    /// A cupboard colour outside {black, red, blue, green}.
    #[error("colour {0:?} is not a furniture colour (black, red, blue, green)")]
    BadFurnitureColour(crate::world::Colour),
    /// A cupboard has 1 to 4 elements.
    #[error("a cupboard has 1 to 4 elements, got {0}")]
    BadElementCount(usize),
    /// Cupboard enumeration index too large.
    #[error("cupboard index {index} out of range (there are {count} cupboards)")]
    CupboardIndexOutOfRange {
        /// The requested index.
        index: u64,
        /// Number of cupboards.
        count: u64,
    },
    /// Element-kind index ≥ 36.
    #[error("element kind index {0} out of range (< 36)")]
    ElementKindOutOfRange(u32),
    /// A part id that the world does not have.
    #[error("unknown part {0:?}")]
    UnknownPart(PartId),
    /// An object name that is not the name of a part.
    #[error("unknown object name {0:?}")]
    UnknownObject(String),
    /// An action symbol that does not exist.
    #[error("unknown action symbol {0:?}")]
    UnknownAction(String),
    /// Wrong number of action arguments.
    #[error("action {action} takes {expected} argument(s), got {got}")]
    Arity {
        /// Action symbol.
        action: &'static str,
        /// Expected number of arguments.
        expected: usize,
        /// Given number of arguments.
        got: usize,
    },
    /// An action whose arguments are outside the action's argument domain
    /// (binary actions need an attached ordered pair unless `all_pairs` is set).
    #[error("action {0} is not in the argument domain of this world")]
    IllegalAction(String),
    /// Writing a file failed.
    #[error("i/o error: {0}")]
    Io(#[from] std::io::Error),
    /// Drawing a picture failed.
    #[error("rendering failed: {0}")]
    Render(String),
}
