//! The values a job's templates (`name`, `label`, `output`, a sheet's `label`) may use.

use crate::batch::job::Job;
use crate::params::Value;
use std::collections::BTreeMap;

/// The template values of a job: `id`, `name`, `scene` (file stem), `spp`/`width`/`height`/
/// `seed` when given, each `params` key, each `set` key path, and each key path's last name
/// (e.g. `alpha_u` for `materials.steel.alpha_u`) when only one key path ends in it.
pub fn vars(j: &Job) -> BTreeMap<String, Value> {
    let mut v = BTreeMap::new();
    let mut alias: BTreeMap<String, Option<Value>> = BTreeMap::new();
    for (k, val) in &j.set {
        v.insert(k.clone(), val.clone());
        alias
            .entry(last_name(k))
            .and_modify(|e| *e = None)
            .or_insert_with(|| Some(val.clone()));
    }
    for (k, val) in alias {
        if let Some(val) = val {
            v.entry(k).or_insert(val);
        }
    }
    for (k, val) in &j.params {
        v.insert(k.clone(), val.clone());
    }
    v.insert("id".into(), Value::Number(j.id as f64));
    v.insert("seed".into(), Value::Number(j.seed as f64));
    let stem = j
        .scene
        .file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_default();
    v.insert("scene".into(), Value::Str(stem));
    for (k, x) in [("spp", j.spp), ("width", j.width), ("height", j.height)] {
        if let Some(x) = x {
            v.insert(k.into(), Value::Number(x as f64));
        }
    }
    if !j.name.is_empty() {
        v.insert("name".into(), Value::Str(j.name.clone()));
    }
    v
}

/// The last name of a key path: `materials.steel.alpha_u` → `alpha_u`, `shapes[2].radius` →
/// `radius`, `lights[1]` → `lights`.
pub fn last_name(path: &str) -> String {
    let last = path.rsplit('.').next().unwrap_or(path);
    last.split('[').next().unwrap_or(last).to_string()
}
