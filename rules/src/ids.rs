//! Dense `u32` newtype ids used inside the learner.

use std::fmt;

/// An experience of one action's (compressed) learning problem: an index
/// into [`ActionData::exps`](crate::data::ActionData::exps).
#[derive(Copy, Clone, PartialEq, Eq, PartialOrd, Ord, Hash, Default)]
pub struct ExpId(pub u32);

impl ExpId {
    /// The id as a `usize` index.
    #[inline]
    pub fn index(self) -> usize {
        self.0 as usize
    }
}

impl From<usize> for ExpId {
    #[inline]
    fn from(i: usize) -> Self {
        ExpId(u32::try_from(i).expect("experience id overflow"))
    }
}

impl fmt::Debug for ExpId {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "e{}", self.0)
    }
}

/// Index of a rule in a search state's rule list.
#[derive(Copy, Clone, PartialEq, Eq, PartialOrd, Ord, Hash, Default, Debug)]
pub struct RuleIdx(pub u32);

impl RuleIdx {
    /// "No rule" (the default rule explains the experience).
    pub const NONE: RuleIdx = RuleIdx(u32::MAX);
    /// The index as `usize`.
    #[inline]
    pub fn index(self) -> usize {
        self.0 as usize
    }
    /// Is this a real rule?
    #[inline]
    pub fn is_some(self) -> bool {
        self.0 != u32::MAX
    }
}

impl From<usize> for RuleIdx {
    #[inline]
    fn from(i: usize) -> Self {
        RuleIdx(u32::try_from(i).expect("rule index overflow"))
    }
}
