//! `tabulated`: a custom lighting model — any Lua function f(wi, wo) → rgb — tabulated over cell
//! pairs exactly like a Kirchhoff model (see [`crate::kirchhoff::table`] for the cells, the
//! interpolation and the sampling), so it renders at table-lookup cost with no Lua at render time.
//!
//! Parameters:
//! - `fn` (Lua function, required): `function(wix, wiy, wiz, wox, woy, woz) return r, g, b end`,
//!   directions in the surface frame (x = tangent, y = binormal, z = normal), both pointing away
//!   from the surface; returns f without the cosine (a grey number or `{r, g, b}` also work).
//! - `cells` ({theta, phi}, default {16, 64}): cells per hemisphere.
//! - `samples` (integer, default 1): directions per cell side averaged for each cell pair
//!   (`samples`⁴ calls per pair).
//!
//! The table is made reciprocal (f_ij and f_ji are averaged) and its albedo is capped at 1.

use super::{Brdf, BrdfRef, BrdfSample};
use crate::kirchhoff::cells::Cells;
use crate::kirchhoff::table::Table;
use crate::math::{Rgb, Vec2, Vec3};
use crate::params::Params;
use crate::params::{Default, Entry, Param, Range, Signature, Type};
use crate::texture::Texture;
use anyhow::{anyhow, Result};
use glam::DVec3;
use mlua::MultiValue;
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
    /// Directional albedo per incident cell.
    cell_albedo: Vec<Rgb>,
    /// 1 / (π (1 − Ā)) per channel.
    norm: Rgb,
}

impl TableBrdf {
    /// Wraps `table`.
    pub fn new(table: Arc<Table>) -> TableBrdf {
        let albedo = table.albedo(table.cells.index_of(DVec3::Z));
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
        let cells = self.table.cells;
        let cell_albedo: Vec<Rgb> = (0..cells.count())
            .map(|i| self.table.albedo(i).clamp(Rgb::ZERO, Rgb::ONE))
            .collect();
        let mut mean = Rgb::ZERO;
        for (i, a) in cell_albedo.iter().enumerate() {
            mean += *a * (cells.projected(i) / std::f64::consts::PI) as f32;
        }
        let norm = (Rgb::ONE - mean).max(Rgb::splat(1e-4)).recip() * std::f32::consts::FRAC_1_PI;
        self.diffuse = Some(Diffuse {
            color,
            cell_albedo,
            norm,
        });
        self
    }

    /// The table's interpolated directional albedo at `w`.
    fn dir_albedo(d: &Diffuse, cells: &crate::kirchhoff::cells::Cells, w: DVec3) -> Rgb {
        cells
            .neighbours(w)
            .iter()
            .map(|(i, wt)| d.cell_albedo[*i] * *wt as f32)
            .sum()
    }

    /// The diffuse term (when `wo` is given) and the probability of sampling it, for unit wi.
    fn diffuse_at(&self, wi: DVec3, wo: Option<DVec3>, uv: Vec2) -> (Rgb, f64) {
        let Some(d) = &self.diffuse else {
            return (Rgb::ZERO, 0.0);
        };
        let cells = &self.table.cells;
        let rho = d.color.at(uv).clamp(Rgb::ZERO, Rgb::ONE);
        let ai = Self::dir_albedo(d, cells, wi);
        let kd = rho * (Rgb::ONE - ai);
        let sd = kd.element_sum() as f64;
        let ss = ai.element_sum() as f64;
        let q = if sd <= 0.0 {
            0.0
        } else {
            (sd / (sd + ss)).clamp(0.05, 0.95)
        };
        let f = match wo {
            Some(wo) if wo.z > 0.0 && wi.z > 0.0 => {
                kd * (Rgb::ONE - Self::dir_albedo(d, cells, wo)) * d.norm
            }
            _ => Rgb::ZERO,
        };
        (f, q)
    }
}

impl Brdf for TableBrdf {
    fn eval(&self, wi: Vec3, wo: Vec3, uv: Vec2) -> Rgb {
        let (wi, wo) = (
            wi.as_dvec3().normalize_or_zero(),
            wo.as_dvec3().normalize_or_zero(),
        );
        let f = self.table.eval(wi, wo) + self.diffuse_at(wi, Some(wo), uv).0;
        if f.is_finite() {
            f.max(Rgb::ZERO)
        } else {
            Rgb::ZERO
        }
    }

    fn pdf(&self, wi: Vec3, wo: Vec3, uv: Vec2) -> f32 {
        let (wi, wo) = (
            wi.as_dvec3().normalize_or_zero(),
            wo.as_dvec3().normalize_or_zero(),
        );
        let mut p = self.table.pdf(wi, wo);
        let q = self.diffuse_at(wi, None, uv).1;
        if q > 0.0 && wo.z > 0.0 && wi.z > 0.0 {
            p = (1.0 - q) * p + q * wo.z * std::f64::consts::FRAC_1_PI;
        }
        if p.is_finite() {
            p.min(f32::MAX as f64) as f32
        } else {
            0.0
        }
    }

    fn sample(&self, wi: Vec3, u: Vec2, uv: Vec2) -> Option<BrdfSample> {
        let wi64 = wi.as_dvec3().try_normalize()?;
        if !(wi64.z > 0.0) {
            return None;
        }
        let q = self.diffuse_at(wi64, None, uv).1;
        let wo = if (u.x as f64) < q {
            let ux = ((u.x as f64 / q) as f32).min(1.0 - f32::EPSILON);
            crate::math::sampling::cosine_hemisphere(Vec2::new(ux, u.y))
        } else {
            let ux = (u.x as f64 - q) / (1.0 - q);
            self.table.sample(wi64, ux, u.y as f64)?.as_vec3()
        };
        if !(wo.z > 0.0) {
            return None;
        }
        let pdf = self.pdf(wi, wo, uv);
        if !(pdf > 0.0) {
            return None;
        }
        let weight = self.eval(wi, wo, uv) * (wo.z / pdf);
        weight.is_finite().then_some(BrdfSample { wo, weight, pdf })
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

/// A lighting model written in Lua.
pub static MODEL_FN: Signature = Signature {
    human: "function(wix, wiy, wiz, wox, woy, woz) → r, g, b",
    alias: "lustre.ModelFunction",
    luals: "fun(wix: number, wiy: number, wiz: number, wox: number, woy: number, woz: number): number, number?, number?",
};

/// The registered plugin and its parameters.
pub const ENTRY: Entry<BrdfRef> = Entry {
    name: "tabulated",
    doc: "a custom lighting model: a Lua f(wi, wo) tabulated over hemisphere cells",
    params: &[
        Param::required(
            "fn",
            Type::Function(&MODEL_FN),
            "the model f(wi, wo) without the cosine, directions in the surface frame",
        ),
        Param::new(
            "cells",
            Type::Numbers(2, "{theta, phi}"),
            Default::Numbers(&[16.0, 64.0]),
            "table cells per hemisphere: latitude bands × azimuth sectors",
        ),
        Param::integer(
            "samples",
            Range::closed(1.0, 8.0),
            1,
            "directions per cell side averaged for each cell pair (samples⁴ calls per pair)",
        ),
    ],
    example: r#"{ type = "tabulated", cells = {8, 32},
  fn = function(wix, wiy, wiz, wox, woy, woz)
    local hz = wiz + woz
    return 0.2 + 2 * (hz * hz / ((wix + wox) ^ 2 + (wiy + woy) ^ 2 + hz * hz)) ^ 20
  end }"#,
    source: file!(),
    build,
};

/// Reads `cells = {theta, phi}` (with its declared default).
pub fn read_cells(p: &mut Params) -> Result<Cells> {
    let v = p.numbers_or_default("cells")?;
    let ok = |x: f64| x == x.trunc() && (1.0..=512.0).contains(&x);
    if !(ok(v[0]) && ok(v[1])) || v[0] * v[1] > 8192.0 {
        return Err(p.error_at(
            "cells",
            &format!(
                "{}: integers in [1, 512] with theta · phi ≤ 8192; got {{{}, {}}}",
                p.expects("cells"),
                v[0],
                v[1]
            ),
        ));
    }
    Ok(Cells {
        n_theta: v[0] as usize,
        n_phi: v[1] as usize,
    })
}

/// Builds a `tabulated` BRDF.
pub fn build(p: &mut Params) -> Result<BrdfRef> {
    let path = p.key_path("fn");
    let f = p.function("fn")?;
    let cells = read_cells(p)?;
    let k = p.integer("samples")? as usize;
    let ctx = p.lua().cloned().ok_or_else(|| {
        anyhow!(
            "{}: {path}: Lua models need a scene loaded by Lustre",
            p.file()
        )
    })?;
    let n = cells.count();
    let file = p.file().to_string();
    let line = f
        .info()
        .line_defined
        .map(|l| format!(" (the function at line {l})"))
        .unwrap_or_default();
    let values = ctx.bake(&f, &path, n, |sb, f, uv| {
        let i = ((uv.y as f64 * n as f64) as usize).min(n - 1);
        let j = ((uv.x as f64 * n as f64) as usize).min(n - 1);
        let mut acc = [0.0f64; 3];
        for a in 0..k * k {
            let wi = cells.sample(i, ((a / k) as f64 + 0.5) / k as f64, ((a % k) as f64 + 0.5) / k as f64);
            for b in 0..k * k {
                let wo = cells.sample(j, ((b / k) as f64 + 0.5) / k as f64, ((b % k) as f64 + 0.5) / k as f64);
                let r: MultiValue = sb.call(f, (wi.x, wi.y, wi.z, wo.x, wo.y, wo.z))?;
                let c = crate::texture::lua::parse_result(&r)
                    .filter(|c| c.is_finite() && c.min_element() >= 0.0)
                    .ok_or_else(|| {
                        anyhow!(
                            "{file}: {path}: at wi = ({:.3}, {:.3}, {:.3}), wo = ({:.3}, {:.3}, {:.3}): a lighting model must return finite, non-negative r, g, b{line}",
                            wi.x, wi.y, wi.z, wo.x, wo.y, wo.z
                        )
                    })?;
                for (o, x) in acc.iter_mut().zip([c.x, c.y, c.z]) {
                    *o += x as f64 / (k * k * k * k) as f64;
                }
            }
        }
        Ok(acc)
    })?;
    let table = Table::from_values(cells, values);
    Ok(Arc::new(TableBrdf::new(Arc::new(table))))
}
