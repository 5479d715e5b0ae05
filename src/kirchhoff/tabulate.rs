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
use crate::math::grid2d::Axis;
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

/// An owned scatterer (see [`Scatter`]).
pub type BoxedScatter<'a> = Box<dyn Fn(DVec3, &mut dyn FnMut(DVec3, f64)) + Sync + 'a>;

/// A built source: its scatterer, the RGB weight of its power and the heap bytes it holds.
pub struct Source<'a> {
    /// The scatterer (see [`Scatter`]).
    pub scatter: BoxedScatter<'a>,
    /// RGB weight of its power.
    pub rgb: [f64; 3],
    /// Heap bytes it holds (decides whether it is kept between the two passes).
    pub bytes: usize,
}

/// Built sources are kept from the first pass to the second while they hold at most this many
/// bytes in all; the others are built again.
pub const KEEP_BYTES: usize = 24 << 20;

/// Tabulates `count` sources on `layout`, factoring out `fresnel`.
pub fn tabulate(
    layout: &Layout,
    fresnel: Option<Fresnel>,
    count: usize,
    sources: Sources,
) -> Table {
    let grid = layout.incident;
    let mut hist = Histograms::default();
    hist.reach_grid(&grid);
    for i in 0..count {
        sources(i, &mut |scatter, rgb| {
            node_histogram(&grid, &mut hist, scatter, rgb)
        });
    }
    let mut fill = Fill::new(layout, &hist);
    for i in 0..count {
        sources(i, &mut |scatter, rgb| fill.deposit(scatter, rgb));
    }
    fill.finish(fresnel)
}

/// Tabulates the `count` sources `build` makes on `layout`, factoring out `fresnel`: each is
/// built once and used by both passes unless the sources kept would exceed [`KEEP_BYTES`].
pub fn tabulate_built<'a>(
    layout: &Layout,
    fresnel: Option<Fresnel>,
    count: usize,
    build: &(dyn Fn(usize) -> Source<'a> + Sync),
) -> Table {
    let grid = layout.incident;
    let mut hist = Histograms::default();
    hist.reach_grid(&grid);
    let mut kept: Vec<Option<Source>> = Vec::with_capacity(count);
    let mut bytes = 0;
    for i in 0..count {
        let s = build(i);
        node_histogram(&grid, &mut hist, &*s.scatter, s.rgb);
        let keep = bytes + s.bytes <= KEEP_BYTES;
        if keep {
            bytes += s.bytes;
        }
        kept.push(keep.then_some(s));
    }
    let mut fill = Fill::new(layout, &hist);
    for (i, s) in kept.into_iter().enumerate() {
        let s = s.unwrap_or_else(|| build(i));
        fill.deposit(&*s.scatter, s.rgb);
    }
    fill.finish(fresnel)
}

/// Pass 1: adds where the power of `scatter` goes, at the nodes themselves, to `hist`.
fn node_histogram(grid: &IncidentGrid, hist: &mut Histograms, scatter: Scatter, rgb: [f64; 3]) {
    let w = (rgb[0] + rgb[1] + rgb[2]) / 3.0;
    let h = (0..grid.count())
        .into_par_iter()
        .map(|slice| {
            let mut h = Histograms::default();
            let wi = grid.direction(slice);
            scatter(wi, &mut |wo, p| h.add((wi.x + wo.x, wi.y + wo.y), p * w));
            h
        })
        .reduce(Histograms::default, Histograms::merge);
    *hist = std::mem::take(hist).merge(h);
}

/// Pass 2: the lobe axes and the node values being deposited.
struct Fill {
    layout: Layout,
    axes: [Axis; 2],
    tents: Vec<f64>,
    values: Vec<[f64; 3]>,
}

impl Fill {
    /// Axes placed by the histograms of pass 1, and empty values.
    fn new(layout: &Layout, hist: &Histograms) -> Fill {
        let grid = layout.incident;
        let sym = grid.symmetry;
        let axes = hist.axes(layout.lobe, [sym.mirror_x, sym.mirror_y]);
        let (nx, ny) = (axes[0].len(), axes[1].len());
        let tents: Vec<f64> = (0..ny)
            .flat_map(|iy| {
                let axes = &axes;
                (0..nx).map(move |ix| (axes[0].tent(ix) * axes[1].tent(iy)) as f64)
            })
            .collect();
        Fill {
            layout: *layout,
            axes,
            tents,
            values: vec![[0.0f64; 3]; grid.count() * nx * ny],
        }
    }

    /// Deposits every sample's power with the interpolation weights.
    fn deposit(&mut self, scatter: Scatter, rgb: [f64; 3]) {
        let grid = self.layout.incident;
        let samples = self.layout.samples;
        let (axes, tents) = (&self.axes, &self.tents);
        let (nx, ny) = (axes[0].len(), axes[1].len());
        let (rx, ry) = (axes[0].range(), axes[1].range());
        self.values
            .par_chunks_mut(nx * ny)
            .enumerate()
            .for_each(|(slice, acc)| {
                for (wi, ws) in incident_samples(&grid, slice, samples) {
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
    }

    /// The table.
    fn finish(self, fresnel: Option<Fresnel>) -> Table {
        Table::encode(Raw {
            incident: self.layout.incident,
            axes: self.axes,
            fresnel,
            values: self.values,
            deposited: true,
        })
    }
}
