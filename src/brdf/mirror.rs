//! `mirror`: a smooth perfect conductor (Fresnel reflectance 1, the paper's η → ∞), a delta BRDF.
//!
//! Parameters:
//! - `reflectance` (color or color map, default `{1, 1, 1}`): scale on the reflected radiance,
//!   each channel in [0, 1].

use super::{Brdf, BrdfRef, BrdfSample};
use crate::math::{Rgb, Vec2, Vec3};
use crate::params::Params;
use crate::params::{Entry, Param};
use crate::texture::Texture;
use crate::texture::TextureParams;
use anyhow::Result;
use std::sync::Arc;

/// The perfect specular reflector.
pub struct Mirror {
    /// Reflectance scale.
    pub reflectance: Texture,
}

/// The registered plugin and its parameters.
pub const ENTRY: Entry<BrdfRef> = Entry {
    name: "mirror",
    doc: "smooth perfect conductor (a delta BRDF)",
    params: &[Param::reflectance(
        "reflectance",
        &[1.0, 1.0, 1.0],
        "scale on the reflected radiance",
    )],
    example: r#"{ type = "mirror", reflectance = 0.9 }"#,
    source: file!(),
    build,
};

/// Builds a [`Mirror`] from its parameters.
pub fn build(p: &mut Params) -> Result<BrdfRef> {
    let reflectance = p.texture("reflectance")?;
    Ok(Arc::new(Mirror { reflectance }))
}

impl Brdf for Mirror {
    fn eval(&self, _wi: Vec3, _wo: Vec3, _uv: Vec2) -> Rgb {
        Rgb::ZERO
    }

    fn pdf(&self, _wi: Vec3, _wo: Vec3, _uv: Vec2) -> f32 {
        0.0
    }

    fn sample(&self, wi: Vec3, _u: Vec2, uv: Vec2) -> Option<BrdfSample> {
        if wi.z <= 0.0 {
            return None;
        }
        let wo = Vec3::new(-wi.x, -wi.y, wi.z);
        Some(BrdfSample {
            wo,
            weight: self.reflectance.at(uv),
            pdf: f32::INFINITY,
        })
    }

    fn is_delta(&self) -> bool {
        true
    }

    fn needs_uv(&self) -> bool {
        !self.reflectance.is_constant()
    }

    fn albedo(&self, uv: Vec2) -> Rgb {
        self.reflectance.at(uv)
    }
}
