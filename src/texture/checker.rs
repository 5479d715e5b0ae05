//! `checker`: a checkerboard of two colors over (u, v).
//!
//! Parameters:
//! - `count` (number > 0 or `{nu, nv}`, default 8): squares per unit of u and of v.
//! - `a` (color, default `{0.8, 0.8, 0.8}`): the color of the square at the origin.
//! - `b` (color, default `{0.2, 0.2, 0.2}`): the other color.

use super::footprint::{box_square_wave, Footprint};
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

    /// The exact box filter: the checker is (a + b)/2 + (a − b)/2 · s(u) s(v) with s the square
    /// wave of the squares, and the box mean of the product is the product of the means.
    fn eval_filtered(&self, uv: Vec2, fp: &Footprint) -> Rgb {
        if fp.is_point() {
            return self.eval(uv);
        }
        let x = uv * self.count;
        let h = fp.half_extent() * self.count;
        let s = box_square_wave(x.x, h.x) * box_square_wave(x.y, h.y);
        let [a, b] = self.colors;
        (a + b) * 0.5 + (a - b) * (0.5 * s)
    }

    fn max_value(&self) -> Option<Rgb> {
        Some(self.colors[0].max(self.colors[1]))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_box_filtered_checker_is_the_mean_of_point_samples_and_tends_to_the_average() {
        let c = Checker {
            count: Vec2::new(8.0, 5.0),
            colors: [Rgb::new(0.9, 0.5, 0.1), Rgb::new(0.1, 0.2, 0.3)],
        };
        let mean = (c.colors[0] + c.colors[1]) * 0.5;
        for (k, h) in [0.01f32, 0.07, 0.3, 2.0, 40.0].into_iter().enumerate() {
            let uv = Vec2::new(0.137 + 0.21 * k as f32, 0.61 - 0.13 * k as f32);
            let fp = Footprint::boxed(Vec2::new(h, 0.6 * h));
            let got = c.eval_filtered(uv, &fp);
            let n = 200;
            let mut avg = Rgb::ZERO;
            for i in 0..n * n {
                let (a, b) = ((i % n) as f32 + 0.5, (i / n) as f32 + 0.5);
                let d = (2.0 * Vec2::new(a, b) / n as f32 - 1.0) * Vec2::new(h, 0.6 * h);
                avg += c.eval(uv + d);
            }
            avg /= (n * n) as f32;
            if h <= 0.3 {
                // (Beyond, 200² point samples alias on the hundreds of squares under the box.)
                assert!(
                    (got - avg).abs().max_element() < 0.01,
                    "h {h}: {got} vs {avg}"
                );
            }
            if h >= 2.0 {
                // Many squares under the footprint: the mean of the two colors.
                assert!(
                    (got - mean).abs().max_element() < 0.03,
                    "h {h}: {got} vs {mean}"
                );
            }
        }
        // No footprint: the point value.
        let uv = Vec2::new(0.3, 0.7);
        assert_eq!(c.eval_filtered(uv, &Footprint::POINT), c.eval(uv));
    }
}
