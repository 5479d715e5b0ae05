//! `microfacet`: a rough perfect conductor (Fresnel reflectance 1) scaled by `reflectance`, with an
//! anisotropic GGX or Beckmann distribution of microfacet normals and visible-normal sampling.
//!
//! Parameters:
//! - `reflectance` (color or color map, default `{1, 1, 1}`): scale on the reflected radiance,
//!   each channel in [0, 1].
//! - `distribution` (string, default `"ggx"`): `"ggx"` (Trowbridge–Reitz) or `"beckmann"`.
//! - `alpha` (number in [1e-4, 1], default 0.1): roughness along both axes.
//! - `alpha_u`, `alpha_v` (numbers in [1e-4, 1]): roughness along the tangent (local x) and the
//!   binormal (local y); give both or neither, and not together with `alpha`.
//! - `shadowing` (string, default `"separable"`): the Smith masking–shadowing form,
//!   `"separable"` G2 = G1(wi)·G1(wo) (what Mitsuba 3's `roughconductor` uses, so images compare)
//!   or `"correlated"` G2 = 1 / (1 + Λ(wi) + Λ(wo)) (height-correlated; slightly more energy, more
//!   accurate against microsurface simulations).
//!
//! The model (all in the local shading frame, h = (wi + wo)/|wi + wo|):
//!
//! f(wi, wo) = reflectance · D(h) · G2(wi, wo) / (4 cos θi cos θo),
//!
//! the same as Mitsuba 3's `roughconductor` with `material = "none"`, where
//! - GGX: D(h) = 1 / (π αu αv (hx²/αu² + hy²/αv² + hz²)²),
//!   Λ(w) = (√(1 + t²) − 1) / 2;
//! - Beckmann: D(h) = exp(−(hx²/αu² + hy²/αv²)/hz²) / (π αu αv hz⁴),
//!   Λ(w) = (t e^{−1/t²} / √π − erfc(1/t)) / 2, the exact erf form (Mitsuba 3 uses a rational
//!   approximation of G1 instead, which differs by < 0.4 %; the exact form keeps sampling and pdf
//!   consistent to rounding);
//!
//! where t = √(αu² wx² + αv² wy²) / wz is the tangent of θ times the roughness projected on the
//! azimuth of w, and G1(w) = 1 / (1 + Λ(w)).
//!
//! Sampling draws a microfacet normal from the distribution of normals visible from wi,
//! D_wi(m) = G1(wi) max(0, wi·m) D(m) / cos θi, and reflects wi about it; the density of wo is
//! pdf = D_wi(h) / (4 |wi·h|) = G1(wi) D(h) / (4 cos θi). GGX uses Heitz (2018), "Sampling the GGX
//! distribution of visible normals" (a warped disk on the hemisphere of the stretched direction);
//! Beckmann uses Heitz & d'Eon (2014): stretch to unit roughness, draw the visible slope along the
//! incidence plane by inverting its CDF (safeguarded Newton in f64), the other slope from a
//! Gaussian, rotate and unstretch. A reflected direction below the horizon yields `None` (that
//! mass is the "below-horizon loss"); the sample weight is reflectance · G2 / G1(wi), at most
//! the reflectance. Everything is evaluated in f64 and checked, so no input gives NaN, ∞ or a
//! negative value.

// `!(x > 0.0)` is deliberate throughout: NaN must take the rejecting branch.

use super::ggx_hit::GgxHit;
use super::hit::HitBrdf;
use super::{Brdf, BrdfRef, BrdfSample};
use crate::math::{Rgb, Vec2, Vec3};
use crate::params::Params;
use crate::params::{Entry, Param, Range, Type};
use crate::texture::Texture;
use crate::texture::TextureParams;
use anyhow::Result;
use glam::{DVec2, DVec3};
use statrs::function::erf::{erf_inv, erfc};
use std::f64::consts::PI;
use std::sync::Arc;

/// The smallest accepted roughness.
pub const MIN_ALPHA: f64 = 1e-4;

/// 1/√π.
const INV_SQRT_PI: f64 = 0.564_189_583_547_756_3;

/// The distribution of microfacet normals.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Distribution {
    /// Trowbridge–Reitz (GGX).
    Ggx,
    /// Beckmann (Gaussian slopes).
    Beckmann,
}

/// The Smith masking–shadowing form.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Shadowing {
    /// G2 = G1(wi) G1(wo), as Mitsuba 3's `roughconductor`.
    Separable,
    /// G2 = 1 / (1 + Λ(wi) + Λ(wo)), height-correlated.
    Correlated,
}

/// A rough perfect conductor with an anisotropic microfacet distribution.
#[derive(Clone, Debug)]
pub struct Microfacet {
    /// Scale on the reflected radiance.
    pub reflectance: Texture,
    /// The normal distribution.
    pub distribution: Distribution,
    /// The masking–shadowing form.
    pub shadowing: Shadowing,
    /// Roughness along the tangent (local x).
    pub alpha_u: f64,
    /// Roughness along the binormal (local y).
    pub alpha_v: f64,
}

/// The accepted roughnesses.
pub const ALPHA: Range = Range::closed(MIN_ALPHA, 1.0);

/// The registered plugin and its parameters.
pub const ENTRY: Entry<BrdfRef> = Entry {
    name: "microfacet",
    doc: "rough perfect conductor (GGX or Beckmann)",
    params: &[
        Param::reflectance(
            "reflectance",
            &[1.0, 1.0, 1.0],
            "scale on the reflected radiance",
        ),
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
        Param::choice(
            "shadowing",
            &["separable", "correlated"],
            "the Smith masking-shadowing form",
        ),
    ],
    example: r#"{ type = "microfacet", distribution = "ggx", alpha_u = 0.05, alpha_v = 0.3 }"#,
    source: file!(),
    build,
};

/// Builds a [`Microfacet`] from its parameters.
pub fn build(p: &mut Params) -> Result<BrdfRef> {
    let reflectance = p.texture("reflectance")?;
    let distribution = read_distribution(p)?;
    let shadowing = match p.choice("shadowing")?.as_str() {
        "correlated" => Shadowing::Correlated,
        _ => Shadowing::Separable,
    };
    let (alpha_u, alpha_v) = read_alphas(p)?;
    Ok(Arc::new(Microfacet::new(
        distribution,
        shadowing,
        alpha_u,
        alpha_v,
        reflectance,
    )))
}

/// Reads `distribution` (declared as a choice of `"ggx"` and `"beckmann"`).
pub fn read_distribution(p: &mut Params) -> Result<Distribution> {
    Ok(match p.choice("distribution")?.as_str() {
        "beckmann" => Distribution::Beckmann,
        _ => Distribution::Ggx,
    })
}

/// Reads the roughness: `alpha`, or `alpha_u` and `alpha_v` together (declared as here).
pub fn read_alphas(p: &mut Params) -> Result<(f64, f64)> {
    let has_alpha = p.has("alpha");
    let has_u = p.has("alpha_u");
    let has_v = p.has("alpha_v");
    let (alpha_u, alpha_v) = if has_u || has_v {
        if has_alpha {
            let key = if has_u { "alpha_u" } else { "alpha_v" };
            return Err(p.error_at(key, "give either alpha or alpha_u and alpha_v, not both"));
        }
        if !(has_u && has_v) {
            let missing = if has_u { "alpha_v" } else { "alpha_u" };
            return Err(p.error_at(
                missing,
                "missing (alpha_u and alpha_v must be given together)",
            ));
        }
        let u = p.number_opt("alpha_u")?.unwrap_or_default();
        let v = p.number_opt("alpha_v")?.unwrap_or_default();
        (u, v)
    } else {
        let a = p.number("alpha")?;
        (a, a)
    };
    Ok((alpha_u, alpha_v))
}

impl Microfacet {
    /// A microfacet conductor; the roughnesses are clamped to [`MIN_ALPHA`], 1].
    pub fn new(
        distribution: Distribution,
        shadowing: Shadowing,
        alpha_u: f64,
        alpha_v: f64,
        reflectance: impl Into<Texture>,
    ) -> Microfacet {
        let clamp = |a: f64| {
            if a.is_nan() {
                0.1
            } else {
                a.clamp(MIN_ALPHA, 1.0)
            }
        };
        Microfacet {
            reflectance: reflectance.into(),
            distribution,
            shadowing,
            alpha_u: clamp(alpha_u),
            alpha_v: clamp(alpha_v),
        }
    }

    /// The normal distribution D(m) per unit solid angle of the unit normal `m` (0 below the horizon).
    pub fn d(&self, m: DVec3) -> f64 {
        if !(m.z > 0.0) {
            return 0.0;
        }
        let (au, av) = (self.alpha_u, self.alpha_v);
        let sx = m.x * m.x / (au * au);
        let sy = m.y * m.y / (av * av);
        let z2 = m.z * m.z;
        let d = match self.distribution {
            Distribution::Ggx => {
                let s = sx + sy + z2;
                1.0 / (PI * au * av * s * s)
            }
            Distribution::Beckmann => {
                let e = (sx + sy) / z2;
                if !(e < 1400.0) {
                    return 0.0;
                }
                (-e).exp() / (PI * au * av * z2 * z2)
            }
        };
        if d.is_finite() {
            d
        } else {
            0.0
        }
    }

    /// Smith's Λ(w) for the direction `w` (∞ at or below the horizon).
    pub fn lambda(&self, w: DVec3) -> f64 {
        if !(w.z > 0.0) {
            return f64::INFINITY;
        }
        let t2 = (self.alpha_u * self.alpha_u * w.x * w.x
            + self.alpha_v * self.alpha_v * w.y * w.y)
            / (w.z * w.z);
        if !(t2 < 1e300) {
            return f64::INFINITY;
        }
        let l = match self.distribution {
            // (√(1 + t²) − 1)/2 written without cancellation.
            Distribution::Ggx => t2 / (2.0 * ((1.0 + t2).sqrt() + 1.0)),
            Distribution::Beckmann => {
                let t = t2.sqrt();
                if t == 0.0 {
                    return 0.0;
                }
                let mu = 1.0 / t;
                0.5 * (t * (-mu * mu).exp() * INV_SQRT_PI - erfc(mu))
            }
        };
        l.max(0.0)
    }

    /// Smith's masking G1(w) = 1 / (1 + Λ(w)).
    pub fn g1(&self, w: DVec3) -> f64 {
        let l = self.lambda(w);
        if l.is_finite() {
            1.0 / (1.0 + l)
        } else {
            0.0
        }
    }

    /// The masking–shadowing term G2(wi, wo) in the configured form.
    pub fn g2(&self, wi: DVec3, wo: DVec3) -> f64 {
        let (li, lo) = (self.lambda(wi), self.lambda(wo));
        if !(li.is_finite() && lo.is_finite()) {
            return 0.0;
        }
        match self.shadowing {
            Shadowing::Separable => 1.0 / ((1.0 + li) * (1.0 + lo)),
            Shadowing::Correlated => 1.0 / (1.0 + li + lo),
        }
    }

    /// The distribution of normals visible from `wi`: D_wi(m) = G1(wi) max(0, wi·m) D(m) / cos θi.
    pub fn visible_normal_pdf(&self, wi: DVec3, m: DVec3) -> f64 {
        if !(wi.z > 0.0) {
            return 0.0;
        }
        let v = self.g1(wi) * wi.dot(m).max(0.0) * self.d(m) / wi.z;
        if v.is_finite() {
            v
        } else {
            0.0
        }
    }

    /// Draws a normal from [`Microfacet::visible_normal_pdf`] for `wi` (above the horizon) and a
    /// uniform point `u` of [0, 1)².
    pub fn sample_visible_normal(&self, wi: DVec3, u: DVec2) -> DVec3 {
        let (au, av) = (self.alpha_u, self.alpha_v);
        match self.distribution {
            Distribution::Ggx => {
                // Heitz 2018: in the configuration stretched to unit roughness the visible normals
                // are the projection onto the hemisphere of a uniform disk point orthogonal to the
                // view, whose far half is squeezed by the foreshortening of the hemisphere.
                let v = DVec3::new(au * wi.x, av * wi.y, wi.z).normalize();
                let len2 = v.x * v.x + v.y * v.y;
                let t1 = if len2 > 0.0 {
                    DVec3::new(-v.y, v.x, 0.0) / len2.sqrt()
                } else {
                    DVec3::X
                };
                let t2 = v.cross(t1);
                let r = u.x.sqrt();
                let phi = 2.0 * PI * u.y;
                let p1 = r * phi.cos();
                let mut p2 = r * phi.sin();
                let s = 0.5 * (1.0 + v.z);
                p2 = (1.0 - s) * (1.0 - p1 * p1).max(0.0).sqrt() + s * p2;
                let pz = (1.0 - p1 * p1 - p2 * p2).max(0.0).sqrt();
                let n = p1 * t1 + p2 * t2 + pz * v;
                normalize_or_z(DVec3::new(au * n.x, av * n.y, n.z.max(0.0)))
            }
            Distribution::Beckmann => {
                // Heitz & d'Eon 2014: stretch to unit roughness, where the slope distribution is
                // exp(−x² − y²)/π; along the (rotated) incidence plane the visible slopes have
                // density ∝ (cot θ − x) e^{−x²} for x < cot θ, across it they stay Gaussian.
                let sx = au * wi.x;
                let sy = av * wi.y;
                let sin_len = (sx * sx + sy * sy).sqrt();
                let (cos_phi, sin_phi) = if sin_len > 0.0 {
                    (sx / sin_len, sy / sin_len)
                } else {
                    (1.0, 0.0)
                };
                let kappa = sin_len / wi.z;
                let x = beckmann_visible_slope(kappa, u.x);
                let y = erf_inv((2.0 * u.y - 1.0).clamp(-1.0 + 1e-15, 1.0 - 1e-15));
                let mx = au * (cos_phi * x - sin_phi * y);
                let my = av * (sin_phi * x + cos_phi * y);
                normalize_or_z(DVec3::new(-mx, -my, 1.0))
            }
        }
    }

    /// G2(wi, wo) / G1(wi): the sample weight per unit reflectance.
    fn weight_factor(&self, wi: DVec3, wo: DVec3) -> f64 {
        let (li, lo) = (self.lambda(wi), self.lambda(wo));
        if !(li.is_finite() && lo.is_finite()) {
            return 0.0;
        }
        match self.shadowing {
            Shadowing::Separable => 1.0 / (1.0 + lo),
            Shadowing::Correlated => (1.0 + li) / (1.0 + li + lo),
        }
    }

    fn pdf64(&self, wi: DVec3, wo: DVec3) -> f64 {
        if !(wi.z > 0.0 && wo.z > 0.0) {
            return 0.0;
        }
        let Some(h) = (wi + wo).try_normalize() else {
            return 0.0;
        };
        let p = self.g1(wi) * self.d(h) / (4.0 * wi.z);
        if p.is_finite() {
            p
        } else {
            0.0
        }
    }
}

/// `v` normalized, or +z when it has no length.
fn normalize_or_z(v: DVec3) -> DVec3 {
    v.try_normalize().unwrap_or(DVec3::Z)
}

/// Inverts the CDF of the visible slope along the incidence plane of the unit-roughness Beckmann
/// distribution, for κ = tan θ (κ = 0 at normal incidence) and u ∈ [0, 1).
///
/// With μ = 1/κ the unnormalized CDF, divided by μ, is C(x) = erfc(−x)/2 + κ e^{−x²}/(2√π) for
/// x ≤ μ; its total C(μ) equals 1 + Λ and its derivative is (1 − κx) e^{−x²}/√π.
fn beckmann_visible_slope(kappa: f64, u: f64) -> f64 {
    let mu = if kappa > 0.0 {
        1.0 / kappa
    } else {
        f64::INFINITY
    };
    let cdf = |x: f64| 0.5 * erfc(-x) + 0.5 * kappa * (-x * x).exp() * INV_SQRT_PI;
    let dens = |x: f64| ((1.0 - kappa * x) * (-x * x).exp() * INV_SQRT_PI).max(0.0);
    let total = if mu.is_finite() { cdf(mu) } else { 1.0 };
    let target = u.clamp(0.0, 1.0) * total;
    let mut lo = -8.0f64;
    let mut hi = mu.min(8.0);
    if !(hi > lo) {
        return hi;
    }
    // Start from the normal-incidence answer (a Gaussian slope), clamped into the bracket.
    let mut x = erf_inv((2.0 * u - 1.0).clamp(-1.0 + 1e-15, 1.0 - 1e-15));
    if !(x > lo && x < hi) {
        x = 0.5 * (lo + hi);
    }
    for _ in 0..100 {
        let f = cdf(x) - target;
        if f.abs() <= 1e-14 * total {
            break;
        }
        if f < 0.0 {
            lo = x;
        } else {
            hi = x;
        }
        if hi - lo <= 1e-13 * (1.0 + x.abs()) {
            break;
        }
        let d = dens(x);
        let next = if d > 0.0 { x - f / d } else { f64::NAN };
        x = if next > lo && next < hi {
            next
        } else {
            0.5 * (lo + hi)
        };
    }
    x
}

/// Rgb scaled by a finite, non-negative f64, clamped to the f32 range.
fn scaled(c: Rgb, s: f64) -> Rgb {
    if s.is_finite() && s > 0.0 {
        c * (s.min(f32::MAX as f64) as f32)
    } else {
        Rgb::ZERO
    }
}

impl Brdf for Microfacet {
    fn eval(&self, wi: Vec3, wo: Vec3, uv: Vec2) -> Rgb {
        let (wi, wo) = (wi.as_dvec3(), wo.as_dvec3());
        if !(wi.z > 0.0 && wo.z > 0.0) {
            return Rgb::ZERO;
        }
        let Some(h) = (wi + wo).try_normalize() else {
            return Rgb::ZERO;
        };
        let f = self.d(h) * self.g2(wi, wo) / (4.0 * wi.z * wo.z);
        scaled(self.reflectance.at(uv), f)
    }

    fn pdf(&self, wi: Vec3, wo: Vec3, _uv: Vec2) -> f32 {
        let p = self.pdf64(wi.as_dvec3(), wo.as_dvec3());
        p.min(f32::MAX as f64) as f32
    }

    fn sample(&self, wi: Vec3, u: Vec2, uv: Vec2) -> Option<BrdfSample> {
        let wi64 = wi.as_dvec3();
        if !(wi64.z > 0.0) || !wi64.is_finite() {
            return None;
        }
        let m = self.sample_visible_normal(wi64, u.as_dvec2());
        let wo64 = 2.0 * wi64.dot(m) * m - wi64;
        if !(wo64.z > 0.0) {
            return None;
        }
        let wo = wo64.as_vec3().try_normalize()?;
        if !(wo.z > 0.0) {
            return None;
        }
        let wo64 = wo.as_dvec3();
        let pdf = self.pdf64(wi64, wo64).min(f32::MAX as f64) as f32;
        if !(pdf > 0.0) {
            return None;
        }
        let weight = scaled(self.reflectance.at(uv), self.weight_factor(wi64, wo64));
        Some(BrdfSample { wo, weight, pdf })
    }

    fn needs_frame(&self) -> bool {
        self.alpha_u != self.alpha_v
    }

    fn samples_whole_lobe(&self) -> bool {
        true // GGX and Beckmann have full support, and VNDF sampling follows D·G1
    }

    fn needs_uv(&self) -> bool {
        !self.reflectance.is_constant()
    }

    fn albedo(&self, uv: Vec2) -> Rgb {
        self.reflectance.at(uv)
    }

    fn bind(&self, wi: Vec3, uv: Vec2) -> Option<HitBrdf<'_>> {
        GgxHit::new(self, wi, self.reflectance.at(uv)).map(HitBrdf::Ggx)
    }
}
