//! The `fibre` stress family: closed wobbly tubes (smooth or polyline, round or flattened, with
//! varying radii, 3 to 23 sides, 1 to 5 steps) and open cylinders (random axes, radii and
//! scales, sometimes sheared), at scales from 1e-3 to 1e4 and offset from the origin, with far
//! copies so both BVH levels are used. Rays start inside each tube (on its centre curve) and go
//! anywhere or exactly at its vertices; cylinder rays come from anywhere, along the axis too.

use lustre::geometry::bvh::{Geometry, GeometryBuilder};
use lustre::geometry::cylinder::Cylinder;
use lustre::geometry::transform::Transform;
use lustre::geometry::tube::{Curve, Tube};
use lustre::geometry::{Hit, Ray};
use lustre::math::{Vec2, Vec3};
use proptest::prelude::*;

/// One tube, one cylinder and a batch of rays.
#[derive(Clone, Debug)]
pub struct FibreCase {
    /// Scale of everything.
    pub scale: f32,
    /// Offset from the origin (in units of the scale).
    pub offset: [f32; 3],
    /// The tube's wobble: radial and vertical offsets of its points around a unit circle.
    pub wobble: Vec<(f32, f32)>,
    /// Section semi-axes (relative) and their per-point variation.
    pub section: (f32, f32, f32),
    /// Sides, steps, polyline.
    pub mesh: (u32, u32, bool),
    /// The cylinder: axis end points, radius, shear.
    pub cylinder: ([f32; 3], [f32; 3], f32, f32),
    /// Rays: a parameter along the tube's points, a direction or a vertex to aim at.
    pub rays: Vec<(f32, [f32; 2], Option<usize>)>,
}

/// Strategy for [`FibreCase`].
pub fn fibre_case() -> impl Strategy<Value = FibreCase> {
    let scale = prop_oneof![Just(1e-3f32), Just(1.0f32), Just(1e4f32), 1e-3f32..1e4];
    let coord = -3.0f32..3.0;
    (
        scale,
        [-50.0f32..50.0, -50.0f32..50.0, -50.0f32..50.0],
        proptest::collection::vec((-0.15f32..0.15, -0.15f32..0.15), 5..24),
        (0.01f32..0.12, 0.3f32..1.0, 0.0f32..0.5),
        (3u32..24, 1u32..6, any::<bool>()),
        (
            [coord.clone(), coord.clone(), coord.clone()],
            [coord.clone(), coord.clone(), coord],
            1e-3f32..1.0,
            -1.0f32..1.0,
        ),
        proptest::collection::vec(
            (
                0.0f32..1.0,
                [0.0f32..1.0, 0.0f32..1.0],
                proptest::option::weighted(0.3, 0usize..1 << 20),
            ),
            100,
        ),
    )
        .prop_map(
            |(scale, offset, wobble, section, mesh, cylinder, rays)| FibreCase {
                scale,
                offset,
                wobble,
                section,
                mesh,
                cylinder,
                rays,
            },
        )
}

fn place(case: &FibreCase) -> Transform {
    let s = case.scale;
    Transform::new(
        glam::Affine3A::from_translation(Vec3::from(case.offset) * s)
            * glam::Affine3A::from_scale(Vec3::splat(s)),
    )
}

/// The tube of a case (in its own frame) and its centre points.
fn tube(case: &FibreCase) -> Tube {
    let n = case.wobble.len();
    let points = (0..n)
        .map(|i| {
            let a = i as f32 / n as f32 * std::f32::consts::TAU;
            let (dr, dz) = case.wobble[i];
            Vec3::new((1.0 + dr) * a.cos(), (1.0 + dr) * a.sin(), dz)
        })
        .collect();
    let (r, aspect, vary) = case.section;
    let radii = (0..n)
        .map(|i| Vec2::new(r, r * aspect) * (1.0 - vary * ((i % 3) as f32 / 3.0)))
        .collect();
    let (sides, steps, poly) = case.mesh;
    Tube {
        points,
        radii,
        curve: if poly { Curve::Polyline } else { Curve::Smooth },
        closed: true,
        up: Vec3::new(0.1, 0.2, 1.0),
        sides,
        steps,
    }
}

fn finite_hit(h: &Hit) -> Result<(), String> {
    let unit = |v: Vec3| (v.length() - 1.0).abs() < 1e-4;
    if !(h.t.is_finite() && h.p.is_finite() && h.dpdu.is_finite() && h.dpdv.is_finite()) {
        return Err(format!("not finite: {h:?}"));
    }
    if !unit(h.ng) || !unit(h.ns) {
        return Err(format!("normals not unit: {h:?}"));
    }
    if !(0.0..=1.0).contains(&h.uv.x) || !(0.0..=1.0).contains(&h.uv.y) {
        return Err(format!("uv outside [0, 1]²: {h:?}"));
    }
    Ok(())
}

/// The properties: every ray from inside the closed tube hits it (no escape through a seam, a
/// joint or the closing ring) and is occluded; every hit (tube or cylinder) is finite with unit
/// normals and uvs in [0, 1]²; the BVH agrees with the flat loop.
pub fn check_fibre(case: &FibreCase) -> Result<(), String> {
    let to_world = place(case);
    let spec = tube(case);
    let mesh = spec
        .sweep(&to_world)
        .map_err(|e| format!("sweep: {}: {}", e.key, e.msg))?;
    let (a, b, r, shear) = case.cylinder;
    let local = Transform::new(glam::Affine3A::from_mat3(glam::Mat3::from_cols(
        Vec3::X,
        Vec3::new(shear, 1.0, 0.0),
        Vec3::Z,
    )));
    let shape = Transform::new(to_world.m * local.m);
    let (a, b) = (Vec3::from(a), Vec3::from(b) + Vec3::splat(0.01));
    let Some(cyl) = Cylinder::between(a, b, r, &shape) else {
        return Err("a valid cylinder was rejected".into());
    };
    let mut builder = GeometryBuilder::default();
    builder.add_mesh(mesh.clone());
    builder.add_cylinder(cyl.clone());
    for k in 0..8 {
        let far = Transform::new(
            glam::Affine3A::from_translation(Vec3::splat(200.0 * case.scale * (k + 1) as f32))
                * to_world.m,
        );
        builder.add_cylinder(Cylinder::between(a, b, r, &far).unwrap());
    }
    let geo: Geometry = builder.build();
    let n = spec.points.len();
    for (i, &(along, d, aim)) in case.rays.iter().enumerate() {
        // A point on the centre polyline between two of the tube's points (inside the tube:
        // the wobble keeps the curve within a small fraction of a radius of the chords).
        let k = ((along * n as f32) as usize).min(n - 1);
        let o = to_world.point(spec.points[k]);
        let dir = match aim {
            Some(v) => (mesh.positions[v % mesh.positions.len()] - o).normalize(),
            None => lustre::math::sampling::uniform_sphere(Vec2::from(d)),
        };
        let ray = Ray::new(o, dir);
        let hit = geo
            .intersect(&ray)
            .ok_or_else(|| format!("ray {i} from {o} along {dir} escaped the closed tube"))?;
        finite_hit(&hit).map_err(|e| format!("ray {i}: {e}"))?;
        if !geo.occluded(&Ray {
            tmax: 1e3 * case.scale,
            ..ray
        }) {
            return Err(format!("ray {i}: not occluded inside the closed tube"));
        }
        // Cylinder rays: from the tube's point towards a random point near the cylinder, and
        // along its axis.
        let target = cyl
            .to_world
            .point(Vec3::new(d[0] * 2.0 - 1.0, d[1] * 2.0 - 1.0, along));
        let axis = cyl.to_world.vector(Vec3::Z).normalize();
        let origin_in = cyl.to_world.point(Vec3::new(0.3 * d[0], 0.3 * d[1], along));
        for ray in [
            Ray::new(o, (target - o).normalize()),
            Ray::new(origin_in, axis),
            Ray::new(origin_in, (axis + Vec3::splat(1e-7)).normalize()),
        ] {
            if !ray.d.is_finite() {
                continue;
            }
            let (h, f) = (geo.intersect(&ray), geo.intersect_flat(&ray));
            match (&h, &f) {
                (Some(h), Some(f)) if (h.t - f.t).abs() <= 1e-4 * h.t.max(f.t) => {
                    finite_hit(h).map_err(|e| format!("ray {i}: {e}"))?
                }
                (None, None) => {}
                _ => return Err(format!("ray {i}: BVH {h:?} vs flat {f:?}")),
            }
        }
    }
    Ok(())
}
