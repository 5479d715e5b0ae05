//! The light tree (many lights): its probabilities sum to one and match what sampling returns,
//! every light that can contribute keeps a positive probability, and the irradiance it
//! estimates from hundreds of small spheres and rectangles converges to the analytic sum, as
//! uniform choice does; renders by tree and by uniform choice agree in the mean; the reach check
//! shares a ray budget between many lights.

use crate::common::{render_file, write};
use lustre::light::reach;
use lustre::light::select::{LightChoice, Selection};
use lustre::load::{load, LoadOptions, Loaded};
use lustre::math::{luminance, Vec2, Vec3};

/// A tiny deterministic generator (xorshift64*), uniform in [0, 1).
struct Rng(u64);

impl Rng {
    fn next(&mut self) -> f32 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        ((self.0.wrapping_mul(0x2545_F491_4F6C_DD1D) >> 40) as f32) / (1u64 << 24) as f32
    }

    fn dir(&mut self) -> Vec3 {
        loop {
            let v = Vec3::new(self.next(), self.next(), self.next()) * 2.0 - Vec3::ONE;
            if v.length_squared() > 1e-3 && v.length_squared() <= 1.0 {
                return v.normalize();
            }
        }
    }
}

/// A scene: a floor and `lights` (Lua code appending to the table `L`).
fn scene_with(lights: &str, extra: &str) -> String {
    format!(
        r#"local L = {{}}
{lights}
return {{
  film = {{ width = 24, height = 24, spp = 4 }},
  camera = {{ origin = {{0, 6, 6}}, target = {{0, 0, 0}}, up = {{0, 1, 0}}, fov = 60 }},
  integrator = {{ type = "path", max_depth = 3 {extra} }},
  lights = L,
  materials = {{ grey = {{ type = "lambert", reflectance = 0.5 }} }},
  shapes = {{ {{ type = "rectangle", material = "grey",
               to_world = {{ {{scale = 12}}, {{rotate = {{1, 0, 0, -90}}}} }} }} }},
}}"#
    )
}

/// 300 lights of every finite kind, pointing every way, and a dim sky.
const MIXED: &str = r#"
local s = 1
local function rnd() s = (s * 16807) % 2147483647; return s / 2147483647 end
for k = 1, 300 do
  local x, y, z = 10 * rnd() - 5, 0.5 + 5 * rnd(), 10 * rnd() - 5
  local m = k % 4
  if m == 0 then
    L[#L + 1] = { type = "area", radiance = {1 + 9 * rnd(), 2, 3},
      shape = { type = "rectangle", to_world = { {scale = 0.05 + 0.2 * rnd()},
        {look_at = { origin = {x, y, z}, target = {x + rnd() - 0.5, y + rnd() - 0.5, z + rnd() - 0.5} }} } } }
  elseif m == 1 then
    L[#L + 1] = { type = "area", radiance = {3, 3, 1 + 20 * rnd()},
      shape = { type = "sphere", center = {x, y, z}, radius = 0.02 + 0.1 * rnd() } }
  elseif m == 2 then
    L[#L + 1] = { type = "point", position = {x, y, z}, intensity = {rnd(), 1, 1} }
  else
    L[#L + 1] = { type = "spot", position = {x, y, z}, target = {x, y - 1, z + rnd() - 0.5},
      up = {0, 0, 1}, intensity = {5, 5, 5}, cutoff_angle = 20 + 40 * rnd(), beam_width = 10 }
  end
end
L[#L + 1] = { type = "constant", radiance = {0.05, 0.05, 0.05} }
"#;

fn load_scene(text: &str) -> Loaded {
    let dir = tempfile::tempdir().unwrap();
    let path = write(dir.path(), "scene.lua", text);
    load(&path, &LoadOptions::default()).unwrap_or_else(|e| panic!("{e:#}"))
}

#[test]
fn the_tree_pmf_sums_to_one_and_matches_what_sampling_returns() {
    let l = load_scene(&scene_with(MIXED, ""));
    let scene = &l.scene;
    let tree = &scene.light_tree;
    assert_eq!(tree.len(), 300);
    assert!(tree.depth() < 64);
    let mut rng = Rng(0x9E37_79B9_7F4A_7C15);
    let mut none = 0;
    for case in 0..400 {
        let p = Vec3::new(
            12.0 * rng.next() - 6.0,
            7.0 * rng.next() - 0.5,
            12.0 * rng.next() - 6.0,
        );
        // Half the points face up, half any way.
        let n = if case % 2 == 0 { Vec3::Y } else { rng.dir() };
        let skip = case % 3 == 0;
        let pmf: Vec<f32> = (0..scene.lights.len())
            .map(|i| tree.pmf(p, n, skip, i))
            .collect();
        let sum: f32 = pmf.iter().sum();
        assert!(pmf.iter().all(|q| q.is_finite() && *q >= 0.0));
        // With the sky (live everywhere) something is always chosen; without it, nothing only
        // where the tree's root bound is zero.
        if skip && sum == 0.0 {
            none += 1;
        } else {
            assert!((sum - 1.0).abs() < 1e-4, "{p} {n}: {sum}");
        }
        for _ in 0..50 {
            let Some((i, prob, v)) = tree.sample(p, n, skip, rng.next()) else {
                continue;
            };
            assert!((0.0..1.0).contains(&v));
            assert!(
                (prob - pmf[i]).abs() <= 1e-5 * pmf[i].max(1e-30),
                "light {i}: sampled with {prob}, pmf {}",
                pmf[i]
            );
        }
    }
    assert!(none < 40, "{none} of 400 points had no light");
}

#[test]
fn every_light_that_can_contribute_keeps_a_positive_pmf() {
    let l = load_scene(&scene_with(MIXED, ""));
    let scene = &l.scene;
    let mut rng = Rng(42);
    let mut contributing = 0;
    for _ in 0..200 {
        let p = Vec3::new(
            12.0 * rng.next() - 6.0,
            7.0 * rng.next() - 0.5,
            12.0 * rng.next() - 6.0,
        );
        let n = rng.dir();
        let choice = LightChoice::with_tree(
            &scene.light_estimators,
            &scene.light_tree,
            p,
            n,
            Selection::Importance,
            None,
            false,
        );
        for (i, light) in scene.lights.iter().enumerate() {
            // Can contribute: some sample of it arrives from above the tangent plane.
            let can = (0..16).any(|k| {
                let u = Vec2::new((k % 4) as f32 / 4.0 + 0.125, (k / 4) as f32 / 4.0 + 0.125);
                light
                    .sample(&scene.geometry, p, n, u)
                    .is_some_and(|s| s.wi.dot(n) > 0.0 && luminance(s.li) > 0.0)
            });
            if can {
                contributing += 1;
                assert!(
                    choice.prob(i) > 0.0,
                    "light {i} ({}) at {p} {n}",
                    light.kind()
                );
            }
        }
    }
    assert!(contributing > 10_000, "{contributing}");
}

/// Exact irradiance at the origin (normal +y) from a small sphere wholly above the horizon.
fn sphere_irradiance(c: Vec3, r: f32, l: f32) -> f64 {
    let d2 = c.length_squared() as f64;
    std::f64::consts::PI * l as f64 * (r as f64).powi(2) / d2 * (c.y as f64 / d2.sqrt())
}

/// Exact irradiance at the origin (normal +y) from a polygon of radiance `l` wholly above the
/// horizon and facing the origin (Lambert's formula).
fn polygon_irradiance(v: &[Vec3], l: f32) -> f64 {
    let v: Vec<glam::DVec3> = v.iter().map(|p| p.as_dvec3().normalize()).collect();
    let mut s = 0.0;
    for i in 0..v.len() {
        let (a, b) = (v[i], v[(i + 1) % v.len()]);
        let g = a.cross(b).normalize();
        s += a.dot(b).clamp(-1.0, 1.0).acos() * g.y;
    }
    0.5 * l as f64 * s.abs()
}

#[test]
fn irradiance_from_many_lights_converges_to_the_analytic_sum_by_tree_and_uniform() {
    // 400 small spheres and 400 small downward squares above the origin, of varied brightness.
    let lights = r#"
for k = 0, 399 do
  local x, z = (k % 20) - 9.5, math.floor(k / 20) - 9.5
  L[#L + 1] = { type = "area", radiance = {1 + k % 5, 1 + k % 5, 1 + k % 5},
    shape = { type = "sphere", center = {0.8 * x, 2 + (k % 7) * 0.3, 0.8 * z}, radius = 0.03 } }
  L[#L + 1] = { type = "area", radiance = {2 + k % 3, 2 + k % 3, 2 + k % 3},
    shape = { type = "rectangle", to_world = { {scale = 0.04}, {rotate = {1, 0, 0, 90}},
      {translate = {0.8 * x + 0.4, 3 + (k % 5) * 0.2, 0.8 * z + 0.4}} } } }
end"#;
    let l = load_scene(&scene_with(lights, ""));
    let scene = &l.scene;
    let mut exact = 0.0f64;
    for light in &scene.lights {
        let lustre::light::Light::Area { shape, radiance } = light else {
            unreachable!()
        };
        let geo = &scene.geometry;
        exact += match geo.shapes[*shape as usize] {
            lustre::geometry::bvh::ShapeRef::Sphere(i) => {
                let s = &geo.spheres[i as usize];
                sphere_irradiance(s.center, s.radius.unwrap(), radiance.x)
            }
            lustre::geometry::bvh::ShapeRef::Rect(i) => {
                let r = &geo.rects[i as usize];
                let corners = [(-1.0, -1.0), (1.0, -1.0), (1.0, 1.0), (-1.0, 1.0)];
                let v: Vec<Vec3> = corners.iter().map(|&(a, b)| r.point(a, b)).collect();
                polygon_irradiance(&v, radiance.x)
            }
            _ => unreachable!(),
        };
    }
    // Every light can reach the floor facing up: there the pmf sums to one exactly.
    let mut rng = Rng(99);
    for _ in 0..200 {
        let p = Vec3::new(16.0 * rng.next() - 8.0, 0.0, 16.0 * rng.next() - 8.0);
        let sum: f32 = (0..scene.lights.len())
            .map(|i| scene.light_tree.pmf(p, Vec3::Y, false, i))
            .sum();
        assert!((sum - 1.0).abs() < 1e-4, "{p}: {sum}");
    }
    for selection in [Selection::Tree, Selection::Uniform] {
        let choice = LightChoice::with_tree(
            &scene.light_estimators,
            &scene.light_tree,
            Vec3::ZERO,
            Vec3::Y,
            selection,
            None,
            false,
        );
        let m = 400_000;
        let (mut sum, mut sum2) = (0.0f64, 0.0f64);
        let mut rng = Rng(7 + selection as u64);
        for k in 0..m {
            // Stratified choice, random point on the light.
            let u = (k as f32 + rng.next()) / m as f32;
            let mut x = 0.0f64;
            if let Some((i, prob, ux)) = choice.choose(u) {
                assert_eq!(prob, choice.prob(i));
                let s = scene.lights[i].sample(
                    &scene.geometry,
                    Vec3::ZERO,
                    Vec3::Y,
                    Vec2::new(ux, rng.next()),
                );
                if let Some(s) = s.filter(|s| s.wi.y > 0.0) {
                    x = (s.li.x * s.wi.y) as f64 / (s.pdf as f64 * prob as f64);
                }
            }
            sum += x;
            sum2 += x * x;
        }
        let mean = sum / m as f64;
        let sigma = ((sum2 / m as f64 - mean * mean).max(0.0) / m as f64).sqrt();
        // The choice is stratified, so the plain standard error overstates the noise: 4σ is a
        // loose bound, and the bias of a wrong pmf would be far larger.
        assert!(
            (mean - exact).abs() < 4.0 * sigma + 1e-4 * exact,
            "{selection:?}: {mean} vs {exact} (σ {sigma})"
        );
        assert!(sigma < 0.02 * exact, "{selection:?}: σ {sigma} of {exact}");
    }
}

#[test]
fn renders_by_tree_and_by_uniform_choice_agree_in_the_mean() {
    let lights = r#"
for k = 0, 199 do
  local x, z = (k % 20) / 2 - 4.75, math.floor(k / 20) - 4.5
  L[#L + 1] = { type = "area", radiance = {4 + k % 3, 3, 2 + k % 5},
    shape = { type = "rectangle", to_world = { {scale = 0.06}, {rotate = {1, 0, 0, 90}},
      {translate = {x, 1.5 + (k % 4) * 0.3, z}} } } }
end"#;
    let dir = tempfile::tempdir().unwrap();
    let mut means = vec![];
    for sel in ["tree", "uniform"] {
        let text = scene_with(lights, &format!(", light_selection = \"{sel}\""));
        let path = write(dir.path(), &format!("{sel}.lua"), &text);
        let (img, stats) = render_file(&path, 256, 3, 2);
        assert_eq!(stats.nan_samples, 0);
        assert!(img.pixels.iter().all(|p| p.is_finite()));
        let m: f64 =
            img.pixels.iter().map(|p| luminance(*p) as f64).sum::<f64>() / img.pixels.len() as f64;
        means.push(m);
    }
    // 24² pixels × 256 spp: the image means agree to well under a percent.
    let rel = (means[0] / means[1] - 1.0).abs();
    assert!(rel < 0.01, "tree {} vs uniform {}", means[0], means[1]);
}

#[test]
fn many_lights_share_the_reach_check_budget() {
    let one = load_scene(&scene_with(
        r#"L[1] = { type = "area", shape = { type = "rectangle", to_world = { {rotate = {1, 0, 0, 90}}, {translate = {0, 3, 0}} } } }"#,
        "",
    ));
    assert_eq!(reach::rays_per_light(&one.scene.lights), reach::RAYS);
    // 2000 lights facing up, away from everything: each is reported, each checked with few rays.
    let many = load_scene(&scene_with(
        r#"for k = 1, 2000 do
  L[k] = { type = "area", shape = { type = "rectangle", to_world = { {scale = 0.01},
    {rotate = {1, 0, 0, -90}}, {translate = {k % 40 * 0.1, 3, k // 40 * 0.1}} } } }
end"#,
        "",
    ));
    let rays = reach::rays_per_light(&many.scene.lights);
    assert!(
        (reach::MIN_RAYS..=reach::BUDGET / 2000 + 1).contains(&rays),
        "{rays}"
    );
    assert_eq!(many.warnings.len(), 2000);
    assert!(many.warnings[0].contains(&format!("none of {rays} rays")));
}
