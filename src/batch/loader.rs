//! The one place a batch loads scenes: [`Loader::load`]. Every job goes through it, with one
//! [`Reuse`] store for the whole run, so jobs share what they have in common:
//!
//! - built parts (meshes with their BVHs, baked frame and color maps, materials with their
//!   Kirchhoff tables, the top-level BVH) are kept by content hash ([`crate::load::reuse`]):
//!   a camera sweep builds the scene once and each further job only re-runs the scene script
//!   (about a millisecond), a material sweep rebuilds only that material;
//! - Kirchhoff tables are also shared through the process-wide cache of
//!   [`crate::kirchhoff::cache`] (memory, then disk), across builds and across runs.
//!
//! Reuse never changes an image: a job's output is bit-identical to a fresh `lustre render` of
//! the same scene and overrides (tested).

use crate::load::reuse::{RebuildReport, Reuse};
use crate::load::{LoadOptions, Loaded};
use anyhow::Result;
use std::path::Path;
use std::time::Duration;

/// Loads the scenes of a batch, sharing built parts between jobs.
pub struct Loader {
    time_limit: Duration,
    reuse: Reuse,
}

impl Loader {
    /// A loader whose scene scripts get `time_limit` each.
    pub fn new(time_limit: Duration) -> Loader {
        Loader {
            time_limit,
            reuse: Reuse::new(),
        }
    }

    /// Loads `scene` with `overrides` (`key.path=value`, applied in order), reusing the parts
    /// earlier jobs built that this one shares.
    pub fn load(&mut self, scene: &Path, overrides: &[String]) -> Result<Loaded> {
        let opts = LoadOptions {
            overrides: overrides.to_vec(),
            time_limit: self.time_limit,
        };
        crate::load::load_with(scene, &opts, &self.reuse)
    }
}

/// What a load built and reused, for the manifest: `{"built": {kind: n}, "reused": {kind: n}}`.
pub fn rebuild_json(r: &RebuildReport) -> serde_json::Value {
    let mut built = serde_json::Map::new();
    for p in &r.rebuilt {
        let n = built.entry(p.kind).or_insert(serde_json::json!(0));
        *n = serde_json::json!(n.as_u64().unwrap_or(0) + 1);
    }
    serde_json::json!({ "built": built, "reused": r.reused })
}
