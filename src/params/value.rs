//! Plain scene values: what a Lua scene table becomes before any plugin reads it.

use std::collections::BTreeMap;

/// The most values a scene may convert to (about 70 MB of plain data at most).
pub const MAX_VALUES: usize = 1 << 21;

/// A Lua value converted to plain Rust data (functions are kept as handles for maps).
#[derive(Clone, Debug)]
pub enum Value {
    /// `true` / `false`.
    Bool(bool),
    /// Any Lua number.
    Number(f64),
    /// A string.
    Str(String),
    /// A sequence `{a, b, c}`.
    List(Vec<Value>),
    /// A table with string keys.
    Table(BTreeMap<String, Value>),
    /// A Lua function (frame maps, color maps, height functions).
    Function(mlua::Function),
}

impl Value {
    /// A short description of the value's kind, for error messages.
    pub fn kind(&self) -> &'static str {
        match self {
            Value::Bool(_) => "a boolean",
            Value::Number(_) => "a number",
            Value::Str(_) => "a string",
            Value::List(_) => "a list",
            Value::Table(_) => "a table",
            Value::Function(_) => "a function",
        }
    }

    /// The value written back in Lua-like syntax, for error messages (`got …`).
    pub fn show(&self) -> String {
        match self {
            Value::Bool(b) => b.to_string(),
            Value::Number(x) => show_number(*x),
            Value::Str(s) => format!("{s:?}"),
            Value::List(v) => {
                let items: Vec<String> = v.iter().take(6).map(Value::show).collect();
                let more = if v.len() > 6 { ", …" } else { "" };
                format!("{{{}{more}}}", items.join(", "))
            }
            Value::Table(m) => {
                let keys: Vec<&str> = m.keys().take(6).map(String::as_str).collect();
                format!("a table with keys {}", keys.join(", "))
            }
            Value::Function(_) => "a function".into(),
        }
    }

    /// Converts a Lua value; `path` names it in errors. Tables mixing list and string keys,
    /// non-string keys, cycles deeper than 64 levels and more than [`MAX_VALUES`] values in all
    /// are errors.
    pub fn from_lua(v: mlua::Value, path: &str) -> Result<Option<Value>, String> {
        let mut budget = MAX_VALUES;
        Self::convert(v, path, 0, &mut budget)
    }

    fn convert(
        v: mlua::Value,
        path: &str,
        depth: usize,
        budget: &mut usize,
    ) -> Result<Option<Value>, String> {
        if depth > 64 {
            return Err(format!(
                "{path}: tables nested deeper than 64 levels (a cycle?)"
            ));
        }
        // A table shared n times is converted n times: without a budget, 40 levels of
        // `t = {t, t}` (a few hundred bytes of Lua) would expand to 2⁴⁰ values outside the
        // sandbox's memory limit.
        if *budget == 0 {
            return Err(format!(
                "{path}: the scene has more than {MAX_VALUES} values (counting a shared table once per use)"
            ));
        }
        *budget -= 1;
        Ok(Some(match v {
            mlua::Value::Nil => return Ok(None),
            mlua::Value::Boolean(b) => Value::Bool(b),
            mlua::Value::Integer(i) => Value::Number(i as f64),
            mlua::Value::Number(x) => Value::Number(x),
            mlua::Value::String(s) => Value::Str(s.to_string_lossy()),
            mlua::Value::Function(f) => Value::Function(f),
            mlua::Value::Table(t) => {
                let len = t.raw_len();
                let mut list = Vec::with_capacity(len);
                let mut map = BTreeMap::new();
                for pair in t.pairs::<mlua::Value, mlua::Value>() {
                    let (k, v) = pair.map_err(|e| format!("{path}: {e}"))?;
                    match k {
                        mlua::Value::Integer(i) if i >= 1 && (i as usize) <= len => {
                            let p = format!("{path}[{i}]");
                            if let Some(v) = Self::convert(v, &p, depth + 1, budget)? {
                                list.push((i, v));
                            }
                        }
                        mlua::Value::String(s) => {
                            let key = s.to_string_lossy();
                            let p = if path.is_empty() {
                                key.clone()
                            } else {
                                format!("{path}.{key}")
                            };
                            if let Some(v) = Self::convert(v, &p, depth + 1, budget)? {
                                map.insert(key, v);
                            }
                        }
                        other => {
                            return Err(format!(
                                "{path}: table keys must be strings or list indices, got {}",
                                other.type_name()
                            ))
                        }
                    }
                }
                if !list.is_empty() && !map.is_empty() {
                    return Err(format!(
                        "{path}: a table mixes list entries and named keys ({})",
                        map.keys().cloned().collect::<Vec<_>>().join(", ")
                    ));
                }
                if map.is_empty() && !list.is_empty() {
                    list.sort_by_key(|(i, _)| *i);
                    Value::List(list.into_iter().map(|(_, v)| v).collect())
                } else {
                    Value::Table(map)
                }
            }
            other => {
                return Err(format!(
                    "{path}: unsupported Lua value {}",
                    other.type_name()
                ))
            }
        }))
    }
}

/// Formats a number the way a user would write it.
pub fn show_number(x: f64) -> String {
    if x.is_nan() {
        "nan".into()
    } else if x.is_infinite() {
        if x > 0.0 {
            "inf".into()
        } else {
            "-inf".into()
        }
    } else if x == x.trunc() && x.abs() < 1e15 {
        format!("{}", x as i64)
    } else {
        format!("{x}")
    }
}
