//! `batch.args`: the `--arg KEY=VALUE` values, read-only; an `--arg` the script never reads is
//! an error ([`check_all_read`]), so a typo does not go unnoticed.

use super::{fail, lock, Shared, State};
use crate::params::Value;
use crate::params::{suggest, Default, Param, Range, Type};
use anyhow::{anyhow, Result};
use mlua::{Lua, Table};
use std::collections::BTreeMap;

const ARG_VALUE: [Type; 3] = [Type::Number(Range::ANY), Type::Bool, Type::Str];

/// The declaration of `batch.args`.
pub const ARGS: Param = Param::new(
    "args",
    Type::Dict(&Type::OneOf(&ARG_VALUE)),
    Default::Computed("{} (no --arg)"),
    "the --arg KEY=VALUE values, read-only: numbers and true/false converted, else strings; an --arg the script never reads is an error",
);

/// An `--arg` value: a number, `true`/`false`, else the string.
pub fn value(text: &str) -> Value {
    let t = text.trim();
    if let Ok(x) = t.parse::<f64>() {
        if x.is_finite() {
            return Value::Number(x);
        }
    }
    match t {
        "true" => Value::Bool(true),
        "false" => Value::Bool(false),
        _ => Value::Str(text.to_string()),
    }
}

/// The `--arg` values by key.
pub fn values(args: &[(String, String)]) -> BTreeMap<String, Value> {
    args.iter().map(|(k, v)| (k.clone(), value(v))).collect()
}

/// Fails on the first `--arg` the script never read (`shown` names the script).
pub fn check_all_read(st: &State, shown: &str) -> Result<()> {
    let Some(k) = st.args.keys().find(|k| !st.args_read.contains(*k)) else {
        return Ok(());
    };
    let read: Vec<&str> = st.args_read.iter().map(String::as_str).collect();
    let hint = if read.is_empty() {
        " (it reads no batch.args)".to_string()
    } else {
        format!("{} (it reads: {})", suggest(k, &read), read.join(", "))
    };
    Err(anyhow!(
        "{shown}: --arg {k}: the script never reads batch.args.{k}{hint}"
    ))
}

/// Installs `batch.args`: read-only, remembering which keys the script read.
pub fn install(lua: &Lua, batch: &Table, state: &Shared) -> mlua::Result<()> {
    let args = lua.create_table()?;
    let meta = lua.create_table()?;
    let s = state.clone();
    let index = lua.create_function(move |lua, (_, key): (mlua::Value, String)| {
        let mut st = lock(&s);
        st.args_read.insert(key.clone());
        match st.args.get(&key) {
            None => Ok(mlua::Value::Nil),
            Some(Value::Number(x)) => Ok(mlua::Value::Number(*x)),
            Some(Value::Bool(b)) => Ok(mlua::Value::Boolean(*b)),
            Some(v) => Ok(mlua::Value::String(
                lua.create_string(crate::batch::literal::text(v))?,
            )),
        }
    })?;
    meta.set("__index", index)?;
    let newindex =
        lua.create_function(|lua, (_, key): (mlua::Value, String)| -> mlua::Result<()> {
            Err(fail(
                lua,
                &format!("batch.args.{key}: batch.args is read-only (pass --arg {key}=VALUE)"),
            ))
        })?;
    meta.set("__newindex", newindex)?;
    meta.set("__metatable", false)?;
    args.set_metatable(Some(meta))?;
    batch.set("args", args)
}
