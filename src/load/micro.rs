//! Building the tiles of `microgeometry` materials: a tile is a small scene (its materials and
//! shapes, built by the same steps as a scene's), traced by [`crate::micro`] into a table that is
//! cached by the tile's content and the settings.

use super::build::{self, Lights, Shapes};
use super::digest::{self, Digester};
use super::reuse::{RebuildReport, Reuse};
use super::shading::ShadingContext;
use crate::brdf::microgeometry::{TileHook, TileSettings, TileTables, TileTabulator, TILE};
use crate::brdf::sheet::Side;
use crate::kirchhoff::cache::{Key, TableCache};
use crate::kirchhoff::table::Table;
use crate::math::Vec2;
use crate::micro::tile::Tile;
use crate::params::lua_fn::LuaContext;
use crate::params::{Params, Value};
use anyhow::{anyhow, Result};
use std::cell::RefCell;
use std::collections::BTreeSet;
use std::path::{Path, PathBuf};
use std::sync::{Arc, Mutex};

/// Where the light of one tabulated tile went (shares of the incident power, averaged over the
/// table's incident directions), for `--stats` and the load's warnings.
#[derive(Clone, Debug, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct TileReport {
    /// The material's key path (`materials.cloth`).
    pub path: String,
    /// Left above: the reflection table.
    pub reflected: f64,
    /// Left below (lost unless kept as transmission).
    pub transmitted: f64,
    /// Absorbed by the tile's materials.
    pub absorbed: f64,
    /// Still carried by paths cut at `max_depth`.
    pub too_deep: f64,
    /// Still carried by paths lost running along the surface.
    pub gave_up: f64,
    /// Paths traced.
    pub paths: u64,
    /// Rays traced.
    pub rays: u64,
    /// Seconds spent tracing and tabulating.
    pub seconds: f64,
    /// Whether the light passing through is kept as transmission tables.
    #[serde(default)]
    pub kept_transmission: bool,
}

/// The tiles tabulated by a session since the last load took them.
#[derive(Default)]
pub struct TileReports(pub Mutex<Vec<TileReport>>);

impl TileReport {
    /// A warning when a noticeable share of the light was lost (below, or cut off).
    pub fn warning(&self, file: &str) -> Option<String> {
        let cut = self.too_deep + self.gave_up;
        if self.transmitted > 0.01 && !self.kept_transmission {
            Some(format!(
                "{file}: {}: {:.1}% of the light passes through the tile and is lost (close the tile with a floor, or keep it as transmission)",
                self.path,
                100.0 * self.transmitted
            ))
        } else if cut > 0.01 {
            Some(format!(
                "{file}: {}: {:.1}% of the light is still bouncing at max_depth (raise max_depth)",
                self.path,
                100.0 * cut
            ))
        } else {
            None
        }
    }
}

/// The loader's [`TileTabulator`].
struct Loader;

/// Installs the loader's tile tabulator in `lua`'s session (once).
pub fn install(lua: &LuaContext) {
    let hook = lua.shared.resource::<TileHook>();
    let _ = hook.0.set(Arc::new(Loader));
}

impl TileTabulator for Loader {
    fn tabulate(
        &self,
        parent: &Params,
        tile: Value,
        settings: &TileSettings,
    ) -> Result<TileTables> {
        let path = parent.key_path("tile");
        let file = parent.file().to_string();
        let lua = parent
            .lua()
            .cloned()
            .ok_or_else(|| anyhow!("{file}: {path}: a tile needs a scene loaded by Lustre"))?;
        // The key, found before building anything (a warm load builds no tile): the tile's
        // content (Lua functions included), the files it names, the folder it is read from,
        // and the settings.
        let value_digest = Digester::new(lua.sandbox.lua()).value(&tile);
        let mut files = Vec::new();
        for d in named_files(&tile, parent.dir()) {
            files.push(digest::of_bytes(
                "file",
                &std::fs::read(&d).unwrap_or_default(),
            ));
            lua.record_file(&d);
        }
        let dir = digest::of_bytes("dir", parent.dir().to_string_lossy().as_bytes());
        let key = value_digest.map(|v| {
            let mut parts = vec![v, dir];
            parts.extend(files);
            hex(&digest::combine("tile", &parts))
        });
        let parts: &[&str] = if settings.transmission {
            &[
                "front.reflection",
                "front.transmission",
                "back.reflection",
                "back.transmission",
            ]
        } else {
            &["reflection"]
        };
        // Every part comes from one tabulation, run at the first part the cache misses.
        let built: RefCell<Option<Vec<Option<Table>>>> = RefCell::new(None);
        let tabulate = || -> Result<Vec<Option<Table>>> {
            let t0 = std::time::Instant::now();
            let tile = build_tile(parent, tile.clone(), &lua)?;
            let out = crate::micro::tabulate(&tile, settings);
            let b = out.balance;
            let report = TileReport {
                path: path.clone(),
                reflected: b.reflected,
                transmitted: b.transmitted,
                absorbed: b.absorbed,
                too_deep: b.too_deep,
                gave_up: b.gave_up,
                paths: b.paths,
                rays: b.rays,
                seconds: t0.elapsed().as_secs_f64(),
                kept_transmission: settings.transmission,
            };
            let reports = lua.shared.resource::<TileReports>();
            let mut r = reports.0.lock().unwrap_or_else(|e| e.into_inner());
            r.push(report);
            let mut tables = vec![Some(out.tables.reflection), out.tables.transmission];
            if let Some(back) = out.back {
                tables.extend([Some(back.reflection), back.transmission]);
            }
            Ok(tables)
        };
        let cache = lua.shared.resource::<TableCache>();
        let mut tables = Vec::new();
        for (i, part) in parts.iter().enumerate() {
            let take = || -> Result<Table> {
                let mut b = built.borrow_mut();
                if b.is_none() {
                    *b = Some(tabulate()?);
                }
                let t = b.as_mut().and_then(|v| v.get_mut(i)).and_then(Option::take);
                t.ok_or_else(|| anyhow!("{file}: {path}: the tabulation made no {part} table"))
            };
            tables.push(match &key {
                Some(k) => {
                    let k = Key::new()
                        .text("microgeometry", "1")
                        .text("tile", k)
                        .text("settings", &format!("{settings:?}"))
                        .text("part", part)
                        .finish();
                    cache.get_or_try_build(&k, take)?
                }
                None => Arc::new(take()?),
            });
        }
        Ok(match tables.as_slice() {
            [r] => TileTables::Reflection(r.clone()),
            [fr, ft, br, bt] => TileTables::Sheet {
                front: Side {
                    reflection: fr.clone(),
                    transmission: ft.clone(),
                },
                back: Side {
                    reflection: br.clone(),
                    transmission: bt.clone(),
                },
            },
            _ => unreachable!("one or four parts"),
        })
    }
}

/// Builds the tile's scene (its materials, shapes and acceleration structure).
fn build_tile(parent: &Params, tile: Value, lua: &Arc<LuaContext>) -> Result<Tile> {
    let path = parent.key_path("tile");
    let file = parent.file().to_string();
    let sandbox = lua.sandbox.clone();
    let reuse = Reuse::new();
    let mut shading = ShadingContext {
        sandbox: &sandbox,
        lua: lua.clone(),
        bake_seconds: 0.0,
        reuse: &reuse,
        report: RebuildReport::default(),
    };
    let mut bag = Params::from_value(&file, &path, tile)?
        .inherit(parent)
        .declare(TILE.params);
    let size = bag.numbers("size")?.unwrap_or_default();
    let size = Vec2::new(size[0] as f32, size[1] as f32);
    if bag.peek("shapes").is_none() {
        return Err(bag.missing("shapes"));
    }
    let mut mats = build::materials(&mut bag, &shading)?;
    let mut shapes = Shapes::default();
    let mut report = RebuildReport::default();
    let mut deps = vec![];
    build::add_shapes(
        &mut bag,
        &mut deps,
        &mut shading,
        &mut mats,
        &mut shapes,
        &mut report,
    )?;
    bag.finish()?;
    for d in &deps {
        lua.record_file(d);
    }
    let scene = build::assemble(&mut shading, mats, shapes, Lights::default(), &mut report)?;
    Tile::new(scene, size).map_err(|e| anyhow!("{file}: {path}: {e}"))
}

/// The files a tile's value names: every string that is the path of a file, relative to `dir`
/// (a superset of what building reads: meshes, images, drafts), in a stable order.
fn named_files(value: &Value, dir: &Path) -> Vec<PathBuf> {
    fn walk(v: &Value, dir: &Path, out: &mut BTreeSet<PathBuf>) {
        match v {
            Value::Str(s) if !s.is_empty() && s.len() < 4096 => {
                let p = dir.join(s);
                if p.is_file() {
                    out.insert(p);
                }
            }
            Value::List(items) => items.iter().for_each(|i| walk(i, dir, out)),
            Value::Table(t) => t.values().for_each(|i| walk(i, dir, out)),
            _ => {}
        }
    }
    let mut out = BTreeSet::new();
    walk(value, dir, &mut out);
    out.into_iter().collect()
}

fn hex(d: &[u8]) -> String {
    d.iter().map(|b| format!("{b:02x}")).collect()
}
