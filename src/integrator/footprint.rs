//! Pixel footprints by ray cones (Amanatides 1984; the cone form of Akenine-Möller et al. 2019
//! and pbrt-v4): each path carries a cone — its width at the ray origin and its spread angle —
//! from the camera (one pixel's angle) through its bounces, and a shading point's footprint is
//! the cone's cross-section there projected onto the tangent plane, mapped to (u, v) through
//! ∂p/∂u and ∂p/∂v.
//!
//! Bounces: a delta bounce (a mirror, a smooth dielectric) keeps the spread (surface curvature
//! is neglected); any other bounce widens it by the angular width of the sampled lobe, taken
//! from the sample's density: a lobe of density p covers a solid angle of about 1/p, a cone of
//! half-angle √(1/(π p)). A diffuse bounce therefore opens the cone to about a radian, and the
//! maps it reaches are seen filtered, which is what the few paths that reach them can resolve.

use crate::geometry::bvh::ShapeRef;
use crate::geometry::Hit;
use crate::math::{Vec2, Vec3};
use crate::scene::Scene;
use crate::texture::footprint::Footprint;

/// The largest spread a cone reaches (about 2 radians: a hemisphere's worth).
const MAX_SPREAD: f32 = 2.0;

/// A ray cone: its width at the ray's origin and its spread (full angle, radians).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Cone {
    /// Width (diameter) at the ray's origin.
    pub width: f32,
    /// Full opening angle.
    pub spread: f32,
}

impl Cone {
    /// A camera ray's cone: no width at the eye, `spread` = one pixel's angle.
    #[inline]
    pub fn camera(spread: f32) -> Cone {
        Cone { width: 0.0, spread }
    }

    /// The width at distance `t` along the ray.
    #[inline]
    pub fn width_at(&self, t: f32) -> f32 {
        self.width + self.spread * t
    }

    /// The cone of the ray leaving a hit at distance `t`, after a bounce sampled with density
    /// `pdf` (∞ for a delta bounce).
    #[inline]
    pub fn bounce(&mut self, t: f32, delta: bool, pdf: f32) {
        self.width = self.width_at(t);
        if !delta {
            let half = (std::f32::consts::FRAC_1_PI / pdf.max(1e-6)).sqrt();
            self.spread = (self.spread + 2.0 * half).min(MAX_SPREAD);
        }
    }
}

/// ∂p/∂u and ∂p/∂v of a hit (cylinders store them swapped, see [`Hit::dpdu`]; a mesh with
/// smooth tangents stores its tangent's direction, so there the footprint is approximate).
#[inline]
fn uv_derivatives(scene: &Scene, hit: &Hit) -> (Vec3, Vec3) {
    match scene.geometry.shapes[hit.shape as usize] {
        ShapeRef::Cylinder(_) => (hit.dpdv, hit.dpdu),
        _ => (hit.dpdu, hit.dpdv),
    }
}

/// The footprint in (u, v) of a cone of width `width` arriving along unit `d` at `hit` (whose
/// uvs and derivatives are filled): the cone's circular cross-section projected along `d` onto
/// the tangent plane — an ellipse stretched by 1/|cos θ| along the projected direction — and
/// mapped to (u, v) by least squares on ∂p/∂u, ∂p/∂v. A point (no filtering) where the
/// parameterization is degenerate.
pub fn uv_footprint(scene: &Scene, hit: &Hit, d: Vec3, width: f32) -> Footprint {
    let (a, b) = uv_derivatives(scene, hit);
    footprint_from(a, b, hit.ng, d, width)
}

/// [`uv_footprint`] from the derivatives `a` = ∂p/∂u and `b` = ∂p/∂v, the unit normal `n`.
pub fn footprint_from(a: Vec3, b: Vec3, n: Vec3, d: Vec3, width: f32) -> Footprint {
    if !(width > 0.0) || !width.is_finite() {
        return Footprint::POINT;
    }
    let r = 0.5 * width;
    let cos = d.dot(n);
    // Keep the stretch finite at grazing incidence (1/cos ≤ 1000).
    let cos = if cos.abs() < 1e-3 {
        1e-3f32.copysign(cos)
    } else {
        cos
    };
    // e1: across the cone in the plane of d and n; e2 = d × e1 lies in the tangent plane.
    let e1 = (n - d * d.dot(n))
        .try_normalize()
        .unwrap_or_else(|| d.any_orthonormal_vector());
    let e2 = d.cross(e1);
    let p1 = e1 * r - d * (r * e1.dot(n) / cos);
    let p2 = e2 * r;
    let (aa, ab, bb) = (a.dot(a), a.dot(b), b.dot(b));
    let det = aa * bb - ab * ab;
    if !(det > 1e-20 * aa * bb) || !det.is_finite() {
        return Footprint::POINT;
    }
    let to_uv = |p: Vec3| {
        let (ap, bp) = (a.dot(p), b.dot(p));
        Vec2::new(bb * ap - ab * bp, aa * bp - ab * ap) / det
    };
    let fp = Footprint {
        a: to_uv(p1),
        b: to_uv(p2),
    };
    if fp.a.is_finite() && fp.b.is_finite() {
        fp
    } else {
        Footprint::POINT
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_head_on_cone_on_a_plane_covers_its_width_and_a_grazing_one_stretches() {
        // A plane with u along x over 2 units and v along y over 4 (∂p/∂u = 2x, ∂p/∂v = 4y).
        let (a, b, n) = (Vec3::X * 2.0, Vec3::Y * 4.0, Vec3::Z);
        let fp = footprint_from(a, b, n, -Vec3::Z, 0.2);
        let h = fp.half_extent();
        assert!(
            (h.x - 0.05).abs() < 1e-6 && (h.y - 0.025).abs() < 1e-6,
            "{h}"
        );
        // 60° from the normal, travelling along +x: stretched by 1/cos 60° = 2 along u only.
        let (s, c) = 60f32.to_radians().sin_cos();
        let fp = footprint_from(a, b, n, Vec3::new(s, 0.0, -c), 0.2);
        let h = fp.half_extent();
        assert!(
            (h.x - 0.1).abs() < 1e-5 && (h.y - 0.025).abs() < 1e-6,
            "{h}"
        );
        // No width, or a degenerate parameterization: a point.
        assert!(footprint_from(a, b, n, -Vec3::Z, 0.0).is_point());
        assert!(footprint_from(a, a, n, -Vec3::Z, 0.2).is_point());
    }

    #[test]
    fn cones_grow_with_distance_and_open_at_rough_bounces() {
        let mut c = Cone::camera(0.001);
        assert!((c.width_at(10.0) - 0.01).abs() < 1e-7);
        c.bounce(10.0, true, f32::INFINITY);
        assert!((c.width - 0.01).abs() < 1e-7 && c.spread == 0.001, "{c:?}");
        c.bounce(1.0, false, 1.0 / std::f32::consts::PI);
        assert!(
            (c.spread - 2.0).abs() < 1e-3 && (c.width - 0.011).abs() < 1e-6,
            "{c:?}"
        );
    }
}
