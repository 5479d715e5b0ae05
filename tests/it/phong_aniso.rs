//! Tests of the Ashikhmin–Shirley BRDF (`phong_aniso`) through the public API and the
//! `lustre::brdf::check` harness: χ² sampling tests, weights, energy, reciprocity, the
//! quarter-turn symmetry of swapped exponents, numeric stress and parameter errors.

use lustre::brdf::check::{
    chi2_test_with, direction, integrate_sphere, reciprocity_max_error, sanity_check,
    weight_matches_eval, white_furnace, Chi2Config, Domain, Mismatched, Pcg32,
};
use lustre::brdf::phong_aniso::PhongAniso;
use lustre::brdf::{Brdf, BrdfRef, BRDFS};
use lustre::math::{Rgb, Vec2, Vec3};
use lustre::params::value::Value;
use lustre::params::Params;
use std::collections::BTreeMap;

/// χ² tests run by this file, for the Šidák correction.
const CHI2_TESTS: usize = 4 * 3 + 3 * 3 + 2;
/// Samples per χ² test.
const CHI2_SAMPLES: usize = 400_000;
/// Incident polar angles in degrees (the azimuth is 30°, off both axes).
const ANGLES: [f64; 3] = [0.0, 45.0, 80.0];
/// (rs, rd) mixes: specular only, diffuse-heavy (the defaults' proportions), balanced.
const MIXES: [(f32, f32); 3] = [(0.05, 0.0), (0.05, 0.8), (0.4, 0.5)];

fn num(x: f64) -> Value {
    Value::Number(x)
}

fn string(s: &str) -> Value {
    Value::Str(s.to_string())
}

fn build(pairs: &[(&str, Value)]) -> anyhow::Result<BrdfRef> {
    let mut all = vec![("type", string("phong_aniso"))];
    all.extend_from_slice(pairs);
    let map: BTreeMap<String, Value> = all
        .iter()
        .map(|(k, v)| (k.to_string(), v.clone()))
        .collect();
    BRDFS.build(&mut Params::new("scene.lua", "materials.x", map), None)
}

fn phong(nu: f64, nv: f64, rs: f32, rd: f32) -> BrdfRef {
    build(&[
        ("nu", num(nu)),
        ("nv", num(nv)),
        ("rs", num(rs as f64)),
        ("rd", num(rd as f64)),
    ])
    .unwrap()
}

fn assert_chi2(name: &str, brdf: &dyn Brdf, wi: Vec3, cfg: &Chi2Config) {
    let r = chi2_test_with(brdf, wi, cfg);
    let report = format!("{name}, wi = {wi}: {}", r.summary());
    assert!(r.passed(CHI2_TESTS), "χ² failed: {report}");
    // The density is normalized up to the mass of the reflections below the horizon.
    let sigma = (r.none_fraction.max(1e-6) / cfg.samples as f64).sqrt();
    assert!(r.pdf_integral <= 1.0 + 1e-4, "∫pdf > 1: {report}");
    assert!(
        (r.pdf_integral - (1.0 - r.none_fraction)).abs() < 6.0 * sigma + 1e-4,
        "∫pdf vs None: {report}"
    );
}

/// χ² over the exponent pairs × incident angles, with the color mixes in a Latin square (every
/// pair and every angle meets every mix).
fn chi2_exponents(pairs: &[(f64, f64)], seed0: u64) {
    for (i, &(nu, nv)) in pairs.iter().enumerate() {
        for (j, theta) in ANGLES.into_iter().enumerate() {
            let (rs, rd) = MIXES[(i + j) % MIXES.len()];
            let brdf = phong(nu, nv, rs, rd);
            let cfg = Chi2Config {
                samples: CHI2_SAMPLES,
                seed: seed0 + (3 * i + j) as u64,
                ..Chi2Config::default()
            };
            let name = format!("({nu}, {nv}), rs = {rs}, rd = {rd}");
            assert_chi2(&name, brdf.as_ref(), direction(theta, 30.0), &cfg);
        }
    }
}

#[test]
fn chi2_isotropic() {
    chi2_exponents(&[(10.0, 10.0), (100.0, 100.0)], 100);
}

#[test]
fn chi2_anisotropic() {
    chi2_exponents(&[(1000.0, 10.0), (10.0, 1000.0)], 200);
}

/// Rough lobes lose much of their mass below the horizon (`None` samples).
#[test]
fn chi2_rough() {
    chi2_exponents(&[(1.0, 1.0), (1e-3, 1e-3), (0.0, 30.0)], 300);
}

/// Lobes a few hundredths of a radian wide need finer bins than the default grid.
#[test]
fn chi2_sharp() {
    let cfg = Chi2Config {
        samples: CHI2_SAMPLES,
        seed: 400,
        cos_bins: 200,
        phi_bins: 600,
        domain: Domain::UpperHemisphere,
        ..Chi2Config::default()
    };
    for (nu, nv) in [(1e4, 1e4), (1e4, 100.0)] {
        let brdf = phong(nu, nv, 0.05, 0.5);
        assert_chi2(
            &format!("({nu}, {nv})"),
            brdf.as_ref(),
            direction(45.0, 30.0),
            &cfg,
        );
    }
}

#[test]
fn chi2_rejects_wrong_densities() {
    let cases = [
        ("swapped exponents", (300.0, 30.0), (30.0, 300.0)),
        ("exponent 100 vs 110", (100.0, 100.0), (110.0, 110.0)),
    ];
    for (name, (su, sv), (du, dv)) in cases {
        let b = Mismatched {
            sampler: phong(su, sv, 0.05, 0.0),
            density: phong(du, dv, 0.05, 0.0),
        };
        let cfg = Chi2Config {
            samples: 200_000,
            seed: 5,
            ..Chi2Config::default()
        };
        let r = chi2_test_with(&b, direction(45.0, 30.0), &cfg);
        assert!(!r.passed(1), "{name}: accepted: {}", r.summary());
    }
}

#[test]
fn half_vectors_are_exactly_normalized() {
    for (nu, nv) in [(0.0, 0.0), (1.0, 1.0), (10.0, 1000.0), (100.0, 3.0)] {
        let m = PhongAniso::new(nu, nv, Rgb::splat(0.05), Rgb::splat(0.5));
        let f = |w: Vec3| m.half_vector_pdf(w.as_dvec3().normalize());
        let total = integrate_sphere(&f, Domain::UpperHemisphere, 1e-5);
        assert!((total - 1.0).abs() < 1e-4, "({nu}, {nv}): ∫p_h = {total}");
    }
}

#[test]
fn weight_equals_eval_cos_over_pdf() {
    for (nu, nv) in [(1e-3, 1e-3), (10.0, 10.0), (1000.0, 10.0), (1e6, 1e4)] {
        for (rs, rd) in MIXES {
            let brdf = phong(nu, nv, rs, rd);
            for theta in [0.0, 30.0, 60.0, 80.0, 89.0] {
                let wi = direction(theta, 30.0);
                let worst = weight_matches_eval(brdf.as_ref(), wi, 10_000, 7)
                    .unwrap_or_else(|e| panic!("({nu}, {nv}), {rs}/{rd}, wi = {wi}: {e}"));
                assert!(worst < 1e-3, "({nu}, {nv}): {worst}");
            }
        }
    }
}

/// Energy. A specular sample's weight is F · cos θo / max(cos θi, cos θo) ≤ F, and the diffuse
/// term integrates to rd (1 − rs)(1 − (1 − cos θi/2)⁵). A sweep over exponents 1e-3…1e6 (also
/// anisotropic), rs 0…1 with rd = 1 and incidence 0…89.5° never measured an albedo above 1 (the
/// largest, 0.998, is the sharp-lobe limit rs + (1 − rs)·31/32 at rs = 0.95); the model instead
/// loses energy towards grazing and for rough lobes (reflections below the horizon and the
/// 1/max(cos θi, cos θo) factor), e.g. 0.14 for rs = 1, n = 1e-3 at normal incidence.
#[test]
fn white_furnace_energy() {
    let exps = [1e-3, 1.0, 10.0, 100.0, 1e4, 1e6];
    let thetas = [0.0, 30.0, 60.0, 80.0, 89.0];
    // rs = 1: F ≡ 1, no diffuse term, every weight ≤ 1 exactly.
    for &n in &exps {
        for &theta in &thetas {
            let brdf = phong(n, n, 1.0, 1.0);
            let a = white_furnace(brdf.as_ref(), direction(theta, 30.0), 10_000, 3);
            assert!(
                a.is_finite() && a > 0.0 && a <= 1.0,
                "rs = 1, n = {n}, {theta}°: {a}"
            );
        }
    }
    // A white diffuse base under every lobe, isotropic and anisotropic: at most 1 (+ noise).
    for &nu in &exps {
        for nv in [nu, 1.0] {
            for rs in [0.0, 0.05, 0.5, 0.9] {
                for &theta in &thetas {
                    let brdf = phong(nu, nv, rs, 1.0);
                    let a = white_furnace(brdf.as_ref(), direction(theta, 60.0), 10_000, 4);
                    assert!(
                        a.is_finite() && a > 0.0 && a <= 1.0 + 3e-3,
                        "({nu}, {nv}), rs = {rs}, {theta}°: albedo {a}"
                    );
                }
            }
        }
    }
    // The sharp-lobe limit: F ≈ F(cos θi), nothing lost, so the albedo is
    // F(cos θi) + rd (1 − rs)(1 − (1 − cos θi/2)⁵).
    for (rs, rd) in [(0.0f64, 0.8f64), (0.05, 0.5), (0.95, 1.0)] {
        for theta in [0.0f64, 60.0] {
            let c = theta.to_radians().cos();
            let expect = rs
                + (1.0 - rs) * (1.0 - c).powi(5)
                + rd * (1.0 - rs) * (1.0 - (1.0 - c / 2.0).powi(5));
            let brdf = phong(1e6, 1e6, rs as f32, rd as f32);
            let a = white_furnace(brdf.as_ref(), direction(theta, 30.0), 100_000, 5);
            assert!(
                (a - expect).abs() < 3e-3,
                "rs = {rs}, rd = {rd}, {theta}°: albedo {a}, expected {expect}"
            );
        }
    }
    // Rough lobes lose energy: most of a uniform half-vector lobe reflects below the horizon.
    let a = white_furnace(phong(1e-3, 1e-3, 1.0, 0.0).as_ref(), Vec3::Z, 20_000, 6);
    assert!(a < 0.2, "rough mirror albedo {a}");
    // The defaults reflect less than they receive.
    let d = build(&[]).unwrap();
    for &theta in &thetas {
        let a = white_furnace(d.as_ref(), direction(theta, 30.0), 20_000, 6);
        assert!(a > 0.1 && a < 1.0, "defaults at {theta}°: {a}");
    }
}

#[test]
fn reciprocity() {
    for (nu, nv) in [(1e-3, 1e-3), (10.0, 10.0), (1000.0, 10.0), (10.0, 1e5)] {
        let brdf = phong(nu, nv, 0.3, 0.6);
        let e = reciprocity_max_error(brdf.as_ref(), 20_000, 11);
        assert!(e < 1e-6, "({nu}, {nv}): reciprocity error {e}");
    }
}

/// Rotating both directions by 90° about the normal turns the tangent into the binormal: a
/// material with swapped exponents must then give the same values (what a frame map that turns
/// the tangent by 90° relies on).
#[test]
fn swapping_exponents_is_a_quarter_turn() {
    let rot = |w: Vec3| Vec3::new(-w.y, w.x, w.z);
    let mut rng = Pcg32::new(17, 3);
    for (nu, nv) in [(1000.0, 10.0), (1.0, 300.0), (1e5, 1e-3)] {
        let a = phong(nu, nv, 0.1, 0.4);
        let b = phong(nv, nu, 0.1, 0.4);
        let close = |x: f64, y: f64| (x - y).abs() <= 1e-5 * x.abs().max(y.abs()) + 1e-30;
        for i in 0..20_000 {
            let wi = rng.hemisphere();
            let wo = if i % 2 == 0 {
                rng.hemisphere()
            } else {
                // Near the mirror direction, where the lobe's shape matters.
                let m = Vec3::new(-wi.x, -wi.y, wi.z) + 0.1 * rng.next_f32() * rng.sphere();
                m.normalize()
            };
            let (fa, fb) = (
                a.eval(wi, wo, Vec2::ZERO),
                b.eval(rot(wi), rot(wo), Vec2::ZERO),
            );
            for c in 0..3 {
                assert!(
                    close(fa[c] as f64, fb[c] as f64),
                    "({nu}, {nv}): f({wi}, {wo}) = {fa} vs rotated {fb}"
                );
            }
            let (pa, pb) = (
                a.pdf(wi, wo, Vec2::ZERO),
                b.pdf(rot(wi), rot(wo), Vec2::ZERO),
            );
            assert!(close(pa as f64, pb as f64), "pdf {pa} vs rotated {pb}");
        }
        // The sampled lobe is the same one: the mean sampled direction turns with it.
        let wi = direction(45.0, 30.0);
        let mean = |brdf: &BrdfRef, wi: Vec3| {
            let mut rng = Pcg32::new(5, 5);
            let mut sum = Vec3::ZERO;
            for _ in 0..20_000 {
                if let Some(s) = brdf.sample(wi, rng.next_2d(), Vec2::ZERO) {
                    sum += s.wo * s.weight.x;
                }
            }
            sum / 20_000.0
        };
        let (ma, mb) = (mean(&a, wi), mean(&b, rot(wi)));
        assert!((rot(ma) - mb).length() < 0.02, "({nu}, {nv}): {ma} vs {mb}");
    }
}

#[test]
fn stress_no_nan_inf_or_negative() {
    let exps = [0.0, 1e-3, 1.0, 100.0, 1e4, 1e6, 1e7];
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
    for &nu in &exps {
        for nv in [nu, 1e-3, 1e6] {
            for (rs, rd) in [(0.0, 0.0), (0.05, 0.5), (1.0, 1.0), (0.0, 1.0)] {
                let brdf = phong(nu, nv, rs, rd);
                for (i, &wi) in wis.iter().enumerate() {
                    sanity_check(brdf.as_ref(), wi, 300, i as u64)
                        .unwrap_or_else(|e| panic!("({nu}, {nv}), {rs}/{rd}: {e}"));
                    if wi.z <= 0.0 {
                        assert!(brdf.sample(wi, Vec2::splat(0.3), Vec2::ZERO).is_none());
                    }
                }
                // The exact mirror direction (h = n) and its neighbours.
                for wi in [Vec3::Z, direction(45.0, 30.0), direction(89.0, 0.0)] {
                    let wo = Vec3::new(-wi.x, -wi.y, wi.z);
                    let f = brdf.eval(wi, wo, Vec2::ZERO);
                    let p = brdf.pdf(wi, wo, Vec2::ZERO);
                    assert!(
                        f.is_finite() && f.min_element() >= 0.0 && p.is_finite() && p > 0.0,
                        "({nu}, {nv}) mirror of {wi}: f = {f}, pdf = {p}"
                    );
                }
            }
        }
    }
}

#[test]
fn needs_frame_only_when_anisotropic() {
    assert!(!phong(10.0, 10.0, 0.05, 0.5).needs_frame());
    assert!(phong(10.0, 11.0, 0.05, 0.5).needs_frame());
    let d = build(&[]).unwrap();
    assert!(!d.needs_frame() && !d.is_delta());
}

#[test]
fn bad_params_name_the_key_path() {
    let err = |pairs: &[(&str, Value)]| match build(pairs) {
        Ok(_) => panic!("accepted {pairs:?}"),
        Err(e) => e.to_string(),
    };
    let e = err(&[("nu", num(-1.0))]);
    assert!(
        e.contains("materials.x.nu:") && e.contains("[0, 10000000]") && e.contains("-1"),
        "{e}"
    );
    let e = err(&[("nv", num(2e7))]);
    assert!(e.contains("materials.x.nv:"), "{e}");
    let e = err(&[("nu", string("sharp"))]);
    assert!(
        e.contains("materials.x.nu: Phong exponent along the tangent")
            && e.contains("; got \"sharp\""),
        "{e}"
    );
    let e = err(&[("rs", num(1.5))]);
    assert!(e.contains("materials.x.rs:") && e.contains("[0, 1]"), "{e}");
    let e = err(&[("rd", Value::List(vec![num(0.5), num(-0.1), num(0.5)]))]);
    assert!(e.contains("materials.x.rd:"), "{e}");
    let e = err(&[("rd", Value::List(vec![num(0.5), num(0.5)]))]);
    assert!(e.contains("materials.x.rd:"), "{e}");
    let e = err(&[("n_u", num(10.0))]);
    assert!(
        e.contains("materials.x.n_u: unknown key") && e.contains("\"nu\""),
        "{e}"
    );
}
