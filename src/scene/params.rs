//! The params bag every plugin factory reads: typed getters that name the key path in errors,
//! and a final check that rejects keys nobody read (listing the accepted ones).

use super::exact::LuaContext;
use super::value::{show_number, Value};
use crate::math::{Rgb, Vec3};
use crate::plugin::suggest;
use crate::texture::Texture;
use anyhow::{anyhow, Result};
use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};
use std::sync::Arc;

/// A table of parameters with its location (`file`, key path) and the keys read so far.
pub struct Params {
    file: String,
    path: String,
    dir: PathBuf,
    map: BTreeMap<String, Value>,
    read: BTreeSet<String>,
    lua: Option<Arc<LuaContext>>,
}

impl Params {
    /// A bag over `map`, found at `path` in `file`.
    pub fn new(file: &str, path: &str, map: BTreeMap<String, Value>) -> Params {
        Params {
            file: file.to_string(),
            path: path.to_string(),
            dir: PathBuf::from("."),
            map,
            read: BTreeSet::new(),
            lua: None,
        }
    }

    /// A bag from a value that must be a table.
    pub fn from_value(file: &str, path: &str, v: Value) -> Result<Params> {
        match v {
            Value::Table(map) => Ok(Params::new(file, path, map)),
            Value::List(l) if l.is_empty() => Ok(Params::new(file, path, BTreeMap::new())),
            other => Err(anyhow!(
                "{file}: {path}: expected a table, got {}",
                other.show()
            )),
        }
    }

    /// Sets the folder that relative file parameters resolve against.
    pub fn with_dir(mut self, dir: &Path) -> Params {
        self.dir = dir.to_path_buf();
        self
    }

    /// Gives the bag (and its children) the scene's Lua context, for Lua color maps.
    pub fn with_lua(mut self, lua: Option<Arc<LuaContext>>) -> Params {
        self.lua = lua;
        self
    }

    /// Takes the folder and the Lua context of `parent` (for a nested bag).
    pub fn inherit(self, parent: &Params) -> Params {
        self.with_dir(&parent.dir).with_lua(parent.lua.clone())
    }

    /// The scene's Lua context, when the bag came from a loaded scene.
    pub fn lua(&self) -> Option<&Arc<LuaContext>> {
        self.lua.as_ref()
    }

    /// A required Lua function.
    pub fn function(&mut self, key: &str) -> Result<mlua::Function> {
        match self.take(key) {
            Some(Value::Function(f)) => Ok(f),
            other => {
                let got = other.map_or("nothing".to_string(), |v| v.show());
                Err(self.error_at(key, &format!("expected a Lua function, got {got}")))
            }
        }
    }

    /// A color parameter that may also be a color map (see [`crate::texture`]); every value
    /// must lie in [0, `hi`].
    pub fn texture_or(&mut self, key: &str, default: Rgb, hi: f32) -> Result<Texture> {
        crate::texture::read(self, key, default, hi)
    }

    /// A file parameter resolved against the scene's folder; it must exist.
    pub fn file_path(&mut self, key: &str) -> Result<PathBuf> {
        let name = self.string(key)?;
        let path = self.dir.join(&name);
        if !path.is_file() {
            return Err(self.error_at(
                key,
                &format!("file {name:?} not found (looked in {})", self.dir.display()),
            ));
        }
        if let Some(lua) = &self.lua {
            lua.record_file(&path);
        }
        Ok(path)
    }

    /// The folder relative file parameters resolve against.
    pub fn dir(&self) -> &Path {
        &self.dir
    }

    /// Looks at the raw value of `key` without marking it read.
    pub fn peek(&self, key: &str) -> Option<&Value> {
        self.map.get(key)
    }

    /// The scene file this bag came from.
    pub fn file(&self) -> &str {
        &self.file
    }

    /// The key path of `key` inside this bag (`materials.steel.alpha_u`).
    pub fn key_path(&self, key: &str) -> String {
        if self.path.is_empty() {
            key.to_string()
        } else {
            format!("{}.{key}", self.path)
        }
    }

    /// An error about `key`, formatted `file: path.key: message`.
    pub fn error_at(&self, key: &str, msg: &str) -> anyhow::Error {
        anyhow!("{}: {}: {msg}", self.file, self.key_path(key))
    }

    /// Whether `key` is present (marks it as accepted).
    pub fn has(&mut self, key: &str) -> bool {
        self.read.insert(key.to_string());
        self.map.contains_key(key)
    }

    /// Takes the raw value of `key` (marks it as accepted).
    pub fn take(&mut self, key: &str) -> Option<Value> {
        self.read.insert(key.to_string());
        self.map.remove(key)
    }

    /// A nested bag for the table at `key`, if present.
    pub fn child(&mut self, key: &str) -> Result<Option<Params>> {
        match self.take(key) {
            None => Ok(None),
            Some(v) => Params::from_value(&self.file, &self.key_path(key), v)
                .map(|c| Some(c.inherit(self))),
        }
    }

    fn number_opt(&mut self, key: &str) -> Result<Option<f64>> {
        match self.take(key) {
            None => Ok(None),
            Some(Value::Number(x)) if x.is_finite() => Ok(Some(x)),
            Some(Value::Number(x)) => Err(self.error_at(
                key,
                &format!("expected a finite number, got {}", show_number(x)),
            )),
            Some(v) => Err(self.error_at(key, &format!("expected a number, got {}", v.show()))),
        }
    }

    /// A required finite number.
    pub fn number(&mut self, key: &str) -> Result<f64> {
        self.number_opt(key)?
            .ok_or_else(|| self.error_at(key, "missing (a number is required)"))
    }

    /// A finite number with a default.
    pub fn number_or(&mut self, key: &str, default: f64) -> Result<f64> {
        Ok(self.number_opt(key)?.unwrap_or(default))
    }

    /// A number in `[lo, hi]` (with a default), with `what` describing the range in errors.
    pub fn number_in(&mut self, key: &str, default: f64, lo: f64, hi: f64) -> Result<f64> {
        let x = self.number_or(key, default)?;
        if x < lo || x > hi {
            return Err(self.error_at(
                key,
                &format!(
                    "expected a number in [{}, {}], got {}",
                    show_number(lo),
                    show_number(hi),
                    show_number(x)
                ),
            ));
        }
        Ok(x)
    }

    /// A number > 0 with a default.
    pub fn positive_or(&mut self, key: &str, default: f64) -> Result<f64> {
        let x = self.number_or(key, default)?;
        if x <= 0.0 {
            return Err(self.error_at(
                key,
                &format!("expected a number > 0, got {}", show_number(x)),
            ));
        }
        Ok(x)
    }

    /// A required number > 0.
    pub fn positive(&mut self, key: &str) -> Result<f64> {
        let x = self.number(key)?;
        if x <= 0.0 {
            return Err(self.error_at(
                key,
                &format!("expected a number > 0, got {}", show_number(x)),
            ));
        }
        Ok(x)
    }

    /// An integer (with a default) in `[lo, hi]`.
    pub fn integer_or(&mut self, key: &str, default: i64, lo: i64, hi: i64) -> Result<i64> {
        let x = self.number_or(key, default as f64)?;
        if x != x.trunc() || x < lo as f64 || x > hi as f64 {
            return Err(self.error_at(
                key,
                &format!(
                    "expected an integer in [{lo}, {hi}], got {}",
                    show_number(x)
                ),
            ));
        }
        Ok(x as i64)
    }

    /// A boolean with a default.
    pub fn bool_or(&mut self, key: &str, default: bool) -> Result<bool> {
        match self.take(key) {
            None => Ok(default),
            Some(Value::Bool(b)) => Ok(b),
            Some(v) => {
                Err(self.error_at(key, &format!("expected true or false, got {}", v.show())))
            }
        }
    }

    fn string_opt(&mut self, key: &str) -> Result<Option<String>> {
        match self.take(key) {
            None => Ok(None),
            Some(Value::Str(s)) => Ok(Some(s)),
            Some(v) => Err(self.error_at(key, &format!("expected a string, got {}", v.show()))),
        }
    }

    /// A required string.
    pub fn string(&mut self, key: &str) -> Result<String> {
        self.string_opt(key)?
            .ok_or_else(|| self.error_at(key, "missing (a string is required)"))
    }

    /// A string with a default.
    pub fn string_or(&mut self, key: &str, default: &str) -> Result<String> {
        Ok(self.string_opt(key)?.unwrap_or_else(|| default.to_string()))
    }

    /// A string that must be one of `choices` (the first is the default).
    pub fn choice(&mut self, key: &str, choices: &[&str]) -> Result<String> {
        let s = self.string_or(key, choices[0])?;
        if !choices.contains(&s.as_str()) {
            return Err(self.error_at(key, &format!("unknown value {s:?}{}", suggest(&s, choices))));
        }
        Ok(s)
    }

    /// A list of exactly `n` finite numbers, or `None` when absent.
    pub fn numbers(&mut self, key: &str, n: usize) -> Result<Option<Vec<f64>>> {
        let Some(v) = self.take(key) else {
            return Ok(None);
        };
        let bad = |p: &Params, v: &Value| {
            p.error_at(
                key,
                &format!("expected a list of {n} finite numbers, got {}", v.show()),
            )
        };
        match &v {
            Value::List(items) if items.len() == n => {
                let mut out = Vec::with_capacity(n);
                for it in items {
                    match it {
                        Value::Number(x) if x.is_finite() => out.push(*x),
                        _ => return Err(bad(self, &v)),
                    }
                }
                Ok(Some(out))
            }
            _ => Err(bad(self, &v)),
        }
    }

    /// A 3-vector `{x, y, z}`, or the default.
    pub fn vec3_or(&mut self, key: &str, default: Vec3) -> Result<Vec3> {
        Ok(self.vec3_opt(key)?.unwrap_or(default))
    }

    /// A 3-vector `{x, y, z}`, if present.
    pub fn vec3_opt(&mut self, key: &str) -> Result<Option<Vec3>> {
        Ok(self
            .numbers(key, 3)?
            .map(|v| Vec3::new(v[0] as f32, v[1] as f32, v[2] as f32)))
    }

    /// A 3-vector `{x, y, z}` or a single number for all three, if present.
    pub fn vec3_or_number(&mut self, key: &str) -> Result<Option<Vec3>> {
        if let Some(Value::Number(x)) = self.map.get(key) {
            let x = *x;
            self.take(key);
            if !x.is_finite() {
                return Err(self.error_at(
                    key,
                    &format!("expected a finite number, got {}", show_number(x)),
                ));
            }
            return Ok(Some(Vec3::splat(x as f32)));
        }
        self.vec3_opt(key)
    }

    /// A 2-vector `{u, v}` or a single number for both, if present.
    pub fn vec2_or_number(&mut self, key: &str) -> Result<Option<glam::Vec2>> {
        if let Some(Value::Number(x)) = self.map.get(key) {
            let x = *x;
            self.take(key);
            if !x.is_finite() {
                return Err(self.error_at(
                    key,
                    &format!("expected a finite number, got {}", show_number(x)),
                ));
            }
            return Ok(Some(glam::Vec2::splat(x as f32)));
        }
        Ok(self
            .numbers(key, 2)?
            .map(|v| glam::Vec2::new(v[0] as f32, v[1] as f32)))
    }

    /// A color: `{r, g, b}` or a single number for grey; components must be ≥ 0.
    pub fn color_or(&mut self, key: &str, default: Rgb) -> Result<Rgb> {
        let c = self.vec3_or_number(key)?.unwrap_or(default);
        if c.min_element() < 0.0 {
            return Err(self.error_at(
                key,
                &format!("expected a color with components ≥ 0, got {c}"),
            ));
        }
        Ok(c)
    }

    /// Rejects keys that no getter asked for, listing the accepted keys.
    pub fn finish(&mut self) -> Result<()> {
        let unknown: Vec<&String> = self
            .map
            .keys()
            .filter(|k| !self.read.contains(*k))
            .collect();
        if let Some(k) = unknown.first() {
            let accepted: Vec<&str> = self.read.iter().map(String::as_str).collect();
            return Err(self.error_at(k, &format!("unknown key{}", suggest(k, &accepted))));
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn bag(pairs: &[(&str, Value)]) -> Params {
        let map = pairs
            .iter()
            .map(|(k, v)| (k.to_string(), v.clone()))
            .collect();
        Params::new("scene.lua", "materials.gold", map)
    }

    #[test]
    fn errors_name_the_file_and_key_path() {
        let mut p = bag(&[("alpha_u", Value::Number(-1.0))]);
        let e = p.positive_or("alpha_u", 0.1).unwrap_err().to_string();
        assert_eq!(
            e,
            "scene.lua: materials.gold.alpha_u: expected a number > 0, got -1"
        );
        let mut p = bag(&[("x", Value::Number(f64::NAN))]);
        assert!(p
            .number("x")
            .unwrap_err()
            .to_string()
            .contains("materials.gold.x: expected a finite number, got nan"));
    }

    #[test]
    fn unknown_keys_list_the_accepted_ones() {
        let mut p = bag(&[("alpah_u", Value::Number(0.1))]);
        p.number_or("alpha_u", 0.1).unwrap();
        p.number_or("alpha_v", 0.1).unwrap();
        let e = p.finish().unwrap_err().to_string();
        assert!(
            e.contains("materials.gold.alpah_u: unknown key; did you mean \"alpha_u\""),
            "{e}"
        );
        assert!(e.contains("known: alpha_u, alpha_v"), "{e}");
    }

    #[test]
    fn colors_accept_grey_and_triples() {
        let mut p = bag(&[
            ("a", Value::Number(0.5)),
            ("b", Value::List(vec![Value::Number(1.0); 3])),
        ]);
        assert_eq!(p.color_or("a", Rgb::ZERO).unwrap(), Rgb::splat(0.5));
        assert_eq!(p.color_or("b", Rgb::ZERO).unwrap(), Rgb::ONE);
        assert!(p.finish().is_ok());
    }
}
