//! Reports: a batch script's `rows` function, run once every job is rendered, turned into a CSV
//! file (and printed). Rows are Lua tables of numbers, strings and booleans; the columns are the
//! declared ones, else every key used, sorted.

use super::api::Report;
use crate::script::Sandbox;
use anyhow::{anyhow, Result};
use mlua::{Lua, Table};
use std::collections::BTreeSet;

/// Converts JSON to a Lua value (objects → tables, arrays → sequences).
pub fn json_to_lua(lua: &Lua, v: &serde_json::Value) -> mlua::Result<mlua::Value> {
    use serde_json::Value as J;
    Ok(match v {
        J::Null => mlua::Value::Nil,
        J::Bool(b) => mlua::Value::Boolean(*b),
        J::Number(n) => match n.as_i64() {
            Some(i) => mlua::Value::Integer(i),
            None => mlua::Value::Number(n.as_f64().unwrap_or(f64::NAN)),
        },
        J::String(s) => mlua::Value::String(lua.create_string(s)?),
        J::Array(a) => {
            let t = lua.create_table()?;
            for x in a {
                t.push(json_to_lua(lua, x)?)?;
            }
            mlua::Value::Table(t)
        }
        J::Object(m) => {
            let t = lua.create_table()?;
            for (k, x) in m {
                t.set(k.as_str(), json_to_lua(lua, x)?)?;
            }
            mlua::Value::Table(t)
        }
    })
}

/// Runs the report's `rows` function on `results` (a JSON array, one object per job) and
/// returns the CSV text and the number of rows.
pub fn run(
    sandbox: &Sandbox,
    report: &Report,
    results: &serde_json::Value,
) -> Result<(String, usize)> {
    let lua = sandbox.lua();
    let at = &report.declared_at;
    let arg = json_to_lua(lua, results).map_err(|e| anyhow!("{at}: batch.report: {e}"))?;
    let rows: mlua::Value = sandbox.call(&report.rows, arg)?;
    let mlua::Value::Table(rows) = rows else {
        return Err(anyhow!(
            "{at}: batch.report: rows must return a list of tables, got {}",
            rows.type_name()
        ));
    };
    let mut list: Vec<Table> = Vec::new();
    for (i, r) in rows.sequence_values::<mlua::Value>().enumerate() {
        match r? {
            mlua::Value::Table(t) => list.push(t),
            other => {
                return Err(anyhow!(
                    "{at}: batch.report: row {} is {}, expected a table",
                    i + 1,
                    other.type_name()
                ))
            }
        }
    }
    let columns: Vec<String> = match &report.columns {
        Some(c) => c.clone(),
        None => {
            let mut keys = BTreeSet::new();
            for t in &list {
                for pair in t.pairs::<String, mlua::Value>() {
                    keys.insert(pair?.0);
                }
            }
            keys.into_iter().collect()
        }
    };
    let mut csv = columns
        .iter()
        .map(|c| quote(c))
        .collect::<Vec<_>>()
        .join(",");
    csv.push('\n');
    for (i, t) in list.iter().enumerate() {
        let cells = columns
            .iter()
            .map(|c| {
                Ok(match t.get::<mlua::Value>(c.as_str())? {
                    mlua::Value::Nil => String::new(),
                    mlua::Value::Integer(n) => n.to_string(),
                    mlua::Value::Number(x) => format!("{x}"),
                    mlua::Value::Boolean(b) => b.to_string(),
                    mlua::Value::String(s) => quote(&s.to_string_lossy()),
                    other => {
                        return Err(anyhow!(
                            "{at}: batch.report: row {} column {c:?} is {}, expected a number, string or boolean",
                            i + 1,
                            other.type_name()
                        ))
                    }
                })
            })
            .collect::<Result<Vec<_>>>()?;
        csv.push_str(&cells.join(","));
        csv.push('\n');
    }
    Ok((csv, list.len()))
}

/// A CSV field, quoted when it holds a comma, quote or line break.
fn quote(s: &str) -> String {
    if s.contains([',', '"', '\n', '\r']) {
        format!("\"{}\"", s.replace('"', "\"\""))
    } else {
        s.to_string()
    }
}

#[cfg(test)]
mod tests {
    #[test]
    fn quotes_only_when_needed() {
        assert_eq!(super::quote("a b"), "a b");
        assert_eq!(super::quote("a,\"b\""), "\"a,\"\"b\"\"\"");
    }
}
