//! The loader: Lua scene files are run in the sandbox, converted to plain
//! [`Value`](crate::params::Value)s, overridden from the command line, validated through params
//! bags, and built into a runtime [`Scene`] (reusing what earlier loads built).

pub mod digest;
pub mod lights;
pub mod reuse;
pub mod shading;
pub mod shapes;

use crate::scene::shading::ShapeShading;
use crate::scene::{Scene, NONE};

use crate::brdf::{BrdfRef, BRDFS};
use crate::camera::Camera;
use crate::film::Filter;
use crate::geometry::bvh::{AccelKind, GeometryBuilder};
use crate::geometry::mesh_bvh::MeshBvh;
use crate::integrator::Integrator;
use crate::light::Light;
use crate::params::suggest;
use crate::params::Value;
use crate::params::{Kind, Param, Params, Schema, Type};
use crate::script::{Sandbox, SandboxOptions};
use anyhow::{anyhow, Result};
use lights::{LightDesc, LIGHTS};
use reuse::{RebuildReport, Reuse};
use shapes::{ShapeDesc, SHAPES};
use std::collections::BTreeMap;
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
    /// What this load built and what it reused from earlier loads ([`load_with`]).
    pub rebuild: RebuildReport,
}

/// How to load a scene.
#[derive(Clone, Debug)]
pub struct LoadOptions {
    /// `key.path=value` overrides, applied in order after the script ran.
    pub overrides: Vec<String>,
    /// Wall-time limit for the script.
    pub time_limit: Duration,
}

impl Default for LoadOptions {
    fn default() -> Self {
        LoadOptions {
            overrides: vec![],
            time_limit: Duration::from_secs(2),
        }
    }
}

/// Runs, validates and builds the scene at `path`.
pub fn load(path: &Path, opts: &LoadOptions) -> Result<Loaded> {
    load_with(path, opts, &Reuse::new())
}

/// Runs, validates and builds the scene at `path`, reusing the parts that an earlier load with
/// the same `reuse` built and that did not change (see [`reuse`]).
pub fn load_with(path: &Path, opts: &LoadOptions, reuse: &Reuse) -> Result<Loaded> {
    let t0 = Instant::now();
    let file = path.display().to_string();
    if !path.is_file() {
        return Err(anyhow!("{file}: scene file not found"));
    }
    let mut sopts = SandboxOptions::for_scene(path);
    sopts.time_limit = opts.time_limit;
    let sandbox = Sandbox::new(sopts)?;
    let ret = sandbox.run_file(path)?;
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
    };
    let lua = Arc::new(crate::params::lua_fn::LuaContext::new(
        sandbox.clone(),
        origin.clone(),
    ));
    let mut top = Params::new(&file, "", root)
        .declare(SCENE.params)
        .with_dir(&dir)
        .with_lua(Some(lua.clone()));
    let mut shading = shading::ShadingContext {
        sandbox: &sandbox,
        lua: lua.clone(),
        origin,
        bake_seconds: 0.0,
        reuse,
        report: RebuildReport::default(),
    };
    let built = build(&mut top, &mut dependencies, &mut shading)?;
    top.finish()?;
    reuse.commit();
    let lua_bakes = lua.stats();
    for f in lua.files() {
        if !dependencies.contains(&f) {
            dependencies.push(f);
        }
    }
    Ok(Loaded {
        bake_seconds: shading.bake_seconds + lua_bakes.seconds,
        bake_lua_calls: lua_bakes.lua_calls,
        build_seconds: t1.elapsed().as_secs_f64(),
        load_seconds,
        dependencies,
        ..built
    })
}

fn film_settings(p: &mut Params) -> Result<FilmSettings> {
    let width = p.integer("width")? as u32;
    let height = p.integer("height")? as u32;
    let spp = p.integer("spp")? as u32;
    let filter_name = p.choice("filter")?;
    let filter = Filter::from_name(&filter_name).unwrap_or(Filter::Box);
    let output = p.string_opt("output")?.map(PathBuf::from);
    Ok(FilmSettings {
        width,
        height,
        spp,
        filter,
        output,
    })
}

/// Materials by name, built lazily from the scene's `materials` table.
struct Materials<'a> {
    file: String,
    dir: PathBuf,
    table: BTreeMap<String, Value>,
    index: BTreeMap<String, u32>,
    list: Vec<BrdfRef>,
    names: Vec<String>,
    lua: Option<Arc<crate::params::lua_fn::LuaContext>>,
    sandbox: &'a Sandbox,
    reuse: &'a Reuse,
    report: RebuildReport,
}

impl Materials<'_> {
    /// Builds the material at `path` from its table, or reuses it when it did not change.
    fn build(&mut self, path: &str, v: Value) -> Result<BrdfRef> {
        let key = (!digest::needs_live_lua(&v))
            .then(|| digest::Digester::new(self.sandbox.lua()).value(&v))
            .flatten()
            .map(|d| {
                let dir = digest::of_bytes("dir", self.dir.to_string_lossy().as_bytes());
                digest::combine("material", &[d, dir])
            });
        let (file, dir, lua) = (&self.file, &self.dir, self.lua.clone());
        self.reuse.part(
            "material",
            key,
            path,
            self.lua.as_deref(),
            &mut self.report,
            || {
                let mut p = Params::from_value(file, path, v)?
                    .with_dir(dir)
                    .with_lua(lua);
                BRDFS.build(&mut p, None)
            },
        )
    }

    fn build_all(&mut self) -> Result<()> {
        for (name, v) in std::mem::take(&mut self.table) {
            let path = format!("materials.{name}");
            let b = self.build(&path, v)?;
            self.index.insert(name.clone(), self.list.len() as u32);
            self.list.push(b);
            self.names.push(name);
        }
        Ok(())
    }

    /// Resolves a `material` value found at key path `path`: a name, an inline table, or absent
    /// (a grey Lambert for ordinary shapes, black for emitters).
    fn resolve(&mut self, path: &str, v: Option<Value>, default_grey: bool) -> Result<u32> {
        let err = |msg: String| anyhow!("{}: {path}: {msg}", self.file);
        let v = match v {
            Some(v) => v,
            None if default_grey => Value::Table(BTreeMap::from([(
                "type".into(),
                Value::Str("lambert".into()),
            )])),
            None => return Ok(NONE),
        };
        match v {
            Value::Str(name) => self.index.get(&name).copied().ok_or_else(|| {
                let known: Vec<&str> = self.index.keys().map(String::as_str).collect();
                err(format!(
                    "undefined material {name:?}{}",
                    suggest(&name, &known)
                ))
            }),
            v @ Value::Table(_) => {
                let b = self.build(path, v)?;
                self.list.push(b);
                self.names.push(path.to_string());
                Ok(self.list.len() as u32 - 1)
            }
            v => Err(err(format!(
                "expected a material name or table, got {}",
                v.show()
            ))),
        }
    }
}

fn list_of(p: &mut Params, key: &str) -> Result<Vec<Value>> {
    match p.take(key) {
        None => Ok(vec![]),
        Some(Value::List(l)) => Ok(l),
        Some(Value::Table(t)) if t.is_empty() => Ok(vec![]),
        Some(v) => Err(p.error_at(key, &format!("expected a list, got {}", v.show()))),
    }
}

fn build(
    top: &mut Params,
    deps: &mut Vec<PathBuf>,
    shading: &mut shading::ShadingContext,
) -> Result<Loaded> {
    let reuse = shading.reuse;
    let file = top.file().to_string();
    let mut film_p = top.child_or_empty("film")?;
    let film = film_settings(&mut film_p)?;
    film_p.finish()?;
    let mut cam_p = top.child_or_empty("camera")?;
    let camera = Camera::from_params(&mut cam_p, film.width, film.height)?;
    cam_p.finish()?;
    let mut int_p = top.child_or_empty("integrator")?;
    let integrator = Integrator::from_params(&mut int_p)?;
    int_p.finish()?;

    let scene_dir = top.dir().to_path_buf();
    let mat_table = match top.take("materials") {
        None => BTreeMap::new(),
        Some(Value::Table(t)) => t,
        Some(Value::List(l)) if l.is_empty() => BTreeMap::new(),
        Some(v) => {
            return Err(top.error_at(
                "materials",
                &format!("expected a table of named materials, got {}", v.show()),
            ))
        }
    };
    let mut mats = Materials {
        file: file.clone(),
        dir: scene_dir.clone(),
        table: mat_table,
        index: BTreeMap::new(),
        list: vec![],
        names: vec![],
        lua: top.lua().cloned(),
        sandbox: shading.sandbox,
        reuse,
        report: RebuildReport::default(),
    };
    mats.build_all()?;

    let mut geo = GeometryBuilder::default();
    let mut shape_material = Vec::new();
    let mut shape_light = Vec::new();
    let mut shape_shading = Vec::new();
    let add_shape = |geo: &mut GeometryBuilder, s: ShapeDesc| match s {
        ShapeDesc::Sphere(s) => geo.add_sphere(s),
        ShapeDesc::Rect(r) => geo.add_rect(r),
        ShapeDesc::Mesh(m) => geo.add_mesh(m),
    };
    let mut report = RebuildReport::default();
    // The geometry's key: every shape's digest in order (None: some shape cannot be hashed).
    let mut geo_keys: Option<Vec<digest::Digest>> = Some(vec![]);
    let scene_dir_digest = digest::of_bytes("dir", scene_dir.to_string_lossy().as_bytes());
    for (i, v) in list_of(top, "shapes")?.into_iter().enumerate() {
        let path = format!("shapes[{}]", i + 1);
        let shape_key = match &v {
            Value::Table(m) => {
                let mut m = m.clone();
                for k in ["material", "tangent", "frame_map"] {
                    m.remove(k);
                }
                digest::Digester::new(shading.sandbox.lua()).value(&Value::Table(m))
            }
            _ => None,
        };
        let mut sp = Params::from_value(&file, &path, v)?
            .inherit(top)
            .declare(&shapes::ENTRY_KEYS);
        let mat = mats.resolve(&sp.key_path("material"), sp.take("material"), true)?;
        if let Some(Value::Str(f)) = sp.peek("file") {
            deps.push(scene_dir.join(f));
        }
        let sh = shading.read(&mut sp)?;
        let needs_tangents = sh.maps_frame() || mats.list[mat as usize].needs_frame();
        let key = shape_key.map(|k| {
            let t = digest::of_bytes("tangents", &[needs_tangents as u8]);
            digest::combine("shape", &[k, scene_dir_digest, t])
        });
        match (key, &mut geo_keys) {
            (Some(k), Some(keys)) => keys.push(k),
            _ => geo_keys = None,
        }
        if matches!(sp.peek("type"), Some(Value::Str(t)) if t == "mesh") {
            let lua = sp.lua().cloned();
            let mesh = reuse.part(
                "mesh",
                key,
                &path,
                lua.as_deref(),
                &mut report,
                || match SHAPES.build(&mut sp, None)? {
                    ShapeDesc::Mesh(mut m) => {
                        if needs_tangents {
                            m.compute_tangents();
                        }
                        Ok(Arc::new(MeshBvh::build(m, AccelKind::CwBvh)))
                    }
                    _ => Err(anyhow!("{file}: {path}: expected a mesh")),
                },
            )?;
            // The BVH over the shapes depends on the mesh itself (its file may have changed):
            // a stored geometry holds its meshes alive, so their addresses stay unique.
            if let Some(keys) = &mut geo_keys {
                let at = (Arc::as_ptr(&mesh) as usize).to_le_bytes();
                keys.push(digest::of_bytes("mesh at", &at));
            }
            geo.add_mesh_bvh(mesh);
        } else {
            add_shape(&mut geo, SHAPES.build(&mut sp, None)?);
        }
        shape_material.push(mat);
        shape_light.push(NONE);
        shape_shading.push(sh);
    }

    let mut lights = Vec::new();
    let mut environment = None;
    for (i, v) in list_of(top, "lights")?.into_iter().enumerate() {
        let path = format!("lights[{}]", i + 1);
        let light_key = digest::Digester::new(shading.sandbox.lua()).value(&v);
        match (light_key, &mut geo_keys) {
            (Some(k), Some(keys)) => keys.push(digest::combine("light", &[k])),
            _ => geo_keys = None,
        }
        let mut lp = Params::from_value(&file, &path, v)?.with_dir(&scene_dir);
        let light = LIGHTS.build(&mut lp, None)?;
        let index = lights.len() as u32;
        lights.push(match light {
            LightDesc::Point {
                position,
                intensity,
            } => Light::Point {
                position,
                intensity,
            },
            LightDesc::Constant { radiance } => {
                if environment.is_some() {
                    return Err(
                        lp.error_at("type", "only one constant environment light is supported")
                    );
                }
                environment = Some(index);
                Light::Constant { radiance }
            }
            LightDesc::Area {
                shape,
                material,
                radiance,
            } => {
                let mat = match material {
                    None => NONE,
                    Some((mpath, v)) => mats.resolve(&mpath, Some(v), false)?,
                };
                let id = add_shape(&mut geo, *shape);
                shape_material.push(mat);
                shape_light.push(index);
                shape_shading.push(ShapeShading::default());
                Light::Area {
                    shape: id,
                    radiance,
                }
            }
        });
    }
    let geo_key = geo_keys.map(|k| digest::combine("geometry", &k));
    let geometry = reuse.part("bvh", geo_key, "shapes", None, &mut report, || {
        Ok(Arc::new(geo.build()))
    })?;
    report.rebuilt.append(&mut mats.report.rebuilt);
    report.rebuilt.append(&mut shading.report.rebuilt);
    for r in [&mats.report, &shading.report] {
        for (k, n) in &r.reused {
            *report.reused.entry(k).or_default() += n;
        }
    }
    let light_estimators = crate::light::select::Estimator::for_lights(&lights, &geometry);
    let scene = Scene {
        light_estimators,
        geometry,
        shape_material,
        shape_light,
        shape_shading,
        materials: mats.list,
        material_names: mats.names,
        lights,
        environment,
    };
    Ok(Loaded {
        scene,
        camera,
        integrator,
        film,
        dependencies: vec![],
        load_seconds: 0.0,
        build_seconds: 0.0,
        bake_seconds: 0.0,
        bake_lua_calls: 0,
        rebuild: report,
    })
}
