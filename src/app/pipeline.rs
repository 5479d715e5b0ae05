//! One load → render → write pipeline. A [`Request`] says what to load and how to render it;
//! [`run`] loads it through a [`Session`], renders it in one pass or progressively (a blocky
//! preview, then passes of 1, 1, 2, 4, … samples per pixel, each the running average), and
//! reports each step to a [`Sink`]; the caller writes the result ([`write`]). A cancel flag,
//! checked per tile, stops a render between passes.
//!
//! An exact-mode map that goes over its time or memory limit while rendering fails the render
//! with that map's message (no image), in every command.

use super::session::{LoadInfo, Session};
use crate::film::{output, Image};
use crate::load::{LoadOptions, Loaded};
use crate::render::{render_samples, RenderOptions, RenderStats};
use anyhow::{anyhow, Result};
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::{Duration, Instant};

/// What to load and how to render it.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct Request {
    /// The scene file.
    pub scene: PathBuf,
    /// `key.path=value` overrides, applied in order.
    pub overrides: Vec<String>,
    /// Time limit of the scene script (and of each bake, over all its calls), in seconds.
    pub time_limit: f64,
    /// Seed of the sample streams.
    pub seed: u64,
    /// Samples per pixel (`None`: the scene's `film.spp`).
    pub spp: Option<u32>,
    /// A blocky preview, then passes of 1, 1, 2, 4, … spp; else one pass of all samples.
    pub progressive: bool,
    /// A progress bar on stderr (when it is a terminal).
    pub progress_bar: bool,
    /// Values for the scene's own parameters (`lustre.params`).
    #[serde(default)]
    pub params: Vec<crate::script::scene_params::Given>,
    /// A watch's first look: Lua maps whose full bake would take longer than this many seconds
    /// are baked coarsely first, and the coarse scene renders its preview and first pass while
    /// the full load runs; then the full scene renders from the start ([`super::coarse`]).
    /// `lustre render` and `batch` never do this (`None`).
    #[serde(default)]
    pub coarse_first: Option<f64>,
}

impl Request {
    /// A one-pass request for `scene` with `overrides` and the default time limit.
    pub fn new(scene: &Path, overrides: Vec<String>) -> Request {
        Request {
            scene: scene.to_path_buf(),
            overrides,
            time_limit: crate::script::DEFAULT_TIME_LIMIT.as_secs_f64(),
            seed: 0,
            spp: None,
            progressive: false,
            progress_bar: false,
            params: Vec::new(),
            coarse_first: None,
        }
    }

    /// The request with values for the scene's parameters.
    pub fn with_params(mut self, params: Vec<crate::script::scene_params::Given>) -> Request {
        self.params = params;
        self
    }

    /// The same request with another time limit (seconds).
    pub fn with_time_limit(mut self, seconds: f64) -> Request {
        self.time_limit = seconds;
        self
    }

    /// The load options of this request.
    pub fn load_options(&self) -> Result<LoadOptions> {
        if !(self.time_limit > 0.0 && self.time_limit.is_finite()) {
            return Err(anyhow!(
                "--time-limit: expected a number of seconds > 0, got {}",
                self.time_limit
            ));
        }
        Ok(LoadOptions {
            overrides: self.overrides.clone(),
            time_limit: Duration::from_secs_f64(self.time_limit),
            params: self.params.clone(),
        })
    }
}

/// One finished pass (or the preview) of a progressive render.
pub struct Pass<'a> {
    /// The running average so far (the preview: one sample per 4 × 4 block).
    pub image: &'a Image,
    /// Pass number (0 = the preview).
    pub pass: u32,
    /// Samples per pixel so far (0 for the preview).
    pub spp: u32,
    /// Samples per pixel of the whole render.
    pub total_spp: u32,
    /// Seconds since the render started.
    pub seconds: f64,
}

/// Where a pipeline reports what happens.
pub trait Sink {
    /// The scene loaded.
    fn loaded(&mut self, _info: &LoadInfo) -> Result<()> {
        Ok(())
    }
    /// A pass of a progressive render finished.
    fn pass(&mut self, _pass: &Pass) -> Result<()> {
        Ok(())
    }
}

/// A sink that ignores everything.
pub struct Quiet;

impl Sink for Quiet {}

/// A finished render.
pub struct Rendered {
    /// The image (the average of all samples).
    pub image: Image,
    /// Counters of the render.
    pub stats: RenderStats,
    /// Samples per pixel rendered.
    pub spp: u32,
    /// Seconds spent rendering.
    pub seconds: f64,
    /// Calls made to exact-mode Lua functions.
    pub exact_lua_calls: u64,
}

/// Loads the request's scene through `session` and tells `sink`.
pub fn load(session: &Session, req: &Request, sink: &mut dyn Sink) -> Result<(Loaded, LoadInfo)> {
    let (loaded, info) = session.load(&req.scene, &req.load_options()?)?;
    sink.loaded(&info)?;
    Ok((loaded, info))
}

/// The first exact-mode limit failure since the last call, as an error.
fn exact_failure(loaded: &Loaded) -> Result<()> {
    match loaded.exact.take_failures().into_iter().next() {
        Some(e) => Err(anyhow!("{e}")),
        None => Ok(()),
    }
}

/// Renders `loaded` as `req` asks on the current rayon pool; `None` if cancelled.
pub fn render(
    loaded: &Loaded,
    req: &Request,
    sink: &mut dyn Sink,
    cancel: &AtomicBool,
) -> Result<Option<Rendered>> {
    render_upto(loaded, req, sink, cancel, u32::MAX)
}

/// [`render`], stopping (with `None`) after progressive pass `upto`.
fn render_upto(
    loaded: &Loaded,
    req: &Request,
    sink: &mut dyn Sink,
    cancel: &AtomicBool,
    upto: u32,
) -> Result<Option<Rendered>> {
    let spp = req.spp.unwrap_or(loaded.film.spp).max(1);
    let opts = RenderOptions {
        spp,
        seed: req.seed,
        filter: loaded.film.filter,
        progress: req.progress_bar,
    };
    let exact0 = loaded.exact.calls();
    loaded.exact.take_failures();
    let t0 = Instant::now();
    let (w, h) = (loaded.film.width, loaded.film.height);
    let rendered = |image, stats| Rendered {
        image,
        stats,
        spp,
        seconds: t0.elapsed().as_secs_f64(),
        exact_lua_calls: loaded.exact.calls() - exact0,
    };
    if !req.progressive {
        let Some((mut image, stats)) = render_samples(
            &loaded.scene,
            &loaded.camera,
            &loaded.integrator,
            (w, h),
            &opts,
            0..spp,
            cancel,
        ) else {
            return Ok(None);
        };
        exact_failure(loaded)?;
        let inv = 1.0 / spp as f32;
        image.pixels.iter_mut().for_each(|p| *p *= inv);
        return Ok(Some(rendered(image, stats)));
    }
    let opts = RenderOptions {
        progress: false,
        ..opts
    };
    // A fast first look: one sample per 4 × 4 block of pixels, shown blocky.
    if let Some(img) = preview(loaded, 4, req.seed, cancel) {
        exact_failure(loaded)?;
        sink.pass(&Pass {
            image: &img,
            pass: 0,
            spp: 0,
            total_spp: spp,
            seconds: t0.elapsed().as_secs_f64(),
        })?;
    }
    let mut sum: Option<Image> = None;
    let mut stats = RenderStats::default();
    let (mut done, mut pass) = (0u32, 0u32);
    let mut avg = Image::new(w, h);
    while done < spp {
        let n = if done == 0 { 1 } else { done.min(spp - done) };
        let Some((part, s)) = render_samples(
            &loaded.scene,
            &loaded.camera,
            &loaded.integrator,
            (w, h),
            &opts,
            done..done + n,
            cancel,
        ) else {
            return Ok(None);
        };
        exact_failure(loaded)?;
        stats.samples += s.samples;
        stats.rays += s.rays;
        stats.nan_samples += s.nan_samples;
        stats.frame_fallbacks += s.frame_fallbacks;
        stats.lod += s.lod;
        done += n;
        pass += 1;
        let acc = match sum.take() {
            None => part,
            Some(mut s) => {
                s.pixels
                    .iter_mut()
                    .zip(&part.pixels)
                    .for_each(|(a, b)| *a += *b);
                s
            }
        };
        avg = acc.clone();
        let inv = 1.0 / done as f32;
        avg.pixels.iter_mut().for_each(|p| *p *= inv);
        sum = Some(acc);
        if cancel.load(Ordering::Relaxed) {
            return Ok(None);
        }
        sink.pass(&Pass {
            image: &avg,
            pass,
            spp: done,
            total_spp: spp,
            seconds: t0.elapsed().as_secs_f64(),
        })?;
        if pass >= upto {
            return Ok(None);
        }
    }
    Ok(Some(rendered(avg, stats)))
}

/// Loads and renders a request; `None` if cancelled.
pub fn run(
    session: &Session,
    req: &Request,
    sink: &mut dyn Sink,
    cancel: &AtomicBool,
) -> Result<Option<(LoadInfo, Rendered)>> {
    if req.coarse_first.is_some() {
        return super::coarse::run(session, req, sink, cancel);
    }
    let (loaded, info) = load(session, req, sink)?;
    finish(&loaded, info, req, sink, cancel)
}

/// Renders a loaded request to its end; `None` if cancelled.
pub(super) fn finish(
    loaded: &Loaded,
    info: LoadInfo,
    req: &Request,
    sink: &mut dyn Sink,
    cancel: &AtomicBool,
) -> Result<Option<(LoadInfo, Rendered)>> {
    if cancel.load(Ordering::Relaxed) {
        return Ok(None);
    }
    Ok(render(loaded, req, sink, cancel)?.map(|r| (info, r)))
}

/// [`render`] up to the first progressive pass (the preview and pass 1).
pub(super) fn render_first(
    loaded: &Loaded,
    req: &Request,
    sink: &mut dyn Sink,
    cancel: &AtomicBool,
) -> Result<()> {
    render_upto(loaded, req, sink, cancel, 1).map(|_| ())
}

/// Writes an image atomically (PNG or EXR by extension).
pub fn write(image: &Image, out: &Path) -> Result<()> {
    output::write(image, out)
}

/// What a render measured, as the JSON record batch manifests and stamps keep.
pub fn record(
    info: &LoadInfo,
    r: &Rendered,
    total_seconds: f64,
    threads: usize,
) -> serde_json::Value {
    serde_json::json!({
        "seconds": {
            "load": info.seconds,
            "script": info.script_seconds,
            "build": info.build_seconds,
            "bake": info.bake_seconds,
            "tabulate": info.tables.seconds,
            "render": r.seconds,
            "total": total_seconds,
        },
        "parts": info.parts_json(),
        "samples": r.stats.samples,
        "rays": r.stats.rays,
        "nan_samples": r.stats.nan_samples,
        "frame_fallbacks": r.stats.frame_fallbacks,
        "lod": r.stats.lod.to_json(),
        "exact_lua_calls": r.exact_lua_calls,
        "cache": {
            "hits": info.tables.reused,
            "misses": info.tables.computed,
            "memory_hits": info.tables.memory,
        },
        "width": info.film.width,
        "height": info.film.height,
        "spp": r.spp,
        "threads": threads,
        "scene_params": info.scene_params,
        "tiles": info.tiles,
    })
}

/// One sample at the centre of every `block` × `block` block of pixels, replicated over the block;
/// `None` if cancelled.
fn preview(loaded: &Loaded, block: u32, seed: u64, cancel: &AtomicBool) -> Option<Image> {
    use rayon::prelude::*;
    let (w, h) = (loaded.film.width, loaded.film.height);
    let (bw, bh) = (w.div_ceil(block), h.div_ceil(block));
    let rows: Vec<Option<Vec<crate::math::Rgb>>> = (0..bh)
        .into_par_iter()
        .map(|by| {
            if cancel.load(Ordering::Relaxed) {
                return None;
            }
            let mut c = crate::integrator::Counters::default();
            Some(
                (0..bw)
                    .map(|bx| {
                        let (x, y) = ((bx * block).min(w - 1), (by * block).min(h - 1));
                        let mut sampler = crate::math::sampler::Sampler::new(seed, x, y, 0);
                        let _ = sampler.next_2d();
                        let film = crate::math::Vec2::new(
                            (bx * block) as f32 + block as f32 * 0.5,
                            (by * block) as f32 + block as f32 * 0.5,
                        );
                        let l = loaded.integrator.li(
                            &loaded.scene,
                            loaded.camera.ray(film),
                            loaded.camera.pixel_spread() * block as f32,
                            &mut sampler,
                            &mut c,
                        );
                        if l.is_finite() {
                            l.max(crate::math::Rgb::ZERO)
                        } else {
                            crate::math::Rgb::ZERO
                        }
                    })
                    .collect(),
            )
        })
        .collect();
    let rows: Vec<Vec<crate::math::Rgb>> = rows.into_iter().collect::<Option<_>>()?;
    let mut img = Image::new(w, h);
    for y in 0..h {
        for x in 0..w {
            img.pixels[(y * w + x) as usize] = rows[(y / block) as usize][(x / block) as usize];
        }
    }
    Some(img)
}
