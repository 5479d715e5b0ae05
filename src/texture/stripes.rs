//! `stripes`: two colors on alternating stripes — the color half of the paper's Fig. 5. Same
//! stripes as the `stripes` frame map, so color and frame patterns line up.
//!
//! Parameters:
//! - `count` (number > 0, default 8): stripes per unit of the parameter.
//! - `direction` (string, default `"u"`): `"u"` — stripes alternate along u; `"v"` — along v.
//! - `a` (color, default `{0.8, 0.8, 0.8}`): the color of even stripes.
//! - `b` (color, default `{0.1, 0.1, 0.1}`): the color of odd stripes.

use super::footprint::{box_square_wave, Footprint};
use super::pattern::{Pattern, COUNT, DIRECTION};
use super::{ColorMap, ColorMapRef};
use crate::math::{Rgb, Vec2};
use crate::params::Params;
use crate::params::{Default, Entry, Param, Range, Type};
use anyhow::Result;
use std::sync::Arc;

/// Two colors on alternating stripes.
pub struct Stripes {
    pattern: Pattern,
    colors: [Rgb; 2],
}

/// The registered plugin and its parameters.
pub const ENTRY: Entry<ColorMapRef> = Entry {
    name: "stripes",
    doc: "two colors on alternating stripes along u or v",
    params: &[
        COUNT,
        DIRECTION,
        Param::new(
            "a",
            Type::Color(Range::NON_NEGATIVE),
            Default::Numbers(&[0.8, 0.8, 0.8]),
            "the color of even stripes",
        ),
        Param::new(
            "b",
            Type::Color(Range::NON_NEGATIVE),
            Default::Numbers(&[0.1, 0.1, 0.1]),
            "the color of odd stripes",
        ),
    ],
    example: r#"{ type = "stripes", count = 12, direction = "v", a = {0.6, 0.1, 0.1}, b = 0.9 }"#,
    source: file!(),
    build,
};

/// Builds a [`Stripes`] from its parameters.
pub fn build(p: &mut Params) -> Result<ColorMapRef> {
    let pattern = Pattern::read(p)?;
    let colors = [p.color("a")?, p.color("b")?];
    Ok(Arc::new(Stripes { pattern, colors }))
}

impl ColorMap for Stripes {
    fn eval(&self, uv: Vec2) -> Rgb {
        let x = self.pattern.position(uv);
        if !x.is_finite() {
            return self.colors[0];
        }
        self.colors[Pattern::stripe_at(x)]
    }

    /// The exact box filter across the stripes (they are constant along them).
    fn eval_filtered(&self, uv: Vec2, fp: &Footprint) -> Rgb {
        if fp.is_point() {
            return self.eval(uv);
        }
        let s = box_square_wave(self.pattern.position(uv), self.pattern.half_width(fp));
        let [a, b] = self.colors;
        (a + b) * 0.5 + (a - b) * (0.5 * s)
    }

    fn max_value(&self) -> Option<Rgb> {
        Some(self.colors[0].max(self.colors[1]))
    }
}
