//! The same scene scaled by 1e-3 … 1e4 renders the same image up to noise (issue 7 item 3): no
//! acne (black speckles on lit surfaces), no light leaks into a closed mesh, at any scale.
//!
//! Every position and size is scaled by S; radiance is scale-invariant, so with area and
//! environment lights only the exact image does not change. The tolerance comes from the noise
//! itself: two renders at S = 1 with different seeds give the independent-noise level, and a
//! scaled render (same seed as the reference) must be no further from the reference than that.

use crate::common;
use common::{render_file, write};
use lustre::film::Image;

const W_SPP: u32 = 16;

/// A box (12 triangles) with uvs, for the mesh shapes.
const CUBE_OBJ: &str =
    "v -1 -1 -1\nv 1 -1 -1\nv 1 1 -1\nv -1 1 -1\nv -1 -1 1\nv 1 -1 1\nv 1 1 1\nv -1 1 1\n\
vt 0 0\nvt 1 0\nvt 1 1\nvt 0 1\n\
f 1/1 3/3 2/2\nf 1/1 4/4 3/3\nf 5/1 6/2 7/3\nf 5/1 7/3 8/4\nf 1/1 2/2 6/3\nf 1/1 6/3 5/4\n\
f 2/1 3/2 7/3\nf 2/1 7/3 6/4\nf 3/1 4/2 8/3\nf 3/1 8/3 7/4\nf 4/1 1/2 5/3\nf 4/1 5/3 8/4\n";

/// A sphere and a box on a floor under a rectangular light, at scale `s`.
fn open_scene(s: f64) -> String {
    format!(
        r#"local S = {s:e}
local function v(x, y, z) return {{x * S, y * S, z * S}} end
return {{
  film = {{ width = 32, height = 24 }},
  camera = {{ origin = v(0, 1.4, 5), target = v(0, 0.5, 0), fov = 40 }},
  integrator = {{ type = "path", max_depth = 4 }},
  lights = {{
    {{ type = "area", radiance = {{6, 6, 6}},
      shape = {{ type = "rectangle", to_world = {{ {{scale = 0.8 * S}}, {{rotate = {{1, 0, 0, 90}}}}, {{translate = v(0.3, 2.6, 0.5)}} }} }} }},
    {{ type = "constant", radiance = {{0.05, 0.05, 0.06}} }},
  }},
  materials = {{
    floor = {{ type = "lambert", reflectance = {{0.6, 0.6, 0.6}} }},
    metal = {{ type = "microfacet", alpha_u = 0.08, alpha_v = 0.4, reflectance = {{0.9, 0.8, 0.6}} }},
    satin = {{ type = "phong_aniso", nu = 200, nv = 10, rs = 0.2, rd = {{0.2, 0.3, 0.6}} }},
  }},
  shapes = {{
    {{ type = "rectangle", material = "floor", to_world = {{ {{scale = 4 * S}}, {{rotate = {{1, 0, 0, -90}}}} }} }},
    {{ type = "sphere", center = v(-0.8, 0.5, 0), radius = 0.5 * S, material = "metal" }},
    {{ type = "mesh", file = "cube.obj", material = "satin",
      to_world = {{ {{scale = 0.4 * S}}, {{rotate = {{0, 1, 0, 30}}}}, {{translate = v(0.8, 0.4, 0.3)}} }} }},
  }},
}}"#
    )
}

/// A camera inside a closed box (the cube mesh) with a sphere in it; every light is outside.
fn closed_scene(s: f64) -> String {
    format!(
        r#"local S = {s:e}
local function v(x, y, z) return {{x * S, y * S, z * S}} end
return {{
  film = {{ width = 32, height = 24 }},
  camera = {{ origin = v(0.3, -0.2, 0.6), target = v(-1, -1, -1), fov = 120 }},
  integrator = {{ type = "path", max_depth = 6 }},
  lights = {{
    {{ type = "area", radiance = {{50, 50, 50}},
      shape = {{ type = "sphere", center = v(0, 3, 0), radius = 0.5 * S }} }},
    {{ type = "point", position = v(2, 0, 0), intensity = {{1e3 * S * S, 0, 0}} }},
    {{ type = "constant", radiance = {{1, 1, 1}} }},
  }},
  materials = {{ white = {{ type = "lambert", reflectance = {{0.9, 0.9, 0.9}} }} }},
  shapes = {{
    {{ type = "mesh", file = "cube.obj", material = "white", to_world = {{ {{scale = S}} }} }},
    {{ type = "sphere", center = v(-0.3, -0.4, -0.2), radius = 0.4 * S, material = "white" }},
  }},
}}"#
    )
}

fn render_scene(src: &str, spp: u32, seed: u64) -> Image {
    let dir = tempfile::tempdir().unwrap();
    write(dir.path(), "cube.obj", CUBE_OBJ);
    let path = write(dir.path(), "scene.lua", src);
    let (img, stats) = render_file(&path, spp, seed, 2);
    assert_eq!(stats.nan_samples, 0);
    img
}

fn lum(c: lustre::math::Rgb) -> f32 {
    0.2126 * c.x + 0.7152 * c.y + 0.0722 * c.z
}

/// Per-pixel absolute luminance differences, sorted.
fn diffs(a: &Image, b: &Image) -> Vec<f32> {
    let mut d: Vec<f32> = a
        .pixels
        .iter()
        .zip(&b.pixels)
        .map(|(x, y)| (lum(*x) - lum(*y)).abs())
        .collect();
    d.sort_by(f32::total_cmp);
    d
}

fn mean(v: &[f32]) -> f32 {
    v.iter().sum::<f32>() / v.len() as f32
}

/// Lit pixels of `reference` that `img` shows at less than half their brightness (acne speckles).
fn speckles(img: &Image, reference: &Image) -> usize {
    img.pixels
        .iter()
        .zip(&reference.pixels)
        .filter(|(x, r)| lum(**r) > 0.05 && lum(**x) < 0.5 * lum(**r))
        .count()
}

#[test]
fn a_scaled_scene_renders_the_same_image_up_to_noise() {
    let reference = render_scene(&open_scene(1.0), W_SPP, 1);
    let other_seed = render_scene(&open_scene(1.0), W_SPP, 2);
    assert!(lum(reference.mean()) > 0.05, "the scene is lit");
    let noise = diffs(&reference, &other_seed);
    let noise_mean = mean(&noise);
    let noise_p99 = noise[noise.len() * 99 / 100];
    let noise_speckles = speckles(&other_seed, &reference);
    for s in [1e-3, 1e-2, 1e2, 1e4] {
        let img = render_scene(&open_scene(s), W_SPP, 1);
        let d = diffs(&img, &reference);
        let (m, p99) = (mean(&d), d[d.len() * 99 / 100]);
        let sp = speckles(&img, &reference);
        let report = format!(
            "scale {s:e}: mean |Δ| = {m:.4} (noise {noise_mean:.4}), p99 = {p99:.4} (noise {noise_p99:.4}), \
             speckles = {sp} (noise {noise_speckles}), mean {} vs {}",
            img.mean(),
            reference.mean()
        );
        assert!(m <= noise_mean, "{report}");
        assert!(p99 <= 1.5 * noise_p99, "{report}");
        assert!(sp <= noise_speckles + 2, "acne: {report}");
        let rel = (lum(img.mean()) - lum(reference.mean())).abs() / lum(reference.mean());
        assert!(rel < 0.02, "{report}");
    }
}

#[test]
fn no_light_leaks_into_a_closed_mesh_at_any_scale() {
    for s in [1e-3, 1.0, 1e4] {
        let img = render_scene(&closed_scene(s), 8, 3);
        let lit = img.pixels.iter().filter(|p| p.max_element() > 0.0).count();
        assert_eq!(
            lit, 0,
            "scale {s:e}: {lit} pixels see light inside a closed box"
        );
    }
    // The same box is lit from inside when the camera is outside looking in through nothing:
    // the test can fail (it sees light when there is some).
    let open = closed_scene(1.0).replace("origin = v(0.3, -0.2, 0.6)", "origin = v(0.3, 2.0, 4.0)");
    let img = render_scene(&open, 4, 3);
    assert!(img.pixels.iter().any(|p| p.max_element() > 0.0));
}
