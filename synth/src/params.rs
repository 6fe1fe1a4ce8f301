//! Parameters by name, read where they are used (as pbrt-v4's `ParameterDictionary` and
//! Mitsuba's `Properties`): every method reads its own keys, each with the default of its
//! `Default`, through a [`Params`] over some [`Source`] — a scene file's table or the command
//! line. The source records which keys were read, so the caller can refuse the rest; a default
//! therefore exists once, in the method's own file.

use crate::{Error, Result};
use std::path::PathBuf;
use std::str::FromStr;

/// One parameter's value as its source holds it.
#[derive(Clone, Debug, PartialEq)]
pub enum Value {
    /// An integer (a TOML integer).
    Int(i64),
    /// A real number (a TOML float).
    Float(f64),
    /// A boolean.
    Bool(bool),
    /// Text: a TOML string, or any value typed on the command line (parsed when read).
    Text(String),
}

impl std::fmt::Display for Value {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Value::Int(v) => write!(f, "{v}"),
            Value::Float(v) => write!(f, "{v}"),
            Value::Bool(v) => write!(f, "{v}"),
            Value::Text(v) => write!(f, "{v:?}"),
        }
    }
}

/// Where parameters come from.
pub trait Source {
    /// The value of `key` if the user gave one; the source remembers that `key` was read.
    fn take(&mut self, key: &str) -> Option<Value>;
    /// A path as the user wrote it, made usable (a scene resolves it against its folder).
    fn resolve(&mut self, path: &str) -> PathBuf;
}

/// A [`Source`] of named text values, as a command line gives them: every value is text,
/// parsed when read; paths are used as given. `read` lists the keys taken.
#[derive(Clone, Debug, Default)]
pub struct TextSource {
    /// The given (key, value) pairs.
    pub values: Vec<(String, String)>,
    /// Keys read so far.
    pub read: Vec<String>,
}

impl Source for TextSource {
    fn take(&mut self, key: &str) -> Option<Value> {
        let v = self.values.iter().find(|(k, _)| k == key)?.1.clone();
        self.read.push(key.to_owned());
        Some(Value::Text(v))
    }
    fn resolve(&mut self, path: &str) -> PathBuf {
        PathBuf::from(path)
    }
}

impl TextSource {
    /// The given keys no method read.
    pub fn unread(&self) -> Vec<&str> {
        self.values
            .iter()
            .map(|(k, _)| k.as_str())
            .filter(|k| !self.read.iter().any(|r| r == k))
            .collect()
    }
}

/// Typed reads from a [`Source`]: each method's constructor reads its keys through this.
pub struct Params<'a> {
    src: &'a mut dyn Source,
}

fn bad(key: &str, v: &Value, want: &str) -> Error {
    Error::Param(format!("`{key}` = {v}: expected {want}"))
}

impl<'a> Params<'a> {
    /// Reads from `src`.
    pub fn new(src: &'a mut dyn Source) -> Self {
        Params { src }
    }

    /// A non-negative integer, if given.
    pub fn opt_usize(&mut self, key: &str) -> Result<Option<usize>> {
        Ok(match self.src.take(key) {
            None => None,
            Some(Value::Int(i)) if i >= 0 => Some(i as usize),
            Some(Value::Text(t)) if t.trim().parse::<usize>().is_ok() => {
                Some(t.trim().parse().unwrap_or_default())
            }
            Some(v) => return Err(bad(key, &v, "a non-negative integer")),
        })
    }

    /// A non-negative integer, `default` when not given.
    pub fn usize(&mut self, key: &str, default: usize) -> Result<usize> {
        Ok(self.opt_usize(key)?.unwrap_or(default))
    }

    /// A non-negative integer that fits in 32 bits, `default` when not given.
    pub fn u32(&mut self, key: &str, default: u32) -> Result<u32> {
        match self.opt_usize(key)? {
            None => Ok(default),
            Some(v) => u32::try_from(v)
                .map_err(|_| Error::Param(format!("`{key}` = {v}: expected at most {}", u32::MAX))),
        }
    }

    /// A real number, if given (integers are accepted).
    /// NaN and infinities are refused (no parameter of weft means anything with them).
    pub fn opt_f64(&mut self, key: &str) -> Result<Option<f64>> {
        let v = match self.src.take(key) {
            None => None,
            Some(Value::Float(f)) => Some(f),
            Some(Value::Int(i)) => Some(i as f64),
            Some(Value::Text(t)) if t.trim().parse::<f64>().is_ok() => {
                Some(t.trim().parse().unwrap_or_default())
            }
            Some(v) => return Err(bad(key, &v, "a number")),
        };
        match v {
            Some(f) if !f.is_finite() || f.abs() > f32::MAX as f64 => Err(Error::Param(format!(
                "`{key}` = {f}: expected a finite number (at most {:e})",
                f32::MAX
            ))),
            v => Ok(v),
        }
    }

    /// A real number, `default` when not given.
    pub fn f64(&mut self, key: &str, default: f64) -> Result<f64> {
        Ok(self.opt_f64(key)?.unwrap_or(default))
    }

    /// A real number in f32, `default` when not given.
    pub fn f32(&mut self, key: &str, default: f32) -> Result<f32> {
        Ok(self.opt_f64(key)?.map_or(default, |v| v as f32))
    }

    /// A boolean, `default` when not given.
    pub fn bool(&mut self, key: &str, default: bool) -> Result<bool> {
        Ok(match self.src.take(key) {
            None => default,
            Some(Value::Bool(b)) => b,
            Some(Value::Text(t)) if t == "true" || t == "false" => t == "true",
            Some(v) => return Err(bad(key, &v, "true or false")),
        })
    }

    /// A name parsed by `T`'s `FromStr` (whose error lists the choices), `default` when not given.
    pub fn parse<T: FromStr<Err = String>>(&mut self, key: &str, default: T) -> Result<T> {
        match self.src.take(key) {
            None => Ok(default),
            Some(Value::Text(t)) => t
                .parse()
                .map_err(|e: String| Error::Param(format!("`{key}`: {e}"))),
            Some(v) => Err(bad(key, &v, "a name")),
        }
    }

    /// A file path (resolved by the source), if given.
    pub fn path(&mut self, key: &str) -> Result<Option<PathBuf>> {
        match self.src.take(key) {
            None => Ok(None),
            Some(Value::Text(t)) => Ok(Some(self.src.resolve(&t))),
            Some(v) => Err(bad(key, &v, "a file path")),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn src(pairs: &[(&str, &str)]) -> TextSource {
        TextSource {
            values: pairs
                .iter()
                .map(|(k, v)| (k.to_string(), v.to_string()))
                .collect(),
            read: Vec::new(),
        }
    }

    #[test]
    fn typed_reads_defaults_and_unread_keys() {
        let mut s = src(&[("patch", "48"), ("k", "0.5"), ("colour", "red")]);
        let mut p = Params::new(&mut s);
        assert_eq!(p.usize("patch", 32).unwrap(), 48);
        assert_eq!(p.f32("k", 0.01).unwrap(), 0.5);
        assert_eq!(p.usize("overlap", 7).unwrap(), 7);
        assert_eq!(s.unread(), vec!["colour"]);
    }

    #[test]
    fn wrong_types_name_the_key() {
        let mut s = src(&[("patch", "-3")]);
        let e = Params::new(&mut s).usize("patch", 32).unwrap_err();
        assert!(e.to_string().contains("`patch`"), "{e}");
        let mut s = src(&[("tileable", "yes")]);
        assert!(Params::new(&mut s).bool("tileable", false).is_err());
    }
}
