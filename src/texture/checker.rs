//! `checker`: a checkerboard of two colors over (u, v).
//!
//! Parameters:
//! - `count` (number > 0 or `{nu, nv}`, default 8): squares per unit of u and of v.
//! - `a` (color, default `{0.8, 0.8, 0.8}`): the color of the square at the origin.
//! - `b` (color, default `{0.2, 0.2, 0.2}`): the other color.

use super::{two_colors, ColorMap, ColorMapRef};
use crate::math::{Rgb, Vec2};
use crate::scene::params::Params;
use anyhow::Result;
use std::sync::Arc;

/// A two-color checkerboard.
pub struct Checker {
    count: Vec2,
    colors: [Rgb; 2],
}

/// Builds a [`Checker`] from its parameters.
pub fn build(p: &mut Params) -> Result<ColorMapRef> {
    let count = super::stripes::count_pair(p, "count", 8.0)?;
    let colors = two_colors(p, Rgb::splat(0.8), Rgb::splat(0.2))?;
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
