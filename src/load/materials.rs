//! The scene's materials: built by name from its `materials` table, or inline at a shape, each
//! reused from an earlier load when its table (Lua functions included) did not change.

use super::digest;
use super::reuse::{RebuildReport, Reuse};
use crate::brdf::{BrdfRef, BRDFS};
use crate::params::lua_fn::LuaContext;
use crate::params::{suggest, Params, Value};
use crate::scene::NONE;
use crate::script::Sandbox;
use anyhow::{anyhow, Result};
use std::collections::BTreeMap;
use std::path::PathBuf;
use std::sync::Arc;

/// Materials by name, built lazily from the scene's `materials` table.
pub(super) struct Materials<'a> {
    /// The key path of the `materials` table (`materials`, or inside a tile
    /// `materials.cloth.tile.materials`).
    pub prefix: String,
    pub file: String,
    pub dir: PathBuf,
    pub table: BTreeMap<String, Value>,
    pub index: BTreeMap<String, u32>,
    pub list: Vec<BrdfRef>,
    pub names: Vec<String>,
    pub lua: Option<Arc<LuaContext>>,
    pub sandbox: &'a Sandbox,
    pub reuse: &'a Reuse,
    pub report: RebuildReport,
}

impl Materials<'_> {
    /// Builds the material at `path` from its table, or reuses it when it did not change.
    fn build(&mut self, path: &str, v: Value) -> Result<BrdfRef> {
        let key = (!digest::needs_live_lua(&v))
            .then(|| digest::Digester::new(self.sandbox.lua()).value(&v))
            .flatten()
            .map(|d| {
                let dir = digest::of_bytes("dir", self.dir.to_string_lossy().as_bytes());
                digest::combine("material", &[d, dir])
            });
        let (file, dir, lua) = (&self.file, &self.dir, self.lua.clone());
        self.reuse.part(
            "material",
            key,
            path,
            self.lua.as_deref(),
            &mut self.report,
            || {
                let mut p = Params::from_value(file, path, v)?
                    .with_dir(dir)
                    .with_lua(lua);
                BRDFS.build(&mut p, None)
            },
        )
    }

    pub fn build_all(&mut self) -> Result<()> {
        for (name, v) in std::mem::take(&mut self.table) {
            let path = format!("{}.{name}", self.prefix);
            let b = self.build(&path, v)?;
            self.index.insert(name.clone(), self.list.len() as u32);
            self.list.push(b);
            self.names.push(name);
        }
        Ok(())
    }

    /// Resolves a `material` value found at key path `path`: a name, an inline table, or absent
    /// (a grey Lambert for ordinary shapes, black for emitters).
    pub fn resolve(&mut self, path: &str, v: Option<Value>, default_grey: bool) -> Result<u32> {
        let err = |msg: String| anyhow!("{}: {path}: {msg}", self.file);
        let v = match v {
            Some(v) => v,
            None if default_grey => Value::Table(BTreeMap::from([(
                "type".into(),
                Value::Str("lambert".into()),
            )])),
            None => return Ok(NONE),
        };
        match v {
            Value::Str(name) => self.index.get(&name).copied().ok_or_else(|| {
                let known: Vec<&str> = self.index.keys().map(String::as_str).collect();
                err(format!(
                    "undefined material {name:?}{}",
                    suggest(&name, &known)
                ))
            }),
            v @ Value::Table(_) => {
                let b = self.build(path, v)?;
                self.list.push(b);
                self.names.push(path.to_string());
                Ok(self.list.len() as u32 - 1)
            }
            v => Err(err(format!(
                "expected a material name or table, got {}",
                v.show()
            ))),
        }
    }
}
