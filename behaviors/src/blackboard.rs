//! The blackboard: typed values shared by the leaves of one tree.
//!
//! Every key a tree uses is known when the tree is loaded, so keys are resolved to [`Key`]
//! indices once and a tick reads and writes a flat vector: no hashing on the hot path.

use std::collections::HashMap;
use std::fmt;

/// The type of a blackboard value or a leaf parameter.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum ValueType {
    Bool,
    Int,
    Float,
    Text,
    /// A list of numbers: a point `[x, y]`, a pose `[x, y, heading]`, a range reading set.
    Numbers,
    /// Anything: used by generic leaves such as `set`.
    Any,
}

impl ValueType {
    /// The word used in YAML declarations and messages.
    pub fn as_str(self) -> &'static str {
        match self {
            ValueType::Bool => "bool",
            ValueType::Int => "int",
            ValueType::Float => "float",
            ValueType::Text => "text",
            ValueType::Numbers => "numbers",
            ValueType::Any => "any",
        }
    }

    /// Whether a value of type `other` may be stored where `self` is expected.
    /// An int is accepted where a float is expected; `Any` accepts everything.
    pub fn accepts(self, other: ValueType) -> bool {
        self == other
            || self == ValueType::Any
            || other == ValueType::Any
            || (self == ValueType::Float && other == ValueType::Int)
    }
}

impl fmt::Display for ValueType {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.as_str())
    }
}

/// A blackboard value.
#[derive(Debug, Clone, PartialEq)]
pub enum Value {
    Bool(bool),
    Int(i64),
    Float(f64),
    Text(String),
    Numbers(Vec<f64>),
}

impl Value {
    /// The type of this value.
    pub fn value_type(&self) -> ValueType {
        match self {
            Value::Bool(_) => ValueType::Bool,
            Value::Int(_) => ValueType::Int,
            Value::Float(_) => ValueType::Float,
            Value::Text(_) => ValueType::Text,
            Value::Numbers(_) => ValueType::Numbers,
        }
    }

    /// The value as a float; ints widen.
    pub fn as_f64(&self) -> Option<f64> {
        match *self {
            Value::Float(x) => Some(x),
            Value::Int(i) => Some(i as f64),
            _ => None,
        }
    }

    /// The value as an int.
    pub fn as_i64(&self) -> Option<i64> {
        match *self {
            Value::Int(i) => Some(i),
            _ => None,
        }
    }

    /// The value as a bool.
    pub fn as_bool(&self) -> Option<bool> {
        match *self {
            Value::Bool(b) => Some(b),
            _ => None,
        }
    }

    /// The value as text.
    pub fn as_text(&self) -> Option<&str> {
        match self {
            Value::Text(s) => Some(s),
            _ => None,
        }
    }

    /// Equality for expectations: floats (and ints against floats) compare within `tol`.
    pub fn approx_eq(&self, other: &Value, tol: f64) -> bool {
        match (self, other) {
            (Value::Numbers(a), Value::Numbers(b)) => {
                a.len() == b.len() && a.iter().zip(b).all(|(x, y)| (x - y).abs() <= tol)
            }
            (a, b) => match (a.as_f64(), b.as_f64()) {
                (Some(x), Some(y)) => (x - y).abs() <= tol,
                _ => a == b,
            },
        }
    }
}

impl fmt::Display for Value {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Value::Bool(b) => write!(f, "{b}"),
            Value::Int(i) => write!(f, "{i}"),
            Value::Float(x) => write!(f, "{x:?}"),
            Value::Text(s) => write!(f, "{s:?}"),
            Value::Numbers(v) => {
                f.write_str("[")?;
                for (i, x) in v.iter().enumerate() {
                    if i > 0 {
                        f.write_str(", ")?;
                    }
                    write!(f, "{x:?}")?;
                }
                f.write_str("]")
            }
        }
    }
}

/// A resolved blackboard key: an index into a [`Blackboard`] built from the same layout.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct Key(pub u32);

/// The names and types of every key a tree uses, fixed at load time.
#[derive(Debug, Clone, Default)]
pub struct BlackboardLayout {
    names: Vec<String>,
    types: Vec<ValueType>,
    by_name: HashMap<String, Key>,
}

impl BlackboardLayout {
    /// An empty layout.
    pub fn new() -> Self {
        Self::default()
    }

    /// The key for `name`, adding it with type `ty` if it is new. For an existing key of type
    /// `Any`, a concrete `ty` refines it. Returns `Err(existing type)` when the types clash.
    pub fn declare(&mut self, name: &str, ty: ValueType) -> Result<Key, ValueType> {
        if let Some(&key) = self.by_name.get(name) {
            let existing = self.types[key.0 as usize];
            if existing == ValueType::Any {
                self.types[key.0 as usize] = ty;
                return Ok(key);
            }
            if existing.accepts(ty) || (ty == ValueType::Float && existing == ValueType::Int) {
                // Int and float mix freely as numbers: keep the wider type.
                if ty == ValueType::Float {
                    self.types[key.0 as usize] = ValueType::Float;
                }
                return Ok(key);
            }
            return Err(existing);
        }
        let key = Key(self.names.len() as u32);
        self.names.push(name.to_owned());
        self.types.push(ty);
        self.by_name.insert(name.to_owned(), key);
        Ok(key)
    }

    /// The key for `name`, if declared.
    pub fn key(&self, name: &str) -> Option<Key> {
        self.by_name.get(name).copied()
    }

    /// The name of `key`.
    pub fn name(&self, key: Key) -> &str {
        &self.names[key.0 as usize]
    }

    /// The declared type of `key`.
    pub fn value_type(&self, key: Key) -> ValueType {
        self.types[key.0 as usize]
    }

    /// Number of keys.
    pub fn len(&self) -> usize {
        self.names.len()
    }

    /// `true` when no key is declared.
    pub fn is_empty(&self) -> bool {
        self.names.is_empty()
    }

    /// All names, in key order.
    pub fn names(&self) -> impl Iterator<Item = &str> {
        self.names.iter().map(String::as_str)
    }
}

/// The values of one running tree. A key that was never written reads as `None`.
#[derive(Debug, Clone)]
pub struct Blackboard {
    layout: BlackboardLayout,
    values: Vec<Option<Value>>,
}

impl Blackboard {
    /// A blackboard with every key of `layout` unset.
    pub fn new(layout: BlackboardLayout) -> Self {
        let values = vec![None; layout.len()];
        Self { layout, values }
    }

    /// The layout this blackboard was built from.
    pub fn layout(&self) -> &BlackboardLayout {
        &self.layout
    }

    /// The value at `key`, if set.
    #[inline]
    pub fn get(&self, key: Key) -> Option<&Value> {
        self.values.get(key.0 as usize).and_then(Option::as_ref)
    }

    /// The value named `name`, if the key exists and is set.
    pub fn get_by_name(&self, name: &str) -> Option<&Value> {
        self.layout.key(name).and_then(|k| self.get(k))
    }

    /// Store `value` at `key`. Ints stored into a float key become floats, so readers see one
    /// type per key.
    #[inline]
    pub fn set(&mut self, key: Key, value: Value) {
        let value = match (self.layout.value_type(key), value) {
            (ValueType::Float, Value::Int(i)) => Value::Float(i as f64),
            (_, v) => v,
        };
        if let Some(slot) = self.values.get_mut(key.0 as usize) {
            *slot = Some(value);
        }
    }

    /// Store `value` under `name`; `false` if the layout has no such key.
    pub fn set_by_name(&mut self, name: &str, value: Value) -> bool {
        match self.layout.key(name) {
            Some(k) => {
                self.set(k, value);
                true
            }
            None => false,
        }
    }

    /// Every set key with its value, in key order.
    pub fn entries(&self) -> impl Iterator<Item = (&str, &Value)> {
        self.layout.names().zip(&self.values).filter_map(|(n, v)| v.as_ref().map(|v| (n, v)))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn declare_rejects_type_clash_and_widens_numbers() {
        let mut layout = BlackboardLayout::new();
        let k = layout.declare("speed", ValueType::Int).unwrap();
        assert_eq!(layout.declare("speed", ValueType::Float), Ok(k));
        assert_eq!(layout.value_type(k), ValueType::Float);
        assert_eq!(layout.declare("speed", ValueType::Bool), Err(ValueType::Float));
    }

    #[test]
    fn any_is_refined_by_the_first_concrete_type() {
        let mut layout = BlackboardLayout::new();
        let k = layout.declare("x", ValueType::Any).unwrap();
        layout.declare("x", ValueType::Text).unwrap();
        assert_eq!(layout.value_type(k), ValueType::Text);
    }

    #[test]
    fn unset_keys_read_as_none_and_ints_widen_into_float_keys() {
        let mut layout = BlackboardLayout::new();
        let k = layout.declare("v", ValueType::Float).unwrap();
        let mut bb = Blackboard::new(layout);
        assert!(bb.get(k).is_none());
        bb.set(k, Value::Int(2));
        assert_eq!(bb.get(k), Some(&Value::Float(2.0)));
    }

    #[test]
    fn approx_eq_compares_numbers_within_tolerance() {
        assert!(Value::Float(1.0).approx_eq(&Value::Int(1), 1e-9));
        assert!(!Value::Float(1.1).approx_eq(&Value::Int(1), 1e-9));
        assert!(Value::Numbers(vec![1.0, 2.0]).approx_eq(&Value::Numbers(vec![1.0, 2.0 + 1e-12]), 1e-9));
        assert!(!Value::Text("a".into()).approx_eq(&Value::Text("b".into()), 1e-9));
    }
}
