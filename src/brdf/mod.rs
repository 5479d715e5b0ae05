//! BRDFs as trait objects, and the registry that builds them from scene parameters.
//!
//! Conventions: every vector lives in the local shading frame (x = tangent, y = binormal,
//! z = normal). `wi` is the direction the path arrived from (towards the camera or the previous
//! vertex), `wo` the other one (towards the light, or the sampled continuation); both point away
//! from the surface. `uv` is the surface parameterization, for color maps.

pub mod check;
pub mod hit;
pub mod kirchhoff;
pub mod lambert;
pub mod measured;
pub mod microfacet;
pub mod mirror;
pub mod phong_aniso;
pub mod table;
pub mod tabulated;
pub mod yarns;

use crate::math::{Rgb, Vec2, Vec3};
use crate::params::{Kind, Registry};
use std::sync::Arc;

/// A sampled direction with its Monte Carlo weight.
#[derive(Clone, Copy, Debug)]
pub struct BrdfSample {
    /// The sampled direction (local frame).
    pub wo: Vec3,
    /// `eval · cos θo / pdf` (for delta BRDFs: the reflectance).
    pub weight: Rgb,
    /// Density of `wo` per unit solid angle (∞ for delta BRDFs); never 0.
    pub pdf: f32,
}

/// A bidirectional reflectance distribution function.
pub trait Brdf: Send + Sync {
    /// f(wi, wo), without the cosine. Zero when either direction is below the horizon.
    fn eval(&self, wi: Vec3, wo: Vec3, uv: Vec2) -> Rgb;
    /// Density (per solid angle) with which [`Brdf::sample`] picks `wo` given `wi`.
    fn pdf(&self, wi: Vec3, wo: Vec3, uv: Vec2) -> f32;
    /// Samples `wo` given `wi` and a uniform point of [0, 1)²; `None` when no direction is produced.
    fn sample(&self, wi: Vec3, u: Vec2, uv: Vec2) -> Option<BrdfSample>;
    /// Whether the BRDF depends on the tangent (anisotropic): only then do hits build a full frame.
    fn needs_frame(&self) -> bool {
        false
    }
    /// Whether the BRDF reads `uv` (color maps): only then do hits compute it (the tangent
    /// alone, for [`Brdf::needs_frame`], is cheaper).
    fn needs_uv(&self) -> bool {
        false
    }
    /// Whether the BRDF is constant over directions (Lambertian): light choice then needs no
    /// BRDF evaluations.
    fn is_diffuse(&self) -> bool {
        false
    }
    /// Whether [`Brdf::sample`] reaches every `wo` where f(wi, wo) > 0 with a density close to
    /// f·cos (Lambert's cosine, microfacet VNDF sampling): a constant environment is then left
    /// to BRDF sampling alone, which estimates it at least as well as next-event estimation.
    fn samples_whole_lobe(&self) -> bool {
        false
    }
    /// Whether the BRDF is a Dirac delta (eval and pdf are zero; only sampling works).
    fn is_delta(&self) -> bool {
        false
    }
    /// The hemispherical reflectance at normal incidence, roughly (for AOVs and Russian roulette).
    fn albedo(&self, uv: Vec2) -> Rgb;
    /// This BRDF bound to one vertex, when it has per-vertex work to share between the vertex's
    /// lookups (see [`hit`]); `None` (the default): [`hit::HitBrdf::Any`] forwards to the
    /// methods above.
    fn bind(&self, _wi: Vec3, _uv: Vec2) -> Option<hit::HitBrdf<'_>> {
        None
    }
    /// The lookup table behind a tabulated model (for `lustre tabulate`).
    fn table(&self) -> Option<&crate::kirchhoff::table::Table> {
        None
    }
}

/// Shared handle to a BRDF.
pub type BrdfRef = Arc<dyn Brdf>;

/// Every BRDF plugin, by scene name.
pub static BRDFS: Registry<BrdfRef> = Registry {
    kind: Kind::Material,
    common: &[],
    entries: &[
        lambert::ENTRY,
        mirror::ENTRY,
        microfacet::ENTRY,
        phong_aniso::ENTRY,
        kirchhoff::ENTRY,
        tabulated::ENTRY,
        measured::ENTRY,
        yarns::ENTRY,
    ],
};

/// Cosine of the angle to the normal, for directions in the local frame.
#[inline]
pub fn cos_theta(w: Vec3) -> f32 {
    w.z
}

/// Whether both directions are strictly above the surface.
#[inline]
pub fn same_hemisphere_up(wi: Vec3, wo: Vec3) -> bool {
    wi.z > 0.0 && wo.z > 0.0
}
