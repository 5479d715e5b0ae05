//! The batch script: Lua run once in the scene sandbox (no `io`/`os`, memory and time limits)
//! that *declares* jobs, contact sheets and reports through the global `batch` table. Rust then
//! plans, shards, skips, renders and composes (see [`super`]). The API:
//!
//! - `batch.job{ scene = "../scenes/metal.lua", set = { ["materials.steel.alpha_u"] = 0.1 },
//!   params = { … }, spp = 4, width = 64, height = 48, seed = 0, name = "…", label = "…",
//!   output = "out/{name}.png" }` → a handle `{ id, name, label, output }`.
//! - `batch.sweep(base, "key.path", values [, param])` → handles, one job per value (the value
//!   is set at the key path and named `param`, default the key path's last name).
//! - `batch.grid(base, { {"key.path", values [, param]}, … })` → handles for every
//!   combination (first axis slowest); a map `{ ["key.path"] = values }` is taken in key order.
//! - `batch.sheet{ output = "out/sheet.png", jobs = handles (default: all), columns = 4,
//!   width = 128 (thumbnail), title = "…", label = "{alpha_u:.2}" (default: each job's label) }`.
//! - `batch.report{ output = "out/r.csv", rows = function(results) … return rows end,
//!   columns = {…} }`: run once every job is rendered; inside it `batch.compare(a, b)` gives
//!   `{ rmse, rel_rmse, mean_abs, max_abs }` of job `a`'s output against job `b`'s.
//! - `batch.manifest("out/sweep.json")`: where the manifest goes (default `SCRIPT.manifest.json`).
//! - `batch.args`: the `--arg key=value` values (numbers, booleans or strings); an `--arg` the
//!   script never reads is an error. `batch.range(a, b, n)` and `batch.logrange(a, b, n)`:
//!   n evenly (or geometrically) spaced values from a to b.
//!
//! Scene paths are relative to the script's folder; outputs are relative to the current folder.

use super::job::Job;
use super::sheet::Sheet;
use super::template;
use crate::film::output::Format;
use crate::params::suggest;
use crate::params::value::{show_number, Value};
use crate::script::sandbox::{caller_where, display_path};
use crate::script::{Sandbox, SandboxOptions};
use anyhow::{anyhow, Result};
use mlua::{Lua, Table};
use std::collections::{BTreeMap, BTreeSet};
use std::path::{Component, Path, PathBuf};
use std::sync::{Arc, Mutex};
use std::time::Duration;

/// A declared report: rows computed by a Lua function once all jobs are done, written as CSV.
pub struct Report {
    /// The CSV file.
    pub output: PathBuf,
    /// Column order (`None`: the rows' keys, sorted).
    pub columns: Option<Vec<String>>,
    /// `function(results) return rows end`.
    pub rows: mlua::Function,
    /// Where the script declared it.
    pub declared_at: String,
}

/// Everything a batch script declared.
pub struct Plan {
    /// The script, as given.
    pub script: PathBuf,
    /// The jobs, by id.
    pub jobs: Vec<Job>,
    /// Contact sheets.
    pub sheets: Vec<Sheet>,
    /// Reports.
    pub reports: Vec<Report>,
    /// The manifest of an unsharded run.
    pub manifest: PathBuf,
    /// The `--arg` values.
    pub args: Vec<(String, String)>,
    /// The script's sandbox (reports run in it).
    pub sandbox: Sandbox,
}

/// A sheet as declared (jobs resolved once the script has finished).
struct SheetDecl {
    output: PathBuf,
    jobs: Option<Vec<usize>>,
    columns: Option<usize>,
    cell_width: Option<u32>,
    title: Option<String>,
    label: Option<String>,
    declared_at: String,
}

/// What the `batch` functions collect while the script runs.
#[derive(Default)]
struct State {
    /// The script's folder (scene paths resolve against it).
    dir: PathBuf,
    /// The current folder when the batch started.
    cwd: PathBuf,
    jobs: Vec<Job>,
    sheets: Vec<SheetDecl>,
    reports: Vec<Report>,
    manifest: Option<PathBuf>,
    /// `--arg` values and which of them the script read.
    args: BTreeMap<String, Value>,
    args_read: BTreeSet<String>,
}

type Shared = Arc<Mutex<State>>;

fn lock(s: &Shared) -> std::sync::MutexGuard<'_, State> {
    s.lock().unwrap_or_else(|e| e.into_inner())
}

/// Runs `script` with `--arg` values `args` and returns what it declared.
pub fn declare(script: &Path, args: &[(String, String)], time_limit: Duration) -> Result<Plan> {
    if !script.is_file() {
        return Err(anyhow!("{}: batch script not found", script.display()));
    }
    let mut sopts = SandboxOptions::for_scene(script);
    sopts.time_limit = time_limit;
    let sandbox = Sandbox::new(sopts)?;
    let dir = match script.parent() {
        Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
        _ => PathBuf::from("."),
    };
    let state: Shared = Arc::new(Mutex::new(State {
        dir,
        cwd: std::env::current_dir().unwrap_or_default(),
        args: args
            .iter()
            .map(|(k, v)| (k.clone(), arg_value(v)))
            .collect(),
        ..State::default()
    }));
    install(sandbox.lua(), &state).map_err(|e| anyhow!("cannot set up the batch API: {e}"))?;
    sandbox.run_file(script)?;
    let shown = script.display().to_string();
    let mut st = lock(&state);
    let unread: Vec<&String> = st
        .args
        .keys()
        .filter(|k| !st.args_read.contains(*k))
        .collect();
    if let Some(k) = unread.first() {
        let read: Vec<&str> = st.args_read.iter().map(String::as_str).collect();
        let hint = if read.is_empty() {
            " (it reads no batch.args)".to_string()
        } else {
            format!("{} (it reads: {})", suggest(k, &read), read.join(", "))
        };
        return Err(anyhow!(
            "{shown}: --arg {k}: the script never reads batch.args.{k}{hint}"
        ));
    }
    if st.jobs.is_empty() {
        return Err(anyhow!(
            "{shown}: the script declares no jobs (call batch.job, batch.sweep or batch.grid)"
        ));
    }
    let jobs = std::mem::take(&mut st.jobs);
    let mut sheets = Vec::new();
    for d in std::mem::take(&mut st.sheets) {
        sheets.push(resolve_sheet(d, &jobs)?);
    }
    check_outputs(&jobs, &sheets, &st.reports)?;
    let manifest = st.manifest.clone().unwrap_or_else(|| {
        let stem = script
            .file_stem()
            .map(|s| s.to_string_lossy().into_owned())
            .unwrap_or_else(|| "batch".into());
        PathBuf::from(format!("{stem}.manifest.json"))
    });
    let reports = std::mem::take(&mut st.reports);
    drop(st);
    Ok(Plan {
        script: script.to_path_buf(),
        jobs,
        sheets,
        reports,
        manifest,
        args: args.to_vec(),
        sandbox,
    })
}

/// An `--arg` value: a number, `true`/`false`, else the string.
fn arg_value(text: &str) -> Value {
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

/// Fails unless every job, sheet and report writes its own file.
fn check_outputs(jobs: &[Job], sheets: &[Sheet], reports: &[Report]) -> Result<()> {
    let mut seen: BTreeMap<PathBuf, String> = BTreeMap::new();
    let mut claim = |path: &Path, what: String| -> Result<()> {
        if !inside_current_folder(path) {
            return Err(anyhow!("{what} writes {}, {OUTSIDE}", path.display()));
        }
        let key = normalize(path);
        if let Some(prev) = seen.get(&key) {
            return Err(anyhow!(
                "{what} writes {}, which {prev} writes too (give each job its own output, \
                 e.g. with {{name}} or a swept value in the template)",
                path.display()
            ));
        }
        seen.insert(key, what);
        Ok(())
    };
    for j in jobs {
        claim(
            &j.output,
            format!("{}: job {} ({})", j.declared_at, j.id, j.name),
        )?;
    }
    for s in sheets {
        claim(&s.output, format!("{}: the sheet", s.declared_at))?;
    }
    for r in reports {
        claim(&r.output, format!("{}: the report", r.declared_at))?;
    }
    Ok(())
}

fn resolve_sheet(d: SheetDecl, jobs: &[Job]) -> Result<Sheet> {
    let ids = d.jobs.unwrap_or_else(|| (0..jobs.len()).collect());
    let labels = ids
        .iter()
        .map(|&id| match &d.label {
            None => Ok(jobs[id].label.clone()),
            Some(t) => {
                let vars = vars(&jobs[id]);
                let known: Vec<&str> = vars.keys().map(String::as_str).collect();
                template::expand(t, &|k| vars.get(k).cloned(), &known, false)
                    .map_err(|e| anyhow!("{}: batch.sheet: label: {e}", d.declared_at))
            }
        })
        .collect::<Result<Vec<_>>>()?;
    let columns = d
        .columns
        .unwrap_or_else(|| (ids.len() as f64).sqrt().ceil().max(1.0) as usize);
    Ok(Sheet {
        output: d.output,
        jobs: ids,
        columns,
        cell_width: d.cell_width,
        title: d.title,
        labels,
        declared_at: d.declared_at,
    })
}

/// Why an output path was refused.
const OUTSIDE: &str =
    "outside the current folder (batch outputs are relative paths that stay inside it)";

/// Whether `p` is relative and stays inside the current folder once `.` and `..` are resolved:
/// a script must not choose files elsewhere to overwrite.
pub fn inside_current_folder(p: &Path) -> bool {
    p.is_relative()
        && !normalize(p).components().any(|c| {
            matches!(
                c,
                Component::ParentDir | Component::Prefix(_) | Component::RootDir
            )
        })
}

/// Removes `.` and folds `x/..` without touching the file system.
pub fn normalize(p: &Path) -> PathBuf {
    let mut out: Vec<Component> = Vec::new();
    for c in p.components() {
        match c {
            Component::CurDir => {}
            Component::ParentDir if matches!(out.last(), Some(Component::Normal(_))) => {
                out.pop();
            }
            c => out.push(c),
        }
    }
    if out.is_empty() {
        PathBuf::from(".")
    } else {
        out.iter().collect()
    }
}

/// The template values of a job: `id`, `name`, `scene` (file stem), `spp`/`width`/`height`/
/// `seed` when given, each `params` key, each `set` key path, and each key path's last name
/// (e.g. `alpha_u` for `materials.steel.alpha_u`) when only one key path ends in it.
fn vars(j: &Job) -> BTreeMap<String, Value> {
    let mut v = BTreeMap::new();
    let mut alias: BTreeMap<String, Option<Value>> = BTreeMap::new();
    for (k, val) in &j.set {
        v.insert(k.clone(), val.clone());
        let last = last_name(k);
        alias
            .entry(last)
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
fn last_name(path: &str) -> String {
    let last = path.rsplit('.').next().unwrap_or(path);
    last.split('[').next().unwrap_or(last).to_string()
}

/// A job table before templates are expanded (so sweeps can add to it).
#[derive(Clone)]
struct Spec {
    scene: String,
    set: BTreeMap<String, Value>,
    params: BTreeMap<String, Value>,
    name: Option<String>,
    label: Option<String>,
    output: Option<String>,
    spp: Option<u32>,
    width: Option<u32>,
    height: Option<u32>,
    seed: u64,
}

const JOB_KEYS: &[&str] = &[
    "scene", "set", "params", "name", "label", "output", "spp", "width", "height", "seed",
];

/// Reads a job table (`what` names the function in errors).
fn spec(t: Table, what: &str) -> Result<Spec, String> {
    let v = Value::from_lua(mlua::Value::Table(t), "").map_err(|e| format!("{what}: {e}"))?;
    let mut map = match v {
        Some(Value::Table(m)) => m,
        Some(Value::List(l)) if l.is_empty() => BTreeMap::new(),
        _ => return Err(format!("{what}: expected a table of job fields")),
    };
    for k in map.keys() {
        if !JOB_KEYS.contains(&k.as_str()) {
            return Err(format!("{what}: unknown key {k:?}{}", suggest(k, JOB_KEYS)));
        }
    }
    let scene = match map.remove("scene") {
        Some(Value::Str(s)) => s,
        Some(v) => {
            return Err(format!(
                "{what}: scene: expected a file name, got {}",
                v.show()
            ))
        }
        None => return Err(format!("{what}: scene: missing (the scene file to render)")),
    };
    let table = |map: &mut BTreeMap<String, Value>, key: &str| match map.remove(key) {
        None => Ok(BTreeMap::new()),
        Some(Value::Table(t)) => Ok(t),
        Some(Value::List(l)) if l.is_empty() => Ok(BTreeMap::new()),
        Some(v) => Err(format!(
            "{what}: {key}: expected a table of {}, got {}",
            if key == "set" {
                "[\"key.path\"] = value"
            } else {
                "name = value"
            },
            v.show()
        )),
    };
    let set = table(&mut map, "set")?;
    for (k, v) in &set {
        super::literal::lua(v).map_err(|e| format!("{what}: set[{k:?}]: {e}"))?;
    }
    let params = table(&mut map, "params")?;
    let text = |map: &mut BTreeMap<String, Value>, key: &str| match map.remove(key) {
        None => Ok(None),
        Some(Value::Str(s)) => Ok(Some(s)),
        Some(v) => Err(format!(
            "{what}: {key}: expected a string, got {}",
            v.show()
        )),
    };
    let (name, label, output) = (
        text(&mut map, "name")?,
        text(&mut map, "label")?,
        text(&mut map, "output")?,
    );
    let int = |map: &mut BTreeMap<String, Value>, key: &str, lo: f64, hi: f64| match map.remove(key)
    {
        None => Ok(None),
        Some(Value::Number(x)) if x == x.trunc() && x >= lo && x <= hi => Ok(Some(x)),
        Some(v) => Err(format!(
            "{what}: {key}: expected a whole number in [{}, {}], got {}",
            show_number(lo),
            show_number(hi),
            v.show()
        )),
    };
    let spp = int(&mut map, "spp", 1.0, (1u32 << 24) as f64)?.map(|x| x as u32);
    let width = int(&mut map, "width", 1.0, (1u32 << 15) as f64)?.map(|x| x as u32);
    let height = int(&mut map, "height", 1.0, (1u32 << 15) as f64)?.map(|x| x as u32);
    let seed = int(&mut map, "seed", 0.0, 9007199254740991.0)?.unwrap_or(0.0) as u64;
    Ok(Spec {
        scene,
        set,
        params,
        name,
        label,
        output,
        spp,
        width,
        height,
        seed,
    })
}

/// Turns a spec into job `id`: resolves the scene path and expands the templates.
fn finish_job(s: Spec, id: usize, st: &State, at: &str, what: &str) -> Result<Job, String> {
    let scene = normalize(&st.dir.join(&s.scene));
    let scene = PathBuf::from(display_path(&scene, &st.cwd));
    let mut job = Job {
        id,
        name: String::new(),
        label: String::new(),
        scene,
        set: s.set.into_iter().collect(),
        params: s.params,
        spp: s.spp,
        width: s.width,
        height: s.height,
        seed: s.seed,
        output: PathBuf::new(),
        declared_at: at.to_string(),
    };
    let expand = |job: &Job, key: &str, t: &str, file: bool| {
        let v = vars(job);
        let known: Vec<&str> = v.keys().map(String::as_str).collect();
        template::expand(t, &|k| v.get(k).cloned(), &known, file)
            .map_err(|e| format!("{what}: {key}: {e}"))
    };
    job.name = expand(
        &job,
        "name",
        s.name.as_deref().unwrap_or("{scene}_{id}"),
        true,
    )?;
    job.label = match &s.label {
        Some(t) => expand(&job, "label", t, false)?,
        None if !job.params.is_empty() => job
            .params
            .iter()
            .map(|(k, v)| format!("{k}={}", super::literal::short(v)))
            .collect::<Vec<_>>()
            .join(" "),
        None => job.name.clone(),
    };
    let out = expand(
        &job,
        "output",
        s.output.as_deref().unwrap_or("{name}.png"),
        true,
    )?;
    Format::of(Path::new(&out))
        .map_err(|_| format!("{what}: output: {out:?} is not an image name (use .png or .exr)"))?;
    job.output = normalize(Path::new(&out));
    Ok(job)
}

/// Declares one job from a spec; returns its handle.
fn add_job(lua: &Lua, state: &Shared, s: Spec, what: &str) -> mlua::Result<Table> {
    let at = caller_where(lua);
    let at_short = at.trim_end_matches([':', ' ']).to_string();
    let mut st = lock(state);
    let id = st.jobs.len();
    let job = finish_job(s, id, &st, &at_short, what).map_err(|e| fail(lua, &e))?;
    let h = lua.create_table()?;
    h.set("id", id)?;
    h.set("name", job.name.clone())?;
    h.set("label", job.label.clone())?;
    h.set("output", job.output.display().to_string())?;
    st.jobs.push(job);
    Ok(h)
}

/// A Lua error at the calling line: `script.lua:12: batch.job: …`.
/// Fails (naming the caller's line) when `t` has a key outside `keys`.
fn only_keys(lua: &Lua, t: &Table, what: &str, keys: &[&str]) -> mlua::Result<()> {
    for pair in t.clone().pairs::<mlua::Value, mlua::Value>() {
        let (k, _) = pair?;
        let k = k.to_string().unwrap_or_default();
        if !keys.contains(&k.as_str()) {
            return Err(fail(
                lua,
                &format!("{what}: unknown key {k:?}{}", suggest(&k, keys)),
            ));
        }
    }
    Ok(())
}

fn fail(lua: &Lua, msg: &str) -> mlua::Error {
    mlua::Error::runtime(format!("{}{msg}", caller_where(lua)))
}

/// The values of a sweep axis.
fn axis_values(v: mlua::Value, what: &str) -> Result<Vec<Value>, String> {
    match Value::from_lua(v, "").map_err(|e| format!("{what}: {e}"))? {
        Some(Value::List(l)) if !l.is_empty() => Ok(l),
        Some(other) => Err(format!(
            "{what}: expected a non-empty list of values, got {}",
            other.show()
        )),
        None => Err(format!(
            "{what}: expected a non-empty list of values, got nil"
        )),
    }
}

/// A job id from a handle `{ id = n }` or a number.
fn job_id(v: &mlua::Value, count: usize, what: &str) -> Result<usize, String> {
    let id = match v {
        mlua::Value::Integer(i) => *i as f64,
        mlua::Value::Number(x) => *x,
        mlua::Value::Table(t) => match t.get::<mlua::Value>("id") {
            Ok(mlua::Value::Integer(i)) => i as f64,
            Ok(mlua::Value::Number(x)) => x,
            _ => {
                return Err(format!(
                    "{what}: expected a job handle (from batch.job), got a table without an id"
                ))
            }
        },
        other => {
            return Err(format!(
                "{what}: expected a job handle (from batch.job), got {}",
                other.type_name()
            ))
        }
    };
    if id >= 0.0 && id == id.trunc() && (id as usize) < count {
        Ok(id as usize)
    } else {
        Err(format!("{what}: no job with id {id} (there are {count})"))
    }
}

fn install(lua: &Lua, state: &Shared) -> mlua::Result<()> {
    let batch = lua.create_table()?;

    let s = state.clone();
    batch.set(
        "job",
        lua.create_function(move |lua, t: mlua::Value| {
            let mlua::Value::Table(t) = t else {
                return Err(fail(
                    lua,
                    "batch.job: expected a table: batch.job{ scene = …, … }",
                ));
            };
            let sp = spec(t, "batch.job").map_err(|e| fail(lua, &e))?;
            add_job(lua, &s, sp, "batch.job")
        })?,
    )?;

    let s = state.clone();
    batch.set(
        "sweep",
        lua.create_function(
            move |lua, (base, key, values, param): (Table, String, mlua::Value, Option<String>)| {
                let what = format!("batch.sweep({key:?})");
                let base = spec(base, "batch.sweep").map_err(|e| fail(lua, &e))?;
                let values = axis_values(values, &what).map_err(|e| fail(lua, &e))?;
                let name = param.unwrap_or_else(|| last_name(&key));
                let out = lua.create_table()?;
                for v in values {
                    let mut sp = base.clone();
                    sp.set.insert(key.clone(), v.clone());
                    sp.params.insert(name.clone(), v);
                    out.push(add_job(lua, &s, sp, &what)?)?;
                }
                Ok(out)
            },
        )?,
    )?;

    let s = state.clone();
    batch.set(
        "grid",
        lua.create_function(move |lua, (base, axes): (Table, Table)| {
            let base = spec(base, "batch.grid").map_err(|e| fail(lua, &e))?;
            let mut list: Vec<(String, Vec<Value>, String)> = Vec::new();
            if axes.raw_len() > 0 {
                for (i, a) in axes.sequence_values::<Table>().enumerate() {
                    let a = a.map_err(|_| {
                        fail(
                            lua,
                            &format!(
                                "batch.grid: axis {}: expected {{\"key.path\", values}}",
                                i + 1
                            ),
                        )
                    })?;
                    let key: String = a.get(1).map_err(|_| {
                        fail(
                            lua,
                            &format!("batch.grid: axis {}: expected a key path first", i + 1),
                        )
                    })?;
                    let what = format!("batch.grid: axis {key:?}");
                    let values = axis_values(a.get(2)?, &what).map_err(|e| fail(lua, &e))?;
                    let name = a
                        .get::<Option<String>>(3)?
                        .unwrap_or_else(|| last_name(&key));
                    list.push((key, values, name));
                }
            } else {
                let mut keys: Vec<(String, mlua::Value)> = axes
                    .pairs::<String, mlua::Value>()
                    .collect::<mlua::Result<_>>()?;
                keys.sort_by(|a, b| a.0.cmp(&b.0));
                for (key, v) in keys {
                    let what = format!("batch.grid: axis {key:?}");
                    let values = axis_values(v, &what).map_err(|e| fail(lua, &e))?;
                    let name = last_name(&key);
                    list.push((key, values, name));
                }
            }
            if list.is_empty() {
                return Err(fail(
                    lua,
                    "batch.grid: no axes (give { {\"key.path\", values}, … })",
                ));
            }
            let total: usize = list.iter().map(|a| a.1.len()).product();
            let out = lua.create_table()?;
            for n in 0..total {
                let mut sp = base.clone();
                let mut rest = n;
                let mut picks = Vec::with_capacity(list.len());
                for (key, values, name) in list.iter().rev() {
                    picks.push((key, &values[rest % values.len()], name));
                    rest /= values.len();
                }
                for (key, v, name) in picks.into_iter().rev() {
                    sp.set.insert(key.clone(), v.clone());
                    sp.params.insert(name.clone(), v.clone());
                }
                out.push(add_job(lua, &s, sp, "batch.grid")?)?;
            }
            Ok(out)
        })?,
    )?;

    let s = state.clone();
    batch.set(
        "sheet",
        lua.create_function(move |lua, t: Table| {
            const KEYS: &[&str] = &["output", "jobs", "columns", "width", "title", "label"];
            only_keys(lua, &t, "batch.sheet", KEYS)?;
            let output: String = t
                .get::<Option<String>>("output")?
                .ok_or_else(|| fail(lua, "batch.sheet: output: missing (the PNG to write)"))?;
            if Format::of(Path::new(&output)).ok() != Some(Format::Png) {
                return Err(fail(
                    lua,
                    &format!("batch.sheet: output: {output:?}: contact sheets are PNG (.png)"),
                ));
            }
            let count = lock(&s).jobs.len();
            let jobs = match t.get::<Option<Table>>("jobs")? {
                None => None,
                Some(list) => {
                    let mut ids = Vec::new();
                    for v in list.sequence_values::<mlua::Value>() {
                        ids.push(
                            job_id(&v?, count, "batch.sheet: jobs").map_err(|e| fail(lua, &e))?,
                        );
                    }
                    if ids.is_empty() {
                        return Err(fail(lua, "batch.sheet: jobs: empty list"));
                    }
                    Some(ids)
                }
            };
            let positive = |key: &str, hi: f64| -> mlua::Result<Option<f64>> {
                match t.get::<mlua::Value>(key)? {
                    mlua::Value::Nil => Ok(None),
                    mlua::Value::Integer(i) if i >= 1 && i as f64 <= hi => Ok(Some(i as f64)),
                    mlua::Value::Number(x) if x >= 1.0 && x <= hi && x == x.trunc() => Ok(Some(x)),
                    v => Err(fail(
                        lua,
                        &format!(
                            "batch.sheet: {key}: expected a whole number in [1, {hi}], got {}",
                            v.to_string().unwrap_or_default()
                        ),
                    )),
                }
            };
            let columns = positive("columns", 1024.0)?.map(|x| x as usize);
            let cell_width = positive("width", 4096.0)?.map(|x| x as u32);
            let at = caller_where(lua);
            lock(&s).sheets.push(SheetDecl {
                output: normalize(Path::new(&output)),
                jobs,
                columns,
                cell_width,
                title: t.get("title")?,
                label: t.get("label")?,
                declared_at: at.trim_end_matches([':', ' ']).to_string(),
            });
            Ok(())
        })?,
    )?;

    let s = state.clone();
    batch.set(
        "report",
        lua.create_function(move |lua, t: Table| {
            const KEYS: &[&str] = &["output", "rows", "columns"];
            only_keys(lua, &t, "batch.report", KEYS)?;
            let output: String = t.get::<Option<String>>("output")?.ok_or_else(|| {
                fail(lua, "batch.report: output: missing (the CSV file to write)")
            })?;
            if !output.ends_with(".csv") {
                return Err(fail(
                    lua,
                    &format!("batch.report: output: {output:?}: reports are CSV (.csv)"),
                ));
            }
            let rows: mlua::Function =
                t.get::<Option<mlua::Function>>("rows")?.ok_or_else(|| {
                    fail(
                        lua,
                        "batch.report: rows: missing (function(results) return rows end)",
                    )
                })?;
            let columns: Option<Vec<String>> = t.get("columns")?;
            let at = caller_where(lua);
            lock(&s).reports.push(Report {
                output: normalize(Path::new(&output)),
                columns,
                rows,
                declared_at: at.trim_end_matches([':', ' ']).to_string(),
            });
            Ok(())
        })?,
    )?;

    let s = state.clone();
    batch.set(
        "manifest",
        lua.create_function(move |lua, path: String| {
            if !path.ends_with(".json") {
                return Err(fail(
                    lua,
                    &format!("batch.manifest: {path:?}: the manifest is JSON (.json)"),
                ));
            }
            if !inside_current_folder(Path::new(&path)) {
                return Err(fail(lua, &format!("batch.manifest: {path:?}: {OUTSIDE}")));
            }
            lock(&s).manifest = Some(normalize(Path::new(&path)));
            Ok(())
        })?,
    )?;

    let spaced = |geometric: bool| {
        move |lua: &Lua, (a, b, n): (f64, f64, i64)| {
            let name = if geometric {
                "batch.logrange"
            } else {
                "batch.range"
            };
            if !(1..=100_000).contains(&n) {
                return Err(fail(
                    lua,
                    &format!("{name}: n: expected a count in [1, 100000], got {n}"),
                ));
            }
            if geometric && !(a > 0.0 && b > 0.0) {
                return Err(fail(
                    lua,
                    &format!("{name}: expected a > 0 and b > 0, got {a} and {b}"),
                ));
            }
            Ok((0..n)
                .map(|i| {
                    let t = if n == 1 {
                        0.0
                    } else {
                        i as f64 / (n - 1) as f64
                    };
                    if i == n - 1 && n > 1 {
                        b
                    } else if geometric {
                        a * (b / a).powf(t)
                    } else {
                        a + (b - a) * t
                    }
                })
                .collect::<Vec<f64>>())
        }
    };
    batch.set("range", lua.create_function(spaced(false))?)?;
    batch.set("logrange", lua.create_function(spaced(true))?)?;

    // batch.args: read-only; remembers which keys the script read.
    let args = lua.create_table()?;
    let meta = lua.create_table()?;
    let s = state.clone();
    meta.set(
        "__index",
        lua.create_function(move |lua, (_, key): (mlua::Value, String)| {
            let mut st = lock(&s);
            st.args_read.insert(key.clone());
            match st.args.get(&key) {
                None => Ok(mlua::Value::Nil),
                Some(Value::Number(x)) => Ok(mlua::Value::Number(*x)),
                Some(Value::Bool(b)) => Ok(mlua::Value::Boolean(*b)),
                Some(v) => Ok(mlua::Value::String(
                    lua.create_string(super::literal::text(v))?,
                )),
            }
        })?,
    )?;
    meta.set(
        "__newindex",
        lua.create_function(|lua, (_, key): (mlua::Value, String)| -> mlua::Result<()> {
            Err(fail(
                lua,
                &format!("batch.args.{key}: batch.args is read-only (pass --arg {key}=VALUE)"),
            ))
        })?,
    )?;
    meta.set("__metatable", false)?;
    args.set_metatable(Some(meta))?;
    batch.set("args", args)?;

    // Replaced by the real one while reports run (see `install_compare`).
    batch.set(
        "compare",
        lua.create_function(|lua, _: mlua::MultiValue| -> mlua::Result<()> {
            Err(fail(lua, "batch.compare: only available inside a report's rows function (outputs exist only after rendering)"))
        })?,
    )?;

    lua.globals().set("batch", batch)?;
    Ok(())
}

/// Installs `batch.compare` for reports: `batch.compare(a, b)` → the error of job `a`'s
/// output against job `b`'s (handles, results or ids).
pub fn install_compare(lua: &Lua, outputs: Vec<PathBuf>) -> mlua::Result<()> {
    let batch: Table = lua.globals().get("batch")?;
    batch.set(
        "compare",
        lua.create_function(move |lua, (a, b): (mlua::Value, mlua::Value)| {
            let n = outputs.len();
            let ia = job_id(&a, n, "batch.compare: first argument").map_err(|e| fail(lua, &e))?;
            let ib = job_id(&b, n, "batch.compare: second argument").map_err(|e| fail(lua, &e))?;
            let read = |i: usize| {
                crate::film::output::read(&outputs[i])
                    .map_err(|e| fail(lua, &format!("batch.compare: {e:#}")))
            };
            let e = super::compare::error(&read(ia)?, &read(ib)?)
                .map_err(|e| fail(lua, &format!("batch.compare: jobs {ia} and {ib}: {e}")))?;
            let t = lua.create_table()?;
            t.set("rmse", e.rmse)?;
            t.set("rel_rmse", e.rel_rmse)?;
            t.set("mean_abs", e.mean_abs)?;
            t.set("max_abs", e.max_abs)?;
            Ok(t)
        })?,
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    fn plan(src: &str, args: &[(&str, &str)]) -> Result<Plan> {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("b.lua");
        std::fs::write(&p, src).unwrap();
        let args: Vec<(String, String)> = args
            .iter()
            .map(|(k, v)| (k.to_string(), v.to_string()))
            .collect();
        declare(&p, &args, Duration::from_secs(2))
    }

    fn err(src: &str) -> String {
        match plan(src, &[]) {
            Ok(_) => panic!("expected an error"),
            Err(e) => crate::app::describe(&e),
        }
    }

    #[test]
    fn sweeps_and_grids_declare_jobs_in_order() {
        let p = plan(
            r#"
local base = { scene = "s.lua", spp = 2, output = "out/{scene}_{alpha_u}_{alpha_v}.png" }
batch.grid(base, { {"materials.m.alpha_u", {0.1, 0.2}}, {"materials.m.alpha_v", {1, 2, 3}} })
local h = batch.sweep({ scene = "s.lua", output = "o/{fov}.exr", label = "fov {fov:.1}" },
                      "camera.fov", batch.range(30, 50, 3))
batch.sheet{ output = "o/sheet.png", jobs = h, columns = 2 }
batch.sheet{ output = "o/all.png" }
"#,
            &[],
        )
        .unwrap();
        assert_eq!(p.jobs.len(), 9);
        let outs: Vec<String> = p
            .jobs
            .iter()
            .map(|j| j.output.display().to_string())
            .collect();
        assert_eq!(outs[0], "out/s_0.1_1.png");
        assert_eq!(outs[1], "out/s_0.1_2.png");
        assert_eq!(outs[3], "out/s_0.2_1.png");
        assert_eq!(outs[6..], ["o/30.exr", "o/40.exr", "o/50.exr"]);
        assert_eq!(p.jobs[7].label, "fov 40.0");
        assert_eq!(p.jobs[4].label, "alpha_u=0.2 alpha_v=2");
        assert_eq!(p.sheets[0].jobs, [6, 7, 8]);
        assert_eq!(p.sheets[1].jobs.len(), 9);
        assert_eq!(p.sheets[1].columns, 3);
        assert_eq!(p.manifest, PathBuf::from("b.manifest.json"));
        assert_eq!(
            p.jobs[4].overrides().unwrap(),
            ["materials.m.alpha_u=0.2", "materials.m.alpha_v=2"]
        );
    }

    #[test]
    fn args_are_typed_and_must_be_read() {
        let src = r#"
local n = batch.args.n or 2
assert(type(n) == "number")
for i = 1, n do batch.job{ scene = "s.lua", output = "o" .. i .. (batch.args.ext or ".png") } end
"#;
        assert_eq!(plan(src, &[("n", "3")]).unwrap().jobs.len(), 3);
        assert_eq!(plan(src, &[]).unwrap().jobs.len(), 2);
        let e = match plan(src, &[("m", "3")]) {
            Err(e) => crate::app::describe(&e),
            Ok(_) => panic!(),
        };
        assert!(e.contains("--arg m") && e.contains("reads: ext, n"), "{e}");
    }

    #[test]
    fn mistakes_name_the_line() {
        let e = err("batch.job{ scene = 's.lua', outptu = 'x.png' }");
        assert!(e.contains("b.lua:1:") && e.contains("\"output\""), "{e}");
        let e = err("\n\nbatch.job{ scene = 's.lua', output = '{nope}.png' }");
        assert!(e.contains("b.lua:3:") && e.contains("nope"), "{e}");
        let e = err("batch.job{ scene = 's.lua', output = 'x.jpg' }");
        assert!(e.contains(".png or .exr"), "{e}");
        let e = err("batch.job{ scene = 's.lua' }\nbatch.job{ scene = 's.lua', name = 's_0' }");
        assert!(
            e.contains("b.lua:2: job 1") && e.contains("b.lua:1: job 0"),
            "{e}"
        );
        let e = err("batch.job{ scene = 's.lua', set = { ['a.b'] = function() end } }");
        assert!(e.contains("set[\"a.b\"]") && e.contains("function"), "{e}");
        let e = err("batch.job{ scene = 's.lua', spp = 0 }");
        assert!(e.contains("spp"), "{e}");
        let e = err("local x = nil\nx.y = 1");
        assert!(e.contains("b.lua:2:"), "{e}");
        assert!(err("-- nothing").contains("declares no jobs"));
        let e = err("batch.job{ scene = 's.lua' }\nbatch.sheet{ output = 's.png', jobs = {5} }");
        assert!(
            e.contains("b.lua:2:") && e.contains("no job with id 5"),
            "{e}"
        );
        let e = err("batch.args.x = 1");
        assert!(e.contains("read-only"), "{e}");
        let e = err("io.write('x')");
        assert!(e.contains("sandboxed"), "{e}");
        let e = err("batch.job{ scene = 's.lua' }\nbatch.compare(0, 0)");
        assert!(
            e.contains("b.lua:2:") && e.contains("inside a report"),
            "{e}"
        );
    }

    #[test]
    fn scene_paths_are_relative_to_the_script() {
        let st = State {
            dir: PathBuf::from("scripts"),
            cwd: PathBuf::from("/nowhere"),
            ..State::default()
        };
        let sp = Spec {
            scene: "../scenes/metal.lua".into(),
            set: BTreeMap::new(),
            params: BTreeMap::new(),
            name: None,
            label: None,
            output: None,
            spp: None,
            width: None,
            height: None,
            seed: 0,
        };
        let j = finish_job(sp, 4, &st, "x", "batch.job").unwrap();
        assert_eq!(j.scene, PathBuf::from("scenes/metal.lua"));
        assert_eq!(j.name, "metal_4");
        assert_eq!(j.output, PathBuf::from("metal_4.png"));
        assert_eq!(
            normalize(Path::new("./a/../../b/./c")),
            PathBuf::from("../b/c")
        );
    }
}
