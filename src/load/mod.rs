//! The loader: Lua scene files are run in the sandbox, converted to plain
//! [`Value`](crate::params::Value)s, overridden from the command line, validated through params
//! bags, and built into a runtime [`Scene`] (reusing what earlier loads built).

mod build;
pub mod digest;
pub mod inline_mesh;
pub mod lights;
mod lod;
mod materials;
pub mod micro;
pub mod reuse;
pub mod scene_api;
pub mod shading;
pub mod shapes;
pub mod sliders;
pub mod yarns;

use crate::scene::Scene;

use crate::camera::Camera;
use crate::film::Filter;
use crate::integrator::Integrator;
use crate::kirchhoff::cache::{TableCache, TableStats};
use crate::params::shared::ExactCounters;
use crate::params::Value;
use crate::params::{Kind, Param, Params, Schema, Type};
use crate::script::{Sandbox, SandboxOptions};
use anyhow::{anyhow, Result};
use reuse::{RebuildReport, Reuse};
use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::time::{Duration, Instant};

/// The table a scene file returns.
pub static SCENE: Schema = Schema {
    name: "scene",
    title: "The scene table",
    doc: "what a scene file returns",
    params: &[
        Param::new(
            "film",
            Type::Table(&crate::film::FILM),
            crate::params::Default::Computed("{} (512 × 384, 16 spp)"),
            "the image: size, samples per pixel, filter, output",
        ),
        Param::new(
            "camera",
            Type::Table(&crate::camera::CAMERA),
            crate::params::Default::Computed("{} (at the origin, looking down −z)"),
            "the camera",
        ),
        Param::new(
            "integrator",
            Type::Plugin(Kind::Integrator),
            crate::params::Default::Computed("{ type = \"path\" }"),
            "how light is transported",
        ),
        Param::optional(
            "lights",
            Type::List(&Type::Plugin(Kind::Light)),
            "the emitters (none: only area lights' shapes would glow, and there are none)",
        ),
        Param::optional(
            "materials",
            Type::Dict(&Type::Plugin(Kind::Material)),
            "named materials, referred to by the shapes' material keys",
        ),
        Param::optional(
            "shapes",
            Type::List(&Type::Plugin(Kind::Shape)),
            "the geometry",
        ),
    ],
    example: r#"{
  film = { width = 320, height = 240, spp = 4 },
  camera = { origin = {0, 1, 4}, target = {0, 0.5, 0} },
  lights = { { type = "point", position = {2, 4, 3}, intensity = {20, 20, 20} } },
  materials = { steel = { type = "microfacet", alpha_u = 0.05, alpha_v = 0.3 } },
  shapes = { { type = "sphere", center = {0, 0.5, 0}, radius = 0.5, material = "steel" } },
}"#,
};

/// Film settings from the scene's `film` table.
#[derive(Clone, Debug)]
pub struct FilmSettings {
    /// Width in pixels.
    pub width: u32,
    /// Height in pixels.
    pub height: u32,
    /// Samples per pixel.
    pub spp: u32,
    /// Reconstruction filter.
    pub filter: Filter,
    /// Output file, if the scene names one.
    pub output: Option<PathBuf>,
}

/// A loaded scene with everything needed to render it.
pub struct Loaded {
    /// The scene.
    pub scene: Scene,
    /// The camera.
    pub camera: Camera,
    /// The integrator.
    pub integrator: Integrator,
    /// The film.
    pub film: FilmSettings,
    /// Every file the scene depends on (the scene, required modules, meshes).
    pub dependencies: Vec<PathBuf>,
    /// Seconds spent running Lua and converting its result.
    pub load_seconds: f64,
    /// Seconds spent building (BVH, materials, baked maps).
    pub build_seconds: f64,
    /// Seconds of the build spent baking frame and color maps.
    pub bake_seconds: f64,
    /// Lua calls made while baking maps.
    pub bake_lua_calls: u64,
    /// The tables this load computed and found in the caches.
    pub tables: TableStats,
    /// The session's exact-mode call counters (rendering adds to them).
    pub exact: Arc<ExactCounters>,
    /// What this load built and what it reused from earlier loads ([`load_with`]).
    pub rebuild: RebuildReport,
    /// The `microgeometry` tiles this load traced (none when their tables were cached).
    pub tiles: Vec<micro::TileReport>,
    /// Things the scene probably did not mean (a light that reaches no shape), for people.
    pub warnings: Vec<String>,
    /// The scene's own parameters (`lustre.params`) with the values used.
    pub scene_params: Vec<crate::script::scene_params::Declared>,
    /// Its ranged numbers and colours, for the preview's sliders ([`sliders`]).
    pub sliders: Vec<sliders::Slider>,
    /// The maps baked coarsely ([`load_mode`]; none in a full load).
    pub coarse: Vec<crate::params::lua_fn::CoarseBake>,
}

/// How to load a scene.
#[derive(Clone, Debug)]
pub struct LoadOptions {
    /// `key.path=value` overrides, applied in order after the script ran.
    pub overrides: Vec<String>,
    /// Wall-time limit for the script.
    pub time_limit: Duration,
    /// Values for the scene's own parameters (`lustre.params`; `--param NAME=VALUE`).
    pub params: Vec<crate::script::scene_params::Given>,
}

impl Default for LoadOptions {
    fn default() -> Self {
        LoadOptions {
            overrides: vec![],
            time_limit: Duration::from_secs(2),
            params: vec![],
        }
    }
}

/// Runs, validates and builds the scene at `path`.
pub fn load(path: &Path, opts: &LoadOptions) -> Result<Loaded> {
    load_with(path, opts, &Reuse::new())
}

/// How a watch loads: coarse bakes first, and a flag that stops bakes.
#[derive(Clone, Debug, Default)]
pub struct BakeMode {
    /// Bake big Lua maps at a coarse resolution when their full bake would take longer than
    /// this many seconds ([`LuaContext::bake_grid`]).
    ///
    /// [`LuaContext::bake_grid`]: crate::params::lua_fn::LuaContext::bake_grid
    pub coarse: Option<f64>,
    /// When set, bakes stop between rows and the load fails.
    pub cancel: Option<Arc<std::sync::atomic::AtomicBool>>,
}

/// Runs, validates and builds the scene at `path`, reusing the parts that an earlier load with
/// the same `reuse` built and that did not change (see [`reuse`]).
pub fn load_with(path: &Path, opts: &LoadOptions, reuse: &Reuse) -> Result<Loaded> {
    load_mode(path, opts, reuse, &BakeMode::default())
}

/// [`load_with`], baking as `mode` says: with `mode.coarse`, the result's
/// [`Loaded::coarse`] lists the maps baked coarsely (a first look to be replaced by a load
/// without it).
pub fn load_mode(
    path: &Path,
    opts: &LoadOptions,
    reuse: &Reuse,
    mode: &BakeMode,
) -> Result<Loaded> {
    let t0 = Instant::now();
    let file = path.display().to_string();
    if !path.is_file() {
        return Err(anyhow!("{file}: scene file not found"));
    }
    let mut sopts = SandboxOptions::for_scene(path);
    sopts.time_limit = opts.time_limit;
    sopts.params = opts.params.clone();
    let sandbox = Sandbox::new(sopts)?;
    let ret = sandbox.run_file(path)?;
    sandbox.check_params(&file).map_err(|e| anyhow!(e))?;
    let scene_params = sandbox.scene_params();
    let mut root = match Value::from_lua(ret, "").map_err(|e| anyhow!("{file}: {e}"))? {
        Some(Value::Table(t)) => t,
        Some(other) => {
            return Err(anyhow!(
                "{file}: the scene must return a table, got {}",
                other.show()
            ))
        }
        None => {
            return Err(anyhow!(
                "{file}: the scene must return a table (it returned nothing)"
            ))
        }
    };
    for o in &opts.overrides {
        crate::params::overrides::apply(&mut root, o, &sandbox)
            .map_err(|e| anyhow!("--set {o}: {e}"))?;
    }
    let sliders = sliders::find(&root, &scene_params);
    yarns::bind(&mut root, &file)?;
    let mut dependencies = sandbox.dependencies();
    if !dependencies.iter().any(|d| d == path) {
        dependencies.insert(0, path.to_path_buf());
    }
    let load_seconds = t0.elapsed().as_secs_f64();
    let t1 = Instant::now();
    let dir = path.parent().unwrap_or(Path::new(".")).to_path_buf();
    let origin = crate::params::lua_fn::Origin {
        scene: path.to_path_buf(),
        overrides: opts.overrides.clone(),
        time_limit: opts.time_limit,
        key_path: String::new(),
        params: opts.params.clone(),
    };
    let shared = reuse.shared().clone();
    let tables = shared.resource::<TableCache>();
    let tables0 = tables.stats();
    let lua = Arc::new(
        crate::params::lua_fn::LuaContext::new(sandbox.clone(), origin, shared.clone())
            .with_mode(mode.coarse, mode.cancel.clone()),
    );
    micro::install(&lua);
    let mut top = Params::new(&file, "", root)
        .declare(SCENE.params)
        .with_dir(&dir)
        .with_lua(Some(lua.clone()));
    let mut shading = shading::ShadingContext {
        sandbox: &sandbox,
        lua: lua.clone(),
        bake_seconds: 0.0,
        reuse,
        report: RebuildReport::default(),
    };
    let built = build::build(&mut top, &mut dependencies, &mut shading)?;
    top.finish()?;
    let coarse = lua.coarse_bakes();
    if coarse.is_empty() {
        reuse.commit();
    }
    let lua_bakes = lua.stats();
    for f in lua.files() {
        if !dependencies.contains(&f) {
            dependencies.push(f);
        }
    }
    let tiles = std::mem::take(
        &mut *shared
            .resource::<micro::TileReports>()
            .0
            .lock()
            .unwrap_or_else(|e| e.into_inner()),
    );
    let mut warnings = built.warnings.clone();
    warnings.extend(tiles.iter().filter_map(|t| t.warning(&file)));
    Ok(Loaded {
        tiles,
        warnings,
        bake_seconds: shading.bake_seconds + lua_bakes.seconds,
        bake_lua_calls: lua_bakes.lua_calls,
        build_seconds: t1.elapsed().as_secs_f64(),
        load_seconds,
        dependencies,
        tables: tables.stats().since(&tables0),
        exact: shared.exact,
        scene_params,
        sliders,
        coarse,
        ..built
    })
}
