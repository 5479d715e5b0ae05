//! `threads`: the thread model of the paper's Fig. 6, as a height field. Parallel cylindrical
//! threads of radius r run along x (the tangent) with their axes at y = k·spacing and at height
//! 0: h(y) = √(r² − d²), d the distance to the nearest axis, clamped at 0 between threads (where
//! threads overlap, spacing < 2r, the higher cap wins).
//!
//! With `woven = true` the patch is a plain weave: warp threads along x at y = k·spacing and weft
//! threads along y at x = l·spacing, each passing alternately over and under the threads it
//! crosses. Warp k goes over weft l where k + l is even. Each thread's axis rises and dives
//! sinusoidally along it, between heights 0 and 2A with A = crimp·r, reaching 2A (over) at the
//! crossings where it is on top and 0 (under) where it is below; the surface is the highest of
//! the warp layer, the weft layer and the floor h = 0. With crimp = 1 the upper thread just
//! clears the lower one at a crossing.
//!
//! Parameters:
//! - `radius` (number > 0, µm, required): r, the thread radius.
//! - `spacing` (number ≥ radius, µm, required): the distance between neighbouring thread axes
//!   (spacing < 2r makes the threads overlap; below r one thread would hide its neighbour, an
//!   error).
//! - `woven` (boolean, default `false`): a plain weave instead of parallel threads.
//! - `crimp` (number in [0, 4], default 1; only with `woven = true`): A/r, the rise of a thread
//!   over a crossing.
//!
//! Periodicity: the spacing is snapped so a whole number of threads (an even number when woven,
//! for the over/under alternation) fits the patch: spacing′ = size / round(size / spacing). It is
//! an error if this changes the spacing by more than 1%, or if r spans fewer than 2 grid spacings.

use super::{location, num, Grid, HeightField, Microsurface, MicrosurfaceRef};
use crate::params::value::show_number;
use crate::params::Params;
use crate::params::{Entry, Param, Range, Type};
use anyhow::{anyhow, Result};
use std::f64::consts::PI;
use std::sync::Arc;

/// Largest relative change of the spacing allowed by the snapping.
const SPACING_TOLERANCE: f64 = 0.01;

/// Parallel or woven cylindrical threads.
#[derive(Clone, Debug)]
pub struct Threads {
    /// Thread radius, µm.
    pub radius: f64,
    /// Requested axis spacing, µm.
    pub spacing: f64,
    /// Plain weave instead of parallel threads.
    pub woven: bool,
    /// Rise over a crossing in units of the radius (woven only).
    pub crimp: f64,
    at: String,
}

/// The registered plugin and its parameters.
pub const ENTRY: Entry<MicrosurfaceRef> = Entry {
    name: "threads",
    doc: "parallel cylindrical threads, or a plain weave of them (the paper's Fig. 6)",
    params: &[
        Param::required(
            "radius",
            Type::Number(Range::POSITIVE),
            "r, the thread radius in µm",
        ),
        Param::required(
            "spacing",
            Type::Number(Range::POSITIVE),
            "distance between neighbouring thread axes in µm (at least the radius)",
        ),
        Param::bool(
            "woven",
            false,
            "a plain weave of warp and weft instead of parallel threads",
        ),
        Param::number(
            "crimp",
            Range::closed(0.0, 4.0),
            1.0,
            "rise of a woven thread over a crossing, in radii (woven = true only)",
        ),
    ],
    example: r#"{ type = "threads", radius = 2, spacing = 4, size = 16 }"#,
    source: file!(),
    build,
};

/// Builds [`Threads`] from their parameters.
pub fn build(p: &mut Params) -> Result<MicrosurfaceRef> {
    let radius = p.number("radius")?;
    let spacing = p.number("spacing")?;
    if spacing < radius {
        return Err(p.error_at(
            "spacing",
            &format!(
                "a spacing of {} µm is less than the radius {} µm (threads would hide their \
                 neighbours); use spacing ≥ radius",
                show_number(spacing),
                show_number(radius)
            ),
        ));
    }
    let woven = p.bool("woven")?;
    let crimp = if woven {
        p.number("crimp")?
    } else {
        if p.has("crimp") {
            return Err(p.error_at(
                "crimp",
                "only woven threads have a crimp (set woven = true)",
            ));
        }
        0.0
    };
    Ok(Arc::new(Threads {
        radius,
        spacing,
        woven,
        crimp,
        at: location(p, "spacing"),
    }))
}

impl Threads {
    /// Threads with these parameters.
    pub fn new(radius: f64, spacing: f64, woven: bool, crimp: f64) -> Threads {
        Threads {
            radius,
            spacing,
            woven,
            crimp,
            at: "threads.spacing".into(),
        }
    }

    /// The number of threads across a patch of side `size` µm (per direction), after snapping.
    pub fn count(&self, size: f64) -> Result<usize> {
        let count = if self.woven {
            2 * ((size / (2.0 * self.spacing)).round() as usize).max(1)
        } else {
            ((size / self.spacing).round() as usize).max(1)
        };
        let snapped = size / count as f64;
        if (snapped - self.spacing).abs() > SPACING_TOLERANCE * self.spacing {
            let unit = if self.woven { 2.0 } else { 1.0 } * self.spacing;
            let k = (size / unit).round().max(1.0);
            return Err(anyhow!(
                "{}: a periodic patch of {} µm holds {} threads at a spacing of {} µm{}; use a \
                 patch size that is a multiple of {} µm (e.g. size = {}) or a spacing of {} µm",
                self.at,
                show_number(size),
                num(size / self.spacing),
                show_number(self.spacing),
                if self.woven {
                    " (a plain weave needs an even number)"
                } else {
                    ""
                },
                num(unit),
                num(k * unit),
                num(size / count as f64)
            ));
        }
        Ok(count)
    }
}

/// Grid geometry shared by both thread layers.
struct Layout {
    /// Samples per side.
    n: usize,
    /// Threads per side.
    count: usize,
    /// µm per unit of the integer offsets `i · count − k · n`.
    unit: f64,
    /// Radius, µm.
    r: f64,
    /// Crimp amplitude A, µm.
    a: f64,
}

impl Layout {
    /// The height of the layer of threads running along the grid's first index: `along` is the
    /// index along the threads, `across` the index across them (axis k at `across` = k·n/count).
    /// `shift` = 0 for the warp and 1 for the weft (which dives where the warp rises). −∞ off
    /// every thread.
    fn layer(&self, along: usize, across: usize, shift: f64) -> f64 {
        let (n, count) = (self.n as i64, self.count as i64);
        let q = across as i64 * count;
        let k0 = q.div_euclid(n);
        let mut best = f64::NEG_INFINITY;
        for k in [k0, k0 + 1] {
            // The distance to axis k from exact integers, so grid points on a thread's edge
            // give exactly 0.
            let dy = (q - k * n) as f64 * self.unit;
            if dy.abs() < self.r {
                let axis = if self.a > 0.0 {
                    let x = (along as i64 * count) as f64 / n as f64;
                    let kk = k.rem_euclid(count) as f64;
                    self.a * (1.0 + (PI * (x + kk + shift)).cos())
                } else {
                    0.0
                };
                best = best.max(axis + (self.r * self.r - dy * dy).sqrt());
            }
        }
        best
    }
}

impl Microsurface for Threads {
    fn sample(&self, grid: Grid) -> Result<HeightField> {
        let count = self.count(grid.size)?;
        let dg = grid.size / grid.n as f64;
        if self.radius < 2.0 * dg {
            return Err(anyhow!(
                "{}: a thread radius of {} µm is not resolved by a grid spacing of {} µm (it must \
                 span at least 2 spacings); use resolution ≥ {}",
                self.at,
                show_number(self.radius),
                num(dg),
                (2.0 * grid.size / self.radius).ceil()
            ));
        }
        let n = grid.n;
        let lay = Layout {
            n,
            count,
            unit: grid.size / (n * count) as f64,
            r: self.radius,
            a: self.crimp * self.radius,
        };
        let mut h = Vec::with_capacity(n * n);
        for j in 0..n {
            for i in 0..n {
                let mut z = lay.layer(i, j, 0.0).max(0.0);
                if self.woven {
                    z = z.max(lay.layer(j, i, 1.0));
                }
                h.push(z);
            }
        }
        Ok(HeightField {
            n,
            size: grid.size,
            h,
        })
    }
}
