//! The `with_*` builder methods of the crate's option structs (egg-style:
//! `LearnConfig::default().with_seed(3).with_restarts(4)`), generated from a
//! field list so that every option struct gets the same shape.

/// `with_setters!(Type { /// doc
/// with_field => field: FieldType, … })` defines, for every entry,
/// `pub fn with_field(self, v: FieldType) -> Self` setting `field`.
macro_rules! with_setters {
    ($ty:ty { $($(#[$m:meta])* $method:ident => $field:ident : $fty:ty),* $(,)? }) => {
        impl $ty {
            $(
                $(#[$m])*
                #[must_use]
                pub fn $method(mut self, v: $fty) -> Self {
                    self.$field = v;
                    self
                }
            )*
        }
    };
}

pub(crate) use with_setters;
