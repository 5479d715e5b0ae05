//! A BRDF bound to one shading vertex: what depends only on the incident direction and the
//! surface point (a table's incident nodes, a color map's value, a diffuse base's share) is
//! computed once, and the vertex's light choice, next-event estimate and continuation reuse it.
//!
//! Materials with nothing to precompute use [`HitBrdf::Any`], which forwards to the [`Brdf`]
//! methods; a material opts in by returning its own variant from [`Brdf::bind`].

use super::table::TableHit;
use super::{Brdf, BrdfSample};
use crate::math::{luminance, Rgb, Vec2, Vec3};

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
        }
    }

    /// Density (per solid angle) with which [`HitBrdf::sample`] picks `wo`.
    #[inline]
    pub fn pdf(&self, wo: Vec3) -> f32 {
        match self {
            HitBrdf::Any { brdf, wi, uv } => brdf.pdf(*wi, wo, *uv),
            HitBrdf::Table(t) => t.pdf(wo),
        }
    }

    /// Samples `wo` from a uniform point of [0, 1)².
    #[inline]
    pub fn sample(&self, u: Vec2) -> Option<BrdfSample> {
        match self {
            HitBrdf::Any { brdf, wi, uv } => brdf.sample(*wi, u, *uv),
            HitBrdf::Table(t) => t.sample(u),
        }
    }

    /// The luminance of f(wi, wo) or of a cheaper upper bound of it that is zero only where f
    /// is: enough to weigh a light by (an exact f is not needed there).
    #[inline]
    pub fn response(&self, wo: Vec3) -> f32 {
        match self {
            HitBrdf::Any { brdf, wi, uv } => luminance(brdf.eval(*wi, wo, *uv)),
            HitBrdf::Table(t) => luminance(t.bound(wo)),
        }
    }
}
