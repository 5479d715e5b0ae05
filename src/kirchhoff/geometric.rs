//! The geometric-optics (stationary-phase) limit of eq. 5 for surfaces much rougher than the
//! wavelength: each facet of the height field reflects the light it intercepts into its mirror
//! direction, weighted by the Fresnel reflectance at its local incidence angle.
//!
//! A facet with (unnormalized) normal n = (−h_x, −h_y, 1) intercepts the fraction
//! (ωi·n)⁺ / (N² cos θ1) of the light arriving on the patch from ωi. Without masking the sum
//! exceeds 1 towards grazing (facets facing the light overlap in projection); Kirchhoff theory has
//! no shadowing, so Lustre adds Smith-style masking derived from the facets themselves:
//! G1(ω) = min(1, cos θ / mean_f (ω·n_f)⁺) makes the visible projected area exactly the patch's,
//! and outgoing light is weighted by G1(ωo) (separable form). A conductor then never reflects more
//! than it receives. Facet normals are binned ([`SLOPE_BINS`]² bins at most in slope space) so the
//! cost per incident direction does not grow with the height-field resolution, nor with the
//! number of realizations pooled ([`Facets::pooled`]).

use super::fresnel::Reflectance;
use crate::microsurface::HeightField;
use glam::DVec3;
use std::collections::HashMap;

/// Bins per axis of the slope-space histogram of facet normals. Each bin reflects from its mean
/// normal, so the reflected power is a comb in s; 160 bins made that comb as fine as a table's
/// lobe nodes and showed as 5–16% error on a Gaussian surface (48 and 96 lobe nodes), 320 bins
/// 3.7–4.4% (`benches/gaussian_error.rs`).
pub const SLOPE_BINS: f64 = 320.0;

/// A binned facet: mean unnormalized normal and its share of the patch.
#[derive(Clone, Copy, Debug)]
struct Facet {
    n: DVec3,
    unit: DVec3,
    weight: f64,
}

/// The facets of a height field, ready to scatter light.
pub struct Facets {
    facets: Vec<Facet>,
    /// G1 on a (cos θ, φ) grid for outgoing masking.
    g1_grid: Vec<f64>,
}

const G1_T: usize = 48;
const G1_P: usize = 96;

impl Facets {
    /// Bins the facet normals of `hf`.
    pub fn new(hf: &HeightField) -> Facets {
        Facets::pooled(&[hf])
    }

    /// Bins the facet normals of several height fields together (realizations of one random
    /// surface): the facets of the ensemble, each field weighted by its sample count, so the
    /// scattering is the realizations' average at the cost of one.
    pub fn pooled(fields: &[&HeightField]) -> Facets {
        // Two passes over the fields (the slope range, then the bins), so the ensemble's slopes
        // are never held all at once.
        let all_slopes = || {
            fields.iter().flat_map(|hf| {
                let n = hf.n as isize;
                (0..n).flat_map(move |j| (0..n).map(move |i| hf.slopes(i, j)))
            })
        };
        let max_s = all_slopes().fold(1e-12f64, |m, (hx, hy)| m.max(hx.abs()).max(hy.abs()));
        let scale = SLOPE_BINS / (2.0 * max_s);
        let mut bins: HashMap<(i64, i64), (f64, f64, f64)> = HashMap::new();
        let mut total = 0.0;
        for (hx, hy) in all_slopes() {
            let key = (
                ((hx + max_s) * scale).floor() as i64,
                ((hy + max_s) * scale).floor() as i64,
            );
            let e = bins.entry(key).or_insert((0.0, 0.0, 0.0));
            e.0 += hx;
            e.1 += hy;
            e.2 += 1.0;
            total += 1.0;
        }
        let mut facets: Vec<Facet> = bins
            .into_values()
            .map(|(sx, sy, c)| {
                let n = DVec3::new(-sx / c, -sy / c, 1.0);
                Facet {
                    n,
                    unit: n.normalize(),
                    weight: c / total,
                }
            })
            .collect();
        facets.sort_by(|a, b| a.n.x.total_cmp(&b.n.x).then(a.n.y.total_cmp(&b.n.y)));
        let mut me = Facets {
            facets,
            g1_grid: Vec::new(),
        };
        let mut grid = Vec::with_capacity(G1_T * G1_P);
        for t in 0..G1_T {
            let c = (t as f64 + 0.5) / G1_T as f64;
            let s = (1.0 - c * c).sqrt();
            for p in 0..G1_P {
                let phi = 2.0 * std::f64::consts::PI * (p as f64 + 0.5) / G1_P as f64;
                grid.push(me.g1_exact(DVec3::new(s * phi.cos(), s * phi.sin(), c)));
            }
        }
        me.g1_grid = grid;
        me
    }

    /// Number of distinct facet bins.
    pub fn len(&self) -> usize {
        self.facets.len()
    }

    /// Heap bytes held (facets and the masking grid).
    pub fn bytes(&self) -> usize {
        self.facets.len() * std::mem::size_of::<Facet>() + self.g1_grid.len() * 8
    }

    /// Whether there are no facets.
    pub fn is_empty(&self) -> bool {
        self.facets.is_empty()
    }

    /// G1(ω) = min(1, cos θ / mean (ω·n)⁺), exactly over the facets.
    pub fn g1_exact(&self, w: DVec3) -> f64 {
        let proj: f64 = self
            .facets
            .iter()
            .map(|f| f.weight * w.dot(f.n).max(0.0))
            .sum();
        if proj <= 0.0 {
            0.0
        } else {
            (w.z / proj).min(1.0)
        }
    }

    /// G1 from the precomputed grid (nearest cell).
    fn g1(&self, w: DVec3) -> f64 {
        let t = ((w.z * G1_T as f64) as usize).min(G1_T - 1);
        let mut phi = w.y.atan2(w.x);
        if phi < 0.0 {
            phi += 2.0 * std::f64::consts::PI;
        }
        let p = ((phi / (2.0 * std::f64::consts::PI) * G1_P as f64) as usize).min(G1_P - 1);
        self.g1_grid[t * G1_P + p]
    }

    /// Calls `out(wo, power)` for the light each facet reflects from `wi` (unit, z > 0).
    pub fn scatter(&self, wi: DVec3, fresnel: &impl Reflectance, mut out: impl FnMut(DVec3, f64)) {
        let g_in = self.g1_exact(wi);
        let norm = g_in / wi.z;
        for f in &self.facets {
            let a = wi.dot(f.n);
            if a <= 0.0 {
                continue;
            }
            let cos_l = wi.dot(f.unit);
            let wo = 2.0 * cos_l * f.unit - wi;
            if wo.z <= 0.0 {
                continue;
            }
            let p = f.weight * a * norm * fresnel.reflectance(cos_l) * self.g1(wo);
            if p > 0.0 {
                out(wo, p);
            }
        }
    }
}
