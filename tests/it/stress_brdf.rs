//! Numerical stress of every BRDF plugin (design §3, issue 7 item 3): 10⁵ proptest cases over
//! extreme parameters and directions; see `tests/it/common/stress.rs` for the properties.
//! `LUSTRE_STRESS_CASES=N` changes the count (the 10⁸ run is `examples/stress.rs`).

use crate::common::stress;

use stress::{
    brdf_batch, cases, check_brdf, check_brdf_batch, run_proptest, BrdfCase, MaterialSpec, BATCH,
    SUITE_CASES,
};

#[test]
fn brdfs_stay_finite_nonnegative_reciprocal_and_consistent() {
    run_proptest(
        "brdf",
        cases(SUITE_CASES) / BATCH as u64,
        brdf_batch(),
        check_brdf_batch,
    );
}

#[test]
fn every_stress_table_builds_and_is_not_trivially_zero() {
    // The tables must be real lobes (all but the deliberately zero one), or the stress would
    // exercise nothing.
    let tables = stress::tables();
    for (i, (name, _)) in stress::TABLES.iter().enumerate() {
        let a = tables[i].albedo(Default::default());
        if *name == "tabulated_zero" {
            assert_eq!(a.max_element(), 0.0, "{name}: {a}");
        } else if *name == "flat_near_one_ior" {
            // ((n − 1)/(n + 1))² = 2.5e-9 at normal incidence for n = 1.0001.
            assert!((a.x / 2.5e-9 - 1.0).abs() < 0.05, "{name}: albedo {a}");
        } else {
            assert!(a.max_element() > 1e-3, "{name}: albedo {a}");
        }
    }
}

#[test]
fn the_properties_catch_broken_models() {
    // A model that is not reciprocal and one whose sample weight disagrees with eval must fail:
    // the checks have power.
    use lustre::brdf::{Brdf, BrdfSample};
    use lustre::math::{Rgb, Vec2, Vec3};
    struct Skewed;
    impl Brdf for Skewed {
        fn eval(&self, wi: Vec3, wo: Vec3, _: Vec2) -> Rgb {
            if wi.z > 0.0 && wo.z > 0.0 {
                Rgb::splat(wi.z / std::f32::consts::PI)
            } else {
                Rgb::ZERO
            }
        }
        fn pdf(&self, wi: Vec3, wo: Vec3, _: Vec2) -> f32 {
            if wi.z > 0.0 && wo.z > 0.0 {
                wo.z / std::f32::consts::PI
            } else {
                0.0
            }
        }
        fn sample(&self, wi: Vec3, _: Vec2, _: Vec2) -> Option<BrdfSample> {
            (wi.z > 0.0).then_some(BrdfSample {
                wo: Vec3::Z,
                weight: Rgb::ONE,
                pdf: 1.0 / std::f32::consts::PI,
            })
        }
        fn albedo(&self, _: Vec2) -> Rgb {
            Rgb::ONE
        }
    }
    let b = Skewed;
    let wi = Vec3::new(0.6, 0.0, 0.8);
    let wo = Vec3::new(0.0, 0.0, 1.0);
    let e = stress::check_brdf_with(&b, false, wi, wo, Vec2::splat(0.3)).unwrap_err();
    assert!(e.contains("reciprocal"), "{e}");
    let e = stress::check_brdf_with(&b, false, wi, wi, Vec2::splat(0.3)).unwrap_err();
    assert!(e.contains("weight"), "{e}");
    // And a real plugin passes the same checks at those directions.
    let ok = BrdfCase {
        spec: MaterialSpec::Params(vec![(
            "type",
            lustre::params::value::Value::Str("lambert".into()),
        )]),
        wi,
        wo,
        u: Vec2::splat(0.3),
    };
    check_brdf(&ok).unwrap();
}

#[test]
fn a_diffuse_table_has_no_density_for_wi_on_or_below_the_horizon() {
    // Regression: the Lambertian base under a table mixed its cos θo/π density in even when wi
    // was at or below the horizon, where eval is 0 (found by the property test above).
    use lustre::math::{Vec2, Vec3};
    let table = &stress::tables()[1]; // threads with a diffuse base
    let wo = Vec3::new(0.0, 0.6, 0.8);
    for wi in [Vec3::X, Vec3::new(0.6, 0.0, -0.8), -Vec3::Z] {
        assert_eq!(table.pdf(wi, wo, Vec2::ZERO), 0.0, "wi = {wi}");
        assert_eq!(table.eval(wi, wo, Vec2::ZERO), Vec3::ZERO, "wi = {wi}");
    }
    assert!(table.pdf(Vec3::new(0.6, 0.0, 0.8), wo, Vec2::ZERO) > 0.0);
}
