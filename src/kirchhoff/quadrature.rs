//! The faithful, slow reference: eq. 5 summed over the sampled patch with the Fresnel coefficient
//! evaluated per point at its local incidence angle,
//! ρ = 1/(2 n0·k1 A) ∫ n · [R (k1 − k2) − (k1 + k2)] exp(i (k1 − k2)·s) dS,
//! with n dS = (−h_x, −h_y, 1) dx dy, k̂1 = −ωi, k̂2 = ωo. On a periodic patch, evaluate it at
//! lattice directions (v_xy = 2π (m, n) / L) where the edge terms vanish.

use super::fresnel::Fresnel;
use crate::microsurface::HeightField;
use glam::DVec3;
use num_complex::Complex64;
use rayon::prelude::*;

/// ρ for incident `wi` and outgoing `wo` (unit, z > 0) at wavelength `lambda` µm.
pub fn rho(hf: &HeightField, lambda: f64, fresnel: &Fresnel, wi: DVec3, wo: DVec3) -> Complex64 {
    let k = 2.0 * std::f64::consts::PI / lambda;
    let (k1, k2) = (-wi, wo);
    let v = (k1 - k2) * k;
    let d = hf.spacing();
    let n = hf.n as isize;
    let sum: Complex64 = (0..n)
        .into_par_iter()
        .map(|j| {
            let mut acc = Complex64::new(0.0, 0.0);
            for i in 0..n {
                let (hx, hy) = hf.slopes(i, j);
                let nrm = DVec3::new(-hx, -hy, 1.0);
                let cos_loc = wi.dot(nrm) / nrm.length();
                let r = fresnel.amplitude(cos_loc);
                let amp = nrm.dot(r * (k1 - k2) - (k1 + k2));
                let s = DVec3::new(i as f64 * d, j as f64 * d, hf.get(i, j));
                acc += amp * Complex64::from_polar(1.0, v.dot(s));
            }
            acc
        })
        .sum();
    let area = hf.size * hf.size;
    sum * (d * d) / (-2.0 * wi.z * area)
}

/// The fraction of incident power in the order that leaves towards `wo`: |ρ|² cos θ1 / cos θ2.
pub fn power(hf: &HeightField, lambda: f64, fresnel: &Fresnel, wi: DVec3, wo: DVec3) -> f64 {
    rho(hf, lambda, fresnel, wi, wo).norm_sqr() * wi.z / wo.z
}
