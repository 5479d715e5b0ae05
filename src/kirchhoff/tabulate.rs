//! Filling a [`Table`] from scatterers: each incident node's lobe is the power its scatterers
//! send into each outgoing direction, deposited over s = wi_xy + wo_xy with the interpolation's
//! own weights (bilinear to the four nodes around s, divided by the nodes' tent areas), so the
//! interpolated table carries exactly the power deposited. Each node averages `samples`²
//! stratified incident directions over its cell of the incident grid (a box prefilter, which
//! also averages speckle), and a first pass at the nodes alone places the s axes where the
//! power is ([`super::lobe_axes`]).

use super::fresnel::Fresnel;
use super::incident::IncidentGrid;
use super::lobe_axes::Histograms;
use super::table::{Raw, Table};
use glam::DVec3;
use rayon::prelude::*;

/// A scatterer: `scatter(wi, out)` calls `out(wo, power)` for the light sent from `wi` towards
/// `wo` (powers without the Fresnel factor the table factors out).
pub type Scatter<'a> = &'a (dyn Fn(DVec3, &mut dyn FnMut(DVec3, f64)) + Sync);

/// The shape of a table.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct Layout {
    /// The incident nodes.
    pub incident: IncidentGrid,
    /// Nodes per s axis.
    pub lobe: usize,
    /// Incident directions per node side averaged.
    pub samples: usize,
}

/// The largest |θ| of a jittered incident direction (89.5°).
const THETA_LIMIT: f64 = 89.5 * std::f64::consts::PI / 180.0;

/// The jittered incident directions of node `slice`, with weights summing to 1.
fn incident_samples(grid: &IncidentGrid, slice: usize, k: usize) -> Vec<(DVec3, f64)> {
    let np = grid.phi_nodes();
    let (t, p) = ((slice / np) as f64, (slice % np) as f64);
    let k = k.max(1);
    let d_theta = super::incident::THETA_MAX / (grid.n_theta - 1) as f64;
    let t_limit = THETA_LIMIT / d_theta;
    let mut out = Vec::with_capacity(k * k);
    for a in 0..k {
        for b in 0..k {
            let (dt, dp) = if k == 1 {
                (0.0, 0.0)
            } else {
                (
                    (a as f64 + 0.5) / k as f64 - 0.5,
                    (b as f64 + 0.5) / k as f64 - 0.5,
                )
            };
            let tt = (t + dt).clamp(-t_limit, t_limit);
            out.push((grid.at(tt, p + dp), 1.0 / (k * k) as f64));
        }
    }
    out
}

/// Hands source `i` (built on demand, so only one is alive at a time) to the callback, with the
/// RGB weight of its power.
pub type Sources<'a> = &'a (dyn Fn(usize, &mut dyn FnMut(Scatter, [f64; 3])) + Sync);

/// Tabulates `count` sources on `layout`, factoring out `fresnel`.
pub fn tabulate(
    layout: &Layout,
    fresnel: Option<Fresnel>,
    count: usize,
    sources: Sources,
) -> Table {
    let grid = layout.incident;
    let lum = |rgb: [f64; 3]| (rgb[0] + rgb[1] + rgb[2]) / 3.0;
    // Pass 1: where the power goes, at the nodes themselves.
    let mut hist = Histograms::default();
    hist.reach_grid(&grid);
    for i in 0..count {
        sources(i, &mut |scatter, rgb| {
            let w = lum(rgb);
            let h = (0..grid.count())
                .into_par_iter()
                .map(|slice| {
                    let mut h = Histograms::default();
                    let wi = grid.direction(slice);
                    scatter(wi, &mut |wo, p| h.add((wi.x + wo.x, wi.y + wo.y), p * w));
                    h
                })
                .reduce(Histograms::default, Histograms::merge);
            hist = std::mem::take(&mut hist).merge(h);
        });
    }
    let sym = grid.symmetry;
    let axes = hist.axes(layout.lobe, [sym.mirror_x, sym.mirror_y]);
    let (nx, ny) = (axes[0].len(), axes[1].len());
    let tents: Vec<f64> = (0..ny)
        .flat_map(|iy| {
            let axes = &axes;
            (0..nx).map(move |ix| (axes[0].tent(ix) * axes[1].tent(iy)) as f64)
        })
        .collect();
    // Pass 2: deposit every sample's power with the interpolation weights.
    let mut values = vec![[0.0f64; 3]; grid.count() * nx * ny];
    let (rx, ry) = (axes[0].range(), axes[1].range());
    for i in 0..count {
        sources(i, &mut |scatter, rgb| {
            values
                .par_chunks_mut(nx * ny)
                .enumerate()
                .for_each(|(slice, acc)| {
                    for (wi, ws) in incident_samples(&grid, slice, layout.samples) {
                        if !(wi.z > 0.0) {
                            continue;
                        }
                        scatter(wi, &mut |wo: DVec3, p: f64| {
                            if !(wo.z > 0.0 && p > 0.0 && p.is_finite()) {
                                return;
                            }
                            let sx = ((wi.x + wo.x) as f32).clamp(rx.0, rx.1);
                            let sy = ((wi.y + wo.y) as f32).clamp(ry.0, ry.1);
                            let (Some((ix, tx)), Some((iy, ty))) =
                                (axes[0].locate(sx), axes[1].locate(sy))
                            else {
                                return;
                            };
                            let (tx, ty) = (tx as f64, ty as f64);
                            let base = iy * nx + ix;
                            for (n, w) in [
                                (base, (1.0 - tx) * (1.0 - ty)),
                                (base + 1, tx * (1.0 - ty)),
                                (base + nx, (1.0 - tx) * ty),
                                (base + nx + 1, tx * ty),
                            ] {
                                if w > 0.0 {
                                    let q = p * ws * w / tents[n];
                                    for c in 0..3 {
                                        acc[n][c] += q * rgb[c];
                                    }
                                }
                            }
                        });
                    }
                });
        });
    }
    Table::encode(Raw {
        incident: grid,
        axes,
        fresnel,
        values,
        deposited: true,
    })
}
