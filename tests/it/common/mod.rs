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
pub mod stress_shapes;

/// Asserts that the EXR `out` equals a fresh `lustre render` of `scene` (written beside `out` as
/// `fresh.exr`), up to float summation order.
pub fn assert_fresh_render(scene: &Path, out: &Path) {
    let fresh = out.with_file_name("fresh.exr");
    let r = std::process::Command::new(env!("CARGO_BIN_EXE_lustre"))
        .args([
            "render",
            scene.to_str().unwrap(),
            "-o",
            fresh.to_str().unwrap(),
            "--quiet",
        ])
        .output()
        .unwrap();
    assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    assert_same_image(out, &fresh);
}

/// Asserts that two EXR images are equal up to float summation order (relative 1e-5).
pub fn assert_same_image(a: &Path, b: &Path) {
    let a = lustre::film::output::read(a).unwrap();
    let b = lustre::film::output::read(b).unwrap();
    assert_eq!((a.width, a.height), (b.width, b.height));
    for (p, q) in a.pixels.iter().zip(&b.pixels) {
        assert!(
            (*p - *q).abs().max_element() <= 1e-5 * q.max_element().max(1.0),
            "{p} vs {q}"
        );
    }
}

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
