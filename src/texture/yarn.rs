//! `yarn`: the colour of the yarn seen at each point of a weave — warp ends, picks and the gaps
//! between them. By default it follows the shape's own `weave` frame map (its pattern or draft,
//! tiles and width are copied in at load, so they are written once and a `--set` or a batch
//! sweep of the frame map moves the colours with it); the weave keys given here make its own.
//!
//! Parameters:
//! - `pattern` (default `"plain"`), `draft`, `tiles` (default 8), `width`: the weave keys, as
//!   the `weave` frame map's; given none, those of the shape's own weave map are copied in (and
//!   without one, a plain weave with 8 repeats).
//! - `warp` (color or list of colors, default: the draft's warp colours, else black): the colour
//!   of each warp end. A list is a colour order that repeats on its own across all the cloth's
//!   ends, as a weaver's warping plan does: 5 colours over a 4-end twill make a 20-end repeat.
//! - `weft` (color or list of colors, default: the draft's weft colours, else white): the colour
//!   of each pick, a list repeating in the same way over the picks.
//! - `gap` (color, default: the colour of the cell's pick): what shows between the yarns.

use super::{ColorMap, ColorMapRef};
use crate::film::output::srgb_decode;
use crate::math::{Rgb, Vec2};
use crate::params::value::Value;
use crate::params::{Entry, Param, Params, Range, Type};
use crate::weave::cloth::{Cloth, Yarn};
use crate::weave::keys;
use crate::weave::Yarns;
use anyhow::Result;
use std::sync::Arc;

/// Per-yarn colours over a weave.
pub struct YarnMap {
    cloth: Cloth,
    tiles: (f32, f32),
    warp: Vec<Rgb>,
    weft: Vec<Rgb>,
    gap: Option<Rgb>,
}

const COLORS: Type = Type::OneOf(&[
    Type::Color(Range::UNIT),
    Type::List(&Type::Color(Range::UNIT)),
]);

/// The registered plugin and its parameters.
pub const ENTRY: Entry<ColorMapRef> = Entry {
    name: "yarn",
    doc: "the colour of the yarn on top under a weave: per warp end, per pick, and in the gaps",
    params: &[
        keys::PATTERN,
        keys::DRAFT,
        keys::TILES,
        keys::WIDTH,
        Param::optional(
            "warp",
            COLORS,
            "colour of each warp end (a list is a colour order repeating over all ends); none: the draft's, else black",
        ),
        Param::optional(
            "weft",
            COLORS,
            "colour of each pick (a list is a colour order repeating over all picks); none: the draft's, else white",
        ),
        Param::optional(
            "gap",
            Type::Color(Range::UNIT),
            "colour between the yarns; none: the pick's",
        ),
    ],
    example: r#"{ type = "yarn", pattern = "twill", tiles = 10, warp = {0.05, 0.08, 0.3}, weft = {0.8, 0.78, 0.7} }"#,
    source: file!(),
    build,
};

/// A colour from a number (grey) or `{r, g, b}` in [0, 1].
fn color(v: &Value) -> Option<Rgb> {
    let ok = |x: f64| (0.0..=1.0).contains(&x);
    match v {
        Value::Number(x) if ok(*x) => Some(Rgb::splat(*x as f32)),
        Value::List(c) if c.len() == 3 => {
            let n: Vec<f64> = c
                .iter()
                .filter_map(|x| {
                    if let Value::Number(x) = x {
                        Some(*x)
                    } else {
                        None
                    }
                })
                .collect();
            (n.len() == 3 && n.iter().all(|x| ok(*x)))
                .then(|| Rgb::new(n[0] as f32, n[1] as f32, n[2] as f32))
        }
        _ => None,
    }
}

/// `warp` or `weft`: one colour, or a list repeated over `n` threads; else the draft's colours
/// (sRGB, decoded), else `default`.
fn colors(
    p: &mut Params,
    key: &str,
    n: usize,
    draft: Option<&Yarns>,
    default: Rgb,
) -> Result<Vec<Rgb>> {
    let given = match p.take(key) {
        None => None,
        Some(v) => {
            let list = match &v {
                Value::List(items) if items.iter().all(|i| matches!(i, Value::List(_))) => {
                    items.iter().map(color).collect::<Option<Vec<_>>>()
                }
                one => color(one).map(|c| vec![c]),
            };
            match list {
                Some(l) if !l.is_empty() => Some(l),
                _ => return Err(p.invalid(key, &v.show())),
            }
        }
    };
    let lin = |c: [f32; 3]| Rgb::new(srgb_decode(c[0]), srgb_decode(c[1]), srgb_decode(c[2]));
    Ok(match given {
        Some(l) => l,
        None => (0..n)
            .map(|i| {
                draft
                    .and_then(|y| y.colors.get(i).copied().flatten())
                    .map_or(default, lin)
            })
            .collect(),
    })
}

/// Builds a [`YarnMap`] from its parameters.
pub fn build(p: &mut Params) -> Result<ColorMapRef> {
    let layout = keys::read(p)?;
    let (ends, picks) = (layout.cloth.drawdown.ends, layout.cloth.drawdown.picks);
    let d = layout.draft.as_ref();
    let warp = colors(p, "warp", ends, d.map(|d| &d.warp), Rgb::ZERO)?;
    let weft = colors(p, "weft", picks, d.map(|d| &d.weft), Rgb::ONE)?;
    let gap = match p.take("gap") {
        None => None,
        Some(v) => Some(color(&v).ok_or_else(|| p.invalid("gap", &v.show()))?),
    };
    Ok(Arc::new(YarnMap {
        cloth: layout.cloth,
        tiles: layout.tiles,
        warp,
        weft,
        gap,
    }))
}

/// The colour of thread `i` of the repeat numbered `repeat`, of a repeat of `n` threads, from a
/// colour order that repeats on its own (a list as long as the repeat gives each thread its own).
#[inline]
fn nth(colors: &[Rgb], repeat: f32, n: usize, i: usize) -> Rgb {
    let k = (repeat as i64 * n as i64 + i as i64).rem_euclid(colors.len() as i64);
    colors[k as usize]
}

impl ColorMap for YarnMap {
    fn eval(&self, uv: Vec2) -> Rgb {
        let (ru, rv) = ((uv.x * self.tiles.0).floor(), (uv.y * self.tiles.1).floor());
        let (ends, picks) = (self.cloth.warp.len(), self.cloth.weft.len());
        match self.cloth.spot(uv.x, uv.y, self.tiles).yarn() {
            Yarn::Warp(i) => nth(&self.warp, ru, ends, i),
            Yarn::Weft(j) => nth(&self.weft, rv, picks, j),
            Yarn::Gap { pick, .. } => self.gap.unwrap_or_else(|| nth(&self.weft, rv, picks, pick)),
        }
    }

    fn max_value(&self) -> Option<Rgb> {
        let all = self.warp.iter().chain(&self.weft).chain(self.gap.iter());
        Some(all.fold(Rgb::ZERO, |m, c| m.max(*c)))
    }
}
