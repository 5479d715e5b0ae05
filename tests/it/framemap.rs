//! Frame maps: the Lua plugins equal the built-ins, baking converges to the exact map, bad Lua
//! values fall back (counted) instead of producing NaN, and mesh tangents are continuous.

use crate::common;
use common::{render_file, write};
use lustre::framemap::baked::Baked;
use lustre::framemap::{lua, FrameMap, FRAME_MAPS};
use lustre::math::{Rgb, Vec2, Vec3};
use lustre::params::value::Value;
use lustre::params::Params;
use lustre::script::{Sandbox, SandboxOptions};
use std::path::Path;

fn rust_map(lua_table: &str) -> std::sync::Arc<dyn FrameMap> {
    let sb = Sandbox::new(SandboxOptions::default()).unwrap();
    let v: mlua::Value = sb.lua().load(format!("return {lua_table}")).eval().unwrap();
    let mut p = Params::from_value(
        "test",
        "frame_map",
        Value::from_lua(v, "").unwrap().unwrap(),
    )
    .unwrap();
    FRAME_MAPS.build(&mut p, None).unwrap()
}

fn lua_fn(sb: &Sandbox, code: &str) -> mlua::Function {
    let t: mlua::Table = sb.lua().load(code).eval().unwrap_or_else(|e| panic!("{e}"));
    t.get("fn").unwrap()
}

fn plugin_sandbox() -> Sandbox {
    let mut opts = SandboxOptions::for_scene(Path::new("plugins/x.lua"));
    opts.search_path = vec!["plugins".into()];
    Sandbox::new(opts).unwrap()
}

fn points(n: usize) -> impl Iterator<Item = Vec2> {
    (0..n).map(|k| {
        Vec2::new(
            (k as f32 * 0.618_034 + 0.1).fract(),
            (k as f32 * 0.414_214 + 0.3).fract(),
        )
    })
}

fn assert_same_frames(rust: &dyn FrameMap, sb: &Sandbox, f: &mlua::Function, what: &str) {
    let mut compared = 0;
    for uv in points(20_000) {
        let (rt, rn) = rust.eval(uv, Vec3::ZERO);
        let (lt, ln) = lua::call(sb, f, uv, Vec3::ZERO, false).unwrap().unwrap();
        let d = (rt - lt).length().max((rn - ln).length());
        // f32 (Rust) and f64 (Lua) may disagree on which side of a cell edge a point lies.
        if d > 1e-4 {
            let e = 1e-4;
            let near_edge = [
                Vec2::new(e, 0.0),
                Vec2::new(-e, 0.0),
                Vec2::new(0.0, e),
                Vec2::new(0.0, -e),
            ]
            .iter()
            .any(|d| rust.eval(uv + *d, Vec3::ZERO) != (rt, rn));
            assert!(
                near_edge,
                "{what} at {uv}: rust ({rt}, {rn}) vs lua ({lt}, {ln})"
            );
        } else {
            compared += 1;
        }
    }
    assert!(compared > 19_900, "{what}: only {compared} points agreed");
}

#[test]
fn lua_stripes_equal_the_builtin() {
    let sb = plugin_sandbox();
    for (lua_opts, rust_opts) in [
        ("{}", "{ type = 'stripes' }"),
        (
            "{ count = 5, direction = 'v', angles = {30, -45} }",
            "{ type = 'stripes', count = 5, direction = 'v', angles = {30, -45} }",
        ),
    ] {
        let f = lua_fn(
            &sb,
            &format!("return require('stripes').alternating({lua_opts})"),
        );
        assert_same_frames(&*rust_map(rust_opts), &sb, &f, lua_opts);
    }
}

#[test]
fn lua_weaves_equal_the_builtin() {
    let sb = plugin_sandbox();
    for (pattern, yarn) in [
        ("plain", ""),
        ("twill", ""),
        ("satin", ""),
        ("twill", ", twist = 30"),
        ("satin", ", twist = -25, plies = 3"),
        ("plain", ", plies = 2"),
    ] {
        let opts = format!(
            "pattern = '{pattern}', tiles = {{3, 5}}, width = 0.8, bulge = 40, crossing = 15{yarn}"
        );
        let f = lua_fn(&sb, &format!("return require('weave').map({{ {opts} }})"));
        assert_same_frames(
            &*rust_map(&format!("{{ type = 'weave', {opts} }}")),
            &sb,
            &f,
            pattern,
        );
    }
}

#[test]
fn baked_maps_converge_to_the_exact_map() {
    let exact = rust_map("{ type = 'weave', pattern = 'twill', tiles = 2 }");
    let mut errors = Vec::new();
    for res in [32, 128, 512] {
        let baked = Baked::from_map(&*exact, res, res);
        let plain = lustre::math::Frame::from_normal(Vec3::Z);
        let mut sum = 0.0;
        let mut n = 0;
        for uv in points(20_000) {
            let (et, en) = exact.eval(uv, Vec3::ZERO);
            let (bt, bn) = baked.eval(uv, Vec3::ZERO);
            let (Some(e), Some(b)) = (
                lustre::framemap::perturb(&plain, et, en),
                lustre::framemap::perturb(&plain, bt, bn),
            ) else {
                continue;
            };
            sum += (e.t - b.t).length() + (e.n - b.n).length();
            n += 1;
        }
        errors.push(sum / n as f32);
    }
    assert!(errors[0] > errors[1] && errors[1] > errors[2], "{errors:?}");
    assert!(errors[2] < 0.25 * errors[0], "{errors:?}");
}

#[test]
fn nan_and_garbage_from_lua_fall_back_and_are_counted() {
    let dir = tempfile::tempdir().unwrap();
    let scene = r#"
return {
  film = { width = 24, height = 16 },
  camera = { origin = {0, 0, 4}, target = {0, 0, 0} },
  lights = { { type = "constant", radiance = {1, 1, 1} } },
  materials = { m = { type = "microfacet", alpha_u = 0.1, alpha_v = 0.5 } },
  shapes = { { type = "sphere", material = "m",
               frame_map = { mode = "MODE", resolution = 16, fn = function(u, v)
                 if u < 0.5 then return 0/0, 0, 0, 0, 0, 1 end
                 return 0, 0, 0, 0, 0, 0
               end } } },
}"#;
    for mode in ["bake", "exact"] {
        let path = write(dir.path(), "nan.lua", &scene.replace("MODE", mode));
        let (img, stats) = render_file(&path, 4, 1, 2);
        assert!(stats.frame_fallbacks > 0, "{mode}: no fallbacks counted");
        assert_eq!(stats.nan_samples, 0, "{mode}");
        assert!(img.pixels.iter().all(|p| p.is_finite()));
    }
}

#[test]
fn mesh_tangents_are_continuous_across_shared_vertices() {
    use lustre::geometry::mesh::Mesh;
    let mut m = Mesh::uv_sphere(Vec3::ZERO, 1.0, 16, 32);
    m.compute_tangents();
    // Every triangle evaluated at each of its corners gives that vertex's single tangent.
    for (tri, idx) in m.triangles.iter().enumerate() {
        for (k, &v) in idx.iter().enumerate() {
            let (b1, b2) = [(0.0, 0.0), (1.0, 0.0), (0.0, 1.0)][k];
            let h = m.hit(tri as u32, 1.0, b1, b2, 0);
            assert!((h.dpdu - m.tangents[v as usize]).length() < 1e-5);
        }
    }
    // Tangents are unit, orthogonal to the normals, and follow the azimuth (∂p/∂u) away from the poles.
    for (i, t) in m.tangents.iter().enumerate() {
        assert!((t.length() - 1.0).abs() < 1e-4 && t.dot(m.normals[i]).abs() < 1e-4);
        let p = m.positions[i];
        if p.z.abs() < 0.9 {
            let azimuth = Vec3::new(-p.y, p.x, 0.0).normalize();
            assert!(t.dot(azimuth) > 0.99, "vertex {i}: {t} vs {azimuth}");
        }
    }
}

/// A phong_aniso sphere (pole turned to +y) on a floor, for the quarter-turn tests.
const QUARTER: &str = r#"
return {
  film = { width = 48, height = 40 },
  camera = { origin = {0, 1.5, 5}, target = {0, 0.9, 0}, fov = 35 },
  integrator = { type = "INTEGRATOR" },
  lights = { { type = "point", position = {2, 4, 3}, intensity = 30 }, ENV },
  materials = {
    floor = { type = "lambert", reflectance = 0.5 },
    m = { type = "phong_aniso", nu = NU, nv = NV, rs = 0.3, rd = {0.5, 0.3, 0.2} },
  },
  shapes = {
    { type = "rectangle", to_world = { {scale = 4}, {rotate = {1, 0, 0, -90}} }, material = "floor" },
    { type = "sphere", radius = 0.9, material = "m", to_world = { {rotate = {1, 0, 0, -90}}, {translate = {0, 0.9, 0}} } MAP },
  },
}"#;

fn quarter_scene(
    dir: &Path,
    name: &str,
    integrator: &str,
    env: &str,
    nu: f64,
    nv: f64,
    map: &str,
) -> std::path::PathBuf {
    let text = QUARTER
        .replace("INTEGRATOR", integrator)
        .replace("ENV", env)
        .replace("NU", &nu.to_string())
        .replace("NV", &nv.to_string())
        .replace("MAP", map);
    write(dir, name, &text)
}

#[test]
fn a_quarter_turn_of_the_tangent_equals_swapped_exponents() {
    // Under a point light the direct integrator only evaluates the BRDF (no sampling), so the
    // two images must agree to rounding: rotating the frame by 90° turns the tangent into the
    // binormal, and e = (nu h_t² + nv h_b²)/(1 − h_n²) sees the exponents swapped.
    let dir = tempfile::tempdir().unwrap();
    let swapped = quarter_scene(dir.path(), "swapped.lua", "direct", "nil", 10.0, 300.0, "");
    let (reference, _) = render_file(&swapped, 4, 3, 2);
    let maps = [
        ", tangent = 90",
        ", frame_map = { type = \"rotate\", angle = 90 }",
        ", frame_map = { type = \"rotate\", angle = function(u, v) return 90 end }",
        ", frame_map = { type = \"rotate\", angle = { fn = function(u, v) return 90 end, mode = \"exact\" } }",
        ", frame_map = function(u, v) return 0, 1, 0, 0, 0, 1 end",
        // A color map as the angle: 0.25 × 360° on both squares.
        ", frame_map = { type = \"rotate\", angle = { type = \"checker\", a = 0.25, b = 0.25 } }",
    ];
    for map in maps {
        let path = quarter_scene(dir.path(), "turned.lua", "direct", "nil", 300.0, 10.0, map);
        let (img, stats) = render_file(&path, 4, 3, 2);
        assert_eq!(stats.frame_fallbacks, 0, "{map}");
        let mut worst = 0.0f32;
        for (a, b) in img.pixels.iter().zip(&reference.pixels) {
            worst = worst.max(((*a - *b).abs() / (b.abs() + Rgb::splat(1e-2))).max_element());
        }
        assert!(worst < 1e-3, "{map}: worst relative difference {worst}");
    }
    // A map that does not turn the tangent gives a visibly different image.
    let plain = quarter_scene(dir.path(), "plain.lua", "direct", "nil", 300.0, 10.0, "");
    let (img, _) = render_file(&plain, 4, 3, 2);
    let diff: f32 = img
        .pixels
        .iter()
        .zip(&reference.pixels)
        .map(|(a, b)| (*a - *b).abs().max_element())
        .sum();
    assert!(
        diff > 1.0,
        "the test scene must be sensitive to the tangent ({diff})"
    );
}

#[test]
fn a_quarter_turn_also_agrees_under_path_tracing_with_sampling() {
    // With an environment the path tracer samples the lobe, so the two images differ by noise
    // only: their difference must be no larger than that between two seeds of the same image.
    let dir = tempfile::tempdir().unwrap();
    let env = "{ type = \"constant\", radiance = 0.3 }";
    let swapped = quarter_scene(dir.path(), "s.lua", "path", env, 10.0, 300.0, "");
    let turned = quarter_scene(
        dir.path(),
        "t.lua",
        "path",
        env,
        300.0,
        10.0,
        ", tangent = 90",
    );
    let (a, _) = render_file(&swapped, 64, 1, 2);
    let (a2, _) = render_file(&swapped, 64, 2, 2);
    let (b, _) = render_file(&turned, 64, 3, 2);
    let mse = |x: &lustre::film::Image, y: &lustre::film::Image| {
        x.pixels
            .iter()
            .zip(&y.pixels)
            .map(|(p, q)| (*p - *q).length_squared())
            .sum::<f32>()
            / x.pixels.len() as f32
    };
    let (noise, turn) = (mse(&a, &a2), mse(&a, &b));
    assert!(
        turn < 1.5 * noise,
        "turned vs swapped mse {turn}, seed-to-seed {noise}"
    );
    let mean = |x: &lustre::film::Image| x.pixels.iter().map(|p| p.x + p.y + p.z).sum::<f32>();
    assert!((mean(&a) / mean(&b) - 1.0).abs() < 0.01);
}

#[test]
fn an_error_inside_a_baked_lua_map_names_the_map() {
    // The function fails only where u > 0.5, past the first texel the loader validates.
    let dir = tempfile::tempdir().unwrap();
    let body = "function(u, v) if u > 0.5 then error('boom') end return 1, 0, 0, 0, 0, 1 end";
    let cases = [
        (
            format!("frame_map = {body}"),
            "materials = { m = { type = \"microfacet\", alpha_u = 0.1, alpha_v = 0.3 } }",
            "shapes[1].frame_map",
        ),
        (
            format!("frame_map = {{ fn = {body}, resolution = 8 }}"),
            "materials = { m = { type = \"microfacet\", alpha_u = 0.1, alpha_v = 0.3 } }",
            "shapes[1].frame_map.fn",
        ),
        (
            String::new(),
            "materials = { m = { type = \"lambert\", reflectance = function(u, v) if u > 0.5 then error('boom') end return 1, 0, 0 end } }",
            "materials.m.reflectance",
        ),
    ];
    for (map, materials, path) in cases {
        let src = format!(
            "return {{ {materials},\n  shapes = {{ {{ type = \"sphere\", material = \"m\", {map} }} }} }}"
        );
        let scene = write(dir.path(), "scene.lua", &src);
        let e = lustre::load::load(&scene, &lustre::load::LoadOptions::default())
            .err()
            .unwrap_or_else(|| panic!("{path}: loaded"));
        let msg = format!("{e:#}");
        let want = format!("scene.lua: {path}: baking the Lua function: ");
        assert!(msg.contains(&want) && msg.contains("boom"), "{path}: {msg}");
    }
}
