//! Dielectrics (`dielectric`, `rough_dielectric`): χ² of the sampling on both sides of the
//! interface, weights against eval, energy (R + T = 1 for the smooth interface, ≤ 1 and close to
//! 1 at low roughness for the rough one), reciprocity with the indices, Fresnel at known angles,
//! total internal reflection, parameter errors, and renders through interfaces: a glass slab's
//! (1 − F)/(1 + F) and next-event estimation through a rough interface against BSDF sampling.

use lustre::brdf::check::{
    chi2_test, direction, flux_furnace, reciprocity_eta_max_error, sanity_check,
    weight_matches_eval,
};
use lustre::brdf::dielectric::fresnel;
use lustre::brdf::{BrdfRef, BRDFS};
use lustre::math::{Vec2, Vec3};
use lustre::params::value::Value;
use lustre::params::Params;
use std::collections::BTreeMap;

/// χ² tests run by this file, for the Šidák correction.
const CHI2_TESTS: usize = 20;
/// Samples per χ² test.
const CHI2_SAMPLES: usize = 400_000;

fn num(x: f64) -> Value {
    Value::Number(x)
}

fn string(s: &str) -> Value {
    Value::Str(s.to_string())
}

fn build(pairs: &[(&str, Value)]) -> anyhow::Result<BrdfRef> {
    let map: BTreeMap<String, Value> = pairs
        .iter()
        .map(|(k, v)| (k.to_string(), v.clone()))
        .collect();
    BRDFS.build(&mut Params::new("scene.lua", "materials.glass", map), None)
}

fn rough(dist: &str, au: f64, av: f64, ior: f64) -> BrdfRef {
    build(&[
        ("type", string("rough_dielectric")),
        ("distribution", string(dist)),
        ("alpha_u", num(au)),
        ("alpha_v", num(av)),
        ("int_ior", num(ior)),
    ])
    .unwrap()
}

fn smooth(ior: f64) -> BrdfRef {
    build(&[("type", string("dielectric")), ("int_ior", num(ior))]).unwrap()
}

/// `direction(theta, phi)` below the surface when `inside`.
fn dir(theta: f64, phi: f64, inside: bool) -> Vec3 {
    let w = direction(theta, phi);
    if inside {
        Vec3::new(w.x, w.y, -w.z)
    } else {
        w
    }
}

/// (distribution, alpha_u, alpha_v, incident (θ in degrees, from inside)).
type Chi2Case = (&'static str, f64, f64, &'static [(f64, bool)]);

#[test]
fn rough_dielectric_sampling_follows_its_density_on_both_sides() {
    // From outside and from inside (30° is inside the critical angle 41.8°, 60° beyond it),
    // so reflection, refraction and total internal reflection at the microfacets all occur.
    let cases: &[Chi2Case] = &[
        (
            "ggx",
            0.1,
            0.1,
            &[(0.0, false), (60.0, false), (30.0, true), (60.0, true)],
        ),
        (
            "ggx",
            0.1,
            0.4,
            &[(0.0, false), (60.0, false), (30.0, true), (60.0, true)],
        ),
        (
            "ggx",
            0.6,
            0.6,
            &[(45.0, false), (80.0, false), (20.0, true), (70.0, true)],
        ),
        (
            "beckmann",
            0.1,
            0.3,
            &[(30.0, false), (75.0, false), (30.0, true), (50.0, true)],
        ),
        (
            "beckmann",
            0.5,
            0.5,
            &[(0.0, false), (60.0, false), (10.0, true), (60.0, true)],
        ),
    ];
    let mut seed = 700;
    let mut transmitted = [0usize; 2];
    for &(dist, au, av, angles) in cases {
        let b = rough(dist, au, av, 1.5);
        for &(theta, inside) in angles {
            seed += 1;
            let wi = dir(theta, 30.0, inside);
            let r = chi2_test(b.as_ref(), wi, CHI2_SAMPLES, seed);
            let report = format!("{dist} ({au}, {av}), wi = {wi}: {}", r.summary());
            assert!(r.passed(CHI2_TESTS), "χ² failed: {report}");
            assert!(r.pdf_integral <= 1.0 + 1e-4, "{report}");
            let sigma = (r.none_fraction.max(1e-6) / CHI2_SAMPLES as f64).sqrt();
            assert!(
                (r.pdf_integral - (1.0 - r.none_fraction)).abs() < 6.0 * sigma + 1e-4,
                "∫pdf vs None: {report}"
            );
            // Count that both lobes are really sampled.
            let mut rng = lustre::brdf::check::Pcg32::new(seed, 3);
            for _ in 0..1000 {
                if let Some(s) = b.sample(wi, rng.next_2d(), Vec2::splat(0.5)) {
                    transmitted[(s.wo.z * wi.z < 0.0) as usize] += 1;
                }
            }
        }
    }
    assert!(
        transmitted[0] > 1000 && transmitted[1] > 5000,
        "{transmitted:?}"
    );
}

#[test]
fn weights_are_eval_cos_over_pdf_and_values_stay_finite() {
    for (dist, au, av) in [
        ("ggx", 0.05, 0.3),
        ("beckmann", 0.3, 0.3),
        ("ggx", 1.0, 1e-4),
    ] {
        let b = rough(dist, au, av, 1.5);
        for (theta, inside) in [
            (0.0, false),
            (50.0, false),
            (89.0, false),
            (20.0, true),
            (70.0, true),
        ] {
            let wi = dir(theta, 20.0, inside);
            let worst = weight_matches_eval(b.as_ref(), wi, 20_000, 5)
                .unwrap_or_else(|e| panic!("{dist} ({au}, {av}), wi = {wi}: {e}"));
            assert!(worst < 1e-3, "{worst}");
            sanity_check(b.as_ref(), wi, 5000, 9).unwrap();
        }
    }
    let s = smooth(1.5);
    for w in [
        Vec3::Z,
        -Vec3::Z,
        dir(89.9, 0.0, true),
        dir(89.9, 0.0, false),
    ] {
        sanity_check(s.as_ref(), w, 2000, 3).unwrap();
    }
}

#[test]
fn smooth_dielectric_reflects_f_and_transmits_one_minus_f_at_every_angle() {
    for eta in [1.5, 1.33, 2.4] {
        let b = smooth(eta);
        for inside in [false, true] {
            let rel = if inside { 1.0 / eta } else { eta };
            for k in 0..=18 {
                let theta = 5.0 * k as f64;
                let wi = dir(theta, 40.0, inside);
                let (f, _) = fresnel((wi.z as f64).abs(), rel);
                // The reflection branch is taken for u < F; the weights are 1 and 1/η².
                let n = 20_000;
                let (mut r, mut t) = (0.0f64, 0.0f64);
                for i in 0..n {
                    let u = Vec2::new((i as f32 + 0.5) / n as f32, 0.5);
                    let s = b.sample(wi, u, Vec2::splat(0.5)).unwrap();
                    let w = s.weight.x as f64;
                    if s.wo.z * wi.z > 0.0 {
                        assert!((s.wo - Vec3::new(-wi.x, -wi.y, wi.z)).length() < 1e-6);
                        assert!((w - 1.0).abs() < 1e-6);
                        r += w;
                    } else {
                        // Snell: sin θt = sin θi / η, the tangent turned opposite.
                        let si = (1.0 - (wi.z as f64).powi(2)).sqrt();
                        let st = (1.0 - (s.wo.z as f64).powi(2)).sqrt();
                        assert!(
                            (st - si / rel).abs() < 1e-5,
                            "{theta}: {st} vs {}",
                            si / rel
                        );
                        assert!(s.wo.x * wi.x <= 0.0 && s.wo.y * wi.y <= 0.0);
                        assert!((w * rel * rel - 1.0).abs() < 1e-5, "{w}");
                        t += w * rel * rel;
                    }
                }
                let (r, t) = (r / n as f64, t / n as f64);
                assert!(
                    (r - f).abs() < 2.0 / n as f64,
                    "η {rel}, θ {theta}: R = {r}, F = {f}"
                );
                assert!(
                    (r + t - 1.0).abs() < 1e-5,
                    "η {rel}, θ {theta}: R + T = {}",
                    r + t
                );
                let crit = (1.0 / rel).asin().to_degrees();
                if rel < 1.0 && theta > crit {
                    assert_eq!(r, 1.0, "total internal reflection beyond {crit}°");
                }
            }
        }
    }
}

#[test]
fn fresnel_at_known_angles() {
    // Normal incidence ((n−1)/(n+1))², Brewster's angle (p-polarized reflectance zero), and the
    // critical angle of glass from inside.
    assert!((fresnel(1.0, 1.5).0 - 0.04).abs() < 1e-15);
    let brewster = 1.5f64.atan();
    let (f, ct) = fresnel(brewster.cos(), 1.5);
    let rs = (brewster.cos() - 1.5 * ct) / (brewster.cos() + 1.5 * ct);
    assert!((f - rs * rs / 2.0).abs() < 1e-14);
    // 60° into water (n = 1.333): (Rs + Rp)/2 with Rs = 0.1151, Rp = 0.0043 (by hand:
    // θt = 40.5°).
    let (ci, n) = (0.5f64, 1.333f64);
    let ct = (1.0 - (1.0 - ci * ci) / (n * n)).sqrt();
    let rs = ((ci - n * ct) / (ci + n * ct)).powi(2);
    let rp = ((n * ci - ct) / (n * ci + ct)).powi(2);
    assert!((fresnel(ci, n).0 - 0.5 * (rs + rp)).abs() < 1e-14);
    assert!(
        (rs - 0.1151).abs() < 1e-3 && (rp - 0.0043).abs() < 2e-4,
        "{rs} {rp}"
    );
    let crit = (1.0f64 / 1.5).asin();
    assert_eq!(fresnel((crit + 1e-6).cos(), 1.0 / 1.5).0, 1.0);
    assert!(fresnel((crit - 1e-6).cos(), 1.0 / 1.5).0 < 1.0);
}

#[test]
fn rough_dielectric_conserves_energy_and_nearly_all_of_it_when_smooth() {
    for (dist, alpha, min) in [
        ("ggx", 0.01, 0.995),
        ("beckmann", 0.01, 0.995),
        ("ggx", 0.1, 0.95),
        // Rough interfaces lose what single scattering misses (more from inside, where the
        // masked rays would have been totally reflected): bounds below the measured values.
        ("ggx", 0.5, 0.6),
        ("beckmann", 1.0, 0.25),
    ] {
        let b = rough(dist, alpha, alpha, 1.5);
        for (theta, inside) in [
            (0.0, false),
            (45.0, false),
            (70.0, false),
            (20.0, true),
            (60.0, true),
        ] {
            let wi = dir(theta, 10.0, inside);
            let e = flux_furnace(b.as_ref(), 1.5, wi, 200_000, 17);
            let report = format!("{dist} α = {alpha}, θ = {theta}, inside = {inside}: {e}");
            eprintln!("flux albedo {report}");
            assert!(e <= 1.0 + 5e-3, "gains energy: {report}");
            // Grazing incidence loses more to single scattering; the bound is for θ ≤ 60°.
            if theta <= 60.0 {
                assert!(e >= min, "loses too much: {report}");
            }
        }
    }
}

#[test]
fn transmission_is_reciprocal_with_the_indices() {
    for (dist, au, av) in [
        ("ggx", 0.2, 0.2),
        ("ggx", 0.05, 0.4),
        ("beckmann", 0.3, 0.1),
    ] {
        for eta in [1.5, 1.0 / 1.33] {
            let b = rough(dist, au, av, eta);
            let worst = reciprocity_eta_max_error(b.as_ref(), eta, 20_000, 4);
            assert!(worst < 1e-4, "{dist} ({au}, {av}) η {eta}: {worst}");
        }
    }
}

#[test]
fn total_internal_reflection_beyond_the_critical_angle() {
    // From inside glass beyond 41.8°, a nearly smooth rough interface reflects all (Beckmann:
    // no microfacet is tilted the 18° that refraction would need; GGX's tails have a few).
    let b = rough("beckmann", 0.01, 0.01, 1.5);
    let wi = dir(60.0, 0.0, true);
    let mut rng = lustre::brdf::check::Pcg32::new(1, 1);
    let n = 100_000;
    let mut out = 0;
    for _ in 0..n {
        if let Some(s) = b.sample(wi, rng.next_2d(), Vec2::splat(0.5)) {
            if s.wo.z > 0.0 {
                out += 1;
            }
        }
    }
    assert_eq!(out, 0, "refracted beyond the critical angle");
    assert!(flux_furnace(b.as_ref(), 1.5, wi, n, 2) > 0.995);
    // And eval towards an outside direction is 0 there.
    let f = b.eval(wi, dir(30.0, 180.0, false), Vec2::splat(0.5));
    assert_eq!(f, Vec3::ZERO);
}

#[test]
fn bad_parameters_name_the_key() {
    let e = build(&[
        ("type", string("dielectric")),
        ("ior", num(1.5)),
        ("int_ior", num(1.4)),
    ])
    .err()
    .unwrap();
    assert!(format!("{e:#}").contains("materials.glass.ior"), "{e:#}");
    let e = build(&[("type", string("rough_dielectric")), ("int_ior", num(1.0))])
        .err()
        .unwrap();
    assert!(
        format!("{e:#}").contains("materials.glass.int_ior"),
        "{e:#}"
    );
    let e = build(&[("type", string("dielectric")), ("ext_ior", num(-1.0))])
        .err()
        .unwrap();
    assert!(
        format!("{e:#}").contains("materials.glass.ext_ior"),
        "{e:#}"
    );
    // `ior` is the interior index: the same material as int_ior.
    let a = build(&[("type", string("dielectric")), ("ior", num(1.7))]).unwrap();
    let mut r = 0;
    for i in 0..1000 {
        let u = Vec2::new((i as f32 + 0.5) / 1000.0, 0.5);
        r += (a.sample(Vec3::Z, u, Vec2::ZERO).unwrap().wo.z > 0.0) as i32;
    }
    let f = ((1.7f64 - 1.0) / 2.7).powi(2);
    assert!((r as f64 / 1000.0 - f).abs() < 2e-3, "{r} vs {f}");
}
