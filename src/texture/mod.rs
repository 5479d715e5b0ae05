//! Color maps (Catmull-style texture mapping): any color parameter — `reflectance`, `rs`, `rd`, …
//! — may vary over the surface parameterization (u, v).
//!
//! A color parameter is one of:
//! - a constant: a number (grey) or `{r, g, b}`;
//! - a built-in map table: `{ type = "checker" | "stripes" | "image", … }` (see each plugin);
//! - a Lua function `function(u, v) return r, g, b end` (or a table `{r, g, b}`, or one grey
//!   number), or a table `{ fn = function(u, v) … end, resolution = 512, mode = "bake" }`.
//!
//! Lua maps are baked by default: sampled once at load on `resolution`² texel centres and looked
//! up bilinearly with wrap-around, so no Lua runs while rendering; `mode = "exact"` calls Lua at
//! every shading point instead (one VM per worker thread).

pub mod checker;
pub mod footprint;
pub mod image;
pub mod lua;
pub mod pattern;
pub mod stripes;
pub mod texels;
pub mod yarn;

use crate::math::{Rgb, Vec2};
use crate::params::value::Value;
use crate::params::Params;
use crate::params::{Bound, Kind, Registry};
use anyhow::Result;
use std::sync::Arc;

/// A color that varies over (u, v).
pub trait ColorMap: Send + Sync {
    /// The color at `uv` (finite and ≥ 0).
    fn eval(&self, uv: Vec2) -> Rgb;
    /// The mean color over the footprint `fp` around `uv` (box-filtered or from a pyramid);
    /// the default point-samples, for maps that have no filter.
    fn eval_filtered(&self, uv: Vec2, fp: &footprint::Footprint) -> Rgb {
        let _ = fp;
        self.eval(uv)
    }
    /// A componentwise upper bound of every value, when known at load (used to validate
    /// reflectances); `None` for maps evaluated lazily.
    fn max_value(&self) -> Option<Rgb>;
}

/// Shared handle to a color map.
pub type ColorMapRef = Arc<dyn ColorMap>;

/// A color parameter: a constant or a color map.
#[derive(Clone)]
pub enum Texture {
    /// The same color everywhere.
    Constant(Rgb),
    /// A color map over (u, v).
    Map(ColorMapRef),
}

impl Texture {
    /// The color at `uv`, filtered over the thread's current footprint
    /// ([`footprint::current`]; a point sample outside a shading vertex).
    #[inline]
    pub fn at(&self, uv: Vec2) -> Rgb {
        match self {
            Texture::Constant(c) => *c,
            Texture::Map(m) => {
                let fp = footprint::current();
                if fp.is_point() {
                    m.eval(uv)
                } else {
                    m.eval_filtered(uv, &fp)
                }
            }
        }
    }

    /// Whether the color is the same everywhere (then hits need no uv for it).
    #[inline]
    pub fn is_constant(&self) -> bool {
        matches!(self, Texture::Constant(_))
    }

    /// The constant color, if it is one.
    pub fn constant(&self) -> Option<Rgb> {
        match self {
            Texture::Constant(c) => Some(*c),
            Texture::Map(_) => None,
        }
    }
}

impl From<Rgb> for Texture {
    fn from(c: Rgb) -> Texture {
        Texture::Constant(c)
    }
}

impl std::fmt::Debug for Texture {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Texture::Constant(c) => write!(f, "Constant({c})"),
            Texture::Map(_) => write!(f, "Map"),
        }
    }
}

/// Every built-in color map, by scene name.
pub static COLOR_MAPS: Registry<ColorMapRef> = Registry {
    kind: Kind::ColorMap,
    common: &[],
    entries: &[checker::ENTRY, stripes::ENTRY, image::ENTRY, yarn::ENTRY],
};

/// Reading a color parameter that may also be a color map, as a method of the bag.
pub trait TextureParams {
    /// A color parameter that may also be a color map.
    fn texture(&mut self, key: &str) -> Result<Texture>;
}

impl TextureParams for Params {
    fn texture(&mut self, key: &str) -> Result<Texture> {
        read(self, key)
    }
}

/// Reads the color parameter `key` (constant or map); its declaration gives the default and the
/// component range (maps evaluated lazily are clamped to it instead).
pub fn read(p: &mut Params, key: &str) -> Result<Texture> {
    let range = p.color_range(key)?;
    let hi = match range.hi {
        Bound::Closed(h) | Bound::Open(h) => h as f32,
        Bound::Unbounded => f32::MAX,
    };
    let is_map = matches!(p.peek(key), Some(Value::Function(_) | Value::Table(_)));
    if !is_map {
        return Ok(Texture::Constant(p.color(key)?));
    }
    let path = p.key_path(key);
    let v = p.take(key).expect("peeked");
    let map = match v {
        Value::Function(f) => lua::build(p, &path, f, None, hi)?,
        Value::Table(t) if t.contains_key("fn") => {
            let mut child = Params::new(p.file(), &path, t)
                .inherit(p)
                .declare(lua::TABLE.params);
            let m = lua::from_table(&mut child, hi)?;
            child.finish()?;
            m
        }
        v => {
            let mut child = Params::from_value(p.file(), &path, v)?.inherit(p);
            COLOR_MAPS.build(&mut child, None)?
        }
    };
    if let Some(m) = map.max_value() {
        if m.max_element() > hi {
            return Err(p.error_at(
                key,
                &format!("the color map reaches {m}; {}", p.expects(key)),
            ));
        }
    }
    Ok(Texture::Map(map))
}
