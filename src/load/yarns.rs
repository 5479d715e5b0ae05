//! Per-yarn appearance follows the shape's weave. Before the scene is built: every `yarns`
//! material's `warp`, `weft` and `gap` names are replaced by the named materials' tables; then a
//! shape whose `frame_map` is a `weave` map gets its material — when that is a `yarns` material
//! or holds `yarn` color maps — as its own copy, with the map's weave keys (`pattern`, `draft`,
//! `tiles`, `width`) copied into every `yarns` and `yarn` table that gives none of its own. So the
//! draft and tiles are written once, and a `--set` or a batch sweep of the frame map moves the
//! colours and materials with it.

use crate::params::{suggest, Value};
use crate::weave::keys::NAMES;
use anyhow::{anyhow, Result};
use std::collections::BTreeMap;

fn type_of(t: &BTreeMap<String, Value>) -> Option<&str> {
    match t.get("type") {
        Some(Value::Str(s)) => Some(s),
        _ => None,
    }
}

/// Replaces material names in `yarns` tables inside `v` by the named tables (to `depth` levels).
fn expand(
    v: &mut Value,
    named: &BTreeMap<String, Value>,
    file: &str,
    path: &str,
    depth: usize,
) -> Result<()> {
    let Value::Table(t) = v else { return Ok(()) };
    if type_of(t) != Some("yarns") {
        return Ok(());
    }
    if depth == 0 {
        return Err(anyhow!(
            "{file}: {path}: yarns materials nest too deep (a cycle of names?)"
        ));
    }
    for key in ["warp", "weft", "gap"] {
        let here = format!("{path}.{key}");
        if let Some(Value::Str(name)) = t.get(key) {
            let found = named.get(name).cloned().ok_or_else(|| {
                let known: Vec<&str> = named.keys().map(String::as_str).collect();
                anyhow!(
                    "{file}: {here}: undefined material {name:?}{}",
                    suggest(name, &known)
                )
            })?;
            t.insert(key.to_string(), found);
        }
        if let Some(inner) = t.get_mut(key) {
            expand(inner, named, file, &here, depth - 1)?;
        }
    }
    Ok(())
}

/// Whether `v` holds a `yarns` or `yarn` table without weave keys of its own.
fn unbound(v: &Value) -> bool {
    match v {
        Value::Table(t) => {
            let own = matches!(type_of(t), Some("yarns" | "yarn"))
                && !NAMES.iter().any(|k| t.contains_key(*k));
            own || t.values().any(unbound)
        }
        Value::List(l) => l.iter().any(unbound),
        _ => false,
    }
}

/// Copies `keys` into every unbound `yarns` and `yarn` table inside `v`.
fn inject(v: &mut Value, keys: &BTreeMap<String, Value>) {
    match v {
        Value::Table(t) => {
            if matches!(type_of(t), Some("yarns" | "yarn"))
                && !NAMES.iter().any(|k| t.contains_key(*k))
            {
                t.extend(keys.iter().map(|(k, v)| (k.clone(), v.clone())));
            }
            t.values_mut().for_each(|x| inject(x, keys));
        }
        Value::List(l) => l.iter_mut().for_each(|x| inject(x, keys)),
        _ => {}
    }
}

/// Binds per-yarn materials and colour maps to their shapes' weave maps (see the module docs).
pub fn bind(root: &mut BTreeMap<String, Value>, file: &str) -> Result<()> {
    let named = match root.get("materials") {
        Some(Value::Table(m)) => m.clone(),
        _ => BTreeMap::new(),
    };
    if let Some(Value::Table(m)) = root.get_mut("materials") {
        for (name, v) in m.iter_mut() {
            expand(v, &named, file, &format!("materials.{name}"), 8)?;
        }
    }
    let named = match root.get("materials") {
        Some(Value::Table(m)) => m.clone(),
        _ => BTreeMap::new(),
    };
    let Some(Value::List(shapes)) = root.get_mut("shapes") else {
        return Ok(());
    };
    for (k, shape) in shapes.iter_mut().enumerate() {
        let Value::Table(s) = shape else { continue };
        let path = format!("shapes[{}].material", k + 1);
        if let Some(m @ Value::Table(_)) = s.get_mut("material") {
            expand(m, &named, file, &path, 8)?;
        }
        let keys: BTreeMap<String, Value> = match s.get("frame_map") {
            Some(Value::Table(f)) if type_of(f) == Some("weave") => f
                .iter()
                .filter(|(k, _)| NAMES.contains(&k.as_str()))
                .map(|(k, v)| (k.clone(), v.clone()))
                .collect(),
            _ => continue,
        };
        let mut material = match s.get("material") {
            Some(Value::Str(name)) => match named.get(name) {
                Some(m) => m.clone(),
                None => continue, // the loader reports the unknown name
            },
            Some(m @ Value::Table(_)) => m.clone(),
            _ => continue,
        };
        if unbound(&material) {
            inject(&mut material, &keys);
            s.insert("material".into(), material);
        }
    }
    Ok(())
}
