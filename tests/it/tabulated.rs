//! The `tabulated` plugin: a Lua f(wi, wo) becomes a table that reproduces it (exactly for a
//! constant up to the 9-bit storage, to interpolation error for a smooth lobe), and bad Lua is a
//! clear load error.

use crate::common;
use common::write;
use lustre::brdf::check::direction;
use lustre::load::{load, LoadOptions};

fn scene(body: &str) -> String {
    format!(
        "return {{ materials = {{ m = {{ type = \"tabulated\", incident = {{8, 32}}, lobe = 16, {body} }} }}, shapes = {{ {{ type = \"sphere\", material = \"m\" }} }} }}"
    )
}

#[test]
fn a_lambertian_lua_model_tabulates_exactly() {
    let dir = tempfile::tempdir().unwrap();
    let path = write(
        dir.path(),
        "s.lua",
        &scene("fn = function(ax, ay, az, bx, by, bz) return 0.5 / math.pi, 0.25 / math.pi, 0.125 / math.pi end"),
    );
    let l = load(&path, &LoadOptions::default()).unwrap_or_else(|e| panic!("{e:#}"));
    let b = &l.scene.materials[0];
    for (a, c) in [((0.0, 0.0), (40.0, 10.0)), ((70.0, 200.0), (85.0, 300.0))] {
        let f = b.eval(direction(a.0, a.1), direction(c.0, c.1), Default::default());
        // Exact up to the storage: 9 significant bits of the largest channel.
        let q = 0.5 / std::f32::consts::PI / 512.0;
        assert!((f.x - 0.5 / std::f32::consts::PI).abs() <= q, "{f}");
        assert!((f.z - 0.125 / std::f32::consts::PI).abs() <= q, "{f}");
    }
    let albedo = b.albedo(Default::default());
    assert!(
        (albedo.x - 0.5).abs() < 0.015 && (albedo.y - 0.25).abs() < 0.008,
        "{albedo}"
    );
    assert!(b.needs_frame());
}

#[test]
fn a_smooth_anisotropic_lobe_is_reproduced_between_cells() {
    // f = (1 + 0.5 wi.x wo.x) / (2π): reciprocal, smooth, anisotropic; interpolation error is small.
    let dir = tempfile::tempdir().unwrap();
    let path = write(
        dir.path(),
        "s.lua",
        &scene("samples = 2, fn = function(ax, ay, az, bx, by, bz) return (1 + 0.5 * ax * bx) / (2 * math.pi) end"),
    );
    let l = load(&path, &LoadOptions::default()).unwrap_or_else(|e| panic!("{e:#}"));
    let b = &l.scene.materials[0];
    let mut worst = 0.0f32;
    let mut rng = lustre::brdf::check::Pcg32::new(1, 2);
    for _ in 0..500 {
        let (wi, wo) = (rng.hemisphere(), rng.hemisphere());
        if wi.z < 0.2 || wo.z < 0.2 {
            continue;
        }
        let want = (1.0 + 0.5 * wi.x * wo.x) / (2.0 * std::f32::consts::PI);
        let got = b.eval(wi, wo, Default::default()).x;
        worst = worst.max((got - want).abs() / want);
    }
    assert!(worst < 0.05, "worst relative interpolation error {worst}");
}

#[test]
fn bad_lua_models_are_load_errors() {
    let dir = tempfile::tempdir().unwrap();
    let path = write(dir.path(), "s.lua", &scene("fn = function() return -1 end"));
    let err = format!("{:#}", load(&path, &LoadOptions::default()).err().unwrap());
    assert!(
        err.contains("s.lua: materials.m.fn: at wi = (") && err.contains("finite, non-negative"),
        "{err}"
    );
    let path = write(dir.path(), "s.lua", &scene("fn = 3"));
    let err = format!("{:#}", load(&path, &LoadOptions::default()).err().unwrap());
    assert!(
        err.contains("materials.m.fn: the model f(wi, wo)") && err.contains("a Lua function("),
        "{err}"
    );
}
