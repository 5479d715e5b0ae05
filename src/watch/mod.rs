//! `lustre watch`: renders a scene progressively and re-renders it whenever a file it depends on
//! changes — the scene, every Lua module it requires (transitively), OBJ meshes, textures and
//! height maps. A broken edit (syntax or runtime error, bad value, missing file, a script stuck
//! in a loop) prints its error and keeps the last good image; the next good save recovers.
//!
//! Watching follows notify's advice: each dependency's *folder* is watched non-recursively and
//! events are filtered by path, so saves by rename (vim, VS Code) are seen. Bursts of events are
//! debounced. Every pass rewrites the output atomically, so image viewers that auto-reload
//! follow along.
//!
//! `--serve ADDR` serves a live page ([`serve`]); `--tev ADDR` sends every pass to the tev HDR
//! viewer ([`tev`]).
//!
//! Progress goes to stdout, one line per event, for people and for scripts:
//! `loaded in 12 ms (script …, build …; tables: …; maps: …)`, `preview in 40 ms` (one sample per
//! 4 × 4 block: the fast first look), `pass 3: 4/16 spp in 0.21 s`, `done: 16 spp in 0.9 s`,
//! `error: scene.lua:3: …`.
//!
//! Reloads rebuild only what changed ([`crate::load::reuse`]): meshes with their BVHs, baked
//! frame maps, materials and the top-level BVH are kept by content hash between reloads, so a
//! camera edit rebuilds nothing, a frame-map edit re-bakes that map alone, a material edit
//! rebuilds that material alone (and Kirchhoff tables come from the memory or disk cache when
//! a microsurface is reverted). After `loaded in …` comes one line saying what was rebuilt:
//! `rebuilt: map shapes[1].frame_map 41.0 ms; reused: 2 materials, 1 mesh, 1 bvh`.

pub mod serve;
pub mod tev;

use crate::cli::{describe, FilmArgs, SceneArgs};
use crate::film::output::{self, Format};
use crate::load::reuse::Reuse;
use crate::load::{load_with, Loaded};
use crate::render::{render_samples, RenderOptions};
use anyhow::{Context, Result};
use notify::{RecursiveMode, Watcher};
use std::collections::HashSet;
use std::io::Write;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::mpsc;
use std::sync::Arc;
use std::time::{Duration, Instant};

/// Arguments of `lustre watch`.
#[derive(clap::Args, Debug)]
pub struct WatchArgs {
    #[command(flatten)]
    scene: SceneArgs,
    /// Output image (.png or .exr), rewritten after every pass; default: film.output, else
    /// SCENE.png.
    #[arg(short, long)]
    output: Option<PathBuf>,
    #[command(flatten)]
    film: FilmArgs,
    /// Seed of the sample streams.
    #[arg(long, default_value_t = 0)]
    seed: u64,
    /// Serve a live preview page at this address (a bare port binds 127.0.0.1).
    #[arg(long, value_name = "ADDR")]
    serve: Option<String>,
    /// Also send every pass to the tev viewer listening at this address (`HOST:PORT`; a bare
    /// port means 127.0.0.1; tev listens on 127.0.0.1:14158 by default).
    #[arg(long, value_name = "ADDR")]
    tev: Option<String>,
    /// Quiet period after a change before reloading, in milliseconds (editors write in bursts).
    #[arg(long, default_value_t = 20)]
    debounce_ms: u64,
}

/// A render in progress on its own thread.
struct Job {
    cancel: Arc<AtomicBool>,
    handle: std::thread::JoinHandle<()>,
}

impl Job {
    fn stop(self) {
        self.cancel.store(true, Ordering::Relaxed);
        let _ = self.handle.join();
    }
}

/// Prints one progress line and flushes (stdout may be a pipe).
fn say(line: &str) {
    let mut out = std::io::stdout().lock();
    let _ = writeln!(out, "{line}");
    let _ = out.flush();
}

/// Renders `loaded` in passes of 1, 1, 2, 4, … samples per pixel until `spp`, writing the running
/// average to `out` after each pass.
fn progressive(
    loaded: Arc<Loaded>,
    out: PathBuf,
    seed: u64,
    cancel: Arc<AtomicBool>,
    live: Option<serve::Shared>,
    tev: Option<Arc<std::sync::Mutex<tev::Tev>>>,
) {
    let publish = |img: &crate::film::Image, pass: u32, spp: u32, secs: f64| {
        if let Some(t) = &tev {
            if let Some(w) = t.lock().unwrap_or_else(|e| e.into_inner()).send(img) {
                say(&w);
            }
        }
        if let Some(live) = &live {
            if let Ok(png) = output::png_bytes(img) {
                serve::update(live, |p| {
                    p.png = png;
                    p.pass = pass;
                    p.spp = spp;
                    p.total_spp = loaded.film.spp.max(1);
                    p.seconds = secs;
                    p.error = None;
                });
            }
        }
    };
    let t0 = Instant::now();
    let (w, h) = (loaded.film.width, loaded.film.height);
    let total = loaded.film.spp.max(1);
    let opts = RenderOptions {
        spp: total,
        seed,
        filter: loaded.film.filter,
        progress: false,
    };
    // A fast first look: one sample per 4 × 4 block of pixels, shown blocky.
    if let Some(img) = preview(&loaded, 4, seed, &cancel) {
        publish(&img, 0, 0, t0.elapsed().as_secs_f64());
        if output::write(&img, &out).is_ok() {
            say(&format!(
                "preview in {:.0} ms",
                t0.elapsed().as_secs_f64() * 1e3
            ));
        }
    }
    let mut sum: Option<crate::film::Image> = None;
    let (mut done, mut pass, mut nans) = (0u32, 0u32, 0u64);
    while done < total {
        let n = if done == 0 { 1 } else { done.min(total - done) };
        let Some((part, stats)) = render_samples(
            &loaded.scene,
            &loaded.camera,
            &loaded.integrator,
            (w, h),
            &opts,
            done..done + n,
            &cancel,
        ) else {
            return;
        };
        nans += stats.nan_samples;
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
        let mut avg = acc.clone();
        let inv = 1.0 / done as f32;
        avg.pixels.iter_mut().for_each(|p| *p *= inv);
        sum = Some(acc);
        if cancel.load(Ordering::Relaxed) {
            return;
        }
        publish(&avg, pass, done, t0.elapsed().as_secs_f64());
        if let Err(e) = output::write(&avg, &out) {
            say(&format!("error: {}", describe(&e)));
            return;
        }
        say(&format!(
            "pass {pass}: {done}/{total} spp in {:.3} s",
            t0.elapsed().as_secs_f64()
        ));
    }
    if nans > 0 {
        say(&format!("warning: dropped {nans} NaN/Inf samples"));
    }
    say(&format!(
        "done: {total} spp in {:.3} s",
        t0.elapsed().as_secs_f64()
    ));
}

/// One sample at the centre of every `block` × `block` block of pixels, replicated over the block;
/// `None` if cancelled.
fn preview(
    loaded: &Loaded,
    block: u32,
    seed: u64,
    cancel: &AtomicBool,
) -> Option<crate::film::Image> {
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
    let mut img = crate::film::Image::new(w, h);
    for y in 0..h {
        for x in 0..w {
            img.pixels[(y * w + x) as usize] = rows[(y / block) as usize][(x / block) as usize];
        }
    }
    Some(img)
}

/// The canonical form of a path (or the path itself if it does not exist).
fn canonical(p: &Path) -> PathBuf {
    std::fs::canonicalize(p).unwrap_or_else(|_| p.to_path_buf())
}

/// Runs `lustre watch` (until interrupted).
pub fn run(a: WatchArgs) -> Result<()> {
    let extra = a.film.overrides();
    let opts = a.scene.load_options(extra)?;
    if let Some(out) = &a.output {
        Format::of(out)?;
    }
    let scene_path = a.scene.scene.clone();
    if !scene_path.is_file() {
        anyhow::bail!("{}: scene file not found", scene_path.display());
    }
    let (tx, rx) = mpsc::channel::<PathBuf>();
    let mut watcher = notify::recommended_watcher(move |res: notify::Result<notify::Event>| {
        if let Ok(ev) = res {
            // Reading a file (as every reload does) is an access event: only changes count.
            if matches!(
                ev.kind,
                notify::EventKind::Access(_) | notify::EventKind::Other
            ) {
                return;
            }
            for p in ev.paths {
                let _ = tx.send(p);
            }
        }
    })
    .context("cannot start watching files")?;
    let mut watched_dirs: HashSet<PathBuf> = HashSet::new();
    let mut deps: HashSet<PathBuf> = HashSet::from([canonical(&scene_path)]);
    let mut job: Option<Job> = None;
    let mut last_good = false;
    let reuse = Reuse::new();
    let tev = a.tev.as_deref().map(|addr| {
        let name = scene_path.display().to_string();
        Arc::new(std::sync::Mutex::new(tev::Tev::new(addr, &name)))
    });
    let live: Option<serve::Shared> = match &a.serve {
        None => None,
        Some(spec) => {
            let shared: serve::Shared = Default::default();
            serve::update(&shared, |p| p.scene = scene_path.display().to_string());
            let bound = serve::start(&serve::address(spec), shared.clone())?;
            say(&format!("serving the preview at http://{bound}/"));
            Some(shared)
        }
    };
    loop {
        // (Re)load.
        let t0 = Instant::now();
        let before = crate::kirchhoff::cache::stats();
        match load_with(&scene_path, &opts, &reuse) {
            Ok(loaded) => {
                deps = loaded.dependencies.iter().map(|d| canonical(d)).collect();
                deps.insert(canonical(&scene_path));
                let after = crate::kirchhoff::cache::stats();
                say(&format!(
                    "loaded in {:.0} ms (script {:.0} ms, build {:.0} ms; tables: {} computed in {:.2} s, {} reused; maps: {} Lua calls baked in {:.0} ms)",
                    t0.elapsed().as_secs_f64() * 1e3,
                    loaded.load_seconds * 1e3,
                    loaded.build_seconds * 1e3,
                    after.misses - before.misses,
                    after.seconds - before.seconds,
                    after.hits - before.hits,
                    loaded.bake_lua_calls,
                    loaded.bake_seconds * 1e3,
                ));
                if let Some(live) = &live {
                    let (r, ms) = (loaded.rebuild.clone(), t0.elapsed().as_secs_f64() * 1e3);
                    serve::update(live, |p| {
                        p.reload = Some(r);
                        p.reload_ms = ms;
                    });
                }
                say(&loaded.rebuild.line());
                let out = crate::cli::output_path(
                    a.output.as_deref(),
                    loaded.film.output.as_deref(),
                    &scene_path,
                );
                if let Some(j) = job.take() {
                    j.stop();
                }
                let cancel = Arc::new(AtomicBool::new(false));
                let loaded = Arc::new(loaded);
                let c = cancel.clone();
                let seed = a.seed;
                let (l2, t2) = (live.clone(), tev.clone());
                let handle = std::thread::spawn(move || progressive(loaded, out, seed, c, l2, t2));
                job = Some(Job { cancel, handle });
                last_good = true;
            }
            Err(e) => {
                let msg = describe(&e);
                // Publish before printing: whoever reads the line may look at the page next.
                if let Some(live) = &live {
                    serve::update(live, |p| p.error = Some(msg.clone()));
                }
                say(&format!("error: {msg}"));
                if last_good {
                    say("keeping the last good image; fix the scene and save again");
                }
            }
        }
        // Watch the folders of every dependency (files can be replaced by rename).
        for d in &deps {
            if let Some(dir) = d.parent() {
                if watched_dirs.insert(dir.to_path_buf()) {
                    if let Err(e) = watcher.watch(dir, RecursiveMode::NonRecursive) {
                        say(&format!("warning: cannot watch {}: {e}", dir.display()));
                    }
                }
            }
        }
        // Wait for a change to a dependency (or any Lua file next to one: a new module).
        let relevant = |p: &Path| {
            let c = canonical(p);
            deps.contains(&c)
                || (p.extension().is_some_and(|e| e == "lua")
                    && c.parent().is_some_and(|d| watched_dirs.contains(d)))
        };
        loop {
            let p = match rx.recv() {
                Ok(p) => p,
                Err(_) => return Ok(()),
            };
            if relevant(&p) {
                break;
            }
        }
        // Debounce: wait until the burst is over.
        while rx
            .recv_timeout(Duration::from_millis(a.debounce_ms))
            .is_ok()
        {}
    }
}
