//! Lighting models ray-traced from finer geometry — the paper's hierarchy of scale (§5, Fig. 2):
//! the model used at one level is computed from the geometry of the next finer one. A periodic
//! [`tile::Tile`] of shapes and materials is lit from above, uniformly over its area, from each
//! incident direction of a table's grid; [`walk::path`] follows the light through every bounce,
//! and the light leaving above fills a reflection table, the light leaving below a transmission
//! table ([`crate::kirchhoff::tabulate::tabulate_rgb`]). The table's x axis is the tile's x axis
//! (the macro tangent) and its z axis the tile's z axis (the macro normal), so frame maps turn
//! the whole tile.

pub mod tile;
pub mod walk;

use crate::brdf::microgeometry::TileSettings as Settings;
use crate::integrator::Counters;
use crate::kirchhoff::lobe_axes::Histograms;
use crate::kirchhoff::tabulate::{lobe_histograms, tabulate_rgb_with, TwoTables};
use crate::math::sampler::{mix64, Sampler};
use crate::math::Vec3;
use glam::DVec3;
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::Mutex;
use tile::Tile;
use walk::Exit;

/// Where the light went, over every path of a tabulation (shares of the incident power,
/// averaged over incident directions).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Balance {
    /// Left above.
    pub reflected: f64,
    /// Left below.
    pub transmitted: f64,
    /// Absorbed by the materials or ended by Russian roulette (its expected power counts as
    /// reflected or transmitted, so this is the absorbed share).
    pub absorbed: f64,
    /// Still carried when the path hit `max_depth`.
    pub too_deep: f64,
    /// Still carried by paths lost running along the surface.
    pub gave_up: f64,
    /// Paths traced.
    pub paths: u64,
    /// Rays traced.
    pub rays: u64,
}

/// The tables of a tile and where its light went.
pub struct Tabulated {
    /// Lit from above: reflection and (when asked for) transmission.
    pub tables: TwoTables,
    /// Lit from below (only when transmission is asked for), in the frame turned over
    /// (z → −z): its reflection table holds the light sent back down, its transmission table
    /// the light passing up.
    pub back: Option<TwoTables>,
    /// Where the light from above went.
    pub balance: Balance,
}

/// Sums of powers, shared by the threads of a tabulation.
#[derive(Default)]
struct Tally {
    sums: Mutex<[f64; 5]>,
    paths: AtomicU64,
    rays: AtomicU64,
}

fn mean(c: crate::math::Rgb) -> f64 {
    (c.x as f64 + c.y as f64 + c.z as f64) / 3.0
}

/// Tabulates `tile` with `settings`: lit from above, and with transmission from below too.
pub fn tabulate(tile: &Tile, settings: &Settings) -> Tabulated {
    if !settings.transmission {
        let (tables, balance) = side(&Scatter::new(tile, settings, false), None);
        return Tabulated {
            tables,
            back: None,
            balance,
        };
    }
    // Both transmission tables share their lobe axes: a sheet's transmission takes the minimum
    // of the two at the same s, which loses light wherever their nodes differ.
    let scatters = [false, true].map(|flip| Scatter::new(tile, settings, flip));
    let hists = scatters.each_ref().map(|s| {
        let f = |wi: DVec3, coarse: bool, out: &mut dyn FnMut(DVec3, [f64; 3])| {
            s.scatter(wi, coarse, out)
        };
        lobe_histograms(&settings.layout, &f, true)
    });
    let through = hists[0][1].clone().merge(hists[1][1].clone());
    let [front, back] = [0, 1].map(|k| {
        let h = vec![hists[k][0].clone(), through.clone()];
        side(&scatters[k], Some(h))
    });
    let (tables, balance) = front;
    let back = Some(back.0);
    Tabulated {
        tables,
        back,
        balance,
    }
}

/// Turns a direction over (z → −z) when `flip` is set.
fn turn(w: DVec3, flip: bool) -> DVec3 {
    if flip {
        DVec3::new(w.x, w.y, -w.z)
    } else {
        w
    }
}

/// One side's light paths as a table's scatterer, with the tally of where the light went.
struct Scatter<'a> {
    tile: &'a Tile,
    settings: &'a Settings,
    flip: bool,
    per_dir: usize,
    tally: Tally,
}

impl<'a> Scatter<'a> {
    /// The paths of the side lit from above, or from below (`flip`) in the turned-over frame.
    fn new(tile: &'a Tile, settings: &'a Settings, flip: bool) -> Scatter<'a> {
        let k = settings.layout.samples.max(1);
        Scatter {
            tile,
            settings,
            flip,
            per_dir: (settings.paths / (k * k)).max(1),
            tally: Tally::default(),
        }
    }

    /// Traces the paths of incident direction `wi` (turned-over frame when flipped) and sends
    /// what leaves to `out`; `coarse` traces an eighth of them and tallies nothing.
    fn scatter(&self, wi: DVec3, coarse: bool, out: &mut dyn FnMut(DVec3, [f64; 3])) {
        let (flip, settings) = (self.flip, self.settings);
        let n = if coarse {
            (self.per_dir / 8).max(16)
        } else {
            self.per_dir
        };
        let wi = turn(wi, flip);
        let w = Vec3::new(wi.x as f32, wi.y as f32, wi.z as f32).normalize();
        let seed = mix64(
            settings.seed
                ^ (flip as u64)
                ^ mix64(((w.x.to_bits() as u64) << 32) | w.y.to_bits() as u64),
        );
        let mut counters = Counters::default();
        let mut sums = [0.0f64; 5];
        let share = 1.0 / n as f64;
        for i in 0..n {
            let mut sampler = Sampler::new(seed, 0, 0, i as u32);
            match walk::path(
                self.tile,
                w,
                settings.max_depth,
                &mut sampler,
                &mut counters,
            ) {
                Exit::Out { dir, power } => {
                    let p = [
                        power.x as f64 * share,
                        power.y as f64 * share,
                        power.z as f64 * share,
                    ];
                    let d = turn(DVec3::new(dir.x as f64, dir.y as f64, dir.z as f64), flip);
                    sums[if d.z > 0.0 { 0 } else { 1 }] += mean(power) * share;
                    out(d, p);
                }
                Exit::Absorbed => {}
                Exit::TooDeep(p) => sums[3] += mean(p) * share,
                Exit::GaveUp(p) => sums[4] += mean(p) * share,
            }
        }
        if !coarse {
            let mut t = self.tally.sums.lock().unwrap_or_else(|e| e.into_inner());
            for (a, b) in t.iter_mut().zip(sums) {
                *a += b;
            }
            self.tally.paths.fetch_add(n as u64, Ordering::Relaxed);
            self.tally.rays.fetch_add(counters.rays, Ordering::Relaxed);
        }
    }

    /// Where the light went, over the full (not coarse) paths traced so far.
    fn balance(&self) -> Balance {
        let k = self.settings.layout.samples.max(1);
        let calls = (self.settings.layout.incident.count() * k * k) as f64;
        let s = *self.tally.sums.lock().unwrap_or_else(|e| e.into_inner());
        let (r, t, deep, gave) = (s[0] / calls, s[1] / calls, s[3] / calls, s[4] / calls);
        Balance {
            reflected: r,
            transmitted: t,
            absorbed: (1.0 - r - t - deep - gave).max(0.0),
            too_deep: deep,
            gave_up: gave,
            paths: self.tally.paths.load(Ordering::Relaxed),
            rays: self.tally.rays.load(Ordering::Relaxed),
        }
    }
}

/// The tables of one side with lobe axes placed by `hists` (one per side kept, from
/// [`lobe_histograms`] of the same scatterer), or by its own first pass.
fn side(scatter: &Scatter, hists: Option<Vec<Histograms>>) -> (TwoTables, Balance) {
    let f = |wi: DVec3, coarse: bool, out: &mut dyn FnMut(DVec3, [f64; 3])| {
        scatter.scatter(wi, coarse, out)
    };
    let layout = &scatter.settings.layout;
    let hists = hists.unwrap_or_else(|| lobe_histograms(layout, &f, scatter.settings.transmission));
    let tables = tabulate_rgb_with(layout, &f, hists);
    (tables, scatter.balance())
}
