//! Writing images: `.png` as 8-bit sRGB, `.exr` as compressed linear float RGB. Files are written
//! to a temporary sibling and renamed, so a failed run never leaves a half-written image.

use super::Image;
use super::Image as Img;
use crate::math::Rgb;
use anyhow::{anyhow, bail, Context, Result};
use std::path::{Path, PathBuf};

/// The sRGB transfer function (linear → encoded), clamped to [0, 1].
pub fn srgb_encode(x: f32) -> f32 {
    let x = if x.is_finite() {
        x.clamp(0.0, 1.0)
    } else {
        0.0
    };
    if x <= 0.003_130_8 {
        12.92 * x
    } else {
        1.055 * x.powf(1.0 / 2.4) - 0.055
    }
}

/// The inverse sRGB transfer function (encoded → linear).
pub fn srgb_decode(x: f32) -> f32 {
    if x <= 0.040_45 {
        x / 12.92
    } else {
        ((x + 0.055) / 1.055).powf(2.4)
    }
}

/// Output formats, chosen by file extension.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Format {
    /// 8-bit sRGB PNG.
    Png,
    /// Linear float RGB OpenEXR.
    Exr,
}

impl Format {
    /// The format for a path's extension, or an error naming the path.
    pub fn of(path: &Path) -> Result<Format> {
        match path
            .extension()
            .and_then(|e| e.to_str())
            .map(|e| e.to_ascii_lowercase())
            .as_deref()
        {
            Some("png") => Ok(Format::Png),
            Some("exr") => Ok(Format::Exr),
            _ => bail!(
                "{}: unknown image format (use .png or .exr)",
                path.display()
            ),
        }
    }
}

fn temp_path(path: &Path) -> PathBuf {
    let name = path
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default();
    path.with_file_name(format!(".{name}.{}.tmp", std::process::id()))
}

/// Writes `image` to `path` atomically (temporary file + rename).
pub fn write(image: &Image, path: &Path) -> Result<()> {
    let format = Format::of(path)?;
    if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir)
            .with_context(|| format!("{}: cannot create folder", dir.display()))?;
    }
    let tmp = temp_path(path);
    let result = match format {
        Format::Png => write_png(image, &tmp),
        Format::Exr => write_exr(image, &tmp),
    };
    if let Err(e) = result {
        let _ = std::fs::remove_file(&tmp);
        return Err(e.context(format!("{}: cannot write image", path.display())));
    }
    std::fs::rename(&tmp, path).map_err(|e| {
        let _ = std::fs::remove_file(&tmp);
        anyhow!("{}: cannot write image: {e}", path.display())
    })
}

/// The image as PNG bytes (8-bit sRGB), e.g. for a preview server.
pub fn png_bytes(image: &Image) -> Result<Vec<u8>> {
    use image::ImageEncoder;
    let mut buf = Vec::with_capacity(image.pixels.len() * 3);
    for p in &image.pixels {
        for c in [p.x, p.y, p.z] {
            buf.push((srgb_encode(c) * 255.0 + 0.5) as u8);
        }
    }
    let mut out = Vec::new();
    image::codecs::png::PngEncoder::new(&mut out).write_image(
        &buf,
        image.width,
        image.height,
        image::ExtendedColorType::Rgb8,
    )?;
    Ok(out)
}

fn write_png(image: &Image, path: &Path) -> Result<()> {
    let mut buf = Vec::with_capacity(image.pixels.len() * 3);
    for p in &image.pixels {
        for c in [p.x, p.y, p.z] {
            buf.push((srgb_encode(c) * 255.0 + 0.5) as u8);
        }
    }
    image::save_buffer_with_format(
        path,
        &buf,
        image.width,
        image.height,
        image::ColorType::Rgb8,
        image::ImageFormat::Png,
    )?;
    Ok(())
}

fn write_exr(image: &Image, path: &Path) -> Result<()> {
    use exr::prelude::*;
    let (w, h) = (image.width as usize, image.height as usize);
    let px = |x: usize, y: usize| {
        let p = image.pixels[y * w + x];
        (p.x, p.y, p.z)
    };
    let channels = SpecificChannels::rgb(|Vec2(x, y)| px(x, y));
    let layer = Layer::new(
        (w, h),
        LayerAttributes::default(),
        Encoding::SMALL_LOSSLESS,
        channels,
    );
    exr::image::Image::from_layer(layer).write().to_file(path)?;
    Ok(())
}

/// Reads a linear RGB image from `.exr` (any float channels R, G, B) or `.png` (decoded from sRGB).
pub fn read(path: &Path) -> Result<Image> {
    match Format::of(path)? {
        Format::Png => {
            let img = image::open(path)
                .with_context(|| format!("{}: cannot read PNG", path.display()))?
                .to_rgb8();
            let (width, height) = img.dimensions();
            let pixels = img
                .pixels()
                .map(|p| {
                    Rgb::new(
                        srgb_decode(p[0] as f32 / 255.0),
                        srgb_decode(p[1] as f32 / 255.0),
                        srgb_decode(p[2] as f32 / 255.0),
                    )
                })
                .collect();
            Ok(Image {
                width,
                height,
                pixels,
            })
        }
        Format::Exr => {
            use exr::prelude::*;
            let img = read_first_rgba_layer_from_file(
                path,
                |res, _| Img {
                    width: res.width() as u32,
                    height: res.height() as u32,
                    pixels: vec![Rgb::ZERO; res.area()],
                },
                |img: &mut Img, Vec2(x, y), (r, g, b, _a): (f32, f32, f32, f32)| {
                    let w = img.width as usize;
                    img.pixels[y * w + x] = Rgb::new(r, g, b);
                },
            )
            .map_err(|e| anyhow!("{}: cannot read EXR: {e}", path.display()))?;
            Ok(img.layer_data.channel_data.pixels)
        }
    }
}
