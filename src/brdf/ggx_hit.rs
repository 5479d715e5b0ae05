//! The GGX `microfacet` conductor bound to one vertex ([`GgxHit`]), in f32: what depends only on
//! `wi` (Smith's Λ(wi), the reflectance at the vertex) is computed once, and eval and pdf share
//! the half vector and D(h). The f64 model in [`super::microfacet`] stays the reference (the
//! χ² tests, `lustre brdf`); `tests/it/stress_brdf.rs` checks this form against it.

use super::microfacet::{Distribution, Microfacet, Shadowing};
use super::BrdfSample;
use crate::math::{Rgb, Vec2, Vec3, PI};

/// A GGX conductor at one vertex.
#[derive(Clone, Copy, Debug)]
pub struct GgxHit {
    wi: Vec3,
    /// The reflectance at the vertex.
    refl: Rgb,
    au: f32,
    av: f32,
    /// 1/αu², 1/αv².
    inv_au2: f32,
    inv_av2: f32,
    correlated: bool,
    /// Λ(wi); the vertex reflects nothing when `wi` is at or below the horizon (`up` false).
    lambda_i: f32,
    up: bool,
}

impl GgxHit {
    /// `m` (a GGX model) at a vertex seen from `wi` with reflectance `refl`; `None` for Beckmann.
    pub fn new(m: &Microfacet, wi: Vec3, refl: Rgb) -> Option<GgxHit> {
        if m.distribution != Distribution::Ggx {
            return None;
        }
        let (au, av) = (m.alpha_u as f32, m.alpha_v as f32);
        let mut h = GgxHit {
            wi,
            refl,
            au,
            av,
            inv_au2: 1.0 / (au * au),
            inv_av2: 1.0 / (av * av),
            correlated: m.shadowing == Shadowing::Correlated,
            lambda_i: 0.0,
            up: false,
        };
        h.lambda_i = h.lambda(wi);
        h.up = wi.z > 0.0 && wi.is_finite() && h.lambda_i.is_finite();
        Some(h)
    }

    /// D(m) per unit solid angle (0 below the horizon).
    #[inline]
    fn d(&self, m: Vec3) -> f32 {
        if !(m.z > 0.0) {
            return 0.0;
        }
        // s ≥ |m|² = 1 for α ≤ 1, so s² and the product stay far inside f32.
        let s = m.x * m.x * self.inv_au2 + m.y * m.y * self.inv_av2 + m.z * m.z;
        let d = 1.0 / (PI * self.au * self.av * s * s);
        if d.is_finite() {
            d
        } else {
            0.0
        }
    }

    /// Smith's Λ(w) (∞ at or below the horizon).
    #[inline]
    fn lambda(&self, w: Vec3) -> f32 {
        if !(w.z > 0.0) {
            return f32::INFINITY;
        }
        let t2 = (self.au * self.au * w.x * w.x + self.av * self.av * w.y * w.y) / (w.z * w.z);
        if !(t2 < 1e30) {
            return f32::INFINITY;
        }
        // (√(1 + t²) − 1)/2 without cancellation.
        (t2 / (2.0 * ((1.0 + t2).sqrt() + 1.0))).max(0.0)
    }

    /// G2(wi, wo) and G2/G1(wi) from Λ(wo).
    #[inline]
    fn shadowing(&self, lambda_o: f32) -> (f32, f32) {
        let (li, lo) = (self.lambda_i, lambda_o);
        if !lo.is_finite() {
            return (0.0, 0.0);
        }
        if self.correlated {
            let g2 = 1.0 / (1.0 + li + lo);
            (g2, g2 * (1.0 + li))
        } else {
            let go = 1.0 / (1.0 + lo);
            (go / (1.0 + li), go)
        }
    }

    /// f(wi, wo) without the cosine, and the density of sampling `wo`.
    #[inline]
    pub fn eval_pdf(&self, wo: Vec3) -> (Rgb, f32) {
        if !(self.up && wo.z > 0.0) {
            return (Rgb::ZERO, 0.0);
        }
        let Some(h) = (self.wi + wo).try_normalize() else {
            return (Rgb::ZERO, 0.0);
        };
        let d = self.d(h);
        let (g2, _) = self.shadowing(self.lambda(wo));
        let f = d * g2 / (4.0 * self.wi.z * wo.z);
        let pdf = d / ((1.0 + self.lambda_i) * 4.0 * self.wi.z);
        (scaled(self.refl, f), finite_or_zero(pdf))
    }

    /// The density of sampling `wo`.
    #[inline]
    pub fn pdf(&self, wo: Vec3) -> f32 {
        if !(self.up && wo.z > 0.0) {
            return 0.0;
        }
        let Some(h) = (self.wi + wo).try_normalize() else {
            return 0.0;
        };
        finite_or_zero(self.d(h) / ((1.0 + self.lambda_i) * 4.0 * self.wi.z))
    }

    /// Samples `wo` by the visible normals (Heitz 2018), as [`Microfacet`] does.
    pub fn sample(&self, u: Vec2) -> Option<BrdfSample> {
        if !self.up {
            return None;
        }
        let (au, av, wi) = (self.au, self.av, self.wi);
        let v = Vec3::new(au * wi.x, av * wi.y, wi.z).normalize();
        let len2 = v.x * v.x + v.y * v.y;
        let t1 = if len2 > 0.0 {
            Vec3::new(-v.y, v.x, 0.0) / len2.sqrt()
        } else {
            Vec3::X
        };
        let t2 = v.cross(t1);
        let r = u.x.sqrt();
        let (sin, cos) = (2.0 * PI * u.y).sin_cos();
        let p1 = r * cos;
        let s = 0.5 * (1.0 + v.z);
        let p2 = (1.0 - s) * (1.0 - p1 * p1).max(0.0).sqrt() + s * (r * sin);
        let pz = (1.0 - p1 * p1 - p2 * p2).max(0.0).sqrt();
        let n = p1 * t1 + p2 * t2 + pz * v;
        let m = Vec3::new(au * n.x, av * n.y, n.z.max(0.0))
            .try_normalize()
            .unwrap_or(Vec3::Z);
        let wo = (2.0 * wi.dot(m) * m - wi).try_normalize()?;
        if !(wo.z > 0.0) {
            return None;
        }
        let pdf = self.pdf(wo);
        if !(pdf > 0.0) {
            return None;
        }
        let (_, weight) = self.shadowing(self.lambda(wo));
        Some(BrdfSample {
            wo,
            weight: scaled(self.refl, weight),
            pdf,
        })
    }
}

/// `x` when finite, else 0 (the f32 range is the limit).
#[inline]
fn finite_or_zero(x: f32) -> f32 {
    if x.is_finite() && x > 0.0 {
        x
    } else {
        0.0
    }
}

/// `c · s` for a finite positive `s`, else black.
#[inline]
fn scaled(c: Rgb, s: f32) -> Rgb {
    if s.is_finite() && s > 0.0 {
        c * s
    } else {
        Rgb::ZERO
    }
}
