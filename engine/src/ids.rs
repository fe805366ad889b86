//! Dense `u32` newtype identifiers.
//!
//! Every id indexes a `Vec` somewhere: [`SymbolId`] the symbols of a
//! [`Vocabulary`](crate::Vocabulary), [`ObjectId`] its interned objects,
//! [`VarId`] the variables of one rule or query, [`StateId`] the states of a
//! [`StatePool`](crate::StatePool).

use std::fmt;

macro_rules! id_type {
    ($(#[$doc:meta])* $name:ident) => {
        $(#[$doc])*
        #[derive(Copy, Clone, PartialEq, Eq, PartialOrd, Ord, Hash, Default)]
        pub struct $name(pub u32);

        impl $name {
            /// The id as a `usize` index.
            #[inline]
            pub fn index(self) -> usize {
                self.0 as usize
            }
        }

        impl From<usize> for $name {
            #[inline]
            fn from(i: usize) -> Self {
                $name(u32::try_from(i).expect("id overflow"))
            }
        }

        impl fmt::Debug for $name {
            fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
                write!(f, "{}({})", stringify!($name), self.0)
            }
        }
    };
}

id_type!(
    /// A symbol (predicate, function or action) of a vocabulary.
    SymbolId
);
id_type!(
    /// An interned object (constant) of a vocabulary.
    ObjectId
);
id_type!(
    /// A logic variable of a rule or query: `0, 1, 2, …`.
    VarId
);
id_type!(
    /// A state stored in a [`StatePool`](crate::StatePool).
    StateId
);

impl ObjectId {
    /// Sentinel used for "unbound" in bindings and for the padding argument of
    /// 0-ary facts. Never a real object.
    pub const NONE: ObjectId = ObjectId(u32::MAX);
}
