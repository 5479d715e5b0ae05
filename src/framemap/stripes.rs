//! `stripes`: the paper's Fig. 5 map — the tangent takes one of two directions on alternating
//! stripes, so a highlight follows the stripes on one set and crosses them on the other.
//!
//! Parameters:
//! - `count` (number > 0, default 8): stripes per unit of the parameter.
//! - `direction` (string, default `"u"`): `"u"` — stripes alternate along u; `"v"` — along v.
//! - `angles` ({a, b}, degrees, default {0, 90}): tangent angle on even and odd stripes.

use super::{rotated_tangent, FrameMap, FrameMapRef};
use crate::math::{Vec2, Vec3};
use crate::params::Params;
use crate::params::{Default, Entry, Param, Type};
use crate::texture::pattern::{Pattern, COUNT, DIRECTION};
use anyhow::Result;
use std::sync::Arc;

/// Alternating stripes of two tangent directions.
pub struct Stripes {
    pattern: Pattern,
    tangents: [Vec3; 2],
}

/// The registered plugin and its parameters.
pub const ENTRY: Entry<FrameMapRef> = Entry {
    name: "stripes",
    doc: "alternating tangent directions on stripes (the paper's Fig. 5)",
    params: &[
        COUNT,
        DIRECTION,
        Param::new(
            "angles",
            Type::Numbers(2, "{a, b}"),
            Default::Numbers(&[0.0, 90.0]),
            "tangent angle in degrees on even and odd stripes",
        ),
    ],
    example: r#"{ type = "stripes", count = 12, angles = {0, 90} }"#,
    source: file!(),
    build,
};

/// Builds a [`Stripes`] from its parameters.
pub fn build(p: &mut Params) -> Result<FrameMapRef> {
    let pattern = Pattern::read(p)?;
    let angles = p.numbers_or_default("angles")?;
    let tangents = [0, 1].map(|i| rotated_tangent((angles[i] as f32).to_radians()));
    Ok(Arc::new(Stripes { pattern, tangents }))
}

impl Stripes {
    /// Which stripe (0 or 1) the parameter value falls in.
    #[inline]
    pub fn stripe(&self, uv: Vec2) -> usize {
        Pattern::stripe_at(self.pattern.position(uv))
    }
}

impl FrameMap for Stripes {
    fn eval(&self, uv: Vec2, _p: Vec3) -> (Vec3, Vec3) {
        (self.tangents[self.stripe(uv)], Vec3::Z)
    }
}
