//! Building a scene from its validated top-level bag, in steps: the settings (film, camera,
//! integrator), the materials, the shapes, the lights, then the geometry and the runtime
//! [`Scene`]. Each step reuses what an earlier load built when its content digest matches.

use super::digest::{self, Digest};
use super::materials::Materials;
use super::reuse::{RebuildReport, Reuse};
use super::shading::ShadingContext;
use super::shapes::{ShapeDesc, ENTRY_KEYS, SHAPES};
use super::{FilmSettings, Loaded};
use crate::camera::Camera;
use crate::film::Filter;
use crate::geometry::bvh::{AccelKind, GeometryBuilder};
use crate::geometry::mesh_bvh::MeshBvh;
use crate::integrator::Integrator;
use crate::kirchhoff::cache::TableStats;
use crate::light::select::Estimator;
use crate::light::Light;
use crate::params::{Params, Value};
use crate::scene::shading::ShapeShading;
use crate::scene::{Scene, NONE};
use anyhow::{anyhow, Result};
use std::collections::BTreeMap;
use std::path::PathBuf;
use std::sync::Arc;

use super::lights::{LightDesc, LIGHTS};

/// The per-shape tables and the geometry under construction.
#[derive(Default)]
pub(super) struct Shapes {
    geo: GeometryBuilder,
    material: Vec<u32>,
    light: Vec<u32>,
    shading: Vec<ShapeShading>,
    /// The geometry's key: every shape's digest in order (`None`: some shape cannot be hashed).
    keys: Option<Vec<Digest>>,
}

impl Shapes {
    fn add(&mut self, s: ShapeDesc) -> u32 {
        s.add_to(&mut self.geo)
    }

    fn key(&mut self, k: Option<Digest>) {
        match (k, &mut self.keys) {
            (Some(k), Some(keys)) => keys.push(k),
            _ => self.keys = None,
        }
    }
}

/// The lights and the index of the constant environment.
#[derive(Default)]
pub(super) struct Lights {
    list: Vec<Light>,
    environment: Option<u32>,
}

/// Builds everything the scene's top-level bag describes; `deps` gathers files it reads.
pub(super) fn build(
    top: &mut Params,
    deps: &mut Vec<PathBuf>,
    shading: &mut ShadingContext,
) -> Result<Loaded> {
    let (film, camera, mut integrator) = settings(top)?;
    let mut mats = materials(top, shading)?;
    let mut shapes = Shapes {
        keys: Some(vec![]),
        ..Shapes::default()
    };
    let mut report = RebuildReport::default();
    add_shapes(top, deps, shading, &mut mats, &mut shapes, &mut report)?;
    let lights = add_lights(top, shading, &mut mats, &mut shapes)?;
    let mut scene = assemble(shading, mats, shapes, lights, &mut report)?;
    integrator.footprints = super::lod::attach(&mut scene, integrator.lod);
    let warnings = crate::light::reach::unreached(&scene.lights, &scene.geometry)
        .into_iter()
        .map(|i| {
            format!(
                "{}: lights[{}]: this {} light reaches no shape (none of {} rays it sends hits one: it faces away from everything or is aimed at nothing); check its to_world, position and target",
                top.file(),
                i + 1,
                scene.lights[i].kind(),
                crate::light::reach::rays_per_light(&scene.lights)
            )
        })
        .collect();
    Ok(Loaded {
        warnings,
        tiles: vec![],
        scene_params: vec![],
        sliders: vec![],
        coarse: vec![],
        scene,
        camera,
        integrator,
        film,
        dependencies: vec![],
        load_seconds: 0.0,
        build_seconds: 0.0,
        bake_seconds: 0.0,
        bake_lua_calls: 0,
        tables: TableStats::default(),
        exact: Default::default(),
        rebuild: report,
    })
}

/// The `film`, `camera` and `integrator` tables.
fn settings(top: &mut Params) -> Result<(FilmSettings, Camera, Integrator)> {
    let mut film_p = top.child_or_empty("film")?;
    let film = film_settings(&mut film_p)?;
    film_p.finish()?;
    let mut cam_p = top.child_or_empty("camera")?;
    let camera = Camera::from_params(&mut cam_p, film.width, film.height)?;
    cam_p.finish()?;
    let mut int_p = top.child_or_empty("integrator")?;
    let integrator = Integrator::from_params(&mut int_p)?;
    int_p.finish()?;
    Ok((film, camera, integrator))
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

/// The named materials of the `materials` table.
pub(super) fn materials<'a>(
    top: &mut Params,
    shading: &ShadingContext<'a>,
) -> Result<Materials<'a>> {
    let table = match top.take("materials") {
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
        prefix: top.key_path("materials"),
        file: top.file().to_string(),
        dir: top.dir().to_path_buf(),
        table,
        index: BTreeMap::new(),
        list: vec![],
        names: vec![],
        lua: top.lua().cloned(),
        sandbox: shading.sandbox,
        reuse: shading.reuse,
        report: RebuildReport::default(),
    };
    mats.build_all()?;
    Ok(mats)
}

fn list_of(p: &mut Params, key: &str) -> Result<Vec<Value>> {
    match p.take(key) {
        None => Ok(vec![]),
        Some(Value::List(l)) => Ok(l),
        Some(Value::Table(t)) if t.is_empty() => Ok(vec![]),
        Some(v) => Err(p.error_at(key, &format!("expected a list, got {}", v.show()))),
    }
}

/// The `shapes` list: each shape's material, shading settings and geometry (meshes with their
/// BVHs reused by digest).
pub(super) fn add_shapes(
    top: &mut Params,
    deps: &mut Vec<PathBuf>,
    shading: &mut ShadingContext,
    mats: &mut Materials,
    shapes: &mut Shapes,
    report: &mut RebuildReport,
) -> Result<()> {
    let file = top.file().to_string();
    let scene_dir = top.dir().to_path_buf();
    let scene_dir_digest = digest::of_bytes("dir", scene_dir.to_string_lossy().as_bytes());
    for (i, v) in list_of(top, "shapes")?.into_iter().enumerate() {
        let path = top.key_path(&format!("shapes[{}]", i + 1));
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
            .declare(&ENTRY_KEYS);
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
        shapes.key(key);
        if matches!(sp.peek("type"), Some(Value::Str(t)) if t == "mesh" || t == "tube") {
            let mesh = mesh(shading.reuse, &mut sp, key, &path, needs_tangents, report)?;
            // The BVH over the shapes depends on the mesh itself (its file may have changed
            // under the same table): keyed by the mesh's content.
            if let Some(keys) = &mut shapes.keys {
                keys.push(digest::combine("mesh", &[mesh.digest]));
            }
            shapes.geo.add_mesh_bvh(mesh);
        } else {
            let s = SHAPES.build(&mut sp, None)?;
            shapes.add(s);
        }
        shapes.material.push(mat);
        shapes.light.push(NONE);
        shapes.shading.push(sh);
    }
    Ok(())
}

/// A mesh shape (an OBJ file, inline data or a swept tube) with its BVH (and smooth tangents when its material or frame map needs them),
/// reused from an earlier load when its digest matches.
fn mesh(
    reuse: &Reuse,
    sp: &mut Params,
    key: Option<Digest>,
    path: &str,
    needs_tangents: bool,
    report: &mut RebuildReport,
) -> Result<Arc<MeshBvh>> {
    let lua = sp.lua().cloned();
    let file = sp.file().to_string();
    reuse.part("mesh", key, path, lua.as_deref(), report, || {
        match SHAPES.build(sp, None)? {
            ShapeDesc::Mesh(mut m) => {
                if needs_tangents {
                    m.compute_tangents();
                }
                Ok(Arc::new(MeshBvh::build(m, AccelKind::CwBvh)))
            }
            _ => Err(anyhow!("{file}: {path}: expected a mesh")),
        }
    })
}

/// The `lights` list; area lights add their shapes (with an optional material).
fn add_lights(
    top: &mut Params,
    shading: &ShadingContext,
    mats: &mut Materials,
    shapes: &mut Shapes,
) -> Result<Lights> {
    let file = top.file().to_string();
    let mut lights = Lights::default();
    for (i, v) in list_of(top, "lights")?.into_iter().enumerate() {
        let path = format!("lights[{}]", i + 1);
        let light_key = digest::Digester::new(shading.sandbox.lua()).value(&v);
        shapes.key(light_key.map(|k| digest::combine("light", &[k])));
        let mut lp = Params::from_value(&file, &path, v)?.inherit(top);
        let light = LIGHTS.build(&mut lp, None)?;
        let index = lights.list.len() as u32;
        let light = match light {
            LightDesc::Point {
                position,
                intensity,
            } => Light::Point {
                position,
                intensity,
            },
            LightDesc::Ready(light) => light,
            LightDesc::Constant { .. } | LightDesc::Envmap(_) => {
                if lights.environment.is_some() {
                    return Err(lp.error_at(
                        "type",
                        "only one environment light (constant or envmap) is supported",
                    ));
                }
                lights.environment = Some(index);
                match light {
                    LightDesc::Constant { radiance } => Light::Constant { radiance },
                    LightDesc::Envmap(map) => Light::Envmap(map),
                    _ => unreachable!("matched above"),
                }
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
                let id = shapes.add(*shape);
                shapes.material.push(mat);
                shapes.light.push(index);
                shapes.shading.push(ShapeShading::default());
                Light::Area {
                    shape: id,
                    radiance,
                }
            }
        };
        lights.list.push(light);
    }
    Ok(lights)
}

/// The geometry (its BVH reused when every shape's digest matches), the merged rebuild report
/// and the runtime scene.
pub(super) fn assemble(
    shading: &mut ShadingContext,
    mut mats: Materials,
    shapes: Shapes,
    lights: Lights,
    report: &mut RebuildReport,
) -> Result<Scene> {
    let geo_key = shapes.keys.map(|k| digest::combine("geometry", &k));
    let geo = shapes.geo;
    let geometry = shading
        .reuse
        .part("bvh", geo_key, "shapes", None, report, || {
            Ok(Arc::new(geo.build()))
        })?;
    report.rebuilt.append(&mut mats.report.rebuilt);
    report.rebuilt.append(&mut shading.report.rebuilt);
    for r in [&mats.report, &shading.report] {
        for (k, n) in &r.reused {
            *report.reused.entry(k).or_default() += n;
        }
    }
    let light_estimators = Estimator::for_lights(&lights.list, &geometry);
    let light_tree = crate::light::tree::LightTree::build(&lights.list, &geometry);
    Ok(Scene {
        light_estimators,
        light_tree,
        geometry,
        shape_material: shapes.material,
        shape_light: shapes.light,
        shape_shading: shapes.shading,
        material_caps: mats
            .list
            .iter()
            .map(|m| crate::brdf::Caps::of(&**m))
            .collect(),
        materials: mats.list,
        material_names: mats.names,
        lights: lights.list,
        environment: lights.environment,
    })
}
