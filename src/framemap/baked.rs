//! Baked frame maps: a map sampled once at load into a periodic texture over [0, 1)², looked up
//! bilinearly with wrap-around. The interpolated tangent and normal are re-orthonormalized by the
//! caller ([`super::perturb`]), so filtering never breaks the frame; where neighbouring texels
//! cancel (opposite tangents) the lookup is degenerate and falls back like any bad map value.

use super::{FrameMap, FrameMapRef};
use crate::math::{Vec2, Vec3};
use rayon::prelude::*;

/// A frame map sampled on a `width` × `height` grid of texel centres.
pub struct Baked {
    width: usize,
    height: usize,
    texels: Vec<(Vec3, Vec3)>,
}

impl Baked {
    /// Samples `map` (which must not need the point) at every texel centre, in parallel.
    pub fn from_map(map: &dyn FrameMap, width: usize, height: usize) -> Baked {
        let texels = (0..width * height)
            .into_par_iter()
            .map(|i| {
                let uv = Vec2::new(
                    ((i % width) as f32 + 0.5) / width as f32,
                    ((i / width) as f32 + 0.5) / height as f32,
                );
                map.eval(uv, Vec3::ZERO)
            })
            .collect();
        Baked {
            width,
            height,
            texels,
        }
    }

    /// Builds from precomputed texels (row-major, v rows), e.g. values computed by Lua.
    pub fn from_texels(width: usize, height: usize, texels: Vec<(Vec3, Vec3)>) -> Baked {
        assert_eq!(texels.len(), width * height, "texel count");
        Baked {
            width,
            height,
            texels,
        }
    }

    /// Wraps the baked texture as a shared frame map.
    pub fn into_ref(self) -> FrameMapRef {
        std::sync::Arc::new(self)
    }

    #[inline]
    fn texel(&self, x: i64, y: i64) -> (Vec3, Vec3) {
        let x = x.rem_euclid(self.width as i64) as usize;
        let y = y.rem_euclid(self.height as i64) as usize;
        self.texels[y * self.width + x]
    }
}

impl FrameMap for Baked {
    fn eval(&self, uv: Vec2, _p: Vec3) -> (Vec3, Vec3) {
        let fx = uv.x * self.width as f32 - 0.5;
        let fy = uv.y * self.height as f32 - 0.5;
        if !(fx.is_finite() && fy.is_finite()) {
            return (Vec3::ZERO, Vec3::ZERO);
        }
        let (x0, y0) = (fx.floor(), fy.floor());
        let (ax, ay) = (fx - x0, fy - y0);
        let (x0, y0) = (x0 as i64, y0 as i64);
        let (t00, n00) = self.texel(x0, y0);
        let (t10, n10) = self.texel(x0 + 1, y0);
        let (t01, n01) = self.texel(x0, y0 + 1);
        let (t11, n11) = self.texel(x0 + 1, y0 + 1);
        let lerp2 = |a: Vec3, b: Vec3, c: Vec3, d: Vec3| a.lerp(b, ax).lerp(c.lerp(d, ax), ay);
        (lerp2(t00, t10, t01, t11), lerp2(n00, n10, n01, n11))
    }
}
