//! The batch script's Lua API: Lua run once in the scene sandbox (no `io`/`os`, memory and time
//! limits) that *declares* jobs, contact sheets and reports through the global `batch` table.
//! Rust then plans, shards, skips, renders and composes (see [`super`]).
//!
//! Every function and table of the API is declared like a plugin ([`BATCH`]): the arguments are
//! read through a params bag, so mistakes are worded as in scenes (`b.lua:3: batch.job: outptu:
//! unknown key; did you mean "output"?`), and `lustre plugins batch.job`, `docs/lua-api.md` and
//! `types/lustre.lua` list them. One file per concern: jobs ([`job`]) and their template values
//! ([`vars`]), sweeps and grids ([`sweep`]), sheets ([`sheet`]), reports and `batch.compare`
//! ([`report`]), `batch.args` ([`args`]), `batch.range`/`batch.logrange` ([`values`]), output
//! paths and `batch.manifest` ([`outputs`]), and the plan-time check of override key paths
//! ([`keys`]).
//!
//! Scene paths are relative to the script's folder; outputs are relative to the current folder.

pub mod args;
pub mod job;
pub mod keys;
pub mod outputs;
pub mod report;
pub mod sheet;
pub mod sweep;
pub mod values;
pub mod vars;

#[cfg(test)]
mod tests;

use super::job::Job;
use super::sheet::Sheet;
use crate::params::Params;
use crate::params::Value;
use crate::params::{Api, Function, Param};
use crate::script::sandbox::caller_where;
use crate::script::{Sandbox, SandboxOptions};
use anyhow::{anyhow, Result};
use mlua::Lua;
use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};
use std::sync::{Arc, Mutex};
use std::time::Duration;

pub use outputs::{inside_current_folder, normalize};
pub use report::{install_compare, Report};

/// The global `batch` table of batch scripts, as declared for the docs and `lustre plugins`.
pub static BATCH: Api = Api {
    name: "batch",
    title: "The batch API",
    doc: "the global `batch` of batch scripts (`lustre batch SCRIPT.lua`, see docs/batch.md)",
    fields: &[args::ARGS],
    functions: &[
        &job::JOB_FN,
        &sweep::SWEEP,
        &sweep::GRID,
        &sheet::SHEET_FN,
        &report::REPORT_FN,
        &report::COMPARE,
        &outputs::MANIFEST,
        &values::RANGE,
        &values::LOGRANGE,
    ],
    tables: &[
        &job::JOB,
        &job::HANDLE,
        &sheet::SHEET,
        &report::REPORT,
        &report::RESULT,
        &report::ERRORS,
    ],
};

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

/// What the `batch` functions collect while the script runs.
#[derive(Default)]
pub struct State {
    /// The script's folder (scene paths resolve against it).
    pub dir: PathBuf,
    /// The current folder when the batch started.
    pub cwd: PathBuf,
    /// The jobs declared so far.
    pub jobs: Vec<Job>,
    /// The sheets declared so far.
    pub sheets: Vec<sheet::SheetDecl>,
    /// The reports declared so far.
    pub reports: Vec<Report>,
    /// Where `batch.manifest` put the manifest.
    pub manifest: Option<PathBuf>,
    /// `--arg` values.
    pub args: BTreeMap<String, Value>,
    /// The `--arg` keys the script read.
    pub args_read: BTreeSet<String>,
}

/// The state the installed functions share.
pub type Shared = Arc<Mutex<State>>;

/// Locks the state (a panic elsewhere does not poison it for the error path).
pub fn lock(s: &Shared) -> std::sync::MutexGuard<'_, State> {
    s.lock().unwrap_or_else(|e| e.into_inner())
}

/// A Lua error at the calling line: `script.lua:12: batch.job: …`.
pub fn fail(lua: &Lua, msg: &str) -> mlua::Error {
    mlua::Error::runtime(format!("{}{msg}", caller_where(lua)))
}

/// Where the calling line is, without the trailing `": "` (`b.lua:12`).
pub fn declared_at(lua: &Lua) -> String {
    caller_where(lua).trim_end_matches([':', ' ']).to_string()
}

/// The positional arguments of `f` as a bag keyed by their declared names, so each is read
/// (and its errors worded) like a plugin parameter; more arguments than declared is an error.
pub fn args_bag(f: &'static Function, args: mlua::MultiValue) -> Result<Params, String> {
    let names: Vec<&str> = f.args.iter().map(|a| a.name).collect();
    if args.len() > names.len() {
        return Err(format!(
            "{}: expected at most {} arguments ({}), got {}",
            f.name,
            names.len(),
            names.join(", "),
            args.len()
        ));
    }
    let mut map = BTreeMap::new();
    for (name, v) in names.iter().zip(args) {
        if let Some(v) = Value::from_lua(v, name).map_err(|e| format!("{}: {e}", f.name))? {
            map.insert(name.to_string(), v);
        }
    }
    Ok(Params::new(f.name, "", map).declare(f.args))
}

/// The bag of a table argument `key` of `p` (declared `params`), at the key path `key` in errors.
pub fn table_arg(p: &mut Params, key: &str, params: &'static [Param]) -> Result<Params, String> {
    match p.take(key) {
        Some(v @ (Value::Table(_) | Value::List(_))) => {
            Params::from_value(p.file(), key, v.clone())
                .map(|b| b.declare(params))
                .map_err(|_| p.invalid(key, &v.show()).to_string())
        }
        Some(v) => Err(p.invalid(key, &v.show()).to_string()),
        None => Err(p.missing(key).to_string()),
    }
}

/// The bag of the one table a function like `batch.job{ … }` takes, keyed as its fields.
pub fn fields_bag(
    f: &'static Function,
    arg: mlua::Value,
    params: &'static [Param],
) -> Result<Params, String> {
    let mlua::Value::Table(_) = arg else {
        return Err(format!(
            "{}: expected a table: {}{{ … }}, got {}",
            f.name,
            f.name,
            arg.type_name()
        ));
    };
    match Value::from_lua(arg, "").map_err(|e| format!("{}: {e}", f.name))? {
        Some(v) => Params::from_value(f.name, "", v)
            .map(|b| b.declare(params))
            .map_err(|e| e.to_string()),
        None => Ok(Params::new(f.name, "", BTreeMap::new()).declare(params)),
    }
}

/// Runs `script` with `--arg` values `args` and returns what it declared, after checking that
/// every job's override key paths exist in its scene ([`keys`]).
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
        args: args::values(args),
        ..State::default()
    }));
    install(sandbox.lua(), &state).map_err(|e| anyhow!("cannot set up the batch API: {e}"))?;
    sandbox.run_file(script)?;
    let shown = script.display().to_string();
    let mut st = lock(&state);
    args::check_all_read(&st, &shown)?;
    if st.jobs.is_empty() {
        return Err(anyhow!(
            "{shown}: the script declares no jobs (call batch.job, batch.sweep or batch.grid)"
        ));
    }
    let jobs = std::mem::take(&mut st.jobs);
    let sheets = std::mem::take(&mut st.sheets)
        .into_iter()
        .map(|d| sheet::resolve(d, &jobs))
        .collect::<Result<Vec<_>>>()?;
    let reports = std::mem::take(&mut st.reports);
    outputs::check_distinct(&jobs, &sheets, &reports)?;
    let manifest = st
        .manifest
        .clone()
        .unwrap_or_else(|| outputs::default_manifest(script));
    drop(st);
    keys::check_jobs(&jobs, time_limit)?;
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

/// Installs the global `batch` table.
fn install(lua: &Lua, state: &Shared) -> mlua::Result<()> {
    let batch = lua.create_table()?;
    job::install(lua, &batch, state)?;
    sweep::install(lua, &batch, state)?;
    sheet::install(lua, &batch, state)?;
    report::install(lua, &batch, state)?;
    outputs::install(lua, &batch, state)?;
    values::install(lua, &batch)?;
    args::install(lua, &batch, state)?;
    lua.globals().set("batch", batch)?;
    Ok(())
}
