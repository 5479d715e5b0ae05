//! Bitmap text: the public-domain 8 × 8 font of the `font8x8` crate (ASCII, Latin-1, Greek, box
//! drawing), drawn into an image at an integer scale. A character the font lacks is drawn as `?`.

use super::Image;
use crate::math::Rgb;
use font8x8::UnicodeFonts;

/// Glyph side in pixels at scale 1.
pub const GLYPH: u32 = 8;

/// The 8 rows of a character's glyph (bit `x` of row `y` set = ink at column `x`).
pub fn glyph(c: char) -> [u8; 8] {
    font8x8::BASIC_FONTS
        .get(c)
        .or_else(|| font8x8::LATIN_FONTS.get(c))
        .or_else(|| font8x8::GREEK_FONTS.get(c))
        .or_else(|| font8x8::BOX_FONTS.get(c))
        .or_else(|| font8x8::BLOCK_FONTS.get(c))
        .or_else(|| font8x8::MISC_FONTS.get(c))
        .or_else(|| font8x8::BASIC_FONTS.get('?'))
        .unwrap_or([0; 8])
}

/// Width in pixels of `text` at `scale`.
pub fn width(text: &str, scale: u32) -> u32 {
    text.chars().count() as u32 * GLYPH * scale
}

/// Draws `text` with its top-left corner at (`x`, `y`), clipped to the image and to columns
/// below `max_x`.
pub fn draw(img: &mut Image, text: &str, x: u32, y: u32, scale: u32, max_x: u32, color: Rgb) {
    for (i, c) in text.chars().enumerate() {
        let gx = x + i as u32 * GLYPH * scale;
        if gx >= max_x.min(img.width) {
            break;
        }
        draw_glyph(img, glyph(c), gx, y, scale, max_x, color);
    }
}

/// Draws one glyph's rows (as [`glyph`] gives them) with its top-left corner at (`x`, `y`),
/// clipped to the image and to columns below `max_x`.
pub fn draw_glyph(
    img: &mut Image,
    rows: [u8; 8],
    x: u32,
    y: u32,
    scale: u32,
    max_x: u32,
    color: Rgb,
) {
    let max_x = max_x.min(img.width);
    for (row, bits) in rows.iter().enumerate() {
        for col in 0..GLYPH {
            if bits & (1 << col) == 0 {
                continue;
            }
            for dy in 0..scale {
                for dx in 0..scale {
                    let (px, py) = (x + col * scale + dx, y + row as u32 * scale + dy);
                    if px < max_x && py < img.height {
                        img.pixels[(py * img.width + px) as usize] = color;
                    }
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn glyphs_have_ink_where_expected() {
        // 'I' has ink in its middle columns, a space has none, α comes from the Greek set.
        assert!(glyph('I').iter().any(|r| r & 0b0001_1000 != 0));
        assert_eq!(glyph(' '), [0; 8]);
        assert_ne!(glyph('α'), glyph('?'));
        assert_eq!(glyph('\u{10ffff}'), glyph('?'));
    }

    #[test]
    fn draws_inside_bounds_only() {
        let mut img = Image::new(20, 10);
        draw(&mut img, "HI", 2, 1, 1, 14, Rgb::ONE);
        let ink = |x0: u32, x1: u32| {
            (0..img.height)
                .flat_map(|y| (x0..x1).map(move |x| (x, y)))
                .filter(|&(x, y)| img.get(x, y) == Rgb::ONE)
                .count()
        };
        assert!(ink(2, 10) > 5, "the H");
        assert!(ink(10, 14) > 0, "part of the I");
        assert_eq!(ink(14, 20) + ink(0, 2), 0, "nothing outside [2, 14)");
        assert_eq!(width("HI", 2), 32);
    }
}
