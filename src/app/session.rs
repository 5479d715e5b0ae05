//! A session: what loads share (the reuse store, through which a reload rebuilds only what
//! changed) and what each load reports about itself ([`LoadInfo`]: its timings, its Kirchhoff
//! table counts, what it rebuilt). A `lustre watch` worker keeps one session for all reloads,
//! a batch worker one for all its jobs; `lustre render` makes a fresh one.
//!
//! The table counters are still process-wide in [`crate::kirchhoff::cache`]; a session turns
//! them into per-load counts by reading them around its own load (one load runs at a time in a
//! session's process), so callers never see the process totals.

use crate::load::reuse::Reuse;
use crate::load::{BakeMode, LoadOptions, Loaded};
use anyhow::Result;
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};
use std::time::Instant;

/// Kirchhoff tables of one load.
#[derive(Clone, Copy, Debug, Default, Serialize, Deserialize, PartialEq)]
pub struct TableCounts {
    /// Tables computed (not in the cache, or rejected).
    pub computed: u64,
    /// Tables found in the cache (memory or disk).
    pub reused: u64,
    /// Of `reused`, those found in this process's memory.
    pub memory: u64,
    /// Cache entries found but rejected (corrupt or stale) and rebuilt.
    pub rejected: u64,
    /// Seconds spent tabulating.
    pub seconds: f64,
}

/// The film as a load left it.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct FilmInfo {
    /// Width in pixels.
    pub width: u32,
    /// Height in pixels.
    pub height: u32,
    /// Samples per pixel the scene asks for.
    pub spp: u32,
    /// The scene's `film.output`, if it names one.
    pub output: Option<PathBuf>,
}

/// What one load did: timings, tables, the parts it rebuilt and reused, the files it read.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct LoadInfo {
    /// Wall time of the whole load.
    pub seconds: f64,
    /// Seconds running Lua and converting its result.
    pub script_seconds: f64,
    /// Seconds building (BVH, materials, baked maps).
    pub build_seconds: f64,
    /// Seconds of the build spent baking maps.
    pub bake_seconds: f64,
    /// Lua calls made while baking maps.
    pub bake_lua_calls: u64,
    /// Kirchhoff tables of this load.
    pub tables: TableCounts,
    /// What it rebuilt and reused (`{rebuilt: [{kind, path, seconds}], reused: {kind: n}}`).
    pub rebuild: serde_json::Value,
    /// The same for people: `rebuilt: map shapes[1].frame_map 41.0 ms; reused: 1 bvh`.
    pub rebuild_line: String,
    /// Every file the scene depends on.
    pub dependencies: Vec<PathBuf>,
    /// The film.
    pub film: FilmInfo,
    /// Warnings about the scene (a light that reaches no shape).
    #[serde(default)]
    pub warnings: Vec<String>,
    /// The scene's own parameters (`lustre.params`) and the values used, by name (as Lua).
    #[serde(default)]
    pub scene_params: std::collections::BTreeMap<String, String>,
    /// The `microgeometry` tiles traced, and where their light went.
    #[serde(default)]
    pub tiles: Vec<crate::load::micro::TileReport>,
    /// Its ranged numbers and colours, for the preview's sliders.
    #[serde(default)]
    pub sliders: Vec<crate::load::sliders::Slider>,
    /// The maps this load baked coarsely (a watch's first look; none in a full load).
    #[serde(default)]
    pub coarse: Vec<crate::params::lua_fn::CoarseBake>,
}

impl LoadInfo {
    /// One line for people: `loaded in 12 ms (script …, build …; tables: …; maps: …)`.
    pub fn line(&self) -> String {
        format!(
            "loaded in {:.0} ms (script {:.0} ms, build {:.0} ms; tables: {} computed in {:.2} s, {} reused; maps: {} Lua calls baked in {:.0} ms)",
            self.seconds * 1e3,
            self.script_seconds * 1e3,
            self.build_seconds * 1e3,
            self.tables.computed,
            self.tables.seconds,
            self.tables.reused,
            self.bake_lua_calls,
            self.bake_seconds * 1e3,
        )
    }

    /// What was built and reused, by kind, for manifests: `{"built": {kind: n}, "reused": …}`.
    pub fn parts_json(&self) -> serde_json::Value {
        let mut built = serde_json::Map::new();
        for p in self.rebuild["rebuilt"].as_array().into_iter().flatten() {
            let kind = p["kind"].as_str().unwrap_or("").to_string();
            let n = built.entry(kind).or_insert(serde_json::json!(0));
            *n = serde_json::json!(n.as_u64().unwrap_or(0) + 1);
        }
        serde_json::json!({ "built": built, "reused": self.rebuild["reused"] })
    }
}

/// Loads that share built parts.
#[derive(Default)]
pub struct Session {
    reuse: Reuse,
}

impl Session {
    /// A session with nothing built yet.
    pub fn new() -> Session {
        Session::default()
    }

    /// Loads `scene`, reusing what earlier loads of this session built; returns the scene and
    /// what this load did.
    pub fn load(&self, scene: &Path, opts: &LoadOptions) -> Result<(Loaded, LoadInfo)> {
        self.load_mode(scene, opts, &BakeMode::default())
    }

    /// [`Session::load`], baking as `mode` says (a watch's coarse first look).
    pub fn load_mode(
        &self,
        scene: &Path,
        opts: &LoadOptions,
        mode: &BakeMode,
    ) -> Result<(Loaded, LoadInfo)> {
        let t0 = Instant::now();
        let loaded = crate::load::load_mode(scene, opts, &self.reuse, mode)?;
        let c = loaded.tables;
        let info = LoadInfo {
            seconds: t0.elapsed().as_secs_f64(),
            script_seconds: loaded.load_seconds,
            build_seconds: loaded.build_seconds,
            bake_seconds: loaded.bake_seconds,
            bake_lua_calls: loaded.bake_lua_calls,
            tables: TableCounts {
                computed: c.misses,
                reused: c.hits,
                memory: c.memory_hits,
                rejected: c.rejected,
                seconds: c.seconds,
            },
            rebuild: serde_json::to_value(&loaded.rebuild).unwrap_or_default(),
            rebuild_line: loaded.rebuild.line(),
            dependencies: loaded.dependencies.clone(),
            film: FilmInfo {
                width: loaded.film.width,
                height: loaded.film.height,
                spp: loaded.film.spp,
                output: loaded.film.output.clone(),
            },
            warnings: loaded.warnings.clone(),
            scene_params: loaded
                .scene_params
                .iter()
                .map(|d| (d.name.clone(), d.value.clone()))
                .collect(),
            sliders: loaded.sliders.clone(),
            tiles: loaded.tiles.clone(),
            coarse: loaded.coarse.clone(),
        };
        Ok((loaded, info))
    }
}
