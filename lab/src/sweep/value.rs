//! Parameter values of a sweep, and the parameters an experiment kind reads
//! (their types, ranges, defaults).

use serde_json::Value as Json;
use std::collections::BTreeMap;
use std::fmt;

/// The value of one parameter in one cell.
#[derive(Clone, Debug, PartialEq)]
pub enum Value {
    /// An integer (seeds, counts).
    Int(i64),
    /// A real number (score parameters).
    Float(f64),
    /// A name (experiment, learner, trigger, …).
    Str(String),
}

impl Value {
    /// The integer, if it is one.
    pub fn as_i64(&self) -> Option<i64> {
        match self {
            Value::Int(i) => Some(*i),
            _ => None,
        }
    }
    /// The number (integers too).
    pub fn as_f64(&self) -> Option<f64> {
        match self {
            Value::Int(i) => Some(*i as f64),
            Value::Float(f) => Some(*f),
            Value::Str(_) => None,
        }
    }
    /// The name, if it is one.
    pub fn as_str(&self) -> Option<&str> {
        match self {
            Value::Str(s) => Some(s),
            _ => None,
        }
    }
    /// The value in JSON (a number or a string).
    pub fn to_json(&self) -> Json {
        match self {
            Value::Int(i) => Json::from(*i),
            Value::Float(f) => Json::from(*f),
            Value::Str(s) => Json::from(s.as_str()),
        }
    }
    /// The exact, version-independent text of the value that cell ids hash
    /// (floats by their bits, so `1e-5` and `0.00001` are the same value).
    pub fn canonical(&self) -> String {
        match self {
            Value::Int(i) => format!("i:{i}"),
            Value::Float(f) => format!("f:{:016x}", f.to_bits()),
            Value::Str(s) => format!("s:{s}"),
        }
    }
    /// The kind of value, for messages.
    pub fn type_name(&self) -> &'static str {
        match self {
            Value::Int(_) => "an integer",
            Value::Float(_) => "a float",
            Value::Str(_) => "a string",
        }
    }
}

impl fmt::Display for Value {
    /// Integers and names as they are, floats in Rust's shortest round-trip
    /// form with exponent for small and large magnitudes (`1e-5`, `30.0`).
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Value::Int(i) => write!(f, "{i}"),
            Value::Float(x) => write!(f, "{x:?}"),
            Value::Str(s) => f.write_str(s),
        }
    }
}

/// The values a parameter takes.
#[derive(Clone, Debug, PartialEq)]
pub enum ParamType {
    /// An integer in `min..=max`.
    Int {
        /// Smallest value.
        min: i64,
        /// Largest value.
        max: i64,
    },
    /// A real number in `min..=max` (integers are accepted and converted).
    Float {
        /// Smallest value.
        min: f64,
        /// Largest value.
        max: f64,
    },
    /// One of these names.
    Choice(Vec<&'static str>),
}

/// A parameter an experiment kind reads: its name, values, default and
/// meaning (listed in docs/sweeps.md).
#[derive(Clone, Debug)]
pub struct ParamDef {
    /// The key in the spec file.
    pub name: &'static str,
    /// Its values.
    pub ty: ParamType,
    /// The value of cells that do not set it.
    pub default: Value,
    /// One line of documentation.
    pub doc: &'static str,
}

impl ParamDef {
    /// Check `v` against the parameter's type and range; integers become
    /// floats for float parameters. The error is one readable sentence.
    pub fn check(&self, v: Value) -> Result<Value, String> {
        let bad = |what: String| format!("`{}` must be {what}, got {v}", self.name);
        match (&self.ty, &v) {
            (ParamType::Int { min, max }, Value::Int(i)) => {
                if (*min..=*max).contains(i) {
                    Ok(v)
                } else {
                    Err(bad(range_text(*min, *max)))
                }
            }
            (ParamType::Float { min, max }, Value::Int(_) | Value::Float(_)) => {
                let x = v.as_f64().unwrap_or(f64::NAN);
                if x >= *min && x <= *max {
                    Ok(Value::Float(x))
                } else {
                    Err(bad(format!("a number in [{min:?}, {max:?}]")))
                }
            }
            (ParamType::Choice(names), Value::Str(s)) => {
                if names.contains(&s.as_str()) {
                    Ok(v)
                } else {
                    Err(bad(format!("one of {}", names.join(", "))))
                }
            }
            (ty, _) => Err(format!(
                "`{}` must be {}, got {} ({v})",
                self.name,
                match ty {
                    ParamType::Int { .. } => "an integer",
                    ParamType::Float { .. } => "a number",
                    ParamType::Choice(_) => "a string",
                },
                v.type_name()
            )),
        }
    }

    /// The values in words, for docs and messages.
    pub fn values_text(&self) -> String {
        match &self.ty {
            ParamType::Int { min, max } => range_text(*min, *max),
            ParamType::Float { min, max } => format!("a number in [{min:?}, {max:?}]"),
            ParamType::Choice(names) => names.join(", "),
        }
    }
}

fn range_text(min: i64, max: i64) -> String {
    if max == i64::MAX {
        format!("an integer ≥ {min}")
    } else {
        format!("an integer in {min}..={max}")
    }
}

/// A cell's parameters with every default filled in, as an experiment kind
/// reads them.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Params(pub BTreeMap<String, Value>);

impl Params {
    /// The given values, then the defaults of `defs` for what is not given.
    pub fn resolve(given: &BTreeMap<String, Value>, defs: &[ParamDef]) -> Params {
        let mut m = given.clone();
        for d in defs {
            m.entry(d.name.to_string())
                .or_insert_with(|| d.default.clone());
        }
        Params(m)
    }
    /// A value (`None` when neither given nor defaulted).
    pub fn get(&self, name: &str) -> Option<&Value> {
        self.0.get(name)
    }
    /// An integer parameter.
    pub fn int(&self, name: &str) -> Result<i64, String> {
        self.get(name)
            .and_then(Value::as_i64)
            .ok_or_else(|| format!("parameter `{name}` is not an integer"))
    }
    /// A count (a non-negative integer parameter).
    pub fn count(&self, name: &str) -> Result<usize, String> {
        let i = self.int(name)?;
        usize::try_from(i).map_err(|_| format!("parameter `{name}` must be ≥ 0, got {i}"))
    }
    /// A real parameter.
    pub fn float(&self, name: &str) -> Result<f64, String> {
        self.get(name)
            .and_then(Value::as_f64)
            .ok_or_else(|| format!("parameter `{name}` is not a number"))
    }
    /// A name parameter.
    pub fn name(&self, name: &str) -> Result<&str, String> {
        self.get(name)
            .and_then(Value::as_str)
            .ok_or_else(|| format!("parameter `{name}` is not a string"))
    }
    /// Every value as a JSON object.
    pub fn to_json(&self) -> Json {
        Json::Object(
            self.0
                .iter()
                .map(|(k, v)| (k.clone(), v.to_json()))
                .collect(),
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn def(ty: ParamType) -> ParamDef {
        ParamDef {
            name: "x",
            ty,
            default: Value::Int(0),
            doc: "",
        }
    }

    #[test]
    fn check_converts_integers_for_floats_and_enforces_ranges() {
        let f = def(ParamType::Float { min: 0.0, max: 1.0 });
        assert_eq!(f.check(Value::Int(1)), Ok(Value::Float(1.0)));
        assert!(
            f.check(Value::Float(1.5))
                .unwrap_err()
                .contains("[0.0, 1.0]")
        );
        assert!(f.check(Value::Str("a".into())).is_err());
        let i = def(ParamType::Int {
            min: 1,
            max: i64::MAX,
        });
        assert_eq!(i.check(Value::Int(3)), Ok(Value::Int(3)));
        assert!(i.check(Value::Int(0)).unwrap_err().contains("≥ 1"));
        assert!(
            i.check(Value::Float(2.0))
                .unwrap_err()
                .contains("an integer")
        );
        let c = def(ParamType::Choice(vec!["a", "b"]));
        assert!(
            c.check(Value::Str("c".into()))
                .unwrap_err()
                .contains("a, b")
        );
    }

    #[test]
    fn canonical_text_identifies_floats_by_value_not_spelling() {
        assert_eq!(
            Value::Float(1e-5).canonical(),
            Value::Float(0.00001).canonical()
        );
        assert_ne!(Value::Float(1.0).canonical(), Value::Int(1).canonical());
        assert_eq!(Value::Float(1e-5).to_string(), "1e-5");
        assert_eq!(Value::Float(30.0).to_string(), "30.0");
    }
}
