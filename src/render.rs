//! Rendering: tiles over rayon, deterministic per-pixel sample streams, NaN/Inf guarding, a
//! progress bar on terminals.

use crate::camera::Camera;
use crate::film::{Filter, Image};
use crate::integrator::{Counters, Integrator};
use crate::math::sampler::Sampler;
use crate::math::{Rgb, Vec2};
use crate::scene::Scene;
use indicatif::{ProgressBar, ProgressStyle};
use rayon::prelude::*;
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::Mutex;

/// Side of a square render tile, in pixels.
const TILE: u32 = 16;

/// How to render.
#[derive(Clone, Copy, Debug)]
pub struct RenderOptions {
    /// Samples per pixel.
    pub spp: u32,
    /// Seed of the sample streams.
    pub seed: u64,
    /// Pixel filter.
    pub filter: Filter,
    /// Show a progress bar (only shown when stderr is a terminal).
    pub progress: bool,
}

/// Counters gathered while rendering.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct RenderStats {
    /// Camera samples taken.
    pub samples: u64,
    /// Rays traced (camera, bounce and shadow).
    pub rays: u64,
    /// Samples dropped because they were NaN or infinite.
    pub nan_samples: u64,
    /// Shading frames that fell back to the plain frame (degenerate tangent or frame-map value).
    pub frame_fallbacks: u64,
    /// Levels of detail used, in shading vertices.
    pub lod: crate::integrator::LodCounts,
}

/// Renders `scene` through `camera` into a `width` × `height` image.
pub fn render(
    scene: &Scene,
    camera: &Camera,
    integrator: &Integrator,
    width: u32,
    height: u32,
    opts: &RenderOptions,
) -> (Image, RenderStats) {
    let never = std::sync::atomic::AtomicBool::new(false);
    let (mut sum, stats) = render_samples(
        scene,
        camera,
        integrator,
        (width, height),
        opts,
        0..opts.spp,
        &never,
    )
    .expect("not cancelled");
    let inv = 1.0 / opts.spp.max(1) as f32;
    sum.pixels.iter_mut().for_each(|p| *p *= inv);
    (sum, stats)
}

/// The per-pixel *sums* of samples `samples` (a range of sample indices: the streams are the
/// same as in a full render, so passes add up to it exactly), or `None` if `cancel` was set
/// while rendering (checked per tile). `opts.spp` is ignored.
pub fn render_samples(
    scene: &Scene,
    camera: &Camera,
    integrator: &Integrator,
    (width, height): (u32, u32),
    opts: &RenderOptions,
    samples: std::ops::Range<u32>,
    cancel: &std::sync::atomic::AtomicBool,
) -> Option<(Image, RenderStats)> {
    let tiles_x = width.div_ceil(TILE);
    let tiles_y = height.div_ceil(TILE);
    let n_tiles = (tiles_x * tiles_y) as u64;
    let bar = if opts.progress && std::io::IsTerminal::is_terminal(&std::io::stderr()) {
        let b = ProgressBar::new(n_tiles);
        b.set_style(
            ProgressStyle::with_template(
                "{bar:40.cyan/blue} {percent:>3}% {elapsed_precise} eta {eta}",
            )
            .unwrap_or_else(|_| ProgressStyle::default_bar()),
        );
        b
    } else {
        ProgressBar::hidden()
    };
    let counters = Mutex::new(Counters::default());
    let spread = camera.pixel_spread();
    let nans = AtomicU64::new(0);
    let tiles: Vec<Option<(u32, Vec<Rgb>)>> = (0..tiles_x * tiles_y)
        .into_par_iter()
        .map(|tile| {
            if cancel.load(Ordering::Relaxed) {
                return None;
            }
            let (tx, ty) = (tile % tiles_x, tile / tiles_x);
            let (x0, y0) = (tx * TILE, ty * TILE);
            let (x1, y1) = ((x0 + TILE).min(width), (y0 + TILE).min(height));
            let mut out = Vec::with_capacity(((x1 - x0) * (y1 - y0)) as usize);
            let (mut tc, mut tile_nans) = (Counters::default(), 0u64);
            for y in y0..y1 {
                for x in x0..x1 {
                    let mut sum = Rgb::ZERO;
                    for s in samples.clone() {
                        let mut sampler = Sampler::new(opts.seed, x, y, s);
                        let film =
                            Vec2::new(x as f32, y as f32) + opts.filter.offset(sampler.next_2d());
                        let l =
                            integrator.li(scene, camera.ray(film), spread, &mut sampler, &mut tc);
                        if l.is_finite() && l.min_element() >= 0.0 {
                            sum += l;
                        } else {
                            tile_nans += 1;
                        }
                    }
                    out.push(sum);
                }
            }
            *counters.lock().unwrap_or_else(|e| e.into_inner()) += tc;
            nans.fetch_add(tile_nans, Ordering::Relaxed);
            bar.inc(1);
            Some((tile, out))
        })
        .collect();
    bar.finish_and_clear();
    let tiles: Vec<(u32, Vec<Rgb>)> = tiles.into_iter().collect::<Option<_>>()?;
    let mut image = Image::new(width, height);
    for (tile, px) in tiles {
        let (x0, y0) = ((tile % tiles_x) * TILE, (tile / tiles_x) * TILE);
        let w = (x0 + TILE).min(width) - x0;
        for (i, p) in px.into_iter().enumerate() {
            let (x, y) = (x0 + i as u32 % w, y0 + i as u32 / w);
            image.pixels[(y * width + x) as usize] = p;
        }
    }
    let counters = counters.into_inner().unwrap_or_else(|e| e.into_inner());
    let stats = RenderStats {
        samples: width as u64 * height as u64 * samples.len() as u64,
        rays: counters.rays,
        frame_fallbacks: counters.frame_fallbacks,
        lod: counters.lod,
        nan_samples: nans.into_inner(),
    };
    Some((image, stats))
}

/// Renders the first-hit AOVs `aovs` (one image each), averaging the same camera samples as
/// [`render`] (at most `opts.spp`, capped at 64 per pixel: first hits converge fast).
pub fn render_aovs(
    scene: &Scene,
    camera: &Camera,
    width: u32,
    height: u32,
    opts: &RenderOptions,
    aovs: &[crate::integrator::aov::Aov],
) -> Vec<Image> {
    let spp = opts.spp.clamp(1, 64);
    let n = aovs.len();
    let rows: Vec<Vec<Rgb>> = (0..height)
        .into_par_iter()
        .map(|y| {
            let mut row = vec![Rgb::ZERO; width as usize * n];
            let mut vals = vec![Rgb::ZERO; n];
            let mut c = Counters::default();
            for x in 0..width {
                let acc = &mut row[x as usize * n..(x as usize + 1) * n];
                for s in 0..spp {
                    let mut sampler = Sampler::new(opts.seed, x, y, s);
                    let film =
                        Vec2::new(x as f32, y as f32) + opts.filter.offset(sampler.next_2d());
                    crate::integrator::aov::eval(scene, &camera.ray(film), aovs, &mut vals, &mut c);
                    for (a, v) in acc.iter_mut().zip(&vals) {
                        *a += *v;
                    }
                }
                for a in acc.iter_mut() {
                    *a /= spp as f32;
                }
            }
            row
        })
        .collect();
    (0..n)
        .map(|k| {
            let mut img = Image::new(width, height);
            for (y, row) in rows.iter().enumerate() {
                for x in 0..width as usize {
                    img.pixels[y * width as usize + x] = row[x * n + k];
                }
            }
            img
        })
        .collect()
}
