//! `stripes`: two colors on alternating stripes — the color half of the paper's Fig. 5. Same
//! stripes as the `stripes` frame map, so color and frame patterns line up.
//!
//! Parameters:
//! - `count` (number > 0, default 8): stripes per unit of the parameter.
//! - `direction` (string, default `"u"`): `"u"` — stripes alternate along u; `"v"` — along v.
//! - `a` (color, default `{0.8, 0.8, 0.8}`): the color of even stripes.
//! - `b` (color, default `{0.1, 0.1, 0.1}`): the color of odd stripes.

use super::{ColorMap, ColorMapRef};
use crate::math::{Rgb, Vec2};
use crate::plugin::{Default, Entry, Param, Range, Type};
use crate::scene::params::Params;
use anyhow::Result;
use std::sync::Arc;

/// Two colors on alternating stripes.
pub struct Stripes {
    count: f32,
    along_v: bool,
    colors: [Rgb; 2],
}

/// The registered plugin and its parameters.
pub const ENTRY: Entry<ColorMapRef> = Entry {
    name: "stripes",
    doc: "two colors on alternating stripes along u or v",
    params: &[
        Param::number(
            "count",
            Range::POSITIVE,
            8.0,
            "stripes per unit of the parameter",
        ),
        Param::choice(
            "direction",
            &["u", "v"],
            "the parameter the stripes alternate along",
        ),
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
    let count = p.number("count")? as f32;
    let along_v = p.choice("direction")? == "v";
    let colors = [p.color("a")?, p.color("b")?];
    Ok(Arc::new(Stripes {
        count,
        along_v,
        colors,
    }))
}

impl ColorMap for Stripes {
    fn eval(&self, uv: Vec2) -> Rgb {
        let x = if self.along_v { uv.y } else { uv.x } * self.count;
        if !x.is_finite() {
            return self.colors[0];
        }
        self.colors[(x.floor() as i64).rem_euclid(2) as usize]
    }

    fn max_value(&self) -> Option<Rgb> {
        Some(self.colors[0].max(self.colors[1]))
    }
}
