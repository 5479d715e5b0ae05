//! `microgeometry`: lighting models ray-traced from a periodic tile, checked against answers
//! that do not come from the tracer: Lambert for a flat Lambertian tile, energy conservation
//! for a closed white tile, an independent 2D trace of a mirror V-groove, reciprocity of what
//! the paths deposit, and the table's sampling.

use crate::common;
use common::write;
use lustre::brdf::check::{chi2_test, direction, Pcg32};
use lustre::integrator::Counters;
use lustre::load::{load, LoadOptions};
use lustre::math::sampler::Sampler;
use lustre::math::{Vec2, Vec3};
use lustre::micro::tile::Tile;
use lustre::micro::walk::{path, Exit};
use std::f32::consts::PI;

/// A scene whose material `m` is a microgeometry tile (`settings` and the tile's fields).
fn material_scene(settings: &str, tile: &str) -> String {
    format!(
        "return {{ materials = {{ m = {{ type = \"microgeometry\", {settings}, tile = {{ {tile} }} }} }},
          shapes = {{ {{ type = \"sphere\", material = \"m\" }} }} }}"
    )
}

fn load_material(dir: &std::path::Path, text: &str) -> lustre::brdf::BrdfRef {
    let p = write(dir, "s.lua", text);
    let l = load(&p, &LoadOptions::default()).unwrap_or_else(|e| panic!("{e:#}"));
    l.scene.materials[0].clone()
}

const FLAT_WHITE: &str = r#"size = {1, 1},
  materials = { w = { type = "lambert", reflectance = {0.5, 0.25, 0.125} } },
  shapes = { { type = "rectangle", material = "w", to_world = { {scale = 0.5}, {translate = {0.5, 0.5, 0}} } } }"#;

#[test]
fn a_flat_lambertian_tile_reproduces_lambert() {
    common::private_cache();
    let dir = tempfile::tempdir().unwrap();
    let b = load_material(
        dir.path(),
        &material_scene(
            "incident = {6, 12}, lobe = 16, samples = 200000",
            FLAT_WHITE,
        ),
    );
    // Energy as the renderer sees it: ∫ f cos dωo, by the midpoint rule over the projected disk.
    for (th, ph) in [(0.0, 0.0), (30.0, 40.0), (60.0, 200.0), (80.0, 300.0)] {
        let a = albedo(&*b, direction(th, ph));
        assert!(
            (a.x / 0.5 - 1.0).abs() < 0.005 && (a.z / 0.125 - 1.0).abs() < 0.005,
            "albedo at θ = {th}°: {a}"
        );
    }
    // Values: f = ρ/π, averaged over outgoing directions within 0.5%, each within the noise.
    let mut rng = Pcg32::new(3, 4);
    let (mut sum, mut n, mut worst) = (0.0f64, 0, 0.0f32);
    for _ in 0..2000 {
        let (wi, wo) = (rng.hemisphere(), rng.hemisphere());
        if wi.z < 0.1 || wo.z < 0.1 {
            continue;
        }
        let f = b.eval(wi, wo, Vec2::ZERO).x * PI / 0.5;
        sum += f as f64;
        n += 1;
        worst = worst.max((f - 1.0).abs());
    }
    let m = sum / n as f64;
    assert!((m - 1.0).abs() < 0.005, "mean f·π/ρ = {m}");
    assert!(worst < 0.08, "worst f·π/ρ − 1 = {worst}");
}

/// ∫ f(wi, wo) cos θo dωo by the midpoint rule over the projected disk (200² points).
fn albedo(b: &dyn lustre::brdf::Brdf, wi: Vec3) -> Vec3 {
    let n = 200;
    let mut sum = Vec3::ZERO;
    for i in 0..n {
        for j in 0..n {
            let x = 2.0 * (i as f32 + 0.5) / n as f32 - 1.0;
            let y = 2.0 * (j as f32 + 0.5) / n as f32 - 1.0;
            let r2 = x * x + y * y;
            if r2 < 1.0 {
                let wo = Vec3::new(x, y, (1.0 - r2).sqrt());
                sum += b.eval(wi, wo, Vec2::ZERO);
            }
        }
    }
    sum * (4.0 / (n * n) as f32)
}

/// The tile of a scene's shapes (the scene is only a way to build them).
fn tile_of(dir: &std::path::Path, shapes: &str, size: Vec2) -> Tile {
    let p = write(
        dir,
        "t.lua",
        &format!("return {{ shapes = {{ {shapes} }} }}"),
    );
    let l = load(&p, &LoadOptions::default()).unwrap_or_else(|e| panic!("{e:#}"));
    Tile::new(l.scene, size).unwrap()
}

#[test]
fn a_closed_white_tile_reflects_everything() {
    // A floor under a close-packed layer of white spheres: every path eventually leaves above.
    let dir = tempfile::tempdir().unwrap();
    let white = r#"material = { type = "lambert", reflectance = 1 }"#;
    let shapes = format!(
        r#"{{ type = "rectangle", {white}, to_world = {{ {{scale = 0.5}}, {{translate = {{0.5, 0.5, 0}}}} }} }},
           {{ type = "sphere", center = {{0.5, 0.5, 0.5}}, radius = 0.5, {white} }},
           {{ type = "sphere", center = {{0, 0, 0.45}}, radius = 0.3, {white} }}"#
    );
    let tile = tile_of(dir.path(), &shapes, Vec2::new(1.0, 1.0));
    for th in [0.0f64, 45.0, 75.0] {
        let wi = direction(th, 30.0);
        let (mut out, mut lost, n) = (0.0f64, 0.0f64, 40000);
        let mut c = Counters::default();
        for i in 0..n {
            let mut s = Sampler::new(7, 0, 0, i);
            match path(&tile, wi, 4096, &mut s, &mut c) {
                Exit::Out { dir, power } if dir.z > 0.0 => out += power.x as f64,
                Exit::Out { .. } => lost += 1.0,
                Exit::TooDeep(p) | Exit::GaveUp(p) => lost += p.x as f64,
                Exit::Absorbed => {}
            }
        }
        let albedo = out / n as f64;
        assert!((albedo - 1.0).abs() < 0.01, "θ = {th}°: albedo {albedo}");
        assert!(lost / (n as f64) < 1e-3, "θ = {th}°: lost {lost}");
    }
}

/// Mirror V-groove (45° walls, period 2 along x, grooves along y) traced in 2D: the fraction of
/// light leaving with each number of bounces and its exit angle in the xz plane.
fn v_groove_2d(theta: f64, n: usize) -> Vec<(usize, i64, f64)> {
    // Walls: z = 1 − x on [0, 1] (normal (1, 1)/√2) and z = x − 1 on [1, 2] (normal (−1, 1)/√2).
    let s = std::f64::consts::FRAC_1_SQRT_2;
    let mut tally: Vec<(usize, i64, f64)> = Vec::new();
    for i in 0..n {
        let x0 = 2.0 * (i as f64 + 0.5) / n as f64;
        let (mut px, mut pz) = (x0 + 10.0 * theta.sin(), 1.0 + 10.0 * theta.cos());
        let (mut dx, mut dz) = (-theta.sin(), -theta.cos());
        let mut bounces = 0;
        loop {
            // Into the cell of the ray at z = 1 (the groove tops), then walls in that cell.
            if pz > 1.0 {
                let t = (pz - 1.0) / -dz;
                px += dx * t;
                pz = 1.0;
            }
            let cell = (px / 2.0).floor() * 2.0;
            let lx = px - cell;
            // Left wall: x + z = 1 ⇒ t = (1 − lx − pz)/(dx + dz); right wall: x − z = 1.
            let mut best: Option<(f64, f64, f64)> = None;
            for (a, nx, nz) in [(1.0, s, s), (-1.0, -s, s)] {
                // a = 1: lx + z = 1; a = −1: −lx + z = −1 ⇒ z − x = −1.
                let den = a * dx + dz;
                if den.abs() < 1e-12 {
                    continue;
                }
                let t = (if a > 0.0 { 1.0 } else { -1.0 } - a * lx - pz) / den;
                let hx = lx + dx * t;
                let on = if a > 0.0 {
                    (0.0..=1.0).contains(&hx)
                } else {
                    (1.0..=2.0).contains(&hx)
                };
                if t > 1e-9 && on && best.is_none_or(|b| t < b.0) {
                    best = Some((t, nx, nz));
                }
            }
            // Below the tops a cell is closed: no wall ahead means the light is leaving.
            let Some((t, nx, nz)) = best else {
                break;
            };
            px += dx * t;
            pz += dz * t;
            let d = dx * nx + dz * nz;
            dx -= 2.0 * d * nx;
            dz -= 2.0 * d * nz;
            bounces += 1;
            if bounces > 20 {
                break;
            }
        }
        let angle = dx.atan2(dz).to_degrees().round() as i64;
        match tally.iter_mut().find(|e| e.0 == bounces && e.1 == angle) {
            Some(e) => e.2 += 1.0 / n as f64,
            None => tally.push((bounces, angle, 1.0 / n as f64)),
        }
    }
    tally
}

#[test]
fn a_mirror_v_groove_sends_light_where_a_2d_trace_does() {
    let dir = tempfile::tempdir().unwrap();
    // The two walls as rectangles: each [−1, 1]² scaled to √2/2 × 1, tilted 45° about y.
    let wall = |angle: f64, x: f64| {
        format!(
            r#"{{ type = "rectangle", material = {{ type = "mirror" }}, to_world = {{ {{scale = {{0.70710678, 1, 1}}}}, {{rotate = {{0, 1, 0, {angle}}}}}, {{translate = {{{x}, 0.5, 0.5}}}} }} }}"#
        )
    };
    let shapes = format!("{}, {}", wall(45.0, 0.5), wall(-45.0, 1.5));
    let tile = tile_of(dir.path(), &shapes, Vec2::new(2.0, 1.0));
    for theta in [0.0f64, 20.0, 50.0] {
        let want = v_groove_2d(theta.to_radians(), 20000);
        let wi = direction(theta, 0.0);
        let n = 20000;
        let mut got: Vec<(usize, i64, f64)> = Vec::new();
        let mut c = Counters::default();
        for i in 0..n {
            let mut s = Sampler::new(11, 0, 0, i);
            let before = c.rays;
            if let Exit::Out { dir, power } = path(&tile, wi, 64, &mut s, &mut c) {
                assert!(
                    dir.y.abs() < 1e-4,
                    "the groove keeps light in the xz plane: {dir}"
                );
                assert!((power.x - 1.0).abs() < 1e-6, "a mirror keeps all the power");
                let bounces = (c.rays - before - 1) as usize;
                let angle = dir.x.atan2(dir.z).to_degrees().round() as i64;
                match got.iter_mut().find(|e| e.0 == bounces && e.1 == angle) {
                    Some(e) => e.2 += 1.0 / n as f64,
                    None => got.push((bounces, angle, 1.0 / n as f64)),
                }
            }
        }
        let total: f64 = got.iter().map(|e| e.2).sum();
        assert!((total - 1.0).abs() < 1e-3, "θ = {theta}°: {total} left");
        for w in &want {
            let g = got
                .iter()
                .find(|e| e.0 == w.0 && e.1 == w.1)
                .map_or(0.0, |e| e.2);
            assert!(
                (g - w.2).abs() < 0.01,
                "θ = {theta}°: {} bounces to {}°: 2D trace {}, tile {g}; all {got:?}",
                w.0,
                w.1,
                w.2
            );
        }
    }
}

#[test]
fn what_the_paths_deposit_is_reciprocal_and_the_sampling_follows_it() {
    // An asymmetric tile (a sphere off-centre over a tilted floor): nothing in the tracer knows
    // about reciprocity, so T(wi, s) ≈ T(wo, s) checks its weights.
    common::private_cache();
    let dir = tempfile::tempdir().unwrap();
    let tile = r#"size = {2, 2},
      materials = { w = { type = "lambert", reflectance = 0.7 },
                    g = { type = "microfacet", alpha_u = 0.3, alpha_v = 0.6 } },
      shapes = { { type = "rectangle", material = "w", to_world = { {rotate = {0, 1, 0, 10}}, {translate = {1, 1, 0}} } },
                 { type = "sphere", center = {0.7, 1.2, 0.3}, radius = 0.6, material = "g" } }"#;
    let b = load_material(
        dir.path(),
        &material_scene("incident = {8, 16}, lobe = 24, samples = 100000", tile),
    );
    let t = b.table().unwrap();
    let mut rng = Pcg32::new(5, 6);
    let (mut num, mut den) = (0.0f64, 0.0f64);
    for _ in 0..400 {
        let (wi, wo) = (rng.hemisphere(), rng.hemisphere());
        if wi.z < 0.3 || wo.z < 0.3 {
            continue;
        }
        let s = (wi.x + wo.x, wi.y + wo.y);
        let (a, c) = (t.lobe(wi, s).x as f64, t.lobe(wo, s).x as f64);
        num += (a - c).abs();
        den += (a + c) / 2.0;
    }
    let rel = num / den;
    assert!(rel < 0.06, "mean |T(wi, s) − T(wo, s)| / T = {rel}");
    for (th, ph) in [(20.0, 10.0), (60.0, 250.0)] {
        let r = chi2_test(&*b, direction(th, ph), 200_000, 9);
        assert!(r.passed(2), "χ² at θ = {th}°: {}", r.summary());
    }
    let _ = Vec3::ZERO;
}

#[test]
fn a_white_woven_tile_over_a_white_floor_reflects_everything() {
    // plugins/yarn_tile.lua's tubes (warp and weft crossing, a floor under the gaps): no light
    // leaks through the seams of the lattice or the tubes' joints.
    let dir = tempfile::tempdir().unwrap();
    let p = write(
        dir.path(),
        "t.lua",
        r#"local w = { type = "lambert", reflectance = 1 }
           local t = require("yarn_tile").woven { pattern = "twill", twist = 20, warp = w, weft = w, floor = w }
           assert(t.size[1] == 4 and t.size[2] == 4)
           return { materials = t.materials, shapes = t.shapes }"#,
    );
    let l = load(&p, &LoadOptions::default()).unwrap_or_else(|e| panic!("{e:#}"));
    let tile = Tile::new(l.scene, Vec2::new(4.0, 4.0)).unwrap();
    for th in [0.0f64, 60.0] {
        let wi = direction(th, 20.0);
        let (mut out, mut lost, n) = (0.0f64, 0.0f64, 20000);
        let mut c = Counters::default();
        for i in 0..n {
            let mut s = Sampler::new(3, 0, 0, i);
            match path(&tile, wi, 4096, &mut s, &mut c) {
                Exit::Out { dir, power } if dir.z > 0.0 => out += power.x as f64,
                Exit::Out { power, .. } | Exit::TooDeep(power) | Exit::GaveUp(power) => {
                    lost += power.x as f64
                }
                Exit::Absorbed => {}
            }
        }
        let (albedo, lost) = (out / n as f64, lost / n as f64);
        assert!((albedo - 1.0).abs() < 0.01, "θ = {th}°: albedo {albedo}");
        assert!(lost < 2e-3, "θ = {th}°: lost {lost}");
    }
}
