//! `image`: a PNG or EXR image texture. The image's bottom row is v = 0 and its left column
//! u = 0 (as OBJ uvs expect); lookups tile the plane.
//!
//! Parameters:
//! - `file` (string, required): the image, relative to the scene's folder.
//! - `srgb` (boolean, default `true` for PNG): decode 8-bit values from sRGB to linear; set
//!   `false` for PNGs that hold data. EXR values are always linear.
//! - `scale` (number > 0 or `{su, sv}`, default 1): repetitions per unit of u and v.
//! - `wrap` (string, default `"repeat"`): `"repeat"` or `"clamp"`.
//! - `filter` (string, default `"bilinear"`): `"bilinear"` or `"nearest"`.

use super::texels::{Filter, Texels, Wrap};
use super::{ColorMap, ColorMapRef};
use crate::film::output::{self, srgb_encode};
use crate::math::{Rgb, Vec2};
use crate::params::Params;
use crate::params::{Default, Entry, Param, Range, Type};
use anyhow::Result;
use std::sync::Arc;

/// An image texture.
pub struct ImageTexture {
    texels: Texels,
    scale: Vec2,
}

/// The registered plugin and its parameters.
pub const ENTRY: Entry<ColorMapRef> = Entry {
    name: "image",
    doc: "a PNG or EXR image texture",
    params: &[
        Param::required("file", Type::File, "the image (PNG or EXR)"),
        Param::new(
            "srgb",
            Type::Bool,
            Default::Computed("true for PNG"),
            "decode 8-bit values from sRGB to linear (false for PNGs that hold data)",
        ),
        Param::new(
            "scale",
            Type::OneOf(&[
                Type::Number(Range::left_open(0.0, 1e9)),
                Type::Numbers(2, "{su, sv}"),
            ]),
            Default::Number(1.0),
            "repetitions per unit of u and v",
        ),
        Param::choice("wrap", &["repeat", "clamp"], "what lies outside [0, 1]²"),
        Param::choice(
            "filter",
            &["bilinear", "nearest"],
            "how texels are interpolated",
        ),
    ],
    example: r#"{ type = "image", file = "texture.png", scale = {4, 1} }"#,
    source: file!(),
    build,
};

/// Builds an [`ImageTexture`] from its parameters.
pub fn build(p: &mut Params) -> Result<ColorMapRef> {
    let path = p.file_path("file")?;
    let is_png = path
        .extension()
        .is_some_and(|e| e.eq_ignore_ascii_case("png"));
    let srgb = p.bool_opt("srgb")?.unwrap_or(is_png);
    if srgb && !is_png {
        return Err(p.error_at("srgb", "EXR images are linear; only PNGs can be sRGB"));
    }
    let scale = p.pair("scale")?;
    let wrap = match p.choice("wrap")?.as_str() {
        "clamp" => Wrap::Clamp,
        _ => Wrap::Repeat,
    };
    let filter = match p.choice("filter")?.as_str() {
        "nearest" => Filter::Nearest,
        _ => Filter::Bilinear,
    };
    let img = output::read(&path).map_err(|e| p.error_at("file", &format!("{e:#}")))?;
    let (w, h) = (img.width as usize, img.height as usize);
    if w == 0 || h == 0 {
        return Err(p.error_at("file", "the image is empty"));
    }
    // Flip rows so row 0 is the bottom of the image (v = 0).
    let mut data = Vec::with_capacity(w * h);
    for y in (0..h).rev() {
        data.extend_from_slice(&img.pixels[y * w..(y + 1) * w]);
    }
    if is_png && !srgb {
        for c in &mut data {
            *c = Rgb::new(srgb_encode(c.x), srgb_encode(c.y), srgb_encode(c.z));
        }
    }
    let mut texels = Texels::new(w, h, data);
    texels.wrap = wrap;
    texels.filter = filter;
    Ok(Arc::new(ImageTexture { texels, scale }))
}

impl ImageTexture {
    /// The texture over `texels` with `scale` repetitions per unit of (u, v).
    pub fn new(texels: Texels, scale: Vec2) -> ImageTexture {
        ImageTexture { texels, scale }
    }
}

impl ColorMap for ImageTexture {
    fn eval(&self, uv: Vec2) -> Rgb {
        self.texels.lookup(uv * self.scale)
    }

    fn eval_filtered(&self, uv: Vec2, fp: &super::footprint::Footprint) -> Rgb {
        self.texels
            .lookup_filtered(uv * self.scale, &fp.scaled(self.scale))
    }

    fn max_value(&self) -> Option<Rgb> {
        Some(self.texels.max_value())
    }
}
