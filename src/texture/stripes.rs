//! `stripes`: two colors on alternating stripes — the color half of the paper's Fig. 5. Same
//! stripes as the `stripes` frame map, so color and frame patterns line up.
//!
//! Parameters:
//! - `count` (number > 0, default 8): stripes per unit of the parameter.
//! - `direction` (string, default `"u"`): `"u"` — stripes alternate along u; `"v"` — along v.
//! - `a` (color, default `{0.8, 0.8, 0.8}`): the color of even stripes.
//! - `b` (color, default `{0.1, 0.1, 0.1}`): the color of odd stripes.

use super::{two_colors, ColorMap, ColorMapRef};
use crate::math::{Rgb, Vec2};
use crate::scene::params::Params;
use crate::scene::value::Value;
use anyhow::Result;
use std::sync::Arc;

/// Two colors on alternating stripes.
pub struct Stripes {
    count: f32,
    along_v: bool,
    colors: [Rgb; 2],
}

/// Builds a [`Stripes`] from its parameters.
pub fn build(p: &mut Params) -> Result<ColorMapRef> {
    let count = p.positive_or("count", 8.0)? as f32;
    let along_v = p.choice("direction", &["u", "v"])? == "v";
    let colors = two_colors(p, Rgb::splat(0.8), Rgb::splat(0.1))?;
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

/// A positive number or a pair `{a, b}` of them (per-axis counts or scales).
pub(crate) fn count_pair(p: &mut Params, key: &str, default: f64) -> Result<Vec2> {
    let pair = match p.peek(key) {
        Some(Value::List(_)) => p.numbers(key, 2)?.expect("present"),
        _ => {
            let x = p.positive_or(key, default)?;
            vec![x, x]
        }
    };
    if pair.iter().any(|&x| x <= 0.0 || x > 1e9) {
        return Err(p.error_at(key, &format!("expected numbers in (0, 1e9], got {pair:?}")));
    }
    Ok(Vec2::new(pair[0] as f32, pair[1] as f32))
}
