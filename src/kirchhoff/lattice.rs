//! The fast path of eq. 5 for a periodic patch (design §3): with constant R, integration by parts
//! gives ρ = R · F3 · (1/A) ∫ exp(i v·s) dx dy, and on a periodic tile of side L only the
//! diffraction orders v_xy = 2π (m, n) / L carry power. For each order the integral is
//! Σ_k (i v_z)^k / k! · H_k(m, n) with H_k the DFT of (h − mean)^k: N + 1 FFTs per surface serve
//! every incident direction and every v_z. Per order: Fresnel R at cos θd = |v| / 2k, power
//! fraction P = |ρ|² cos θ1 / cos θ2.

use super::fresnel::Reflectance;
use crate::microsurface::HeightField;
use glam::DVec3;
use num_complex::Complex64;
use rustfft::FftPlanner;

/// Largest x = max|v_z| · max|h − mean| the series is trusted for (its terms cancel to a relative
/// error of about ε·eˣ).
pub const MAX_SERIES_X: f64 = 22.0;

/// The series terms H_k(m, n) for |m|, |n| ≤ `half` (the propagating orders).
pub struct Series {
    /// Samples per side of the height field.
    n: usize,
    /// Side of the patch, µm.
    size: f64,
    /// Largest lattice index kept.
    half: i64,
    /// terms[k][(n + half) * side + (m + half)] = H_k(m, n) / k!.
    terms: Vec<Vec<Complex64>>,
    /// The orders that can carry power: (m, n, index) with Σ_k |v_z|^k |T_k| above a floor for
    /// the largest |v_z| (most orders of smooth surfaces carry none: a grating has a handful).
    active: Vec<(i64, i64, usize)>,
}

/// Orders whose amplitude bound is below this are skipped (their power is < 1e-14 · F3²).
const ACTIVE_FLOOR: f64 = 1e-7;

/// The 2D forward DFT of a real grid (rows then columns), divided by the sample count.
fn dft2(n: usize, data: &[f64], planner: &mut FftPlanner<f64>) -> Vec<Complex64> {
    let fft = planner.plan_fft_forward(n);
    let mut a: Vec<Complex64> = data.iter().map(|&x| Complex64::new(x, 0.0)).collect();
    for row in a.chunks_mut(n) {
        fft.process(row);
    }
    let mut col = vec![Complex64::new(0.0, 0.0); n];
    for i in 0..n {
        for j in 0..n {
            col[j] = a[j * n + i];
        }
        fft.process(&mut col);
        for j in 0..n {
            a[j * n + i] = col[j];
        }
    }
    let s = 1.0 / (n * n) as f64;
    a.iter_mut().for_each(|x| *x *= s);
    a
}

impl Series {
    /// Terms for `hf`, good for |v_z| ≤ `max_vz` (µm⁻¹) and orders |m|, |n| ≤ `half`; `None` if
    /// the series would not converge in f64 (x > [`MAX_SERIES_X`]).
    pub fn new(hf: &HeightField, max_vz: f64, half: usize) -> Option<Series> {
        let mean = hf.mean();
        let x = max_vz * hf.max_deviation();
        if x > MAX_SERIES_X {
            return None;
        }
        let k_max = (std::f64::consts::E * x + 10.0).ceil() as usize;
        let n = hf.n;
        let half = (half as i64).min((n as i64 - 1) / 2);
        let side = (2 * half + 1) as usize;
        let mut planner = FftPlanner::new();
        let dev: Vec<f64> = hf.h.iter().map(|h| h - mean).collect();
        let mut power = vec![1.0; n * n];
        let mut terms = Vec::with_capacity(k_max + 1);
        let mut fact = 1.0;
        for k in 0..=k_max {
            if k > 0 {
                fact *= k as f64;
                power.iter_mut().zip(&dev).for_each(|(p, d)| *p *= d);
            }
            let spec = dft2(n, &power, &mut planner);
            let mut t = vec![Complex64::new(0.0, 0.0); side * side];
            for nn in -half..=half {
                for m in -half..=half {
                    // exp(+i v·s) with v_x x_i = 2π m i / N is the forward DFT at index −m.
                    let i = (-m).rem_euclid(n as i64) as usize;
                    let j = (-nn).rem_euclid(n as i64) as usize;
                    t[((nn + half) as usize) * side + (m + half) as usize] = spec[j * n + i] / fact;
                }
            }
            terms.push(t);
        }
        let mut active = Vec::new();
        for nn in -half..=half {
            for m in -half..=half {
                let idx = ((nn + half) as usize) * side + (m + half) as usize;
                let mut bound = 0.0;
                let mut zk = 1.0;
                for t in &terms {
                    bound += zk * t[idx].norm();
                    zk *= max_vz;
                }
                if bound >= ACTIVE_FLOOR {
                    active.push((m, nn, idx));
                }
            }
        }
        Some(Series {
            n,
            size: hf.size,
            half,
            terms,
            active,
        })
    }

    /// (1/A) ∫ exp(i v_z (h − mean)) exp(i v_xy · s) dx dy at order (m, n); zero outside the kept
    /// orders.
    pub fn integral(&self, m: i64, n: i64, vz: f64) -> Complex64 {
        if m.abs() > self.half || n.abs() > self.half {
            return Complex64::new(0.0, 0.0);
        }
        let side = (2 * self.half + 1) as usize;
        let idx = ((n + self.half) as usize) * side + (m + self.half) as usize;
        let z = Complex64::new(0.0, vz);
        // Horner: Σ_k z^k T_k.
        let mut acc = Complex64::new(0.0, 0.0);
        for t in self.terms.iter().rev() {
            acc = acc * z + t[idx];
        }
        acc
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
        let z = |vz: f64| Complex64::new(0.0, vz);
        for &(m, nn, idx) in &self.active {
            let ox = -wi.x - step * m as f64;
            let oy = -wi.y - step * nn as f64;
            let s2 = ox * ox + oy * oy;
            if s2 >= 1.0 {
                continue;
            }
            let c2 = (1.0 - s2).sqrt();
            let wo = DVec3::new(ox, oy, c2);
            let vz = -k * (c1 + c2);
            let zv = z(vz);
            let mut acc = Complex64::new(0.0, 0.0);
            for t in self.terms.iter().rev() {
                acc = acc * zv + t[idx];
            }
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
}
