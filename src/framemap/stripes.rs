//! `stripes`: the paper's Fig. 5 map — the tangent takes one of two directions on alternating
//! stripes, so a highlight follows the stripes on one set and crosses them on the other.
//!
//! Parameters:
//! - `count` (number > 0, default 8): stripes per unit of the parameter.
//! - `direction` (string, default `"u"`): `"u"` — stripes alternate along u; `"v"` — along v.
//! - `angles` ({a, b}, degrees, default {0, 90}): tangent angle on even and odd stripes.

use super::{rotated_tangent, FrameMap, FrameMapRef};
use crate::math::{Vec2, Vec3};
use crate::plugin::{Default, Entry, Param, Range, Type};
use crate::scene::params::Params;
use anyhow::Result;
use std::sync::Arc;

/// Alternating stripes of two tangent directions.
pub struct Stripes {
    pattern: Pattern,
    tangents: [Vec3; 2],
}

/// `count`, shared with the `stripes` color map so color and frame patterns line up.
pub const COUNT: Param = Param::number(
    "count",
    Range::POSITIVE,
    8.0,
    "stripes per unit of the parameter",
);

/// `direction`, shared with the `stripes` color map.
pub const DIRECTION: Param = Param::choice(
    "direction",
    &["u", "v"],
    "the parameter the stripes alternate along",
);

/// Where a uv falls in a stripe pattern: the `count` and `direction` parameters.
#[derive(Clone, Copy, Debug)]
pub struct Pattern {
    count: f32,
    along_v: bool,
}

impl Pattern {
    /// Reads `count` and `direction`.
    pub fn read(p: &mut Params) -> Result<Pattern> {
        Ok(Pattern {
            count: p.number("count")? as f32,
            along_v: p.choice("direction")? == "v",
        })
    }

    /// The position across the stripes, in stripe widths.
    #[inline]
    pub fn position(&self, uv: Vec2) -> f32 {
        (if self.along_v { uv.y } else { uv.x }) * self.count
    }

    /// Which stripe (0 or 1) the position `x` falls in.
    #[inline]
    pub fn stripe_at(x: f32) -> usize {
        (x.floor() as i64).rem_euclid(2) as usize
    }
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
