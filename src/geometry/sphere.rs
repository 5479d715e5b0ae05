//! Analytic spheres: a unit sphere in object space, placed by an affine transform.
//!
//! Local pole +z; u = φ/2π with φ the azimuth about z from +x, v = θ/π; the tangent ∂p/∂u runs
//! around the pole (as Mitsuba 3).

use super::transform::Transform;
use super::{Hit, Ray};
use crate::math::{Vec2, Vec3, PI};
use glam::Affine3A;

/// A sphere (an ellipsoid under non-uniform transforms).
#[derive(Clone, Debug)]
pub struct Sphere {
    /// Unit sphere → world (center and radius folded in).
    pub to_world: Transform,
    /// World → unit sphere.
    pub to_object: Affine3A,
    /// World-space center.
    pub center: Vec3,
    /// World-space radius when the transform is a similarity.
    pub radius: Option<f32>,
    /// The squared radius when the transform is a similarity to within a few ulps, so rays can
    /// be intersected in world space (no transform per test); 0 otherwise.
    world_r2: f32,
}

impl Sphere {
    /// A sphere of `radius` at `center` (object space), then `to_world`.
    pub fn new(center: Vec3, radius: f32, to_world: &Transform) -> Sphere {
        let m = to_world.m
            * Affine3A::from_translation(center)
            * Affine3A::from_scale(Vec3::splat(radius));
        let t = Transform::new(m);
        let radius = t.uniform_scale();
        // World-space intersection only when the similarity holds to a few ulps.
        let exact = t.similarity_scale(8.0 * f32::EPSILON).is_some();
        Sphere {
            to_object: m.inverse(),
            center: t.point(Vec3::ZERO),
            radius,
            world_r2: match radius {
                Some(r) if exact && (r * r).is_normal() => r * r,
                _ => 0.0,
            },
            to_world: t,
        }
    }

    /// World-space bounds.
    pub fn bounds(&self) -> (Vec3, Vec3) {
        let m = self.to_world.m.matrix3;
        // Half extent of a transformed unit sphere along each world axis: the row norms.
        let ext = Vec3::new(
            Vec3::new(m.x_axis.x, m.y_axis.x, m.z_axis.x).length(),
            Vec3::new(m.x_axis.y, m.y_axis.y, m.z_axis.y).length(),
            Vec3::new(m.x_axis.z, m.y_axis.z, m.z_axis.z).length(),
        );
        (self.center - ext, self.center + ext)
    }

    /// Nearest hit distance in (0, ray.tmax), or ∞.
    #[inline]
    pub fn intersect_t(&self, ray: &Ray) -> f32 {
        // In world space when the transform is a similarity, else in object space (unit sphere).
        if self.world_r2 > 0.0 {
            let d = ray.d;
            intersect_centered(
                ray.o - self.center,
                d,
                d.length_squared(),
                self.world_r2,
                ray.tmax,
            )
        } else {
            let d = self.to_object.transform_vector3(ray.d);
            let o = self.to_object.transform_point3(ray.o);
            intersect_centered(o, d, d.length_squared(), 1.0, ray.tmax)
        }
    }

    /// The world-space centre and squared radius when rays can be intersected in world space
    /// (a similarity transform), for loops that test many spheres against one ray.
    #[inline]
    pub fn world_ball(&self) -> Option<(Vec3, f32)> {
        (self.world_r2 > 0.0).then_some((self.center, self.world_r2))
    }

    /// World-space ∂p/∂u at the unit-sphere point `po` (the tangent alone, without trig).
    pub fn dpdu(&self, po: Vec3) -> Vec3 {
        self.to_world.vector(Self::dpdu_object(po))
    }

    #[inline]
    fn dpdu_object(po: Vec3) -> Vec3 {
        Vec3::new(-2.0 * PI * po.y, 2.0 * PI * po.x, 0.0)
    }

    /// Parameterization at the unit-sphere point `po`: (uv, ∂p/∂u, ∂p/∂v) in world space.
    /// Only hits on materials that use uvs or a tangent pay for it (see [`Hit::uv_pending`]).
    pub fn uv_frame(&self, po: Vec3) -> (Vec2, Vec3, Vec3) {
        let phi = po.y.atan2(po.x);
        let phi = if phi < 0.0 { phi + 2.0 * PI } else { phi };
        let cos_t = po.z.clamp(-1.0, 1.0);
        let uv = Vec2::new(phi / (2.0 * PI), cos_t.acos() / PI);
        let r = (po.x * po.x + po.y * po.y).sqrt();
        let dpdu_o = Self::dpdu_object(po);
        // ∂p/∂v = π (cos θ cos φ, cos θ sin φ, −sin θ), from the point itself (no trig).
        let dpdv_o = if r > 0.0 {
            PI * Vec3::new(cos_t * po.x / r, cos_t * po.y / r, -r)
        } else {
            PI * Vec3::new(cos_t, 0.0, 0.0)
        };
        (
            uv,
            self.to_world.vector(dpdu_o),
            self.to_world.vector(dpdv_o),
        )
    }

    /// Hit record for a hit at distance `t`; the uv frame is left for [`Sphere::uv_frame`].
    pub fn hit(&self, ray: &Ray, t: f32, shape: u32) -> Hit {
        // Re-project onto the surface so the next ray starts on it.
        let po = self.to_object.transform_point3(ray.at(t)).normalize();
        let n = self.to_world.normal(po);
        Hit {
            t,
            p: self.to_world.point(po),
            ng: n,
            ns: n,
            uv: Vec2::ZERO,
            dpdu: Vec3::ZERO,
            dpdv: Vec3::ZERO,
            shape,
            uv_pending: Some(po),
        }
    }

    /// World-space surface area (exact for similarity transforms, approximate otherwise).
    pub fn area(&self) -> f32 {
        match self.radius {
            Some(r) => 4.0 * PI * r * r,
            None => {
                let m = self.to_world.m.matrix3;
                let (a, b, c) = (m.x_axis.length(), m.y_axis.length(), m.z_axis.length());
                let p = 1.6075;
                4.0 * PI
                    * (((a * b).powf(p) + (a * c).powf(p) + (b * c).powf(p)) / 3.0).powf(1.0 / p)
            }
        }
    }
}

/// Nearest hit distance in (0, `tmax`) of the ray `o + t d` (`o` relative to the centre,
/// `a` = |d|²) with the sphere of squared radius `r2` about the origin, or ∞.
#[inline(always)]
pub fn intersect_centered(o: Vec3, d: Vec3, a: f32, r2: f32, tmax: f32) -> f32 {
    let b = -o.dot(d);
    let c = o.length_squared() - r2;
    // From outside and moving away both roots are negative (their product c/a > 0, their sum
    // 2b/a < 0): the test below would reject them too, after a division and a square root.
    if c > 0.0 && b < 0.0 {
        return f32::INFINITY;
    }
    // Numerically robust quadratic (Haines et al., Ray Tracing Gems ch. 7): the discriminant
    // from the distance of the center to the ray's line instead of b² − 4ac.
    let l = o + (b / a) * d;
    let disc = a * (r2 - l.length_squared());
    if disc < 0.0 {
        return f32::INFINITY;
    }
    let q = b + b.signum() * disc.sqrt();
    let (t0, t1) = if q == 0.0 { (0.0, 0.0) } else { (c / q, q / a) };
    let (t0, t1) = if t0 <= t1 { (t0, t1) } else { (t1, t0) };
    if t0 > 0.0 && t0 < tmax {
        t0
    } else if t1 > 0.0 && t1 < tmax {
        t1
    } else {
        f32::INFINITY
    }
}
