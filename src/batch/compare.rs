//! Image error between two job outputs, for reports (`batch.compare(a, b)`): RMSE over all
//! channels, the RMSE relative to the reference's RMS, the mean and the largest absolute
//! difference, in linear light. Compare `.exr` outputs: 8-bit PNGs add quantization error.

use crate::film::Image;
use anyhow::{bail, Result};

/// Differences of an image against a reference.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Error {
    /// Root mean square difference over pixels and channels.
    pub rmse: f64,
    /// `rmse` divided by the reference's root mean square value.
    pub rel_rmse: f64,
    /// Mean absolute difference.
    pub mean_abs: f64,
    /// Largest absolute difference.
    pub max_abs: f64,
}

/// The error of `img` against `reference` (same size).
pub fn error(img: &Image, reference: &Image) -> Result<Error> {
    if (img.width, img.height) != (reference.width, reference.height) {
        bail!(
            "cannot compare a {}x{} image with a {}x{} reference",
            img.width,
            img.height,
            reference.width,
            reference.height
        );
    }
    let (mut se, mut sr, mut sa, mut ma) = (0.0f64, 0.0f64, 0.0f64, 0.0f64);
    for (a, b) in img.pixels.iter().zip(&reference.pixels) {
        for k in 0..3 {
            let (x, r) = (a[k] as f64, b[k] as f64);
            let d = x - r;
            se += d * d;
            sr += r * r;
            sa += d.abs();
            ma = ma.max(d.abs());
        }
    }
    let n = (img.pixels.len() * 3).max(1) as f64;
    let rmse = (se / n).sqrt();
    let rms = (sr / n).sqrt();
    Ok(Error {
        rmse,
        rel_rmse: if rms > 0.0 { rmse / rms } else { 0.0 },
        mean_abs: sa / n,
        max_abs: ma,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::math::Rgb;

    #[test]
    fn known_differences() {
        let mut a = Image::new(2, 1);
        let mut b = Image::new(2, 1);
        a.pixels = vec![Rgb::splat(1.0), Rgb::splat(3.0)];
        b.pixels = vec![Rgb::splat(1.0), Rgb::splat(1.0)];
        let e = error(&a, &b).unwrap();
        assert!((e.rmse - 2f64.sqrt()).abs() < 1e-12);
        assert!((e.rel_rmse - 2f64.sqrt()).abs() < 1e-12);
        assert_eq!((e.mean_abs, e.max_abs), (1.0, 2.0));
        assert_eq!(error(&b, &b).unwrap().rmse, 0.0);
        assert!(error(&a, &Image::new(1, 2)).is_err());
    }
}
