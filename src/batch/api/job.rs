//! `batch.job{ … }`: one job from a table of fields read against [`JOB`], its templates expanded
//! ([`finish`]), and the handle ([`HANDLE`]) it returns.

use super::vars::vars;
use super::{declared_at, fail, fields_bag, lock, outputs::normalize, Shared, State};
use crate::batch::job::Job;
use crate::batch::{literal, template};
use crate::film::output::Format;
use crate::params::Params;
use crate::params::Value;
use crate::params::{Default, Function, Param, Range, Schema, Type};
use crate::script::sandbox::display_path;
use mlua::{Lua, Table};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

/// The fields of a job table (`batch.job`, and the base of `batch.sweep` and `batch.grid`).
pub static JOB: Schema = Schema {
    name: "batch_job",
    title: "`batch.job` fields",
    doc: "one render of a batch: a scene, overrides, film settings and the output's name",
    params: &[
        Param::required(
            "scene",
            Type::Str,
            "the scene file, relative to the batch script's folder",
        ),
        Param::new(
            "set",
            Type::Dict(&Type::Data),
            Default::Computed("{} (the scene as it is)"),
            "overrides { [\"key.path\"] = value } at any key path --set accepts, applied in key-path order",
        ),
        Param::new(
            "params",
            Type::Dict(&Type::Data),
            Default::Computed("{}"),
            "named values for templates, labels, the manifest and reports",
        ),
        Param::new(
            "spp",
            Type::Integer(Range::closed(1.0, (1u32 << 24) as f64)),
            Default::Computed("the scene's film.spp"),
            "samples per pixel",
        ),
        Param::new(
            "width",
            Type::Integer(Range::closed(1.0, (1u32 << 15) as f64)),
            Default::Computed("the scene's film.width"),
            "image width in pixels",
        ),
        Param::new(
            "height",
            Type::Integer(Range::closed(1.0, (1u32 << 15) as f64)),
            Default::Computed("the scene's film.height"),
            "image height in pixels",
        ),
        Param::integer(
            "seed",
            Range::closed(0.0, 9007199254740991.0),
            0,
            "seed of the sample streams",
        ),
        Param::new(
            "name",
            Type::Str,
            Default::Str("{scene}_{id}"),
            "the job's name, a template",
        ),
        Param::new(
            "label",
            Type::Str,
            Default::Computed("k=v for each parameter, else the name"),
            "the caption in contact sheets, a template",
        ),
        Param::new(
            "output",
            Type::Str,
            Default::Str("{name}.png"),
            "the image (.png: 8-bit sRGB, .exr: linear float), relative to the current folder; a template",
        ),
    ],
    example: r#"{ scene = "../scenes/metal.lua", set = { ["materials.steel.alpha_u"] = 0.1 },
  params = { alpha = 0.1 }, spp = 16, width = 128, height = 96, output = "out/metal_{alpha:.2}.png" }"#,
};

/// What `batch.job`, `batch.sweep` and `batch.grid` return for each job.
pub static HANDLE: Schema = Schema {
    name: "batch_handle",
    title: "Job handles",
    doc: "a declared job, as batch.job, batch.sweep and batch.grid return it",
    params: &[
        Param::required(
            "id",
            Type::Integer(Range::NON_NEGATIVE),
            "the job's id: its 0-based declaration order",
        ),
        Param::required("name", Type::Str, "the job's name, expanded"),
        Param::required("label", Type::Str, "the job's caption, expanded"),
        Param::required("output", Type::Str, "the job's image, expanded"),
    ],
    example: r#"batch.job { scene = "../scenes/metal.lua" }"#,
};

/// `batch.job{ … }`.
pub static JOB_FN: Function = Function {
    name: "batch.job",
    doc: "declares one job",
    args: &[Param::required(
        "job",
        Type::Table(&JOB),
        "the job's fields",
    )],
    returns: &[Param::required(
        "handle",
        Type::Table(&HANDLE),
        "the job's handle",
    )],
    example: r#"batch.job { scene = "../scenes/metal.lua", set = { ["materials.steel.alpha_u"] = 0.1 },
            spp = 16, output = "out/metal_rough.png" }"#,
};

/// A job table before its templates are expanded (so sweeps can add to it).
#[derive(Clone, Debug)]
pub struct Spec {
    /// The scene, relative to the script's folder.
    pub scene: String,
    /// Overrides by key path.
    pub set: BTreeMap<String, Value>,
    /// Named values.
    pub params: BTreeMap<String, Value>,
    /// The name template.
    pub name: String,
    /// The label template (`None`: the parameters, else the name).
    pub label: Option<String>,
    /// The output template.
    pub output: String,
    /// Samples per pixel.
    pub spp: Option<u32>,
    /// Image width.
    pub width: Option<u32>,
    /// Image height.
    pub height: Option<u32>,
    /// Sample-stream seed.
    pub seed: u64,
}

/// A table of `name = value` entries at `key` (empty when absent).
fn dict(p: &mut Params, key: &str) -> Result<BTreeMap<String, Value>, String> {
    match p.take(key) {
        None => Ok(BTreeMap::new()),
        Some(Value::Table(t)) => Ok(t),
        Some(Value::List(l)) if l.is_empty() => Ok(BTreeMap::new()),
        Some(v) => Err(p.invalid(key, &v.show()).to_string()),
    }
}

/// Reads a job table from a bag declared with [`JOB`]'s parameters.
pub fn spec(mut p: Params) -> Result<Spec, String> {
    let s = |e: anyhow::Error| e.to_string();
    let scene = p.string("scene").map_err(s)?;
    let set = dict(&mut p, "set")?;
    for (k, v) in &set {
        literal::lua(v).map_err(|e| {
            p.error_at(&format!("set[{k:?}]"), &e.to_string())
                .to_string()
        })?;
    }
    let params = dict(&mut p, "params")?;
    let mut int = |key: &str| p.integer_opt(key).map(|x| x.map(|x| x as u32)).map_err(s);
    let (spp, width, height) = (int("spp")?, int("width")?, int("height")?);
    let spec = Spec {
        scene,
        set,
        params,
        spp,
        width,
        height,
        seed: p.integer("seed").map_err(s)? as u64,
        name: p.string("name").map_err(s)?,
        label: p.string_opt("label").map_err(s)?,
        output: p.string("output").map_err(s)?,
    };
    p.finish().map_err(s)?;
    Ok(spec)
}

/// Turns a spec into job `id`: resolves the scene path and expands the templates (`what` names
/// the calling function in errors).
pub fn finish(s: Spec, id: usize, st: &State, at: &str, what: &str) -> Result<Job, String> {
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
    job.name = expand(&job, "name", &s.name, true)?;
    job.label = match &s.label {
        Some(t) => expand(&job, "label", t, false)?,
        None if !job.params.is_empty() => job
            .params
            .iter()
            .map(|(k, v)| format!("{k}={}", literal::short(v)))
            .collect::<Vec<_>>()
            .join(" "),
        None => job.name.clone(),
    };
    let out = expand(&job, "output", &s.output, true)?;
    Format::of(Path::new(&out))
        .map_err(|_| format!("{what}: output: {out:?} is not an image name (use .png or .exr)"))?;
    job.output = normalize(Path::new(&out));
    Ok(job)
}

/// Declares one job from a spec; returns its handle.
pub fn add(lua: &Lua, state: &Shared, s: Spec, what: &str) -> mlua::Result<Table> {
    let at = declared_at(lua);
    let mut st = lock(state);
    let id = st.jobs.len();
    let job = finish(s, id, &st, &at, what).map_err(|e| fail(lua, &e))?;
    let h = lua.create_table()?;
    h.set("id", id)?;
    h.set("name", job.name.clone())?;
    h.set("label", job.label.clone())?;
    h.set("output", job.output.display().to_string())?;
    st.jobs.push(job);
    Ok(h)
}

/// Installs `batch.job`.
pub fn install(lua: &Lua, batch: &Table, state: &Shared) -> mlua::Result<()> {
    let s = state.clone();
    let f = lua.create_function(move |lua, t: mlua::Value| {
        let sp = fields_bag(&JOB_FN, t, JOB.params)
            .and_then(spec)
            .map_err(|e| fail(lua, &e))?;
        add(lua, &s, sp, JOB_FN.name)
    })?;
    batch.set("job", f)
}
