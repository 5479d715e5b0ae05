//! `batch.report{ … }` (a CSV made by a Lua function once every job is rendered, declared with
//! [`REPORT`]) and `batch.compare(a, b)`, which only works inside a report's `rows`.

use super::job::HANDLE;
use super::sheet::job_id;
use super::{declared_at, fail, fields_bag, lock, outputs::normalize, Shared};
use crate::params::Params;
use crate::params::Value;
use crate::params::{Default, Function, Param, Range, Schema, Signature, Type};
use mlua::{Lua, Table};
use std::path::{Path, PathBuf};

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

/// The calling convention of a report's `rows`.
pub static ROWS_FN: Signature = Signature {
    human: "function(results) → rows",
    alias: "lustre.BatchRows",
    luals: "fun(results: lustre.BatchResult[]): table[]",
};

/// The fields of `batch.report`.
pub static REPORT: Schema = Schema {
    name: "batch_report",
    title: "`batch.report` fields",
    doc: "a CSV file computed by a Lua function once every job of the batch is rendered",
    params: &[
        Param::required(
            "output",
            Type::Str,
            "the CSV file to write (.csv), relative to the current folder",
        ),
        Param::required(
            "rows",
            Type::Function(&ROWS_FN),
            "gets one result table per job and returns a list of rows (tables of numbers, strings, booleans)",
        ),
        Param::new(
            "columns",
            Type::List(&Type::Str),
            Default::Computed("every key used, sorted"),
            "the columns, in order",
        ),
    ],
    example: r#"{ output = "out/times.csv", columns = { "alpha_u", "seconds" },
  rows = function(results)
    local rows = {}
    for _, r in ipairs(results) do
      rows[#rows + 1] = { alpha_u = r.params.alpha_u, seconds = r.seconds.total }
    end
    return rows
  end }"#,
};

/// What a report's `rows` gets for each job.
pub static RESULT: Schema = Schema {
    name: "batch_result",
    title: "Job results",
    doc: "one job as a report's rows function sees it: its description, status and measurements (as in the manifest)",
    params: &[
        Param::required("id", Type::Integer(Range::NON_NEGATIVE), "the job's id"),
        Param::required("name", Type::Str, "the job's name"),
        Param::required("label", Type::Str, "the job's caption"),
        Param::required("scene", Type::Str, "the scene file"),
        Param::required("set", Type::Dict(&Type::Data), "the overrides by key path"),
        Param::required("params", Type::Dict(&Type::Data), "the job's named values"),
        Param::required("output", Type::Str, "the job's image"),
        Param::required(
            "status",
            Type::Choice(&["rendered", "up_to_date", "failed", "pending"]),
            "what happened to the job",
        ),
        Param::optional(
            "seconds",
            Type::Dict(&Type::Number(Range::NON_NEGATIVE)),
            "timings by phase (load, build, render, total, …), once rendered",
        ),
        Param::optional(
            "samples",
            Type::Number(Range::NON_NEGATIVE),
            "camera samples taken, once rendered",
        ),
    ],
    example: r#"{ id = 0, name = "metal_0", params = { alpha_u = 0.1 }, status = "rendered", seconds = { total = 0.5 } }"#,
};

/// What `batch.compare` returns.
pub static ERRORS: Schema = Schema {
    name: "batch_errors",
    title: "Image errors",
    doc: "the error of one output against another, in linear light",
    params: &[
        Param::required(
            "rmse",
            Type::Number(Range::NON_NEGATIVE),
            "root-mean-square error",
        ),
        Param::required(
            "rel_rmse",
            Type::Number(Range::NON_NEGATIVE),
            "RMSE relative to the reference's root mean square",
        ),
        Param::required(
            "mean_abs",
            Type::Number(Range::NON_NEGATIVE),
            "mean absolute error",
        ),
        Param::required(
            "max_abs",
            Type::Number(Range::NON_NEGATIVE),
            "largest absolute error",
        ),
    ],
    example: r#"{ rmse = 0.01, rel_rmse = 0.02, mean_abs = 0.005, max_abs = 0.2 }"#,
};

/// `batch.report{ … }`.
pub static REPORT_FN: Function = Function {
    name: "batch.report",
    doc: "declares a CSV report, run once every job is rendered (and printed)",
    args: &[Param::required(
        "report",
        Type::Table(&REPORT),
        "the report's fields",
    )],
    returns: &[],
    example: r#"batch.report { output = "out/samples.csv", rows = function(results)
  local rows = {}
  for _, r in ipairs(results) do rows[#rows + 1] = { job = r.name, samples = r.samples } end
  return rows
end }"#,
};

static JOB_REFS: [Type; 2] = [Type::Table(&HANDLE), Type::Integer(Range::NON_NEGATIVE)];

/// `batch.compare(a, b)`.
pub static COMPARE: Function = Function {
    name: "batch.compare",
    doc: "inside a report's rows: the error of job a's output against job b's (compare .exr outputs; PNGs are 8-bit)",
    args: &[
        Param::required("a", Type::OneOf(&JOB_REFS), "the job compared: a handle, a result or an id"),
        Param::required("b", Type::OneOf(&JOB_REFS), "the reference job: a handle, a result or an id"),
    ],
    returns: &[Param::required("errors", Type::Table(&ERRORS), "the errors")],
    example: r#"local e = batch.compare(results[1], results[#results])"#,
};

/// Reads a report's fields.
fn read(mut p: Params, at: String) -> Result<Report, String> {
    let s = |e: anyhow::Error| e.to_string();
    let output = p.string("output").map_err(s)?;
    if !output.ends_with(".csv") {
        return Err(p
            .error_at("output", &format!("{output:?}: reports are CSV (.csv)"))
            .to_string());
    }
    let rows = p.function("rows").map_err(s)?;
    let columns = match p.take("columns") {
        None => None,
        Some(Value::List(l)) if l.iter().all(|c| matches!(c, Value::Str(_))) => Some(
            l.into_iter()
                .filter_map(|c| match c {
                    Value::Str(c) => Some(c),
                    _ => None,
                })
                .collect(),
        ),
        Some(v) => return Err(p.invalid("columns", &v.show()).to_string()),
    };
    p.finish().map_err(s)?;
    Ok(Report {
        output: normalize(Path::new(&output)),
        columns,
        rows,
        declared_at: at,
    })
}

/// Installs `batch.report`, and a `batch.compare` that says it only works inside reports.
pub fn install(lua: &Lua, batch: &Table, state: &Shared) -> mlua::Result<()> {
    let s = state.clone();
    let f = lua.create_function(move |lua, t: mlua::Value| {
        let r = fields_bag(&REPORT_FN, t, REPORT.params)
            .and_then(|p| read(p, declared_at(lua)))
            .map_err(|e| fail(lua, &e))?;
        lock(&s).reports.push(r);
        Ok(())
    })?;
    batch.set("report", f)?;
    // Replaced by the real one while reports run (see `install_compare`).
    let f = lua.create_function(|lua, _: mlua::MultiValue| -> mlua::Result<()> {
        Err(fail(
            lua,
            "batch.compare: only available inside a report's rows function (outputs exist only after rendering)",
        ))
    })?;
    batch.set("compare", f)
}

/// Installs `batch.compare` for reports: `batch.compare(a, b)` → the error of job `a`'s
/// output against job `b`'s (handles, results or ids).
pub fn install_compare(lua: &Lua, outputs: Vec<PathBuf>) -> mlua::Result<()> {
    let batch: Table = lua.globals().get("batch")?;
    let f = lua.create_function(move |lua, (a, b): (mlua::Value, mlua::Value)| {
        let n = outputs.len();
        let ia = job_id(&a, n, "batch.compare: a").map_err(|e| fail(lua, &e))?;
        let ib = job_id(&b, n, "batch.compare: b").map_err(|e| fail(lua, &e))?;
        let read = |i: usize| {
            crate::film::output::read(&outputs[i])
                .map_err(|e| fail(lua, &format!("batch.compare: {e:#}")))
        };
        let e = crate::batch::compare::error(&read(ia)?, &read(ib)?)
            .map_err(|e| fail(lua, &format!("batch.compare: jobs {ia} and {ib}: {e}")))?;
        let t = lua.create_table()?;
        t.set("rmse", e.rmse)?;
        t.set("rel_rmse", e.rel_rmse)?;
        t.set("mean_abs", e.mean_abs)?;
        t.set("max_abs", e.max_abs)?;
        Ok(t)
    })?;
    batch.set("compare", f)
}
