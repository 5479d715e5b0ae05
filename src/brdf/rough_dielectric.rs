//! `rough_dielectric`: a rough interface between two dielectrics (frosted or ground glass), the
//! microfacet BSDF of Walter et al. 2007 with an anisotropic GGX or Beckmann distribution,
//! visible-normal sampling and the exact unpolarized Fresnel reflectance.
//!
//! Parameters (named as Mitsuba 3's `roughdielectric`):
//! - `distribution` (string, default `"ggx"`): `"ggx"` or `"beckmann"` (Mitsuba 3's default is
//!   `"beckmann"`; Lustre's is GGX as for `microfacet`).
//! - `alpha` (number in [1e-4, 1], default 0.1): roughness along both axes.
//! - `alpha_u`, `alpha_v` (numbers in [1e-4, 1]): roughness along the tangent and the binormal;
//!   give both or neither, and not together with `alpha`.
//! - `int_ior` (number in [0.2, 10], default 1.5; `ior` is another name for it), `ext_ior`
//!   (default 1): the indices behind and in front of the geometric normal; they must differ by
//!   0.1 % at least (an index-matched rough interface is a delta, not a lobe).
//! - `specular_reflectance` (color or color map, default `{1, 1, 1}`): scale on the reflected
//!   radiance (1 is physical).
//! - `specular_transmittance` (color or color map, default `{1, 1, 1}`): scale on the
//!   transmitted radiance (1 is physical).
//!
//! The model, in the local frame whose z is the front shading normal (see [`super`]): a `wi`
//! below the surface is mirrored (z → −z) with the indices swapped, so everything is computed
//! with wi above and η = n(far side)/n(wi's side). A pair on the same side reflects, about
//! h = (wi + wo)/|wi + wo|; a pair on opposite sides refracts, about the generalized half vector
//! h = ±(wi + η wo)/|wi + η wo| turned up. With F = F(wi·h, η) and G2 = G1(wi) G1(wo) (separable
//! Smith, as Mitsuba 3; each direction must lie on its own side of the microfacet):
//!
//! - f_r = F D(h) G2 / (4 |cos θi| |cos θo|),
//! - f_t = (1 − F) D(h) G2 |wi·h| |wo·h| / (|cos θi| |cos θo| (wi·h + η wo·h)²),
//!
//! f_t including the radiance scaling 1/η² across the interface (Walter's form times n_i²/n_o²:
//! radiance transport, as pbrt-v4 and Mitsuba 3), so f(wi, wo)/n(wi)² = f(wo, wi)/n(wo)², with
//! n(w) the index on w's side.
//!
//! Sampling draws a microfacet normal m from the distribution visible from wi (the `microfacet`
//! plugin's samplers, from both sample coordinates), then reflects about it with probability
//! F(wi·m) and refracts otherwise, as Mitsuba 3 does; the lobe's uniform number is a hash of the
//! sample point's bits (a sample point has two coordinates and the normal needs both), so it is
//! independent of m. The density is F D_wi(h)/(4 wi·h) for reflection and
//! (1 − F) D_wi(h) η² |wo·h| / (wi·h + η wo·h)² for refraction, and the weight
//! `specular_reflectance` · G1(wo) or `specular_transmittance` · G1(wo)/η² (at most 1/η²); a
//! sample on the wrong side of the surface or of its microfacet yields `None`.

// `!(x > 0.0)` is deliberate throughout: NaN must take the rejecting branch.

use super::dielectric::{
    flip_z, fresnel, fresnel_refracted, read_interface, relative_eta, scaled, EXT_IOR, INT_IOR,
    IOR_ALIAS, SPECULAR_REFLECTANCE, SPECULAR_TRANSMITTANCE,
};
use super::microfacet::{
    read_alphas, read_distribution, Distribution, Microfacet, Shadowing, ALPHA,
};
use super::{Brdf, BrdfRef, BrdfSample};
use crate::math::{Rgb, Vec2, Vec3};
use crate::params::{Entry, Param, Params, Type};
use crate::texture::Texture;
use anyhow::Result;
use glam::DVec3;
use std::sync::Arc;

/// The smallest accepted |int_ior / ext_ior − 1|.
pub const MIN_ETA_GAP: f64 = 1e-3;

/// A rough dielectric interface.
#[derive(Clone, Debug)]
pub struct RoughDielectric {
    /// The microfacet distribution (its own reflectance is unused).
    pub facets: Microfacet,
    /// Interior index over exterior index.
    pub eta: f64,
    /// Scale on the reflected radiance.
    pub reflectance: Texture,
    /// Scale on the transmitted radiance.
    pub transmittance: Texture,
}

/// The registered plugin and its parameters.
pub const ENTRY: Entry<BrdfRef> = Entry {
    name: "rough_dielectric",
    doc: "rough dielectric interface (GGX or Beckmann): reflection and refraction",
    params: &[
        Param::choice(
            "distribution",
            &["ggx", "beckmann"],
            "the distribution of microfacet normals",
        ),
        Param::number("alpha", ALPHA, 0.1, "roughness along both axes (isotropic)"),
        Param::optional(
            "alpha_u",
            Type::Number(ALPHA),
            "roughness along the tangent (give alpha_u and alpha_v together, instead of alpha)",
        ),
        Param::optional(
            "alpha_v",
            Type::Number(ALPHA),
            "roughness along the binormal (give alpha_u and alpha_v together, instead of alpha)",
        ),
        INT_IOR,
        IOR_ALIAS,
        EXT_IOR,
        SPECULAR_REFLECTANCE,
        SPECULAR_TRANSMITTANCE,
    ],
    example: r#"{ type = "rough_dielectric", distribution = "ggx", alpha_u = 0.05, alpha_v = 0.3, int_ior = 1.5 }"#,
    source: file!(),
    build,
};

/// Builds a [`RoughDielectric`] from its parameters.
pub fn build(p: &mut Params) -> Result<BrdfRef> {
    let distribution = read_distribution(p)?;
    let (alpha_u, alpha_v) = read_alphas(p)?;
    let (eta, reflectance, transmittance) = read_interface(p)?;
    if !((eta - 1.0).abs() >= MIN_ETA_GAP) {
        let key = if p.peek("ior").is_some() {
            "ior"
        } else {
            "int_ior"
        };
        return Err(p.error_at(
            key,
            "int_ior and ext_ior must differ by 0.1 % at least for a rough interface",
        ));
    }
    Ok(Arc::new(RoughDielectric::new(
        distribution,
        alpha_u,
        alpha_v,
        eta,
        reflectance,
        transmittance,
    )))
}

/// What one (wi, wo) pair seen from above needs: the half vector, the lobe and the cosines.
struct Pair {
    h: DVec3,
    reflect: bool,
    /// wi·h (> 0).
    ci: f64,
    /// wo·h (same sign as wo.z).
    co: f64,
}

impl RoughDielectric {
    /// A rough dielectric of interior/exterior index ratio `eta` (roughness clamped as for
    /// [`Microfacet::new`]).
    pub fn new(
        distribution: Distribution,
        alpha_u: f64,
        alpha_v: f64,
        eta: f64,
        reflectance: impl Into<Texture>,
        transmittance: impl Into<Texture>,
    ) -> RoughDielectric {
        RoughDielectric {
            facets: Microfacet::new(
                distribution,
                Shadowing::Separable,
                alpha_u,
                alpha_v,
                Rgb::ONE,
            ),
            eta,
            reflectance: reflectance.into(),
            transmittance: transmittance.into(),
        }
    }

    /// Smith's masking of a direction on either side (Λ of its mirror image above).
    fn g1(&self, w: DVec3) -> f64 {
        self.facets.g1(DVec3::new(w.x, w.y, w.z.abs()))
    }

    /// The half vector of `wi` (above) and `wo` for the relative index `eta`, when each lies
    /// on its own side of it.
    fn pair(wi: DVec3, wo: DVec3, eta: f64) -> Option<Pair> {
        if !(wo.z != 0.0) {
            return None;
        }
        let reflect = wo.z > 0.0;
        let h = if reflect { wi + wo } else { wi + eta * wo };
        let h = h.try_normalize()?;
        let h = if h.z < 0.0 { -h } else { h };
        let (ci, co) = (wi.dot(h), wo.dot(h));
        (h.z > 0.0 && ci > 0.0 && co * wo.z > 0.0).then_some(Pair { h, reflect, ci, co })
    }

    /// The Fresnel reflectance of the pair: from the mean of wi·h and wo·h (equal but for
    /// rounding, which near the critical angle F would amplify) for a reflection, from both
    /// cosines for a refraction ([`fresnel_refracted`]); either way symmetric in wi and wo.
    fn fresnel(q: &Pair, eta: f64) -> f64 {
        if q.reflect {
            fresnel(0.5 * (q.ci + q.co), eta).0
        } else {
            fresnel_refracted(q.ci, q.co.abs(), eta)
        }
    }

    /// `wi` and `wo` mirrored so that `wi` is above, with the relative index seen from `wi`;
    /// `None` for a direction on the plane (or NaN).
    fn upright(&self, wi: Vec3, wo: Vec3) -> Option<(DVec3, DVec3, f64)> {
        let (wi, wo) = (wi.as_dvec3(), wo.as_dvec3());
        if !(wi.z != 0.0 && wo.z != 0.0) {
            return None;
        }
        let eta = relative_eta(self.eta, wi.z);
        Some(if wi.z > 0.0 {
            (wi, wo, eta)
        } else {
            (flip_z(wi), flip_z(wo), eta)
        })
    }

    /// The density of the pair `q`'s `wo` given `wi` (above): the visible-normal density of
    /// its half vector, times the Fresnel choice of its lobe and the Jacobian of the lobe.
    fn pdf_up(&self, wi: DVec3, eta: f64, q: &Pair) -> f64 {
        let dv = self.facets.visible_normal_pdf(wi, q.h);
        let f = Self::fresnel(q, eta);
        let p = if q.reflect {
            f * dv / (4.0 * q.ci)
        } else {
            let den = q.ci + eta * q.co;
            (1.0 - f) * dv * eta * eta * q.co.abs() / (den * den)
        };
        if p.is_finite() {
            p.max(0.0)
        } else {
            0.0
        }
    }
}

/// A third uniform number in [0, 1) from the bits of the sample point (a SplitMix64 finalizer
/// of both coordinates): the lobe choice, independent of the microfacet normal that `u` picks.
fn lobe_number(u: Vec2) -> f64 {
    let mut z = ((u.x.to_bits() as u64) << 32 | u.y.to_bits() as u64) ^ 0x9e37_79b9_7f4a_7c15;
    z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
    z ^= z >> 31;
    (z >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
}

impl Brdf for RoughDielectric {
    fn eval(&self, wi: Vec3, wo: Vec3, uv: Vec2) -> Rgb {
        let Some((wi, wo, eta)) = self.upright(wi, wo) else {
            return Rgb::ZERO;
        };
        let Some(q) = Self::pair(wi, wo, eta) else {
            return Rgb::ZERO;
        };
        let dg = self.facets.d(q.h) * self.g1(wi) * self.g1(wo);
        let f = Self::fresnel(&q, eta);
        if q.reflect {
            scaled(self.reflectance.at(uv), f * dg / (4.0 * wi.z * wo.z))
        } else {
            let den = q.ci + eta * q.co;
            let v = (1.0 - f) * dg * q.ci * q.co.abs() / (wi.z * wo.z.abs() * den * den);
            scaled(self.transmittance.at(uv), v)
        }
    }

    fn pdf(&self, wi: Vec3, wo: Vec3, _uv: Vec2) -> f32 {
        let Some((wi, wo, eta)) = self.upright(wi, wo) else {
            return 0.0;
        };
        let Some(q) = Self::pair(wi, wo, eta) else {
            return 0.0;
        };
        self.pdf_up(wi, eta, &q).min(f32::MAX as f64) as f32
    }

    fn sample(&self, wi: Vec3, u: Vec2, uv: Vec2) -> Option<BrdfSample> {
        let w = wi.as_dvec3();
        if !(w.z != 0.0 && w.is_finite()) {
            return None;
        }
        let eta = relative_eta(self.eta, w.z);
        let wi_up = DVec3::new(w.x, w.y, w.z.abs());
        let m = self.facets.sample_visible_normal(wi_up, u.as_dvec2());
        let ci = wi_up.dot(m);
        if !(ci > 0.0) {
            return None;
        }
        let (f, ct) = fresnel(ci, eta);
        let reflect = lobe_number(u) < f;
        let wo_up = if reflect {
            2.0 * ci * m - wi_up
        } else {
            -wi_up / eta + (ci / eta - ct) * m
        };
        // Round to f32 on the right side, then evaluate at the rounded direction.
        let wo_up = wo_up.as_vec3().try_normalize()?.as_dvec3();
        let q = Self::pair(wi_up, wo_up, eta)?;
        if q.reflect != reflect {
            return None;
        }
        let pdf = self.pdf_up(wi_up, eta, &q).min(f32::MAX as f64) as f32;
        if !(pdf > 0.0) {
            return None; // also a density below the f32 range
        }
        // eval · |cos θo| / pdf: D, F and the Jacobian cancel, G1(wi) with the visible normals.
        let g = self.g1(wo_up);
        let weight = if reflect {
            scaled(self.reflectance.at(uv), g)
        } else {
            scaled(self.transmittance.at(uv), g / (eta * eta))
        };
        let wo = Vec3::new(
            wo_up.x as f32,
            wo_up.y as f32,
            (wo_up.z * w.z.signum()) as f32,
        );
        Some(BrdfSample { wo, weight, pdf })
    }

    fn transmits(&self) -> bool {
        true
    }

    fn needs_frame(&self) -> bool {
        self.facets.alpha_u != self.facets.alpha_v
    }

    fn samples_whole_lobe(&self) -> bool {
        true // both lobes have full support and follow D·G1 on each side
    }

    fn needs_uv(&self) -> bool {
        !(self.reflectance.is_constant() && self.transmittance.is_constant())
    }

    fn albedo(&self, uv: Vec2) -> Rgb {
        let (f, _) = fresnel(1.0, self.eta);
        self.reflectance.at(uv) * f as f32 + self.transmittance.at(uv) * (1.0 - f) as f32
    }
}
