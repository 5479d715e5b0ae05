//! `lustre draft`: a WIF file's drawdown as an image. One pixel per cell (K × K with a scale),
//! warp end 1 in the left column and pick 1 in the top row; each cell the colour of the yarn on
//! top — the file's warp and weft colours, black warp and white weft where it gives none.

use crate::film::output::{self, srgb_decode};
use crate::film::Image;
use crate::math::Rgb;
use crate::weave::draft::{Draft, Lift};
use crate::weave::wif;
use anyhow::{anyhow, Result};
use std::path::Path;
use std::time::Instant;

/// The colour of a warp end without one in the file (black).
pub const WARP_DEFAULT: [f32; 3] = [0.0, 0.0, 0.0];
/// The colour of a pick without one in the file (white).
pub const WEFT_DEFAULT: [f32; 3] = [1.0, 1.0, 1.0];

/// Largest image side `lustre draft` writes, in pixels.
pub const MAX_SIDE: u64 = 1 << 15;

/// The drawdown of `d`, `scale` × `scale` pixels a cell, in linear RGB.
pub fn drawdown_image(d: &Draft, scale: u32) -> Image {
    let dd = d.drawdown();
    let lin = |c: [f32; 3]| Rgb::new(srgb_decode(c[0]), srgb_decode(c[1]), srgb_decode(c[2]));
    let warp: Vec<Rgb> = d
        .warp
        .colors
        .iter()
        .map(|c| lin(c.unwrap_or(WARP_DEFAULT)))
        .collect();
    let weft: Vec<Rgb> = d
        .weft
        .colors
        .iter()
        .map(|c| lin(c.unwrap_or(WEFT_DEFAULT)))
        .collect();
    let s = scale as usize;
    let (w, h) = (dd.ends * s, dd.picks * s);
    let mut img = Image::new(w as u32, h as u32);
    for y in 0..h {
        for x in 0..w {
            let (i, j) = (x / s, y / s);
            let c = if dd.up(i, j) {
                warp.get(i).copied()
            } else {
                weft.get(j).copied()
            };
            img.pixels[y * w + x] = c.unwrap_or(Rgb::ZERO);
        }
    }
    img
}

/// What `lustre draft` did.
pub struct Summary {
    /// One line for people: size, shafts, treadles, timings.
    pub line: String,
}

/// Reads `wif_path`, writes its drawdown to `out` (atomically) and says what it was.
pub fn run(wif_path: &Path, out: &Path, scale: u32) -> Result<Summary> {
    if !out
        .extension()
        .is_some_and(|e| e.eq_ignore_ascii_case("png"))
    {
        return Err(anyhow!("{}: expected a .png file", out.display()));
    }
    let t0 = Instant::now();
    let w = wif::read(wif_path)?;
    let read = t0.elapsed().as_secs_f64();
    let d = &w.draft;
    let (ends, picks) = (d.ends() as u64, d.picks() as u64);
    if ends * scale as u64 > MAX_SIDE || picks * scale as u64 > MAX_SIDE {
        return Err(anyhow!(
            "{}: {ends} × {picks} cells at scale {scale} is more than {MAX_SIDE} pixels a side",
            wif_path.display()
        ));
    }
    let t1 = Instant::now();
    let img = drawdown_image(d, scale);
    let drawn = t1.elapsed().as_secs_f64();
    output::write(&img, out)?;
    let lift = match &d.lift {
        Lift::Treadles { .. } => format!("{} treadles", d.treadles),
        Lift::Liftplan(_) => "a liftplan".to_string(),
    };
    let title = w.title.map(|t| format!(" \"{t}\"")).unwrap_or_default();
    Ok(Summary {
        line: format!(
            "{}{title}: {ends} ends × {picks} picks, {} shafts, {lift}, {} shed; read in {:.2} ms, drawn in {:.2} ms; wrote {} ({}×{})",
            wif_path.display(),
            d.shafts,
            if d.rising { "rising" } else { "sinking" },
            read * 1e3,
            drawn * 1e3,
            out.display(),
            img.width,
            img.height
        ),
    })
}

#[cfg(test)]
mod tests {
    use crate::film::output::{srgb_decode, srgb_encode};

    #[test]
    fn eight_bit_colours_survive_the_linear_round_trip() {
        for k in 0..=255u32 {
            let back = (srgb_encode(srgb_decode(k as f32 / 255.0)) * 255.0 + 0.5) as u32;
            assert_eq!(back, k);
        }
    }
}
