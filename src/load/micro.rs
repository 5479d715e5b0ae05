//! Building the tiles of `microgeometry` materials: a tile is a small scene (its materials and
//! shapes, built by the same steps as a scene's), traced by [`crate::micro`] into a table that is
//! cached by the tile's content and the settings.

use super::build::{self, Lights, Shapes};
use super::digest::{self, Digester};
use super::reuse::{RebuildReport, Reuse};
use super::shading::ShadingContext;
use crate::brdf::microgeometry::{TileHook, TileSettings, TileTabulator, TILE};
use crate::kirchhoff::cache::{Key, TableCache};
use crate::kirchhoff::table::Table;
use crate::math::Vec2;
use crate::micro::tile::Tile;
use crate::params::lua_fn::LuaContext;
use crate::params::{Params, Value};
use anyhow::{anyhow, Result};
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
}

/// The tiles tabulated by a session since the last load took them.
#[derive(Default)]
pub struct TileReports(pub Mutex<Vec<TileReport>>);

impl TileReport {
    /// A warning when a noticeable share of the light was lost (below, or cut off).
    pub fn warning(&self, file: &str) -> Option<String> {
        let cut = self.too_deep + self.gave_up;
        if self.transmitted > 0.01 {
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
    ) -> Result<Arc<Table>> {
        let path = parent.key_path("tile");
        let file = parent.file().to_string();
        let lua = parent
            .lua()
            .cloned()
            .ok_or_else(|| anyhow!("{file}: {path}: a tile needs a scene loaded by Lustre"))?;
        let sandbox = lua.sandbox.clone();
        let value_digest = Digester::new(sandbox.lua()).value(&tile);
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
        let scene = build::assemble(&mut shading, mats, shapes, Lights::default(), &mut report)?;
        let tile = Tile::new(scene, size).map_err(|e| anyhow!("{file}: {path}: {e}"))?;
        // The key: the tile's content (Lua functions included), the files it reads, the
        // folder it is read from, and the settings.
        let mut files = Vec::new();
        for d in &deps {
            lua.record_file(d);
            files.push(digest::of_bytes(
                "file",
                &std::fs::read(d).unwrap_or_default(),
            ));
        }
        let dir = digest::of_bytes("dir", parent.dir().to_string_lossy().as_bytes());
        let key = value_digest.map(|v| {
            let mut parts = vec![v, dir];
            parts.extend(files);
            let d = digest::combine("tile", &parts);
            Key::new()
                .text("microgeometry", "1")
                .text("tile", &hex(&d))
                .text("settings", &format!("{settings:?}"))
                .finish()
        });
        let run = || {
            let t0 = std::time::Instant::now();
            let out = crate::micro::tabulate(&tile, settings);
            let reports = lua.shared.resource::<TileReports>();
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
            };
            reports
                .0
                .lock()
                .unwrap_or_else(|e| e.into_inner())
                .push(report);
            out.tables.reflection
        };
        Ok(match key {
            Some(k) => lua.shared.resource::<TableCache>().get_or_build(&k, run),
            None => Arc::new(run()),
        })
    }
}

fn hex(d: &[u8]) -> String {
    d.iter().map(|b| format!("{b:02x}")).collect()
}
