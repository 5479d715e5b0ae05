//! BRDF tests through the public API: χ² sampling tests, weights, white furnace, reciprocity,
//! numeric stress, microfacet normalization and parameter errors.

use glam::DVec3;
use lustre::brdf::check::{
    chi2_test, direction, integrate_sphere, reciprocity_max_error, sanity_check,
    weight_matches_eval, white_furnace, Domain, Mismatched,
};
use lustre::brdf::microfacet::{Distribution, Microfacet, Shadowing};
use lustre::brdf::{BrdfRef, BRDFS};
use lustre::math::{Rgb, Vec2, Vec3};
use lustre::params::value::Value;
use lustre::params::Params;
use std::collections::BTreeMap;

/// χ² tests run by this file, for the Šidák correction.
const CHI2_TESTS: usize = 3 + 2 * 4 * 3;
/// Samples per χ² test.
const CHI2_SAMPLES: usize = 400_000;

/// Roughness pairs (alpha_u, alpha_v) exercised by the sampling tests.
const ROUGHNESS: [(f64, f64); 4] = [(0.1, 0.1), (0.05, 0.4), (0.5, 0.5), (1.0, 0.2)];
/// Incident polar angles in degrees (the azimuth is 30°, off both axes).
const ANGLES: [f64; 3] = [0.0, 45.0, 80.0];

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
    BRDFS.build(&mut Params::new("scene.lua", "materials.x", map), None)
}

fn microfacet(dist: &str, au: f64, av: f64, shadowing: &str) -> BrdfRef {
    build(&[
        ("type", string("microfacet")),
        ("distribution", string(dist)),
        ("alpha_u", num(au)),
        ("alpha_v", num(av)),
        ("shadowing", string(shadowing)),
    ])
    .unwrap()
}

fn all_microfacets() -> Vec<(String, BrdfRef)> {
    let mut out = Vec::new();
    for dist in ["ggx", "beckmann"] {
        for shadowing in ["separable", "correlated"] {
            for (au, av) in ROUGHNESS {
                let name = format!("{dist}/{shadowing} ({au}, {av})");
                out.push((name, microfacet(dist, au, av, shadowing)));
            }
        }
    }
    out
}

fn assert_chi2(name: &str, brdf: &BrdfRef, wi: Vec3, seed: u64) {
    let r = chi2_test(brdf.as_ref(), wi, CHI2_SAMPLES, seed);
    let report = format!("{name}, wi = {wi}: {}", r.summary());
    assert!(r.passed(CHI2_TESTS), "χ² failed: {report}");
    // The density is normalized up to the mass of the directions that sampling rejects.
    let sigma = (r.none_fraction.max(1e-6) / CHI2_SAMPLES as f64).sqrt();
    assert!(r.pdf_integral <= 1.0 + 1e-4, "∫pdf > 1: {report}");
    assert!(
        (r.pdf_integral - (1.0 - r.none_fraction)).abs() < 6.0 * sigma + 1e-4,
        "∫pdf vs None: {report}"
    );
}

fn chi2_microfacets(dist: &str, anisotropic: bool) {
    let mut seed = if dist == "ggx" { 100 } else { 200 };
    for (au, av) in ROUGHNESS
        .into_iter()
        .filter(|(u, v)| (u != v) == anisotropic)
    {
        let brdf = microfacet(dist, au, av, "separable");
        for theta in ANGLES {
            seed += 1;
            assert_chi2(
                &format!("{dist} ({au}, {av})"),
                &brdf,
                direction(theta, 30.0),
                seed,
            );
        }
    }
}

#[test]
fn lambert_chi2() {
    let brdf = build(&[("type", string("lambert"))]).unwrap();
    for (i, theta) in ANGLES.into_iter().enumerate() {
        assert_chi2("lambert", &brdf, direction(theta, 30.0), i as u64);
    }
}

#[test]
fn microfacet_ggx_isotropic_chi2() {
    chi2_microfacets("ggx", false);
}

#[test]
fn microfacet_ggx_anisotropic_chi2() {
    chi2_microfacets("ggx", true);
}

#[test]
fn microfacet_beckmann_isotropic_chi2() {
    chi2_microfacets("beckmann", false);
}

#[test]
fn microfacet_beckmann_anisotropic_chi2() {
    chi2_microfacets("beckmann", true);
}

#[test]
fn chi2_rejects_mismatched_densities() {
    let lambert = build(&[("type", string("lambert"))]).unwrap();
    let cases = [
        (
            "ggx 0.1 vs 0.104",
            microfacet("ggx", 0.1, 0.1, "separable"),
            microfacet("ggx", 0.104, 0.104, "separable"),
        ),
        (
            "ggx (0.05, 0.4) vs (0.4, 0.05)",
            microfacet("ggx", 0.05, 0.4, "separable"),
            microfacet("ggx", 0.4, 0.05, "separable"),
        ),
        (
            "beckmann vs ggx",
            microfacet("beckmann", 0.3, 0.3, "separable"),
            microfacet("ggx", 0.3, 0.3, "separable"),
        ),
        (
            "lambert vs ggx 1",
            lambert.clone(),
            microfacet("ggx", 1.0, 1.0, "separable"),
        ),
    ];
    for (name, sampler, density) in cases {
        let b = Mismatched { sampler, density };
        let r = chi2_test(&b, direction(45.0, 30.0), 200_000, 5);
        assert!(!r.passed(1), "{name}: accepted: {}", r.summary());
    }
}

#[test]
fn weight_equals_eval_cos_over_pdf() {
    let mut brdfs = all_microfacets();
    brdfs.push((
        "lambert".into(),
        build(&[("type", string("lambert"))]).unwrap(),
    ));
    for (name, brdf) in &brdfs {
        for theta in [0.0, 30.0, 60.0, 80.0, 89.0] {
            let wi = direction(theta, 30.0);
            let worst = weight_matches_eval(brdf.as_ref(), wi, 20_000, 7)
                .unwrap_or_else(|e| panic!("{name}, wi = {wi}: {e}"));
            assert!(worst < 1e-3, "{name}: {worst}");
        }
    }
    // Near-mirror roughness: the sharp peak must not break the weight or lose energy.
    for dist in ["ggx", "beckmann"] {
        for (au, av) in [(1e-4, 1e-4), (1e-3, 1e-4), (1e-4, 0.3)] {
            let brdf = microfacet(dist, au, av, "separable");
            let wi = direction(45.0, 30.0);
            weight_matches_eval(brdf.as_ref(), wi, 20_000, 8)
                .unwrap_or_else(|e| panic!("{dist} ({au}, {av}): {e}"));
            if av < 1e-2 {
                let a = white_furnace(brdf.as_ref(), wi, 20_000, 8);
                assert!(a > 0.999 && a <= 1.0, "{dist} ({au}, {av}): albedo {a}");
            }
        }
    }
}

#[test]
fn white_furnace_conserves_energy() {
    for (name, brdf) in all_microfacets() {
        for theta in [0.0, 45.0, 80.0, 89.0] {
            let a = white_furnace(brdf.as_ref(), direction(theta, 30.0), 50_000, 3);
            assert!(
                a.is_finite() && a > 0.0 && a <= 1.0 + 1e-3,
                "{name} at {theta}°: albedo {a}"
            );
        }
    }
    let lambert = build(&[("type", string("lambert")), ("reflectance", num(0.8))]).unwrap();
    let a = white_furnace(lambert.as_ref(), direction(60.0, 0.0), 10_000, 3);
    assert!((a - 0.8).abs() < 1e-5, "lambert albedo {a}");
    // A smooth-ish perfect conductor loses little energy at normal incidence; the
    // height-correlated form loses less than the separable one.
    for dist in ["ggx", "beckmann"] {
        let sep = white_furnace(
            microfacet(dist, 0.1, 0.1, "separable").as_ref(),
            Vec3::Z,
            100_000,
            5,
        );
        let cor = white_furnace(
            microfacet(dist, 0.1, 0.1, "correlated").as_ref(),
            Vec3::Z,
            100_000,
            5,
        );
        assert!(sep > 0.9 && sep <= 1.0, "{dist} separable albedo {sep}");
        assert!(cor > 0.9 && cor <= 1.0, "{dist} correlated albedo {cor}");
        assert!(cor >= sep, "{dist}: correlated {cor} < separable {sep}");
    }
}

#[test]
fn reflectance_scales_the_weight() {
    let brdf = build(&[
        ("type", string("microfacet")),
        ("alpha", num(0.3)),
        (
            "reflectance",
            Value::List(vec![num(0.9), num(0.5), num(0.1)]),
        ),
    ])
    .unwrap();
    let white = microfacet("ggx", 0.3, 0.3, "separable");
    let wi = direction(40.0, 10.0);
    let a = white_furnace(brdf.as_ref(), wi, 20_000, 9);
    let w = white_furnace(white.as_ref(), wi, 20_000, 9);
    assert!((a - 0.9 * w).abs() < 1e-5, "{a} vs 0.9 · {w}");
}

#[test]
fn reciprocity() {
    for (name, brdf) in all_microfacets() {
        let e = reciprocity_max_error(brdf.as_ref(), 20_000, 11);
        assert!(e < 1e-4, "{name}: reciprocity error {e}");
    }
}

#[test]
fn stress_no_nan_inf_or_negative() {
    let alphas = [1e-4, 1e-3, 1e-2, 0.1, 0.5, 1.0];
    let z = 1e-6f32;
    let s = (1.0 - z * z).sqrt();
    let wis = [
        Vec3::Z,
        Vec3::new(s, 0.0, z),
        Vec3::new(0.0, s, z),
        Vec3::new(s * 0.6, s * 0.8, z),
        Vec3::new(1.0, 0.0, 0.0),
        Vec3::new(0.6, 0.0, -0.8),
        -Vec3::Z,
        direction(89.9, 45.0),
        direction(60.0, 200.0),
    ];
    for dist in ["ggx", "beckmann"] {
        for shadowing in ["separable", "correlated"] {
            for &au in &alphas {
                for &av in &[au, 1e-4, 1.0] {
                    let brdf = microfacet(dist, au, av, shadowing);
                    for (i, &wi) in wis.iter().enumerate() {
                        sanity_check(brdf.as_ref(), wi, 400, i as u64)
                            .unwrap_or_else(|e| panic!("{dist}/{shadowing} ({au}, {av}): {e}"));
                        if wi.z <= 0.0 {
                            assert!(brdf.sample(wi, Vec2::splat(0.3), Vec2::ZERO).is_none());
                        }
                    }
                }
            }
        }
    }
}

#[test]
fn distribution_is_normalized_over_projected_area() {
    for dist in [Distribution::Ggx, Distribution::Beckmann] {
        for (au, av) in ROUGHNESS {
            let m = Microfacet::new(dist, Shadowing::Separable, au, av, Rgb::ONE);
            let f = |w: Vec3| {
                let h = w.as_dvec3().normalize();
                m.d(h) * h.z.max(0.0)
            };
            let total = integrate_sphere(&f, Domain::UpperHemisphere, 1e-4);
            assert!(
                (total - 1.0).abs() < 1e-4,
                "{dist:?} ({au}, {av}): ∫D cos = {total}"
            );
            // The visible normals of any direction form a distribution too (checks Λ against D).
            for theta in [45.0, 80.0] {
                let wi = direction(theta, 30.0).as_dvec3().normalize();
                let g = |w: Vec3| m.visible_normal_pdf(wi, w.as_dvec3().normalize());
                let total = integrate_sphere(&g, Domain::UpperHemisphere, 1e-4);
                assert!(
                    (total - 1.0).abs() < 1e-4,
                    "{dist:?} ({au}, {av}) at {theta}°: ∫D_wi = {total}"
                );
            }
        }
    }
}

#[test]
fn shadowing_forms() {
    let m = Microfacet::new(Distribution::Ggx, Shadowing::Separable, 0.3, 0.6, Rgb::ONE);
    let c = Microfacet {
        shadowing: Shadowing::Correlated,
        ..m.clone()
    };
    let (a, b) = (
        DVec3::new(0.5, 0.2, 0.6).normalize(),
        DVec3::new(-0.7, 0.1, 0.3).normalize(),
    );
    assert!((m.g2(a, b) - m.g1(a) * m.g1(b)).abs() < 1e-12);
    assert!((c.g2(a, b) - 1.0 / (1.0 + c.lambda(a) + c.lambda(b))).abs() < 1e-12);
    assert!(c.g2(a, b) >= m.g2(a, b));
    // GGX: G1 = 2 / (1 + √(1 + α² tan² θ)) in the isotropic case.
    let iso = Microfacet::new(Distribution::Ggx, Shadowing::Separable, 0.4, 0.4, Rgb::ONE);
    let tan2 = (a.x * a.x + a.y * a.y) / (a.z * a.z);
    assert!((iso.g1(a) - 2.0 / (1.0 + (1.0 + 0.16 * tan2).sqrt())).abs() < 1e-12);
    assert_eq!(m.g1(DVec3::new(1.0, 0.0, 0.0)), 0.0);
}

#[test]
fn needs_frame_only_when_anisotropic() {
    assert!(!microfacet("ggx", 0.2, 0.2, "separable").needs_frame());
    assert!(microfacet("ggx", 0.2, 0.3, "separable").needs_frame());
    let default = build(&[("type", string("microfacet"))]).unwrap();
    assert!(!default.needs_frame() && !default.is_delta());
}

#[test]
fn bad_params_name_the_key_path() {
    let err = |pairs: &[(&str, Value)]| {
        let mut all = vec![("type", string("microfacet"))];
        all.extend_from_slice(pairs);
        match build(&all) {
            Ok(_) => panic!("accepted {pairs:?}"),
            Err(e) => e.to_string(),
        }
    };
    let e = err(&[("alpha_u", num(-1.0)), ("alpha_v", num(0.1))]);
    assert!(
        e.contains("materials.x.alpha_u") && e.contains("[0.0001, 1]") && e.contains("-1"),
        "{e}"
    );
    let e = err(&[("alpha_u", num(0.1)), ("alpha_v", num(2.0))]);
    assert!(e.contains("materials.x.alpha_v"), "{e}");
    let e = err(&[("alpha", num(0.0))]);
    assert!(e.contains("materials.x.alpha:"), "{e}");
    let e = err(&[("alpha", string("rough"))]);
    assert!(
        e.contains("materials.x.alpha: roughness along both axes (isotropic), a number in [0.0001, 1]; got \"rough\""),
        "{e}"
    );
    let e = err(&[("alpha_u", num(0.1))]);
    assert!(
        e.contains("materials.x.alpha_v") && e.contains("together"),
        "{e}"
    );
    let e = err(&[("alpha", num(0.1)), ("alpha_v", num(0.1))]);
    assert!(
        e.contains("materials.x.alpha_v") && e.contains("either"),
        "{e}"
    );
    let e = err(&[("distribution", string("ggxx"))]);
    assert!(
        e.contains("materials.x.distribution") && e.contains("\"ggx\""),
        "{e}"
    );
    let e = err(&[("shadowing", string("smith"))]);
    assert!(
        e.contains("materials.x.shadowing") && e.contains("separable"),
        "{e}"
    );
    let e = err(&[("reflectance", num(1.5))]);
    assert!(e.contains("materials.x.reflectance"), "{e}");
    let e = err(&[("roughness", num(0.1))]);
    assert!(e.contains("materials.x.roughness: unknown key"), "{e}");
}
