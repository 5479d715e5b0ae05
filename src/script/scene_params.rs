//! Scene parameters: a scene declares its own named values and reads them in its script, so one
//! value can drive several places (a weave's frame map and its colour map) and a sweep can reach
//! a script's locals, which `--set` (applied to the returned table) cannot:
//!
//! ```lua
//! local P = lustre.params {
//!   tiles = { default = 8, min = 1, max = 200, doc = "weave repeats per unit of u" },
//!   warp  = { default = {0.05, 0.08, 0.3}, min = 0, max = 1, doc = "warp colour" },
//! }
//! ```
//!
//! Each declaration takes `default` (a number, boolean, string or list of numbers; required),
//! `min` and `max` (numbers, for numbers and each entry of a list) and `doc`. The call returns a
//! table of the values: the one given by `--param NAME=VALUE` (render and watch; the value is
//! read as Lua, like `--set`'s), by a batch job's `params` of that name, or else the default.
//! A given value must have the default's type (a list, its length) and lie in the range; a
//! `--param` naming no declared parameter is an error (a batch job's other `params` are only
//! recorded). The declarations, with the values used, are listed by `lustre params SCENE` and
//! recorded in a batch manifest.

use std::collections::BTreeMap;
use std::sync::{Arc, Mutex};

use mlua::{Lua, Table, Value};

use super::error::suggest;
use super::sandbox::caller_where;

/// A value given for a scene parameter.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Given {
    /// The parameter's name.
    pub name: String,
    /// The value as Lua source text (unquoted text that is not Lua is a string).
    pub text: String,
    /// Whether naming an undeclared parameter is an error (`--param`) or not (batch `params`).
    pub strict: bool,
}

impl Given {
    /// Parses `NAME=VALUE`.
    pub fn parse(spec: &str, strict: bool) -> Result<Given, String> {
        let (name, text) = spec
            .split_once('=')
            .ok_or_else(|| format!("--param {spec}: expected NAME=VALUE"))?;
        let name = name.trim();
        if name.is_empty() || !name.chars().all(|c| c.is_alphanumeric() || c == '_') {
            return Err(format!(
                "--param {spec}: a parameter name is letters, digits and _"
            ));
        }
        Ok(Given {
            name: name.to_string(),
            text: text.trim().to_string(),
            strict,
        })
    }
}

/// One declared parameter, with the value the scene got.
#[derive(Clone, Debug, PartialEq)]
pub struct Declared {
    /// Its name.
    pub name: String,
    /// The default, shown as Lua.
    pub default: String,
    /// The lower bound, if any.
    pub min: Option<f64>,
    /// The upper bound, if any.
    pub max: Option<f64>,
    /// What it means.
    pub doc: String,
    /// The value used, shown as Lua.
    pub value: String,
    /// Whether the value was given (else it is the default).
    pub given: bool,
    /// Where it was declared (`scene.lua:3`).
    pub at: String,
    /// Its type, as messages name it (`a number`, `a list of 3 numbers`).
    pub kind: String,
}

/// The given values and the declarations seen so far.
#[derive(Debug, Default)]
pub struct ParamState {
    given: Vec<Given>,
    declared: Vec<Declared>,
}

/// Shared handle to a sandbox's parameters.
pub type SharedParams = Arc<Mutex<ParamState>>;

fn lock(p: &SharedParams) -> std::sync::MutexGuard<'_, ParamState> {
    p.lock().unwrap_or_else(|e| e.into_inner())
}

/// A number as Lua would print it (`8`, `0.05`).
fn show_number(x: f64) -> String {
    format!("{x}")
}

/// A Lua value as Lua source (numbers as `%.14g`-like, strings quoted, lists in braces).
fn show(v: &Value) -> String {
    match v {
        Value::Integer(i) => i.to_string(),
        Value::Number(x) => show_number(*x),
        Value::Boolean(b) => b.to_string(),
        Value::String(s) => format!("{:?}", s.to_string_lossy()),
        Value::Table(t) => {
            let items: Vec<String> = t
                .clone()
                .sequence_values::<Value>()
                .filter_map(|v| v.ok())
                .map(|v| show(&v))
                .collect();
            format!("{{{}}}", items.join(", "))
        }
        other => other.type_name().to_string(),
    }
}

/// The numbers of a list of numbers, or `None`.
fn numbers(v: &Value) -> Option<Vec<f64>> {
    let Value::Table(t) = v else { return None };
    let mut out = Vec::new();
    for x in t.clone().sequence_values::<Value>() {
        match x.ok()? {
            Value::Integer(i) => out.push(i as f64),
            Value::Number(n) => out.push(n),
            _ => return None,
        }
    }
    (!out.is_empty()).then_some(out)
}

fn number(v: &Value) -> Option<f64> {
    match v {
        Value::Integer(i) => Some(*i as f64),
        Value::Number(n) => Some(*n),
        _ => None,
    }
}

/// The kind of a default, as the message names it.
fn kind(v: &Value) -> Option<String> {
    match v {
        Value::Integer(_) | Value::Number(_) => Some("a number".into()),
        Value::Boolean(_) => Some("a boolean".into()),
        Value::String(_) => Some("a string".into()),
        Value::Table(_) => numbers(v).map(|n| format!("a list of {} numbers", n.len())),
        _ => None,
    }
}

/// Whether `v` has the type of `default` (a list: the same length).
fn same_kind(v: &Value, default: &Value) -> bool {
    match (number(default), numbers(default)) {
        (Some(_), _) => number(v).is_some_and(f64::is_finite),
        (_, Some(d)) => {
            numbers(v).is_some_and(|n| n.len() == d.len() && n.iter().all(|x| x.is_finite()))
        }
        _ => std::mem::discriminant(v) == std::mem::discriminant(default),
    }
}

/// Whether every number of `v` lies in [min, max].
fn in_range(v: &Value, min: Option<f64>, max: Option<f64>) -> bool {
    let xs = number(v)
        .map(|x| vec![x])
        .or_else(|| numbers(v))
        .unwrap_or_default();
    xs.iter()
        .all(|&x| min.is_none_or(|m| x >= m) && max.is_none_or(|m| x <= m))
}

fn range_text(min: Option<f64>, max: Option<f64>) -> String {
    let s = |x: Option<f64>, inf: &str| x.map_or(inf.to_string(), show_number);
    format!("[{}, {}]", s(min, "-inf"), s(max, "inf"))
}

/// The value text of a given parameter read as Lua (unquoted non-Lua text is a string).
fn parse_given(lua: &Lua, text: &str) -> Value {
    match lua
        .load(format!("return {text}"))
        .set_name("=--param")
        .eval::<Value>()
    {
        Ok(
            v @ (Value::Integer(_)
            | Value::Number(_)
            | Value::Boolean(_)
            | Value::String(_)
            | Value::Table(_)),
        ) => v,
        _ => lua
            .create_string(text)
            .map(Value::String)
            .unwrap_or(Value::Nil),
    }
}

/// One declaration: its value (given or default), checked.
fn declare(
    lua: &Lua,
    state: &SharedParams,
    name: &str,
    decl: Value,
    at: &str,
) -> Result<Value, String> {
    let here = format!("{at}lustre.params: {name}");
    let Value::Table(d) = decl else {
        return Err(format!(
            "{here}: expected {{ default = …, min = …, max = …, doc = … }}, got {}",
            decl.type_name()
        ));
    };
    for pair in d.clone().pairs::<Value, Value>() {
        let (k, _) = pair.map_err(|e| format!("{here}: {e}"))?;
        let key = match &k {
            Value::String(s) => s.to_string_lossy(),
            other => show(other),
        };
        if !["default", "min", "max", "doc"].contains(&key.as_str()) {
            return Err(format!(
                "{here}.{key}: unknown key (a declaration takes default, min, max and doc)"
            ));
        }
    }
    let default: Value = d.get("default").map_err(|e| format!("{here}: {e}"))?;
    let Some(what) = kind(&default) else {
        return Err(format!(
            "{here}.default: expected a number, boolean, string or list of numbers, got {}",
            if default.is_nil() {
                "nothing".to_string()
            } else {
                show(&default)
            }
        ));
    };
    let bound = |key: &str| -> Result<Option<f64>, String> {
        match d.get::<Value>(key).map_err(|e| format!("{here}: {e}"))? {
            Value::Nil => Ok(None),
            v => number(&v)
                .filter(|x| x.is_finite())
                .map(Some)
                .ok_or_else(|| format!("{here}.{key}: expected a number, got {}", show(&v))),
        }
    };
    let (min, max) = (bound("min")?, bound("max")?);
    if (min.is_some() || max.is_some()) && number(&default).is_none() && numbers(&default).is_none()
    {
        return Err(format!("{here}: min and max apply to numbers only"));
    }
    if !in_range(&default, min, max) {
        return Err(format!(
            "{here}.default: {} is outside {}",
            show(&default),
            range_text(min, max)
        ));
    }
    let doc = match d.get::<Value>("doc").map_err(|e| format!("{here}: {e}"))? {
        Value::Nil => String::new(),
        Value::String(s) => s.to_string_lossy(),
        v => return Err(format!("{here}.doc: expected a string, got {}", show(&v))),
    };
    let mut st = lock(state);
    if let Some(prev) = st.declared.iter().find(|p| p.name == name) {
        return Err(format!("{here}: declared twice (first at {})", prev.at));
    }
    let given = st.given.iter().rev().find(|g| g.name == name).cloned();
    let value = match &given {
        None => default.clone(),
        Some(g) => {
            let v = parse_given(lua, &g.text);
            if !same_kind(&v, &default) {
                return Err(format!(
                    "{at}--param {name}={}: expected {what} (the default is {})",
                    g.text,
                    show(&default)
                ));
            }
            if !in_range(&v, min, max) {
                let doc = if doc.is_empty() {
                    String::new()
                } else {
                    format!(" ({doc})")
                };
                return Err(format!(
                    "{at}--param {name}={}: outside {}{doc}",
                    g.text,
                    range_text(min, max)
                ));
            }
            v
        }
    };
    st.declared.push(Declared {
        name: name.to_string(),
        default: show(&default),
        min,
        max,
        doc,
        value: show(&value),
        given: given.is_some(),
        at: at.trim_end_matches(": ").to_string(),
        kind: what,
    });
    Ok(value)
}

/// Installs the `lustre` global with `lustre.params` in `lua`, reading and recording `state`.
pub fn install(lua: &Lua, state: SharedParams) -> mlua::Result<()> {
    let lustre = lua.create_table()?;
    let f = lua.create_function(move |lua, decls: Value| {
        let at = caller_where(lua);
        let Value::Table(decls) = decls else {
            return Err(mlua::Error::runtime(format!(
                "{at}lustre.params: expected a table of declarations {{ name = {{ default = … }} }}, got {}",
                decls.type_name()
            )));
        };
        // Sorted, so errors and listings come in one order.
        let mut by_name: BTreeMap<String, Value> = BTreeMap::new();
        for pair in decls.pairs::<Value, Value>() {
            let (k, v) = pair?;
            match k {
                Value::String(s) => {
                    by_name.insert(s.to_string_lossy(), v);
                }
                other => {
                    return Err(mlua::Error::runtime(format!(
                        "{at}lustre.params: parameter names are strings, got {}",
                        show(&other)
                    )))
                }
            }
        }
        let out: Table = lua.create_table()?;
        for (name, decl) in by_name {
            let v = declare(lua, &state, &name, decl, &at).map_err(mlua::Error::runtime)?;
            out.raw_set(name, v)?;
        }
        Ok(out)
    })?;
    lustre.raw_set("params", f)?;
    lua.globals().raw_set("lustre", lustre)
}

/// A new state holding the values given.
pub fn shared(given: Vec<Given>) -> SharedParams {
    Arc::new(Mutex::new(ParamState {
        given,
        declared: Vec::new(),
    }))
}

/// The declarations recorded so far.
pub fn declared(state: &SharedParams) -> Vec<Declared> {
    lock(state).declared.clone()
}

/// An error for the first strictly given parameter that no declaration named (with a
/// suggestion), once the scene has run.
pub fn check_given(state: &SharedParams, scene: &str) -> Result<(), String> {
    let st = lock(state);
    let names: Vec<&str> = st.declared.iter().map(|d| d.name.as_str()).collect();
    for g in st.given.iter().filter(|g| g.strict) {
        if !names.contains(&g.name.as_str()) {
            let hint = if names.is_empty() {
                "; it declares none (a scene declares them with lustre.params, see the README)"
                    .to_string()
            } else {
                suggest(&g.name, &names)
            };
            return Err(format!(
                "--param {}: {scene} declares no parameter named '{}'{hint}",
                g.name, g.name
            ));
        }
    }
    Ok(())
}
