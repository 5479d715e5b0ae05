//! The stripe pattern shared by the `stripes` color map and the `stripes` frame map, so colour
//! and frame patterns line up: `count` stripes per unit of the parameter named by `direction`.

use crate::math::Vec2;
use crate::params::{Param, Params, Range};
use anyhow::Result;

/// `count`, shared by the `stripes` color and frame maps.
pub const COUNT: Param = Param::number(
    "count",
    Range::POSITIVE,
    8.0,
    "stripes per unit of the parameter",
);

/// `direction`, shared by the `stripes` color and frame maps.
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

    /// The footprint's half-width across the stripes, in stripe widths.
    #[inline]
    pub fn half_width(&self, fp: &super::footprint::Footprint) -> f32 {
        let h = fp.half_extent();
        (if self.along_v { h.y } else { h.x }) * self.count
    }

    /// Stripe widths per unit of u and of v (zero along the stripes).
    pub fn frequency(&self) -> crate::math::Vec2 {
        if self.along_v {
            crate::math::Vec2::new(0.0, self.count)
        } else {
            crate::math::Vec2::new(self.count, 0.0)
        }
    }

    /// Which stripe (0 or 1) the position `x` falls in.
    #[inline]
    pub fn stripe_at(x: f32) -> usize {
        (x.floor() as i64).rem_euclid(2) as usize
    }
}
