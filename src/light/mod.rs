//! Lights: point, spot and directional lights, one-sided area lights on rectangles and spheres,
//! constant environments and environment maps.

pub mod bounds;
pub mod envmap;
pub mod reach;
pub mod select;
pub mod tree;

use crate::geometry::bvh::{Geometry, ShapeRef};
use crate::geometry::Ray;
use crate::math::sampling::{
    cosine_hemisphere, cosine_hemisphere_pdf, uniform_cone, uniform_cone_pdf,
};
use crate::math::{Frame, Rgb, Vec2, Vec3};

/// A light source.
#[derive(Clone, Debug)]
pub enum Light {
    /// Isotropic point light; `intensity` in W/sr.
    Point {
        /// Position.
        position: Vec3,
        /// Radiant intensity.
        intensity: Rgb,
    },
    /// A point light with a cone (Mitsuba 3's `spot`): full intensity within `beam_width` of its
    /// axis, falling linearly in angle to zero at `cutoff_angle`.
    Spot {
        /// Position.
        position: Vec3,
        /// World → the light's frame (its axis is local +z).
        to_local: glam::Mat3,
        /// Radiant intensity on the axis.
        intensity: Rgb,
        /// The cone's falloff.
        cone: Cone,
    },
    /// Parallel light arriving from infinity (Mitsuba 3's `directional`).
    Directional {
        /// Unit direction the light travels in.
        direction: Vec3,
        /// Irradiance on a surface facing the light.
        irradiance: Rgb,
    },
    /// Uniform radiance leaving the front side (along the normal) of a shape.
    Area {
        /// Index of the emitting shape in the geometry.
        shape: u32,
        /// Emitted radiance.
        radiance: Rgb,
    },
    /// Uniform radiance arriving from every direction at infinity.
    Constant {
        /// Environment radiance.
        radiance: Rgb,
    },
    /// Radiance at infinity from a latitude–longitude image.
    Envmap(std::sync::Arc<envmap::Envmap>),
}

/// A spot light's cone: angles in radians, cosines precomputed.
#[derive(Clone, Copy, Debug)]
pub struct Cone {
    /// Half-angle where the intensity reaches zero.
    pub cutoff: f32,
    /// cos(cutoff).
    pub cos_cutoff: f32,
    /// cos(beam width): full intensity inside.
    pub cos_beam: f32,
    /// 1 / (cutoff − beam width).
    pub inv_transition: f32,
}

impl Cone {
    /// The cone of half-angles `cutoff` and `beam` (degrees, 0 < beam ≤ cutoff < 90 checked by
    /// the caller; a beam equal to the cutoff has a hard edge).
    pub fn new(cutoff_deg: f32, beam_deg: f32) -> Cone {
        let (c, b) = (cutoff_deg.to_radians(), beam_deg.to_radians());
        Cone {
            cutoff: c,
            cos_cutoff: c.cos(),
            cos_beam: b.cos(),
            inv_transition: if c > b { 1.0 / (c - b) } else { 0.0 },
        }
    }

    /// The falloff in [0, 1] towards the unit local direction `d` (axis +z).
    #[inline]
    pub fn falloff(&self, d: Vec3) -> f32 {
        let c = d.z;
        if c <= self.cos_cutoff {
            0.0
        } else if c >= self.cos_beam {
            1.0
        } else {
            ((self.cutoff - c.clamp(-1.0, 1.0).acos()) * self.inv_transition).clamp(0.0, 1.0)
        }
    }
}

/// A light sample seen from a shading point.
#[derive(Clone, Copy, Debug)]
pub struct LightSample {
    /// Unit direction from the shading point to the light.
    pub wi: Vec3,
    /// Incident radiance (or intensity / distance² for point lights).
    pub li: Rgb,
    /// Solid-angle density of `wi` (∞ for point lights).
    pub pdf: f32,
    /// The shadow ray to test (from the offset shading point).
    pub shadow: Ray,
}

impl Light {
    /// The plugin name of the light (`point`, `area`, …).
    pub fn kind(&self) -> &'static str {
        match self {
            Light::Point { .. } => "point",
            Light::Spot { .. } => "spot",
            Light::Directional { .. } => "directional",
            Light::Area { .. } => "area",
            Light::Constant { .. } => "constant",
            Light::Envmap(_) => "envmap",
        }
    }

    /// Whether the light is a delta light (cannot be hit by rays).
    pub fn is_delta(&self) -> bool {
        matches!(
            self,
            Light::Point { .. } | Light::Spot { .. } | Light::Directional { .. }
        )
    }

    /// Samples incident light at `p` (geometric normal `ng`, oriented to the side being lit).
    #[inline]
    pub fn sample(&self, geo: &Geometry, p: Vec3, ng: Vec3, u: Vec2) -> Option<LightSample> {
        self.sample_sided(geo, p, ng, false, u)
    }

    /// [`Light::sample`], for a point lit from both sides of `ng` when `two_sided` (a
    /// transmitting material): light from behind the tangent plane is not culled, and a constant
    /// environment is sampled over the whole sphere (a cosine lobe on each side, half the
    /// density each; see [`Light::pdf_sided`]).
    pub fn sample_sided(
        &self,
        geo: &Geometry,
        p: Vec3,
        ng: Vec3,
        two_sided: bool,
        u: Vec2,
    ) -> Option<LightSample> {
        match self {
            Light::Point {
                position,
                intensity,
            } => {
                let d = *position - p;
                let dist2 = d.length_squared();
                if dist2 == 0.0 {
                    return None;
                }
                let shadow = crate::geometry::spawn_ray_to(p, ng, *position);
                Some(LightSample {
                    wi: d / dist2.sqrt(),
                    li: *intensity / dist2,
                    pdf: f32::INFINITY,
                    shadow,
                })
            }
            Light::Spot {
                position,
                to_local,
                intensity,
                cone,
            } => {
                let d = *position - p;
                let dist2 = d.length_squared();
                if dist2 == 0.0 {
                    return None;
                }
                let wi = d / dist2.sqrt();
                let falloff = cone.falloff(*to_local * -wi);
                if falloff <= 0.0 {
                    return None;
                }
                Some(LightSample {
                    wi,
                    li: *intensity * (falloff / dist2),
                    pdf: f32::INFINITY,
                    shadow: crate::geometry::spawn_ray_to(p, ng, *position),
                })
            }
            Light::Directional {
                direction,
                irradiance,
            } => {
                let wi = -*direction;
                (two_sided || wi.dot(ng) > 0.0).then(|| LightSample {
                    wi,
                    li: *irradiance,
                    pdf: f32::INFINITY,
                    shadow: crate::geometry::spawn_ray(p, ng, wi),
                })
            }
            Light::Envmap(map) => {
                let (wi, li, pdf) = map.sample((u.x, u.y))?;
                if !(two_sided || wi.dot(ng) > 0.0) || li == Rgb::ZERO {
                    return None; // below the surface, or a black texel
                }
                Some(LightSample {
                    wi,
                    li,
                    pdf,
                    shadow: crate::geometry::spawn_ray(p, ng, wi),
                })
            }
            Light::Constant { radiance } => {
                let (n, u, share) = match two_sided {
                    false => (ng, u, 1.0),
                    true if u.x < 0.5 => (ng, Vec2::new(2.0 * u.x, u.y), 0.5),
                    true => (-ng, Vec2::new(2.0 * u.x - 1.0, u.y), 0.5),
                };
                let frame = Frame::from_normal(n);
                let local = cosine_hemisphere(u);
                let pdf = cosine_hemisphere_pdf(local.z) * share;
                if pdf <= 0.0 {
                    return None;
                }
                let wi = frame.to_world(local);
                Some(LightSample {
                    wi,
                    li: *radiance,
                    pdf,
                    shadow: crate::geometry::spawn_ray(p, ng, wi),
                })
            }
            Light::Area { shape, radiance } => {
                let (q, nl, pdf_area_or_sa, solid_angle) = sample_shape(geo, *shape, p, u)?;
                let d = q - p;
                let dist2 = d.length_squared();
                let dist = dist2.sqrt();
                let wi = d / dist;
                let cos_l = -wi.dot(nl);
                if cos_l <= 0.0 || dist2 == 0.0 {
                    return None; // one-sided: the back of the light emits nothing
                }
                let pdf = if solid_angle {
                    pdf_area_or_sa
                } else {
                    pdf_area_or_sa * dist2 / cos_l
                };
                if !(pdf > 0.0 && pdf.is_finite()) {
                    return None;
                }
                let shadow = crate::geometry::spawn_ray_to(p, ng, q);
                Some(LightSample {
                    wi,
                    li: *radiance,
                    pdf,
                    shadow,
                })
            }
        }
    }

    /// Solid-angle density with which [`Light::sample`] would pick direction `wi` from `p`,
    /// given that the ray hits this light's shape at `q` with normal `nl` (area lights), or
    /// escapes (environment).
    #[inline]
    pub fn pdf(&self, geo: &Geometry, p: Vec3, ng: Vec3, wi: Vec3, q: Vec3, nl: Vec3) -> f32 {
        self.pdf_sided(geo, p, ng, false, wi, q, nl)
    }

    /// [`Light::pdf`] of [`Light::sample_sided`].
    #[allow(clippy::too_many_arguments)]
    pub fn pdf_sided(
        &self,
        geo: &Geometry,
        p: Vec3,
        ng: Vec3,
        two_sided: bool,
        wi: Vec3,
        q: Vec3,
        nl: Vec3,
    ) -> f32 {
        match self {
            Light::Point { .. } | Light::Spot { .. } | Light::Directional { .. } => 0.0,
            Light::Constant { .. } if two_sided => 0.5 * cosine_hemisphere_pdf(wi.dot(ng).abs()),
            Light::Constant { .. } => cosine_hemisphere_pdf(wi.dot(ng)),
            Light::Envmap(map) => map.pdf(wi),
            Light::Area { shape, .. } => {
                let cos_l = -wi.dot(nl);
                if cos_l <= 0.0 {
                    return 0.0;
                }
                match geo.shapes[*shape as usize] {
                    ShapeRef::Rect(i) => {
                        let dist2 = (q - p).length_squared();
                        dist2 / (cos_l * geo.rects[i as usize].area())
                    }
                    ShapeRef::Sphere(i) => {
                        let s = &geo.spheres[i as usize];
                        let r = s.radius.unwrap_or(1.0);
                        let d2 = (s.center - p).length_squared();
                        if d2 <= r * r {
                            return 0.0;
                        }
                        let cos_max = (1.0 - r * r / d2).max(0.0).sqrt();
                        uniform_cone_pdf(cos_max)
                    }
                    ShapeRef::Mesh(_) | ShapeRef::Cylinder(_) => 0.0,
                }
            }
        }
    }

    /// Radiance arriving from infinity along world direction `d` (towards the light), for the
    /// environment lights; zero for the others.
    pub fn environment(&self, d: Vec3) -> Rgb {
        match self {
            Light::Constant { radiance } => *radiance,
            Light::Envmap(map) => map.eval(d),
            _ => Rgb::ZERO,
        }
    }

    /// Radiance emitted towards direction `w` (pointing away from the light) from a point with
    /// normal `nl` on this light's shape.
    pub fn emitted(&self, nl: Vec3, w: Vec3) -> Rgb {
        match self {
            Light::Area { radiance, .. } if nl.dot(w) > 0.0 => *radiance,
            _ => Rgb::ZERO,
        }
    }
}

/// Samples a point on `shape` as seen from `p`: (point, normal, density, density is per solid angle).
fn sample_shape(geo: &Geometry, shape: u32, p: Vec3, u: Vec2) -> Option<(Vec3, Vec3, f32, bool)> {
    match geo.shapes[shape as usize] {
        ShapeRef::Rect(i) => {
            let r = &geo.rects[i as usize];
            let q = r.point(2.0 * u.x - 1.0, 2.0 * u.y - 1.0);
            Some((q, r.n, 1.0 / r.area(), false))
        }
        ShapeRef::Sphere(i) => {
            // Uniform sampling of the cone the sphere subtends (its visible cap).
            let s = &geo.spheres[i as usize];
            let r = s.radius?;
            let to_c = s.center - p;
            let d2 = to_c.length_squared();
            if d2 <= r * r {
                return None; // inside a one-sided, outward-emitting sphere: nothing arrives
            }
            let d = d2.sqrt();
            let cos_max = (1.0 - r * r / d2).max(0.0).sqrt();
            let frame = Frame::from_normal(to_c / d);
            let local = uniform_cone(u, cos_max);
            let w = frame.to_world(local);
            // Hit point on the sphere along w (the nearer root), robust near the silhouette.
            let b = w.dot(to_c);
            let h2 = (r * r - (d2 - b * b)).max(0.0);
            let t = b - h2.sqrt();
            let q = p + w * t;
            let n = (q - s.center).normalize();
            Some((q, n, uniform_cone_pdf(cos_max), true))
        }
        ShapeRef::Mesh(_) | ShapeRef::Cylinder(_) => None,
    }
}
