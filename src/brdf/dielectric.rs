//! `dielectric`: a smooth interface between two dielectrics (glass, water), a delta BSDF that
//! reflects or refracts, chosen in proportion to the exact unpolarized Fresnel reflectance.
//!
//! Parameters (named as Mitsuba 3's `dielectric`):
//! - `int_ior` (number in [0.2, 10], default 1.5): index of refraction of the interior, the side
//!   the shape's geometric normal points away from. `ior` (the design notes' name) is accepted as
//!   another name for it; give one of the two.
//! - `ext_ior` (number in [0.2, 10], default 1): index of refraction of the exterior, the side
//!   the geometric normal points to.
//! - `specular_reflectance` (color or color map, default `{1, 1, 1}`): scale on the reflected
//!   radiance (1 is physical).
//! - `specular_transmittance` (color or color map, default `{1, 1, 1}`): scale on the
//!   transmitted radiance (1 is physical).
//!
//! The model (local shading frame, z = the front shading normal, see [`super`]): with η the
//! index on the far side of the interface over the index on `wi`'s side and F the Fresnel
//! reflectance at cos θi = |wi.z|, `sample` returns the mirror direction with probability F
//! (weight `specular_reflectance`) and the refracted one with probability 1 − F (weight
//! `specular_transmittance` / η², the radiance scaling across the interface: radiance / n² is
//! what is conserved along a ray). Beyond the critical angle F = 1 (total internal reflection).
//! A renderer that does not track polarization must give exactly these weights, so a slab of two
//! parallel interfaces transmits (1 − F)/(1 + F) and reflects 2F/(1 + F) at normal incidence.

use super::{Brdf, BrdfRef, BrdfSample};
use crate::math::{Rgb, Vec2, Vec3};
use crate::params::{Entry, Param, Params, Range, Type};
use crate::texture::{Texture, TextureParams};
use anyhow::Result;
use glam::DVec3;
use std::sync::Arc;

/// The accepted indices of refraction.
pub const IOR: Range = Range::closed(0.2, 10.0);

/// `int_ior`, shared with `rough_dielectric`.
pub const INT_IOR: Param = Param::number(
    "int_ior",
    IOR,
    1.5,
    "index of refraction of the interior (behind the geometric normal)",
);
/// `ior`, another name for `int_ior`.
pub const IOR_ALIAS: Param = Param::optional(
    "ior",
    Type::Number(IOR),
    "another name for int_ior (give one of the two)",
);
/// `ext_ior`.
pub const EXT_IOR: Param = Param::number(
    "ext_ior",
    IOR,
    1.0,
    "index of refraction of the exterior (the side the geometric normal points to)",
);
/// `specular_reflectance`.
pub const SPECULAR_REFLECTANCE: Param = Param::reflectance(
    "specular_reflectance",
    &[1.0, 1.0, 1.0],
    "scale on the reflected radiance (1 is physical)",
);
/// `specular_transmittance`.
pub const SPECULAR_TRANSMITTANCE: Param = Param::reflectance(
    "specular_transmittance",
    &[1.0, 1.0, 1.0],
    "scale on the transmitted radiance (1 is physical)",
);

/// The smooth dielectric interface.
#[derive(Clone, Debug)]
pub struct Dielectric {
    /// Interior index over exterior index.
    pub eta: f64,
    /// Scale on the reflected radiance.
    pub reflectance: Texture,
    /// Scale on the transmitted radiance.
    pub transmittance: Texture,
}

/// The registered plugin and its parameters.
pub const ENTRY: Entry<BrdfRef> = Entry {
    name: "dielectric",
    doc: "smooth dielectric interface (glass): Fresnel reflection and refraction, a delta BSDF",
    params: &[
        INT_IOR,
        IOR_ALIAS,
        EXT_IOR,
        SPECULAR_REFLECTANCE,
        SPECULAR_TRANSMITTANCE,
    ],
    example: r#"{ type = "dielectric", int_ior = 1.5 }"#,
    source: file!(),
    build,
};

/// Builds a [`Dielectric`] from its parameters.
pub fn build(p: &mut Params) -> Result<BrdfRef> {
    let (eta, reflectance, transmittance) = read_interface(p)?;
    Ok(Arc::new(Dielectric {
        eta,
        reflectance,
        transmittance,
    }))
}

/// Reads the interface parameters ([`INT_IOR`] or [`IOR_ALIAS`], [`EXT_IOR`] and the scales): (int_ior / ext_ior, reflectance, transmittance).
pub fn read_interface(p: &mut Params) -> Result<(f64, Texture, Texture)> {
    let int_ior = if p.has("ior") {
        let v = p.number_opt("ior")?.unwrap_or(1.5);
        if p.has("int_ior") {
            return Err(p.error_at("ior", "give either ior or int_ior, not both"));
        }
        v
    } else {
        p.number("int_ior")?
    };
    let ext_ior = p.number("ext_ior")?;
    let reflectance = p.texture("specular_reflectance")?;
    let transmittance = p.texture("specular_transmittance")?;
    Ok((int_ior / ext_ior, reflectance, transmittance))
}

/// The unpolarized Fresnel reflectance of a dielectric interface for light arriving at cosine
/// `cos_i` ≥ 0 (to the interface's normal, on the incident side) with `eta` = n_t / n_i, and the
/// cosine of the refracted direction (0 under total internal reflection, where F = 1):
/// F = (r_s² + r_p²)/2 with r_s = (cos_i − η cos_t)/(cos_i + η cos_t) and
/// r_p = (η cos_i − cos_t)/(η cos_i + cos_t).
pub fn fresnel(cos_i: f64, eta: f64) -> (f64, f64) {
    let c = if cos_i.is_nan() {
        0.0
    } else {
        cos_i.clamp(0.0, 1.0)
    };
    let sin2_t = (1.0 - c * c) / (eta * eta);
    if !(sin2_t < 1.0) {
        return (1.0, 0.0);
    }
    let cos_t = (1.0 - sin2_t).sqrt();
    let rs = (c - eta * cos_t) / (c + eta * cos_t);
    let rp = (eta * c - cos_t) / (eta * c + cos_t);
    let f = 0.5 * (rs * rs + rp * rp);
    if f.is_finite() {
        (f.clamp(0.0, 1.0), cos_t)
    } else {
        (1.0, 0.0)
    }
}

/// The unpolarized Fresnel reflectance of a refraction from both cosines (`cos_i` on the
/// incident side, `cos_t` on the transmitted side, both ≥ 0, `eta` = n_t / n_i): the same
/// formula as [`fresnel`] without recomputing `cos_t` from Snell's law, so exchanging the two
/// sides (`cos_t`, `cos_i`, 1/η) gives the same value to rounding, even near the critical angle
/// where `cos_t` from Snell's law loses its precision.
pub fn fresnel_refracted(cos_i: f64, cos_t: f64, eta: f64) -> f64 {
    let rs = (cos_i - eta * cos_t) / (cos_i + eta * cos_t);
    let rp = (eta * cos_i - cos_t) / (eta * cos_i + cos_t);
    let f = 0.5 * (rs * rs + rp * rp);
    if f.is_finite() {
        f.clamp(0.0, 1.0)
    } else {
        1.0
    }
}

/// `w` mirrored through the surface plane (z → −z).
#[inline]
pub fn flip_z(w: DVec3) -> DVec3 {
    DVec3::new(w.x, w.y, -w.z)
}

/// The relative index η = n(far side) / n(`wi`'s side) for an interface of interior/exterior
/// ratio `eta`, seen from `wi_z` (> 0: outside).
#[inline]
pub fn relative_eta(eta: f64, wi_z: f64) -> f64 {
    if wi_z > 0.0 {
        eta
    } else {
        1.0 / eta
    }
}

/// `c` scaled by a finite non-negative f64, clamped to the f32 range (0 for NaN or ≤ 0).
pub fn scaled(c: Rgb, s: f64) -> Rgb {
    if s.is_finite() && s > 0.0 {
        c * (s.min(f32::MAX as f64) as f32)
    } else {
        Rgb::ZERO
    }
}

impl Brdf for Dielectric {
    fn eval(&self, _wi: Vec3, _wo: Vec3, _uv: Vec2) -> Rgb {
        Rgb::ZERO
    }

    fn pdf(&self, _wi: Vec3, _wo: Vec3, _uv: Vec2) -> f32 {
        0.0
    }

    fn sample(&self, wi: Vec3, u: Vec2, uv: Vec2) -> Option<BrdfSample> {
        let w = wi.as_dvec3();
        if !(w.z != 0.0 && w.is_finite()) {
            return None;
        }
        let eta = relative_eta(self.eta, w.z);
        let (f, cos_t) = fresnel(w.z.abs(), eta);
        if (u.x as f64) < f {
            return Some(BrdfSample {
                wo: Vec3::new(-wi.x, -wi.y, wi.z),
                weight: self.reflectance.at(uv),
                pdf: f32::INFINITY,
            });
        }
        // Refraction: the tangential part shrinks by 1/η, the normal part changes side.
        let t = DVec3::new(-w.x / eta, -w.y / eta, -cos_t.copysign(w.z));
        let wo = t.as_vec3().try_normalize()?;
        if !(wo.z * wi.z < 0.0) {
            return None; // grazing: the refracted direction rounds onto the plane
        }
        Some(BrdfSample {
            wo,
            weight: scaled(self.transmittance.at(uv), 1.0 / (eta * eta)),
            pdf: f32::INFINITY,
        })
    }

    fn transmits(&self) -> bool {
        true
    }

    fn is_delta(&self) -> bool {
        true
    }

    fn needs_uv(&self) -> bool {
        !(self.reflectance.is_constant() && self.transmittance.is_constant())
    }

    fn albedo(&self, uv: Vec2) -> Rgb {
        let (f, _) = fresnel(1.0, self.eta);
        self.reflectance.at(uv) * f as f32 + self.transmittance.at(uv) * (1.0 - f) as f32
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fresnel_matches_closed_forms() {
        // Normal incidence: ((η − 1)/(η + 1))², the same from either side.
        for eta in [1.5f64, 1.0 / 1.5, 1.33, 2.4] {
            let want = ((eta - 1.0) / (eta + 1.0)).powi(2);
            assert!((fresnel(1.0, eta).0 - want).abs() < 1e-15, "{eta}");
        }
        // Brewster's angle: r_p = 0, so F = r_s²/2 with cos_t = sin θB.
        let eta = 1.5f64;
        let tb = eta.atan();
        let (f, ct) = fresnel(tb.cos(), eta);
        assert!((ct - tb.sin()).abs() < 1e-12);
        let rs = (tb.cos() - eta * ct) / (tb.cos() + eta * ct);
        assert!((f - 0.5 * rs * rs).abs() < 1e-14, "{f}");
        // 45° into glass: the textbook value 0.0502 (unpolarized).
        let (f45, _) = fresnel(std::f64::consts::FRAC_1_SQRT_2, 1.5);
        assert!((f45 - 0.050_22).abs() < 1e-4, "{f45}");
        // Grazing: 1. Beyond the critical angle from inside: total internal reflection.
        assert!((fresnel(0.0, 1.5).0 - 1.0).abs() < 1e-12);
        let crit = (1.0f64 / 1.5).asin();
        assert_eq!(fresnel((crit + 1e-6).cos(), 1.0 / 1.5).0, 1.0);
        assert!(fresnel((crit - 1e-3).cos(), 1.0 / 1.5).0 < 1.0);
        // Reciprocity of the interface: F(θi, η) = F(θt, 1/η).
        for ci in [0.1, 0.4, 0.8, 0.99] {
            let (f, ct) = fresnel(ci, 1.5);
            let (g, back) = fresnel(ct, 1.0 / 1.5);
            assert!((f - g).abs() < 1e-12 && (back - ci).abs() < 1e-12);
        }
    }
}
