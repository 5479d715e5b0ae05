//! Tabulated lighting models (the paper's steps 1–4) in the lobe's own coordinates.
//!
//! - **Coordinates.** For each incident node ([`IncidentGrid`], folded by the surface's
//!   symmetry) the lobe is stored over s = wi_xy + wo_xy, the planar sum of the two directions:
//!   the grating equation's variable, in which a periodic surface's diffraction orders sit at fixed
//!   points whatever wi is, and a rough surface's lobe barely moves or changes shape. Since
//!   dA(s) = cos θo dω, the power per unit area of s *is* f: a table of f over s conserves energy
//!   by construction. The s axes are shared by all slices and their nodes follow the model's own
//!   lobe ([`super::lobe_axes`]).
//! - **Factored parts.** The Fresnel reflectance at the half vector, F(wi·h), is divided out when
//!   tabulating and multiplied back at lookup, so a flat dielectric's table is exact at every angle.
//! - **Lookup.** Bilinear over s in each of the four incident nodes around a direction, blended
//!   bilinearly: f(wi, wo) = F · min(T(wi, s), T(wo, s)) per channel. A reciprocal model has
//!   T(wi, s) = T(wo, s), so the two differ only by interpolation error; the minimum makes the
//!   lookup exactly reciprocal and keeps every sample weight bounded (the sampling follows
//!   T(wi, ·) ≥ f), where an average would leave fireflies where T(wi, ·) is small.
//! - **Storage.** Shared-exponent RGB in 32 bits per node with one scale per slice (≤ 0.1% of the
//!   slice's peak), so a table is a few megabytes and is read from the cache as it is stored.
//! - **Sampling.** One of wi's four slices, chosen by its blend weight times its energy, then s
//!   from that slice's bilinear density exactly ([`crate::math::grid2d`]); the pdf is the same
//!   mixture, so it is ∝ the luminance of f itself (up to the Fresnel factor); 2% of the samples
//!   are cosine-weighted (a defensive mixture).

use super::fresnel::Fresnel;
use super::incident::{Fold, IncidentGrid, Locator};
use crate::math::grid2d::{self, Axis, Slices};
use crate::math::{shared_exp, Rgb, Vec3};
use glam::{UVec3, Vec3A};
use std::f32::consts::FRAC_1_PI;

/// The share of cosine-weighted hemisphere sampling mixed into the table's sampling.
pub const DEFENSIVE: f32 = 0.02;

/// Entries of the Fresnel lookup over cos θd.
const FRESNEL_LUT: usize = 1024;

/// A tabulated RGB BRDF.
#[derive(Clone, Debug)]
pub struct Table {
    /// The incident nodes.
    pub incident: IncidentGrid,
    /// The s axes (x, y).
    pub axes: [Axis; 2],
    /// The Fresnel model factored out (`None`: nothing factored).
    pub fresnel: Option<Fresnel>,
    /// Shared-exponent RGB per node, slice-major, rows along s_y.
    values: Vec<u32>,
    /// Per slice, the value of full scale.
    scale: Vec<f32>,
    sampling: Slices,
    /// Per slice, its sampling mass (as `sampling.total`, kept together for the lookups).
    totals: Vec<f32>,
    /// Per slice, the directional albedo (with the Fresnel factor).
    albedo: Vec<Rgb>,
    fresnel_lut: Vec<f32>,
    locator: Locator,
    /// Slices scaled down so their albedo does not exceed 1.
    pub clamped: usize,
}

/// An incident direction located among a table's nodes once, for every lookup that shares it
/// (one shading vertex's eval, pdf and sample).
#[derive(Clone, Copy, Debug)]
pub struct Incident {
    /// The unit direction (above the horizon when `total > 0`).
    w: Vec3,
    fold: Fold,
    /// The four slices around `w` and their blend weights.
    nb: [(usize, f32); 4],
    /// Per slice, its blend weight times its sampling mass.
    mass: [f32; 4],
    /// Σ mass: the blended lobe's sampling mass (0: nothing leaves, or `w` is below the horizon).
    total: f32,
}

/// What a table is made of before encoding: per slice, per node, linear RGB T values.
pub struct Raw {
    /// The incident nodes.
    pub incident: IncidentGrid,
    /// The s axes.
    pub axes: [Axis; 2],
    /// The Fresnel model factored out.
    pub fresnel: Option<Fresnel>,
    /// `values[slice · nodes + iy · nx + ix]`.
    pub values: Vec<[f64; 3]>,
    /// Whether the values are deposited power (their tents may spill beyond the horizon, and
    /// all of it counts towards the albedo cap) rather than point values of f extended past the
    /// horizon (only nodes above it count).
    pub deposited: bool,
}

/// The reflectance in `lut` at `cos_d` (linear between entries); 1 for an empty table.
#[inline]
fn lut_at(lut: &[f32], cos_d: f32) -> f32 {
    if lut.is_empty() {
        return 1.0;
    }
    let x = cos_d.clamp(0.0, 1.0) * FRESNEL_LUT as f32;
    let i = (x as usize).min(FRESNEL_LUT - 1);
    let t = x - i as f32;
    lut[i] * (1.0 - t) + lut[i + 1] * t
}

/// Reflectance of `f` on a grid of cos θd.
fn fresnel_lut(f: Option<Fresnel>) -> Vec<f32> {
    match f {
        None | Some(Fresnel::Conductor) => Vec::new(),
        Some(f) => (0..=FRESNEL_LUT)
            .map(|i| f.reflectance(i as f64 / FRESNEL_LUT as f64) as f32)
            .collect(),
    }
}

impl Table {
    /// Encodes `raw`: negative and non-finite values become 0, slices whose albedo exceeds 1
    /// (the Kirchhoff approximation has no shadowing at grazing angles) are scaled down to 1.
    pub fn encode(raw: Raw) -> Table {
        let Raw {
            incident,
            axes,
            fresnel,
            mut values,
            deposited,
        } = raw;
        let nodes = axes[0].len() * axes[1].len();
        let count = incident.count();
        assert_eq!(values.len(), nodes * count, "one value per node and slice");
        let lut = fresnel_lut(fresnel);
        let mut clamped = 0;
        let mut scale = Vec::with_capacity(count);
        let mut words = Vec::with_capacity(values.len());
        for s in 0..count {
            let slice = &mut values[s * nodes..(s + 1) * nodes];
            for v in slice.iter_mut().flatten() {
                if !(v.is_finite() && *v > 0.0) {
                    *v = 0.0;
                }
            }
            let a = slice_albedo(&incident, &axes, &lut, s, deposited, |n| slice[n]);
            let worst = a[0].max(a[1]).max(a[2]);
            if worst > 1.0 {
                clamped += 1;
                slice.iter_mut().flatten().for_each(|v| *v /= worst);
            }
            let peak = slice.iter().flatten().fold(0.0f64, |m, &v| m.max(v));
            // The peak maps to the largest mantissa (511/512 of full scale), not past it.
            let sc = if peak > 0.0 {
                (peak * 512.0 / 511.0) as f32
            } else {
                1.0
            };
            scale.push(sc);
            let inv = 1.0 / sc as f64;
            words.extend(
                slice
                    .iter()
                    .map(|v| shared_exp::encode(v.map(|x| (x * inv) as f32))),
            );
        }
        Table::from_parts(incident, axes, fresnel, words, scale, clamped)
    }

    /// A table from its stored parts (as [`Table::parts`] gives them); builds the sampling data
    /// and the albedos.
    pub fn from_parts(
        incident: IncidentGrid,
        axes: [Axis; 2],
        fresnel: Option<Fresnel>,
        values: Vec<u32>,
        scale: Vec<f32>,
        clamped: usize,
    ) -> Table {
        let nodes = axes[0].len() * axes[1].len();
        let lum = |s: usize, n: usize| lum_of(values[s * nodes + n], scale[s]);
        let sampling = Slices::new(&axes[0], &axes[1], incident.count(), lum);
        let lut = fresnel_lut(fresnel);
        let albedo = (0..incident.count())
            .map(|s| {
                let a = slice_albedo(&incident, &axes, &lut, s, false, |n| {
                    shared_exp::decode(values[s * nodes + n]).map(|x| (x * scale[s]) as f64)
                });
                Rgb::new(a[0] as f32, a[1] as f32, a[2] as f32)
            })
            .collect();
        Table {
            incident,
            axes,
            fresnel,
            values,
            scale,
            totals: (0..incident.count())
                .map(|s| sampling.total(s).max(0.0))
                .collect(),
            sampling,
            albedo,
            fresnel_lut: lut,
            locator: Locator::new(&incident),
            clamped,
        }
    }

    /// The stored parts: encoded node values and per-slice scales.
    pub fn parts(&self) -> (&[u32], &[f32]) {
        (&self.values, &self.scale)
    }

    /// Bytes held in memory (values, scales, sampling data, albedos, axes).
    pub fn bytes(&self) -> usize {
        self.values.len() * 4
            + self.scale.len() * 4
            + self.sampling.bytes()
            + self.totals.len() * 4
            + self.albedo.len() * 12
            + (self.axes[0].len() + self.axes[1].len()) * 6
            + self.fresnel_lut.len() * 4
    }

    /// Nodes per slice.
    pub fn nodes(&self) -> usize {
        self.axes[0].len() * self.axes[1].len()
    }

    /// The decoded T value of `node` in `slice` (without the Fresnel factor).
    pub fn value(&self, slice: usize, node: usize) -> Rgb {
        let v = shared_exp::decode(self.values[slice * self.nodes() + node]);
        Rgb::from(v) * self.scale[slice]
    }

    /// Directional albedo (per channel) of incident node `slice`.
    pub fn slice_albedo(&self, slice: usize) -> Rgb {
        self.albedo[slice]
    }

    /// Directional albedo at `w`, blended from the nodes around it.
    pub fn albedo(&self, w: Vec3) -> Rgb {
        let (_, nb) = self.locator.neighbours(w);
        nb.iter().map(|&(s, wt)| self.albedo[s] * wt).sum()
    }

    /// F(cos θd) of the factored Fresnel model.
    #[inline]
    fn fresnel_at(&self, cos_d: f32) -> f32 {
        lut_at(&self.fresnel_lut, cos_d)
    }

    /// The sampling luminance of `node` in `slice`: the mean of its decoded RGB, scaled.
    #[inline]
    fn lum(&self, slice: usize, node: usize) -> f32 {
        lum_of(self.values[slice * self.nodes() + node], self.scale[slice])
    }

    /// The probability that [`Table::sample`] (without its defensive share) lands in the s cell
    /// (`ix`, `iy`) of the folded coordinates for `wi` (for exact χ² bins: the density is bilinear
    /// on each cell, so this is exact).
    pub fn cell_probability(&self, wi: Vec3, ix: usize, iy: usize) -> f64 {
        let (_, nb) = self.locator.neighbours(wi);
        let nx = self.axes[0].len();
        let area = (self.axes[0].width(ix) * self.axes[1].width(iy)) as f64;
        let (mut num, mut den) = (0.0f64, 0.0f64);
        for (slice, w) in nb {
            let total = self.sampling.total(slice) as f64;
            if w == 0.0 || !(total > 0.0) {
                continue;
            }
            let lum = |n: usize| self.lum(slice, n) as f64;
            let k = iy * nx + ix;
            let cell = 0.25 * (lum(k) + lum(k + 1) + lum(k + nx) + lum(k + nx + 1)) * area;
            num += w as f64 * cell;
            den += w as f64 * total;
        }
        if den > 0.0 {
            num / den
        } else {
            0.0
        }
    }

    /// The fold of `w` (which mirrors its s coordinates into the stored ones).
    pub fn fold_of(&self, w: Vec3) -> Fold {
        self.incident.fold(w.as_dvec3()).1
    }

    /// The cells of folded `s` on the axes.
    #[inline]
    fn locate(&self, s: (f32, f32)) -> Option<[(usize, f32); 2]> {
        Some([self.axes[0].locate(s.0)?, self.axes[1].locate(s.1)?])
    }

    /// Locates the unit direction `w` among the incident nodes, for the lookups that share it.
    #[inline]
    pub fn incident_at(&self, w: Vec3) -> Incident {
        let (fold, nb) = self.locator.neighbours(w);
        let mass = if w.z > 0.0 {
            nb.map(|(s, wt)| wt * self.totals[s])
        } else {
            [0.0; 4]
        };
        let total = mass.iter().sum::<f32>();
        Incident {
            w,
            fold,
            nb,
            mass,
            total: if total > 0.0 { total } else { 0.0 },
        }
    }

    /// T at planar sum `s` for the incident direction `w` (blended from its four nodes), without
    /// the Fresnel factor.
    #[inline]
    pub fn lobe(&self, w: Vec3, s: (f32, f32)) -> Rgb {
        let (fold, nb) = self.locator.neighbours(w);
        self.blend(fold, &nb, s)
    }

    /// T at `s` blended over the slices `nb` (weights) after folding `s` by `fold`.
    #[inline]
    fn blend(&self, fold: Fold, nb: &[(usize, f32); 4], s: (f32, f32)) -> Rgb {
        let Some([(ix, tx), (iy, ty)]) = self.locate(fold.apply(s)) else {
            return Rgb::ZERO;
        };
        let nx = self.axes[0].len();
        let nodes = self.nodes();
        let base = iy * nx + ix;
        // The four corners' bilinear weights, applied to each slice's decoded words in SIMD.
        let c = [
            (1.0 - tx) * (1.0 - ty),
            tx * (1.0 - ty),
            (1.0 - tx) * ty,
            tx * ty,
        ];
        let mut acc = Vec3A::ZERO;
        for &(slice, w) in nb {
            if w == 0.0 {
                continue;
            }
            let row = &self.values[slice * nodes + base..];
            let v = decode_a(row[0]) * c[0]
                + decode_a(row[1]) * c[1]
                + decode_a(row[nx]) * c[2]
                + decode_a(row[nx + 1]) * c[3];
            acc += v * (w * self.scale[slice]);
        }
        acc.into()
    }

    /// The Fresnel factor F(wi · h) for a pair of unit directions.
    #[inline]
    fn fresnel_pair(&self, wi: Vec3, wo: Vec3) -> f32 {
        if self.fresnel_lut.is_empty() {
            return 1.0;
        }
        let cos_d = (0.5 * (1.0 + wi.dot(wo))).max(0.0).sqrt();
        self.fresnel_at(cos_d)
    }

    /// The interpolated BRDF (without the cosine) for unit directions above the horizon.
    #[inline]
    pub fn eval(&self, wi: Vec3, wo: Vec3) -> Rgb {
        self.eval_pdf(&self.incident_at(wi), wo).0
    }

    /// f(wi, wo) and the density (per solid angle) of [`Table::sample_at`] choosing `wo`, for
    /// the located `wi`: both from one blend at wi (the pdf is the luminance of T(wi, s)).
    #[inline]
    pub fn eval_pdf(&self, q: &Incident, wo: Vec3) -> (Rgb, f32) {
        let wi = q.w;
        if !(wi.z > 0.0 && wo.z > 0.0) {
            return (Rgb::ZERO, 0.0);
        }
        let s = (wi.x + wo.x, wi.y + wo.y);
        let ti = self.blend(q.fold, &q.nb, s);
        let f = if ti == Rgb::ZERO {
            Rgb::ZERO
        } else {
            ti.min(self.lobe(wo, s)) * self.fresnel_pair(wi, wo)
        };
        (f, self.density(q, ti, wo))
    }

    /// The solid-angle density at `wo` given T(wi, s) = `ti`.
    #[inline]
    fn density(&self, q: &Incident, ti: Rgb, wo: Vec3) -> f32 {
        let table = if q.total > 0.0 {
            (ti.x + ti.y + ti.z) / 3.0 / q.total
        } else {
            0.0
        };
        ((1.0 - DEFENSIVE) * table + DEFENSIVE * FRAC_1_PI) * wo.z
    }

    /// An upper bound of f(wi, wo) that costs one blend: F · T(wi, s) (f takes the minimum of
    /// T(wi, s) and T(wo, s)), zero exactly where T(wi, s) is.
    #[inline]
    pub fn bound(&self, q: &Incident, wo: Vec3) -> Rgb {
        let wi = q.w;
        if !(wi.z > 0.0 && wo.z > 0.0) {
            return Rgb::ZERO;
        }
        let s = (wi.x + wo.x, wi.y + wo.y);
        self.blend(q.fold, &q.nb, s) * self.fresnel_pair(wi, wo)
    }

    /// Density (per solid angle) of [`Table::sample`] choosing `wo` given `wi`.
    pub fn pdf(&self, wi: Vec3, wo: Vec3) -> f32 {
        self.pdf_at(&self.incident_at(wi), wo)
    }

    /// Density (per solid angle) of [`Table::sample_at`] choosing `wo` for the located `wi`.
    #[inline]
    pub fn pdf_at(&self, q: &Incident, wo: Vec3) -> f32 {
        let wi = q.w;
        if !(wi.z > 0.0 && wo.z > 0.0) {
            return 0.0;
        }
        let s = (wi.x + wo.x, wi.y + wo.y);
        let ti = if q.total > 0.0 {
            self.blend(q.fold, &q.nb, s)
        } else {
            Rgb::ZERO
        };
        self.density(q, ti, wo)
    }

    /// Samples an outgoing direction for `wi` from a uniform point of [0, 1)²; `None` when no
    /// light leaves or the sample falls below the horizon.
    pub fn sample(&self, wi: Vec3, u0: f32, u1: f32) -> Option<Vec3> {
        self.sample_at(&self.incident_at(wi), u0, u1)
    }

    /// [`Table::sample`] for the located `wi`: one of its four slices, chosen by blend weight
    /// times energy, then s from that slice's bilinear density.
    pub fn sample_at(&self, q: &Incident, u0: f32, u1: f32) -> Option<Vec3> {
        let wi = q.w;
        if !(wi.z > 0.0) {
            return None;
        }
        if u0 < DEFENSIVE {
            let a = u0 / DEFENSIVE;
            let (r, phi) = (a.sqrt(), 2.0 * std::f32::consts::PI * u1);
            return Some(Vec3::new(
                r * phi.cos(),
                r * phi.sin(),
                (1.0 - a).max(0.0).sqrt(),
            ));
        }
        if !(q.total > 0.0) {
            return None;
        }
        let u0 = (u0 - DEFENSIVE) / (1.0 - DEFENSIVE);
        let mut x = u0 * q.total;
        let mut pick = None;
        for (k, m) in q.mass.iter().enumerate() {
            if *m <= 0.0 {
                continue;
            }
            pick = Some(q.nb[k].0);
            if x < *m {
                x /= m;
                break;
            }
            x -= m;
        }
        let slice = pick?;
        let x = x.clamp(0.0, 1.0 - f32::EPSILON);
        let lum = |n: usize| self.lum(slice, n);
        let [cx, cy] = self
            .sampling
            .sample(slice, &self.axes[0], &self.axes[1], (x, u1), lum)?;
        let s = q
            .fold
            .apply((grid2d::at(&self.axes[0], cx), grid2d::at(&self.axes[1], cy)));
        let (ox, oy) = (s.0 - wi.x, s.1 - wi.y);
        let r2 = ox * ox + oy * oy;
        if !(r2 < 1.0) {
            return None;
        }
        Some(Vec3::new(ox, oy, (1.0 - r2).sqrt()))
    }
}

/// A stored word decoded into SIMD lanes (as [`shared_exp::decode`]).
#[inline]
fn decode_a(bits: u32) -> Vec3A {
    let step = f32::from_bits(((bits >> 27) + 87) << 23);
    UVec3::new(bits & 0x1ff, bits >> 9 & 0x1ff, bits >> 18 & 0x1ff).as_vec3a() * step
}

/// The sampling luminance of a stored node: the mean of its decoded RGB times the slice scale.
#[inline]
fn lum_of(word: u32, scale: f32) -> f32 {
    let [r, g, b] = shared_exp::decode(word);
    (r + g + b) / 3.0 * scale
}

/// ∫ F · T dA(s) of incident node `s` (per channel), by the interpolant's node weights: each
/// node's tent area in s times F at the node, for nodes whose wo is above the horizon; with
/// `beyond`, also the nodes below it (with F at the horizon: their tents hold power deposited
/// just above it, which directions near this node's see).
fn slice_albedo(
    incident: &IncidentGrid,
    axes: &[Axis; 2],
    lut: &[f32],
    s: usize,
    beyond: bool,
    value: impl Fn(usize) -> [f64; 3],
) -> [f64; 3] {
    let w = incident.direction(s);
    let (nx, ny) = (axes[0].len(), axes[1].len());
    let mut a = [0.0f64; 3];
    for iy in 0..ny {
        let sy = axes[1].nodes()[iy] as f64;
        for ix in 0..nx {
            let sx = axes[0].nodes()[ix] as f64;
            let v = value(iy * nx + ix);
            if v == [0.0; 3] {
                continue;
            }
            let (mut ox, mut oy) = (sx - w.x, sy - w.y);
            let r2 = ox * ox + oy * oy;
            if r2 >= 1.0 {
                if !beyond {
                    continue;
                }
                let r = r2.sqrt();
                (ox, oy) = (ox / r, oy / r);
            }
            let oz = (1.0 - ox * ox - oy * oy).max(0.0).sqrt();
            let cos_d = (0.5 * (1.0 + w.x * ox + w.y * oy + w.z * oz))
                .max(0.0)
                .sqrt();
            let f = lut_at(lut, cos_d as f32) as f64;
            let area = (axes[0].tent(ix) * axes[1].tent(iy)) as f64 * f;
            for c in 0..3 {
                a[c] += v[c] * area;
            }
        }
    }
    a
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_simd_decode_matches_the_shared_exponent_decode() {
        let mut x = 0x2545_f491u32;
        for e in 0..32u32 {
            for _ in 0..2000 {
                x ^= x << 13;
                x ^= x >> 17;
                x ^= x << 5;
                let word = (x & 0x07ff_ffff) | e << 27;
                let a = decode_a(word);
                assert_eq!([a.x, a.y, a.z], shared_exp::decode(word), "{word:#x}");
            }
        }
    }
}
