//! Bounds of the light a group of emitters sends towards any point: a box around them, a cone
//! around their emission directions and the largest radiant intensity they can emit (Conty
//! Estevez & Kulla 2018, "Importance Sampling of Many Lights with Adaptive Tree Splitting"; the
//! formulas follow the description of pbrt-v4's `LightBounds`).
//!
//! The emission cone is an axis `w` with two angles: every emitter's normal lies within `θo` of
//! `w`, and each emits only within `θe` of its normal. `phi` is not the power but the sum of the
//! emitters' largest radiant intensities (luminance): an area light of radiance L and area A has
//! L·A (along its normal), a sphere L·πr² (every way), a point or spot light its intensity, so
//! [`LightBounds::importance`] = phi · cos θ′ · cos θ′ᵢ / d² bounds the irradiance (in luminance)
//! the group can deliver at a shading point for every kind alike.

use super::Light;
use crate::geometry::bvh::{Geometry, ShapeRef};
use crate::math::{luminance, safe_sqrt, Vec3, PI};

/// Bounds on the emission of one light or of a group of lights.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LightBounds {
    /// Box corner with the smallest coordinates.
    pub lo: Vec3,
    /// Box corner with the largest coordinates.
    pub hi: Vec3,
    /// Unit axis of the cone of normals.
    pub w: Vec3,
    /// Sum of the largest radiant intensities (luminance) of the lights bounded.
    pub phi: f32,
    /// cos θo: every normal lies within θo of `w`.
    pub cos_o: f32,
    /// cos θe: each light emits within θe of its normal.
    pub cos_e: f32,
}

/// [`LightBounds`] as traversal reads them: the box as its bounding sphere, sin θo precomputed.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Compact {
    /// Centre of the box.
    pub c: Vec3,
    /// Squared radius of the box's bounding sphere.
    pub r2: f32,
    /// Its radius.
    pub r: f32,
    /// Unit axis of the cone of normals.
    pub w: Vec3,
    /// Sum of the largest radiant intensities.
    pub phi: f32,
    /// cos θo.
    pub cos_o: f32,
    /// sin θo.
    pub sin_o: f32,
    /// cos θe.
    pub cos_e: f32,
}

impl Compact {
    /// An upper bound (in spirit: conservative where it is zero) of the irradiance the bounded
    /// lights deliver at `p` to a surface with normal `n` lit from the side `n` points to. Zero
    /// only when no emitter can reach the point's upper hemisphere: every direction from the
    /// bounding sphere to `p` lies outside the emission cone, or the sphere lies below the
    /// tangent plane. Positive values are at least `f32::MIN_POSITIVE` and at most 1e30, so
    /// ratios stay finite.
    #[inline(always)]
    pub fn importance(&self, p: Vec3, n: Vec3) -> f32 {
        self.importance_sided(p, n, false)
    }

    /// [`Compact::importance`], or with `two_sided` the bound for a surface lit from either side
    /// (a transmitting material): the angle to the normal is measured to the nearer of `n` and
    /// −`n`, so the bound is the larger of the two one-sided ones.
    #[inline(always)]
    pub fn importance_sided(&self, p: Vec3, n: Vec3, two_sided: bool) -> f32 {
        let r2 = self.r2;
        let to_p = p - self.c;
        let d2 = to_p.length_squared();
        if !d2.is_finite() {
            return 0.0; // a NaN or unbounded point
        }
        // The cone of directions from `p` to the bounding sphere: all of them from inside.
        let (wi, sin_b, cos_b) = if d2 > r2 && d2 > 0.0 {
            let inv_d = d2.sqrt().recip();
            let sin_b = self.r * inv_d;
            (to_p * inv_d, sin_b, safe_sqrt(1.0 - sin_b * sin_b))
        } else {
            (Vec3::Z, 0.0, -1.0)
        };
        // The smallest angle between the normal and a direction from `p` into the sphere.
        let cos_i = -n.dot(wi);
        let cos_i = if two_sided { cos_i.abs() } else { cos_i };
        let sin_i = safe_sqrt(1.0 - cos_i * cos_i);
        let cos_ip = cos_sub_clamped(sin_i, cos_i, sin_b, cos_b);
        if !(cos_ip > 0.0) {
            return 0.0; // also NaN
        }
        // The smallest angle between the emission axis and a direction from the box to `p`.
        let cos_w = self.w.dot(wi);
        let sin_w = safe_sqrt(1.0 - cos_w * cos_w);
        let cos_x = cos_sub_clamped(sin_w, cos_w, self.sin_o, self.cos_o);
        let sin_x = sin_sub_clamped(sin_w, cos_w, self.sin_o, self.cos_o);
        let cos_p = cos_sub_clamped(sin_x, cos_x, sin_b, cos_b);
        if !(cos_p > self.cos_e) {
            return 0.0;
        }
        // Inside (or near) the sphere the distance is floored at half its radius: the
        // bound stays finite, and a point inside a big node still tells its near half from
        // its far one.
        let d2 = d2.max(0.25 * r2);
        let imp = self.phi * cos_p * cos_ip / d2;
        if imp.is_nan() {
            0.0
        } else {
            imp.clamp(f32::MIN_POSITIVE, 1e30)
        }
    }
}

/// cos(max(0, a − b)) from the sines and cosines of a and b (1 when a ≤ b).
#[inline]
fn cos_sub_clamped(sin_a: f32, cos_a: f32, sin_b: f32, cos_b: f32) -> f32 {
    if cos_a > cos_b {
        1.0
    } else {
        cos_a * cos_b + sin_a * sin_b
    }
}

/// sin(max(0, a − b)) from the sines and cosines of a and b (0 when a ≤ b).
#[inline]
fn sin_sub_clamped(sin_a: f32, cos_a: f32, sin_b: f32, cos_b: f32) -> f32 {
    if cos_a > cos_b {
        0.0
    } else {
        sin_a * cos_b - cos_a * sin_b
    }
}

impl LightBounds {
    /// The bounds of `light`, or `None` for lights outside the tree: the infinite ones
    /// (constant, envmap, directional), emitters next-event estimation does not sample (meshes,
    /// ellipsoids) and lights that emit nothing.
    pub fn of(light: &Light, geo: &Geometry) -> Option<LightBounds> {
        let b = match light {
            Light::Point {
                position,
                intensity,
            } => LightBounds {
                lo: *position,
                hi: *position,
                w: Vec3::Z,
                phi: luminance(*intensity),
                cos_o: -1.0,
                cos_e: 0.0,
            },
            Light::Spot {
                position,
                to_local,
                intensity,
                cone,
            } => {
                // Full intensity within the beam (θo), falling to zero at the cutoff (θe after).
                let beam = cone.cos_beam.clamp(-1.0, 1.0).acos();
                LightBounds {
                    lo: *position,
                    hi: *position,
                    w: to_local.row(2).normalize(),
                    phi: luminance(*intensity),
                    cos_o: cone.cos_beam,
                    cos_e: (cone.cutoff - beam).max(0.0).cos(),
                }
            }
            Light::Area { shape, radiance } => match geo.shapes[*shape as usize] {
                ShapeRef::Rect(i) => {
                    let r = &geo.rects[i as usize];
                    let (lo, hi) = r.bounds();
                    LightBounds {
                        lo,
                        hi,
                        w: r.n,
                        phi: luminance(*radiance) * r.area(),
                        cos_o: 1.0,
                        cos_e: 0.0,
                    }
                }
                ShapeRef::Sphere(i) => {
                    let s = &geo.spheres[i as usize];
                    let r = s.radius?;
                    LightBounds {
                        lo: s.center - Vec3::splat(r),
                        hi: s.center + Vec3::splat(r),
                        w: Vec3::Z,
                        phi: luminance(*radiance) * PI * r * r,
                        cos_o: -1.0,
                        cos_e: 0.0,
                    }
                }
                ShapeRef::Mesh(_) | ShapeRef::Cylinder(_) => return None,
            },
            Light::Directional { .. } | Light::Constant { .. } | Light::Envmap(_) => return None,
        };
        let finite = b.lo.is_finite() && b.hi.is_finite() && b.w.is_finite();
        (b.phi > 0.0 && b.phi.is_finite() && finite).then_some(b)
    }

    /// The bounds of both groups.
    pub fn union(&self, o: &LightBounds) -> LightBounds {
        let (w, cos_o) = cone_union((self.w, self.cos_o), (o.w, o.cos_o));
        LightBounds {
            lo: self.lo.min(o.lo),
            hi: self.hi.max(o.hi),
            w,
            phi: self.phi + o.phi,
            cos_o,
            cos_e: self.cos_e.min(o.cos_e),
        }
    }

    /// The box centre.
    #[inline]
    pub fn centroid(&self) -> Vec3 {
        (self.lo + self.hi) * 0.5
    }

    /// The bounds in the form traversal reads ([`Compact`]).
    pub fn compact(&self) -> Compact {
        let r2 = ((self.hi - self.lo) * 0.5).length_squared();
        Compact {
            c: self.centroid(),
            r2,
            r: r2.sqrt(),
            w: self.w,
            phi: self.phi,
            cos_o: self.cos_o,
            sin_o: safe_sqrt(1.0 - self.cos_o * self.cos_o),
            cos_e: self.cos_e,
        }
    }

    /// [`Compact::importance`] of these bounds.
    pub fn importance(&self, p: Vec3, n: Vec3) -> f32 {
        self.compact().importance(p, n)
    }

    /// The surface-area-orientation cost of pbrt-v4's build: phi · M_Ω · K_r · area, where M_Ω
    /// measures the solid angle of the emission cone and K_r penalizes a thin `region` cut
    /// along its short axis `dim`.
    pub fn cost(&self, region: (Vec3, Vec3), dim: usize) -> f32 {
        let theta_o = self.cos_o.clamp(-1.0, 1.0).acos();
        let theta_e = self.cos_e.clamp(-1.0, 1.0).acos();
        let theta_w = (theta_o + theta_e).min(PI);
        let sin_o = safe_sqrt(1.0 - self.cos_o * self.cos_o);
        let m_omega = 2.0 * PI * (1.0 - self.cos_o)
            + PI / 2.0
                * (2.0 * theta_w * sin_o - (theta_o - 2.0 * theta_w).cos() - 2.0 * theta_o * sin_o
                    + self.cos_o);
        let diag = region.1 - region.0;
        let kr = if diag[dim] > 0.0 {
            diag.max_element() / diag[dim]
        } else {
            1.0
        };
        let e = self.hi - self.lo;
        let area = 2.0 * (e.x * e.y + e.y * e.z + e.z * e.x);
        self.phi * m_omega * kr * area
    }
}

/// The smallest cone (axis, cos half-angle) around two cones (pbrt-v4's `Union` of
/// `DirectionCone`s).
fn cone_union(a: (Vec3, f32), b: (Vec3, f32)) -> (Vec3, f32) {
    let theta_a = a.1.clamp(-1.0, 1.0).acos();
    let theta_b = b.1.clamp(-1.0, 1.0).acos();
    let theta_d = a.0.dot(b.0).clamp(-1.0, 1.0).acos();
    if (theta_d + theta_b).min(PI) <= theta_a {
        return a;
    }
    if (theta_d + theta_a).min(PI) <= theta_b {
        return b;
    }
    let theta_o = (theta_a + theta_d + theta_b) / 2.0;
    if theta_o >= PI {
        return (a.0, -1.0);
    }
    let axis = a.0.cross(b.0);
    if axis.length_squared() < 1e-12 {
        return (a.0, -1.0);
    }
    let rot = glam::Quat::from_axis_angle(axis.normalize(), theta_o - theta_a);
    ((rot * a.0).normalize(), theta_o.cos())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn rect_like(c: Vec3, n: Vec3) -> LightBounds {
        LightBounds {
            lo: c - Vec3::splat(0.1),
            hi: c + Vec3::splat(0.1),
            w: n,
            phi: 1.0,
            cos_o: 1.0,
            cos_e: 0.0,
        }
    }

    #[test]
    fn the_cone_union_contains_both_cones() {
        let a = (Vec3::Z, 0.9f32);
        let b = (Vec3::X, 0.95f32);
        let (w, c) = cone_union(a, b);
        for (axis, cos) in [a, b] {
            // The angle to the axis plus the half-angle stays within the union's half-angle.
            let t = w.dot(axis).clamp(-1.0, 1.0).acos() + cos.acos();
            assert!(t <= c.acos() + 1e-4, "{t} vs {}", c.acos());
        }
        assert_eq!(cone_union((Vec3::Z, 1.0), (-Vec3::Z, 1.0)).1, -1.0);
        assert_eq!(cone_union(a, (Vec3::Z, 0.99)), a);
    }

    #[test]
    fn importance_is_zero_behind_the_emitter_and_below_the_horizon() {
        let down = rect_like(Vec3::new(0.0, 4.0, 0.0), -Vec3::Y);
        assert!(down.importance(Vec3::ZERO, Vec3::Y) > 0.0);
        // Behind the one-sided emitter.
        assert_eq!(down.importance(Vec3::new(0.0, 8.0, 0.0), Vec3::Y), 0.0);
        // Facing away: the whole box is below the tangent plane.
        assert_eq!(down.importance(Vec3::ZERO, -Vec3::Y), 0.0);
        // Inside the box, anything goes.
        assert!(down.importance(Vec3::new(0.0, 4.0, 0.0), -Vec3::Y) > 0.0);
        assert_eq!(down.importance(Vec3::splat(f32::NAN), Vec3::Y), 0.0);
        // The union bounds both: positive wherever either is.
        let up = rect_like(Vec3::new(3.0, 0.0, 0.0), Vec3::Y);
        let u = down.union(&up);
        for p in [
            Vec3::ZERO,
            Vec3::new(3.0, 2.0, 0.0),
            Vec3::new(0.0, 6.0, 1.0),
        ] {
            for n in [Vec3::Y, -Vec3::Y, Vec3::X] {
                if down.importance(p, n) > 0.0 || up.importance(p, n) > 0.0 {
                    assert!(u.importance(p, n) > 0.0, "{p} {n}");
                }
            }
        }
    }
}
