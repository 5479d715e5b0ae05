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

/// The mean of each 8 × 8 block of pixels.
fn block_means(img: &lustre::film::Image) -> Vec<lustre::math::Rgb> {
    let mut out = Vec::new();
    for by in 0..img.height / 8 {
        for bx in 0..img.width / 8 {
            let mut s = lustre::math::Rgb::ZERO;
            for y in by * 8..by * 8 + 8 {
                for x in bx * 8..bx * 8 + 8 {
                    s += img.get(x, y);
                }
            }
            out.push(s / 64.0);
        }
    }
    out
}

#[test]
fn light_brdf_and_mis_sampling_converge_to_the_same_image() {
    // Three unbiased estimators of the same integral: their 8 × 8 block means must agree within
    // the noise, and MIS must be no noisier than either (it is ten times less noisy here, where
    // the glossy sphere suits BRDF sampling and the floor light sampling). Each strategy renders
    // twice (512 spp, seeds 3 and 4): the pair's mean is the estimate, and its difference gives
    // the noise, per pixel E[(a − b)²] = 2σ², so a block mean of the pair has variance
    // Σ (a − b)² / 4 / 64². A block agrees when |light − MIS| ≤ 5σ of that difference (plus
    // 1e-5 for blocks of sky, which are exact); the largest seen is 3.0σ. Area-light samples
    // with 3% too much radiance (tried as a mutation) put the BRDF strategy's floor blocks 5.6σ
    // from MIS's, and fail; at 256 spp they were only 3.3σ away, which is why it is 512.
    use lustre::math::Rgb;
    let dir = tempfile::tempdir().unwrap();
    for integrator in ["path", "direct"] {
        let mut runs = Vec::new();
        for strategy in ["mis", "light", "brdf"] {
            let text = STRATEGIES
                .replace("INTEGRATOR", integrator)
                .replace("STRATEGY", strategy);
            let path = write(dir.path(), "strategies.lua", &text);
            let (a, sa) = render_file(&path, 512, 3, 2);
            let (b, sb) = render_file(&path, 512, 4, 2);
            assert_eq!(sa.nan_samples + sb.nan_samples, 0);
            let mean: Vec<Rgb> = block_means(&a)
                .iter()
                .zip(&block_means(&b))
                .map(|(x, y)| (*x + *y) * 0.5)
                .collect();
            let mut d2 = lustre::film::Image::new(a.width, a.height);
            for ((o, x), y) in d2.pixels.iter_mut().zip(&a.pixels).zip(&b.pixels) {
                *o = (*x - *y) * (*x - *y);
            }
            let var: Vec<Rgb> = block_means(&d2).iter().map(|v| *v / 256.0).collect();
            let noise: f32 = d2.pixels.iter().map(|p| p.element_sum()).sum();
            runs.push((strategy, mean, var, noise));
        }
        let (_, mis, mis_var, mis_noise) = &runs[0];
        // The block-channels where `blocks` scaled by `k` differs from MIS by more than 5σ.
        let disagree = |blocks: &[Rgb], var: &[Rgb], k: f32| {
            let mut bad = Vec::new();
            for (i, (m, r)) in blocks.iter().zip(mis).enumerate() {
                let sigma = (var[i] + mis_var[i]).to_array().map(f32::sqrt);
                let (m, r) = ((*m * k).to_array(), r.to_array());
                for c in 0..3 {
                    if (m[c] - r[c]).abs() > 5.0 * sigma[c] + 1e-5 {
                        bad.push(format!("block {i}, channel {c}: {} vs MIS {}", m[c], r[c]));
                    }
                }
            }
            bad
        };
        for (name, blocks, var, noise) in &runs[1..] {
            let bad = disagree(blocks, var, 1.0);
            assert!(bad.is_empty(), "{integrator}, {name}:\n{}", bad.join("\n"));
            // The noise is low enough for that to mean something: 5σ is under 4% of every
            // block's mean (2.5% at most, measured), so a 4% bias anywhere fails, and a 2% bias
            // of the whole estimate fails in some block.
            for (i, (v, r)) in var.iter().zip(mis).enumerate() {
                let rel = 5.0 * (*v + mis_var[i]).x.sqrt() / r.x.max(1e-3);
                assert!(
                    rel < 0.04,
                    "{integrator}, {name}, block {i}: 5σ is {rel} of the mean"
                );
            }
            assert!(
                !disagree(blocks, var, 1.02).is_empty(),
                "{integrator}, {name}: a 2% bias would pass"
            );
            assert!(
                mis_noise <= noise,
                "{integrator}: MIS noise {mis_noise} above {name}'s {noise}"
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

const POINT_PLANE: &str = r#"
return {
  film = { width = 128, height = 96, filter = "box" },
  camera = { origin = {0.3, 5, 1.5}, target = {0, 0, 0}, up = {0, 1, 0}, fov = 50 },
  integrator = INTEGRATOR,
  lights = { { type = "point", position = {0.6, 2, -0.4}, intensity = {12, 8, 5} } },
  materials = { m = { type = "lambert", reflectance = {0.8, 0.5, 0.3} } },
  shapes = { { type = "rectangle", to_world = { {scale = 60}, {rotate = {1, 0, 0, -90}} },
               material = "m" } },
}
"#;

/// The film width of [`POINT_PLANE`].
const W: usize = 128;
/// The film height of [`POINT_PLANE`].
const H: usize = 96;

/// The Lambert plane y = 0 under the point light of [`POINT_PLANE`], computed here in f64
/// without the renderer: the camera ray through film point `(fx, fy)` (pixels from the top-left
/// corner; Mitsuba's perspective camera with the fov along x) meets the plane at p, and the
/// radiance there is L = ρ/π · I cos θ / d², with d the distance from p to the light and θ the
/// angle between the normal +y and the direction to the light. Returns L, d and cos θ.
fn point_plane_radiance(fx: f64, fy: f64) -> ([f64; 3], f64, f64) {
    type V = [f64; 3];
    let sub = |a: V, b: V| [a[0] - b[0], a[1] - b[1], a[2] - b[2]];
    let dot = |a: V, b: V| a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
    let cross = |a: V, b: V| {
        [
            a[1] * b[2] - a[2] * b[1],
            a[2] * b[0] - a[0] * b[2],
            a[0] * b[1] - a[1] * b[0],
        ]
    };
    let unit = |a: V| {
        let l = dot(a, a).sqrt();
        [a[0] / l, a[1] / l, a[2] / l]
    };
    let (w, h) = (W as f64, H as f64);
    let (origin, light) = ([0.3, 5.0, 1.5], [0.6, 2.0, -0.4]);
    let (intensity, rho) = ([12.0, 8.0, 5.0], [0.8, 0.5, 0.3]);
    let forward = unit(sub([0.0; 3], origin));
    let right = unit(cross(forward, [0.0, 1.0, 0.0]));
    let up = cross(right, forward);
    let tx = (50f64.to_radians() / 2.0).tan();
    let ty = tx * h / w;
    let (sx, sy) = ((2.0 * fx / w - 1.0) * tx, (1.0 - 2.0 * fy / h) * ty);
    let dir: V = std::array::from_fn(|i| forward[i] + sx * right[i] + sy * up[i]);
    let t = -origin[1] / dir[1];
    assert!(t > 0.0, "the camera sees the plane in every pixel");
    let p: V = std::array::from_fn(|i| origin[i] + t * dir[i]);
    let to_light = sub(light, p);
    let d2 = dot(to_light, to_light);
    let cos = to_light[1] / d2.sqrt();
    let l = std::array::from_fn(|c| rho[c] / std::f64::consts::PI * intensity[c] * cos / d2);
    (l, d2.sqrt(), cos)
}

/// For every pixel of the [`POINT_PLANE`] film, the analytic radiance's least and greatest value
/// over the pixel (on a 9 × 9 grid that includes its edges) and its mean over the pixel (8 × 8
/// midpoints), per channel.
fn point_plane_pixels() -> Vec<[[f64; 3]; 3]> {
    const N: usize = 8;
    let mut out = Vec::new();
    for y in 0..H {
        for x in 0..W {
            let mut lo = [f64::INFINITY; 3];
            let mut hi = [0.0f64; 3];
            let mut mean = [0.0f64; 3];
            for j in 0..=N {
                for i in 0..=N {
                    let (fx, fy) = (
                        x as f64 + i as f64 / N as f64,
                        y as f64 + j as f64 / N as f64,
                    );
                    let (l, ..) = point_plane_radiance(fx, fy);
                    for c in 0..3 {
                        lo[c] = lo[c].min(l[c]);
                        hi[c] = hi[c].max(l[c]);
                    }
                    if i < N && j < N {
                        let (l, ..) = point_plane_radiance(
                            x as f64 + (i as f64 + 0.5) / N as f64,
                            y as f64 + (j as f64 + 0.5) / N as f64,
                        );
                        for c in 0..3 {
                            mean[c] += l[c] / (N * N) as f64;
                        }
                    }
                }
            }
            out.push([lo, hi, mean]);
        }
    }
    out
}

/// How far `img` is from the closed form: the pixel channels outside the analytic range over
/// their footprint (widened by 1e-4 for f32 rounding), and the largest relative difference of a
/// channel's total over the film from the analytic integral.
fn point_plane_errors(img: &[[f64; 3]], analytic: &[[[f64; 3]; 3]]) -> (usize, f64) {
    let outside = img
        .iter()
        .zip(analytic)
        .map(|(p, [lo, hi, _])| {
            (0..3)
                .filter(|&c| p[c] < lo[c] * (1.0 - 1e-4) || p[c] > hi[c] * (1.0 + 1e-4))
                .count()
        })
        .sum();
    let total = (0..3)
        .map(|c| {
            let rendered: f64 = img.iter().map(|p| p[c]).sum();
            let exact: f64 = analytic.iter().map(|a| a[2][c]).sum();
            (rendered / exact - 1.0).abs()
        })
        .fold(0.0, f64::max);
    (outside, total)
}

#[test]
fn a_lambert_plane_under_a_point_light_matches_the_closed_form_in_every_pixel() {
    // Direct light only and no environment, so each pixel is the box-filtered average of
    // L = ρ/π · I cos θ / d² over the camera samples in it. It must lie within the analytic
    // range of L over the pixel's footprint: a true bound for any box-filtered estimator, with
    // no tolerance but f32 rounding. And each channel's total over the film must equal the
    // analytic integral: the per-pixel quadrature errors of the camera samples cancel. They
    // leave 5e-7 here; even independent uniform samples would leave about 2e-5, so a 1e-4
    // bound catches any wrong factor above 0.01%.
    let analytic = point_plane_pixels();
    // The ranges are narrow enough to mean something: under 6% of the pixel's mean everywhere
    // (3.4% in the median pixel), while d runs from 2 to 4.3 and cos θ from 1 to 0.46 over the
    // film, so L varies by a factor of 10.
    let widest = analytic
        .iter()
        .flat_map(|[lo, hi, m]| (0..3).map(move |c| (hi[c] - lo[c]) / m[c]))
        .fold(0.0, f64::max);
    assert!(widest < 0.06, "widest range {widest}");
    let dir = tempfile::tempdir().unwrap();
    for integrator in [
        r#"{ type = "direct" }"#,
        r#"{ type = "path", max_depth = 2 }"#,
    ] {
        let path = write(
            dir.path(),
            "point.lua",
            &POINT_PLANE.replace("INTEGRATOR", integrator),
        );
        let (img, stats) = render_file(&path, 16, 1, 2);
        assert_eq!(stats.nan_samples, 0);
        let px: Vec<[f64; 3]> = img
            .pixels
            .iter()
            .map(|p| p.to_array().map(f64::from))
            .collect();
        let (outside, total) = point_plane_errors(&px, &analytic);
        let first = (0..px.len()).find(|&i| point_plane_errors(&px[i..=i], &analytic[i..=i]).0 > 0);
        assert!(
            outside == 0,
            "{integrator}: {outside} pixel channels outside the analytic range; the first, \
             at {:?}: {:?}, range {:?}",
            first.map(|i| (i % W, i / W)),
            first.map(|i| px[i]),
            first.map(|i| &analytic[i][..2])
        );
        assert!(
            total < 1e-4,
            "{integrator}: the film's total is off by {total}"
        );
        // The checks have power: the usual wrong factors fail both in (nearly) every pixel, and
        // a 0.1% error fails the total.
        let scaled = |f: &dyn Fn(usize) -> f64| {
            let s: Vec<[f64; 3]> = px
                .iter()
                .enumerate()
                .map(|(i, p)| p.map(|v| v * f(i)))
                .collect();
            point_plane_errors(&s, &analytic)
        };
        let centre = |i: usize| point_plane_radiance((i % W) as f64 + 0.5, (i / W) as f64 + 0.5);
        let d = |i: usize| centre(i).1;
        let n = 3 * px.len();
        for (what, (outside, total), most) in [
            ("ρ instead of ρ/π", scaled(&|_| std::f64::consts::PI), true),
            ("1/d instead of 1/d²", scaled(&d), true),
            ("no cos θ", scaled(&|i| 1.0 / centre(i).2), true),
            ("0.1% too bright", scaled(&|_| 1.001), false),
        ] {
            assert!(
                total > 1e-4,
                "{what}: the film's total is off by only {total}"
            );
            assert!(
                !most || outside * 10 > n * 9,
                "{what}: only {outside} of {n} pixel channels fail"
            );
        }
    }
}
