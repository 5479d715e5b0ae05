//! Analytic rectangles: the square [−1, 1]² in the local xy plane (normal +z), placed by an
//! affine transform (a parallelogram in world space). uv = ((x + 1)/2, (y + 1)/2), tangent +x.

use super::transform::Transform;
use super::{Hit, Ray};
use crate::math::{Vec2, Vec3};

/// A world-space parallelogram `c + a·ex + b·ey`, a, b ∈ [−1, 1].
#[derive(Clone, Debug)]
pub struct Rectangle {
    /// Center.
    pub c: Vec3,
    /// Half edge along local x.
    pub ex: Vec3,
    /// Half edge along local y.
    pub ey: Vec3,
    /// Unit normal (the image of local +z under the normal matrix).
    pub n: Vec3,
    /// Dual basis: a = (p − c)·dx, b = (p − c)·dy.
    dx: Vec3,
    dy: Vec3,
    area: f32,
}

impl Rectangle {
    /// The unit square under `to_world`.
    pub fn new(to_world: &Transform) -> Rectangle {
        let c = to_world.point(Vec3::ZERO);
        let ex = to_world.vector(Vec3::X);
        let ey = to_world.vector(Vec3::Y);
        let n = to_world.normal(Vec3::Z);
        // Dual vectors of (ex, ey) within the plane.
        let cr = ex.cross(ey);
        let inv = 1.0 / cr.length_squared();
        let dx = ey.cross(cr) * inv;
        let dy = cr.cross(ex) * inv;
        Rectangle {
            c,
            ex,
            ey,
            n,
            dx,
            dy,
            area: 4.0 * cr.length(),
        }
    }

    /// World-space bounds.
    pub fn bounds(&self) -> (Vec3, Vec3) {
        let e = self.ex.abs() + self.ey.abs();
        (self.c - e, self.c + e)
    }

    /// World-space area.
    pub fn area(&self) -> f32 {
        self.area
    }

    /// Nearest hit distance in (0, ray.tmax), or ∞.
    #[inline]
    pub fn intersect_t(&self, ray: &Ray) -> f32 {
        let denom = ray.d.dot(self.n);
        if denom == 0.0 {
            return f32::INFINITY;
        }
        let t = (self.c - ray.o).dot(self.n) / denom;
        if !(t > 0.0 && t < ray.tmax) {
            return f32::INFINITY;
        }
        let q = ray.at(t) - self.c;
        let (a, b) = (q.dot(self.dx), q.dot(self.dy));
        if a.abs() <= 1.0 && b.abs() <= 1.0 {
            t
        } else {
            f32::INFINITY
        }
    }

    /// The point at local coordinates (a, b) ∈ [−1, 1]².
    #[inline]
    pub fn point(&self, a: f32, b: f32) -> Vec3 {
        self.c + a * self.ex + b * self.ey
    }

    /// Full hit record for a hit at distance `t`.
    pub fn hit(&self, ray: &Ray, t: f32, shape: u32) -> Hit {
        let q = ray.at(t) - self.c;
        let (a, b) = (
            q.dot(self.dx).clamp(-1.0, 1.0),
            q.dot(self.dy).clamp(-1.0, 1.0),
        );
        // Re-project onto the plane: the origin of the next ray then sits on the surface.
        let p = self.point(a, b);
        Hit {
            t,
            p,
            ng: self.n,
            ns: self.n,
            uv: Vec2::new((a + 1.0) * 0.5, (b + 1.0) * 0.5),
            dpdu: 2.0 * self.ex,
            dpdv: 2.0 * self.ey,
            shape,
            uv_pending: None,
        }
    }
}
