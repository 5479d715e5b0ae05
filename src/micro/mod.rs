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
use crate::kirchhoff::tabulate::{tabulate_rgb, TwoTables};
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
    /// Reflection and (when asked for) transmission.
    pub tables: TwoTables,
    /// Where the light went.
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

/// Tabulates `tile` with `settings`.
pub fn tabulate(tile: &Tile, settings: &Settings) -> Tabulated {
    let k = settings.layout.samples.max(1);
    let per_dir = (settings.paths / (k * k)).max(1);
    let tally = Tally::default();
    let scatter = |wi: DVec3, coarse: bool, out: &mut dyn FnMut(DVec3, [f64; 3])| {
        let n = if coarse {
            (per_dir / 8).max(16)
        } else {
            per_dir
        };
        let w = Vec3::new(wi.x as f32, wi.y as f32, wi.z as f32).normalize();
        let seed =
            mix64(settings.seed ^ mix64(((w.x.to_bits() as u64) << 32) | w.y.to_bits() as u64));
        let mut counters = Counters::default();
        let mut sums = [0.0f64; 5];
        let share = 1.0 / n as f64;
        for i in 0..n {
            let mut sampler = Sampler::new(seed, 0, 0, i as u32);
            match walk::path(tile, w, settings.max_depth, &mut sampler, &mut counters) {
                Exit::Out { dir, power } => {
                    let p = [
                        power.x as f64 * share,
                        power.y as f64 * share,
                        power.z as f64 * share,
                    ];
                    sums[if dir.z > 0.0 { 0 } else { 1 }] += mean(power) * share;
                    let d = DVec3::new(dir.x as f64, dir.y as f64, dir.z as f64);
                    out(d, p);
                }
                Exit::Absorbed => {}
                Exit::TooDeep(p) => sums[3] += mean(p) * share,
                Exit::GaveUp(p) => sums[4] += mean(p) * share,
            }
        }
        if !coarse {
            let mut t = tally.sums.lock().unwrap_or_else(|e| e.into_inner());
            for (a, b) in t.iter_mut().zip(sums) {
                *a += b;
            }
            tally.paths.fetch_add(n as u64, Ordering::Relaxed);
            tally.rays.fetch_add(counters.rays, Ordering::Relaxed);
        }
    };
    let tables = tabulate_rgb(&settings.layout, &scatter, settings.transmission);
    let calls = (settings.layout.incident.count() * k * k) as f64;
    let s = *tally.sums.lock().unwrap_or_else(|e| e.into_inner());
    let (r, t, deep, gave) = (s[0] / calls, s[1] / calls, s[3] / calls, s[4] / calls);
    Tabulated {
        tables,
        balance: Balance {
            reflected: r,
            transmitted: t,
            absorbed: (1.0 - r - t - deep - gave).max(0.0),
            too_deep: deep,
            gave_up: gave,
            paths: tally.paths.load(Ordering::Relaxed),
            rays: tally.rays.load(Ordering::Relaxed),
        },
    }
}
