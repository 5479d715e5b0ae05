//! Tabulated lighting models (the paper's steps 1–4): BRDF values averaged over pairs of
//! hemisphere cells, interpolated in the surface frame, importance-sampled with an exact pdf.
//!
//! - **Build.** A scatterer (the lattice series, the geometric limit, the quadrature, or any
//!   f(wi, wo)) gives the power each incident direction sends into each outgoing cell; averaged
//!   over `samples`² stratified incident directions per cell it is the cell-to-cell transfer
//!   E_ij. The BRDF value of the pair is f_ij = E_ij / ∫ B_j cos θ dω, B_j the interpolation tent
//!   of cell j's centre, so the *interpolated* lobe carries exactly the power the cells received. The table is then symmetrized, f_ij ← (f_ij + f_ji)/2 —
//!   the true BRDF is reciprocal, so this only removes sampling noise and makes lookups exactly
//!   reciprocal — and rows whose albedo exceeds 1 (the Kirchhoff approximation's lack of
//!   shadowing at grazing angles) are scaled down symmetrically until none does.
//! - **Lookup.** Quadrilinear interpolation between cell centres: bilinear in (θ, φ) of wi times
//!   bilinear in (θ, φ) of wo (16 taps), φ wrapping around, θ clamped at the pole and horizon.
//! - **Sampling.** wi's four neighbouring incident cells are chosen with their bilinear weights;
//!   each has a CDF over outgoing cells ∝ luminance(f_ij) · ∫_j cos dω; the direction is uniform
//!   in solid angle within the chosen cell (cells are weighed by the larger of their value and a
//!   3 × 3 blur, since the interpolant spreads into neighbours); 2% of the samples are
//!   cosine-weighted instead (a defensive mixture). The pdf is that mixture, evaluated exactly.

use super::cells::Cells;
use crate::math::Rgb;
use glam::DVec3;
use rayon::prelude::*;
use std::f64::consts::FRAC_1_PI;

/// The share of cosine-weighted hemisphere sampling mixed into the table's sampling, so no
/// direction where the interpolated f is positive has a tiny pdf.
pub const DEFENSIVE: f64 = 0.02;

/// Albedos up to 1 + this are left alone (f32 rounding of a clamped table must not re-trigger the
/// clamp when the table is read back).
const ALBEDO_SLACK: f64 = 1e-5;

/// A tabulated RGB BRDF over cell pairs.
#[derive(Clone, Debug)]
pub struct Table {
    /// The cell layout (same for incident and outgoing directions).
    pub cells: Cells,
    /// f[(i · count + j) · 3 + c].
    f: Vec<f32>,
    /// Per incident cell, the CDF over outgoing cells (last entry 1), or empty if the row is 0.
    cdf: Vec<Vec<f32>>,
    /// Rows scaled down by the energy clamp.
    clamped_rows: usize,
    /// ∫ B_j cos dω per θ band (see [`Cells::basis_projected`]).
    band_basis: Vec<f64>,
}

/// The transfer matrix E_ij (row-major, `count`²) of a scatterer: `scatter(wi, out)` calls
/// `out(wo, power)` for the light sent from `wi` towards `wo`.
pub fn transfer<S>(cells: Cells, samples: usize, scatter: S) -> Vec<f64>
where
    S: Fn(DVec3, &mut dyn FnMut(DVec3, f64)) + Sync,
{
    let n = cells.count();
    let k = samples.max(1);
    let rows: Vec<Vec<f64>> = (0..n)
        .into_par_iter()
        .map(|i| {
            let mut row = vec![0.0; n];
            let w = 1.0 / (k * k) as f64;
            for a in 0..k {
                for b in 0..k {
                    let wi =
                        cells.sample(i, (a as f64 + 0.5) / k as f64, (b as f64 + 0.5) / k as f64);
                    scatter(wi, &mut |wo: DVec3, p: f64| {
                        if wo.z > 0.0 && p.is_finite() && p > 0.0 {
                            row[cells.index_of(wo)] += p * w;
                        }
                    });
                }
            }
            row
        })
        .collect();
    rows.concat()
}

impl Table {
    /// A table from per-channel transfer matrices (see [`transfer`]).
    pub fn from_transfer(cells: Cells, e: [&[f64]; 3]) -> Table {
        let n = cells.count();
        let basis: Vec<f64> = (0..n).map(|j| cells.basis_projected(j)).collect();
        let mut f = vec![[0.0f64; 3]; n * n];
        for (c, ec) in e.iter().enumerate() {
            for i in 0..n {
                for j in 0..n {
                    f[i * n + j][c] = ec[i * n + j] / basis[j];
                }
            }
        }
        Table::from_values(cells, f)
    }

    /// A table from cell-pair BRDF values `f[i · count + j]` (negative and non-finite values
    /// become 0); symmetrizes, clamps the energy and builds the sampling CDFs.
    pub fn from_values(cells: Cells, mut f: Vec<[f64; 3]>) -> Table {
        let n = cells.count();
        assert_eq!(f.len(), n * n);
        for v in f.iter_mut() {
            for x in v.iter_mut() {
                if !x.is_finite() || *x < 0.0 {
                    *x = 0.0;
                }
            }
        }
        for i in 0..n {
            for j in i + 1..n {
                let (a, b) = (f[i * n + j], f[j * n + i]);
                let m = [0, 1, 2].map(|c| 0.5 * (a[c] + b[c]));
                f[i * n + j] = m;
                f[j * n + i] = m;
            }
        }
        // Energies are those of the interpolant (see Cells::basis_projected).
        let band: Vec<f64> = (0..cells.n_theta)
            .map(|t| cells.basis_projected(t * cells.n_phi))
            .collect();
        let proj: Vec<f64> = (0..n).map(|j| band[j / cells.n_phi]).collect();
        let albedo = |f: &[[f64; 3]], i: usize| {
            let mut a = [0.0; 3];
            for j in 0..n {
                for c in 0..3 {
                    a[c] += f[i * n + j][c] * proj[j];
                }
            }
            a[0].max(a[1]).max(a[2])
        };
        let mut clamped = vec![false; n];
        for _ in 0..100 {
            let s: Vec<f64> = (0..n)
                .map(|i| {
                    let a = albedo(&f, i);
                    if a > 1.0 + ALBEDO_SLACK {
                        clamped[i] = true;
                        (1.0 / a).sqrt()
                    } else {
                        1.0
                    }
                })
                .collect();
            if s.iter().all(|&x| x == 1.0) {
                break;
            }
            for i in 0..n {
                for j in 0..n {
                    f[i * n + j].iter_mut().for_each(|x| *x *= s[i] * s[j]);
                }
            }
        }
        // Whatever the iteration left above 1 (it converges slowly) goes by one global factor.
        let worst = (0..n).map(|i| albedo(&f, i)).fold(0.0, f64::max);
        if worst > 1.0 + ALBEDO_SLACK {
            f.iter_mut().flatten().for_each(|x| *x /= worst);
        }
        // Quantize to the stored precision first, so a table read back from the cache (f32)
        // builds exactly the same sampling CDFs as the freshly tabulated one.
        f.iter_mut().flatten().for_each(|x| *x = *x as f32 as f64);
        let (nt, np) = (cells.n_theta as i64, cells.n_phi as i64);
        let cdf = (0..n)
            .map(|i| {
                let lum = |j: usize| f[i * n + j].iter().sum::<f64>() / 3.0;
                // The interpolant spreads a cell's value into its 8 neighbours: weigh each cell
                // by the larger of its own value and a [1 2 1] ⊗ [1 2 1] / 16 blur, so the pdf is
                // positive wherever the interpolated f is.
                let w: Vec<f64> = (0..n)
                    .map(|j| {
                        let (t, p) = ((j / np as usize) as i64, (j % np as usize) as i64);
                        let mut blur = 0.0;
                        for dt in -1i64..=1 {
                            for dp in -1i64..=1 {
                                let tt = (t + dt).clamp(0, nt - 1);
                                let pp = (p + dp).rem_euclid(np);
                                let wt = [1.0, 2.0, 1.0][(dt + 1) as usize]
                                    * [1.0, 2.0, 1.0][(dp + 1) as usize]
                                    / 16.0;
                                blur += wt * lum((tt * np + pp) as usize);
                            }
                        }
                        lum(j).max(blur) * proj[j]
                    })
                    .collect();
                let total: f64 = w.iter().sum();
                if !(total > 0.0) {
                    return Vec::new();
                }
                let mut acc = 0.0;
                let mut c: Vec<f32> = w
                    .iter()
                    .map(|x| {
                        acc += x / total;
                        acc as f32
                    })
                    .collect();
                *c.last_mut().expect("n > 0") = 1.0;
                c
            })
            .collect();
        Table {
            cells,
            f: f.iter().flat_map(|v| v.map(|x| x as f32)).collect(),
            cdf,
            clamped_rows: clamped.iter().filter(|&&c| c).count(),
            band_basis: band,
        }
    }

    /// How many incident cells the energy clamp scaled down.
    pub fn clamped_rows(&self) -> usize {
        self.clamped_rows
    }

    /// The raw cell-pair value of channel `c`.
    pub fn value(&self, i: usize, j: usize, c: usize) -> f32 {
        self.f[(i * self.cells.count() + j) * 3 + c]
    }

    /// The raw values, row-major over (incident cell, outgoing cell, channel).
    pub fn values(&self) -> &[f32] {
        &self.f
    }

    /// Directional albedo of incident cell `i`'s centre (per channel): Σ_j f_ij ∫ B_j cos dω.
    pub fn albedo(&self, i: usize) -> Rgb {
        let mut a = Rgb::ZERO;
        for j in 0..self.cells.count() {
            let p = self.band_basis[j / self.cells.n_phi] as f32;
            a += Rgb::new(
                self.value(i, j, 0),
                self.value(i, j, 1),
                self.value(i, j, 2),
            ) * p;
        }
        a
    }

    /// The interpolated BRDF (without the cosine) for unit directions above the horizon.
    pub fn eval(&self, wi: DVec3, wo: DVec3) -> Rgb {
        if !(wi.z > 0.0 && wo.z > 0.0) {
            return Rgb::ZERO;
        }
        let n = self.cells.count();
        let a = self.cells.neighbours(wi);
        let b = self.cells.neighbours(wo);
        let mut out = [0.0f64; 3];
        for (i, wa) in a {
            if wa == 0.0 {
                continue;
            }
            for (j, wb) in b {
                let w = wa * wb;
                if w == 0.0 {
                    continue;
                }
                let k = (i * n + j) * 3;
                for (c, o) in out.iter_mut().enumerate() {
                    *o += w * self.f[k + c] as f64;
                }
            }
        }
        Rgb::new(out[0] as f32, out[1] as f32, out[2] as f32)
    }

    /// Probability of outgoing cell `j` from incident cell `i`.
    fn cell_prob(&self, i: usize, j: usize) -> f64 {
        let c = &self.cdf[i];
        if c.is_empty() {
            return 0.0;
        }
        let lo = if j == 0 { 0.0 } else { c[j - 1] as f64 };
        (c[j] as f64 - lo).max(0.0)
    }

    /// The neighbours of `wi` whose rows can be sampled, with renormalized weights.
    fn rows(&self, wi: DVec3) -> ([(usize, f64); 4], f64) {
        let mut nb = self.cells.neighbours(wi);
        let mut total = 0.0;
        for (i, w) in nb.iter_mut() {
            if self.cdf[*i].is_empty() {
                *w = 0.0;
            }
            total += *w;
        }
        (nb, total)
    }

    /// The table part of the density (without the defensive share), constant over cell `j`.
    pub fn cell_pdf(&self, wi: DVec3, j: usize) -> f64 {
        let (nb, total) = self.rows(wi);
        if !(wi.z > 0.0 && total > 0.0) {
            return 0.0;
        }
        let p: f64 = nb
            .iter()
            .map(|(i, w)| w / total * self.cell_prob(*i, j))
            .sum();
        p / self.cells.solid_angle(j)
    }

    /// Density of [`Table::sample`] choosing `wo` given `wi`.
    pub fn pdf(&self, wi: DVec3, wo: DVec3) -> f64 {
        if !(wi.z > 0.0 && wo.z > 0.0) {
            return 0.0;
        }
        let (nb, total) = self.rows(wi);
        if !(total > 0.0) {
            return 0.0;
        }
        let j = self.cells.index_of(wo);
        let p: f64 = nb
            .iter()
            .map(|(i, w)| w / total * self.cell_prob(*i, j))
            .sum();
        (1.0 - DEFENSIVE) * p / self.cells.solid_angle(j) + DEFENSIVE * wo.z * FRAC_1_PI
    }

    /// Samples an outgoing direction for `wi` from a uniform point of [0, 1)²; `None` when no
    /// light leaves.
    pub fn sample(&self, wi: DVec3, u0: f64, u1: f64) -> Option<DVec3> {
        if !(wi.z > 0.0) {
            return None;
        }
        let (nb, total) = self.rows(wi);
        if !(total > 0.0) {
            return None;
        }
        if u0 < DEFENSIVE {
            // Cosine-weighted hemisphere (Malley), the defensive part of the mixture.
            let a = u0 / DEFENSIVE;
            let (r, phi) = (a.sqrt(), 2.0 * std::f64::consts::PI * u1);
            return Some(DVec3::new(
                r * phi.cos(),
                r * phi.sin(),
                (1.0 - a).max(0.0).sqrt(),
            ));
        }
        let u0 = (u0 - DEFENSIVE) / (1.0 - DEFENSIVE);
        // Pick a neighbouring row by its weight, reusing the rest of u0.
        let mut x = u0 * total;
        let mut row = nb[0].0;
        for (i, w) in nb {
            if w <= 0.0 {
                continue;
            }
            row = i;
            if x < w {
                x /= w;
                break;
            }
            x -= w;
        }
        let x = x.clamp(0.0, 1.0 - f64::EPSILON);
        let c = &self.cdf[row];
        let j = c.partition_point(|&v| (v as f64) <= x).min(c.len() - 1);
        let lo = if j == 0 { 0.0 } else { c[j - 1] as f64 };
        let width = c[j] as f64 - lo;
        let r = if width > 0.0 {
            ((x - lo) / width).clamp(0.0, 1.0 - f64::EPSILON)
        } else {
            0.5
        };
        Some(self.cells.sample(j, r, u1))
    }
}
