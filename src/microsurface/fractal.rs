//! `fractal`: a random surface with a power-law (1/f^α) power spectrum and random phases.
//!
//! Parameters:
//! - `rms` (number > 0, µm, required): the rms height; the sampled heights are scaled so their
//!   rms is exactly this.
//! - `alpha` (number in (0, 6), default 2): α, the exponent of the 2D power spectrum
//!   S(f) ∝ |f|^−α (a profile along a line then falls as f^−(α−1) for α > 1).
//! - `seed` (integer in [0, 2⁵³], default 1): which realization.
//! - `cutoff` (number > 0, µm, optional): the shortest wavelength in the spectrum. Without it the
//!   spectrum runs up to the grid's Nyquist frequency (|f| ≤ resolution / (2 size)), so the
//!   surface depends on `resolution`; with it the surface is the same at every resolution that
//!   resolves the cutoff (resolution > 2 size / cutoff; a coarser grid is an error).
//!
//! Every lattice frequency f = (m, n)/size with 0 < |f| ≤ f_max gets amplitude |f|^−α/2 and a
//! uniform random phase keyed by (seed, m, n); the DC term is zero (mean height 0), the longest
//! wavelength is the patch side, and the field is a 2D inverse FFT.

use super::spectral::{synthesize, Rng};
use super::{location, num, Grid, HeightField, Microsurface, MicrosurfaceRef};
use crate::params::value::show_number;
use crate::params::Params;
use crate::params::{Entry, Param, Range, Type};
use anyhow::{anyhow, Result};
use num_complex::Complex64;
use std::f64::consts::TAU;
use std::sync::Arc;

/// A fractal (power-law spectrum) surface.
#[derive(Clone, Debug)]
pub struct Fractal {
    /// The rms height, µm.
    pub rms: f64,
    /// The spectral exponent α.
    pub alpha: f64,
    /// The seed of realization 0.
    pub seed: u64,
    /// The shortest wavelength, µm (`None`: the grid's Nyquist limit).
    pub cutoff: Option<f64>,
    at: String,
}

/// The registered plugin and its parameters.
pub const ENTRY: Entry<MicrosurfaceRef> = Entry {
    name: "fractal",
    doc: "a random surface with a 1/f^α power spectrum",
    params: &[
        Param::required("rms", Type::Number(Range::POSITIVE), "the rms height in µm"),
        Param::number(
            "alpha",
            Range::open(0.0, 6.0),
            2.0,
            "α, the exponent of the power spectrum S(f) ∝ |f|^−α",
        ),
        Param::integer("seed", super::SEED_RANGE, 1, "which realization"),
        Param::optional(
            "cutoff",
            Type::Number(Range::POSITIVE),
            "the shortest wavelength in the spectrum, µm (without it: the grid's Nyquist limit)",
        ),
    ],
    example: r#"{ type = "fractal", rms = 0.05, alpha = 2.5, size = 8 }"#,
    source: file!(),
    build,
};

/// Builds a [`Fractal`] surface from its parameters.
pub fn build(p: &mut Params) -> Result<MicrosurfaceRef> {
    let rms = p.number("rms")?;
    let alpha = p.number("alpha")?;
    let seed = p.integer("seed")? as u64;
    let cutoff = p.number_opt("cutoff")?;
    Ok(Arc::new(Fractal {
        rms,
        alpha,
        seed,
        cutoff,
        at: location(p, "cutoff"),
    }))
}

impl Fractal {
    /// A fractal surface with these parameters.
    pub fn new(rms: f64, alpha: f64, seed: u64, cutoff: Option<f64>) -> Fractal {
        Fractal {
            rms,
            alpha,
            seed,
            cutoff,
            at: "fractal.cutoff".into(),
        }
    }
}

impl Microsurface for Fractal {
    fn sample(&self, grid: Grid) -> Result<HeightField> {
        self.realization(grid, 0)
    }

    fn is_random(&self) -> bool {
        true
    }

    /// Isotropic statistics: mirror-symmetric across both axes.
    fn mirrors(&self) -> Option<[bool; 2]> {
        Some([true, true])
    }

    fn realization(&self, grid: Grid, index: u64) -> Result<HeightField> {
        let nyquist = grid.n as f64 / 2.0;
        let kmax = match self.cutoff {
            None => nyquist,
            Some(c) => {
                let k = grid.size / c;
                if k > nyquist {
                    return Err(anyhow!(
                        "{}: a cutoff of {} µm is not resolved by a grid spacing of {} µm; use \
                         resolution ≥ {}",
                        self.at,
                        show_number(c),
                        num(grid.size / grid.n as f64),
                        (2.0 * k).ceil()
                    ));
                }
                if k < 1.0 {
                    return Err(anyhow!(
                        "{}: a cutoff of {} µm leaves no wavelength that fits the patch of {} µm",
                        self.at,
                        show_number(c),
                        show_number(grid.size)
                    ));
                }
                k
            }
        };
        let half = -self.alpha / 2.0;
        let mut h = synthesize(grid.n, kmax, |m, n| {
            let amp = ((m * m + n * n) as f64).sqrt().powf(half);
            let phase = TAU * Rng::keyed(self.seed, m, n, index).uniform();
            Complex64::from_polar(amp, phase)
        });
        let field = HeightField {
            n: grid.n,
            size: grid.size,
            h: std::mem::take(&mut h),
        };
        let (mean, rms) = (field.mean(), field.rms());
        let scale = if rms > 0.0 { self.rms / rms } else { 0.0 };
        Ok(HeightField {
            h: field.h.iter().map(|z| (z - mean) * scale).collect(),
            ..field
        })
    }
}
