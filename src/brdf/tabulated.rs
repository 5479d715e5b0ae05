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
use crate::scene::params::Params;
use crate::scene::value::Value;
use anyhow::{anyhow, Result};
use glam::DVec3;
use mlua::MultiValue;
use std::sync::Arc;

/// A BRDF that looks its values up in a [`Table`].
pub struct TableBrdf {
    /// The table.
    pub table: Arc<Table>,
    albedo: Rgb,
}

impl TableBrdf {
    /// Wraps `table`.
    pub fn new(table: Arc<Table>) -> TableBrdf {
        let albedo = table.albedo(table.cells.index_of(DVec3::Z));
        TableBrdf { table, albedo }
    }
}

impl Brdf for TableBrdf {
    fn eval(&self, wi: Vec3, wo: Vec3, _uv: Vec2) -> Rgb {
        let f = self.table.eval(
            wi.as_dvec3().normalize_or_zero(),
            wo.as_dvec3().normalize_or_zero(),
        );
        if f.is_finite() {
            f.max(Rgb::ZERO)
        } else {
            Rgb::ZERO
        }
    }

    fn pdf(&self, wi: Vec3, wo: Vec3, _uv: Vec2) -> f32 {
        let p = self.table.pdf(
            wi.as_dvec3().normalize_or_zero(),
            wo.as_dvec3().normalize_or_zero(),
        );
        if p.is_finite() {
            p.min(f32::MAX as f64) as f32
        } else {
            0.0
        }
    }

    fn sample(&self, wi: Vec3, u: Vec2, uv: Vec2) -> Option<BrdfSample> {
        let wi64 = wi.as_dvec3().try_normalize()?;
        let wo = self.table.sample(wi64, u.x as f64, u.y as f64)?.as_vec3();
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

    fn albedo(&self, _uv: Vec2) -> Rgb {
        self.albedo
    }

    fn table(&self) -> Option<&Table> {
        Some(&self.table)
    }
}

/// Reads `cells = {theta, phi}` with a default.
pub fn read_cells(p: &mut Params, default: Cells) -> Result<Cells> {
    match p.numbers("cells", 2)? {
        None => Ok(default),
        Some(v) => {
            let ok = |x: f64| x == x.trunc() && (1.0..=512.0).contains(&x);
            if !(ok(v[0]) && ok(v[1])) || v[0] * v[1] > 8192.0 {
                return Err(p.error_at(
                    "cells",
                    &format!(
                        "expected {{theta, phi}}: integers in [1, 512] with theta · phi ≤ 8192, got {{{}, {}}}",
                        v[0], v[1]
                    ),
                ));
            }
            Ok(Cells {
                n_theta: v[0] as usize,
                n_phi: v[1] as usize,
            })
        }
    }
}

/// Builds a `tabulated` BRDF.
pub fn build(p: &mut Params) -> Result<BrdfRef> {
    let path = p.key_path("fn");
    let f = match p.take("fn") {
        Some(Value::Function(f)) => f,
        other => {
            let got = other.map_or("nothing".to_string(), |v| v.show());
            return Err(p.error_at(
                "fn",
                &format!("expected a Lua function f(wi, wo), got {got}"),
            ));
        }
    };
    let cells = read_cells(
        p,
        Cells {
            n_theta: 16,
            n_phi: 64,
        },
    )?;
    let k = p.integer_or("samples", 1, 1, 8)? as usize;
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
