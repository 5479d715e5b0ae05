//! A periodic grid of colors over [0, 1)², row 0 at v = 0, looked up bilinearly (or nearest)
//! with wrap-around or clamping: the storage behind image textures and baked Lua color maps.
//! A mip pyramid (each level the 2 × 2 box average of the one below) serves filtered lookups
//! over a footprint: trilinear between the two levels whose texels bracket its width.

use super::footprint::Footprint;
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
    /// Mip levels 1, 2, …: (width, height, texels), down to 1 × 1.
    mips: Vec<(usize, usize, Vec<Rgb>)>,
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
        let mut t = Texels {
            width,
            height,
            data,
            mips: Vec::new(),
            max,
            wrap: Wrap::Repeat,
            filter: Filter::Bilinear,
        };
        t.build_mips();
        t
    }

    /// Builds the mip levels: each texel the mean of the 2 × 2 texels below it (an odd edge
    /// wraps or clamps as lookups do).
    fn build_mips(&mut self) {
        let (mut w, mut h) = (self.width, self.height);
        while w > 1 || h > 1 {
            let (nw, nh) = (w.div_ceil(2), h.div_ceil(2));
            let below = self.mips.last().map_or(&self.data, |m| &m.2);
            let mut next = Vec::with_capacity(nw * nh);
            for y in 0..nh {
                for x in 0..nw {
                    let mut sum = Rgb::ZERO;
                    for (dx, dy) in [(0, 0), (1, 0), (0, 1), (1, 1)] {
                        let (sx, sy) = (2 * x + dx, 2 * y + dy);
                        let (sx, sy) = match self.wrap {
                            Wrap::Repeat => (sx % w, sy % h),
                            Wrap::Clamp => (sx.min(w - 1), sy.min(h - 1)),
                        };
                        sum += below[sy * w + sx];
                    }
                    next.push(sum * 0.25);
                }
            }
            self.mips.push((nw, nh, next));
            (w, h) = (nw, nh);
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
        texel_of(self.wrap, self.width, self.height, &self.data, x, y)
    }

    /// The color at `uv` filtered over the footprint `fp`: the point lookup when the footprint
    /// is narrower than about two texels, else trilinear between the mip levels whose filters
    /// have the spread of a box of its width (the larger of its extents along u and v).
    pub fn lookup_filtered(&self, uv: Vec2, fp: &Footprint) -> Rgb {
        let h = fp.half_extent();
        let width = 2.0 * (h.x * self.width as f32).max(h.y * self.height as f32);
        if !(width > 1.0) {
            return self.lookup(uv);
        }
        // A bilinear lookup at level L filters with a texel box convolved with a tent, of
        // standard deviation 2^(L−1) texels; a box of the footprint's width has width/√12.
        let level = (width / 3f32.sqrt()).log2().min(self.mips.len() as f32);
        if !(level > 0.0) {
            return self.lookup(uv);
        }
        let l0 = level.floor() as usize;
        let t = level - l0 as f32;
        let at = |l: usize| -> Rgb {
            if l == 0 {
                self.lookup(uv)
            } else {
                let (w, h, d) = &self.mips[l - 1];
                bilinear(self.wrap, *w, *h, d, uv)
            }
        };
        let c0 = at(l0);
        if t > 0.0 && l0 < self.mips.len() {
            c0.lerp(at(l0 + 1), t)
        } else {
            c0
        }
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

/// The texel at (`x`, `y`) of a `w` × `h` grid, wrapped or clamped.
#[inline]
fn texel_of(wrap: Wrap, w: usize, h: usize, data: &[Rgb], x: i64, y: i64) -> Rgb {
    let (wi, hi) = (w as i64, h as i64);
    let (x, y) = match wrap {
        Wrap::Repeat => (x.rem_euclid(wi), y.rem_euclid(hi)),
        Wrap::Clamp => (x.clamp(0, wi - 1), y.clamp(0, hi - 1)),
    };
    data[y as usize * w + x as usize]
}

/// Bilinear lookup at `uv` in a `w` × `h` grid (a mip level).
fn bilinear(wrap: Wrap, w: usize, h: usize, data: &[Rgb], uv: Vec2) -> Rgb {
    let uv = match wrap {
        Wrap::Repeat => uv - uv.floor(),
        Wrap::Clamp => uv.clamp(Vec2::ZERO, Vec2::ONE),
    };
    if !uv.is_finite() {
        return data[0];
    }
    let fx = uv.x * w as f32 - 0.5;
    let fy = uv.y * h as f32 - 0.5;
    let (x0, y0) = (fx.floor(), fy.floor());
    let (ax, ay) = (fx - x0, fy - y0);
    let (x0, y0) = (x0 as i64, y0 as i64);
    let t = |x, y| texel_of(wrap, w, h, data, x, y);
    let c0 = t(x0, y0).lerp(t(x0 + 1, y0), ax);
    let c1 = t(x0, y0 + 1).lerp(t(x0 + 1, y0 + 1), ax);
    c0.lerp(c1, ay)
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

    /// A smooth 64 × 64 texture: a slow sine in u times a slow cosine in v.
    fn smooth() -> Texels {
        let n = 64;
        let data = (0..n * n)
            .map(|i| {
                let (x, y) = ((i % n) as f32 + 0.5, (i / n) as f32 + 0.5);
                let a = (std::f32::consts::TAU * x / 64.0).sin();
                let b = (std::f32::consts::TAU * 2.0 * y / 64.0).cos();
                Rgb::new(0.5 + 0.4 * a, 0.5 + 0.4 * b, 0.5 + 0.2 * a * b)
            })
            .collect();
        Texels::new(n, n, data)
    }

    #[test]
    fn level_zero_is_the_point_lookup_and_a_wide_footprint_the_mean() {
        let t = smooth();
        for k in 0..50 {
            let uv = Vec2::new((k as f32 * 0.618).fract(), (k as f32 * 0.377).fract());
            // Narrower than a texel: exactly the point lookup.
            let fp = Footprint::boxed(Vec2::splat(0.3 / 64.0));
            assert_eq!(t.lookup_filtered(uv, &fp), t.lookup(uv));
            // Wider than the texture: the mean of every texel.
            let c = t.lookup_filtered(uv, &Footprint::boxed(Vec2::splat(2.0)));
            assert!((c - Rgb::splat(0.5)).abs().max_element() < 1e-4, "{c}");
        }
    }

    #[test]
    fn a_filtered_lookup_is_the_mean_of_point_lookups_over_its_footprint() {
        let t = smooth();
        // Half-widths of 3 texels (a 6-texel box) against 64² point lookups over the box.
        let h = Vec2::splat(3.0 / 64.0);
        let mut worst = 0.0f32;
        for k in 0..40 {
            let uv = Vec2::new((k as f32 * 0.618).fract(), (k as f32 * 0.377).fract());
            let got = t.lookup_filtered(uv, &Footprint::boxed(h));
            let n = 64;
            let mut mean = Rgb::ZERO;
            for i in 0..n * n {
                let (a, b) = ((i % n) as f32 + 0.5, (i / n) as f32 + 0.5);
                let p = uv + h * (2.0 * Vec2::new(a, b) / n as f32 - 1.0);
                mean += t.lookup(p);
            }
            mean /= (n * n) as f32;
            worst = worst.max((got - mean).abs().max_element());
        }
        // The texture spans 0.1 … 0.9; the pyramid's box is aligned to its texels, not centred.
        assert!(worst < 0.03, "largest difference {worst}");
    }

    #[test]
    fn bad_values_are_cleaned_and_bounded() {
        let t = Texels::new(2, 1, vec![Rgb::splat(f32::NAN), Rgb::new(-1.0, 2.0, 0.5)]);
        assert_eq!(t.max_value(), Rgb::new(0.0, 2.0, 0.5));
        assert!(t.lookup(Vec2::new(f32::NAN, 0.0)).is_finite());
        assert!(t.lookup(Vec2::new(1e30, -1e30)).is_finite());
    }
}
