//! The fast path of eq. 5 for a periodic patch (design §3): with constant R, integration by parts
//! gives ρ = R · F3 · (1/A) ∫ exp(i v·s) dx dy, and on a periodic tile of side L only the
//! diffraction orders v_xy = 2π (m, n) / L carry power. For each order the integral is
//! Σ_k (i v_z)^k / k! · H_k(m, n) with H_k the DFT of (h − mean)^k: N + 1 FFTs per surface serve
//! every incident direction and every v_z. Per order: Fresnel R at cos θd = |v| / 2k, power
//! fraction P = |ρ|² cos θ1 / cos θ2.
//!
//! Only the orders that can carry power keep their terms: a first streaming pass over k bounds
//! every order, a second keeps the terms of the active ones (a grating or threads has a few rows
//! of orders, so a series costs kilobytes instead of k_max full spectra). Two real powers share
//! one complex FFT.

use super::fresnel::Reflectance;
use crate::microsurface::HeightField;
use glam::DVec3;
use num_complex::Complex64;
use rayon::prelude::*;
use rustfft::{Fft, FftPlanner};
use std::sync::Arc;

/// Largest x = max|v_z| · max|h − mean| the series is trusted for (its terms cancel to a relative
/// error of about ε·eˣ).
pub const MAX_SERIES_X: f64 = 22.0;

/// The series terms H_k(m, n) / k! of the orders that can carry power, among |m|, |n| ≤ `half`
/// (the propagating orders).
pub struct Series {
    /// Samples per side of the height field.
    n: usize,
    /// Side of the patch, µm.
    size: f64,
    /// Largest lattice index considered.
    half: i64,
    /// Terms per order (k = 0 ..= k_max).
    len: usize,
    /// The orders that can carry power, (m, n) sorted by (n, m): those whose bound
    /// Σ_k |v_z|^k |T_k| for the largest |v_z| reaches [`ACTIVE_FLOOR`] (most orders of smooth
    /// surfaces carry none).
    active: Vec<(i64, i64)>,
    /// terms[a · len + k] = H_k(m, n) / k! of active order a (order-major, for Horner).
    terms: Vec<Complex64>,
}

/// Orders whose amplitude bound is below this are skipped (their power is < 1e-14 · F3²).
const ACTIVE_FLOOR: f64 = 1e-7;

/// The spectra of the powers u^k of a real n × n field u, restricted to the lattice block
/// |m|, |n| ≤ `half`, two powers per complex 2D FFT (u^k + i u^{k+1}, separated by Hermitian
/// symmetry). Rows are transformed in full, columns only where the block needs them.
struct PowerSpectra {
    n: usize,
    half: i64,
    u: Vec<f64>,
    /// The grid index of each block index: (−m) mod n for m = −half ..= half (exp(+i v·s) with
    /// v_x x_i = 2π m i / N is the forward DFT at index −m).
    index: Vec<usize>,
    fft: Arc<dyn Fft<f64>>,
}

impl PowerSpectra {
    fn new(n: usize, half: i64, u: Vec<f64>) -> PowerSpectra {
        let index = (-half..=half)
            .map(|m| (-m).rem_euclid(n as i64) as usize)
            .collect();
        let fft = FftPlanner::new().plan_fft_forward(n);
        PowerSpectra {
            n,
            half,
            u,
            index,
            fft,
        }
    }

    /// Side of the block.
    fn side(&self) -> usize {
        (2 * self.half + 1) as usize
    }

    /// Calls `f(k, block)` for k = 0 ..= k_max in order, with
    /// block[(n + half) · side + (m + half)] = DFT[u^k] at order (m, n), divided by n².
    fn for_each(&self, k_max: usize, mut f: impl FnMut(usize, &[Complex64])) {
        let (n, side) = (self.n, self.side());
        let zero = Complex64::new(0.0, 0.0);
        let mut p = vec![1.0f64; n * n];
        let mut z = vec![zero; n * n];
        let mut cols = vec![zero; side * n];
        let mut block = vec![zero; side * side];
        let mut second = vec![zero; side * side];
        let scale = 1.0 / (n * n) as f64;
        let fft = &self.fft;
        let scratch = || vec![zero; fft.get_inplace_scratch_len()];
        let mut k = 0;
        while k <= k_max {
            let pair = k < k_max;
            // z = u^k + i u^{k+1}; p moves on to u^{k+2}.
            for ((zi, pi), ui) in z.iter_mut().zip(p.iter_mut()).zip(&self.u) {
                let a = *pi;
                let b = a * ui;
                *zi = Complex64::new(a, if pair { b } else { 0.0 });
                *pi = if pair { b * ui } else { b };
            }
            z.par_chunks_mut(n)
                .for_each_init(scratch, |s, row| fft.process_with_scratch(row, s));
            let (zr, index) = (&z, &self.index);
            cols.par_chunks_mut(n)
                .enumerate()
                .for_each_init(scratch, |s, (c, col)| {
                    let i = index[c];
                    for (j, x) in col.iter_mut().enumerate() {
                        *x = zr[j * n + i];
                    }
                    fft.process_with_scratch(col, s);
                });
            for (bn, &j) in self.index.iter().enumerate() {
                for bm in 0..side {
                    block[bn * side + bm] = cols[bm * n + j] * scale;
                }
            }
            if !pair {
                f(k, &block);
                break;
            }
            // The block is symmetric about its centre: entry `last − q` is order −(m, n).
            // A(f) = (Z(f) + conj Z(−f)) / 2, B(f) = (Z(f) − conj Z(−f)) / 2i.
            let last = side * side - 1;
            for q in 0..=last {
                second[q] = (block[q] - block[last - q].conj()) * Complex64::new(0.0, -0.5);
            }
            for q in 0..=last / 2 {
                let (zf, zm) = (block[q], block[last - q]);
                block[q] = (zf + zm.conj()) * 0.5;
                block[last - q] = (zm + zf.conj()) * 0.5;
            }
            f(k, &block);
            f(k + 1, &second);
            k += 2;
        }
    }
}

impl Series {
    /// Terms for `hf`, good for |v_z| ≤ `max_vz` (µm⁻¹) and orders |m|, |n| ≤ `half`; `None` if
    /// the series would not converge in f64 (x > [`MAX_SERIES_X`]).
    pub fn new(hf: &HeightField, max_vz: f64, half: usize) -> Option<Series> {
        let mean = hf.mean();
        let dev = hf.max_deviation();
        let x = max_vz * dev;
        if x > MAX_SERIES_X {
            return None;
        }
        let k_max = (std::f64::consts::E * x + 10.0).ceil() as usize;
        let n = hf.n;
        let half = (half as i64).min((n as i64 - 1) / 2);
        // u = (h − mean) / max|h − mean| ∈ [−1, 1] and T_k = max_dev^k / k! · DFT[u^k] (the
        // two powers sharing an FFT then have comparable magnitudes).
        let unit = if dev > 0.0 { dev } else { 1.0 };
        let u: Vec<f64> = hf.h.iter().map(|h| (h - mean) / unit).collect();
        let spectra = PowerSpectra::new(n, half, u);
        let side = spectra.side();
        let mut scales = Vec::with_capacity(k_max + 1);
        let mut s = 1.0;
        for k in 0..=k_max {
            if k > 0 {
                s *= unit / k as f64;
            }
            scales.push(s);
        }
        // Pass 1: the bound of every order.
        let mut bound = vec![0.0f64; side * side];
        spectra.for_each(k_max, |k, block| {
            let w = scales[k] * max_vz.powi(k as i32);
            bound
                .iter_mut()
                .zip(block)
                .for_each(|(b, t)| *b += w * t.norm_sqr().sqrt());
        });
        let mut active = Vec::new();
        let mut slots = Vec::new();
        for nn in -half..=half {
            for m in -half..=half {
                let q = ((nn + half) as usize) * side + (m + half) as usize;
                if bound[q] >= ACTIVE_FLOOR {
                    active.push((m, nn));
                    slots.push(q);
                }
            }
        }
        drop(bound);
        // Pass 2: the terms of the active orders.
        let len = k_max + 1;
        let mut terms = vec![Complex64::new(0.0, 0.0); active.len() * len];
        if !active.is_empty() {
            spectra.for_each(k_max, |k, block| {
                for (a, &q) in slots.iter().enumerate() {
                    terms[a * len + k] = block[q] * scales[k];
                }
            });
        }
        Some(Series {
            n,
            size: hf.size,
            half,
            len,
            active,
            terms,
        })
    }

    /// The terms of active order `a`.
    fn terms_of(&self, a: usize) -> &[Complex64] {
        &self.terms[a * self.len..(a + 1) * self.len]
    }

    /// (1/A) ∫ exp(i v_z (h − mean)) exp(i v_xy · s) dx dy at order (m, n); zero outside the
    /// active orders (whose amplitude is below 1e-7 for every |v_z| up to the series' limit).
    pub fn integral(&self, m: i64, n: i64, vz: f64) -> Complex64 {
        if m.abs() > self.half || n.abs() > self.half {
            return Complex64::new(0.0, 0.0);
        }
        match self
            .active
            .binary_search_by_key(&(n, m), |&(m2, n2)| (n2, m2))
        {
            Ok(a) => horner(self.terms_of(a), vz),
            Err(_) => Complex64::new(0.0, 0.0),
        }
    }

    /// Calls `out(wo, power)` for every propagating order of the plane wave arriving from `wi`
    /// (unit, z > 0) at wavelength `lambda` µm: `power` is the fraction of the incident power
    /// reflected into that order.
    pub fn orders(
        &self,
        wi: DVec3,
        lambda: f64,
        fresnel: &impl Reflectance,
        mut out: impl FnMut(DVec3, f64),
    ) {
        let k = 2.0 * std::f64::consts::PI / lambda;
        let step = lambda / self.size;
        let c1 = wi.z;
        for (a, &(m, nn)) in self.active.iter().enumerate() {
            let ox = -wi.x - step * m as f64;
            let oy = -wi.y - step * nn as f64;
            let s2 = ox * ox + oy * oy;
            if s2 >= 1.0 {
                continue;
            }
            let c2 = (1.0 - s2).sqrt();
            let wo = DVec3::new(ox, oy, c2);
            let acc = horner(self.terms_of(a), -k * (c1 + c2));
            let f3 = (1.0 + wi.dot(wo)) / (c1 * (c1 + c2));
            let cos_d = ((wi + wo).length() * 0.5).min(1.0);
            let r = fresnel.amplitude(cos_d);
            let p = (r * f3).powi(2) * acc.norm_sqr() * c1 / c2;
            if p > 0.0 && p.is_finite() {
                out(wo, p.min(1.0));
            }
        }
    }

    /// How many orders can carry power (see [`Series::orders`]).
    pub fn active_orders(&self) -> usize {
        self.active.len()
    }

    /// Samples per side of the surface the terms came from.
    pub fn resolution(&self) -> usize {
        self.n
    }

    /// Heap bytes held by the terms and the order list.
    pub fn bytes(&self) -> usize {
        self.terms.len() * std::mem::size_of::<Complex64>()
            + self.active.len() * std::mem::size_of::<(i64, i64)>()
    }
}

/// Σ_k (i v_z)^k T_k by Horner's rule.
fn horner(terms: &[Complex64], vz: f64) -> Complex64 {
    let z = Complex64::new(0.0, vz);
    terms
        .iter()
        .rev()
        .fold(Complex64::new(0.0, 0.0), |acc, t| acc * z + t)
}
