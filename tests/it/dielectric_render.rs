//! Renders through dielectric interfaces: a smooth glass slab in front of an emitter transmits
//! (1 − F)/(1 + F) at normal viewing (the series of internal reflections of two parallel
//! interfaces, the radiance scalings 1/η² and η² cancelling), and a rough interface with
//! lights on both sides renders the same with BSDF sampling only, light sampling only and MIS,
//! whichever light selection (next-event estimation counts lights behind a transmitting
//! surface).

use crate::common::{render_file, write};
use lustre::brdf::dielectric::fresnel;
use lustre::film::Image;

fn mean(img: &Image) -> f64 {
    img.pixels.iter().map(|p| p.x as f64).sum::<f64>() / img.pixels.len() as f64
}

fn slab(ior: f64, rough: bool) -> String {
    let material = if rough {
        // Nearly smooth: the same answer up to the roughness's spread (none at α = 1e-4).
        format!(r#"{{ type = "rough_dielectric", alpha = 1e-4, ior = {ior} }}"#)
    } else {
        format!(r#"{{ type = "dielectric", int_ior = {ior} }}"#)
    };
    format!(
        r#"return {{
  film = {{ width = 32, height = 32 }},
  camera = {{ type = "perspective", origin = {{0, 0, 5}}, target = {{0, 0, 0}}, up = {{0, 1, 0}}, fov = 4 }},
  integrator = {{ type = "path", max_depth = 64 }},
  lights = {{ {{ type = "area", radiance = {{1, 1, 1}},
               shape = {{ type = "rectangle", to_world = {{ {{scale = 3}}, {{translate = {{0, 0, -2}}}} }} }} }} }},
  materials = {{ glass = {material} }},
  shapes = {{
    {{ type = "rectangle", material = "glass", to_world = {{ {{scale = 2}}, {{translate = {{0, 0, 0.1}}}} }} }},
    {{ type = "rectangle", material = "glass",
       to_world = {{ {{scale = 2}}, {{rotate = {{1, 0, 0, 180}}}}, {{translate = {{0, 0, -0.1}}}} }} }},
  }},
}}"#
    )
}

#[test]
fn a_glass_slab_transmits_one_minus_f_over_one_plus_f() {
    let dir = tempfile::tempdir().unwrap();
    for (ior, rough) in [(1.5, false), (2.4, false), (1.5, true)] {
        let path = write(dir.path(), "slab.lua", &slab(ior, rough));
        let (img, _) = render_file(&path, 256, 3, 2);
        let (f, _) = fresnel(1.0, ior);
        let want = (1.0 - f) / (1.0 + f);
        let got = mean(&img);
        // 262 144 paths that each bring 0 or 1: σ ≈ 5e-4.
        assert!(
            (got - want).abs() < 3e-3,
            "ior {ior}, rough {rough}: {got} vs (1 − F)/(1 + F) = {want}"
        );
        // Without the interfaces' radiance scalings cancelling, the answer would be off by η².
        assert!(img.pixels.iter().all(|p| p.is_finite()));
    }
}

fn frosted(strategy: &str, selection: &str) -> String {
    format!(
        r#"return {{
  film = {{ width = 24, height = 24 }},
  camera = {{ type = "perspective", origin = {{0, 0, 3}}, target = {{0, 0, 0}}, up = {{0, 1, 0}}, fov = 30 }},
  integrator = {{ type = "path", max_depth = 8, strategy = "{strategy}", light_selection = "{selection}" }},
  lights = {{
    {{ type = "area", radiance = {{4, 4, 4}},
       shape = {{ type = "rectangle", to_world = {{ {{scale = 0.6}}, {{translate = {{0.3, 0, -1}}}} }} }} }},
    {{ type = "area", radiance = {{3, 3, 3}},
       shape = {{ type = "rectangle",
                  to_world = {{ {{scale = 0.5}}, {{rotate = {{0, 1, 0, 210}}}}, {{translate = {{-1.2, 0, 1.5}}}} }} }} }},
    {{ type = "constant", radiance = {{0.1, 0.1, 0.1}} }},
  }},
  materials = {{ frosted = {{ type = "rough_dielectric", alpha_u = 0.2, alpha_v = 0.4, int_ior = 1.5 }} }},
  shapes = {{ {{ type = "rectangle", material = "frosted", to_world = {{ {{scale = 3}} }} }} }},
}}"#
    )
}

#[test]
fn next_event_estimation_through_a_rough_interface_agrees_with_bsdf_sampling() {
    let dir = tempfile::tempdir().unwrap();
    let run = |strategy: &str, selection: &str, spp: u32| {
        let path = write(
            dir.path(),
            &format!("{strategy}_{selection}.lua"),
            &frosted(strategy, selection),
        );
        let (img, _) = render_file(&path, spp, 11, 2);
        assert!(img.pixels.iter().all(|p| p.is_finite()));
        mean(&img)
    };
    let reference = run("brdf", "uniform", 1024);
    for (strategy, selection) in [
        ("mis", "importance"),
        ("mis", "tree"),
        ("mis", "uniform"),
        ("light", "importance"),
        ("light", "tree"),
    ] {
        let got = run(strategy, selection, 256);
        assert!(
            (got / reference - 1.0).abs() < 0.02,
            "{strategy}/{selection}: {got} vs BSDF sampling {reference}"
        );
    }
}
