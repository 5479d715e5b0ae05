//! `checker`: a checkerboard of two colors over (u, v).
//!
//! Parameters:
//! - `count` (number > 0 or `{nu, nv}`, default 8): squares per unit of u and of v.
//! - `a` (color, default `{0.8, 0.8, 0.8}`): the color of the square at the origin.
//! - `b` (color, default `{0.2, 0.2, 0.2}`): the other color.

use super::{ColorMap, ColorMapRef};
use crate::math::{Rgb, Vec2};
use crate::params::Params;
use crate::params::{Default, Entry, Param, Range, Type};
use anyhow::Result;
use std::sync::Arc;

/// A two-color checkerboard.
pub struct Checker {
    count: Vec2,
    colors: [Rgb; 2],
}

/// The registered plugin and its parameters.
pub const ENTRY: Entry<ColorMapRef> = Entry {
    name: "checker",
    doc: "a checkerboard of two colors over (u, v)",
    params: &[
        Param::new(
            "count",
            Type::OneOf(&[
                Type::Number(Range::left_open(0.0, 1e9)),
                Type::Numbers(2, "{nu, nv}"),
            ]),
            Default::Number(8.0),
            "squares per unit of u and of v",
        ),
        Param::new(
            "a",
            Type::Color(Range::NON_NEGATIVE),
            Default::Numbers(&[0.8, 0.8, 0.8]),
            "the color of the square at the origin",
        ),
        Param::new(
            "b",
            Type::Color(Range::NON_NEGATIVE),
            Default::Numbers(&[0.2, 0.2, 0.2]),
            "the other color",
        ),
    ],
    example: r#"{ type = "checker", count = 8, a = 0.8, b = {0.2, 0.2, 0.3} }"#,
    source: file!(),
    build,
};

/// Builds a [`Checker`] from its parameters.
pub fn build(p: &mut Params) -> Result<ColorMapRef> {
    let count = p.pair("count")?;
    let colors = [p.color("a")?, p.color("b")?];
    Ok(Arc::new(Checker { count, colors }))
}

impl ColorMap for Checker {
    fn eval(&self, uv: Vec2) -> Rgb {
        let c = (uv * self.count).floor();
        if !c.is_finite() {
            return self.colors[0];
        }
        self.colors[((c.x as i64 + c.y as i64).rem_euclid(2)) as usize]
    }

    fn max_value(&self) -> Option<Rgb> {
        Some(self.colors[0].max(self.colors[1]))
    }
}
