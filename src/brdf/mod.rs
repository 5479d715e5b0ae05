//! BRDFs as trait objects, and the registry that builds them from scene parameters.
//!
//! Conventions: every vector lives in the local shading frame (x = tangent, y = binormal,
//! z = normal). `wi` is the direction the path arrived from (towards the camera or the previous
//! vertex), `wo` the other one (towards the light, or the sampled continuation); both point away
//! from the surface. `uv` is the surface parameterization, for color maps.
//!
//! **Two-sided reflection and transmission.** A material whose [`Brdf::transmits`] is false is
//! two-sided: the frame is turned to face `wi` (`wi.z > 0`), and `eval`, `pdf` and `sample`
//! are zero / `None` when either direction is below the horizon. A material that transmits
//! (`dielectric`, `rough_dielectric`) sees the frame as the shape made it: z is the front-side
//! shading normal (`Hit::ns`, on the side of the geometric normal `Hit::ng`; the geometric
//! normal replaces it where `wi` sees the two on different sides), so `wi.z > 0` means the path
//! arrives from outside (the exterior index) and `wi.z < 0` from inside. Its `eval`, `pdf` and
//! `sample` accept `wi` and `wo` on either side (same side: reflection, opposite sides:
//! transmission), and weights and `eval` use |cos θo|. Transmission carries **radiance**: a
//! transmitted `eval` and sample weight include the factor 1/η², η = n(`wo`'s side) /
//! n(`wi`'s side), the relative index along the traced ray (pbrt-v4's `TransportMode::Radiance`,
//! Mitsuba 3's radiance mode), so f(wi, wo)/n(wi)² = f(wo, wi)/n(wo)². `integrator::surface_frame`
//! builds frames by this rule; the path tracer then accepts a continuation on the far side when
//! the sign of `wo.z` agrees with the side of the world direction against the geometric normal,
//! and next-event estimation counts lights on both sides.

pub mod check;
pub mod dielectric;
pub mod ggx_hit;
pub mod hit;
pub mod kirchhoff;
pub mod lambert;
pub mod measured;
pub mod microfacet;
pub mod microgeometry;
pub mod mirror;
pub mod phong_aniso;
pub mod rough_dielectric;
pub mod sheet;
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
    /// Whether the material has a transmission lobe: `wo` may lie below the surface. Then the
    /// frame's z is the shape's front-side shading normal, not turned towards `wi`, so
    /// `wi.z < 0` means the path arrives from inside (see the module docs).
    fn transmits(&self) -> bool {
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

/// What the integrator asks of a material at every hit, read once per material when the scene
/// is built (a bit set, so a hit makes no indirect calls for it).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Caps(u8);

impl Caps {
    /// [`Brdf::is_delta`].
    pub const DELTA: Caps = Caps(1);
    /// [`Brdf::is_diffuse`].
    pub const DIFFUSE: Caps = Caps(2);
    /// [`Brdf::needs_frame`].
    pub const NEEDS_FRAME: Caps = Caps(4);
    /// [`Brdf::needs_uv`].
    pub const NEEDS_UV: Caps = Caps(8);
    /// [`Brdf::samples_whole_lobe`].
    pub const WHOLE_LOBE: Caps = Caps(16);
    /// [`Brdf::transmits`].
    pub const TRANSMITS: Caps = Caps(32);

    /// The capabilities `brdf` declares.
    pub fn of(brdf: &dyn Brdf) -> Caps {
        let bit = |on: bool, c: Caps| if on { c.0 } else { 0 };
        Caps(
            bit(brdf.is_delta(), Caps::DELTA)
                | bit(brdf.is_diffuse(), Caps::DIFFUSE)
                | bit(brdf.needs_frame(), Caps::NEEDS_FRAME)
                | bit(brdf.needs_uv(), Caps::NEEDS_UV)
                | bit(brdf.samples_whole_lobe(), Caps::WHOLE_LOBE)
                | bit(brdf.transmits(), Caps::TRANSMITS),
        )
    }

    /// Whether every bit of `c` is set.
    #[inline]
    pub fn has(self, c: Caps) -> bool {
        self.0 & c.0 == c.0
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
        dielectric::ENTRY,
        rough_dielectric::ENTRY,
        phong_aniso::ENTRY,
        kirchhoff::ENTRY,
        tabulated::ENTRY,
        measured::ENTRY,
        yarns::ENTRY,
        microgeometry::ENTRY,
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
