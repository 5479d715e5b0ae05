//! `batch.sheet{ … }`: a contact sheet of job outputs, declared with [`SHEET`]; its jobs and
//! labels are resolved once the script has finished ([`resolve`]).

use super::job::HANDLE;
use super::vars::vars;
use super::{declared_at, fail, fields_bag, lock, outputs::normalize, Shared};
use crate::batch::job::Job;
use crate::batch::sheet::Sheet;
use crate::batch::template;
use crate::film::output::Format;
use crate::params::Params;
use crate::params::Value;
use crate::params::{Default, Function, Param, Range, Schema, Type};
use anyhow::{anyhow, Result};
use mlua::{Lua, Table};
use std::path::{Path, PathBuf};

static JOB_REFS: [Type; 2] = [Type::Table(&HANDLE), Type::Integer(Range::NON_NEGATIVE)];

/// The fields of `batch.sheet`.
pub static SHEET: Schema = Schema {
    name: "batch_sheet",
    title: "`batch.sheet` fields",
    doc: "a contact sheet: the outputs of some jobs as labelled thumbnails in one PNG",
    params: &[
        Param::required(
            "output",
            Type::Str,
            "the PNG to write, relative to the current folder",
        ),
        Param::new(
            "jobs",
            Type::List(&Type::OneOf(&JOB_REFS)),
            Default::Computed("every job"),
            "the cells' jobs: handles (from batch.job, batch.sweep, batch.grid) or ids",
        ),
        Param::new(
            "columns",
            Type::Integer(Range::closed(1.0, 1024.0)),
            Default::Computed("√n, rounded up"),
            "cells per row",
        ),
        Param::new(
            "width",
            Type::Integer(Range::closed(1.0, 4096.0)),
            Default::Computed("the widest output, clamped to 96–192"),
            "the thumbnails' width in pixels",
        ),
        Param::optional(
            "title",
            Type::Str,
            "a title above the cells (none: no title)",
        ),
        Param::new(
            "label",
            Type::Str,
            Default::Computed("each job's label"),
            "each cell's caption, a template",
        ),
    ],
    example: r#"{ output = "out/sheet.png", jobs = handles, columns = 4, title = "alpha_u", label = "{alpha_u:.2}" }"#,
};

/// `batch.sheet{ … }`.
pub static SHEET_FN: Function = Function {
    name: "batch.sheet",
    doc: "declares a contact sheet, composed once all its cells are rendered",
    args: &[Param::required(
        "sheet",
        Type::Table(&SHEET),
        "the sheet's fields",
    )],
    returns: &[],
    example: r#"batch.sheet { output = "out/sheet.png", columns = 4, title = "all jobs" }"#,
};

/// A sheet as declared (jobs resolved once the script has finished).
pub struct SheetDecl {
    output: PathBuf,
    jobs: Option<Vec<usize>>,
    columns: Option<usize>,
    cell_width: Option<u32>,
    title: Option<String>,
    label: Option<String>,
    declared_at: String,
}

/// A job id from a handle `{ id = n }` or a number, among `count` jobs.
pub fn job_id(v: &mlua::Value, count: usize, what: &str) -> Result<usize, String> {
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
    id_in_range(id, count, what)
}

fn id_in_range(id: f64, count: usize, what: &str) -> Result<usize, String> {
    if id >= 0.0 && id == id.trunc() && (id as usize) < count {
        Ok(id as usize)
    } else {
        Err(format!("{what}: no job with id {id} (there are {count})"))
    }
}

/// The ids of a sheet's `jobs` list (handles or numbers).
fn job_ids(p: &mut Params, count: usize) -> Result<Option<Vec<usize>>, String> {
    let what = format!("{}: jobs", SHEET_FN.name);
    let list = match p.take("jobs") {
        None => return Ok(None),
        Some(Value::List(l)) => l,
        Some(Value::Table(t)) if t.is_empty() => vec![],
        Some(v) => return Err(p.invalid("jobs", &v.show()).to_string()),
    };
    if list.is_empty() {
        return Err(format!("{what}: empty list"));
    }
    let ids = list.iter().map(|v| {
        let id = match v {
            Value::Number(x) => *x,
            Value::Table(t) => match t.get("id") {
                Some(Value::Number(x)) => *x,
                _ => {
                    return Err(format!(
                        "{what}: expected a job handle (from batch.job), got a table without an id"
                    ))
                }
            },
            other => {
                return Err(format!(
                    "{what}: expected a job handle (from batch.job), got {}",
                    other.kind()
                ))
            }
        };
        id_in_range(id, count, &what)
    });
    ids.collect::<Result<Vec<_>, _>>().map(Some)
}

/// Reads a sheet's fields; `count` jobs are declared so far.
fn read(mut p: Params, count: usize, at: String) -> Result<SheetDecl, String> {
    let s = |e: anyhow::Error| e.to_string();
    let output = p.string("output").map_err(s)?;
    if Format::of(Path::new(&output)).ok() != Some(Format::Png) {
        return Err(p
            .error_at(
                "output",
                &format!("{output:?}: contact sheets are PNG (.png)"),
            )
            .to_string());
    }
    let decl = SheetDecl {
        output: normalize(Path::new(&output)),
        jobs: job_ids(&mut p, count)?,
        columns: p.integer_opt("columns").map_err(s)?.map(|x| x as usize),
        cell_width: p.integer_opt("width").map_err(s)?.map(|x| x as u32),
        title: p.string_opt("title").map_err(s)?,
        label: p.string_opt("label").map_err(s)?,
        declared_at: at,
    };
    p.finish().map_err(s)?;
    Ok(decl)
}

/// The sheet of a declaration: its jobs (default all), labels expanded, columns chosen.
pub fn resolve(d: SheetDecl, jobs: &[Job]) -> Result<Sheet> {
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

/// Installs `batch.sheet`.
pub fn install(lua: &Lua, batch: &Table, state: &Shared) -> mlua::Result<()> {
    let s = state.clone();
    let f = lua.create_function(move |lua, t: mlua::Value| {
        let count = lock(&s).jobs.len();
        let decl = fields_bag(&SHEET_FN, t, SHEET.params)
            .and_then(|p| read(p, count, declared_at(lua)))
            .map_err(|e| fail(lua, &e))?;
        lock(&s).sheets.push(decl);
        Ok(())
    })?;
    batch.set("sheet", f)
}
