//! Color maps: built-in values, Lua maps (baked and exact) equal the built-ins, baking converges,
//! image textures keep their orientation and values, and a mapped sphere renders its map.

use crate::common;
use common::{render_file, write};
use lustre::film::{output, Image};
use lustre::load::{load, LoadOptions, Loaded};
use lustre::math::{Rgb, Vec2};
use std::path::Path;

fn load_scene(dir: &Path, text: &str) -> Loaded {
    let path = write(dir, "scene.lua", text);
    load(&path, &LoadOptions::default()).unwrap_or_else(|e| panic!("{e:#}"))
}

/// The albedo of material `name` at `uv` (lambert: its reflectance).
fn color(l: &Loaded, name: &str, uv: Vec2) -> Rgb {
    let i = l
        .scene
        .material_names
        .iter()
        .position(|n| n == name)
        .unwrap();
    l.scene.materials[i].albedo(uv)
}

/// A scene whose materials `a`, `b`, … have the given reflectance expressions.
fn materials(defs: &[(&str, &str)]) -> String {
    let mats: Vec<String> = defs
        .iter()
        .map(|(n, r)| format!("{n} = {{ type = \"lambert\", reflectance = {r} }}"))
        .collect();
    format!(
        "local stripes = require(\"stripes\")\nreturn {{ materials = {{ {} }}, shapes = {{ {{ type = \"sphere\", material = \"{}\" }} }} }}",
        mats.join(",\n"),
        defs[0].0
    )
}

/// Deterministic points of [0, 1)² (a 2D Halton sequence), shifted by `off`.
fn points(n: usize) -> impl Iterator<Item = Vec2> {
    let radical = |mut i: usize, b: usize| {
        let (mut f, mut r) = (1.0, 0.0);
        while i > 0 {
            f /= b as f64;
            r += f * (i % b) as f64;
            i /= b;
        }
        r as f32
    };
    (1..=n).map(move |i| Vec2::new(radical(i, 2), radical(i, 3)))
}

fn in_plugins_dir() -> tempfile::TempDir {
    // Scenes in a temp dir find `plugins/` through the working directory (the crate root).
    tempfile::tempdir().unwrap()
}

#[test]
fn builtin_maps_take_their_colors() {
    let dir = in_plugins_dir();
    let l = load_scene(
        dir.path(),
        &materials(&[
            (
                "c",
                "{ type = \"checker\", count = 4, a = {1, 0, 0}, b = {0, 0, 1} }",
            ),
            (
                "s",
                "{ type = \"stripes\", count = 2, direction = \"v\", a = 0.25, b = 0.75 }",
            ),
            ("k", "{0.1, 0.2, 0.3}"),
        ]),
    );
    let red = Rgb::new(1.0, 0.0, 0.0);
    let blue = Rgb::new(0.0, 0.0, 1.0);
    assert_eq!(color(&l, "c", Vec2::new(0.1, 0.1)), red);
    assert_eq!(color(&l, "c", Vec2::new(0.3, 0.1)), blue);
    assert_eq!(color(&l, "c", Vec2::new(0.3, 0.3)), red);
    assert_eq!(
        color(&l, "c", Vec2::new(-0.1, 0.1)),
        blue,
        "periodic below 0"
    );
    assert_eq!(color(&l, "c", Vec2::new(1.1, 2.1)), red, "periodic above 1");
    assert_eq!(color(&l, "s", Vec2::new(0.9, 0.2)), Rgb::splat(0.25));
    assert_eq!(color(&l, "s", Vec2::new(0.1, 0.7)), Rgb::splat(0.75));
    assert_eq!(color(&l, "k", Vec2::new(0.5, 0.5)), Rgb::new(0.1, 0.2, 0.3));
    // Only mapped materials ask hits for their uvs.
    let uv = |name: &str| {
        let i = l
            .scene
            .material_names
            .iter()
            .position(|n| n == name)
            .unwrap();
        l.scene.materials[i].needs_uv()
    };
    assert!(uv("c") && uv("s") && !uv("k"));
}

#[test]
fn lua_color_maps_equal_the_builtin_and_baking_converges() {
    let dir = in_plugins_dir();
    let opts = "count = 6, direction = \"u\", a = {0.9, 0.5, 0.1}, b = {0.1, 0.2, 0.7}";
    let builtin = format!("{{ type = \"stripes\", {opts} }}");
    let lua = format!("stripes.colors {{ {opts} }}");
    let exact = format!("{{ fn = stripes.colors {{ {opts} }}, mode = \"exact\" }}");
    let bakes: Vec<(String, String)> = [16, 64, 256, 1024]
        .iter()
        .map(|r| {
            (
                format!("r{r}"),
                format!("{{ fn = stripes.colors {{ {opts} }}, resolution = {r} }}"),
            )
        })
        .collect();
    let mut defs = vec![
        ("builtin", builtin.as_str()),
        ("lua", lua.as_str()),
        ("exact", exact.as_str()),
    ];
    defs.extend(bakes.iter().map(|(n, r)| (n.as_str(), r.as_str())));
    let l = load_scene(dir.path(), &materials(&defs));
    let pts: Vec<Vec2> = points(4000).collect();
    for &uv in &pts {
        assert_eq!(
            color(&l, "exact", uv),
            color(&l, "builtin", uv),
            "exact at {uv}"
        );
    }
    // Baked maps differ only within a texel of a stripe edge; the mean error shrinks ∝ 1/res.
    let err = |name: &str| {
        pts.iter()
            .map(|&uv| {
                (color(&l, name, uv) - color(&l, "builtin", uv))
                    .abs()
                    .max_element()
            })
            .sum::<f32>()
            / pts.len() as f32
    };
    let errs: Vec<f32> = ["r16", "r64", "r256", "r1024"]
        .iter()
        .map(|n| err(n))
        .collect();
    for w in errs.windows(2) {
        assert!(w[1] < w[0] * 0.5, "bake errors do not converge: {errs:?}");
    }
    assert!(errs[3] < 2e-3, "{errs:?}");
    assert!(err("lua") < errs[0], "the default bake (512²) beats 16²");
    assert!(l.bake_lua_calls >= 512 * 512 + 16 * 16 + 64 * 64 + 256 * 256 + 1024 * 1024);
}

#[test]
fn image_textures_keep_orientation_and_values() {
    let dir = tempfile::tempdir().unwrap();
    // 3 × 2 image; pixel row 0 is the top of the image, i.e. v near 1.
    let px = [
        Rgb::new(0.1, 0.0, 0.0),
        Rgb::new(0.2, 0.0, 0.0),
        Rgb::new(0.3, 0.0, 0.0),
        Rgb::new(0.0, 0.4, 0.0),
        Rgb::new(0.0, 0.5, 0.0),
        Rgb::new(0.0, 0.6, 0.0),
    ];
    let img = Image {
        width: 3,
        height: 2,
        pixels: px.to_vec(),
    };
    output::write(&img, &dir.path().join("t.exr")).unwrap();
    output::write(&img, &dir.path().join("t.png")).unwrap();
    let l = load_scene(
        dir.path(),
        &materials(&[
            (
                "exr",
                "{ type = \"image\", file = \"t.exr\", filter = \"nearest\" }",
            ),
            (
                "png",
                "{ type = \"image\", file = \"t.png\", filter = \"nearest\" }",
            ),
            ("lin", "{ type = \"image\", file = \"t.exr\" }"),
            (
                "tiled",
                "{ type = \"image\", file = \"t.exr\", filter = \"nearest\", scale = {2, 1} }",
            ),
        ]),
    );
    for (i, p) in px.iter().enumerate() {
        let (x, y) = (i % 3, i / 3);
        let uv = Vec2::new((x as f32 + 0.5) / 3.0, 1.0 - (y as f32 + 0.5) / 2.0);
        assert_eq!(color(&l, "exr", uv), *p, "EXR texel ({x}, {y})");
        let d = (color(&l, "png", uv) - *p).abs().max_element();
        assert!(d < 0.01, "PNG texel ({x}, {y}) off by {d}");
        assert_eq!(color(&l, "lin", uv), *p, "bilinear at a texel centre");
        assert_eq!(
            color(&l, "tiled", uv * Vec2::new(0.5, 1.0) + Vec2::new(0.5, 0.0)),
            *p
        );
    }
    // Halfway between the first two texels of the bottom row.
    let mid = color(&l, "lin", Vec2::new(1.0 / 3.0, 0.25));
    assert!(
        (mid - Rgb::new(0.0, 0.45, 0.0)).abs().max_element() < 1e-6,
        "{mid}"
    );
}

#[test]
fn a_mapped_sphere_renders_its_map() {
    // Under a uniform environment of radiance 1 the direct integrator gives a Lambert surface
    // exactly its albedo, so the image shows the map itself: stripes along v with count 2 split
    // the sphere (pole +z, seen from +x) at its equator into a above and b below.
    let dir = tempfile::tempdir().unwrap();
    let scene = r#"
return {
  film = { width = 32, height = 32 },
  camera = { origin = {6, 0, 0}, target = {0, 0, 0}, up = {0, 0, 1}, fov = 30 },
  integrator = { type = "direct" },
  lights = { { type = "constant", radiance = 1 } },
  materials = { m = { type = "lambert",
    reflectance = { type = "stripes", count = 2, direction = "v", a = {0.9, 0.6, 0.2}, b = {0.1, 0.3, 0.8} } } },
  shapes = { { type = "sphere", radius = 1, material = "m" } },
}"#;
    let path = write(dir.path(), "s.lua", scene);
    let (img, stats) = render_file(&path, 4, 1, 2);
    assert_eq!(stats.nan_samples, 0);
    let a = Rgb::new(0.9, 0.6, 0.2);
    let b = Rgb::new(0.1, 0.3, 0.8);
    for (x, y, want) in [(16, 12, a), (12, 10, a), (16, 20, b), (19, 21, b)] {
        let got = img.get(x, y);
        assert!(
            (got - want).abs().max_element() < 1e-4,
            "pixel ({x}, {y}): {got} != {want}"
        );
    }
    assert!((img.get(0, 0) - Rgb::ONE).abs().max_element() < 1e-5);
}
