//! Numerical stress of the shading-frame composition and every built-in frame map (issue 7
//! item 3): degenerate hit frames, tangent overrides and adversarial map values always give a
//! finite orthonormal frame, with fallbacks counted. 10⁵ cases; `LUSTRE_STRESS_CASES=N` scales.

use crate::common::stress;

use lustre::math::{Vec2, Vec3};
use lustre::scene::shading::Tangent;
use stress::{
    cases, check_frame, check_frame_batch, frame_batch, run_proptest, FrameCase, MapSpec, BATCH,
    SUITE_CASES,
};

#[test]
fn frames_are_always_orthonormal_and_fallbacks_counted() {
    run_proptest(
        "frame",
        cases(SUITE_CASES) / BATCH as u64,
        frame_batch(),
        check_frame_batch,
    );
}

#[test]
fn degenerate_inputs_are_counted_and_valid_ones_are_not() {
    let case = |dpdu: Vec3, map: MapSpec| FrameCase {
        dpdu,
        ns: Vec3::Z,
        uv: Vec2::splat(0.3),
        tangent: Tangent::Plain,
        map,
    };
    // A NaN map value falls back (and the check accepts it); so does a zero tangent.
    check_frame(&case(Vec3::X, MapSpec::Fixed(Vec3::NAN, Vec3::Z))).unwrap();
    check_frame(&case(Vec3::ZERO, MapSpec::None)).unwrap();
    check_frame(&case(Vec3::Z, MapSpec::Fixed(Vec3::Z, Vec3::Z))).unwrap();
    // A valid everything passes too.
    check_frame(&case(
        Vec3::X,
        MapSpec::Fixed(Vec3::Y, Vec3::new(0.1, 0.0, 1.0)),
    ))
    .unwrap();
}

#[test]
fn a_tangent_angle_beyond_f32_falls_back_instead_of_nan() {
    // Regression: `tangent = 1e39` (degrees) became an infinite f32 angle whose sine is NaN, and
    // the NaN tangent reached the shading frame.
    use lustre::geometry::Hit;
    use lustre::integrator::{shading_frame, Counters};
    use lustre::scene::shading::ShapeShading;
    let hit = Hit {
        t: 1.0,
        p: Vec3::ZERO,
        ng: Vec3::Z,
        ns: Vec3::Z,
        uv: Vec2::ZERO,
        dpdu: Vec3::X,
        dpdv: Vec3::Y,
        shape: 0,
        uv_pending: None,
    };
    let shading = ShapeShading {
        tangent: Tangent::Angle(((1e39f64) as f32).to_radians()),
        frame_map: None,
        lod: None,
    };
    let mut c = Counters::default();
    let f = shading_frame(&shading, &hit, Vec3::Z, &mut c);
    assert!(f.t.is_finite() && (f.t - Vec3::X).length() < 1e-6, "{f:?}");
    assert_eq!(c.frame_fallbacks, 1);
}

#[test]
fn nearly_parallel_tangents_still_give_orthogonal_frames() {
    // Regression: Gram–Schmidt of a tangent within ~1e-4 rad of the normal left an error of
    // ε/1e-4 along the normal in f32 (t·n = 6e-4); a second pass removes it.
    use lustre::math::Frame;
    let n = Vec3::new(0.8431607, 0.0, -0.5376617).normalize();
    for k in 1..40 {
        let eps = 10f32.powf(-(k as f32) / 8.0); // 0.75 … 1e-5 rad off the normal
        let t = (n + Vec3::new(0.3, 1.0, 0.2).normalize() * eps) * 1e3;
        if let Some(f) = Frame::from_tangent_normal(t, n) {
            assert!(f.t.dot(n).abs() < 1e-6, "eps = {eps}: t·n = {}", f.t.dot(n));
            assert!((f.t.length() - 1.0).abs() < 1e-6);
        }
    }
}
