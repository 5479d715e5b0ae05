//! A BRDF bound to one shading vertex: what depends only on the incident direction and the
//! surface point (a table's incident nodes, a color map's value, a diffuse base's share) is
//! computed once, and the vertex's light choice, next-event estimate and continuation reuse it.
//!
//! Materials with nothing to precompute use [`HitBrdf::Any`], which forwards to the [`Brdf`]
//! methods; a material opts in by returning its own variant from [`Brdf::bind`].

use super::ggx_hit::GgxHit;
use super::table::TableHit;
use super::{Brdf, BrdfSample};
use crate::math::sampling::{cosine_hemisphere, cosine_hemisphere_pdf};
use crate::math::{luminance, Rgb, Vec2, Vec3, INV_PI};

/// A BRDF at one vertex, for one incident direction `wi` (local frame) and surface point `uv`.
pub enum HitBrdf<'a> {
    /// Any BRDF, through its trait methods.
    Any {
        /// The BRDF.
        brdf: &'a dyn Brdf,
        /// The incident direction.
        wi: Vec3,
        /// The surface point.
        uv: Vec2,
    },
    /// A tabulated model with its incident direction located among the table's nodes.
    Table(TableHit<'a>),
    /// A GGX conductor with Λ(wi) and its reflectance resolved (in f32).
    Ggx(GgxHit),
    /// A Lambertian reflector with its color map resolved: f = `albedo`/π when both directions
    /// are above the surface (`up`: the incident one is), cosine-weighted sampling.
    Diffuse {
        /// The reflectance at the vertex.
        albedo: Rgb,
        /// Whether the incident direction is above the surface.
        up: bool,
    },
}

impl<'a> HitBrdf<'a> {
    /// `brdf` bound to `wi` and `uv`: its own variant, or [`HitBrdf::Any`].
    #[inline]
    pub fn new(brdf: &'a dyn Brdf, wi: Vec3, uv: Vec2) -> HitBrdf<'a> {
        brdf.bind(wi, uv).unwrap_or(HitBrdf::Any { brdf, wi, uv })
    }

    /// f(wi, wo), without the cosine.
    #[inline]
    pub fn eval(&self, wo: Vec3) -> Rgb {
        match self {
            HitBrdf::Any { brdf, wi, uv } => brdf.eval(*wi, wo, *uv),
            HitBrdf::Table(t) => t.eval_pdf(wo).0,
            HitBrdf::Ggx(g) => g.eval_pdf(wo).0,
            HitBrdf::Diffuse { albedo, up } => diffuse_f(*albedo, *up, wo),
        }
    }

    /// f(wi, wo), and the density of sampling `wo` when it comes at no extra cost (else `None`:
    /// ask [`HitBrdf::pdf`] when it is needed).
    #[inline]
    pub fn eval_with_pdf(&self, wo: Vec3) -> (Rgb, Option<f32>) {
        match self {
            HitBrdf::Any { brdf, wi, uv } => (brdf.eval(*wi, wo, *uv), None),
            HitBrdf::Table(t) => {
                let (f, p) = t.eval_pdf(wo);
                (f, Some(p))
            }
            HitBrdf::Ggx(g) => {
                let (f, p) = g.eval_pdf(wo);
                (f, Some(p))
            }
            HitBrdf::Diffuse { albedo, up } => {
                (diffuse_f(*albedo, *up, wo), Some(diffuse_pdf(*up, wo)))
            }
        }
    }

    /// Density (per solid angle) with which [`HitBrdf::sample`] picks `wo`.
    #[inline]
    pub fn pdf(&self, wo: Vec3) -> f32 {
        match self {
            HitBrdf::Any { brdf, wi, uv } => brdf.pdf(*wi, wo, *uv),
            HitBrdf::Table(t) => t.pdf(wo),
            HitBrdf::Ggx(g) => g.pdf(wo),
            HitBrdf::Diffuse { up, .. } => diffuse_pdf(*up, wo),
        }
    }

    /// Samples `wo` from a uniform point of [0, 1)².
    #[inline]
    pub fn sample(&self, u: Vec2) -> Option<BrdfSample> {
        match self {
            HitBrdf::Any { brdf, wi, uv } => brdf.sample(*wi, u, *uv),
            HitBrdf::Table(t) => t.sample(u),
            HitBrdf::Ggx(g) => g.sample(u),
            HitBrdf::Diffuse { albedo, up } => {
                if !*up {
                    return None;
                }
                let wo = cosine_hemisphere(u);
                let pdf = cosine_hemisphere_pdf(wo.z);
                (pdf > 0.0).then_some(BrdfSample {
                    wo,
                    weight: *albedo,
                    pdf,
                })
            }
        }
    }

    /// The luminance of f(wi, wo) or of a cheaper upper bound of it that is zero only where f
    /// is: enough to weigh a light by (an exact f is not needed there).
    #[inline]
    pub fn response(&self, wo: Vec3) -> f32 {
        match self {
            HitBrdf::Any { brdf, wi, uv } => luminance(brdf.eval(*wi, wo, *uv)),
            HitBrdf::Table(t) => luminance(t.bound(wo)),
            HitBrdf::Ggx(g) => luminance(g.eval_pdf(wo).0),
            HitBrdf::Diffuse { albedo, up } => luminance(diffuse_f(*albedo, *up, wo)),
        }
    }
}

/// A Lambertian f towards `wo` (zero unless both directions are above the surface).
#[inline]
fn diffuse_f(albedo: Rgb, up: bool, wo: Vec3) -> Rgb {
    if up && wo.z > 0.0 {
        albedo * INV_PI
    } else {
        Rgb::ZERO
    }
}

/// The cosine-weighted density of `wo` (zero unless both directions are above the surface).
#[inline]
fn diffuse_pdf(up: bool, wo: Vec3) -> f32 {
    if up && wo.z > 0.0 {
        cosine_hemisphere_pdf(wo.z)
    } else {
        0.0
    }
}
