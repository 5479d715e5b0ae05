//! `gaussian`: a Gaussian random surface with correlation C(τ) = σ² exp(−τ²/T²) (the paper's
//! random rough surface; Beckmann & Spizzichino). Its slopes have rms √2·σ/T per axis, so it
//! lights like a Beckmann microfacet lobe of slope parameter m = 2σ/T in the rough limit.
//! With two correlation lengths, C(τ) = σ² exp(−τx²/Tx² − τy²/Ty²): a long Tx along the tangent
//! (x) and a short Ty across it make random grooves, brushed metal — slopes of rms √2·σ/Tx
//! along the grooves and √2·σ/Ty across them, so the highlight stretches across the grooves.
//!
//! Parameters:
//! - `sigma` (number > 0, µm, required): σ, the rms height.
//! - `correlation` (number > 0 or {Tx, Ty}, µm, required): T, the correlation length; a pair
//!   gives it along the tangent (x) and across it (y).
//! - `seed` (integer in [0, 2⁵³], default 1): which realization; the surface is a deterministic
//!   function of the seed.
//!
//! Generation: white Gaussian noise is filtered in the 2D Fourier domain by the power spectral
//! density S(f) = π σ² T² exp(−π² T² |f|²) (whose integral is σ²; with two lengths
//! S(f) = π σ² Tx Ty exp(−π² (Tx² fx² + Ty² fy²))): the coefficient of lattice
//! frequency f = (m, n)/size is √(S(f))/size · (g₁ + i g₂)/√2 with g₁, g₂ standard normal (the
//! Fourier transform of spatial white noise has exactly this law), Hermitian so h is real, and the
//! field is a 2D inverse FFT (rows then columns). The noise is keyed by (seed, m, n) and every
//! frequency with |f| T ≤ 2 (each axis scaled by its own T; S below 10⁻¹⁷ of its peak beyond) is kept, folded onto the grid bin it
//! aliases to, so the heights are exact point samples of one surface whatever the resolution.
//! The DC term (a random piston, irrelevant to scattering) is left out, so the mean height is 0
//! and the expected sample variance is σ² minus the DC share π σ² Tx Ty / size² (under 5% at the
//! smallest allowed patch, size = 8 T; 0.3% at size = 32 T).
//!
//! Errors: each T must be resolved (T ≥ 2 grid spacings) and the patch must hold each
//! correlation (size ≥ 8 T).

use super::spectral::{synthesize, Rng};
use super::{location, num, Grid, HeightField, Microsurface, MicrosurfaceRef};
use crate::params::value::show_number;
use crate::params::value::Value;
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
    /// T along x (the tangent) and along y, µm (equal when isotropic).
    pub correlation: [f64; 2],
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
            Type::OneOf(&[Type::Number(Range::POSITIVE), Type::Numbers(2, "{Tx, Ty}")]),
            "T, the correlation length in µm, or {along the tangent, across it} (grooves)",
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
    let at = location(p, "correlation");
    let correlation = match p.peek("correlation") {
        Some(Value::List(_)) => {
            let t = p.numbers("correlation")?.unwrap_or_default();
            if !t.iter().all(|&t| t > 0.0) {
                return Err(anyhow!(
                    "{at}: both correlation lengths must be > 0 µm, not {{{}, {}}}",
                    show_number(t[0]),
                    show_number(t[1])
                ));
            }
            [t[0], t[1]]
        }
        _ => [p.number("correlation")?; 2],
    };
    let seed = p.integer("seed")? as u64;
    Ok(Arc::new(Gaussian {
        sigma,
        correlation,
        seed,
        at,
    }))
}

impl Gaussian {
    /// An isotropic Gaussian surface with these parameters.
    pub fn new(sigma: f64, correlation: f64, seed: u64) -> Gaussian {
        Gaussian::grooved(sigma, [correlation; 2], seed)
    }

    /// A Gaussian surface with correlation lengths `correlation` along x and y.
    pub fn grooved(sigma: f64, correlation: [f64; 2], seed: u64) -> Gaussian {
        Gaussian {
            sigma,
            correlation,
            seed,
            at: "gaussian.correlation".into(),
        }
    }

    /// The power spectral density S(f) at f = (`fx`, `fy`) cycles/µm (µm⁴).
    pub fn psd(&self, fx: f64, fy: f64) -> f64 {
        let (s, [tx, ty]) = (self.sigma, self.correlation);
        let e = (tx * fx).powi(2) + (ty * fy).powi(2);
        PI * s * s * tx * ty * (-PI * PI * e).exp()
    }

    fn check(&self, grid: Grid) -> Result<()> {
        let [tx, ty] = self.correlation;
        self.check_length(grid, tx.min(ty))?;
        self.check_length(grid, tx.max(ty))
    }

    fn check_length(&self, grid: Grid, t: f64) -> Result<()> {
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

    /// Statistics even in x and in y: mirror-symmetric across both axes.
    fn mirrors(&self) -> Option<[bool; 2]> {
        Some([true, true])
    }

    fn realization(&self, grid: Grid, index: u64) -> Result<HeightField> {
        self.check(grid)?;
        let l = grid.size;
        let [tx, ty] = self.correlation;
        let kmax = BAND * l / tx.min(ty);
        let h = synthesize(grid.n, kmax, |m, n| {
            let (fx, fy) = (m as f64 / l, n as f64 / l);
            if (fx * tx).powi(2) + (fy * ty).powi(2) > BAND * BAND {
                return Complex64::new(0.0, 0.0);
            }
            let amp = (self.psd(fx, fy) / 2.0).sqrt() / l;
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
