//! `lambert`: the ideal diffuse reflector, f = reflectance / π, cosine-weighted sampling.
//!
//! Parameters:
//! - `reflectance` (color or color map, default `{0.5, 0.5, 0.5}`): diffuse albedo, each channel
//!   in [0, 1].

use super::hit::HitBrdf;
use super::{same_hemisphere_up, Brdf, BrdfRef, BrdfSample};
use crate::math::sampling::{cosine_hemisphere, cosine_hemisphere_pdf};
use crate::math::{Rgb, Vec2, Vec3, INV_PI};
use crate::params::Params;
use crate::params::{Entry, Param};
use crate::texture::Texture;
use crate::texture::TextureParams;
use anyhow::Result;
use std::sync::Arc;

/// The Lambertian BRDF.
pub struct Lambert {
    /// Diffuse albedo.
    pub reflectance: Texture,
}

/// The registered plugin and its parameters.
pub const ENTRY: Entry<BrdfRef> = Entry {
    name: "lambert",
    doc: "ideal diffuse reflector",
    params: &[Param::reflectance(
        "reflectance",
        &[0.5, 0.5, 0.5],
        "diffuse albedo",
    )],
    example: r#"{ type = "lambert", reflectance = {0.6, 0.5, 0.4} }"#,
    source: file!(),
    build,
};

/// Builds a [`Lambert`] from its parameters.
pub fn build(p: &mut Params) -> Result<BrdfRef> {
    let reflectance = p.texture("reflectance")?;
    Ok(Arc::new(Lambert { reflectance }))
}

impl Brdf for Lambert {
    fn is_diffuse(&self) -> bool {
        true
    }
    fn samples_whole_lobe(&self) -> bool {
        true
    }
    fn eval(&self, wi: Vec3, wo: Vec3, uv: Vec2) -> Rgb {
        if same_hemisphere_up(wi, wo) {
            self.reflectance.at(uv) * INV_PI
        } else {
            Rgb::ZERO
        }
    }

    fn pdf(&self, wi: Vec3, wo: Vec3, _uv: Vec2) -> f32 {
        if same_hemisphere_up(wi, wo) {
            cosine_hemisphere_pdf(wo.z)
        } else {
            0.0
        }
    }

    fn sample(&self, wi: Vec3, u: Vec2, uv: Vec2) -> Option<BrdfSample> {
        if wi.z <= 0.0 {
            return None;
        }
        let wo = cosine_hemisphere(u);
        let pdf = cosine_hemisphere_pdf(wo.z);
        (pdf > 0.0).then_some(BrdfSample {
            wo,
            weight: self.reflectance.at(uv),
            pdf,
        })
    }

    fn needs_uv(&self) -> bool {
        !self.reflectance.is_constant()
    }

    fn albedo(&self, uv: Vec2) -> Rgb {
        self.reflectance.at(uv)
    }

    fn bind(&self, wi: Vec3, uv: Vec2) -> Option<HitBrdf<'_>> {
        Some(HitBrdf::Diffuse {
            albedo: self.reflectance.at(uv),
            up: wi.z > 0.0,
        })
    }
}
