//! Where a batch writes: output paths stay inside the current folder and each belongs to one
//! job, sheet or report ([`check_distinct`]); `batch.manifest(path)` and the default manifest.

use super::report::Report;
use super::{args_bag, fail, lock, Shared};
use crate::batch::job::Job;
use crate::batch::sheet::Sheet;
use crate::params::{Function, Param, Type};
use anyhow::{anyhow, Result};
use mlua::{Lua, Table};
use std::collections::BTreeMap;
use std::path::{Component, Path, PathBuf};

/// `batch.manifest(path)`.
pub static MANIFEST: Function = Function {
    name: "batch.manifest",
    doc: "where the manifest goes (default SCRIPT.manifest.json in the current folder)",
    args: &[Param::required(
        "path",
        Type::Str,
        "the manifest file (.json), relative to the current folder",
    )],
    returns: &[],
    example: r#"batch.manifest("out/sweep.json")"#,
};

/// Why an output path was refused.
pub const OUTSIDE: &str =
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

/// The manifest of a script that does not call `batch.manifest`: `STEM.manifest.json`.
pub fn default_manifest(script: &Path) -> PathBuf {
    let stem = script
        .file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_else(|| "batch".into());
    PathBuf::from(format!("{stem}.manifest.json"))
}

/// Fails unless every job, sheet and report writes its own file inside the current folder.
pub fn check_distinct(jobs: &[Job], sheets: &[Sheet], reports: &[Report]) -> Result<()> {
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

/// Reads `batch.manifest`'s path.
fn manifest_path(args: mlua::MultiValue) -> Result<PathBuf, String> {
    let mut p = args_bag(&MANIFEST, args)?;
    let path = p.string("path").map_err(|e| e.to_string())?;
    p.finish().map_err(|e| e.to_string())?;
    if !path.ends_with(".json") {
        return Err(format!(
            "batch.manifest: {path:?}: the manifest is JSON (.json)"
        ));
    }
    if !inside_current_folder(Path::new(&path)) {
        return Err(format!("batch.manifest: {path:?}: {OUTSIDE}"));
    }
    Ok(normalize(Path::new(&path)))
}

/// Installs `batch.manifest`.
pub fn install(lua: &Lua, batch: &Table, state: &Shared) -> mlua::Result<()> {
    let s = state.clone();
    let f = lua.create_function(move |lua, args: mlua::MultiValue| {
        let path = manifest_path(args).map_err(|e| fail(lua, &e))?;
        lock(&s).manifest = Some(path);
        Ok(())
    })?;
    batch.set("manifest", f)
}
