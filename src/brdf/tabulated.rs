//! `tabulated`: a custom lighting model — any Lua function f(wi, wo) → rgb — tabulated like a
//! Kirchhoff model (see [`crate::kirchhoff::table`] for the layout, the interpolation and the
//! sampling), so it renders at table-lookup cost with no Lua at render time.
//!
//! Parameters:
//! - `fn` (Lua function, required): `function(wix, wiy, wiz, wox, woy, woz) return r, g, b end`,
//!   directions in the surface frame (x = tangent, y = binormal, z = normal), both pointing away
//!   from the surface; returns f without the cosine (a grey number or `{r, g, b}` also work).
//! - `incident` ({theta, phi}, default {12, 24}): incident directions tabulated.
//! - `lobe` (integer in [8, 256], default 48): nodes per axis of each lobe (placed by a first,
//!   coarse evaluation where the model's values are).
//! - `symmetry` (`"none"` | `"x"` | `"y"` | `"xy"`, default `"none"`): mirror symmetries of the
//!   model to store once.
//! - `samples` (integer in [1, 8], default 1): evaluations per node side averaged (`samples`²
//!   calls per node).
//!
//! The table's albedo is capped at 1; lookups are exactly reciprocal (see the table's docs).

pub use super::table::TableBrdf;
use super::BrdfRef;
use crate::kirchhoff::incident::{IncidentGrid, Symmetry};
use crate::kirchhoff::lobe_axes::{self, Histograms};
use crate::kirchhoff::table::{Raw, Table};
use crate::kirchhoff::tabulate::Layout;
use crate::math::Vec2;
use crate::params::Params;
use crate::params::{Default, Entry, Param, Range, Signature, Type};
use anyhow::{anyhow, Result};
use mlua::MultiValue;
use std::sync::Arc;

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
        INCIDENT,
        LOBE,
        Param::choice(
            "symmetry",
            &["none", "x", "y", "xy"],
            "mirror symmetries of the model, stored once",
        ),
        Param::integer(
            "samples",
            Range::closed(1.0, 8.0),
            1,
            "evaluations per node side averaged (samples² calls per node)",
        ),
    ],
    example: r#"{ type = "tabulated", incident = {6, 16}, lobe = 32,
  fn = function(wix, wiy, wiz, wox, woy, woz)
    local hz = wiz + woz
    return 0.2 + 2 * (hz * hz / ((wix + wox) ^ 2 + (wiy + woy) ^ 2 + hz * hz)) ^ 20
  end }"#,
    source: file!(),
    build,
};

/// The `incident` parameter of tabulated models.
pub const INCIDENT: Param = Param::new(
    "incident",
    Type::Numbers(2, "{theta, phi}"),
    Default::Computed("{12, 24}"),
    "incident directions tabulated: nodes in θ (0 to 89°) × in φ over the circle",
);

/// The `lobe` parameter of tabulated models.
pub const LOBE: Param = Param::new(
    "lobe",
    Type::Integer(Range::closed(8.0, 256.0)),
    Default::Computed("48"),
    "nodes per axis of each lobe, over s = wi_xy + wo_xy",
);

/// Reads `incident = {theta, phi}` and `lobe` (with the given defaults); `cells`, the earlier
/// layout, is an error that says what replaced it.
pub fn read_layout(p: &mut Params, incident: [usize; 2], lobe: usize) -> Result<Layout> {
    if p.peek("cells").is_some() {
        return Err(p.error_at(
            "cells",
            "tables are no longer uniform cells: give incident = {theta, phi} (incident directions) and lobe = n (nodes per lobe axis) instead",
        ));
    }
    let v = match p.numbers("incident")? {
        Some(v) => v,
        None => vec![incident[0] as f64, incident[1] as f64],
    };
    let ok = |x: f64, lo: f64, hi: f64| x == x.trunc() && (lo..=hi).contains(&x);
    if !(ok(v[0], 2.0, 90.0) && ok(v[1], 4.0, 360.0)) {
        return Err(p.error_at(
            "incident",
            &format!(
                "{}: integers, theta in [2, 90] and phi in [4, 360]; got {{{}, {}}}",
                p.expects("incident"),
                v[0],
                v[1]
            ),
        ));
    }
    let lobe = p.integer_opt("lobe")?.map_or(lobe, |x| x as usize);
    Ok(Layout {
        incident: IncidentGrid::new(v[0] as usize, v[1] as usize, Symmetry::NONE),
        lobe,
        samples: 1,
    })
}

/// Reads `symmetry` (`"none"` | `"x"` | `"y"` | `"xy"`): the mirror symmetries to store once.
pub fn read_symmetry(p: &mut Params) -> Result<Symmetry> {
    let [mx, my] = match p.choice("symmetry")?.as_str() {
        "x" => [true, false],
        "y" => [false, true],
        "xy" => [true, true],
        _ => [false, false],
    };
    Ok(Symmetry {
        mirror_x: mx,
        mirror_y: my,
    })
}

/// Builds a `tabulated` BRDF.
pub fn build(p: &mut Params) -> Result<BrdfRef> {
    let path = p.key_path("fn");
    let f = p.function("fn")?;
    let mut layout = read_layout(p, [12, 24], 48)?;
    layout.incident.symmetry = read_symmetry(p)?;
    let k = p.integer("samples")? as usize;
    let ctx = p.lua().cloned().ok_or_else(|| {
        anyhow!(
            "{}: {path}: Lua models need a scene loaded by Lustre",
            p.file()
        )
    })?;
    let file = p.file().to_string();
    let line = f
        .info()
        .line_defined
        .map(|l| format!(" (the function at line {l})"))
        .unwrap_or_default();
    let grid = layout.incident;
    let count = grid.count();
    // f at (slice, s) through the scene's Lua; None below the horizon.
    let call = |sb: &crate::script::Sandbox,
                f: &mlua::Function,
                slice: usize,
                s: (f64, f64)|
     -> Result<Option<[f64; 3]>> {
        let wi = grid.direction(slice);
        let (mut ox, mut oy) = (s.0 - wi.x, s.1 - wi.y);
        let r2 = ox * ox + oy * oy;
        if r2 >= 1.0 {
            // Beyond the horizon: the value at the horizon, so interpolation near the rim (and
            // between incident nodes, whose horizons differ) sees a continuous lobe.
            let r = r2.sqrt() / 0.9999;
            (ox, oy) = (ox / r, oy / r);
        }
        let wo = glam::DVec3::new(ox, oy, (1.0 - ox * ox - oy * oy).max(0.0).sqrt());
        let r: MultiValue = sb.call(f, (wi.x, wi.y, wi.z, wo.x, wo.y, wo.z))?;
        let c = crate::texture::lua::parse_result(&r)
            .filter(|c| c.is_finite() && c.min_element() >= 0.0)
            .ok_or_else(|| {
                anyhow!(
                    "{file}: {path}: at wi = ({:.3}, {:.3}, {:.3}), wo = ({:.3}, {:.3}, {:.3}): a lighting model must return finite, non-negative r, g, b{line}",
                    wi.x, wi.y, wi.z, wo.x, wo.y, wo.z
                )
            })?;
        Ok(Some([c.x as f64, c.y as f64, c.z as f64]))
    };
    // A coarse pass on uniform axes places the nodes where the values are.
    let coarse = lobe_axes::uniform(-2.0, 2.0, 24);
    let cn = coarse.len();
    let side = |n: usize| (n as f64).sqrt().ceil() as usize;
    let texel = |uv: Vec2, res: usize| {
        let i = ((uv.y * res as f32) as usize).min(res - 1);
        let j = ((uv.x * res as f32) as usize).min(res - 1);
        i * res + j
    };
    let res = side(count * cn * cn);
    let vals = ctx.bake(&f, &path, res, |sb, f, uv| {
        let t = texel(uv, res);
        if t >= count * cn * cn {
            return Ok(None);
        }
        let (slice, n) = (t / (cn * cn), t % (cn * cn));
        let s = (coarse.nodes()[n % cn] as f64, coarse.nodes()[n / cn] as f64);
        Ok(call(sb, f, slice, s)?.map(|v| (s, v)))
    })?;
    let mut hist = Histograms::default();
    hist.reach_grid(&grid);
    for (s, v) in vals.into_iter().flatten() {
        hist.add(s, (v[0] + v[1] + v[2]) / 3.0);
    }
    let sym = layout.incident.symmetry;
    let axes = hist.axes(layout.lobe, [sym.mirror_x, sym.mirror_y]);
    let (nx, ny) = (axes[0].len(), axes[1].len());
    let nodes = nx * ny;
    let res = side(count * nodes);
    let vals = ctx.bake(&f, &path, res, |sb, f, uv| {
        let t = texel(uv, res);
        if t >= count * nodes {
            return Ok([0.0; 3]);
        }
        let (slice, n) = (t / nodes, t % nodes);
        let (ix, iy) = (n % nx, n / nx);
        // Point samples at the node, or k × k over the middle of its tent.
        let half = |a: &crate::math::grid2d::Axis, i: usize| {
            let l = if i > 0 { a.width(i - 1) } else { 0.0 };
            let r = if i + 1 < a.len() { a.width(i) } else { 0.0 };
            (0.5 * l.min(r.max(l)) as f64, 0.5 * r.min(l.max(r)) as f64)
        };
        let (hx, hy) = (half(&axes[0], ix), half(&axes[1], iy));
        let mut acc = [0.0f64; 3];
        for a in 0..k * k {
            let (fa, fb) = if k == 1 {
                (0.0, 0.0)
            } else {
                (
                    ((a % k) as f64 + 0.5) / k as f64 - 0.5,
                    ((a / k) as f64 + 0.5) / k as f64 - 0.5,
                )
            };
            let s = (
                axes[0].nodes()[ix] as f64 + fa * (hx.0 + hx.1),
                axes[1].nodes()[iy] as f64 + fb * (hy.0 + hy.1),
            );
            if let Some(v) = call(sb, f, slice, s)? {
                for c in 0..3 {
                    acc[c] += v[c] / (k * k) as f64;
                }
            }
        }
        Ok(acc)
    })?;
    let values = vals[..count * nodes].to_vec();
    let table = Table::encode(Raw {
        incident: grid,
        axes,
        fresnel: None,
        values,
        deposited: false,
    });
    Ok(Arc::new(TableBrdf::new(Arc::new(table))))
}
