//! Geometry stress (issue 7 item 3): rays from inside closed meshes with zero-area triangles and
//! duplicate vertices, aimed exactly at edges and vertices, never escape, and hits are finite and
//! consistent (10⁵ proptest cases; `LUSTRE_STRESS_CASES=N` scales). The fibre shapes (issue 16):
//! closed tubes of every curve, section and resolution never let a ray out, and cylinder hits
//! are finite and agree between the BVH and the flat loop.

use crate::common::stress;

use stress::{cases, check_triangle_batch, run_proptest, triangle_batch, BATCH, SUITE_CASES};

#[test]
fn rays_along_edges_never_leak_out_of_closed_meshes() {
    run_proptest(
        "triangle",
        cases(SUITE_CASES) / BATCH as u64,
        triangle_batch(),
        check_triangle_batch,
    );
}

#[test]
fn rays_never_leak_out_of_closed_tubes_and_cylinder_hits_are_sound() {
    use crate::common::stress_shapes::{check_fibre, fibre_case};
    run_proptest(
        "fibre",
        cases(SUITE_CASES) / BATCH as u64,
        fibre_case(),
        check_fibre,
    );
}

use lustre::geometry::bvh::{AccelKind, GeometryBuilder};
use lustre::geometry::mesh::Mesh;
use lustre::geometry::Ray;
use lustre::math::Vec3;

/// A unit octahedron scaled by `s` around `c`, plus far copies so the BVH is used.
fn octahedra(s: f32, c: Vec3, kind: AccelKind) -> lustre::geometry::bvh::Geometry {
    let v = [Vec3::X, -Vec3::X, Vec3::Y, -Vec3::Y, Vec3::Z, -Vec3::Z];
    let faces = [
        [0, 2, 4],
        [2, 1, 4],
        [1, 3, 4],
        [3, 0, 4],
        [2, 0, 5],
        [1, 2, 5],
        [3, 1, 5],
        [0, 3, 5],
    ];
    let mesh = |off: Vec3| Mesh {
        positions: v.iter().map(|p| (*p + off) * s + c).collect(),
        triangles: faces.to_vec(),
        ..Mesh::default()
    };
    let mut b = GeometryBuilder::default();
    b.add_mesh(mesh(Vec3::ZERO));
    for k in 0..4 {
        b.add_mesh(mesh(Vec3::splat(50.0 + k as f32)));
    }
    b.build_with(kind)
}

#[test]
fn rays_through_shared_edges_and_vertices_hit_at_every_scale() {
    // Regression: Möller–Trumbore let rays through shared edges escape (at 1e4: 1 in ~10⁴ edge
    // rays), and obvhs's compressed BVH culled boxes closer than t = 1e-4 (a scene at 1e-3 lost
    // its nearby geometry) and boxes touched exactly at a corner.
    for kind in [AccelKind::CwBvh, AccelKind::Bvh2] {
        for s in [1e-3f32, 1.0, 1e4] {
            for c in [Vec3::ZERO, Vec3::new(1.5683, 2.3053, 0.0) * s] {
                let g = octahedra(s, c, kind);
                let o = c + Vec3::new(0.1, -0.05, 0.2) * s;
                let mut misses = 0;
                let n = 2000;
                for i in 0..n {
                    // Points on the edges (and vertices) of the octahedron.
                    let a = [Vec3::X, -Vec3::X, Vec3::Y, -Vec3::Y][i % 4];
                    let b = [Vec3::Z, -Vec3::Z][(i / 4) % 2];
                    let x = (i / 8) as f32 / (n / 8) as f32;
                    let target = (a * (1.0 - x) + b * x) * s + c;
                    let ray = Ray::new(o, (target - o).normalize());
                    if g.intersect(&ray).is_none()
                        || !g.occluded(&Ray {
                            tmax: 2.0 * s,
                            ..ray
                        })
                    {
                        misses += 1;
                    }
                }
                assert_eq!(
                    misses, 0,
                    "{kind:?}, scale {s}, centre {c}: {misses} of {n} escaped"
                );
            }
        }
    }
}

#[test]
fn slivers_are_no_false_occluders() {
    // Regression: a collinear triangle that f32 rounding made a hair wide returned a wrong
    // distance (t = 8192 for a plane crossed at 8987), blocking rays it does not touch.
    let s = 1e4f32;
    let a = Vec3::new(5773.5024, -16279.906, 15631.488);
    let b = Vec3::new(5773.5024, -27826.91, 4084.4834);
    let mid = a.lerp(b, 0.5);
    let mut m = Mesh {
        positions: vec![a, mid, b],
        triangles: vec![[0, 1, 2]],
        ..Mesh::default()
    };
    m.positions.push(Vec3::splat(-3.0 * s));
    let mut g = GeometryBuilder::default();
    g.add_mesh(m);
    let geo = g.build();
    let o = Vec3::new(-710.2144, -22275.086, 6909.5356);
    let target = Vec3::new(5771.3413, -27821.21, 4089.2742);
    assert!(geo
        .intersect(&Ray::new(o, (target - o).normalize()))
        .is_none());
}
