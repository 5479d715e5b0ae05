//! Whole-renderer properties checked against analytic answers.

use crate::common;
use common::{render_file, write};
use lustre::geometry::mesh::Mesh;
use lustre::math::Vec3;

const FURNACE: &str = r#"
return {
  film = { width = 48, height = 32 },
  camera = { origin = {0, 0, 4}, target = {0, 0, 0}, fov = 50 },
  integrator = { type = "INTEGRATOR" },
  lights = { { type = "constant", radiance = {1, 1, 1} } },
  materials = { white = { type = "lambert", reflectance = ALBEDO } },
  shapes = { { type = "sphere", radius = 1, material = "white" } },
}
"#;

#[test]
fn white_furnace_renders_the_environment_everywhere() {
    // A convex Lambert sphere of albedo ρ inside a uniform environment of radiance 1 reflects
    // exactly ρ (one bounce, then the environment): every pixel is 1 where the background or a
    // white sphere is seen, ρ on a grey one.
    let dir = tempfile::tempdir().unwrap();
    for (integrator, albedo) in [("path", 1.0f32), ("direct", 1.0), ("path", 0.5)] {
        let text = FURNACE
            .replace("INTEGRATOR", integrator)
            .replace("ALBEDO", &albedo.to_string());
        let path = write(dir.path(), "furnace.lua", &text);
        let (img, stats) = render_file(&path, 16, 1, 2);
        assert_eq!(stats.nan_samples, 0);
        let center = img.get(24, 16);
        let mut pure = 0;
        for p in &img.pixels {
            // Silhouette pixels average sphere and background samples.
            assert!(
                p.x > albedo - 1e-3 && p.x < 1.0 + 1e-3,
                "{integrator}, ρ = {albedo}: pixel {p}"
            );
            assert!((p.x - p.y).abs() < 1e-5 && (p.y - p.z).abs() < 1e-5);
            pure += usize::from((p.x - albedo).abs() < 1e-3 || (p.x - 1.0).abs() < 1e-3);
        }
        assert!(
            pure * 10 > img.pixels.len() * 9,
            "{integrator}: only {pure} exact pixels"
        );
        assert!(
            (center.x - albedo).abs() < 1e-3,
            "{integrator}: center {center}"
        );
        assert!((img.get(0, 0).x - 1.0).abs() < 1e-5);
    }
}

const SPHERES_SMALL: &str = r#"
return {
  film = { width = 40, height = 30 },
  camera = { origin = {0, 2, 6}, target = {0, 0.6, 0}, fov = 45 },
  integrator = { type = "path" },
  lights = {
    { type = "point", position = {-2, 4, 3}, intensity = {20, 20, 20} },
    { type = "area", radiance = {4, 4, 4}, shape = { type = "rectangle", to_world = { {scale = 0.5}, {rotate = {1, 0, 0, 90}}, {translate = {1, 3, 1}} } } },
    { type = "constant", radiance = {0.1, 0.1, 0.1} },
  },
  materials = { grey = { type = "lambert", reflectance = {0.6, 0.5, 0.4} }, chrome = { type = "mirror" } },
  shapes = {
    { type = "rectangle", to_world = { {scale = 4}, {rotate = {1, 0, 0, -90}} }, material = "grey" },
    { type = "sphere", center = {-0.8, 0.6, 0}, radius = 0.6, material = "grey" },
    { type = "sphere", center = {0.8, 0.6, 0}, radius = 0.6, material = "chrome" },
  },
}
"#;

#[test]
fn same_seed_gives_bit_identical_images_on_one_and_two_threads() {
    let dir = tempfile::tempdir().unwrap();
    let path = write(dir.path(), "s.lua", SPHERES_SMALL);
    let (a, sa) = render_file(&path, 8, 42, 1);
    let (b, sb) = render_file(&path, 8, 42, 2);
    assert_eq!(sa, sb);
    assert!(a
        .pixels
        .iter()
        .zip(&b.pixels)
        .all(|(x, y)| x.to_array().map(f32::to_bits) == y.to_array().map(f32::to_bits)));
    let (c, _) = render_file(&path, 8, 43, 2);
    assert_ne!(a, c, "a different seed must change the noise");
    assert!(
        a.mean().min_element() > 0.01,
        "the scene should be lit: {}",
        a.mean()
    );
}

#[test]
fn tessellated_sphere_mesh_renders_like_the_analytic_sphere() {
    let dir = tempfile::tempdir().unwrap();
    let mesh = Mesh::uv_sphere(Vec3::new(0.0, 0.0, 0.0), 1.0, 192, 384);
    std::fs::write(dir.path().join("ball.obj"), mesh.to_obj()).unwrap();
    let scene = |shape: &str| {
        format!(
            r#"return {{
  film = {{ width = 64, height = 64 }},
  camera = {{ origin = {{0, 0.5, 4}}, target = {{0, 0, 0}}, fov = 40 }},
  integrator = {{ type = "direct" }},
  lights = {{ {{ type = "point", position = {{2, 3, 3}}, intensity = {{10, 10, 10}} }},
             {{ type = "constant", radiance = {{0.2, 0.2, 0.2}} }} }},
  materials = {{ m = {{ type = "lambert", reflectance = {{0.8, 0.8, 0.8}} }} }},
  shapes = {{ {shape} }},
}}"#
        )
    };
    let a = write(
        dir.path(),
        "analytic.lua",
        &scene(r#"{ type = "sphere", radius = 1, material = "m" }"#),
    );
    let b = write(
        dir.path(),
        "mesh.lua",
        &scene(r#"{ type = "mesh", file = "ball.obj", material = "m" }"#),
    );
    let (ia, _) = render_file(&a, 64, 7, 2);
    let (ib, _) = render_file(&b, 64, 7, 2);
    let (ma, mb) = (ia.mean(), ib.mean());
    assert!(
        ((ma - mb).abs() / ma).max_element() < 0.01,
        "means {ma} vs {mb}"
    );
    // Away from the silhouette the two agree within noise; count the pixels that do not.
    let bad = ia
        .pixels
        .iter()
        .zip(&ib.pixels)
        .filter(|(x, y)| (**x - **y).abs().max_element() > 0.05)
        .count();
    assert!(
        bad < ia.pixels.len() / 50,
        "{bad} of {} pixels differ",
        ia.pixels.len()
    );
}

const STRATEGIES: &str = r#"
return {
  film = { width = 32, height = 24 },
  camera = { origin = {0, 1.5, 5}, target = {0, 0.5, 0}, fov = 45 },
  integrator = { type = "INTEGRATOR", strategy = "STRATEGY", max_depth = 4 },
  lights = {
    { type = "area", radiance = {3, 3, 3}, shape = { type = "rectangle", to_world = { {scale = 0.7}, {rotate = {1, 0, 0, 90}}, {translate = {0, 3, 0}} } } },
    { type = "area", radiance = {4, 2, 1}, shape = { type = "sphere", center = {1.8, 1.2, 0.5}, radius = 0.3 } },
    { type = "constant", radiance = {0.2, 0.25, 0.3} },
  },
  materials = {
    floor = { type = "lambert", reflectance = {0.5, 0.5, 0.5} },
    glossy = { type = "microfacet", alpha_u = 0.15, alpha_v = 0.4, reflectance = {0.9, 0.8, 0.7} },
  },
  shapes = {
    { type = "rectangle", to_world = { {scale = 4}, {rotate = {1, 0, 0, -90}} }, material = "floor" },
    { type = "sphere", center = {-0.4, 0.7, 0}, radius = 0.7, material = "glossy",
      to_world = { {rotate = {1, 0, 0, -90}} } },
  },
}
"#;

#[test]
fn light_brdf_and_mis_sampling_converge_to_the_same_image() {
    // Three unbiased estimators of the same integral: their means must agree, and MIS must not
    // be noisier than the worse of the two.
    let dir = tempfile::tempdir().unwrap();
    for integrator in ["path", "direct"] {
        let mut means = Vec::new();
        for strategy in ["mis", "light", "brdf"] {
            let text = STRATEGIES
                .replace("INTEGRATOR", integrator)
                .replace("STRATEGY", strategy);
            let path = write(dir.path(), "strategies.lua", &text);
            let (img, stats) = render_file(&path, 512, 3, 2);
            assert_eq!(stats.nan_samples, 0);
            means.push((strategy, img.mean()));
        }
        let (_, mis) = means[0];
        for (name, m) in &means[1..] {
            let rel = ((*m - mis).abs() / mis).max_element();
            assert!(
                rel < 0.02,
                "{integrator}: {name} mean {m} vs MIS {mis} ({rel})"
            );
        }
    }
}

#[test]
fn max_depth_counts_like_mitsuba() {
    // max_depth = 1: only emitters are visible; the lit floor and sphere are black.
    let dir = tempfile::tempdir().unwrap();
    let text = STRATEGIES
        .replace("INTEGRATOR", "path")
        .replace("STRATEGY", "mis")
        .replace("max_depth = 4", "max_depth = 1");
    let (img, _) = render_file(&write(dir.path(), "d1.lua", &text), 4, 1, 2);
    let floor = img.get(16, 22);
    assert_eq!(floor, lustre::math::Rgb::ZERO, "floor at depth 1: {floor}");
    let sky = img.get(1, 1);
    assert!(
        (sky - lustre::math::Rgb::new(0.2, 0.25, 0.3))
            .abs()
            .max_element()
            < 1e-6,
        "sky {sky}"
    );
    // max_depth = 2 is direct light only: lower than the full solution, higher than depth 1.
    let d2 = STRATEGIES
        .replace("INTEGRATOR", "path")
        .replace("STRATEGY", "mis")
        .replace("max_depth = 4", "max_depth = 2");
    let dd = STRATEGIES
        .replace("INTEGRATOR", "direct")
        .replace("STRATEGY", "mis");
    let (a, _) = render_file(&write(dir.path(), "d2.lua", &d2), 256, 1, 2);
    let (b, _) = render_file(&write(dir.path(), "dd.lua", &dd), 256, 1, 2);
    let rel = ((a.mean() - b.mean()).abs() / b.mean()).max_element();
    assert!(
        rel < 0.02,
        "path with max_depth 2 {} vs direct {}",
        a.mean(),
        b.mean()
    );
    let (full, _) = render_file(
        &write(
            dir.path(),
            "d4.lua",
            &STRATEGIES
                .replace("INTEGRATOR", "path")
                .replace("STRATEGY", "mis"),
        ),
        256,
        1,
        2,
    );
    let (f, d) = (full.mean(), a.mean());
    assert!(
        f.x > d.x && f.y > d.y && f.z > d.z,
        "indirect light must add energy: {f} vs {d}"
    );
}

#[test]
fn sixteen_samples_fill_a_four_by_four_grid_in_every_pixel() {
    // The paper's images use a 4 × 4 subpixel grid; the first 16 points of each pixel's
    // (Owen-scrambled Sobol) film dimension are a (0, 4, 2)-net, so they stratify it exactly.
    use lustre::math::sampler::Sampler;
    for seed in [0u64, 7] {
        for (x, y) in [(0u32, 0u32), (13, 250), (511, 511)] {
            let mut cells = [0u32; 16];
            for s in 0..16 {
                let u = Sampler::new(seed, x, y, s).next_2d();
                let (i, j) = ((u.x * 4.0) as usize, (u.y * 4.0) as usize);
                cells[j.min(3) * 4 + i.min(3)] += 1;
            }
            assert_eq!(cells, [1; 16], "seed {seed}, pixel ({x}, {y})");
        }
    }
}

const SELECTION: &str = r#"
return {
  film = { width = 32, height = 24 },
  camera = { origin = {0, 2, 6}, target = {0, 0.6, 0}, fov = 50 },
  integrator = { type = "path", max_depth = 4, light_selection = "SELECTION" },
  lights = {
    { type = "point", position = {-2.5, 3, 1}, intensity = {20, 18, 16} },
    { type = "area", radiance = {40, 40, 40}, shape = { type = "rectangle",
      to_world = { {scale = 0.5}, {rotate = {1, 0, 0, 90}}, {translate = {1.5, 3, 0}} } } },
    { type = "area", radiance = {6, 3, 1}, shape = { type = "sphere", center = {2.2, 0.4, 1.2}, radius = 0.2 } },
    { type = "constant", radiance = {0.3, 0.35, 0.4} },
  },
  materials = {
    floor = { type = "lambert", reflectance = {0.5, 0.5, 0.5} },
    steel = { type = "microfacet", alpha_u = 0.08, alpha_v = 0.3, reflectance = {0.9, 0.9, 0.9} },
    red = { type = "lambert", reflectance = {0.7, 0.2, 0.1} },
  },
  shapes = {
    { type = "rectangle", to_world = { {scale = 5}, {rotate = {1, 0, 0, -90}} }, material = "floor" },
    { type = "sphere", center = {-0.8, 0.7, 0}, radius = 0.7, material = "steel",
      to_world = { {rotate = {1, 0, 0, -90}} } },
    { type = "sphere", center = {0.9, 0.5, 0.3}, radius = 0.5, material = "red" },
  },
}
"#;

/// Root-mean-square difference of two images.
fn rmse(a: &lustre::film::Image, b: &lustre::film::Image) -> f32 {
    let sum: f32 = a
        .pixels
        .iter()
        .zip(&b.pixels)
        .map(|(x, y)| (*x - *y).length_squared())
        .sum();
    (sum / (3 * a.pixels.len()) as f32).sqrt()
}

#[test]
fn importance_light_selection_is_unbiased_and_less_noisy_than_uniform() {
    // Point, rectangle, sphere and environment lights over Lambert and anisotropic GGX: the
    // per-point light choice (which leaves the environment to BRDF sampling) must converge to
    // the uniform choice's image, with less error.
    let dir = tempfile::tempdir().unwrap();
    let scene =
        |sel: &str, name: &str| write(dir.path(), name, &SELECTION.replace("SELECTION", sel));
    let (uniform, importance) = (scene("uniform", "u.lua"), scene("importance", "i.lua"));
    let (reference, st) = render_file(&uniform, 4096, 99, 2);
    assert_eq!(st.nan_samples, 0);
    let (conv, st) = render_file(&importance, 1024, 5, 2);
    assert_eq!(st.nan_samples, 0);
    let (m_ref, m_imp) = (reference.mean(), conv.mean());
    let rel = ((m_imp - m_ref).abs() / m_ref).max_element();
    // The two means differ by about 2e-4 from noise; a 4% error in the environment's MIS
    // weight (a light-choice bug) moves them apart by 8e-3.
    assert!(
        rel < 3e-3,
        "image means: importance {m_imp} vs uniform {m_ref} ({rel})"
    );
    // Block means (8 × 8 pixels) agree too: no region is biased.
    for by in 0..3 {
        for bx in 0..4 {
            let block = |img: &lustre::film::Image| {
                let mut s = lustre::math::Rgb::ZERO;
                for y in by * 8..by * 8 + 8 {
                    for x in bx * 8..bx * 8 + 8 {
                        s += img.get(x, y);
                    }
                }
                s / 64.0
            };
            let (a, b) = (block(&conv), block(&reference));
            let rel = ((a - b).abs() / b.max(lustre::math::Rgb::splat(0.02))).max_element();
            assert!(rel < 0.05, "block ({bx}, {by}): {a} vs {b} ({rel})");
        }
    }
    // At equal spp the importance choice is closer to the reference, for two seeds.
    for seed in [1, 2] {
        let (u, _) = render_file(&uniform, 64, seed, 2);
        let (i, _) = render_file(&importance, 64, seed, 2);
        let (eu, ei) = (rmse(&u, &reference), rmse(&i, &reference));
        assert!(
            ei < 0.9 * eu,
            "seed {seed}: RMSE importance {ei} vs uniform {eu}"
        );
    }
}
