//! The one place a batch loads scenes: [`Loader::load`]. Every job goes through it, so a
//! build cache (`scene::Reuse`, content-hashed BVHs and baked maps) plugs in here.
//!
//! What it shares today, within one run:
//! - Kirchhoff tables, through the process-wide cache of [`crate::kirchhoff::cache`] (memory,
//!   then disk): jobs that use the same table tabulate it once.
//! - Whole builds across *camera variants*: jobs with the same scene and the same overrides
//!   except `camera.*` render one built scene (BVH, baked maps, tables) through their own camera. The camera is made by
//!   running the scene script again (cheap: no build) with the job's overrides and reading its
//!   `camera` table the way [`crate::scene::load`] does, so the image is bit-identical to a
//!   full load (tested). The last [`KEEP`] builds are kept.

use crate::camera::Camera;
use crate::scene::params::Params;
use crate::scene::value::Value;
use crate::scene::{overrides, LoadOptions, Loaded};
use crate::script::{Sandbox, SandboxOptions};
use anyhow::{anyhow, Result};
use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::time::Duration;

/// How many distinct builds the loader keeps for reuse.
pub const KEEP: usize = 2;

/// A scene ready to render for one job: a build (maybe shared with other jobs) and the job's
/// own camera.
pub struct Prepared {
    /// The built scene, its film settings and its dependencies.
    pub loaded: Arc<Loaded>,
    /// This job's camera.
    pub camera: Camera,
    /// True when the build was reused from an earlier job of the run.
    pub reused: bool,
}

/// Loads scenes for a batch, reusing builds across camera variants.
pub struct Loader {
    time_limit: Duration,
    recent: Vec<(String, Arc<Loaded>)>,
}

/// True for overrides the build does not read: `camera` and everything under it.
fn is_variant(o: &str) -> bool {
    let path = o.split_once('=').map_or(o, |(p, _)| p).trim();
    let under = |root: &str| {
        path == root
            || path
                .strip_prefix(root)
                .is_some_and(|r| r.starts_with('.') || r.starts_with('['))
    };
    under("camera")
}

impl Loader {
    /// A loader whose scene scripts get `time_limit` each.
    pub fn new(time_limit: Duration) -> Loader {
        Loader {
            time_limit,
            recent: Vec::new(),
        }
    }

    /// Loads `scene` with `overrides` (`key.path=value`, applied in order): reuses a kept
    /// build when only camera-side overrides differ, else runs [`crate::scene::load`].
    pub fn load(&mut self, scene: &Path, overrides: &[String]) -> Result<Prepared> {
        let key = build_key(scene, overrides);
        if let Some(i) = self.recent.iter().position(|(k, _)| *k == key) {
            let entry = self.recent.remove(i);
            let loaded = entry.1.clone();
            self.recent.push(entry);
            let camera = self.camera_for(scene, overrides, &loaded)?;
            return Ok(Prepared {
                loaded,
                camera,
                reused: true,
            });
        }
        let opts = LoadOptions {
            overrides: overrides.to_vec(),
            time_limit: self.time_limit,
        };
        let loaded = Arc::new(crate::scene::load(scene, &opts)?);
        self.recent.push((key, loaded.clone()));
        if self.recent.len() > KEEP {
            self.recent.remove(0);
        }
        Ok(Prepared {
            camera: loaded.camera.clone(),
            loaded,
            reused: false,
        })
    }

    /// The camera of a variant of `base`: the scene script run again, the camera overrides
    /// applied, its `camera` table read for `base`'s film size.
    fn camera_for(&self, scene: &Path, overrides: &[String], base: &Loaded) -> Result<Camera> {
        let file = scene.display().to_string();
        let mut sopts = SandboxOptions::for_scene(scene);
        sopts.time_limit = self.time_limit;
        let sandbox = Sandbox::new(sopts)?;
        let ret = sandbox.run_file(scene)?;
        let mut root = match Value::from_lua(ret, "").map_err(|e| anyhow!("{file}: {e}"))? {
            Some(Value::Table(t)) => t,
            _ => return Err(anyhow!("{file}: the scene must return a table")),
        };
        for o in overrides.iter().filter(|o| is_variant(o)) {
            overrides::apply(&mut root, o, &sandbox).map_err(|e| anyhow!("--set {o}: {e}"))?;
        }
        let table = root
            .remove("camera")
            .unwrap_or(Value::Table(Default::default()));
        let mut p = Params::from_value(&file, "camera", table)?;
        let camera = Camera::from_params(&mut p, base.film.width, base.film.height)?;
        p.finish()?;
        Ok(camera)
    }
}

/// What identifies a build: the scene file and the overrides the build reads, in order.
fn build_key(scene: &Path, overrides: &[String]) -> String {
    let canon: PathBuf = std::fs::canonicalize(scene).unwrap_or_else(|_| scene.to_path_buf());
    let mut key = canon.display().to_string();
    for o in overrides.iter().filter(|o| !is_variant(o)) {
        key.push('\n');
        key.push_str(o);
    }
    key
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn camera_overrides_are_variants() {
        for o in ["camera.origin={0,1,2}", "camera=nil", "camera[1]=2"] {
            assert!(is_variant(o), "{o}");
        }
        for o in [
            "cameras.x=1",
            "film.spp=4",
            "materials.camera.x=1",
            "film=x",
        ] {
            assert!(!is_variant(o), "{o}");
        }
        let a = build_key(
            Path::new("s.lua"),
            &["camera.fov=30".into(), "x.y=1".into()],
        );
        let b = build_key(
            Path::new("s.lua"),
            &["x.y=1".into(), "camera.fov=50".into()],
        );
        assert_eq!(a, b);
        assert_ne!(a, build_key(Path::new("s.lua"), &["x.y=2".into()]));
    }
}
