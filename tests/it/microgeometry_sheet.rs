//! `microgeometry` with `transmission = true`: a tile lit from both sides becomes a sheet that
//! reflects and transmits. A dielectric slab (two parallel interfaces, index 1.5) must reflect
//! 2F/(1 + F) and transmit (1 − F)/(1 + F) of the light, F the unpolarized Fresnel reflectance of
//! one interface (the sum of the incoherent bounces between the two faces), on both sides, as the
//! renderer sees it through the material's sampling and evaluation; the sheet is reciprocal and
//! its sampling density is the one `pdf` reports.

use crate::common;
use common::write;
use lustre::brdf::check::{chi2_test, direction, Pcg32};
use lustre::brdf::dielectric::fresnel;
use lustre::brdf::Brdf;
use lustre::integrator::Counters;
use lustre::load::{load, LoadOptions};
use lustre::math::sampler::Sampler;
use lustre::math::{Vec2, Vec3};
use lustre::micro::tile::Tile;
use lustre::micro::walk::{path, Exit};

/// A slab of glass 0.2 thick under a unit period: its top face at z = 0 (normal up), its bottom
/// face at z = −0.2 (normal down), both covering the period.
const SLAB: &str = r#"size = {1, 1},
  materials = { glass = { type = "dielectric", int_ior = 1.5 } },
  shapes = {
    { type = "rectangle", material = "glass", to_world = { {scale = 0.5}, {translate = {0.5, 0.5, 0}} } },
    { type = "rectangle", material = "glass",
      to_world = { {scale = 0.5}, {rotate = {1, 0, 0, 180}}, {translate = {0.5, 0.5, -0.2}} } } }"#;

/// The slab as a material; `seed` keeps each test's tables apart in the shared cache.
/// A frosted slab whose bottom face is a tilted roof (so its two sides differ).
const FROSTED: &str = r#"size = {1, 1},
  materials = { glass = { type = "rough_dielectric", int_ior = 1.5, alpha = 0.3 } },
  shapes = {
    { type = "rectangle", material = "glass", to_world = { {scale = 0.5}, {translate = {0.5, 0.5, 0}} } },
    { type = "mesh", material = "glass",
      positions = { {0, 0, -0.3}, {0.5, 0, -0.1}, {1, 0, -0.3}, {0, 1, -0.3}, {0.5, 1, -0.1}, {1, 1, -0.3} },
      indices = { 0, 3, 1,  1, 3, 4,  1, 4, 2,  2, 4, 5 } } }"#;

fn slab(dir: &std::path::Path, seed: u32) -> (lustre::brdf::BrdfRef, lustre::load::Loaded) {
    sheet(dir, SLAB, seed)
}

/// A sheet of `tile`.
fn sheet(
    dir: &std::path::Path,
    tile: &str,
    seed: u32,
) -> (lustre::brdf::BrdfRef, lustre::load::Loaded) {
    let text = format!(
        "return {{ materials = {{ m = {{ type = \"microgeometry\", transmission = true, incident = {{6, 12}}, samples = 20000, seed = {seed}, tile = {{ {tile} }} }} }},
          shapes = {{ {{ type = \"sphere\", material = \"m\" }} }} }}"
    );
    let p = write(dir, "s.lua", &text);
    let l = load(&p, &LoadOptions::default()).unwrap_or_else(|e| panic!("{e:#}"));
    (l.scene.materials[0].clone(), l)
}

/// (reflected, transmitted) power of light from `wi`, by the material's own sampling
/// (stratified, 256² samples): E[weight] split by the side `wo` leaves on.
fn split(b: &dyn Brdf, wi: Vec3) -> (f64, f64) {
    let n = 256;
    let (mut r, mut t) = (0.0f64, 0.0f64);
    for i in 0..n {
        for j in 0..n {
            let u = Vec2::new((i as f32 + 0.5) / n as f32, (j as f32 + 0.5) / n as f32);
            if let Some(s) = b.sample(wi, u, Vec2::ZERO) {
                let w = (s.weight.x + s.weight.y + s.weight.z) as f64 / 3.0;
                assert!(w.is_finite() && w >= 0.0, "weight {w} at wi = {wi}");
                if (s.wo.z > 0.0) == (wi.z > 0.0) {
                    r += w;
                } else {
                    t += w;
                }
            }
        }
    }
    let m = (n * n) as f64;
    (r / m, t / m)
}

#[test]
fn a_dielectric_slab_tile_reflects_2f_over_1_plus_f_and_transmits_the_rest() {
    common::private_cache();
    let dir = tempfile::tempdir().unwrap();
    let (b, loaded) = slab(dir.path(), 1);
    assert!(
        b.transmits(),
        "a tile kept with transmission is a two-sided sheet"
    );
    // Where the light went: nothing is absorbed; what is not reflected or transmitted is the
    // light still bouncing at grazing nodes after 16 bounces (F ≈ 0.5 at 85°) and the noise of
    // Russian roulette.
    let reports = &loaded.tiles;
    assert_eq!(reports.len(), 1, "one tile tabulated: {reports:?}");
    let rep = &reports[0];
    assert!(
        (rep.reflected + rep.transmitted - 1.0).abs() < 5e-3 && rep.too_deep < 3e-3,
        "reflected {} + transmitted {} should be 1: {rep:?}",
        rep.reflected,
        rep.transmitted
    );
    let grid = b.table().expect("a table").incident;
    let mut checked = 0;
    for slice in 0..grid.count() {
        let w = grid.direction(slice);
        let theta = w.z.acos().to_degrees();
        if theta > 60.0 {
            continue;
        }
        let (f, _) = fresnel(w.z, 1.5);
        let (r_exact, t_exact) = (2.0 * f / (1.0 + f), (1.0 - f) / (1.0 + f));
        let wi = Vec3::new(w.x as f32, w.y as f32, w.z as f32);
        // From the front and, turned over, from the back. (A mirror's lobe is a peak at s = 0
        // between two lobe nodes; towards grazing it nears the horizon, where the table's
        // bilinear cells straddle it: at the 71° nodes up to 3% of the light is lost. The
        // paths themselves are right there, as the tracer's own test shows.)
        let tol = 0.01;
        for wi in [wi, Vec3::new(wi.x, wi.y, -wi.z)] {
            let (r, t) = split(&*b, wi);
            assert!(
                (r - r_exact).abs() < tol && (t - t_exact).abs() < tol,
                "θ = {theta:.1}°, wi = {wi}: R = {r:.4} (exact {r_exact:.4}), T = {t:.4} (exact {t_exact:.4})"
            );
        }
        checked += 1;
    }
    assert!(checked >= 36, "{checked} incident nodes checked");
    // Between nodes the tables blend linearly (this grid has θ nodes 17.8° apart, so beyond
    // about 50° the convex Fresnel curve is overestimated between them).
    for (th, ph) in [(17.0, 33.0), (41.0, 100.0), (47.0, 250.0)] {
        let wi = direction(th, ph);
        let (f, _) = fresnel(wi.z as f64, 1.5);
        let (r, t) = split(&*b, wi);
        assert!(
            (r - 2.0 * f / (1.0 + f)).abs() < 0.012 && (t - (1.0 - f) / (1.0 + f)).abs() < 0.012,
            "θ = {th}°: R = {r:.4}, T = {t:.4}, F = {f:.4}"
        );
    }
}

#[test]
fn the_tile_tracer_splits_a_slabs_light_as_the_incoherent_sum_of_its_bounces() {
    // The paths themselves, before any table, up to grazing incidence: each share within five
    // standard deviations of its binomial noise (Russian roulette adds a little).
    let dir = tempfile::tempdir().unwrap();
    let shapes = SLAB.split_once("shapes = {").unwrap().1;
    let text = format!(
        "return {{ materials = {{ glass = {{ type = \"dielectric\", int_ior = 1.5 }} }}, shapes = {{ {shapes} }}"
    );
    let p = write(dir.path(), "t.lua", &text);
    let l = load(&p, &LoadOptions::default()).unwrap_or_else(|e| panic!("{e:#}"));
    let tile = Tile::new(l.scene, Vec2::ONE).unwrap();
    let n = 40_000;
    for (th, ph) in [
        (0.0, 0.0),
        (30.0, 20.0),
        (60.0, 75.0),
        (80.0, 130.0),
        (85.0, 200.0),
    ] {
        for wi in [direction(th, ph), -direction(th, ph + 180.0)] {
            let (mut r, mut t) = (0.0f64, 0.0f64);
            let mut counters = Counters::default();
            for i in 0..n {
                let mut s = Sampler::new(11, 0, 0, i);
                if let Exit::Out { dir, power } = path(&tile, wi, 64, &mut s, &mut counters) {
                    let back = (dir.z > 0.0) == (wi.z > 0.0);
                    *(if back { &mut r } else { &mut t }) += power.x as f64;
                }
            }
            let (r, t) = (r / n as f64, t / n as f64);
            let (f, _) = fresnel(wi.z.abs() as f64, 1.5);
            let (re, te) = (2.0 * f / (1.0 + f), (1.0 - f) / (1.0 + f));
            let sigma = (re * te / n as f64).sqrt();
            assert!(
                (r - re).abs() < 5.0 * sigma + 1e-4 && (t - te).abs() < 5.0 * sigma + 1e-4,
                "θ = {th}°, wi = {wi}: R = {r:.5} (exact {re:.5}), T = {t:.5} (exact {te:.5}), σ = {sigma:.5}"
            );
        }
    }
}

#[test]
fn a_sheet_is_reciprocal_and_samples_the_density_it_reports() {
    common::private_cache();
    let dir = tempfile::tempdir().unwrap();
    // Frosted glass over a ridged bottom: rough lobes on both sides, not mirror-symmetric.
    let (b, _) = sheet(dir.path(), FROSTED, 2);
    // f(wi, wo) = f(wo, wi) on both sides and through.
    let mut rng = Pcg32::new(9, 2);
    let mut compared = 0;
    for _ in 0..4000 {
        let (mut wi, mut wo) = (rng.hemisphere(), rng.hemisphere());
        if rng.next_f32() < 0.5 {
            wo.z = -wo.z;
        }
        if rng.next_f32() < 0.5 {
            wi.z = -wi.z;
            wo.z = -wo.z;
        }
        let (a, c) = (b.eval(wi, wo, Vec2::ZERO), b.eval(wo, wi, Vec2::ZERO));
        assert!(
            (a - c).abs().max_element() <= 1e-5 * a.max_element().max(1.0),
            "f({wi}, {wo}) = {a} but f({wo}, {wi}) = {c}"
        );
        compared += (a.max_element() > 0.0) as usize;
    }
    assert!(compared > 100, "{compared} pairs with light");
    // The sampling follows `pdf`, over the whole sphere, from both sides.
    for (th, ph) in [(20.0, 10.0), (55.0, 140.0)] {
        let wi = direction(th, ph);
        for wi in [wi, Vec3::new(wi.x, wi.y, -wi.z)] {
            let r = chi2_test(&*b, wi, 200_000, 7);
            assert!(r.passed(4), "χ² at wi = {wi}: {}", r.summary());
        }
    }
}

#[test]
fn a_sheet_survives_the_stress_checks_at_the_edges_of_its_domain() {
    // No NaN, Inf or negative value, sample weights consistent with eval and pdf, from both
    // sides, at random and at edge directions (the poles, the horizon, tiny and huge lengths).
    common::private_cache();
    let dir = tempfile::tempdir().unwrap();
    let (b, _) = sheet(dir.path(), FROSTED, 3);
    let mut rng = Pcg32::new(5, 8);
    let edges = [
        Vec3::Z,
        -Vec3::Z,
        Vec3::new(1.0, 0.0, 1e-7),
        Vec3::new(0.0, 1.0, -1e-7),
        Vec3::new(1.0, 0.0, 0.0),
        Vec3::new(0.3, -0.2, 0.9) * 1e-20,
        Vec3::new(-0.3, 0.2, -0.9) * 1e20,
    ];
    for k in 0..20_000 {
        let pick = |rng: &mut Pcg32| {
            if rng.next_f32() < 0.1 {
                edges[(rng.next_f32() * edges.len() as f32) as usize % edges.len()]
            } else {
                rng.sphere()
            }
        };
        let (wi, wo) = (pick(&mut rng), pick(&mut rng));
        let u = Vec2::new(rng.next_f32(), rng.next_f32());
        common::stress::check_brdf_with(&*b, false, wi, wo, u)
            .unwrap_or_else(|e| panic!("case {k}: wi = {wi}, wo = {wo}, u = {u}: {e}"));
    }
}
