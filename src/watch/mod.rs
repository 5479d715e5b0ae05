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
//! The scene runs in a [`Worker`] process, which keeps one session (so reloads stay
//! incremental) and is cancelled when a new save arrives. A script that no hook can interrupt
//! ends the worker, not the watch: its message (naming the file, line and limit) is shown in
//! the terminal and on the page, the last image stays, and a fresh worker takes the next save.
//! Exact-mode maps that go over their limits while rendering are reported the same way.
//!
//! Reloads rebuild only what changed ([`crate::load::reuse`]): meshes with their BVHs, baked
//! frame maps, materials and the top-level BVH are kept by content hash between reloads, so a
//! camera edit rebuilds nothing, a frame-map edit re-bakes that map alone, a material edit
//! rebuilds that material alone (and Kirchhoff tables come from the memory or disk cache when
//! a microsurface is reverted). After `loaded in …` comes one line saying what was rebuilt:
//! `rebuilt: map shapes[1].frame_map 41.0 ms; reused: 2 materials, 1 mesh, 1 bvh`.

pub mod serve;
pub mod tev;

use crate::app::pipeline::Request;
use crate::app::protocol::{FromWorker, Job, ToWorker};
use crate::app::worker::{Heard, Worker};
use crate::app::{describe, output_path};
use crate::film::output::{self, Format};
use anyhow::{Context, Result};
use notify::{RecursiveMode, Watcher};
use std::collections::{HashSet, VecDeque};
use std::path::{Path, PathBuf};
use std::sync::mpsc;
use std::sync::Arc;
use std::time::{Duration, Instant};

/// How to watch.
#[derive(Clone, Debug)]
pub struct Options {
    /// The scene file.
    pub scene: PathBuf,
    /// `key.path=value` overrides (`--set`, then `--spp`, `--width`, `--height`).
    pub overrides: Vec<String>,
    /// Time limit of the scene script, in seconds.
    pub time_limit: f64,
    /// Output image (`-o`); default: film.output, else SCENE.png.
    pub output: Option<PathBuf>,
    /// Seed of the sample streams.
    pub seed: u64,
    /// Serve a live preview page at this address.
    pub serve: Option<String>,
    /// Send every pass to tev at this address.
    pub tev: Option<String>,
    /// Quiet period after a change before reloading.
    pub debounce: Duration,
    /// Values for the scene's own parameters (`--param`).
    pub params: Vec<crate::script::scene_params::Given>,
}

/// Prints one progress line and flushes (stdout may be a pipe; a closed one ends the watch).
fn say(line: &str) -> Result<()> {
    crate::app::say(line)?;
    Ok(())
}

/// The canonical form of a path (or the path itself if it does not exist).
fn canonical(p: &Path) -> PathBuf {
    std::fs::canonicalize(p).unwrap_or_else(|_| p.to_path_buf())
}

/// What the supervisor waits for.
enum Input {
    /// A file changed.
    Changed(PathBuf),
    /// The worker with this serial said something (or died).
    Worker(u64, Heard),
}

/// The watch's state between events.
struct Supervisor {
    opts: Options,
    worker: Worker,
    tx: mpsc::Sender<Input>,
    /// Requests sent to the current worker and not finished, oldest first.
    open: VecDeque<u64>,
    /// The id of the newest request.
    latest: u64,
    /// Where passes go (from the latest load).
    out: Option<PathBuf>,
    last_good: bool,
    deps: HashSet<PathBuf>,
    live: Option<serve::Shared>,
    /// The current request's last pass: (request, pass, spp, seconds, image).
    last_pass: Option<(u64, u32, u32, f64, Arc<crate::film::Image>)>,
    tev: Option<Arc<std::sync::Mutex<tev::Tev>>>,
}

impl Supervisor {
    fn start_worker(tx: &mpsc::Sender<Input>, serial: u64) -> Result<Worker> {
        let tx = tx.clone();
        Worker::start(None, serial, move |s, h| {
            let _ = tx.send(Input::Worker(s, h));
        })
    }

    /// Sends a new request (cancelling the ones before it).
    fn reload(&mut self) {
        if let Some(&id) = self.open.back() {
            self.worker.send(&ToWorker::Cancel(id));
        }
        self.latest += 1;
        self.submit(self.latest);
    }

    fn submit(&mut self, id: u64) {
        let request = Request {
            scene: self.opts.scene.clone(),
            overrides: self.opts.overrides.clone(),
            time_limit: self.opts.time_limit,
            seed: self.opts.seed,
            spp: None,
            progressive: true,
            progress_bar: false,
            params: self.opts.params.clone(),
        };
        self.open.push_back(id);
        // A worker that is gone reports its death, which resends the newest request.
        self.worker.send(&ToWorker::Run(Job {
            id,
            request,
            output: None,
            images: true,
        }));
    }

    /// Shows an error of the newest request in the terminal and on the page.
    fn error(&mut self, msg: &str) -> Result<()> {
        // Publish before printing: whoever reads the line may look at the page next.
        if let Some(live) = &self.live {
            serve::update(live, |p| p.error = Some(msg.to_string()));
        }
        say(&format!("error: {msg}"))?;
        if self.last_good {
            say("keeping the last good image; fix the scene and save again")?;
        }
        Ok(())
    }

    fn close(&mut self, id: u64) {
        self.open.retain(|&i| i != id);
    }

    fn message(&mut self, msg: FromWorker, image: Option<crate::film::Image>) -> Result<()> {
        let current = msg.id() == self.latest;
        match msg {
            FromWorker::Loaded { info, .. } => {
                self.deps = info.dependencies.iter().map(|d| canonical(d)).collect();
                self.deps.insert(canonical(&self.opts.scene));
                say(&info.line())?;
                for w in &info.warnings {
                    say(&format!("warning: {w}"))?;
                }
                if let Some(live) = &self.live {
                    let (r, ms) = (info.rebuild.clone(), info.seconds * 1e3);
                    serve::update(live, |p| {
                        p.reload = Some(r);
                        p.reload_ms = ms;
                        if current {
                            p.start_render();
                        }
                    });
                }
                say(&info.rebuild_line)?;
                self.out = Some(output_path(
                    self.opts.output.as_deref(),
                    info.film.output.as_deref(),
                    &self.opts.scene,
                ));
                self.last_good = true;
            }
            FromWorker::Pass {
                pass,
                spp,
                total_spp,
                seconds,
                ..
            } => {
                let (Some(img), Some(out), true) = (image, self.out.clone(), current) else {
                    return Ok(());
                };
                if let Some(t) = &self.tev {
                    if let Some(w) = t.lock().unwrap_or_else(|e| e.into_inner()).send(&img) {
                        say(&w)?;
                    }
                }
                if let Some(live) = &self.live {
                    let id = self.latest;
                    let linear = Arc::new(img.clone());
                    // Time per pass, the ETA and the noise from the pass before, if it is one
                    // of this render's (pass 0, the preview, is not).
                    let prev = self
                        .last_pass
                        .take()
                        .filter(|l| l.0 == id && l.1 >= 1 && pass > l.1);
                    let pass_seconds = prev.as_ref().map_or(seconds, |l| seconds - l.3);
                    let eta = prev
                        .as_ref()
                        .filter(|l| spp > l.2)
                        .map(|l| pass_seconds / f64::from(spp - l.2) * f64::from(total_spp - spp));
                    let noise = prev
                        .as_ref()
                        .and_then(|l| serve::noise(&l.4, l.2, &linear, spp));
                    self.last_pass = Some((id, pass, spp, seconds, linear.clone()));
                    if let Ok(png) = output::png_bytes(&img) {
                        serve::update(live, |p| {
                            p.png = png;
                            p.image = Some(linear);
                            p.image_version = p.version + 1;
                            p.pass = pass;
                            p.spp = spp;
                            p.total_spp = total_spp;
                            p.seconds = seconds;
                            p.pass_seconds = pass_seconds;
                            p.eta_seconds = eta.or(p.eta_seconds);
                            p.noise = noise.or(p.noise);
                            p.error = None;
                        });
                    }
                }
                if let Err(e) = output::write(&img, &out) {
                    return say(&format!("error: {}", describe(&e)));
                }
                if pass == 0 {
                    say(&format!("preview in {:.0} ms", seconds * 1e3))?;
                } else {
                    say(&format!(
                        "pass {pass}: {spp}/{total_spp} spp in {seconds:.3} s"
                    ))?;
                }
            }
            FromWorker::Done { id, record, .. } => {
                self.close(id);
                if current {
                    if let Some(live) = &self.live {
                        serve::update(live, |p| p.finish_render());
                    }
                    let nans = record["nan_samples"].as_u64().unwrap_or(0);
                    if nans > 0 {
                        say(&format!("warning: dropped {nans} NaN/Inf samples"))?;
                    }
                    say(&format!(
                        "done: {} spp in {:.3} s",
                        record["spp"].as_u64().unwrap_or(0),
                        record["seconds"]["render"].as_f64().unwrap_or(0.0)
                    ))?;
                }
            }
            FromWorker::Error { id, message } => {
                self.close(id);
                self.error(&message)?;
            }
            FromWorker::Cancelled { id } => self.close(id),
        }
        Ok(())
    }

    /// The worker ended: the request it was on failed with `why`; a fresh worker takes the
    /// newest request if that one is still waiting.
    fn died(&mut self, why: &str) -> Result<()> {
        let culprit = self.open.pop_front();
        if culprit.is_some() {
            self.error(why)?;
        }
        let resend = self.open.back().copied().filter(|&id| id == self.latest);
        self.open.clear();
        let serial = self.worker.serial + 1;
        self.worker = Self::start_worker(&self.tx, serial)?;
        if let Some(id) = resend {
            self.submit(id);
        }
        Ok(())
    }
}

/// Runs `lustre watch` (until interrupted).
pub fn run(opts: Options) -> Result<()> {
    if let Some(out) = &opts.output {
        Format::of(out)?;
    }
    Request::new(&opts.scene, vec![])
        .with_time_limit(opts.time_limit)
        .load_options()?;
    let scene_path = opts.scene.clone();
    if !scene_path.is_file() {
        anyhow::bail!("{}: scene file not found", scene_path.display());
    }
    let (tx, rx) = mpsc::channel::<Input>();
    let files = tx.clone();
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
                let _ = files.send(Input::Changed(p));
            }
        }
    })
    .context("cannot start watching files")?;
    let tev = opts.tev.as_deref().map(|addr| {
        let name = scene_path.display().to_string();
        Arc::new(std::sync::Mutex::new(tev::Tev::new(addr, &name)))
    });
    let live: Option<serve::Shared> = match &opts.serve {
        None => None,
        Some(spec) => {
            let shared: serve::Shared = Default::default();
            serve::update(&shared, |p| p.scene = scene_path.display().to_string());
            let bound = serve::start(&serve::address(spec), shared.clone())?;
            say(&format!("serving the preview at http://{bound}/"))?;
            Some(shared)
        }
    };
    let debounce = opts.debounce;
    let mut sup = Supervisor {
        worker: Supervisor::start_worker(&tx, 1)?,
        tx,
        opts,
        open: VecDeque::new(),
        latest: 0,
        out: None,
        last_good: false,
        deps: HashSet::from([canonical(&scene_path)]),
        live,
        last_pass: None,
        tev,
    };
    sup.reload();
    let mut watched_dirs: HashSet<PathBuf> = HashSet::new();
    let mut reload_at: Option<Instant> = None;
    loop {
        // Watch the folders of every dependency (files can be replaced by rename).
        for d in &sup.deps {
            if let Some(dir) = d.parent() {
                if watched_dirs.insert(dir.to_path_buf()) {
                    if let Err(e) = watcher.watch(dir, RecursiveMode::NonRecursive) {
                        say(&format!("warning: cannot watch {}: {e}", dir.display()))?;
                    }
                }
            }
        }
        let input = match reload_at {
            Some(at) => match rx.recv_timeout(at.saturating_duration_since(Instant::now())) {
                Ok(i) => Some(i),
                Err(mpsc::RecvTimeoutError::Timeout) => None,
                Err(mpsc::RecvTimeoutError::Disconnected) => return Ok(()),
            },
            None => match rx.recv() {
                Ok(i) => Some(i),
                Err(_) => return Ok(()),
            },
        };
        match input {
            // The burst of changes is over: reload.
            None => {
                reload_at = None;
                sup.reload();
            }
            Some(Input::Changed(p)) => {
                // A change to a dependency (or any Lua file next to one: a new module); the
                // burst an editor writes is debounced.
                let c = canonical(&p);
                let relevant = sup.deps.contains(&c)
                    || (p.extension().is_some_and(|e| e == "lua")
                        && c.parent().is_some_and(|d| watched_dirs.contains(d)));
                if relevant || reload_at.is_some() {
                    reload_at = Some(Instant::now() + debounce);
                }
            }
            Some(Input::Worker(serial, heard)) if serial == sup.worker.serial => match heard {
                Heard::Message(msg, image) => sup.message(msg, image)?,
                Heard::Died(why) => sup.died(&why)?,
            },
            // A worker that was replaced.
            Some(Input::Worker(..)) => {}
        }
    }
}
