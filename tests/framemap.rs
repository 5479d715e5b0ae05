//! Frame maps: the Lua plugins equal the built-ins, baking converges to the exact map, bad Lua
//! values fall back (counted) instead of producing NaN, and mesh tangents are continuous.

mod common;
use common::{render_file, write};
use lustre::framemap::baked::Baked;
use lustre::framemap::{lua, FrameMap, FRAME_MAPS};
use lustre::math::{Vec2, Vec3};
use lustre::scene::params::Params;
use lustre::scene::value::Value;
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
    for pattern in ["plain", "twill", "satin"] {
        let opts = format!(
            "pattern = '{pattern}', tiles = {{3, 5}}, width = 0.8, bulge = 40, crossing = 15"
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
