//! `image`: a height map from a PNG or EXR image, h = height · (the red channel).
//!
//! Parameters:
//! - `file` (string, required): the image, relative to the scene's folder.
//! - `height` (number, µm, default 1): the height of one unit of the red channel. PNG values
//!   are the raw stored values scaled to [0, 1] (8- or 16-bit, *not* decoded from sRGB); EXR
//!   values are used as they are.
//!
//! The image covers the patch once and tiles it: pixel (column c, row r) of a w × h image is the
//! height at (x, y) = (c · size/w, (h − 1 − r) · size/h), so the image's bottom row is y = 0 and
//! its top row (row 0) the last one below y = size, as on a texture where v grows upwards; x grows
//! to the right. The grid is resampled bilinearly with wrap-around (an image of `resolution`²
//! pixels is taken exactly).

use super::{Grid, HeightField, Microsurface, MicrosurfaceRef};
use crate::film::output;
use crate::params::Params;
use crate::params::{Entry, Param, Range, Type};
use anyhow::{anyhow, Context, Result};
use std::path::Path;
use std::sync::Arc;

/// A height map image (the red channel, bottom row first).
#[derive(Clone, Debug)]
pub struct ImageSurface {
    width: usize,
    height: usize,
    /// Heights in µm, row-major from the bottom row up.
    texels: Vec<f64>,
}

/// The registered plugin and its parameters.
pub const ENTRY: Entry<MicrosurfaceRef> = Entry {
    name: "image",
    doc: "a PNG or EXR height map",
    params: &[
        Param::required("file", Type::File, "the height map image (its red channel)"),
        Param::number(
            "height",
            Range::ANY,
            1.0,
            "the height in µm of one unit of the red channel",
        ),
    ],
    example: r#"{ type = "image", file = "heights.png", height = 0.1, size = 8 }"#,
    source: file!(),
    build,
};

/// Builds an [`ImageSurface`] from its parameters.
pub fn build(p: &mut Params) -> Result<MicrosurfaceRef> {
    let path = p.file_path("file")?;
    let scale = p.number("height")?;
    let (w, h, red) = read_red(&path).map_err(|e| p.error_at("file", &format!("{e:#}")))?;
    if w == 0 || h == 0 {
        return Err(p.error_at("file", "the image is empty"));
    }
    if let Some(k) = red.iter().position(|v| !v.is_finite()) {
        return Err(p.error_at(
            "file",
            &format!("pixel ({}, {}) is not a finite number", k % w, k / w),
        ));
    }
    Ok(Arc::new(ImageSurface::new(w, h, &red, scale)))
}

/// The red channel of a PNG (raw values in [0, 1]) or an EXR, top row first.
fn read_red(path: &Path) -> Result<(usize, usize, Vec<f64>)> {
    match output::Format::of(path)? {
        output::Format::Png => {
            let img = ::image::open(path)
                .with_context(|| format!("{}: cannot read PNG", path.display()))?
                .to_rgb16();
            let (w, h) = img.dimensions();
            let red = img.pixels().map(|p| p[0] as f64 / 65535.0).collect();
            Ok((w as usize, h as usize, red))
        }
        output::Format::Exr => {
            let img = output::read(path)?;
            let red = img.pixels.iter().map(|p| p.x as f64).collect();
            Ok((img.width as usize, img.height as usize, red))
        }
    }
}

impl ImageSurface {
    /// A height map from `red` (w × h values, top row first) times `scale` µm.
    pub fn new(w: usize, h: usize, red: &[f64], scale: f64) -> ImageSurface {
        assert_eq!(red.len(), w * h, "values for a {w} × {h} image");
        let mut texels = Vec::with_capacity(w * h);
        for r in (0..h).rev() {
            texels.extend(red[r * w..(r + 1) * w].iter().map(|v| v * scale));
        }
        ImageSurface {
            width: w,
            height: h,
            texels,
        }
    }

    fn texel(&self, c: i64, r: i64) -> f64 {
        let c = c.rem_euclid(self.width as i64) as usize;
        let r = r.rem_euclid(self.height as i64) as usize;
        self.texels[r * self.width + c]
    }
}

impl Microsurface for ImageSurface {
    fn sample(&self, grid: Grid) -> Result<HeightField> {
        let n = grid.n;
        // Pixel coordinates of grid index i along an axis of `len` pixels: i·len/n (exact ratio),
        // split into the integer texel and the bilinear weight.
        let split = |i: usize, len: usize| {
            let q = i * len;
            ((q / n) as i64, (q % n) as f64 / n as f64)
        };
        let mut h = Vec::with_capacity(n * n);
        for j in 0..n {
            let (r, fy) = split(j, self.height);
            for i in 0..n {
                let (c, fx) = split(i, self.width);
                let lo = self.texel(c, r) * (1.0 - fx) + self.texel(c + 1, r) * fx;
                let hi = self.texel(c, r + 1) * (1.0 - fx) + self.texel(c + 1, r + 1) * fx;
                h.push(lo * (1.0 - fy) + hi * fy);
            }
        }
        if h.iter().any(|v| !v.is_finite()) {
            return Err(anyhow!("the height map holds non-finite values"));
        }
        Ok(HeightField {
            n,
            size: grid.size,
            h,
        })
    }
}
