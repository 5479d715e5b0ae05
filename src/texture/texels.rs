//! A periodic grid of colors over [0, 1)², row 0 at v = 0, looked up bilinearly (or nearest)
//! with wrap-around or clamping: the storage behind image textures and baked Lua color maps.

use crate::math::{Rgb, Vec2};

/// How lookups outside [0, 1) behave.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Wrap {
    /// The texture tiles the plane.
    Repeat,
    /// Edge texels extend outwards.
    Clamp,
}

/// How lookups between texel centres are filtered.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Filter {
    /// The nearest texel.
    Nearest,
    /// Bilinear interpolation of the four nearest texels.
    Bilinear,
}

/// A `width` × `height` grid of colors.
#[derive(Clone, Debug)]
pub struct Texels {
    width: usize,
    height: usize,
    data: Vec<Rgb>,
    max: Rgb,
    /// Edge behaviour.
    pub wrap: Wrap,
    /// Filter between texel centres.
    pub filter: Filter,
}

impl Texels {
    /// A grid from row-major texels (row 0 at v = 0); non-finite or negative values become 0.
    pub fn new(width: usize, height: usize, mut data: Vec<Rgb>) -> Texels {
        assert!(width > 0 && height > 0 && data.len() == width * height);
        let mut max = Rgb::ZERO;
        for c in &mut data {
            if !c.is_finite() {
                *c = Rgb::ZERO;
            }
            *c = c.max(Rgb::ZERO);
            max = max.max(*c);
        }
        Texels {
            width,
            height,
            data,
            max,
            wrap: Wrap::Repeat,
            filter: Filter::Bilinear,
        }
    }

    /// The componentwise largest texel.
    pub fn max_value(&self) -> Rgb {
        self.max
    }

    /// Width and height in texels.
    pub fn size(&self) -> (usize, usize) {
        (self.width, self.height)
    }

    #[inline]
    fn texel(&self, x: i64, y: i64) -> Rgb {
        let (w, h) = (self.width as i64, self.height as i64);
        let (x, y) = match self.wrap {
            Wrap::Repeat => (x.rem_euclid(w), y.rem_euclid(h)),
            Wrap::Clamp => (x.clamp(0, w - 1), y.clamp(0, h - 1)),
        };
        self.data[y as usize * self.width + x as usize]
    }

    /// The filtered color at `uv`.
    #[inline]
    pub fn lookup(&self, uv: Vec2) -> Rgb {
        // Reduce to one period first so huge uvs keep their precision and fit in i64.
        let uv = match self.wrap {
            Wrap::Repeat => uv - uv.floor(),
            Wrap::Clamp => uv.clamp(Vec2::ZERO, Vec2::ONE),
        };
        if !uv.is_finite() {
            return self.data[0];
        }
        let fx = uv.x * self.width as f32 - 0.5;
        let fy = uv.y * self.height as f32 - 0.5;
        match self.filter {
            Filter::Nearest => self.texel(fx.round() as i64, fy.round() as i64),
            Filter::Bilinear => {
                let (x0, y0) = (fx.floor(), fy.floor());
                let (ax, ay) = (fx - x0, fy - y0);
                let (x0, y0) = (x0 as i64, y0 as i64);
                let c0 = self.texel(x0, y0).lerp(self.texel(x0 + 1, y0), ax);
                let c1 = self.texel(x0, y0 + 1).lerp(self.texel(x0 + 1, y0 + 1), ax);
                c0.lerp(c1, ay)
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn grid() -> Texels {
        // 2 × 2: row 0 (v = 0) black, white; row 1 red, green.
        Texels::new(2, 2, vec![Rgb::ZERO, Rgb::ONE, Rgb::X, Rgb::Y])
    }

    #[test]
    fn texel_centres_return_the_texels() {
        let t = grid();
        assert_eq!(t.lookup(Vec2::new(0.25, 0.25)), Rgb::ZERO);
        assert_eq!(t.lookup(Vec2::new(0.75, 0.25)), Rgb::ONE);
        assert_eq!(t.lookup(Vec2::new(0.25, 0.75)), Rgb::X);
        assert_eq!(t.lookup(Vec2::new(0.75, 0.75)), Rgb::Y);
    }

    #[test]
    fn repeat_wraps_and_clamp_extends() {
        let mut t = grid();
        // Halfway between the last and (wrapped) first texel of row 0.
        let c = t.lookup(Vec2::new(1.0, 0.25));
        assert!((c - Rgb::splat(0.5)).abs().max_element() < 1e-6, "{c}");
        assert_eq!(t.lookup(Vec2::new(3.25, -1.75)), Rgb::ZERO);
        t.wrap = Wrap::Clamp;
        assert_eq!(t.lookup(Vec2::new(1.0, 0.25)), Rgb::ONE);
        assert_eq!(t.lookup(Vec2::new(-5.0, 9.0)), Rgb::X);
    }

    #[test]
    fn bad_values_are_cleaned_and_bounded() {
        let t = Texels::new(2, 1, vec![Rgb::splat(f32::NAN), Rgb::new(-1.0, 2.0, 0.5)]);
        assert_eq!(t.max_value(), Rgb::new(0.0, 2.0, 0.5));
        assert!(t.lookup(Vec2::new(f32::NAN, 0.0)).is_finite());
        assert!(t.lookup(Vec2::new(1e30, -1e30)).is_finite());
    }
}
