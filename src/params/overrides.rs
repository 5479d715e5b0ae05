//! `--set key.path=value` overrides of a scene's returned table.
//!
//! The path uses dots for named keys and `[n]` (1-based) for list entries:
//! `materials.steel.alpha_u=0.2`, `shapes[2].radius=0.5`, `camera.origin={0,1,5}`.
//! The value is read as a Lua expression; text that is not valid Lua is taken as a string
//! (`film.output=out.png`).

use crate::params::value::Value;
use crate::script::Sandbox;
use anyhow::{anyhow, bail, Result};
use std::collections::BTreeMap;

/// One step of a key path.
#[derive(Clone, Debug, PartialEq)]
pub enum Step {
    /// A named key (`camera`).
    Key(String),
    /// A list entry, 0-based (`[1]` in the path).
    Index(usize),
}

/// Splits a key path (`shapes[2].frame_map.count`) into its steps.
pub fn parse_path(path: &str) -> Result<Vec<Step>> {
    let mut steps = Vec::new();
    for part in path.split('.') {
        let (name, mut rest) = match part.find('[') {
            Some(i) => (&part[..i], &part[i..]),
            None => (part, ""),
        };
        if !name.is_empty() {
            steps.push(Step::Key(name.to_string()));
        } else if rest.is_empty() {
            bail!("empty key in path {path:?}");
        }
        while let Some(r) = rest.strip_prefix('[') {
            let close = r
                .find(']')
                .ok_or_else(|| anyhow!("missing ] in {path:?}"))?;
            let n: usize = r[..close]
                .trim()
                .parse()
                .map_err(|_| anyhow!("bad index in {path:?}"))?;
            if n == 0 {
                bail!("list indices start at 1 in {path:?}");
            }
            steps.push(Step::Index(n - 1));
            rest = &r[close + 1..];
        }
        if !rest.is_empty() {
            bail!("unexpected {rest:?} in {path:?}");
        }
    }
    Ok(steps)
}

/// Applies one `key.path=value` override to the scene table.
pub fn apply(root: &mut BTreeMap<String, Value>, spec: &str, sandbox: &Sandbox) -> Result<()> {
    let (path, text) = spec
        .split_once('=')
        .ok_or_else(|| anyhow!("expected key.path=value"))?;
    let steps = parse_path(path.trim())?;
    let value = parse_value(text.trim(), sandbox)?;
    let mut tmp = Value::Table(std::mem::take(root));
    let result = set_in(&mut tmp, &steps, value, path.trim());
    if let Value::Table(t) = tmp {
        *root = t;
    }
    result
}

/// The value at a key path (`shapes[2].frame_map`), if there is one.
pub fn get<'a>(root: &'a Value, path: &str) -> Option<&'a Value> {
    let mut cur = root;
    for step in parse_path(path).ok()? {
        cur = match (step, cur) {
            (Step::Key(k), Value::Table(t)) => t.get(&k)?,
            (Step::Index(n), Value::List(l)) => l.get(n)?,
            _ => return None,
        };
    }
    Some(cur)
}

fn set_in(slot: &mut Value, steps: &[Step], value: Value, path: &str) -> Result<()> {
    let Some((first, rest)) = steps.split_first() else {
        *slot = value;
        return Ok(());
    };
    match first {
        Step::Key(k) => {
            if matches!(slot, Value::List(l) if l.is_empty()) {
                *slot = Value::Table(BTreeMap::new());
            }
            let Value::Table(t) = slot else {
                bail!("{path}: cannot set key {k:?} inside {}", slot.kind())
            };
            if rest.is_empty() {
                t.insert(k.clone(), value);
                return Ok(());
            }
            set_in(
                t.entry(k.clone())
                    .or_insert_with(|| Value::Table(BTreeMap::new())),
                rest,
                value,
                path,
            )
        }
        Step::Index(n) => {
            let Value::List(l) = slot else {
                bail!("{path}: cannot index {}", slot.kind())
            };
            if *n == l.len() && rest.is_empty() {
                l.push(value);
                return Ok(());
            }
            let len = l.len();
            let child = l.get_mut(*n).ok_or_else(|| {
                anyhow!(
                    "{path}: index {} is out of range (the list has {len})",
                    n + 1
                )
            })?;
            set_in(child, rest, value, path)
        }
    }
}

fn parse_value(text: &str, sandbox: &Sandbox) -> Result<Value> {
    let lua = sandbox.lua();
    let parsed: Option<mlua::Value> = lua
        .load(format!("return {text}"))
        .set_name("=--set")
        .eval()
        .ok();
    match parsed {
        Some(
            v @ (mlua::Value::Number(_)
            | mlua::Value::Integer(_)
            | mlua::Value::Boolean(_)
            | mlua::Value::Table(_)
            | mlua::Value::String(_)),
        ) => Value::from_lua(v, "")
            .map_err(|e| anyhow!(e))?
            .ok_or_else(|| anyhow!("empty value")),
        _ => Ok(Value::Str(text.to_string())),
    }
}
