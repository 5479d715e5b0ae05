//! The BRDF behind every tabulated model (`kirchhoff`, `tabulated`): a [`Table`] lookup,
//! optionally over a diffuse base, and its per-vertex form [`TableHit`], which locates the
//! incident direction among the table's nodes and resolves the base's color map once.

use super::hit::HitBrdf;
use super::{Brdf, BrdfSample};
use crate::kirchhoff::table::{Incident, Table};
use crate::math::{Rgb, Vec2, Vec3};
use crate::texture::Texture;
use std::sync::Arc;

/// A BRDF that looks its values up in a [`Table`], optionally over a diffuse base.
pub struct TableBrdf {
    /// The table.
    pub table: Arc<Table>,
    albedo: Rgb,
    diffuse: Option<Diffuse>,
}

/// A Lambertian base under a tabulated surface: it receives what the surface does not reflect,
/// f_d = ρd (1 − a(wi)) (1 − a(wo)) / (π (1 − Ā)) with a the table's directional albedo and Ā its
/// cosine-weighted mean — reciprocal, and the total never exceeds 1 when ρd ≤ 1.
struct Diffuse {
    color: Texture,
    /// 1 / (π (1 − Ā)) per channel.
    norm: Rgb,
    /// The table's directional albedo (clamped to [0, 1]) on a grid over the projected disk
    /// (w.x, w.y) ∈ [−1, 1]², bilinear: cheaper than the table's own blend (no angles).
    albedo: Vec<Rgb>,
}

/// Nodes per side of the projected albedo grid.
const ALBEDO_GRID: usize = 33;

impl Diffuse {
    /// The tabulated albedo at `w` from the projected grid.
    #[inline]
    fn albedo_at(&self, w: Vec3) -> Rgb {
        let n = ALBEDO_GRID;
        let m = (n - 1) as f32;
        let fx = ((w.x + 1.0) * 0.5 * m).clamp(0.0, m);
        let fy = ((w.y + 1.0) * 0.5 * m).clamp(0.0, m);
        let (ix, iy) = ((fx as usize).min(n - 2), (fy as usize).min(n - 2));
        let (tx, ty) = (fx - ix as f32, fy - iy as f32);
        let a = &self.albedo;
        let k = iy * n + ix;
        (a[k] * (1.0 - tx) + a[k + 1] * tx) * (1.0 - ty)
            + (a[k + n] * (1.0 - tx) + a[k + n + 1] * tx) * ty
    }
}

impl TableBrdf {
    /// Wraps `table`.
    pub fn new(table: Arc<Table>) -> TableBrdf {
        let albedo = table.albedo(Vec3::Z);
        TableBrdf {
            table,
            albedo,
            diffuse: None,
        }
    }

    /// Adds a diffuse base of reflectance `color` (components in [0, 1]).
    pub fn with_diffuse(mut self, color: Texture) -> TableBrdf {
        if color.constant() == Some(Rgb::ZERO) {
            return self;
        }
        // Ā = ∫ a(w) cos θ dω / π, by the midpoint rule in cos² θ (uniform in projected area).
        let steps = 64;
        let mut mean = Rgb::ZERO;
        for i in 0..steps {
            let c2 = (i as f32 + 0.5) / steps as f32;
            for k in 0..steps {
                let phi = (k as f32 + 0.5) / steps as f32 * std::f32::consts::TAU;
                let (st, ct) = ((1.0 - c2).sqrt(), c2.sqrt());
                let w = Vec3::new(st * phi.cos(), st * phi.sin(), ct);
                mean += self.dir_albedo(w);
            }
        }
        mean /= (steps * steps) as f32;
        let norm = (Rgb::ONE - mean).max(Rgb::splat(1e-4)).recip() * std::f32::consts::FRAC_1_PI;
        let n = ALBEDO_GRID;
        let albedo = (0..n * n)
            .map(|k| {
                let x = (k % n) as f32 / (n - 1) as f32 * 2.0 - 1.0;
                let y = (k / n) as f32 / (n - 1) as f32 * 2.0 - 1.0;
                // Outside the disk, the rim's value (bilinear taps near the rim reach there).
                let r = (x * x + y * y).sqrt();
                let (x, y) = if r > 0.999 {
                    (x / r * 0.999, y / r * 0.999)
                } else {
                    (x, y)
                };
                let z = (1.0 - x * x - y * y).max(0.0).sqrt();
                self.dir_albedo(Vec3::new(x, y, z))
            })
            .collect();
        self.diffuse = Some(Diffuse {
            color,
            norm,
            albedo,
        });
        self
    }

    /// The table's directional albedo at `w`, clamped to [0, 1].
    fn dir_albedo(&self, w: Vec3) -> Rgb {
        self.table.albedo(w).clamp(Rgb::ZERO, Rgb::ONE)
    }
}

impl Brdf for TableBrdf {
    fn eval(&self, wi: Vec3, wo: Vec3, uv: Vec2) -> Rgb {
        self.hit(wi, uv).eval_pdf(wo.normalize_or_zero()).0
    }

    fn pdf(&self, wi: Vec3, wo: Vec3, uv: Vec2) -> f32 {
        self.hit(wi, uv).pdf(wo.normalize_or_zero())
    }

    fn sample(&self, wi: Vec3, u: Vec2, uv: Vec2) -> Option<BrdfSample> {
        self.hit(wi, uv).sample(u)
    }

    fn bind(&self, wi: Vec3, uv: Vec2) -> Option<HitBrdf<'_>> {
        Some(HitBrdf::Table(self.hit(wi, uv)))
    }

    fn needs_frame(&self) -> bool {
        true
    }

    fn needs_uv(&self) -> bool {
        self.diffuse
            .as_ref()
            .is_some_and(|d| !d.color.is_constant())
    }

    fn albedo(&self, uv: Vec2) -> Rgb {
        match &self.diffuse {
            None => self.albedo,
            Some(d) => {
                let a = self.albedo.clamp(Rgb::ZERO, Rgb::ONE);
                a + d.color.at(uv) * (Rgb::ONE - a)
            }
        }
    }

    fn table(&self) -> Option<&Table> {
        Some(&self.table)
    }
}

/// A [`TableBrdf`] at one vertex: the incident direction located in the table, and the diffuse
/// base's reflectance, share of the samples and wi-side factor.
pub struct TableHit<'a> {
    brdf: &'a TableBrdf,
    q: Incident,
    /// ρd (1 − a(wi)) · 1 / (π (1 − Ā)), per channel (zero without a base).
    kd: Rgb,
    /// Probability of sampling the base.
    q_diffuse: f32,
}

impl TableBrdf {
    /// The BRDF at a vertex with incident direction `wi` (any length) and surface point `uv`.
    #[inline]
    pub fn hit(&self, wi: Vec3, uv: Vec2) -> TableHit<'_> {
        let wi = wi.normalize_or_zero();
        let q = self.table.incident_at(wi);
        let (mut kd, mut q_diffuse) = (Rgb::ZERO, 0.0);
        if let Some(d) = &self.diffuse {
            if wi.z > 0.0 {
                let rho = d.color.at(uv).clamp(Rgb::ZERO, Rgb::ONE);
                let ai = d.albedo_at(wi);
                let k = rho * (Rgb::ONE - ai);
                let (sd, ss) = (k.element_sum(), ai.element_sum());
                q_diffuse = if sd <= 0.0 {
                    0.0
                } else {
                    (sd / (sd + ss)).clamp(0.05, 0.95)
                };
                kd = k * d.norm;
            }
        }
        TableHit {
            brdf: self,
            q,
            kd,
            q_diffuse,
        }
    }
}

impl TableHit<'_> {
    /// The diffuse base's f towards unit `wo` (zero without a base).
    #[inline]
    fn diffuse(&self, wo: Vec3) -> Rgb {
        match &self.brdf.diffuse {
            Some(d) if self.q_diffuse > 0.0 && wo.z > 0.0 => self.kd * (Rgb::ONE - d.albedo_at(wo)),
            _ => Rgb::ZERO,
        }
    }

    /// Mixes the table's density with the base's cosine density.
    #[inline]
    fn mix(&self, p: f32, wo: Vec3) -> f32 {
        let q = self.q_diffuse;
        let p = if q > 0.0 && wo.z > 0.0 {
            (1.0 - q) * p + q * wo.z * std::f32::consts::FRAC_1_PI
        } else {
            p
        };
        if p.is_finite() {
            p
        } else {
            0.0
        }
    }

    /// f (without the cosine) and the sampling density towards unit `wo`.
    #[inline]
    pub fn eval_pdf(&self, wo: Vec3) -> (Rgb, f32) {
        let (f, p) = self.brdf.table.eval_pdf(&self.q, wo);
        let f = f + self.diffuse(wo);
        let f = if f.is_finite() {
            f.max(Rgb::ZERO)
        } else {
            Rgb::ZERO
        };
        (f, self.mix(p, wo))
    }

    /// The sampling density towards unit `wo`.
    #[inline]
    pub fn pdf(&self, wo: Vec3) -> f32 {
        self.mix(self.brdf.table.pdf_at(&self.q, wo), wo)
    }

    /// An upper bound of f towards unit `wo` that costs one blend (see [`Table::bound`]).
    #[inline]
    pub fn bound(&self, wo: Vec3) -> Rgb {
        self.brdf.table.bound(&self.q, wo) + self.diffuse(wo)
    }

    /// Samples the base (cosine-weighted) or the table, and weighs by f · cos / pdf.
    pub fn sample(&self, u: Vec2) -> Option<BrdfSample> {
        let q = self.q_diffuse;
        let wo = if u.x < q {
            let ux = (u.x / q).min(1.0 - f32::EPSILON);
            crate::math::sampling::cosine_hemisphere(Vec2::new(ux, u.y))
        } else {
            let ux = ((u.x - q) / (1.0 - q)).min(1.0 - f32::EPSILON);
            self.brdf.table.sample_at(&self.q, ux, u.y)?
        };
        if !(wo.z > 0.0) {
            return None;
        }
        // Evaluated at the normalized direction, as `Brdf::eval` and `Brdf::pdf` see it (narrow
        // lobes are steep enough in s for the last bits of |wo| to show).
        let (f, pdf) = self.eval_pdf(wo.normalize_or_zero());
        if !(pdf > 0.0) {
            return None;
        }
        let weight = f * (wo.z / pdf);
        weight.is_finite().then_some(BrdfSample { wo, weight, pdf })
    }
}
