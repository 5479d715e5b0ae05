//! The film: pixel accumulation, reconstruction filters, and atomic PNG/EXR output.

pub mod output;

use crate::math::sampling::tent;
use crate::math::{Rgb, Vec2};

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
