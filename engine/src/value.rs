//! Function values.

use std::cmp::Ordering;
use std::fmt;
use std::hash::{Hash, Hasher};

/// The value of a function literal: an `f64` with total equality, ordering and
/// hashing (so literals and rules can be hashed and compared), that prints
/// integers without a fractional part and every other value in the shortest
/// form that reads back to the same bits.
#[derive(Copy, Clone, Default)]
pub struct Value(pub f64);

impl Value {
    /// Tolerance of equality comparisons in states (libPRADA: `|u − v| < 1e-14`).
    pub const EPS: f64 = 1e-14;

    /// The value as `f64`.
    #[inline]
    pub fn get(self) -> f64 {
        self.0
    }

    /// The value as an integer, if it is one.
    pub fn as_int(self) -> Option<i64> {
        if self.0.fract() == 0.0 && self.0.abs() < 9.0e15 {
            Some(self.0 as i64)
        } else {
            None
        }
    }

    fn key(self) -> u64 {
        // -0.0 and 0.0 are the same value; all NaNs are one value.
        if self.0 == 0.0 {
            0
        } else if self.0.is_nan() {
            f64::NAN.to_bits()
        } else {
            self.0.to_bits()
        }
    }
}

impl From<f64> for Value {
    fn from(v: f64) -> Self {
        Value(v)
    }
}
impl From<i64> for Value {
    fn from(v: i64) -> Self {
        Value(v as f64)
    }
}

impl PartialEq for Value {
    fn eq(&self, other: &Self) -> bool {
        self.key() == other.key()
    }
}
impl Eq for Value {}
impl Hash for Value {
    fn hash<H: Hasher>(&self, state: &mut H) {
        self.key().hash(state)
    }
}
impl PartialOrd for Value {
    fn partial_cmp(&self, other: &Self) -> Option<Ordering> {
        Some(self.cmp(other))
    }
}
impl Ord for Value {
    fn cmp(&self, other: &Self) -> Ordering {
        if self == other {
            Ordering::Equal
        } else {
            self.0.total_cmp(&other.0)
        }
    }
}

impl fmt::Display for Value {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self.as_int() {
            Some(i) => write!(f, "{i}"),
            None => write!(f, "{}", self.0),
        }
    }
}
impl fmt::Debug for Value {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        fmt::Display::fmt(self, f)
    }
}

/// A comparison of a function literal.
#[derive(Copy, Clone, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum Cmp {
    /// `=`
    Eq,
    /// `!=`
    Ne,
    /// `<`
    Lt,
    /// `<=`
    Le,
    /// `>`
    Gt,
    /// `>=`
    Ge,
}

impl Cmp {
    /// Does `actual ⊙ reference` hold? Equality uses [`Value::EPS`].
    #[inline]
    pub fn holds(self, actual: Value, reference: Value) -> bool {
        let (a, b) = (actual.0, reference.0);
        let eq = (a - b).abs() < Value::EPS;
        match self {
            Cmp::Eq => eq,
            Cmp::Ne => !eq,
            Cmp::Lt => a < b && !eq,
            Cmp::Le => a < b || eq,
            Cmp::Gt => a > b && !eq,
            Cmp::Ge => a > b || eq,
        }
    }

    /// The operator as written in both text formats.
    pub fn as_str(self) -> &'static str {
        match self {
            Cmp::Eq => "=",
            Cmp::Ne => "!=",
            Cmp::Lt => "<",
            Cmp::Le => "<=",
            Cmp::Gt => ">",
            Cmp::Ge => ">=",
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn integers_print_without_fraction_and_reals_round_trip() {
        assert_eq!(Value(4.0).to_string(), "4");
        assert_eq!(Value(-2.0).to_string(), "-2");
        let v = Value(0.1 + 0.2);
        assert_eq!(
            v.to_string().parse::<f64>().unwrap().to_bits(),
            v.0.to_bits()
        );
    }

    #[test]
    fn comparisons() {
        assert!(Cmp::Le.holds(Value(3.0), Value(3.0)));
        assert!(!Cmp::Lt.holds(Value(3.0), Value(3.0)));
        assert!(Cmp::Gt.holds(Value(4.0), Value(3.0)));
        assert!(Cmp::Ne.holds(Value(4.0), Value(3.0)));
        assert!(!Cmp::Ne.holds(Value(3.0), Value(3.0)));
        assert_eq!(Value(0.0), Value(-0.0));
    }
}
