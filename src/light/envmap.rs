//! Environment maps: radiance at infinity from a latitude–longitude image, in Mitsuba 3's
//! `envmap` orientation, importance-sampled by a piecewise-constant 2D distribution.
//!
//! - **Orientation** (local frame, before `to_world`): +y is up. A direction d maps to
//!   u = atan2(d.x, −d.z) / 2π (wrapped to [0, 1)) and v = acos(d.y) / π; u runs left to right
//!   across the image and v top to bottom, so the top row is the zenith.
//! - **Texels**: column i's values sit at u = (i + ½) / W (wrapping around), row j's at
//!   v = j / (H − 1) (the top and bottom rows are the poles); radiance is bilinear between them.
//! - **Sampling**: each bilinear cell (W in u, H − 1 in v) is chosen in proportion to its mean
//!   corner luminance times its solid angle, then uniformly in (u, v) within it; the density per
//!   solid angle is p(u, v) / (2π² sin θ).

use crate::math::distribution::Distribution2D;
use crate::math::{luminance, Rgb, Vec3, PI};
use glam::Mat3;

/// A latitude–longitude environment map.
pub struct Envmap {
    width: usize,
    height: usize,
    /// Radiance, row-major from the top row, times the light's `scale`.
    texels: Vec<Rgb>,
    /// Local → world (a rotation) and its inverse.
    to_world: Mat3,
    to_local: Mat3,
    dist: Distribution2D,
    /// ∫ L dω / 4π in luminance: the mean radiance over the sphere.
    mean: f32,
}

impl std::fmt::Debug for Envmap {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "Envmap({} × {})", self.width, self.height)
    }
}

impl Envmap {
    /// The map of `texels` (`width` × `height`, row-major from the top, linear RGB, already
    /// scaled), turned by the rotation `to_world`. Needs width ≥ 2 and height ≥ 2.
    pub fn new(width: usize, height: usize, texels: Vec<Rgb>, to_world: Mat3) -> Envmap {
        assert!(width >= 2 && height >= 2 && texels.len() == width * height);
        let texels: Vec<Rgb> = texels
            .into_iter()
            .map(|c| {
                if c.is_finite() {
                    c.max(Rgb::ZERO)
                } else {
                    Rgb::ZERO
                }
            })
            .collect();
        let (w, h) = (width, height);
        let lum: Vec<f32> = texels.iter().map(|&c| luminance(c)).collect();
        let band = PI / (h - 1) as f32;
        let mut weights = Vec::with_capacity(w * (h - 1));
        let mut mean = 0.0f64;
        for j in 0..h - 1 {
            // The solid angle of a cell, per unit of (u, v): 2π² sin θ averaged over the band.
            let (t0, t1) = (j as f32 * band, (j + 1) as f32 * band);
            let solid = (t0.cos() - t1.cos()).max(0.0) * 2.0 * PI / w as f32;
            for i in 0..w {
                let i1 = (i + 1) % w;
                let m = 0.25
                    * (lum[j * w + i]
                        + lum[j * w + i1]
                        + lum[(j + 1) * w + i]
                        + lum[(j + 1) * w + i1]);
                weights.push(m * solid);
                mean += (m * solid) as f64;
            }
        }
        Envmap {
            width: w,
            height: h,
            texels,
            to_world,
            to_local: to_world.transpose(),
            dist: Distribution2D::new(&weights, w, h - 1),
            mean: (mean / (4.0 * std::f64::consts::PI)) as f32,
        }
    }

    /// Image size (width, height).
    pub fn size(&self) -> (usize, usize) {
        (self.width, self.height)
    }

    /// The mean luminance over the sphere of directions.
    pub fn mean_luminance(&self) -> f32 {
        self.mean
    }

    /// Bytes held.
    pub fn bytes(&self) -> usize {
        self.texels.len() * 12 + self.dist.bytes()
    }

    /// (u, v) of a local unit direction.
    #[inline]
    fn uv(d: Vec3) -> (f32, f32) {
        let u = d.x.atan2(-d.z) * (0.5 / PI);
        let v = d.y.clamp(-1.0, 1.0).acos() / PI;
        (u - u.floor(), v)
    }

    /// The sampling grid's coordinates of (u, v): x in cells of u from the first column's
    /// centre, y in cells of v.
    #[inline]
    fn grid(&self, (u, v): (f32, f32)) -> (f32, f32) {
        let x = u * self.width as f32 - 0.5;
        (
            x.rem_euclid(self.width as f32),
            v * (self.height - 1) as f32,
        )
    }

    /// Radiance arriving from world direction `d` (any length).
    pub fn eval(&self, d: Vec3) -> Rgb {
        let Some(l) = (self.to_local * d).try_normalize() else {
            return Rgb::ZERO;
        };
        let (x, y) = self.grid(Self::uv(l));
        let (w, h) = (self.width, self.height);
        let ix = (x as usize).min(w - 1);
        let iy = (y as usize).min(h - 2);
        let (tx, ty) = (
            (x - ix as f32).clamp(0.0, 1.0),
            (y - iy as f32).clamp(0.0, 1.0),
        );
        let i1 = (ix + 1) % w;
        let t = &self.texels;
        let top = t[iy * w + ix] * (1.0 - tx) + t[iy * w + i1] * tx;
        let bottom = t[(iy + 1) * w + ix] * (1.0 - tx) + t[(iy + 1) * w + i1] * tx;
        top * (1.0 - ty) + bottom * ty
    }

    /// A world direction for `u` ∈ [0, 1)², its radiance and its density per solid angle;
    /// `None` where the density vanishes.
    pub fn sample(&self, u: (f32, f32)) -> Option<(Vec3, Rgb, f32)> {
        let ((sx, sy), p) = self.dist.sample(u);
        let (theta, phi) = (sy * PI, (sx + 0.5 / self.width as f32) * 2.0 * PI);
        let (st, ct) = theta.sin_cos();
        let (sp, cp) = phi.sin_cos();
        if !(st > 0.0 && p > 0.0) {
            return None;
        }
        let local = Vec3::new(sp * st, ct, -cp * st);
        let d = (self.to_world * local).normalize();
        let pdf = p / (2.0 * PI * PI * st);
        pdf.is_finite().then(|| (d, self.eval(d), pdf))
    }

    /// Density per solid angle with which [`Envmap::sample`] picks world direction `d`.
    pub fn pdf(&self, d: Vec3) -> f32 {
        let Some(l) = (self.to_local * d).try_normalize() else {
            return 0.0;
        };
        let st = (l.x * l.x + l.z * l.z).sqrt();
        if !(st > 0.0) {
            return 0.0;
        }
        let (x, y) = self.grid(Self::uv(l));
        let (w, h) = (self.width as f32, (self.height - 1) as f32);
        let p = self
            .dist
            .pdf(((x / w).min(1.0 - 1e-7), (y / h).min(1.0 - 1e-7)));
        p / (2.0 * PI * PI * st)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A map with a bright spot and a gradient, turned about x.
    fn map() -> Envmap {
        let (w, h) = (32, 17);
        let texels = (0..w * h)
            .map(|k| {
                let (i, j) = (k % w, k / w);
                let spot = if (10..13).contains(&i) && (4..6).contains(&j) {
                    50.0
                } else {
                    0.0
                };
                Rgb::new(0.2 + spot, 0.1 + 0.02 * j as f32, 0.3 + 0.01 * i as f32)
            })
            .collect();
        Envmap::new(w, h, texels, Mat3::from_rotation_x(0.4))
    }

    #[test]
    fn the_orientation_is_mitsubas() {
        // A map whose top rows are bright: light comes from local +y; to_world = identity.
        let (w, h) = (8, 5);
        let texels = (0..w * h)
            .map(|k| if k < w { Rgb::ONE } else { Rgb::ZERO })
            .collect();
        let m = Envmap::new(w, h, texels, Mat3::IDENTITY);
        assert_eq!(m.eval(Vec3::Y), Rgb::ONE);
        assert_eq!(m.eval(-Vec3::Y), Rgb::ZERO);
        // Column i sits at φ = 2π (i + ½) / W, with d = (sin φ sin θ, cos θ, −cos φ sin θ).
        let (w, h) = (4, 3);
        let texels = (0..w * h).map(|k| Rgb::splat((k % w) as f32)).collect();
        let m = Envmap::new(w, h, texels, Mat3::IDENTITY);
        for i in 0..4 {
            let phi = 2.0 * PI * (i as f32 + 0.5) / 4.0;
            let d = Vec3::new(phi.sin(), 0.0, -phi.cos());
            assert!(
                (m.eval(d).x - i as f32).abs() < 1e-4,
                "column {i}: {}",
                m.eval(d)
            );
        }
    }

    #[test]
    fn the_density_integrates_to_one_and_matches_sampling() {
        let m = map();
        // ∫ pdf dω = 1 and ∫ L dω / 4π = mean, by a fine Fibonacci lattice over the sphere.
        let n = 400_000;
        let (mut total, mut mean) = (0.0f64, 0.0f64);
        for k in 0..n {
            let z = 1.0 - (2.0 * k as f64 + 1.0) / n as f64;
            let r = (1.0 - z * z).sqrt();
            let phi = k as f64 * 2.399_963_229_728_653;
            let d = Vec3::new((r * phi.cos()) as f32, (r * phi.sin()) as f32, z as f32);
            total += m.pdf(d) as f64;
            mean += luminance(m.eval(d)) as f64;
        }
        let total = total * 4.0 * std::f64::consts::PI / n as f64;
        assert!((total - 1.0).abs() < 0.01, "∫ pdf = {total}");
        let mean = mean / n as f64;
        assert!(
            (mean - m.mean_luminance() as f64).abs() < 0.02 * mean,
            "{mean} vs {}",
            m.mean_luminance()
        );
        // Samples report the density `pdf` gives their direction, and the radiance `eval` does.
        let mut x = 0x9e37_79b9u32;
        let mut next = || {
            x ^= x << 13;
            x ^= x >> 17;
            x ^= x << 5;
            (x >> 8) as f32 / (1u32 << 24) as f32
        };
        // The estimator ∫ L dω ≈ mean of L / pdf converges to 4π · mean.
        let (mut est, mut off) = (0.0f64, 0);
        let count = 200_000;
        for _ in 0..count {
            let (d, l, p) = m.sample((next(), next())).expect("a sample");
            // Directions on a cell edge may round into the neighbour cell.
            off += usize::from((p - m.pdf(d)).abs() > 2e-3 * p);
            assert_eq!(l, m.eval(d));
            est += luminance(l) as f64 / p as f64;
        }
        assert!(off < count / 1000, "{off} samples whose pdf disagrees");
        let est = est / count as f64 / (4.0 * std::f64::consts::PI);
        assert!((est - mean).abs() < 0.02 * mean, "{est} vs {mean}");
    }
}
