//! A scene table read key by key where each part uses it (pbrt-v4's `ParameterDictionary` with
//! `ReportUnused`, Mitsuba's `Properties`): every read marks its key, and [`Table::finish`]
//! refuses whatever is left — a key of another type or method — with file:line:column. The
//! table is also a [`weft_synth::params::Source`], so weft-synth's methods read their own keys
//! (with their own defaults) straight from the scene.

use super::toml::Ctx;
use crate::error::{Error, Result};
use serde::de::DeserializeOwned;
use std::collections::{BTreeMap, BTreeSet};
use std::path::PathBuf;
use toml::Spanned;
use weft_synth::params::{Params, Source, Value};

/// The raw keys of one table, each with its position.
pub(super) type RawTable = BTreeMap<String, Spanned<toml::Value>>;

/// One table being read.
pub(super) struct Table<'c> {
    ctx: &'c Ctx<'c>,
    /// How messages name it, e.g. `[textures.wood]`.
    pub(super) name: String,
    at: usize,
    entries: RawTable,
    read: BTreeSet<String>,
    /// The given values read through weft-synth, in order (for cache keys).
    pub(super) taken: Vec<(String, String)>,
    /// Paths resolved through weft-synth (their contents belong in cache keys).
    pub(super) paths: Vec<PathBuf>,
}

impl<'c> Table<'c> {
    /// The table `raw`, named `name` in messages.
    pub(super) fn new(ctx: &'c Ctx<'c>, name: String, raw: &Spanned<RawTable>) -> Self {
        Table {
            ctx,
            name,
            at: raw.span().start,
            entries: raw.get_ref().clone(),
            read: BTreeSet::new(),
            taken: Vec::new(),
            paths: Vec::new(),
        }
    }

    /// Whether the user gave `key` (does not mark it read).
    pub(super) fn has(&self, key: &str) -> bool {
        self.entries.contains_key(key)
    }

    /// An error at the table's header.
    pub(super) fn err(&self, msg: impl std::fmt::Display) -> Error {
        Error::at_offset(
            self.ctx.file,
            self.ctx.src,
            self.at,
            format!("{}: {msg}", self.name),
        )
    }

    /// An error at `key`'s value (at the header when the key is absent).
    pub(super) fn err_at(&self, key: &str, msg: impl std::fmt::Display) -> Error {
        let at = self.entries.get(key).map_or(self.at, |v| v.span().start);
        Error::at_offset(
            self.ctx.file,
            self.ctx.src,
            at,
            format!("{}: {msg}", self.name),
        )
    }

    /// `key` as a `T`, if given.
    pub(super) fn get<T: DeserializeOwned>(&mut self, key: &str) -> Result<Option<T>> {
        self.read.insert(key.to_owned());
        let Some(v) = self.entries.get(key) else {
            return Ok(None);
        };
        if let Some(f) = first_unusable_float(v.get_ref()) {
            return Err(self.err_at(
                key,
                format!("`{key}`: {f} is not a usable number (weft computes in f32: finite, at most {:e})", f32::MAX),
            ));
        }
        T::deserialize(v.get_ref().clone())
            .map(Some)
            .map_err(|e| self.err_at(key, format!("`{key}`: {}", e.message())))
    }

    /// `key` as a `T`, `default` when not given.
    pub(super) fn or<T: DeserializeOwned>(&mut self, key: &str, default: T) -> Result<T> {
        Ok(self.get(key)?.unwrap_or(default))
    }

    /// `key` as a `T`; an error when not given.
    pub(super) fn require<T: DeserializeOwned>(&mut self, key: &str) -> Result<T> {
        self.get(key)?
            .ok_or_else(|| self.err(format!("needs key `{key}`")))
    }

    /// A path relative to the scene file.
    pub(super) fn resolve(&self, p: &str) -> PathBuf {
        self.ctx.resolve(p)
    }

    /// Runs a weft-synth constructor on this table; its errors point at the key they name.
    pub(super) fn synth<T>(
        &mut self,
        f: impl FnOnce(&mut Params) -> weft_synth::Result<T>,
    ) -> Result<T> {
        let r = f(&mut Params::new(self));
        r.map_err(|e| self.synth_error(e))
    }

    /// A weft-synth error as a scene error at the key it names (or the table).
    pub(super) fn synth_error(&self, e: weft_synth::Error) -> Error {
        match e {
            weft_synth::Error::Param(m) => {
                let key = self
                    .entries
                    .keys()
                    .find(|k| m.contains(&format!("`{k}`")))
                    .cloned();
                match key {
                    Some(k) => self.err_at(&k, m),
                    None => self.err(m),
                }
            }
            weft_synth::Error::File { file, msg } => {
                Error::file(&file, format!("{}: {msg}", self.name))
            }
        }
    }

    /// Refuses every key that nothing read: it does not apply to a table of `kind`.
    pub(super) fn finish(&self, kind: &str) -> Result<()> {
        match self.entries.keys().find(|k| !self.read.contains(*k)) {
            None => Ok(()),
            Some(k) => Err(self.err_at(
                k,
                format!("key `{k}` does not apply to a table of type `{kind}`"),
            )),
        }
    }
}

/// The first float in `v` (or in its arrays and tables) that is NaN, infinite or beyond f32's
/// range: such a value would turn into NaN or infinity in the renderer's arithmetic.
fn first_unusable_float(v: &toml::Value) -> Option<f64> {
    match v {
        toml::Value::Float(f) if !f.is_finite() || f.abs() > f32::MAX as f64 => Some(*f),
        toml::Value::Array(a) => a.iter().find_map(first_unusable_float),
        toml::Value::Table(t) => t.values().find_map(first_unusable_float),
        _ => None,
    }
}

impl Source for Table<'_> {
    fn take(&mut self, key: &str) -> Option<Value> {
        self.read.insert(key.to_owned());
        let v = match self.entries.get(key)?.get_ref() {
            toml::Value::Integer(i) => Value::Int(*i),
            toml::Value::Float(f) => Value::Float(*f),
            toml::Value::Boolean(b) => Value::Bool(*b),
            toml::Value::String(s) => Value::Text(s.clone()),
            other => Value::Text(other.to_string()),
        };
        self.taken.push((key.to_owned(), v.to_string()));
        Some(v)
    }

    fn resolve(&mut self, path: &str) -> PathBuf {
        let p = self.ctx.resolve(path);
        self.paths.push(p.clone());
        p
    }
}
