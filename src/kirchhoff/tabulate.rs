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
        let nodes = axes[0].len() * axes[1].len();
        self.values
            .par_chunks_mut(nodes)
            .enumerate()
            .for_each(|(slice, acc)| {
                for (wi, ws) in incident_samples(&grid, slice, samples) {
                    if !(wi.z > 0.0) {
                        continue;
                    }
                    scatter(wi, &mut |wo: DVec3, p: f64| {
                        let q = p * ws;
                        add_power(
                            axes,
                            tents,
                            acc,
                            wi,
                            wo,
                            [q * rgb[0], q * rgb[1], q * rgb[2]],
                        );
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

impl Fill {
    /// Gives every node beyond its slice's horizon the value found just inside the horizon in
    /// its direction (the mean of that cell's corners inside the horizon). For a lobe that is
    /// not zero at the horizon (a diffuse one) this is what the deposits meant; and a direction
    /// between incident nodes blends four slices whose horizons differ, where a slice whose
    /// nodes fell off at its own horizon would pull the lobe down.
    fn extend_past_horizon(&mut self) {
        let grid = self.layout.incident;
        let axes = &self.axes;
        let (nx, ny) = (axes[0].len(), axes[1].len());
        let nodes = nx * ny;
        self.values
            .par_chunks_mut(nodes)
            .enumerate()
            .for_each(|(slice, v)| {
                let c = grid.direction(slice);
                let (rx, ry) = (axes[0].range(), axes[1].range());
                let mut fill = Vec::new();
                for iy in 0..ny {
                    for ix in 0..nx {
                        let n = iy * nx + ix;
                        let (dx, dy) = (
                            axes[0].nodes()[ix] as f64 - c.x,
                            axes[1].nodes()[iy] as f64 - c.y,
                        );
                        let r = (dx * dx + dy * dy).sqrt();
                        if r < 1.0 {
                            continue;
                        }
                        let k = 0.995 / r;
                        let x = ((c.x + dx * k) as f32).clamp(rx.0, rx.1);
                        let y = ((c.y + dy * k) as f32).clamp(ry.0, ry.1);
                        let (Some((jx, _)), Some((jy, _))) = (axes[0].locate(x), axes[1].locate(y))
                        else {
                            continue;
                        };
                        let base = jy * nx + jx;
                        let (mut sum, mut m) = ([0.0; 3], 0.0);
                        for q in [base, base + 1, base + nx, base + nx + 1] {
                            let (qx, qy) = (
                                axes[0].nodes()[q % nx] as f64 - c.x,
                                axes[1].nodes()[q / nx] as f64 - c.y,
                            );
                            if qx * qx + qy * qy < 1.0 {
                                (0..3).for_each(|ch| sum[ch] += v[q][ch]);
                                m += 1.0;
                            }
                        }
                        fill.push((
                            n,
                            if m > 0.0 {
                                sum.map(|x| x / m)
                            } else {
                                [0.0; 3]
                            },
                        ));
                    }
                }
                for (n, x) in fill {
                    v[n] = x;
                }
            });
    }

    /// The table of values extended past the horizon (only nodes inside count towards the
    /// albedo cap).
    fn finish_extended(self) -> Table {
        Table::encode(Raw {
            incident: self.layout.incident,
            axes: self.axes,
            fresnel: None,
            values: self.values,
            deposited: false,
        })
    }
}

/// Adds the RGB power `p` leaving towards `wo` (above the horizon) from `wi` to the four nodes
/// around s = wi_xy + wo_xy, with the interpolation's weights over the nodes' tent areas.
fn add_power(
    axes: &[Axis; 2],
    tents: &[f64],
    acc: &mut [[f64; 3]],
    wi: DVec3,
    wo: DVec3,
    p: [f64; 3],
) {
    let sum = p[0] + p[1] + p[2];
    if !(wo.z > 0.0 && sum > 0.0 && sum.is_finite()) {
        return;
    }
    let nx = axes[0].len();
    let (rx, ry) = (axes[0].range(), axes[1].range());
    let sx = ((wi.x + wo.x) as f32).clamp(rx.0, rx.1);
    let sy = ((wi.y + wo.y) as f32).clamp(ry.0, ry.1);
    let (Some((ix, tx)), Some((iy, ty))) = (axes[0].locate(sx), axes[1].locate(sy)) else {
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
            let q = w / tents[n];
            for c in 0..3 {
                acc[n][c] += q * p[c].max(0.0);
            }
        }
    }
}

/// The smallest share of a node's tent counted inside the horizon: a node whose tent barely
/// reaches into the disk of directions would otherwise amplify the little power it receives.
const MIN_INSIDE: f64 = 0.05;

/// Each node's tent area inside the disk |s − c| < 1 (the directions above the horizon for an
/// incident direction with planar part c), by the midpoint rule on its four cells where the
/// tent crosses the rim. Deposits divided by these areas make the interpolated lobe *inside* the
/// horizon — all a renderer sees — carry exactly the power deposited (a lobe that is not zero at
/// the horizon, as a diffuse one, would otherwise lose what the rim's tents spill outside).
fn disk_tents(axes: &[Axis; 2], full: &[f64], c: (f64, f64)) -> Vec<f64> {
    const Q: usize = 8;
    let (xs, ys) = (axes[0].nodes(), axes[1].nodes());
    let (nx, ny) = (xs.len(), ys.len());
    let mut out = full.to_vec();
    let inside = |x: f64, y: f64| (x - c.0).powi(2) + (y - c.1).powi(2) < 1.0;
    for iy in 0..ny {
        let (y0, y1) = (
            ys[iy.saturating_sub(1)] as f64,
            ys[(iy + 1).min(ny - 1)] as f64,
        );
        for ix in 0..nx {
            let (x0, x1) = (
                xs[ix.saturating_sub(1)] as f64,
                xs[(ix + 1).min(nx - 1)] as f64,
            );
            // Nearest and farthest points of the support from c.
            let dx_near = (c.0.clamp(x0, x1) - c.0).abs();
            let dy_near = (c.1.clamp(y0, y1) - c.1).abs();
            let dx_far = (x0 - c.0).abs().max((x1 - c.0).abs());
            let dy_far = (y0 - c.1).abs().max((y1 - c.1).abs());
            let near = dx_near * dx_near + dy_near * dy_near;
            let far = dx_far * dx_far + dy_far * dy_far;
            let n = iy * nx + ix;
            if near >= 1.0 || far <= 1.0 {
                continue; // wholly outside (receives nothing) or wholly inside
            }
            let (xn, yn) = (xs[ix] as f64, ys[iy] as f64);
            let mut area = 0.0;
            for (a, b) in [(x0, xn), (xn, x1)] {
                for (e, g) in [(y0, yn), (yn, y1)] {
                    let (w, h) = (b - a, g - e);
                    if w <= 0.0 || h <= 0.0 {
                        continue;
                    }
                    for i in 0..Q {
                        let x = a + w * (i as f64 + 0.5) / Q as f64;
                        let tx = 1.0 - (x - xn).abs() / w;
                        for j in 0..Q {
                            let y = e + h * (j as f64 + 0.5) / Q as f64;
                            if inside(x, y) {
                                area += tx * (1.0 - (y - yn).abs() / h) * w * h;
                            }
                        }
                    }
                }
            }
            out[n] = (area / (Q * Q) as f64).max(MIN_INSIDE * full[n]);
        }
    }
    out
}

/// An RGB scatterer that may also transmit: `scatter(wi, coarse, out)` calls `out(wo, power)`
/// for the light sent from `wi` towards `wo`, with `wo.z < 0` for light passing below the
/// surface. `coarse` asks for a cheaper estimate (the first pass only places the lobe axes).
pub type ScatterRgb<'a> = &'a (dyn Fn(DVec3, bool, &mut dyn FnMut(DVec3, [f64; 3])) + Sync);

/// A reflection table and, when asked for, a transmission table over the mirrored outgoing
/// directions (wo → (wo_x, wo_y, −wo_z), so light passing straight through sits at s = 0).
pub struct TwoTables {
    /// Light leaving above.
    pub reflection: Table,
    /// Light leaving below (`None` when not asked for).
    pub transmission: Option<Table>,
}

/// Tabulates an RGB scatterer on `layout` (nothing factored out): light leaving above fills the
/// reflection table, light leaving below the transmission table when `transmission` is set
/// (else it is dropped). Both passes call the scatterer with the same directions, so a
/// deterministic scatterer gives a deterministic table.
pub fn tabulate_rgb(layout: &Layout, scatter: ScatterRgb, transmission: bool) -> TwoTables {
    let hists = lobe_histograms(layout, scatter, transmission);
    tabulate_rgb_with(layout, scatter, hists)
}

/// Pass 1 of [`tabulate_rgb`]: where the power goes, at the nodes themselves (coarse
/// estimates), per side (reflection, then transmission when asked for). The lobe axes are
/// placed by these; tables meant to be compared node by node share them by merging.
pub fn lobe_histograms(
    layout: &Layout,
    scatter: ScatterRgb,
    transmission: bool,
) -> Vec<Histograms> {
    let grid = layout.incident;
    let sides = if transmission { 2 } else { 1 };
    let hists = (0..grid.count())
        .into_par_iter()
        .map(|slice| {
            let mut h = [Histograms::default(), Histograms::default()];
            let wi = grid.direction(slice);
            scatter(wi, true, &mut |wo, p| {
                let side = (wo.z < 0.0) as usize;
                if side < sides {
                    h[side].add((wi.x + wo.x, wi.y + wo.y), (p[0] + p[1] + p[2]) / 3.0);
                }
            });
            h
        })
        .reduce(
            || [Histograms::default(), Histograms::default()],
            |[a, b], [c, d]| [a.merge(c), b.merge(d)],
        );
    hists
        .into_iter()
        .take(sides)
        .map(|mut h| {
            h.reach_grid(&grid);
            h
        })
        .collect()
}

/// Pass 2 of [`tabulate_rgb`] with lobe axes placed by `hists` (one per side, as
/// [`lobe_histograms`] gives them).
pub fn tabulate_rgb_with(
    layout: &Layout,
    scatter: ScatterRgb,
    hists: Vec<Histograms>,
) -> TwoTables {
    let grid = layout.incident;
    let sides = hists.len().clamp(1, 2);
    let mut fills: Vec<Fill> = hists
        .iter()
        .take(sides)
        .map(|h| Fill::new(layout, h))
        .collect();
    // Pass 2: the node values, both sides from the same paths.
    let nodes: Vec<usize> = fills
        .iter()
        .map(|f| f.axes[0].len() * f.axes[1].len())
        .collect();
    let per_slice: Vec<[Vec<[f64; 3]>; 2]> = (0..grid.count())
        .into_par_iter()
        .map(|slice| {
            let mut acc = [
                vec![[0.0; 3]; nodes[0]],
                vec![[0.0; 3]; *nodes.last().unwrap()],
            ];
            for (wi, ws) in incident_samples(&grid, slice, layout.samples) {
                if !(wi.z > 0.0) {
                    continue;
                }
                let tents: Vec<Vec<f64>> = fills
                    .iter()
                    .map(|f| disk_tents(&f.axes, &f.tents, (wi.x, wi.y)))
                    .collect();
                scatter(wi, false, &mut |wo, p| {
                    let side = (wo.z < 0.0) as usize;
                    if side < sides {
                        let f = &fills[side];
                        let wo = DVec3::new(wo.x, wo.y, wo.z.abs());
                        let p = [p[0] * ws, p[1] * ws, p[2] * ws];
                        add_power(&f.axes, &tents[side], &mut acc[side], wi, wo, p);
                    }
                });
            }
            acc
        })
        .collect();
    for (slice, acc) in per_slice.into_iter().enumerate() {
        for (side, f) in fills.iter_mut().enumerate() {
            let n = nodes[side];
            f.values[slice * n..(slice + 1) * n].copy_from_slice(&acc[side]);
        }
    }
    for f in &mut fills {
        f.extend_past_horizon();
    }
    let mut tables = fills.into_iter().map(|f| f.finish_extended());
    TwoTables {
        reflection: tables.next().expect("one side at least"),
        transmission: tables.next(),
    }
}
