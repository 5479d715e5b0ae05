//! `gaussian`: a Gaussian random surface with correlation C(τ) = σ² exp(−τ²/T²) (the paper's
//! random rough surface; Beckmann & Spizzichino). Its slopes have rms √2·σ/T per axis, so it
//! lights like a Beckmann microfacet lobe of slope parameter m = 2σ/T in the rough limit.
//!
//! Parameters:
//! - `sigma` (number > 0, µm, required): σ, the rms height.
//! - `correlation` (number > 0, µm, required): T, the correlation length.
//! - `seed` (integer in [0, 2⁵³], default 1): which realization; the surface is a deterministic
//!   function of the seed.
//!
//! Generation: white Gaussian noise is filtered in the 2D Fourier domain by the power spectral
//! density S(f) = π σ² T² exp(−π² T² |f|²) (whose integral is σ²): the coefficient of lattice
//! frequency f = (m, n)/size is √(S(f))/size · (g₁ + i g₂)/√2 with g₁, g₂ standard normal (the
//! Fourier transform of spatial white noise has exactly this law), Hermitian so h is real, and the
//! field is a 2D inverse FFT (rows then columns). The noise is keyed by (seed, m, n) and every
//! frequency with |f| T ≤ 2 (S below 10⁻¹⁷ of its peak beyond) is kept, folded onto the grid bin it
//! aliases to, so the heights are exact point samples of one surface whatever the resolution.
//! The DC term (a random piston, irrelevant to scattering) is left out, so the mean height is 0
//! and the expected sample variance is σ² minus the DC share π σ² T² / size² (under 5% at the
//! smallest allowed patch, size = 8 T; 0.3% at size = 32 T).
//!
//! Errors: T must be resolved (T ≥ 2 grid spacings) and the patch must hold the correlation
//! (size ≥ 8 T).

use super::spectral::{synthesize, Rng};
use super::{location, num, Grid, HeightField, Microsurface, MicrosurfaceRef};
use crate::params::value::show_number;
use crate::params::Params;
use crate::params::{Entry, Param, Range, Type};
use anyhow::{anyhow, Result};
use num_complex::Complex64;
use std::f64::consts::PI;
use std::sync::Arc;

/// Frequencies with |f|·T above this are left out (S is below e^{−4π²} ≈ 7·10⁻¹⁸ of its peak).
const BAND: f64 = 2.0;

/// A Gaussian random surface.
#[derive(Clone, Debug)]
pub struct Gaussian {
    /// σ, µm.
    pub sigma: f64,
    /// T, µm.
    pub correlation: f64,
    /// The seed of realization 0.
    pub seed: u64,
    at: String,
}

/// The registered plugin and its parameters.
pub const ENTRY: Entry<MicrosurfaceRef> = Entry {
    name: "gaussian",
    doc: "a Gaussian random surface with correlation σ² exp(−τ²/T²)",
    params: &[
        Param::required(
            "sigma",
            Type::Number(Range::POSITIVE),
            "σ, the rms height in µm",
        ),
        Param::required(
            "correlation",
            Type::Number(Range::POSITIVE),
            "T, the correlation length in µm",
        ),
        Param::integer(
            "seed",
            super::SEED_RANGE,
            1,
            "which realization (the surface is a deterministic function of the seed)",
        ),
    ],
    example: r#"{ type = "gaussian", sigma = 0.05, correlation = 1, size = 8 }"#,
    source: file!(),
    build,
};

/// Builds a [`Gaussian`] surface from its parameters.
pub fn build(p: &mut Params) -> Result<MicrosurfaceRef> {
    let sigma = p.number("sigma")?;
    let correlation = p.number("correlation")?;
    let seed = p.integer("seed")? as u64;
    Ok(Arc::new(Gaussian {
        sigma,
        correlation,
        seed,
        at: location(p, "correlation"),
    }))
}

impl Gaussian {
    /// A Gaussian surface with these parameters.
    pub fn new(sigma: f64, correlation: f64, seed: u64) -> Gaussian {
        Gaussian {
            sigma,
            correlation,
            seed,
            at: "gaussian.correlation".into(),
        }
    }

    /// The power spectral density S(f) at |f| = `f` cycles/µm (µm⁴).
    pub fn psd(&self, f: f64) -> f64 {
        let (s, t) = (self.sigma, self.correlation);
        PI * s * s * t * t * (-PI * PI * t * t * f * f).exp()
    }

    fn check(&self, grid: Grid) -> Result<()> {
        let t = self.correlation;
        let d = grid.size / grid.n as f64;
        if t < 2.0 * d {
            return Err(anyhow!(
                "{}: a correlation length of {} µm is not resolved by a grid spacing of {} µm \
                 (T must span at least 2 spacings); use resolution ≥ {}",
                self.at,
                show_number(t),
                num(d),
                (2.0 * grid.size / t).ceil()
            ));
        }
        if grid.size < 8.0 * t {
            return Err(anyhow!(
                "{}: a patch of {} µm is too small for a correlation length of {} µm (size must \
                 be at least 8 T = {} µm)",
                self.at,
                show_number(grid.size),
                show_number(t),
                num(8.0 * t)
            ));
        }
        Ok(())
    }
}

impl Microsurface for Gaussian {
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
        self.check(grid)?;
        let l = grid.size;
        let kmax = BAND * l / self.correlation;
        let h = synthesize(grid.n, kmax, |m, n| {
            let f = ((m * m + n * n) as f64).sqrt() / l;
            let amp = (self.psd(f) / 2.0).sqrt() / l;
            let (g1, g2) = Rng::keyed(self.seed, m, n, index).normal_pair();
            Complex64::new(amp * g1, amp * g2)
        });
        Ok(HeightField {
            n: grid.n,
            size: l,
            h,
        })
    }
}
