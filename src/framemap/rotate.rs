//! `rotate`: turns the tangent about the normal by a constant angle.
//!
//! Parameters:
//! - `angle` (number, degrees, default 0): rotation of the tangent towards the binormal.

use super::{rotated_tangent, FrameMap, FrameMapRef};
use crate::math::{Vec2, Vec3};
use crate::scene::params::Params;
use anyhow::Result;
use std::sync::Arc;

/// A constant rotation of the tangent.
pub struct Rotate {
    tangent: Vec3,
}

/// Builds a [`Rotate`] from its parameters.
pub fn build(p: &mut Params) -> Result<FrameMapRef> {
    let angle = p.number_or("angle", 0.0)? as f32;
    Ok(Arc::new(Rotate {
        tangent: rotated_tangent(angle.to_radians()),
    }))
}

impl FrameMap for Rotate {
    fn eval(&self, _uv: Vec2, _p: Vec3) -> (Vec3, Vec3) {
        (self.tangent, Vec3::Z)
    }
}
