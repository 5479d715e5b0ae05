//! The plan-time check of override key paths: a job's `set` paths must name keys its scene's
//! tables declare, so a misspelt path (`camera.fvo`) stops the batch before anything renders,
//! worded as the loader words it (`camera.fvo: unknown key; did you mean "fov"?`).
//!
//! Each distinct scene is described once (its script run, nothing built); then each job's
//! overrides are applied in order to a copy of the scene's table, each path checked first
//! against the declarations along it ([`check_path`]): plain tables by their [`Schema`], plugin
//! tables by their `type`'s registry entry, named entries (`materials.steel`) by the scene's
//! own names. A path the declarations cannot decide (a Lua map, an unknown plugin type) is left
//! to the loader, as is every value: a job whose scene cannot be described fails when it runs.

use crate::batch::job::Job;
use crate::batch::literal;
use crate::load::SCENE;
use crate::params::overrides::{self, parse_path, Step};
use crate::params::Value;
use crate::params::{suggest, Info, Kind, Param, Type, TYPE_KEY};
use crate::script::{Sandbox, SandboxOptions};
use anyhow::{anyhow, Result};
use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};
use std::time::Duration;

static ROOT: Type = Type::Table(&SCENE);

/// A scene's returned table and the sandbox that ran it (override values are read in it).
type Described = (Sandbox, BTreeMap<String, Value>);

/// Runs a scene's script (no build) and returns its table.
pub fn describe(scene: &Path, time_limit: Duration) -> Result<Described> {
    let file = scene.display().to_string();
    if !scene.is_file() {
        return Err(anyhow!("{file}: scene file not found"));
    }
    let mut opts = SandboxOptions::for_scene(scene);
    opts.time_limit = time_limit;
    let sandbox = Sandbox::new(opts)?;
    let ret = sandbox.run_file(scene)?;
    match Value::from_lua(ret, "").map_err(|e| anyhow!("{file}: {e}"))? {
        Some(Value::Table(t)) => Ok((sandbox, t)),
        _ => Err(anyhow!("{file}: the scene must return a table")),
    }
}

/// Checks every job's override key paths against its scene, describing each scene once.
/// Scenes that cannot be described are skipped: their jobs fail, with the loader's error, when
/// they run.
pub fn check_jobs(jobs: &[Job], time_limit: Duration) -> Result<()> {
    let mut scenes: BTreeMap<PathBuf, Option<Described>> = BTreeMap::new();
    for job in jobs.iter().filter(|j| !j.set.is_empty()) {
        let described = scenes
            .entry(job.scene.clone())
            .or_insert_with(|| describe(&job.scene, time_limit).ok());
        if let Some((sandbox, root)) = described {
            check_job(job, sandbox, root).map_err(|e| {
                anyhow!(
                    "{}: job {} ({}): set: {}: {e}",
                    job.declared_at,
                    job.id,
                    job.name,
                    job.scene.display()
                )
            })?;
        }
    }
    Ok(())
}

/// Applies the job's overrides in order to a copy of `root`, checking each path first.
fn check_job(job: &Job, sandbox: &Sandbox, root: &BTreeMap<String, Value>) -> Result<(), String> {
    let mut tree = Value::Table(root.clone());
    for (path, v) in &job.set {
        let steps = parse_path(path).map_err(|e| e.to_string())?;
        check_path(&tree, &steps)?;
        let Value::Table(t) = &mut tree else {
            unreachable!("the root stays a table")
        };
        let lit = literal::lua(v).map_err(|e| format!("{path}: {e}"))?;
        overrides::apply(t, &format!("{path}={lit}"), sandbox).map_err(|e| e.to_string())?;
    }
    Ok(())
}

/// What a table at some point of a key path takes.
enum Keys {
    /// Declared keys (a plain table, or a plugin with its registry's and its context's keys).
    Declared(Vec<&'static [Param]>),
    /// Named entries of one type (`materials`): the names are the scene's own.
    Entries(&'static Type),
    /// A value that has no keys (a number, a string, a vector…).
    None,
    /// Not decidable from the declarations (a Lua map, an unknown plugin type): not checked.
    Unknown,
}

/// Keys the loader accepts on a plugin table of `kind` besides its registry's.
fn context_keys(kind: Kind) -> Vec<&'static [Param]> {
    match kind {
        Kind::Shape => vec![
            &crate::load::shapes::ENTRY_KEYS,
            &crate::load::lights::AREA_SHAPE_KEYS,
        ],
        Kind::FrameMap => vec![&crate::framemap::MAP_KEYS],
        _ => vec![],
    }
}

/// The declaration of plugin `name` of `kind`, from its kind's registry.
fn plugin_info(kind: Kind, name: &str) -> Option<Info> {
    let infos = match kind {
        Kind::Material => crate::brdf::BRDFS.infos(),
        Kind::Shape => crate::load::shapes::SHAPES.infos(),
        Kind::Light => crate::load::lights::LIGHTS.infos(),
        Kind::Integrator => crate::integrator::INTEGRATORS.infos(),
        Kind::FrameMap => crate::framemap::FRAME_MAPS.infos(),
        Kind::ColorMap => crate::texture::COLOR_MAPS.infos(),
        Kind::Microsurface => crate::microsurface::MICROSURFACES.infos(),
    };
    infos.into_iter().find(|i| i.name == name)
}

/// The declared keys of a plugin table of `kind` (by its `type`, or the kind's default).
fn plugin_keys(kind: Kind, value: Option<&Value>) -> Keys {
    let name = match field(value, "type") {
        Some(Value::Str(s)) => s.as_str(),
        None if kind == Kind::Integrator => "path",
        _ => return Keys::Unknown,
    };
    let Some(info) = plugin_info(kind, name) else {
        return Keys::Unknown;
    };
    let mut keys: Vec<&'static [Param]> = vec![&TYPE_KEY, info.common, info.params];
    keys.extend(context_keys(kind));
    Keys::Declared(keys)
}

/// `value[key]`, when `value` is a table.
fn field<'a>(value: Option<&'a Value>, key: &str) -> Option<&'a Value> {
    match value {
        Some(Value::Table(t)) => t.get(key),
        _ => None,
    }
}

/// Whether a value of `ty` can never have keys.
fn keyless(ty: &Type) -> bool {
    ty.alternatives().iter().all(|t| {
        matches!(
            t,
            Type::Number(_)
                | Type::Integer(_)
                | Type::Bool
                | Type::Str
                | Type::File
                | Type::Choice(_)
                | Type::Vec3
                | Type::Numbers(..)
                | Type::Color(_)
                | Type::Function(_)
        )
    })
}

/// The alternative of a [`Type::OneOf`] that a table at this point is: a plugin when it has a
/// `type`, the `{ fn = … }` form when it has `fn`, else the only alternative with keys.
fn pick(ts: &'static [Type], value: Option<&Value>) -> Option<&'static Type> {
    let has = |k: &str| field(value, k).is_some();
    let keyed = |t: &&'static Type| matches!(t, Type::Table(_) | Type::Plugin(_) | Type::Dict(_));
    if has("type") {
        if let Some(t) = ts.iter().find(|t| matches!(t, Type::Plugin(_))) {
            return Some(t);
        }
    }
    if has("fn") {
        let lua_form = ts
            .iter()
            .find(|t| matches!(t, Type::Table(s) if s.params.iter().any(|p| p.name == "fn")));
        if lua_form.is_some() {
            return lua_form;
        }
    }
    let mut tables = ts.iter().filter(keyed);
    match (tables.next(), tables.next()) {
        (Some(t), None) => Some(t),
        _ => None,
    }
}

/// What a table of type `ty` (holding `value`, if the scene has one) takes.
fn keys_of(ty: &'static Type, value: Option<&Value>) -> Keys {
    match ty {
        Type::Table(s) => Keys::Declared(vec![s.params]),
        Type::Plugin(kind) => plugin_keys(*kind, value),
        Type::Dict(inner) => Keys::Entries(inner),
        Type::Texture(_) if field(value, "type").is_some() => plugin_keys(Kind::ColorMap, value),
        Type::Texture(_) if field(value, "fn").is_some() => {
            Keys::Declared(vec![crate::texture::lua::TABLE.params])
        }
        Type::OneOf(ts) => match pick(ts, value) {
            Some(t) => keys_of(t, value),
            None if keyless(ty) => Keys::None,
            None => Keys::Unknown,
        },
        t if keyless(t) => Keys::None,
        _ => Keys::Unknown,
    }
}

/// The item type of a list at this point, if the declarations say it is a list of tables.
fn item_of(ty: &'static Type) -> Option<&'static Type> {
    match ty {
        Type::List(inner) => Some(inner),
        Type::OneOf(ts) => ts.iter().find_map(|t| match t {
            Type::List(inner) => Some(*inner),
            _ => None,
        }),
        _ => None,
    }
}

/// `at.k`, or `k` at the root.
fn join(at: &str, k: &str) -> String {
    if at.is_empty() {
        k.to_string()
    } else {
        format!("{at}.{k}")
    }
}

/// The error for a named entry `k` the table `value` at `at` does not have.
fn no_entry(value: Option<&Value>, k: &str, at: &str) -> String {
    let names: Vec<&str> = match value {
        Some(Value::Table(t)) => t.keys().map(String::as_str).collect(),
        _ => vec![],
    };
    let hint = if names.is_empty() {
        " (it has none)".to_string()
    } else {
        suggest(k, &names)
    };
    format!("{}: no entry {k:?} in {at}{hint}", join(at, k))
}

/// Where the named key `k` leads from a table of type `ty` (holding `value`) at `at`: its type
/// and value, `None` when the declarations cannot tell, or the error (`last`: the path ends
/// here, so a new named entry may be added).
fn key_step<'a>(
    ty: &'static Type,
    value: Option<&'a Value>,
    k: &str,
    at: &str,
    last: bool,
) -> Result<Option<(&'static Type, Option<&'a Value>)>, String> {
    match keys_of(ty, value) {
        Keys::Declared(lists) => {
            let declared = || lists.iter().flat_map(|l| l.iter());
            if let Some(p) = declared().find(|p| p.name == k) {
                return Ok(Some((&p.ty, field(value, k))));
            }
            let mut seen = BTreeSet::new();
            let names: Vec<&str> = declared()
                .map(|p| p.name)
                .filter(|n| seen.insert(*n))
                .collect();
            Err(format!(
                "{}: unknown key{}",
                join(at, k),
                suggest(k, &names)
            ))
        }
        Keys::Entries(inner) => {
            let entry = field(value, k);
            if entry.is_none() && !last {
                return Err(no_entry(value, k, at));
            }
            Ok(Some((inner, entry)))
        }
        Keys::None => Err(format!("{at}: {}; it has no key {k:?}", ty.describe())),
        Keys::Unknown => Ok(None),
    }
}

/// Checks a key path against the declarations along it, in the scene table `root`: each named
/// key must be declared where it is (or, for named entries, be one of the scene's names, unless
/// the path ends there and so adds an entry). The error names the path as far as it is valid.
pub fn check_path(root: &Value, steps: &[Step]) -> Result<(), String> {
    let mut ty: &'static Type = &ROOT;
    let mut value = Some(root);
    let mut at = String::new();
    for (i, step) in steps.iter().enumerate() {
        let next = match step {
            Step::Key(k) => key_step(ty, value, k, &at, i + 1 == steps.len())?,
            Step::Index(n) => item_of(ty).map(|inner| match value {
                Some(Value::List(l)) => (inner, l.get(*n)),
                _ => (inner, None),
            }),
        };
        let Some((t, v)) = next else {
            return Ok(());
        };
        (ty, value) = (t, v);
        at = match step {
            Step::Key(k) => join(&at, k),
            Step::Index(n) => format!("{at}[{}]", n + 1),
        };
    }
    Ok(())
}
