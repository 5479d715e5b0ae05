//! Microsurfaces (the paper's §3 and §5): periodic height fields in µm from which Kirchhoff
//! lighting models are computed.
//!
//! Every microsurface is sampled on an `n` × `n` grid over a square periodic patch of side `size`
//! µm. Common parameters (any type): `size` (µm, default [`DEFAULT_SIZE`]) and `resolution`
//! (samples per side; default: the smallest multiple of 16 giving a spacing ≤ λ/4 for the
//! shortest wavelength). A spacing coarser than λ/4 is an error unless `check_spacing = false`.

pub mod flat;

use crate::plugin::{Entry, Registry};
use anyhow::Result;
use std::sync::Arc;

/// Default side of the periodic patch, in µm.
pub const DEFAULT_SIZE: f64 = 32.0;

/// A periodic height field: `h[j * n + i]` is the height (µm) at
/// (x, y) = (i · size / n, j · size / n); x runs along the surface tangent, y along the binormal.
#[derive(Clone, Debug, PartialEq)]
pub struct HeightField {
    /// Samples per side.
    pub n: usize,
    /// Side of the square patch, in µm.
    pub size: f64,
    /// Heights in µm, row-major (rows along y).
    pub h: Vec<f64>,
}

impl HeightField {
    /// Samples `f(x, y)` (µm → µm) at the grid points.
    pub fn from_fn(n: usize, size: f64, f: impl Fn(f64, f64) -> f64) -> HeightField {
        let d = size / n as f64;
        let mut h = Vec::with_capacity(n * n);
        for j in 0..n {
            for i in 0..n {
                h.push(f(i as f64 * d, j as f64 * d));
            }
        }
        HeightField { n, size, h }
    }

    /// Grid spacing in µm.
    pub fn spacing(&self) -> f64 {
        self.size / self.n as f64
    }

    /// The height at grid point (i, j), wrapping around the patch.
    #[inline]
    pub fn get(&self, i: isize, j: isize) -> f64 {
        let n = self.n as isize;
        self.h[(j.rem_euclid(n) * n + i.rem_euclid(n)) as usize]
    }

    /// Mean height.
    pub fn mean(&self) -> f64 {
        self.h.iter().sum::<f64>() / self.h.len() as f64
    }

    /// Root-mean-square deviation from the mean height.
    pub fn rms(&self) -> f64 {
        let m = self.mean();
        (self.h.iter().map(|x| (x - m) * (x - m)).sum::<f64>() / self.h.len() as f64).sqrt()
    }

    /// Largest |h − mean|.
    pub fn max_deviation(&self) -> f64 {
        let m = self.mean();
        self.h.iter().fold(0.0, |a, x| a.max((x - m).abs()))
    }

    /// Slopes (∂h/∂x, ∂h/∂y) at grid point (i, j) by periodic central differences.
    #[inline]
    pub fn slopes(&self, i: isize, j: isize) -> (f64, f64) {
        let d2 = 2.0 * self.spacing();
        (
            (self.get(i + 1, j) - self.get(i - 1, j)) / d2,
            (self.get(i, j + 1) - self.get(i, j - 1)) / d2,
        )
    }
}

/// The grid a microsurface is sampled on.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Grid {
    /// Samples per side.
    pub n: usize,
    /// Side of the patch, µm.
    pub size: f64,
}

/// A microsurface: a height function over a periodic patch, validated at load and sampled on
/// the grid the lighting model needs.
pub trait Microsurface: Send + Sync {
    /// Samples the surface on `grid` (periodic: h(x + size, y) = h(x, y)).
    fn sample(&self, grid: Grid) -> Result<HeightField>;
}

/// Shared handle to a microsurface.
pub type MicrosurfaceRef = Arc<dyn Microsurface>;

/// Every built-in microsurface, by scene name.
pub static MICROSURFACES: Registry<MicrosurfaceRef> = Registry {
    kind: "microsurface",
    entries: &[Entry {
        name: "flat",
        doc: "a perfectly flat patch",
        build: flat::build,
    }],
};

/// The default resolution for a patch of side `size` µm and shortest wavelength `lambda` µm:
/// the smallest multiple of 16 samples per side with a spacing of at most λ/4.
pub fn default_resolution(size: f64, lambda: f64) -> usize {
    let n = (4.0 * size / lambda).ceil() as usize;
    n.div_ceil(16).max(1) * 16
}
