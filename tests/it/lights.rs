//! Delta lights against analytic answers (a Lambert plane under a directional light reflects
//! ρ E cos θ / π, under a spot ρ I falloff / (π d²) with Mitsuba 3's falloff), and the warning for
//! lights that reach no shape.

use crate::common::{render_file, write};
use lustre::film::Image;
use lustre::load::{load, LoadOptions};

fn plane_under(light: &str) -> String {
    format!(
        r#"return {{
  film = {{ width = 33, height = 33 }},
  camera = {{ origin = {{0, 5, 0}}, target = {{0, 0, 0}}, up = {{0, 0, -1}}, fov = 43.6028 }},
  integrator = {{ type = "path", max_depth = 2 }},
  lights = {{ {light} }},
  materials = {{ grey = {{ type = "lambert", reflectance = 0.5 }} }},
  shapes = {{ {{ type = "rectangle", material = "grey",
               to_world = {{ {{scale = 10}}, {{rotate = {{1, 0, 0, -90}}}} }} }} }},
}}"#
    )
}

fn render(light: &str) -> Image {
    let dir = tempfile::tempdir().unwrap();
    let path = write(dir.path(), "scene.lua", &plane_under(light));
    let (img, stats) = render_file(&path, 4, 1, 2);
    assert_eq!(stats.nan_samples, 0);
    img
}

#[test]
fn a_directional_light_gives_irradiance_times_cosine() {
    for (dir, cos) in [
        ("{0, -1, 0}", 1.0f32),
        ("{0, -1, 1.7320508}", 0.5),
        ("{0, 1, 0}", 0.0),
    ] {
        let img = render(&format!(
            r#"{{ type = "directional", direction = {dir}, irradiance = {{2, 4, 6}} }}"#
        ));
        for p in &img.pixels {
            for (c, e) in [(p.x, 2.0), (p.y, 4.0), (p.z, 6.0)] {
                let want = 0.5 * e * cos / std::f32::consts::PI;
                assert!((c - want).abs() < 1e-4, "direction {dir}: {p} vs {want}");
            }
        }
    }
}

#[test]
fn a_spot_falls_off_as_mitsubas_between_beam_and_cutoff() {
    // Spot 2 above the plane, aimed down, cutoff 30°, beam 20°. The camera (5 above, fov chosen so
    // the image spans x, z ∈ [−2, 2]) sees the point at (x, 0, z) in pixel ((x + 2) / 4 · 33, …).
    let img = render(
        r#"{ type = "spot", position = {0, 2, 0}, target = {0, 0, 0}, up = {0, 0, 1},
             intensity = {10, 10, 10}, cutoff_angle = 30, beam_width = 20 }"#,
    );
    let mut checked = 0;
    for py in 0..33u32 {
        for px in 0..33u32 {
            // The pixel centre's point on the plane (x across, z down the image).
            let x = ((px as f32 + 0.5) / 33.0 * 2.0 - 1.0) * 2.0;
            let z = ((py as f32 + 0.5) / 33.0 * 2.0 - 1.0) * 2.0;
            let r = (x * x + z * z).sqrt();
            let angle = r.atan2(2.0).to_degrees();
            // Skip pixels whose footprint straddles the beam or cutoff edge.
            let slope = 4.0 / 33.0 * 2.0 / (4.0 + r * r) * 57.3;
            if (angle - 20.0).abs() < slope || (angle - 30.0).abs() < slope {
                continue;
            }
            let falloff = if angle <= 20.0 {
                1.0
            } else if angle >= 30.0 {
                0.0
            } else {
                (30.0 - angle) / 10.0
            };
            let d2 = 4.0 + r * r;
            let cos = 2.0 / d2.sqrt();
            let want = 0.5 * 10.0 * falloff * cos / (d2 * std::f32::consts::PI);
            let got = img.get(px, py).x;
            // Box-filtered pixels: allow the variation of the value across one pixel.
            assert!(
                (got - want).abs() <= 0.03 * want.max(0.01) + 2e-3,
                "pixel ({px}, {py}) at {angle:.1}°: {got} vs {want}"
            );
            checked += 1;
        }
    }
    assert!(checked > 800, "{checked}");
}

#[test]
fn a_light_that_reaches_no_shape_is_reported() {
    let dir = tempfile::tempdir().unwrap();
    for (light, warned) in [
        // An area light above the plane facing up (its normal is +z turned to +y): nothing lit.
        (
            r#"{ type = "area", shape = { type = "rectangle",
                 to_world = { {rotate = {1, 0, 0, -90}}, {translate = {0, 3, 0}} } } }"#,
            true,
        ),
        // Turned down with look_at: it lights the plane.
        (
            r#"{ type = "area", shape = { type = "rectangle",
                 to_world = { {look_at = { origin = {0, 3, 0}, target = {0, 0, 0}, up = {0, 0, 1} }} } } }"#,
            false,
        ),
        (
            r#"{ type = "spot", position = {0, 2, 0}, target = {0, 5, 0}, up = {0, 0, 1} }"#,
            true,
        ),
        (
            r#"{ type = "spot", position = {0, 2, 0}, target = {0, 0, 0}, up = {0, 0, 1} }"#,
            false,
        ),
        (r#"{ type = "point", position = {0, 2, 0} }"#, false),
    ] {
        let path = write(dir.path(), "scene.lua", &plane_under(light));
        let l = load(&path, &LoadOptions::default()).unwrap_or_else(|e| panic!("{e:#}"));
        assert_eq!(!l.warnings.is_empty(), warned, "{light}: {:?}", l.warnings);
        if warned {
            assert!(
                l.warnings[0].contains("scene.lua: lights[1]")
                    && l.warnings[0].contains("reaches no shape"),
                "{:?}",
                l.warnings
            );
        }
    }
}
