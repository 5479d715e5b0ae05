//! AOVs: first-hit tangent, normal, uv and albedo against the analytic sphere, the tangent
//! override visible in the tangent AOV, and `lustre render --aov` writing EXRs beside the image.

use crate::common;
use common::write;
use lustre::film::output;
use lustre::integrator::aov::Aov;
use lustre::load::{load, LoadOptions};
use lustre::math::{Rgb, Vec3};
use lustre::render::{render_aovs, RenderOptions};
use std::process::Command;

/// A unit sphere (pole +z) seen from +y, so the centre pixel sees (0, 1, 0): φ = 90°, θ = 90°.
const SCENE: &str = r#"
return {
  film = { width = 33, height = 33 },
  camera = { origin = {0, 8, 0}, target = {0, 0, 0}, up = {0, 0, 1}, fov = 20 },
  lights = { { type = "constant", radiance = 1 } },
  materials = { m = { type = "lambert", reflectance = {0.25, 0.5, 0.75} } },
  shapes = { { type = "sphere", radius = 1, material = "m" TANGENT } },
}"#;

fn aovs(tangent: &str) -> Vec<lustre::film::Image> {
    let dir = tempfile::tempdir().unwrap();
    let path = write(dir.path(), "s.lua", &SCENE.replace("TANGENT", tangent));
    let l = load(&path, &LoadOptions::default()).unwrap();
    let opts = RenderOptions {
        spp: 4,
        seed: 0,
        filter: l.film.filter,
        progress: false,
    };
    let list = [Aov::Tangent, Aov::Normal, Aov::Uv, Aov::Albedo, Aov::Depth];
    render_aovs(&l.scene, &l.camera, 33, 33, &opts, &list)
}

fn close(a: Rgb, b: Rgb, tol: f32) -> bool {
    (a - b).abs().max_element() < tol
}

#[test]
fn first_hit_quantities_match_the_analytic_sphere() {
    let img = aovs("");
    let (t, n, uv, albedo, depth) = (&img[0], &img[1], &img[2], &img[3], &img[4]);
    // Pixels are ~0.085 wide at the centre; 4 jittered samples average to within 1e-2.
    let c = (16, 16);
    assert!(
        close(n.get(c.0, c.1), Vec3::Y, 1e-2),
        "normal {}",
        n.get(c.0, c.1)
    );
    // ∂p/∂u at φ = 90° is −x (azimuthal, counter-clockwise about +z).
    assert!(
        close(t.get(c.0, c.1), -Vec3::X, 1e-2),
        "tangent {}",
        t.get(c.0, c.1)
    );
    assert!(
        close(uv.get(c.0, c.1), Rgb::new(0.25, 0.5, 0.0), 5e-3),
        "uv {}",
        uv.get(c.0, c.1)
    );
    assert!(close(albedo.get(c.0, c.1), Rgb::new(0.25, 0.5, 0.75), 1e-6));
    assert!(
        (depth.get(c.0, c.1).x - 7.0).abs() < 1e-3,
        "depth {}",
        depth.get(c.0, c.1)
    );
    // Misses are zero; inside the disc the averaged frame stays (nearly) unit and orthogonal.
    assert_eq!(n.get(0, 0), Rgb::ZERO);
    assert_eq!(albedo.get(0, 0), Rgb::ZERO);
    for y in 10..23 {
        for x in 10..23 {
            let (tv, nv) = (t.get(x, y), n.get(x, y));
            assert!((tv.length() - 1.0).abs() < 1e-2 && (nv.length() - 1.0).abs() < 1e-2);
            assert!(tv.dot(nv).abs() < 1e-2, "({x}, {y}): t·n = {}", tv.dot(nv));
            // Higher pixels (smaller y) see larger z: v = θ/π decreases upwards.
            if y > 10 {
                assert!(uv.get(x, y).y > uv.get(x, y - 1).y);
            }
        }
    }
}

#[test]
fn the_tangent_override_shows_in_the_tangent_aov() {
    // Turning the tangent by 90° about the normal gives the binormal n × t = y × (−x) = +z.
    for tangent in [
        ", tangent = 90",
        ", frame_map = { type = \"rotate\", angle = 90 }",
    ] {
        let img = aovs(tangent);
        let t = img[0].get(16, 16);
        assert!(close(t, Vec3::Z, 1e-2), "{tangent}: tangent {t}");
        assert!(close(img[1].get(16, 16), Vec3::Y, 1e-2), "normal unchanged");
    }
}

#[test]
fn render_writes_aovs_beside_the_image() {
    let dir = tempfile::tempdir().unwrap();
    let path = write(dir.path(), "s.lua", &SCENE.replace("TANGENT", ""));
    let out = dir.path().join("img.png");
    let run = |aov: &str| {
        Command::new(env!("CARGO_BIN_EXE_lustre"))
            .args([
                "render",
                path.to_str().unwrap(),
                "-o",
                out.to_str().unwrap(),
            ])
            .args(["--spp", "2", "--quiet", "--aov", aov])
            .output()
            .unwrap()
    };
    let ok = run("tangent,normal,uv,albedo");
    assert!(
        ok.status.success(),
        "{}",
        String::from_utf8_lossy(&ok.stderr)
    );
    for name in ["tangent", "normal", "uv", "albedo"] {
        let img = output::read(&dir.path().join(format!("img.{name}.exr"))).unwrap();
        assert_eq!((img.width, img.height), (33, 33), "{name}");
    }
    let n = output::read(&dir.path().join("img.normal.exr")).unwrap();
    assert!(
        close(n.get(16, 16), Vec3::Y, 2e-2),
        "EXR keeps signed values"
    );
    assert!(
        output::read(&dir.path().join("img.tangent.exr"))
            .unwrap()
            .get(16, 16)
            .x
            < -0.9
    );
    let bad = run("normal,tangnet");
    assert_eq!(bad.status.code(), Some(1));
    let err = String::from_utf8_lossy(&bad.stderr);
    assert!(
        err.contains("unknown AOV \"tangnet\"") && err.contains("tangent"),
        "{err}"
    );
}
