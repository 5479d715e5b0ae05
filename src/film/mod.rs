//! The film: pixel accumulation, reconstruction filters, and atomic PNG/EXR output.
//!
//! Parameters (the scene's `film` table, read by the scene loader):
//! - `width` (integer in [1, 32768], default 512), `height` (integer in [1, 32768], default
//!   384): the image size in pixels.
//! - `spp` (integer in [1, 16777216], default 16): samples per pixel.
//! - `filter` (`"box"` | `"tent"`, default `"box"`): the pixel reconstruction filter.
//! - `output` (string, default none: `SCENE.png`): the output image, PNG or EXR.

pub mod output;
pub mod text;

use crate::math::sampling::tent;
use crate::math::{Rgb, Vec2};
use crate::params::{Param, Range, Schema, Type};

/// The `film` table.
pub static FILM: Schema = Schema {
    name: "film",
    title: "The `film` table",
    doc: "the image: size, samples per pixel, reconstruction filter, output file",
    params: &[
        Param::integer(
            "width",
            Range::closed(1.0, 32768.0),
            512,
            "image width in pixels",
        ),
        Param::integer(
            "height",
            Range::closed(1.0, 32768.0),
            384,
            "image height in pixels",
        ),
        Param::integer(
            "spp",
            Range::closed(1.0, 16777216.0),
            16,
            "samples per pixel",
        ),
        Param::choice(
            "filter",
            &["box", "tent"],
            "the pixel reconstruction filter",
        ),
        Param::optional(
            "output",
            Type::Str,
            "the output image, .png (8-bit sRGB) or .exr (linear); default SCENE.png",
        ),
    ],
    example: r#"{ width = 320, height = 240, spp = 16, filter = "tent", output = "out.png" }"#,
};

/// Pixel reconstruction filter, applied by importance sampling the filter (each sample lands
/// in one pixel with weight 1, so pixels stay independent and renders deterministic).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Filter {
    /// Box filter over the pixel (as the paper and Mitsuba's `box`).
    Box,
    /// Tent (triangle) filter of radius one pixel: smoother, less aliasing.
    Tent,
}

impl Filter {
    /// Parses a scene's filter name.
    pub fn from_name(name: &str) -> Option<Filter> {
        match name {
            "box" => Some(Filter::Box),
            "tent" => Some(Filter::Tent),
            _ => None,
        }
    }

    /// Offset from the pixel's corner for a uniform 2D sample.
    #[inline]
    pub fn offset(self, u: Vec2) -> Vec2 {
        match self {
            Filter::Box => u,
            Filter::Tent => Vec2::new(0.5 + tent(u.x), 0.5 + tent(u.y)),
        }
    }
}

/// A rendered image: linear RGB, row-major, top row first.
#[derive(Clone, Debug, PartialEq)]
pub struct Image {
    /// Width in pixels.
    pub width: u32,
    /// Height in pixels.
    pub height: u32,
    /// Pixels.
    pub pixels: Vec<Rgb>,
}

impl Image {
    /// A black image.
    pub fn new(width: u32, height: u32) -> Image {
        Image {
            width,
            height,
            pixels: vec![Rgb::ZERO; (width * height) as usize],
        }
    }

    /// The pixel at (x, y).
    pub fn get(&self, x: u32, y: u32) -> Rgb {
        self.pixels[(y * self.width + x) as usize]
    }

    /// Mean of all pixels.
    pub fn mean(&self) -> Rgb {
        self.pixels.iter().copied().sum::<Rgb>() / self.pixels.len().max(1) as f32
    }
}
