//! `phong_aniso`: the Ashikhmin–Shirley anisotropic Phong BRDF (Ashikhmin & Shirley 2000,
//! "An Anisotropic Phong BRDF Model"): a Schlick-Fresnel specular lobe with separate Phong
//! exponents along the tangent and the binormal, over a diffuse base that loses what the
//! specular layer reflects.
//!
//! Parameters:
//! - `nu` (number in [0, 1e7], default 100): Phong exponent along the tangent (local x); larger
//!   is sharper (the lobe's angular width along x is about 1/√nu).
//! - `nv` (number in [0, 1e7], default 100): Phong exponent along the binormal (local y).
//! - `rs` (color or color map, default `{0.05, 0.05, 0.05}`): specular reflectance at normal
//!   incidence (the Schlick R0), each channel in [0, 1].
//! - `rd` (color or color map, default `{0.5, 0.5, 0.5}`): diffuse reflectance, each channel in
//!   [0, 1].
//!
//! The model (local shading frame, k1 = wi, k2 = wo, h = (k1 + k2)/|k1 + k2|, k·h = k1·h = k2·h):
//!
//! - specular: √((nu+1)(nv+1))/(8π) · (n·h)^e / ((k·h) · max(n·k1, n·k2)) · F(k·h), with
//!   e = (nu hx² + nv hy²)/(hx² + hy²) and Schlick's F = Rs + (1 − Rs)(1 − k·h)⁵;
//! - diffuse: 28 Rd/(23π) · (1 − Rs) · (1 − (1 − n·k1/2)⁵) · (1 − (1 − n·k2/2)⁵).
//!
//! (n·h)^e is evaluated as exp(e · ln(n·h)) in f64 with ln(n·h) = ln(1 − hx² − hy²)/2 from
//! `ln_1p`, so the exponent needs no guard at h = n (any e gives 1 there) and exponents up to
//! 1e7 neither overflow nor lose the lobe's shape near its peak.
//!
//! Sampling mixes the specular lobe and cosine-weighted diffuse sampling. The specular branch
//! draws h from p_h(h) = √((nu+1)(nv+1))/(2π) · (n·h)^e (exactly normalized over the
//! hemisphere): u.x is split into quadrants, φ = atan(√((nu+1)/(nv+1)) · tan(πξ/2)) in the first
//! and mirrored into the others, cos θh = u.y^{1/(nu cos²φ + nv sin²φ + 1)}; wo is wi reflected
//! about h, with density p_h(h)/(4 (k·h)). A reflection below the horizon returns `None` (that
//! mass stays in the density, as the χ² test expects). The branch is picked with u.x, which is
//! then rescaled to [0, 1) for the branch's own warp (in f64, so it keeps its resolution).
//!
//! Mixture choice: with s = mean(rs) and d = mean(rd) · (1 − s) (the weights of the two terms at
//! normal incidence), the specular lobe is picked with probability max(s / (s + d), 0.1), and
//! with probability 1 when d = 0 (no diffuse term at all). The floor exists because Schlick's
//! term brightens the lobe towards grazing and a sharp lobe is where sampling matters most. It is
//! a function of the parameters only (of rs and rd at the hit when they are color maps), so
//! `pdf` = p · pdf_spec + (1 − p) · cos θo/π is exact and the sample weight is
//! f · cos θo / pdf with that full mixture density.
//!
//! Energy: a specular sample's weight (per unit pdf_spec) is F · cos θo / max(cos θi, cos θo)
//! ≤ F ≤ 1, so with rs = 1 (F ≡ 1) the model never creates energy. The diffuse term integrates
//! to exactly Rd (1 − Rs)(1 − (1 − cos θi/2)⁵) (the 28/23 makes ∫(1 − (1 − cos/2)⁵) cos dω = π),
//! and for a sharp lobe F(k·h) ≈ F(cos θi), where the sum is at most 1 since
//! (1 − c)⁵ ≤ (1 − c/2)⁵. For rough lobes there is no such bound on paper, but a sweep
//! (exponents 1e-3…1e6, also anisotropic; rs 0…1; rd = 1; incidence 0…89.5°) never measured
//! a directional albedo above 1. The model loses energy instead, towards grazing and for rough
//! lobes (reflections below the horizon and the 1/max(cos θi, cos θo) factor): e.g. 0.14 for
//! rs = 1, nu = nv = 1e-3 at normal incidence, about 0.5 at 89.5° for any exponent.
//!
//! Everything is computed in f64 and checked, so no input (grazing, below the horizon, exponents
//! from 0 to 1e7) gives NaN, ∞ or a negative value.

// `!(x > 0.0)` is deliberate throughout: NaN must take the rejecting branch.

use super::{Brdf, BrdfRef, BrdfSample};
use crate::math::sampling::cosine_hemisphere;
use crate::math::{Rgb, Vec2, Vec3};
use crate::params::Params;
use crate::params::{Entry, Param, Range};
use crate::texture::Texture;
use crate::texture::TextureParams;
use anyhow::Result;
use glam::DVec3;
use std::f64::consts::{FRAC_1_PI, FRAC_PI_2, PI};
use std::sync::Arc;

/// The largest accepted Phong exponent.
pub const MAX_EXPONENT: f64 = 1e7;

/// The smallest probability of sampling the specular lobe when there is a diffuse term.
pub const MIN_SPECULAR_PROBABILITY: f64 = 0.1;

/// The colors of the model at one surface point, and the mixture probability derived from them.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Colors {
    /// Specular reflectance at normal incidence (Schlick's R0).
    pub rs: Rgb,
    /// Diffuse reflectance.
    pub rd: Rgb,
    /// Probability of sampling the specular lobe (see the module docs).
    pub p_spec: f64,
}

impl Colors {
    /// The colors `rs`, `rd` with their mixture probability.
    pub fn new(rs: Rgb, rd: Rgb) -> Colors {
        let s = (rs.x as f64 + rs.y as f64 + rs.z as f64) / 3.0;
        let d = (rd.x as f64 + rd.y as f64 + rd.z as f64) / 3.0 * (1.0 - s);
        let p_spec = if d > 0.0 {
            (s / (s + d)).clamp(MIN_SPECULAR_PROBABILITY, 1.0)
        } else {
            1.0
        };
        Colors { rs, rd, p_spec }
    }
}

/// The Ashikhmin–Shirley BRDF.
#[derive(Clone, Debug)]
pub struct PhongAniso {
    /// Exponent along the tangent (local x).
    pub nu: f64,
    /// Exponent along the binormal (local y).
    pub nv: f64,
    /// Specular reflectance (Schlick's R0).
    rs: Texture,
    /// Diffuse reflectance.
    rd: Texture,
    /// The colors when neither is mapped.
    constant: Option<Colors>,
    /// √((nu+1)(nv+1)), the lobe normalization.
    norm: f64,
}

/// The registered plugin and its parameters.
pub const ENTRY: Entry<BrdfRef> = Entry {
    name: "phong_aniso",
    doc: "Ashikhmin–Shirley anisotropic Phong: Schlick-Fresnel specular lobe over a diffuse base",
    params: &[
        Param::number(
            "nu",
            Range::closed(0.0, MAX_EXPONENT),
            100.0,
            "Phong exponent along the tangent (larger is sharper)",
        ),
        Param::number(
            "nv",
            Range::closed(0.0, MAX_EXPONENT),
            100.0,
            "Phong exponent along the binormal",
        ),
        Param::reflectance(
            "rs",
            &[0.05, 0.05, 0.05],
            "specular reflectance at normal incidence (Schlick's R0)",
        ),
        Param::reflectance("rd", &[0.5, 0.5, 0.5], "diffuse reflectance"),
    ],
    example: r#"{ type = "phong_aniso", nu = 400, nv = 12, rs = 0.3, rd = {0.5, 0.1, 0.1} }"#,
    source: file!(),
    build,
};

/// Builds a [`PhongAniso`] from its parameters.
pub fn build(p: &mut Params) -> Result<BrdfRef> {
    let nu = p.number("nu")?;
    let nv = p.number("nv")?;
    let rs = p.texture("rs")?;
    let rd = p.texture("rd")?;
    Ok(Arc::new(PhongAniso::new(nu, nv, rs, rd)))
}

impl PhongAniso {
    /// The model with exponents `nu`, `nv` (clamped to [0, [`MAX_EXPONENT`]]) and colors
    /// `rs`, `rd` (clamped to [0, 1]).
    pub fn new(nu: f64, nv: f64, rs: impl Into<Texture>, rd: impl Into<Texture>) -> PhongAniso {
        let clamp = |x: f64| {
            if x.is_nan() {
                100.0
            } else {
                x.clamp(0.0, MAX_EXPONENT)
            }
        };
        let (nu, nv) = (clamp(nu), clamp(nv));
        let (rs, rd) = (rs.into(), rd.into());
        let constant = match (rs.constant(), rd.constant()) {
            (Some(s), Some(d)) => Some(Colors::new(unit(s), unit(d))),
            _ => None,
        };
        PhongAniso {
            nu,
            nv,
            rs,
            rd,
            constant,
            norm: ((nu + 1.0) * (nv + 1.0)).sqrt(),
        }
    }

    /// The colors (and the mixture probability) at the surface point `uv`.
    #[inline]
    pub fn colors(&self, uv: Vec2) -> Colors {
        match self.constant {
            Some(c) => c,
            None => Colors::new(unit(self.rs.at(uv)), unit(self.rd.at(uv))),
        }
    }

    /// (n·h)^e for the unit half vector `h` (0 at or below the horizon).
    pub fn lobe(&self, h: DVec3) -> f64 {
        if !(h.z > 0.0) {
            return 0.0;
        }
        let (x2, y2) = (h.x * h.x, h.y * h.y);
        let s2 = x2 + y2;
        if !(s2 > 0.0) {
            return 1.0;
        }
        // ln(n·h), accurate near the peak where n·h is within rounding of 1.
        let ln_cos = if s2 < 0.5 {
            0.5 * (-s2).ln_1p()
        } else {
            h.z.ln()
        };
        let e =
            ((self.nu * x2 + self.nv * y2) / s2).clamp(self.nu.min(self.nv), self.nu.max(self.nv));
        let v = (e * ln_cos).exp();
        if v.is_finite() {
            v.min(1.0)
        } else {
            0.0
        }
    }

    /// The density p_h(h) = √((nu+1)(nv+1))/(2π) · (n·h)^e of sampled half vectors.
    pub fn half_vector_pdf(&self, h: DVec3) -> f64 {
        self.norm / (2.0 * PI) * self.lobe(h)
    }

    /// Draws a half vector from [`PhongAniso::half_vector_pdf`] for a uniform point of [0, 1)².
    pub fn sample_half_vector(&self, u0: f64, u1: f64) -> DVec3 {
        let q = (u0 * 4.0).floor().clamp(0.0, 3.0);
        let xi = (u0 * 4.0 - q).clamp(0.0, 1.0);
        // First-quadrant azimuth, mirrored so the map stays continuous across quadrants.
        let first = |t: f64| {
            let ratio = ((self.nu + 1.0) / (self.nv + 1.0)).sqrt();
            (ratio * (FRAC_PI_2 * t).tan()).atan()
        };
        let phi = match q as u32 {
            0 => first(xi),
            1 => PI - first(1.0 - xi),
            2 => PI + first(xi),
            _ => 2.0 * PI - first(1.0 - xi),
        };
        let (sin_phi, cos_phi) = phi.sin_cos();
        let e = self.nu * cos_phi * cos_phi + self.nv * sin_phi * sin_phi;
        // cos θ = u1^{1/(e+1)} = exp(a); sin θ from −expm1(2a) keeps the sharp lobes' width.
        let a = if u1 > 0.0 {
            u1.ln() / (e + 1.0)
        } else {
            f64::NEG_INFINITY
        };
        let cos_theta = a.exp();
        let sin_theta = (-(2.0 * a).exp_m1()).clamp(0.0, 1.0).sqrt();
        DVec3::new(sin_theta * cos_phi, sin_theta * sin_phi, cos_theta)
    }

    /// f (without the cosine) and the density of the specular branch, for unit directions
    /// above the horizon.
    fn parts(&self, wi: DVec3, wo: DVec3, c: &Colors) -> (DVec3, f64) {
        let rs = c.rs.as_dvec3();
        let rd = c.rd.as_dvec3();
        // Diffuse.
        let g = |z: f64| 1.0 - (1.0 - 0.5 * z).powi(5);
        let diffuse = rd * (DVec3::ONE - rs) * (28.0 / (23.0 * PI) * g(wi.z) * g(wo.z));
        // Specular.
        let Some(h) = (wi + wo).try_normalize() else {
            return (diffuse, 0.0);
        };
        let kh = 0.5 * (wi.dot(h) + wo.dot(h));
        if !(kh > 0.0) {
            return (diffuse, 0.0);
        }
        let lobe = self.lobe(h);
        let s = self.norm / (8.0 * PI) * lobe / (kh * wi.z.max(wo.z));
        let schlick = (1.0 - kh).clamp(0.0, 1.0).powi(5);
        let fresnel = rs + (DVec3::ONE - rs) * schlick;
        let spec_pdf = self.norm / (2.0 * PI) * lobe / (4.0 * kh);
        let f = diffuse + fresnel * s;
        (f, spec_pdf)
    }

    /// f in f64 and the mixture density, both 0 unless both directions are above the horizon.
    fn eval_pdf(&self, wi: DVec3, wo: DVec3, uv: Vec2) -> (DVec3, f64) {
        let (Some(wi), Some(wo)) = (unit_up(wi), unit_up(wo)) else {
            return (DVec3::ZERO, 0.0);
        };
        let c = self.colors(uv);
        let (f, spec_pdf) = self.parts(wi, wo, &c);
        let pdf = c.p_spec * spec_pdf + (1.0 - c.p_spec) * wo.z * FRAC_1_PI;
        let f = if f.is_finite() {
            f.max(DVec3::ZERO)
        } else {
            DVec3::ZERO
        };
        (f, if pdf.is_finite() { pdf.max(0.0) } else { 0.0 })
    }
}

/// `c` clamped to [0, 1], with anything non-finite as black.
fn unit(c: Rgb) -> Rgb {
    let c = c.clamp(Rgb::ZERO, Rgb::ONE);
    if c.is_finite() {
        c
    } else {
        Rgb::ZERO
    }
}

/// `w` normalized, if it is finite and strictly above the horizon.
fn unit_up(w: DVec3) -> Option<DVec3> {
    let w = w.try_normalize()?;
    (w.z > 0.0).then_some(w)
}

/// An f64 color as f32, clamped to the f32 range.
fn to_rgb(c: DVec3) -> Rgb {
    c.min(DVec3::splat(f32::MAX as f64)).as_vec3()
}

impl Brdf for PhongAniso {
    fn eval(&self, wi: Vec3, wo: Vec3, uv: Vec2) -> Rgb {
        to_rgb(self.eval_pdf(wi.as_dvec3(), wo.as_dvec3(), uv).0)
    }

    fn pdf(&self, wi: Vec3, wo: Vec3, uv: Vec2) -> f32 {
        let p = self.eval_pdf(wi.as_dvec3(), wo.as_dvec3(), uv).1;
        p.min(f32::MAX as f64) as f32
    }

    fn sample(&self, wi: Vec3, u: Vec2, uv: Vec2) -> Option<BrdfSample> {
        let wi64 = unit_up(wi.as_dvec3())?;
        let p_spec = self.colors(uv).p_spec;
        // Below 1 in f32 and f64 alike.
        let below_one = |x: f64| x.clamp(0.0, 1.0 - f64::EPSILON);
        let u0 = u.x as f64;
        let wo = if u0 < p_spec {
            let h = self.sample_half_vector(below_one(u0 / p_spec), u.y as f64);
            let wo = 2.0 * wi64.dot(h) * h - wi64;
            if !(wo.z > 0.0) {
                return None;
            }
            wo.as_vec3().try_normalize()?
        } else {
            let ux = below_one((u0 - p_spec) / (1.0 - p_spec)) as f32;
            cosine_hemisphere(Vec2::new(ux.min(1.0 - f32::EPSILON / 2.0), u.y))
        };
        if !(wo.z > 0.0) {
            return None;
        }
        let (f, pdf) = self.eval_pdf(wi64, wo.as_dvec3(), uv);
        let pdf32 = pdf.min(f32::MAX as f64) as f32;
        if !(pdf32 > 0.0) {
            return None;
        }
        let weight = to_rgb(f * (wo.z as f64 / pdf));
        Some(BrdfSample {
            wo,
            weight,
            pdf: pdf32,
        })
    }

    fn needs_frame(&self) -> bool {
        self.nu != self.nv
    }

    fn needs_uv(&self) -> bool {
        self.constant.is_none()
    }

    fn albedo(&self, uv: Vec2) -> Rgb {
        let c = self.colors(uv);
        (c.rs + c.rd * (Rgb::ONE - c.rs) * (31.0 / 32.0)).min(Rgb::ONE)
    }
}
