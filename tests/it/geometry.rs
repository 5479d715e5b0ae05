//! Ray queries: both BVH kinds agree with the brute-force loop, hits lie on the surfaces, and
//! offsets keep working at any scene scale.

use glam::Affine3A;
use lustre::geometry::bvh::{AccelKind, GeometryBuilder};
use lustre::geometry::mesh::Mesh;
use lustre::geometry::rectangle::Rectangle;
use lustre::geometry::sphere::Sphere;
use lustre::geometry::transform::Transform;
use lustre::geometry::{spawn_ray, Ray};
use lustre::math::sampling::uniform_sphere;
use lustre::math::{Vec2, Vec3};

fn scene(kind: AccelKind) -> lustre::geometry::bvh::Geometry {
    let mut g = GeometryBuilder::default();
    g.add_mesh(Mesh::uv_sphere(Vec3::new(0.5, 0.0, 0.0), 0.7, 24, 48));
    g.add_sphere(Sphere::new(
        Vec3::new(-1.0, 0.2, 0.3),
        0.5,
        &Transform::default(),
    ));
    g.add_rect(Rectangle::new(&Transform::new(Affine3A::from_scale(
        Vec3::splat(3.0),
    ))));
    g.build_with(kind)
}

fn rng(state: &mut u64) -> f32 {
    *state = state
        .wrapping_mul(6364136223846793005)
        .wrapping_add(1442695040888963407);
    ((*state >> 40) as f32) / (1u64 << 24) as f32
}

#[test]
fn both_bvh_kinds_match_brute_force() {
    let cw = scene(AccelKind::CwBvh);
    let two = scene(AccelKind::Bvh2);
    let mut s = 9u64;
    let mut hits = 0;
    for i in 0..20_000 {
        let o = uniform_sphere(Vec2::new(rng(&mut s), rng(&mut s))) * 4.0;
        let mut d =
            (Vec3::new(rng(&mut s), rng(&mut s), rng(&mut s)) * 2.0 - 1.0 - o * 0.25).normalize();
        if i % 7 == 0 {
            d.x = -0.0; // −0.0 components once broke CwBvh traversal
            d = d.normalize();
        }
        let ray = Ray::new(o, d);
        let reference = cw.intersect_flat(&ray).map(|h| h.t);
        for g in [&cw, &two] {
            let got = g.intersect(&ray).map(|h| h.t);
            match (reference, got) {
                (Some(a), Some(b)) => {
                    assert!((a - b).abs() <= 1e-5 * a.max(1.0), "ray {i}: {a} vs {b}")
                }
                (None, None) => {}
                other => panic!("ray {i}: {other:?}"),
            }
            // Shadow rays: nothing blocks short of the closest hit; the hit blocks just past it.
            let mut shadow = ray;
            shadow.tmax = reference.map_or(100.0, |t| t * 0.999);
            assert!(
                !g.occluded(&shadow),
                "ray {i}: occluded before the closest hit"
            );
            if let Some(t) = reference {
                shadow.tmax = t * 1.001;
                assert!(
                    g.occluded(&shadow),
                    "ray {i}: the closest hit does not occlude"
                );
            }
        }
        hits += usize::from(reference.is_some());
    }
    assert!(hits > 5_000, "too few hits to mean anything: {hits}");
}

#[test]
fn hits_lie_on_the_surface_and_offsets_escape_it_at_any_scale() {
    for scale in [1e-3f32, 1.0, 1e4] {
        let mut g = GeometryBuilder::default();
        g.add_sphere(Sphere::new(Vec3::ZERO, scale, &Transform::default()));
        let g = g.build();
        let mut s = 3u64;
        for _ in 0..2000 {
            let o = uniform_sphere(Vec2::new(rng(&mut s), rng(&mut s))) * 3.0 * scale;
            let target = uniform_sphere(Vec2::new(rng(&mut s), rng(&mut s))) * 0.5 * scale;
            let ray = Ray::new(o, (target - o).normalize());
            let h = g.intersect(&ray).expect("aimed inside the sphere");
            assert!(
                (h.p.length() / scale - 1.0).abs() < 1e-5,
                "scale {scale}: |p| = {}",
                h.p.length()
            );
            // Leaving the surface outwards must not hit the sphere again (no acne) …
            let out = spawn_ray(
                h.p,
                h.ng,
                uniform_sphere(Vec2::new(rng(&mut s), rng(&mut s))),
            );
            if out.d.dot(h.ng) > 1e-3 {
                assert!(
                    g.intersect(&out).is_none(),
                    "scale {scale}: self-intersection"
                );
            }
            // … and going inwards must find the far side, not leak through.
            let inward = spawn_ray(h.p, h.ng, -h.ng);
            assert!(
                g.intersect(&inward).is_some_and(|x| x.t > scale),
                "scale {scale}: leaked"
            );
        }
    }
}
