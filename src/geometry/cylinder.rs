//! Analytic open cylinders: the unit cylinder x² + y² = 1, 0 ≤ z ≤ 1 in object space (axis +z,
//! no end caps), placed by an affine transform (an elliptic or oblique cylinder under a
//! non-uniform one).
//!
//! u = φ/2π with φ the azimuth about z from +x, v = z. The hit's `dpdu` is the shading tangent
//! and runs **along the axis** (it holds ∂p/∂v; `dpdv` holds ∂p/∂u, around): fibre highlights
//! run across the axis, and `tangent =` overrides and frame maps start from the axis direction.
//! The geometric normal points away from the axis; a ray through an open end hits the inside.

use super::transform::Transform;
use super::{Hit, Ray};
use crate::math::{Vec2, Vec3, PI};
use glam::Affine3A;

/// A placed open cylinder.
#[derive(Clone, Debug)]
pub struct Cylinder {
    /// Unit cylinder → world.
    pub to_world: Transform,
    /// World → unit cylinder.
    pub to_object: Affine3A,
}

impl Cylinder {
    /// The unit cylinder under `to_world`, or `None` when the transform is singular.
    pub fn new(to_world: &Transform) -> Option<Cylinder> {
        let det = to_world.m.matrix3.determinant();
        if !(det.is_finite() && det != 0.0) {
            return None;
        }
        Some(Cylinder {
            to_world: *to_world,
            to_object: to_world.m.inverse(),
        })
    }

    /// The cylinder of `radius` from `p0` to `p1` (object space), then `to_world`; `None` when
    /// `p0 = p1` or the result is singular.
    pub fn between(p0: Vec3, p1: Vec3, radius: f32, to_world: &Transform) -> Option<Cylinder> {
        let axis = p1 - p0;
        let len = axis.length();
        let z = axis.try_normalize()?;
        // Any orthonormal pair around the axis: u = 0 lies along `x`.
        let f = crate::math::Frame::from_normal(z);
        let local = Affine3A::from_cols(
            (f.t * radius).into(),
            (f.b * radius).into(),
            (z * len).into(),
            p0.into(),
        );
        Cylinder::new(&Transform::new(to_world.m * local))
    }

    /// World-space bounds: the union of the boxes of the two end circles.
    pub fn bounds(&self) -> (Vec3, Vec3) {
        let m = self.to_world.m.matrix3;
        // Half extent of a transformed unit circle along each world axis.
        let ext = Vec3::new(
            Vec3::new(m.x_axis.x, m.y_axis.x, 0.0).length(),
            Vec3::new(m.x_axis.y, m.y_axis.y, 0.0).length(),
            Vec3::new(m.x_axis.z, m.y_axis.z, 0.0).length(),
        );
        let c0 = self.to_world.point(Vec3::ZERO);
        let c1 = self.to_world.point(Vec3::Z);
        ((c0.min(c1) - ext), (c0.max(c1) + ext))
    }

    /// World-space surface area (the lateral surface; exact: the integrand is constant along
    /// the axis, and the circumference is summed over 1024 steps).
    pub fn area(&self) -> f32 {
        let n = 1024;
        let dz = self.to_world.vector(Vec3::Z);
        (0..n)
            .map(|k| {
                let phi = (k as f32 + 0.5) / n as f32 * 2.0 * PI;
                let du = self.to_world.vector(Vec3::new(-phi.sin(), phi.cos(), 0.0));
                du.cross(dz).length() * 2.0 * PI / n as f32
            })
            .sum()
    }

    /// Nearest hit distance in (0, ray.tmax), or ∞ (either side of the wall).
    #[inline]
    pub fn intersect_t(&self, ray: &Ray) -> f32 {
        let o = self.to_object.transform_point3(ray.o);
        let d = self.to_object.transform_vector3(ray.d);
        // The parameter t is the same in object and world space (affine map, d not normalized).
        let a = d.x * d.x + d.y * d.y;
        if !(a > 0.0) {
            return f32::INFINITY; // parallel to the axis: it never meets the wall
        }
        // Robust quadratic (as for spheres): the discriminant from the axis's distance to the line.
        let b = -(o.x * d.x + o.y * d.y);
        let (lx, ly) = (o.x + (b / a) * d.x, o.y + (b / a) * d.y);
        let disc = a * (1.0 - (lx * lx + ly * ly));
        if disc < 0.0 {
            return f32::INFINITY;
        }
        let q = b + b.signum() * disc.sqrt();
        let c = o.x * o.x + o.y * o.y - 1.0;
        let (t0, t1) = if q == 0.0 { (0.0, 0.0) } else { (c / q, q / a) };
        let (t0, t1) = if t0 <= t1 { (t0, t1) } else { (t1, t0) };
        for t in [t0, t1] {
            if t > 0.0 && t < ray.tmax {
                let z = o.z + t * d.z;
                if (0.0..=1.0).contains(&z) {
                    return t;
                }
            }
        }
        f32::INFINITY
    }

    /// The parameterization at object point `po` (on the wall): (uv, ∂p/∂u, ∂p/∂v) in world space.
    pub fn uv_frame(&self, po: Vec3) -> (Vec2, Vec3, Vec3) {
        let phi = po.y.atan2(po.x);
        let phi = if phi < 0.0 { phi + 2.0 * PI } else { phi };
        let uv = Vec2::new((phi / (2.0 * PI)).min(1.0), po.z);
        let dpdu = self
            .to_world
            .vector(Vec3::new(-2.0 * PI * po.y, 2.0 * PI * po.x, 0.0));
        let dpdv = self.to_world.vector(Vec3::Z);
        (uv, dpdu, dpdv)
    }

    /// Hit record for a hit at distance `t`: the point re-projected onto the wall, the outward
    /// normal, uv, and the axis as `dpdu` (see the module doc).
    pub fn hit(&self, ray: &Ray, t: f32, shape: u32) -> Hit {
        let q = self.to_object.transform_point3(ray.at(t));
        let r = (q.x * q.x + q.y * q.y).sqrt();
        let po = if r > 0.0 {
            Vec3::new(q.x / r, q.y / r, q.z.clamp(0.0, 1.0))
        } else {
            Vec3::new(1.0, 0.0, q.z.clamp(0.0, 1.0))
        };
        let n = self.to_world.normal(Vec3::new(po.x, po.y, 0.0));
        let (uv, dpdu, dpdv) = self.uv_frame(po);
        Hit {
            t,
            p: self.to_world.point(po),
            ng: n,
            ns: n,
            uv,
            // The shading tangent runs along the axis: dpdu carries ∂p/∂v, dpdv carries ∂p/∂u.
            dpdu: dpdv,
            dpdv: dpdu,
            shape,
            uv_pending: None,
        }
    }
}
