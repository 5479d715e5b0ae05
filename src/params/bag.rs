//! The params bag every plugin factory reads: typed getters that take their type, range and
//! default from the parameter's declaration ([`crate::params::Param`]), errors that name the key
//! path and quote the declared meaning (`materials.steel.alpha_u: roughness along the tangent, a
//! number in [0.0001, 1]; got -1`), and a final check that rejects keys nobody read (listing the
//! declared ones).
//!
//! A bag gets its declarations from the registry that builds it (or from the scene loader, for
//! plain tables); reading a key the bag does not declare is a bug in Lustre, reported by
//! [`Params::finish`] (the tests run every scene and example through it).

mod read;

use super::lua_fn::LuaContext;
use super::value::Value;
use crate::params::decl::find;
use crate::params::suggest;
use crate::params::{Default, Param, Type};
use anyhow::{anyhow, Result};
use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};
use std::sync::{Arc, Mutex};

/// A table of parameters with its location (`file`, key path), its declarations and the keys
/// read so far.
pub struct Params {
    file: String,
    path: String,
    dir: PathBuf,
    map: BTreeMap<String, Value>,
    read: BTreeSet<String>,
    lua: Option<Arc<LuaContext>>,
    decls: Vec<&'static [Param]>,
    undeclared: Mutex<BTreeSet<String>>,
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
            decls: Vec::new(),
            undeclared: Mutex::new(BTreeSet::new()),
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

    /// Declares the keys the bag accepts (in addition to any declared before).
    pub fn declare(mut self, params: &'static [Param]) -> Params {
        self.add_declarations(params);
        self
    }

    /// Declares more accepted keys; the first declaration of a name wins.
    pub fn add_declarations(&mut self, params: &'static [Param]) {
        if !self.decls.iter().any(|d| std::ptr::eq(*d, params)) {
            self.decls.push(params);
        }
    }

    /// Every declared parameter, in declaration order.
    pub fn declarations(&self) -> impl Iterator<Item = &'static Param> + '_ {
        self.decls.iter().flat_map(|d| d.iter())
    }

    /// The declaration of `key`, if the bag has one (without recording anything).
    pub fn declaration(&self, key: &str) -> Option<&'static Param> {
        self.decls.iter().find_map(|d| find(d, key))
    }

    /// The declaration of `key`; a bag with declarations records an undeclared read (a bug,
    /// reported by [`Params::finish`]).
    fn lookup(&self, key: &str) -> Option<&'static Param> {
        let d = self.declaration(key);
        if d.is_none() && !self.decls.is_empty() {
            self.undeclared
                .lock()
                .unwrap_or_else(|e| e.into_inner())
                .insert(key.to_string());
        }
        d
    }

    /// The declaration of `key` that a typed getter needs.
    fn param(&self, key: &str) -> Result<&'static Param> {
        self.lookup(key)
            .ok_or_else(|| self.bug(key, "is read but not declared"))
    }

    fn bug(&self, key: &str, what: &str) -> anyhow::Error {
        anyhow!(
            "{}: {}: internal error in Lustre: the parameter {what} (please report this)",
            self.file,
            self.key_path(key)
        )
    }

    /// The scene's Lua context, when the bag came from a loaded scene.
    pub fn lua(&self) -> Option<&Arc<LuaContext>> {
        self.lua.as_ref()
    }

    /// The folder relative file parameters resolve against.
    pub fn dir(&self) -> &Path {
        &self.dir
    }

    /// Looks at the raw value of `key` without marking it read (a look, not a read: it needs no
    /// declaration).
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
        } else if key.is_empty() {
            self.path.clone()
        } else {
            format!("{}.{key}", self.path)
        }
    }

    /// An error about `key`, formatted `file: path.key: message`.
    pub fn error_at(&self, key: &str, msg: &str) -> anyhow::Error {
        anyhow!("{}: {}: {msg}", self.file, self.key_path(key))
    }

    /// "meaning, expectation" for `key` from its declaration (what errors quote).
    pub fn expects(&self, key: &str) -> String {
        match self.declaration(key) {
            Some(d) => d.expects(),
            None => "an invalid value".into(),
        }
    }

    /// The error for a bad value of `key`: `file: path.key: meaning, expectation; got …`.
    pub fn invalid(&self, key: &str, got: &str) -> anyhow::Error {
        self.error_at(key, &format!("{}; got {got}", self.expects(key)))
    }

    /// The error for a missing required `key`. When the bag holds an undeclared key that looks
    /// like a misspelling of it (`alpah_u` for `alpha_u`), the error names that key first.
    pub fn missing(&self, key: &str) -> anyhow::Error {
        if let Some(typo) = self.misspelling_of(key) {
            return self.error_at(
                &typo,
                &format!(
                    "unknown key; did you mean {key:?}? ({key}: {}; missing)",
                    self.expects(key)
                ),
            );
        }
        self.error_at(key, &format!("{}; missing", self.expects(key)))
    }

    /// An unread, undeclared key of the bag within a small edit distance of `key`.
    fn misspelling_of(&self, key: &str) -> Option<String> {
        self.map
            .keys()
            .filter(|k| !self.read.contains(*k) && self.declaration(k).is_none())
            .map(|k| (strsim::levenshtein(k, key), k))
            .filter(|(d, k)| *d <= 2 || strsim::jaro_winkler(k, key) > 0.9)
            .min_by_key(|(d, _)| *d)
            .map(|(_, k)| k.clone())
    }

    /// Whether `key` is present (marks it as accepted).
    pub fn has(&mut self, key: &str) -> bool {
        self.lookup(key);
        self.read.insert(key.to_string());
        self.map.contains_key(key)
    }

    /// Takes the raw value of `key` (marks it as accepted).
    pub fn take(&mut self, key: &str) -> Option<Value> {
        self.lookup(key);
        self.read.insert(key.to_string());
        self.map.remove(key)
    }

    /// A nested bag for the table at `key`, if present; a key declared as a plain table
    /// ([`Type::Table`]) hands the nested bag that table's declarations.
    pub fn child(&mut self, key: &str) -> Result<Option<Params>> {
        let schema = self.lookup(key).and_then(|d| {
            d.ty.alternatives().into_iter().find_map(|t| match t {
                Type::Table(s) => Some(s.params),
                _ => None,
            })
        });
        match self.take(key) {
            None => Ok(None),
            Some(v @ (Value::Table(_) | Value::List(_))) => {
                let mut c = Params::from_value(&self.file, &self.key_path(key), v.clone())
                    .map_err(|_| self.invalid(key, &v.show()))?
                    .inherit(self);
                if let Some(s) = schema {
                    c.add_declarations(s);
                }
                Ok(Some(c))
            }
            Some(v) if self.declaration(key).is_some() => Err(self.invalid(key, &v.show())),
            Some(v) => Params::from_value(&self.file, &self.key_path(key), v).map(Some),
        }
    }

    /// The nested bag at `key`, or an empty one (with the same declarations) when absent.
    pub fn child_or_empty(&mut self, key: &str) -> Result<Params> {
        match self.child(key)? {
            Some(c) => Ok(c),
            None => {
                let mut c =
                    Params::new(&self.file, &self.key_path(key), BTreeMap::new()).inherit(self);
                if let Some(Type::Table(s)) = self.declaration(key).map(|d| &d.ty) {
                    c.add_declarations(s.params);
                }
                Ok(c)
            }
        }
    }

    /// The alternative of `key`'s declared type that `pick` selects (a getter's own kind).
    fn typed<T>(&self, key: &str, pick: impl Fn(&'static Type) -> Option<T>) -> Result<T> {
        let d = self.param(key)?;
        d.ty.alternatives()
            .into_iter()
            .find_map(pick)
            .ok_or_else(|| self.bug(key, "is read with a getter that does not match its type"))
    }

    /// The static default of `key` as `f`'s type, or the error for a missing required key.
    fn default_of<T>(&self, key: &str, f: impl Fn(&Default) -> Option<T>) -> Result<T> {
        let d = self.param(key)?;
        if matches!(d.default, Default::Required) {
            return Err(self.missing(key));
        }
        f(&d.default).ok_or_else(|| {
            self.bug(
                key,
                "has no static default of this type; the plugin must supply it",
            )
        })
    }

    /// Rejects keys that no getter asked for, listing the declared keys (or the ones read, for a
    /// bag without declarations); reports reads of undeclared keys as internal errors.
    pub fn finish(&mut self) -> Result<()> {
        let first = self
            .undeclared
            .lock()
            .unwrap_or_else(|e| e.into_inner())
            .iter()
            .next()
            .cloned();
        if let Some(k) = first {
            return Err(self.bug(&k, "is read but not declared"));
        }
        let unknown: Vec<&String> = self
            .map
            .keys()
            .filter(|k| !self.read.contains(*k))
            .collect();
        let Some(k) = unknown.first() else {
            return Ok(());
        };
        if let Some(d) = self.declaration(k) {
            return Err(self.error_at(
                k,
                &format!("{} — not used with the other settings here", d.doc),
            ));
        }
        let accepted: Vec<&str> = if self.decls.is_empty() {
            self.read.iter().map(String::as_str).collect()
        } else {
            let mut seen = BTreeSet::new();
            self.declarations()
                .map(|d| d.name)
                .filter(|n| seen.insert(*n))
                .collect()
        };
        Err(self.error_at(k, &format!("unknown key{}", suggest(k, &accepted))))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::math::Rgb;
    use crate::params::Range;

    static DECL: &[Param] = &[
        Param::number(
            "alpha_u",
            Range::closed(1e-4, 1.0),
            0.1,
            "roughness along the tangent",
        ),
        Param::number(
            "alpha_v",
            Range::closed(1e-4, 1.0),
            0.1,
            "roughness along the binormal",
        ),
        Param::required("radius", Type::Number(Range::POSITIVE), "the radius"),
        Param::reflectance("a", &[0.0, 0.0, 0.0], "a color"),
        Param::reflectance("b", &[0.0, 0.0, 0.0], "another color"),
        Param::choice("distribution", &["ggx", "beckmann"], "the distribution"),
        Param::integer("n", Range::closed(1.0, 8.0), 2, "a count"),
    ];

    fn bag(pairs: &[(&str, Value)]) -> Params {
        let map = pairs
            .iter()
            .map(|(k, v)| (k.to_string(), v.clone()))
            .collect();
        Params::new("scene.lua", "materials.gold", map).declare(DECL)
    }

    #[test]
    fn errors_name_the_file_and_key_path_and_quote_the_meaning() {
        let mut p = bag(&[("alpha_u", Value::Number(-1.0))]);
        let e = p.number("alpha_u").unwrap_err().to_string();
        assert_eq!(
            e,
            "scene.lua: materials.gold.alpha_u: roughness along the tangent, a number in [0.0001, 1]; got -1"
        );
        let mut p = bag(&[("alpha_u", Value::Number(f64::NAN))]);
        assert!(p
            .number("alpha_u")
            .unwrap_err()
            .to_string()
            .ends_with("; got nan"));
        let mut p = bag(&[]);
        assert_eq!(
            p.number("radius").unwrap_err().to_string(),
            "scene.lua: materials.gold.radius: the radius, a number > 0; missing"
        );
        let mut p = bag(&[("n", Value::Number(2.5))]);
        assert!(p
            .integer("n")
            .unwrap_err()
            .to_string()
            .contains("a count, an integer in [1, 8]; got 2.5"));
    }

    #[test]
    fn defaults_and_choices_come_from_the_declaration() {
        let mut p = bag(&[("distribution", Value::Str("becmann".into()))]);
        assert_eq!(p.number("alpha_v").unwrap(), 0.1);
        assert_eq!(p.integer("n").unwrap(), 2);
        let e = p.choice("distribution").unwrap_err().to_string();
        assert!(
            e.contains("one of \"ggx\", \"beckmann\"; got \"becmann\"; did you mean \"beckmann\"?"),
            "{e}"
        );
    }

    #[test]
    fn a_misspelt_required_key_is_named_with_its_suggestion() {
        static DECL: [Param; 1] = [Param::required(
            "alpha_u",
            Type::Number(Range::POSITIVE),
            "roughness along the tangent",
        )];
        let map = BTreeMap::from([("alpah_u".to_string(), Value::Number(0.1))]);
        let mut p = Params::new("scene.lua", "materials.gold", map).declare(&DECL);
        let e = p.number("alpha_u").unwrap_err().to_string();
        assert!(
            e.starts_with(
                "scene.lua: materials.gold.alpah_u: unknown key; did you mean \"alpha_u\"?"
            ),
            "{e}"
        );
        assert!(e.contains("alpha_u: roughness along the tangent"), "{e}");
        // A far-off extra key does not hide the missing one.
        let map = BTreeMap::from([("colour".to_string(), Value::Number(0.1))]);
        let mut p = Params::new("scene.lua", "materials.gold", map).declare(&DECL);
        let e = p.number("alpha_u").unwrap_err().to_string();
        assert!(e.starts_with("scene.lua: materials.gold.alpha_u: "), "{e}");
        assert!(e.ends_with("missing"), "{e}");
    }

    #[test]
    fn unknown_keys_list_the_declared_ones() {
        let mut p = bag(&[("alpah_u", Value::Number(0.1))]);
        p.number("alpha_u").unwrap();
        let e = p.finish().unwrap_err().to_string();
        assert!(
            e.contains("materials.gold.alpah_u: unknown key; did you mean \"alpha_u\""),
            "{e}"
        );
        assert!(e.contains("known: alpha_u, alpha_v, radius"), "{e}");
    }

    #[test]
    fn reading_an_undeclared_key_is_reported_as_a_bug() {
        let mut p = bag(&[]);
        assert!(p.number("alpha").is_err());
        assert!(p.take("beta").is_none());
        let e = p.finish().unwrap_err().to_string();
        assert!(e.contains("internal error"), "{e}");
    }

    #[test]
    fn colors_accept_grey_and_triples_within_range() {
        let mut p = bag(&[
            ("a", Value::Number(0.5)),
            ("b", Value::List(vec![Value::Number(1.0); 3])),
        ]);
        assert_eq!(p.color("a").unwrap(), Rgb::splat(0.5));
        assert_eq!(p.color("b").unwrap(), Rgb::ONE);
        assert!(p.finish().is_ok());
        let mut p = bag(&[("a", Value::Number(2.0))]);
        let e = p.color("a").unwrap_err().to_string();
        assert!(
            e.contains("components in [0, 1]) or a color map; got {2, 2, 2}"),
            "{e}"
        );
    }
}
