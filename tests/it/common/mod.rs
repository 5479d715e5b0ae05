//! Helpers shared by the integration tests.
#![allow(dead_code)]

use lustre::film::Image;
use lustre::load::{load, LoadOptions};
use lustre::render::{render, RenderOptions, RenderStats};
use std::path::Path;

/// Writes `text` as `name` into `dir` and returns the path.
pub fn write(dir: &Path, name: &str, text: &str) -> std::path::PathBuf {
    let p = dir.join(name);
    std::fs::write(&p, text).unwrap();
    p
}

/// Loads and renders a scene file with `threads` workers.
pub fn render_file(path: &Path, spp: u32, seed: u64, threads: usize) -> (Image, RenderStats) {
    let loaded = load(path, &LoadOptions::default()).unwrap_or_else(|e| panic!("{e:#}"));
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .unwrap();
    let opts = RenderOptions {
        spp,
        seed,
        filter: loaded.film.filter,
        progress: false,
    };
    pool.install(|| {
        render(
            &loaded.scene,
            &loaded.camera,
            &loaded.integrator,
            loaded.film.width,
            loaded.film.height,
            &opts,
        )
    })
}

pub mod stress;

/// Points `LUSTRE_CACHE` at one temporary folder for the whole test process (set once, before
/// any table is built), so tests never read or fill the user's cache and never race on the
/// variable.
pub fn private_cache() {
    static DIR: std::sync::OnceLock<tempfile::TempDir> = std::sync::OnceLock::new();
    DIR.get_or_init(|| {
        let d = tempfile::tempdir().unwrap();
        std::env::set_var("LUSTRE_CACHE", d.path());
        d
    });
}
