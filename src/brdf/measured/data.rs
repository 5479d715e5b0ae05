//! The fields of an RGL measured material (Dupuy & Jakob 2018), checked: [`Rgl::from_tensor`]
//! validates a [`TensorFile`] against the layout `docs/measured.md` describes and
//! [`Rgl::to_tensor`] writes one. Spectral files are turned into RGB here ([`Rgl::rgb`]).

use super::tensor::{Dtype, Field, TensorFile};
use crate::math::spectrum::{cie_xyz, xyz_to_srgb};
use anyhow::{bail, Result};

/// The colour values of a material: RGB, or spectra at some wavelengths.
#[derive(Clone, Debug, PartialEq)]
pub enum Colors {
    /// `rgb`: `[φi][θi][3][n][n]`.
    Rgb(Vec<f32>),
    /// `spectra`: `[φi][θi][λ][n][n]` with `wavelengths` (nm).
    Spectral {
        /// The wavelengths in nanometres, increasing.
        wavelengths: Vec<f32>,
        /// The values.
        values: Vec<f32>,
    },
}

/// A measured material's tables, with their shapes checked against each other.
#[derive(Clone, Debug, PartialEq)]
pub struct Rgl {
    /// `description`: free text.
    pub description: String,
    /// `jacobian`: whether the colour values are divided by D(m) / (4 σ(wi)).
    pub jacobian: bool,
    /// `theta_i`: incident elevations of the slices (radians, increasing).
    pub theta_i: Vec<f32>,
    /// `phi_i`: incident azimuths of the slices (radians, increasing).
    pub phi_i: Vec<f32>,
    /// `ndf`: D(m) on a `[φ][θ]` grid of (u_θ, u_φ) ∈ [0, 1]², as (rows, columns, values).
    pub ndf: (usize, usize, Vec<f32>),
    /// `sigma`: the projected microfacet area σ(w) on a `[φ][θ]` grid, like `ndf`.
    pub sigma: (usize, usize, Vec<f32>),
    /// `vndf`: per slice, the density of the half vector's (u_θ, u_φ): (rows, columns, values).
    pub vndf: (usize, usize, Vec<f32>),
    /// `luminance`: per slice, the sampling density over the unit square (n × n values).
    pub luminance: Vec<f32>,
    /// The side n of the luminance and colour grids.
    pub n: usize,
    /// `rgb` or `spectra` + `wavelengths`.
    pub colors: Colors,
}

/// A field that must be there, with a message naming it.
fn field<'a>(t: &'a TensorFile, label: &str, name: &str) -> Result<&'a Field> {
    t.get(name)
        .ok_or_else(|| anyhow::anyhow!("{label}: missing field \"{name}\" (not an RGL material?)"))
}

fn show(shape: &[usize]) -> String {
    let s: Vec<String> = shape.iter().map(|d| d.to_string()).collect();
    format!("[{}]", s.join(", "))
}

/// A float field of rank `rank` whose values are finite (and ≥ 0 when `non_negative`).
fn floats(
    t: &TensorFile,
    label: &str,
    name: &str,
    rank: usize,
    non_negative: bool,
) -> Result<(Vec<usize>, Vec<f32>)> {
    let f = field(t, label, name)?;
    if f.shape.len() != rank {
        bail!(
            "{label}: field \"{name}\" has shape {}; expected {rank} dimensions",
            show(&f.shape)
        );
    }
    let Some(v) = f.to_f32() else {
        bail!(
            "{label}: field \"{name}\" holds {}; expected float32",
            f.dtype.name()
        );
    };
    if let Some(k) = v
        .iter()
        .position(|x| !x.is_finite() || (non_negative && *x < 0.0))
    {
        bail!(
            "{label}: field \"{name}\" has the value {} at element {k}; expected finite{}",
            v[k],
            if non_negative { ", ≥ 0" } else { "" }
        );
    }
    Ok((f.shape.clone(), v))
}

/// A 1D increasing list of angles within [lo, hi] radians.
fn angles(t: &TensorFile, label: &str, name: &str, lo: f32, hi: f32) -> Result<Vec<f32>> {
    let (shape, v) = floats(t, label, name, 1, false)?;
    if shape[0] == 0 {
        bail!("{label}: field \"{name}\" is empty");
    }
    let tol = 1e-4;
    if !v.windows(2).all(|w| w[0] < w[1]) || v[0] < lo - tol || v[v.len() - 1] > hi + tol {
        bail!(
            "{label}: field \"{name}\" must increase within [{lo:.4}, {hi:.4}] radians; got {v:?}"
        );
    }
    Ok(v)
}

fn expect_shape(label: &str, name: &str, got: &[usize], want: &[usize]) -> Result<()> {
    if got != want {
        bail!(
            "{label}: field \"{name}\" has shape {}; expected {} (from phi_i, theta_i and the \
             other tables)",
            show(got),
            show(want)
        );
    }
    Ok(())
}

/// A 2D grid field of at least 2 × 2.
fn grid(t: &TensorFile, label: &str, name: &str) -> Result<(usize, usize, Vec<f32>)> {
    let (shape, v) = floats(t, label, name, 2, true)?;
    if shape[0] < 2 || shape[1] < 2 {
        bail!(
            "{label}: field \"{name}\" has shape {}; expected at least [2, 2]",
            show(&shape)
        );
    }
    Ok((shape[0], shape[1], v))
}

impl Rgl {
    /// The material in a tensor file; `label` (the file) starts every error.
    pub fn from_tensor(t: &TensorFile, label: &str) -> Result<Rgl> {
        let desc = field(t, label, "description")?;
        if desc.dtype != Dtype::U8 || desc.shape.len() != 1 {
            bail!("{label}: field \"description\" must be a uint8 string");
        }
        let description = String::from_utf8_lossy(&desc.bytes).into_owned();
        let jac = field(t, label, "jacobian")?;
        if jac.dtype != Dtype::U8 || jac.shape != [1] {
            bail!(
                "{label}: field \"jacobian\" must be one uint8; got {} {}",
                jac.dtype.name(),
                show(&jac.shape)
            );
        }
        let pi = std::f32::consts::PI;
        let theta_i = angles(t, label, "theta_i", 0.0, 0.5 * pi)?;
        let phi_i = angles(t, label, "phi_i", -pi, pi)?;
        let (np, nt) = (phi_i.len(), theta_i.len());
        let ndf = grid(t, label, "ndf")?;
        let sigma = grid(t, label, "sigma")?;
        let (vs, vndf) = floats(t, label, "vndf", 4, true)?;
        if vs[0] != np || vs[1] != nt || vs[2] < 2 || vs[3] < 2 {
            bail!(
                "{label}: field \"vndf\" has shape {}; expected [{np}, {nt}, rows ≥ 2, columns ≥ 2] \
                 (phi_i has {np} values, theta_i {nt})",
                show(&vs)
            );
        }
        let (ls, luminance) = floats(t, label, "luminance", 4, true)?;
        let n = ls[2];
        if n < 2 {
            bail!(
                "{label}: field \"luminance\" has shape {}; expected [{np}, {nt}, n, n], n ≥ 2",
                show(&ls)
            );
        }
        expect_shape(label, "luminance", &ls, &[np, nt, n, n])?;
        let colors = if t.get("wavelengths").is_some() {
            let (ws, wavelengths) = floats(t, label, "wavelengths", 1, false)?;
            if ws[0] == 0 || !wavelengths.windows(2).all(|w| w[0] < w[1]) {
                bail!("{label}: field \"wavelengths\" must be a non-empty increasing list (nm)");
            }
            let (ss, values) = floats(t, label, "spectra", 5, false)?;
            expect_shape(label, "spectra", &ss, &[np, nt, ws[0], n, n])?;
            Colors::Spectral {
                wavelengths,
                values,
            }
        } else {
            if t.get("rgb").is_none() && t.get("spectra").is_some() {
                bail!("{label}: missing field \"wavelengths\" (the file has \"spectra\")");
            }
            let (rs, values) = floats(t, label, "rgb", 5, false)?;
            expect_shape(label, "rgb", &rs, &[np, nt, 3, n, n])?;
            Colors::Rgb(values)
        };
        let rgl = Rgl {
            description,
            jacobian: jac.bytes[0] != 0,
            theta_i,
            phi_i,
            ndf,
            sigma,
            vndf: (vs[2], vs[3], vndf),
            luminance,
            n,
            colors,
        };
        rgl.reduction()
            .map_err(|e| anyhow::anyhow!("{label}: {e}"))?;
        Ok(rgl)
    }

    /// The tensor file of these tables (the field order of the RGL files).
    pub fn to_tensor(&self) -> TensorFile {
        let (np, nt, n) = (self.phi_i.len(), self.theta_i.len(), self.n);
        let mut t = TensorFile::new();
        t.insert("description", Field::u8s(self.description.as_bytes()));
        t.insert("jacobian", Field::u8s(&[self.jacobian as u8]));
        t.insert("theta_i", Field::f32s(&[nt], &self.theta_i));
        t.insert("phi_i", Field::f32s(&[np], &self.phi_i));
        t.insert("ndf", Field::f32s(&[self.ndf.0, self.ndf.1], &self.ndf.2));
        t.insert(
            "sigma",
            Field::f32s(&[self.sigma.0, self.sigma.1], &self.sigma.2),
        );
        t.insert(
            "vndf",
            Field::f32s(&[np, nt, self.vndf.0, self.vndf.1], &self.vndf.2),
        );
        t.insert("luminance", Field::f32s(&[np, nt, n, n], &self.luminance));
        match &self.colors {
            Colors::Rgb(v) => t.insert("rgb", Field::f32s(&[np, nt, 3, n, n], v)),
            Colors::Spectral {
                wavelengths,
                values,
            } => {
                t.insert(
                    "spectra",
                    Field::f32s(&[np, nt, wavelengths.len(), n, n], values),
                );
                t.insert(
                    "wavelengths",
                    Field::f32s(&[wavelengths.len()], wavelengths),
                );
            }
        }
        t
    }

    /// Whether the material is isotropic: at most two incident azimuths, and half-vector azimuths
    /// measured from the incident one.
    pub fn isotropic(&self) -> bool {
        self.phi_i.len() <= 2
    }

    /// The symmetry the azimuth range implies: 1 (phi_i spans 360°), 2 (180°: f is unchanged by
    /// a half turn of both directions) or 4 (90°: unchanged by mirroring x or y); 1 for isotropic
    /// files.
    pub fn reduction(&self) -> Result<u32> {
        if self.isotropic() {
            return Ok(1);
        }
        let span = (self.phi_i[self.phi_i.len() - 1] - self.phi_i[0]) as f64;
        let r = (2.0 * std::f64::consts::PI / span).round();
        if ![1.0, 2.0, 4.0].contains(&r) {
            bail!(
                "field \"phi_i\" spans {:.1}°; expected 360°, 180° or 90°",
                span.to_degrees()
            );
        }
        Ok(r as u32)
    }

    /// The colour values as linear sRGB, `[φi][θi][3][n][n]`: as stored, or each spectrum
    /// integrated against the CIE 1931 matching functions (trapezoid weights over the given
    /// wavelengths, each channel's weights summing to 1 so a flat spectrum is grey).
    pub fn rgb(&self) -> Vec<f32> {
        match &self.colors {
            Colors::Rgb(v) => v.clone(),
            Colors::Spectral {
                wavelengths,
                values,
            } => {
                let w = spectral_weights(wavelengths);
                let plane = self.n * self.n;
                let nl = wavelengths.len();
                let slices = self.phi_i.len() * self.theta_i.len();
                let mut out = vec![0.0f32; slices * 3 * plane];
                for s in 0..slices {
                    for c in 0..3 {
                        for k in 0..plane {
                            let v: f64 = (0..nl)
                                .map(|l| w[l][c] * values[(s * nl + l) * plane + k] as f64)
                                .sum();
                            out[(s * 3 + c) * plane + k] = v as f32;
                        }
                    }
                }
                out
            }
        }
    }
}

/// RGB weights of each wavelength (nm): rgb_c = Σ_l w[l][c] · value_l.
pub fn spectral_weights(wavelengths: &[f32]) -> Vec<[f64; 3]> {
    let n = wavelengths.len();
    if n == 1 {
        return vec![[1.0; 3]];
    }
    let lam = |k: usize| wavelengths[k] as f64;
    let raw: Vec<[f64; 3]> = (0..n)
        .map(|k| {
            let lo = if k == 0 {
                lam(0)
            } else {
                0.5 * (lam(k - 1) + lam(k))
            };
            let hi = if k + 1 == n {
                lam(n - 1)
            } else {
                0.5 * (lam(k) + lam(k + 1))
            };
            let c = xyz_to_srgb(cie_xyz(lam(k)));
            [c[0] * (hi - lo), c[1] * (hi - lo), c[2] * (hi - lo)]
        })
        .collect();
    let mut sum = [0.0; 3];
    for r in &raw {
        for c in 0..3 {
            sum[c] += r[c];
        }
    }
    raw.iter()
        .map(|r| {
            let f = |c: usize| if sum[c] != 0.0 { r[c] / sum[c] } else { 0.0 };
            [f(0), f(1), f(2)]
        })
        .collect()
}
