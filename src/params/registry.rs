//! Registries of plugins by name, each plugin with its parameter declaration, and "did you mean"
//! suggestions for unknown names.
//!
//! Every plugin registers an [`Entry`]: its name, a one-line doc, its declared [`Param`]s, an
//! example and its factory. [`Registry::build`] hands the bag the declarations (the registry's
//! common keys, `type`, and the plugin's own), so each typed read validates against them and
//! quotes their meaning in errors; [`crate::docs::catalog`] lists every registry and plain table for the
//! generated docs ([`crate::docs`]).

use super::decl::{Kind, Param, Type};
use super::{Params, Value};
use anyhow::{bail, Result};

/// A plugin factory: reads its parameters from a bag and builds the object.
pub type Factory<T> = fn(&mut Params) -> Result<T>;

/// One registered plugin.
pub struct Entry<T> {
    /// The name used in scenes (`type = "…"`).
    pub name: &'static str,
    /// One-line description.
    pub doc: &'static str,
    /// The parameters it reads (besides the registry's common ones).
    pub params: &'static [Param],
    /// A Lua expression of a table using it (shown in the docs and run by the tests).
    pub example: &'static str,
    /// The source file whose header documents it (`file!()`), checked against `params`.
    pub source: &'static str,
    /// The factory.
    pub build: Factory<T>,
}

/// A name → factory table for one kind of plugin (BRDFs, shapes, lights, …).
pub struct Registry<T: 'static> {
    /// What the registry holds.
    pub kind: Kind,
    /// Keys every plugin of this kind takes (declared on every bag the registry builds).
    pub common: &'static [Param],
    /// The plugins, in documentation order.
    pub entries: &'static [Entry<T>],
}

/// The `type` key of every plugin table.
pub static TYPE_KEY: [Param; 1] = [Param::required(
    "type",
    Type::Str,
    "which plugin (its registered name)",
)];

/// A registered plugin without its factory: what the docs and `lustre plugins` show.
#[derive(Clone, Copy)]
pub struct Info {
    /// Its kind.
    pub kind: Kind,
    /// Its name.
    pub name: &'static str,
    /// One-line description.
    pub doc: &'static str,
    /// Its own parameters.
    pub params: &'static [Param],
    /// The keys every plugin of its kind takes.
    pub common: &'static [Param],
    /// A Lua example.
    pub example: &'static str,
    /// Its source file.
    pub source: &'static str,
}

impl<T> Registry<T> {
    /// Looks up `name`, or fails with the nearest known names.
    pub fn get(&self, name: &str) -> Result<&Entry<T>> {
        if let Some(e) = self.entries.iter().find(|e| e.name == name) {
            return Ok(e);
        }
        bail!(
            "unknown {} type {name:?}{}",
            self.kind.word(),
            suggest(name, &self.names())
        )
    }

    /// The registered names, in order.
    pub fn names(&self) -> Vec<&'static str> {
        self.entries.iter().map(|e| e.name).collect()
    }

    /// Every plugin's declaration, in order.
    pub fn infos(&self) -> Vec<Info> {
        self.entries
            .iter()
            .map(|e| Info {
                kind: self.kind,
                name: e.name,
                doc: e.doc,
                params: e.params,
                common: self.common,
                example: e.example,
                source: e.source,
            })
            .collect()
    }

    /// Builds the plugin named by the bag's `type` key (or `default` when it has none); the bag
    /// gets the plugin's declarations, and keys it did not read are an error.
    pub fn build(&self, p: &mut Params, default: Option<&str>) -> Result<T> {
        p.add_declarations(&TYPE_KEY);
        p.add_declarations(self.common);
        let names = || self.names().join(", ");
        let name = match (p.take("type"), default) {
            (Some(Value::Str(s)), _) => s,
            (None, Some(d)) => d.to_string(),
            (None, None) => {
                return Err(p.error_at(
                    "type",
                    &format!("which {} ({}); missing", self.kind.word(), names()),
                ))
            }
            (Some(v), _) => {
                return Err(p.error_at(
                    "type",
                    &format!(
                        "which {}, one of {}; got {}",
                        self.kind.word(),
                        names(),
                        v.show()
                    ),
                ))
            }
        };
        let entry = self
            .get(&name)
            .map_err(|e| p.error_at("type", &e.to_string()))?;
        p.add_declarations(entry.params);
        let obj = (entry.build)(p)?;
        p.finish()?;
        Ok(obj)
    }
}

pub use crate::script::error::suggest;
