//! Environment maps against analytic answers: a Lambert plane under a sky that is bright above
//! the horizon and black below reflects ρ·L; turned upside down it is black; turned on its side
//! it gets half the irradiance. Bad maps and placements are errors that name the key.

use crate::common::{render_file, write};
use lustre::film::{output, Image};
use lustre::load::{load, LoadOptions};
use lustre::math::Rgb;
use std::path::Path;

/// A lat-long map, `w` × `h` (h odd: the middle row is the horizon), radiance `l` in the rows
/// from the zenith to the horizon, 0 below.
fn half_sky(dir: &Path, l: f32) -> std::path::PathBuf {
    let (w, h) = (16u32, 9u32);
    let pixels = (0..w * h)
        .map(|k| {
            if k / w <= h / 2 {
                Rgb::splat(l)
            } else {
                Rgb::ZERO
            }
        })
        .collect();
    let path = dir.join("half.exr");
    output::write(
        &Image {
            width: w,
            height: h,
            pixels,
        },
        &path,
    )
    .unwrap();
    path
}

fn scene(turn: &str) -> String {
    format!(
        r#"return {{
  film = {{ width = 24, height = 16 }},
  camera = {{ origin = {{0, 3, 0.01}}, target = {{0, 0, 0}}, up = {{0, 0, -1}}, fov = 20 }},
  integrator = {{ type = "path", max_depth = 2 }},
  lights = {{ {{ type = "envmap", file = "half.exr", scale = 2, to_world = {{ {turn} }} }} }},
  materials = {{ grey = {{ type = "lambert", reflectance = 0.5 }} }},
  shapes = {{ {{ type = "rectangle", material = "grey",
               to_world = {{ {{scale = 10}}, {{rotate = {{1, 0, 0, -90}}}} }} }} }},
}}"#
    )
}

/// ρ/π ∫ L(ω) cos θ dω over the upper hemisphere for the half sky seen through `local`
/// (world direction → the map's local one): L = 3 up to the horizon row, falling linearly to 0 at
/// the next row (22.5° below the horizon: the bilinear interpolation of 9 rows), 0 beyond.
fn expected(local: impl Fn([f64; 3]) -> [f64; 3]) -> f64 {
    let n = 400;
    let mut e = 0.0;
    for i in 0..n {
        let ct = (i as f64 + 0.5) / n as f64;
        let st = (1.0 - ct * ct).sqrt();
        for k in 0..n {
            let phi = (k as f64 + 0.5) / n as f64 * std::f64::consts::TAU;
            let d = local([st * phi.cos(), ct, st * phi.sin()]);
            let below = (-d[1]).clamp(-1.0, 1.0).asin().to_degrees().max(0.0);
            let l = 3.0 * (1.0 - below / 22.5).max(0.0);
            // dω = d(cos θ) dφ; the integrand is L cos θ.
            e += l * ct / (n * n) as f64 * std::f64::consts::TAU;
        }
    }
    0.5 * e / std::f64::consts::PI
}

fn mean(img: &Image) -> Rgb {
    img.pixels.iter().copied().sum::<Rgb>() / img.pixels.len() as f32
}

#[test]
fn a_plane_under_a_half_sky_reflects_its_albedo_times_the_radiance() {
    let dir = tempfile::tempdir().unwrap();
    half_sky(dir.path(), 1.5);
    // Radiance 1.5 × scale 2 = 3 from every direction above: ρ L = 1.5. Upside down only the
    // band the interpolation spreads above the horizon is left; on its side, about half.
    let upright = expected(|d| d);
    assert!((upright - 1.5).abs() < 1e-3, "{upright}");
    for (turn, expect) in [
        ("", upright),
        (
            "{rotate = {1, 0, 0, 180}}",
            expected(|d| [d[0], -d[1], -d[2]]),
        ),
        // Local +y (the zenith) turned to world −x: local = R⁻¹ world.
        (
            "{rotate = {0, 0, 1, 90}}",
            expected(|d| [d[1], -d[0], d[2]]),
        ),
        // look_at: local +z → world +x, local +x → up × z = +y, local +y → z × x = +z.
        (
            "{look_at = { origin = {0, 0, 0}, target = {1, 0, 0}, up = {0, 0, 1} }}",
            expected(|d| [d[1], d[2], d[0]]),
        ),
    ] {
        let expect = expect as f32;
        let path = write(dir.path(), "sky.lua", &scene(turn));
        let (img, stats) = render_file(&path, 64, 3, 2);
        assert_eq!(stats.nan_samples, 0);
        let m = mean(&img);
        assert!(
            (m.x - expect).abs() <= 0.02 * expect && (m.x - m.z).abs() < 1e-4,
            "to_world {{ {turn} }}: mean {m}, expected {expect}"
        );
        if turn.is_empty() {
            // Every sample of the upright sky is close to exact (MIS weights of two good
            // strategies): no pixel strays.
            for p in &img.pixels {
                assert!((p.x - 1.5).abs() < 0.1, "pixel {p}");
            }
        }
    }
}

#[test]
fn bad_envmaps_are_errors_that_name_the_key() {
    let dir = tempfile::tempdir().unwrap();
    half_sky(dir.path(), 1.0);
    let nan = Image {
        width: 4,
        height: 3,
        pixels: vec![Rgb::new(f32::NAN, 0.0, 0.0); 12],
    };
    output::write(&nan, &dir.path().join("nan.exr")).unwrap();
    let tiny = Image {
        width: 1,
        height: 1,
        pixels: vec![Rgb::ONE],
    };
    output::write(&tiny, &dir.path().join("tiny.exr")).unwrap();
    for (light, want) in [
        (
            r#"{ type = "envmap", file = "half.exr", to_world = { {scale = 2} } }"#,
            "lights[1].to_world",
        ),
        (
            r#"{ type = "envmap", file = "none.exr" }"#,
            "lights[1].file",
        ),
        (r#"{ type = "envmap", file = "nan.exr" }"#, "NaN"),
        (r#"{ type = "envmap", file = "tiny.exr" }"#, "2 × 2"),
        (
            r#"{ type = "envmap", file = "half.exr", scale = -1 }"#,
            "lights[1].scale",
        ),
        (
            r#"{ type = "envmap", file = "half.exr" }, { type = "constant" }"#,
            "only one environment",
        ),
        (
            r#"{ type = "envmap", file = "half.exr",
                 to_world = { {look_at = { origin = {0, 0, 0}, target = {0, 1, 0} }} } }"#,
            "look_at",
        ),
    ] {
        let text =
            format!("return {{ lights = {{ {light} }}, shapes = {{ {{ type = \"sphere\" }} }} }}");
        let path = write(dir.path(), "bad.lua", &text);
        let err = match load(&path, &LoadOptions::default()) {
            Ok(_) => panic!("{light}: loaded"),
            Err(e) => format!("{e:#}"),
        };
        assert!(
            err.contains("bad.lua") && err.contains(want),
            "{light}: {err}"
        );
    }
}
