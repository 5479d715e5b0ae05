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
//!
//! What happens when is said with the time of day (UTC, to the millisecond):
//! `[14:03:07.251] change seen: scene.lua`, `[14:03:07.272] reloading: scene.lua changed`,
//! and after the reload's first pass `[14:03:07.330] first pass 79 ms after the change`. The
//! page's sliders ([`serve`]'s `POST /set`) add `--set`/`--param` values on top of the command
//! line's and reload at once (`[…] slider: --set materials.m.alpha_u=0.3`); a save of a file
//! drops them (the file wins) and says so, in the terminal and on the page.

pub mod serve;
pub mod tev;

use crate::app::pipeline::Request;
use crate::app::protocol::{FromWorker, Job, ToWorker};
use crate::app::worker::{Heard, Worker};
use crate::app::{describe, output_path};
use crate::film::output::{self, Format};
use crate::load::sliders::Via;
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
    /// Bake a big Lua map coarsely first when its full bake would take longer than this many
    /// seconds (`--coarse-after`; infinite: never).
    pub coarse_after: f64,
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
    /// The page asked for something.
    Page(serve::Command),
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
    /// The values the page's sliders set: (path, how, value as Lua).
    slides: Vec<(String, Via, String)>,
    /// When the change behind the next reload was seen, and what it was.
    seen: Option<(Instant, String)>,
    /// Whether a file changed since the last reload (a save wins over slider values).
    file_changed: bool,
    /// The request whose first pass is still to come, and when its change was seen.
    awaiting: Option<(u64, Instant)>,
    /// The newest request and when its change was seen.
    change_at: Option<(u64, Instant)>,
    /// The request whose coarse bake is showing (its full load is under way).
    coarse_for: Option<u64>,
    /// The request whose full scene replaced its coarse one and has no pass yet.
    full_awaiting: Option<(u64, Instant)>,
}

/// `[14:03:07.251] text`.
fn stamped(text: &str) -> (String, String) {
    let t = serve::clock();
    (format!("[{t}] {text}"), t)
}

impl Supervisor {
    fn start_worker(tx: &mpsc::Sender<Input>, serial: u64) -> Result<Worker> {
        let tx = tx.clone();
        Worker::start(None, serial, move |s, h| {
            let _ = tx.send(Input::Worker(s, h));
        })
    }

    /// Says `text` with the time, in the terminal and in the page's log.
    fn tell(&self, text: &str) -> Result<()> {
        let (line, t) = stamped(text);
        if let Some(live) = &self.live {
            serve::update(live, |p| p.event(&t, text));
        }
        say(&line)
    }

    /// A change was seen: says `what`; the first of a burst starts the clock to the first
    /// pass, and its `reason` is what the reload says.
    fn saw(&mut self, what: &str, reason: String) -> Result<()> {
        if self.seen.is_none() {
            self.seen = Some((Instant::now(), reason));
        }
        self.tell(what)
    }

    /// What the page asked for: a slider value (replacing the slider's earlier one) or none.
    fn command(&mut self, c: serve::Command) -> Result<()> {
        let what = match c {
            serve::Command::Slide { path, via, text } => {
                self.slides.retain(|s| s.0 != path);
                let flag = match via {
                    Via::Set => format!("--set {path}={text}"),
                    Via::Param => format!("--param {path}={text}"),
                };
                self.slides.push((path, via, text));
                format!("slider: {flag}")
            }
            serve::Command::Reset => {
                self.slides.clear();
                "sliders reset: the values of the files".to_string()
            }
        };
        if let Some(live) = &self.live {
            let slides = self.slides.clone();
            serve::update(live, |p| {
                p.slides = slides;
                p.notice = None;
            });
        }
        self.saw(&what, what.clone())
    }

    /// Sends a new request (cancelling the ones before it).
    fn reload(&mut self) -> Result<()> {
        if std::mem::take(&mut self.file_changed) && !self.slides.is_empty() {
            let flags: Vec<String> = self
                .slides
                .drain(..)
                .map(|(path, via, text)| match via {
                    Via::Set => format!("--set {path}={text}"),
                    Via::Param => format!("--param {path}={text}"),
                })
                .collect();
            let name = self
                .opts
                .scene
                .file_name()
                .unwrap_or_default()
                .to_string_lossy();
            let msg = format!(
                "a save wins over the sliders: dropped {} (the values of {name} and the command line hold again)",
                flags.join(" ")
            );
            if let Some(live) = &self.live {
                let (m, t) = (msg.clone(), serve::clock());
                serve::update(live, |p| {
                    p.slides.clear();
                    p.notice = Some(format!("[{t}] {m}"));
                });
            }
            self.tell(&msg)?;
        }
        if let Some(&id) = self.open.back() {
            self.worker.send(&ToWorker::Cancel(id));
        }
        self.latest += 1;
        let (at, what) = self
            .seen
            .take()
            .unwrap_or_else(|| (Instant::now(), "start".to_string()));
        self.awaiting = Some((self.latest, at));
        self.change_at = Some((self.latest, at));
        self.coarse_for = None;
        let reloading = format!("reloading: {what}");
        if let Some(live) = &self.live {
            let r = reloading.clone();
            serve::update(live, |p| p.phase = Some((r, at)));
        }
        self.tell(&reloading)?;
        self.submit(self.latest);
        Ok(())
    }

    fn submit(&mut self, id: u64) {
        let mut overrides = self.opts.overrides.clone();
        let mut params = self.opts.params.clone();
        for (path, via, text) in &self.slides {
            match via {
                Via::Set => overrides.push(format!("{path}={text}")),
                Via::Param => params.push(crate::script::scene_params::Given {
                    name: path.clone(),
                    text: text.clone(),
                    strict: true,
                }),
            }
        }
        let request = Request {
            scene: self.opts.scene.clone(),
            overrides,
            time_limit: self.opts.time_limit,
            seed: self.opts.seed,
            spp: None,
            progressive: true,
            progress_bar: false,
            params,
            coarse_first: Some(self.opts.coarse_after),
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
            let t = serve::clock();
            serve::update(live, |p| {
                p.error = Some(msg.to_string());
                p.phase = None;
                p.event(&t, "error (the last good image stays)");
            });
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

    /// A load of the newest request baked big maps coarsely: says which; its full load runs.
    fn coarse(&mut self, id: u64, bakes: &[crate::params::lua_fn::CoarseBake]) -> Result<()> {
        self.coarse_for = Some(id);
        let maps: Vec<String> = bakes.iter().map(|b| b.describe()).collect();
        let page = format!(
            "coarse bake {} showing; full bake running…",
            maps.join(", ")
        );
        if let Some(live) = &self.live {
            serve::update(live, |p| p.bake = Some(page));
        }
        let ms: f64 = bakes.iter().map(|b| b.seconds * 1e3).sum();
        self.tell(&format!(
            "coarse bake: {} in {ms:.0} ms, for the first passes; the full bake runs and replaces it",
            maps.join(", ")
        ))
    }

    /// The full load of a request whose coarse scene is showing: it replaces that scene and
    /// renders from the start.
    fn replaced(&mut self, id: u64, info: &crate::app::session::LoadInfo) -> Result<()> {
        self.coarse_for = None;
        self.full_awaiting = self.change_at.filter(|c| c.0 == id);
        let text = format!(
            "full bake in: loaded in {:.0} ms; {}; rendering from the start",
            info.seconds * 1e3,
            info.rebuild_line
        );
        if let Some(live) = &self.live {
            let (r, ms, sliders) = (
                info.rebuild.clone(),
                info.seconds * 1e3,
                info.sliders.clone(),
            );
            serve::update(live, |p| {
                p.reload = Some(r);
                p.reload_ms = ms;
                p.sliders = sliders;
                p.bake = None;
                p.done = false;
                p.noise = None;
                p.eta_seconds = None;
                p.phase = Some((
                    "full bake in, rendering from the start".into(),
                    Instant::now(),
                ));
            });
        }
        say(&info.line())?;
        self.tell(&text)
    }

    fn message(&mut self, msg: FromWorker, image: Option<crate::film::Image>) -> Result<()> {
        let current = msg.id() == self.latest;
        match msg {
            FromWorker::Loaded { id, info } if current && self.coarse_for == Some(id) => {
                self.replaced(id, &info)?;
            }
            FromWorker::Loaded { info, .. } => {
                self.deps = info.dependencies.iter().map(|d| canonical(d)).collect();
                self.deps.insert(canonical(&self.opts.scene));
                say(&info.line())?;
                for w in &info.warnings {
                    say(&format!("warning: {w}"))?;
                }
                if let Some(live) = &self.live {
                    let (r, ms) = (info.rebuild.clone(), info.seconds * 1e3);
                    let sliders = info.sliders.clone();
                    let (t, line) = (
                        serve::clock(),
                        format!("loaded in {ms:.0} ms; {}", info.rebuild_line),
                    );
                    serve::update(live, |p| {
                        p.reload = Some(r);
                        p.reload_ms = ms;
                        if current {
                            p.start_render();
                            p.sliders = sliders;
                            p.event(&t, &line);
                            if let Some((what, _)) = &mut p.phase {
                                *what = format!("{what}; loaded, rendering the first pass");
                            }
                        }
                    });
                }
                say(&info.rebuild_line)?;
                if current && !info.coarse.is_empty() {
                    self.coarse(self.latest, &info.coarse)?;
                } else if current {
                    if let Some(live) = &self.live {
                        serve::update(live, |p| p.bake = None);
                    }
                }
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
                // From the change seen to this image on the page (or, without one, to the
                // pass arriving here): the edit-to-first-pass time.
                let since = self.awaiting.take_if(|a| a.0 == self.latest).map(|a| a.1);
                let mut first_ms = since.map(|at| at.elapsed().as_secs_f64() * 1e3);
                let full_since = self
                    .full_awaiting
                    .take_if(|a| a.0 == self.latest)
                    .map(|a| a.1);
                let coarse = self.coarse_for == Some(self.latest);
                let img = Arc::new(img);
                if let Some(live) = &self.live {
                    let id = self.latest;
                    let linear = img.clone();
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
                    first_ms = since.map(|at| at.elapsed().as_secs_f64() * 1e3);
                    let full_ms = full_since.map(|at| at.elapsed().as_secs_f64() * 1e3);
                    {
                        serve::update(live, |p| {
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
                            if first_ms.is_some() {
                                p.first_pass_ms = first_ms;
                                let what = if coarse {
                                    "rendering the coarse bake; full bake running"
                                } else {
                                    "rendering"
                                };
                                p.phase = Some((what.into(), Instant::now()));
                            }
                            if full_ms.is_some() {
                                p.phase = Some(("rendering".into(), Instant::now()));
                            }
                        });
                    }
                }
                if let Some(t) = &self.tev {
                    if let Some(w) = t.lock().unwrap_or_else(|e| e.into_inner()).send(&img) {
                        say(&w)?;
                    }
                }
                if let Err(e) = output::write(&img, &out) {
                    return say(&format!("error: {}", describe(&e)));
                }
                if let Some(ms) = first_ms {
                    self.tell(&format!("first pass {ms:.0} ms after the change"))?;
                }
                if let Some(at) = full_since {
                    let ms = at.elapsed().as_secs_f64() * 1e3;
                    self.tell(&format!(
                        "full bake on the page {ms:.0} ms after the change"
                    ))?;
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
                        let t = serve::clock();
                        let line = format!("done: {} spp", record["spp"].as_u64().unwrap_or(0));
                        serve::update(live, |p| {
                            p.finish_render();
                            p.phase = None;
                            p.event(&t, &line);
                        });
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
            let page = tx.clone();
            let on: serve::OnCommand = Box::new(move |c| {
                let _ = page.send(Input::Page(c));
            });
            let bound = serve::start(&serve::address(spec), shared.clone(), on)?;
            say(&format!("serving the preview at http://{bound}/"))?;
            if !bound.starts_with("127.") && !bound.starts_with("[::1]") {
                say(&format!("warning: the preview at {bound} is open to other machines, and its sliders re-render the scene; a bare port (--serve 8000) binds loopback only"))?;
            }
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
        slides: Vec::new(),
        seen: None,
        file_changed: false,
        awaiting: None,
        change_at: None,
        coarse_for: None,
        full_awaiting: None,
    };
    let result = follow(&mut sup, &mut watcher, &rx, debounce);
    // Tell the page why it will hear no more (it also sees the connection close).
    if let Some(live) = &sup.live {
        let why = match &result {
            Ok(()) => "the watch ended".to_string(),
            Err(e) => format!("the watch ended: {}", describe(e)),
        };
        let t = serve::clock();
        serve::update(live, |p| p.stopped = Some(format!("[{t}] {why}")));
        std::thread::sleep(Duration::from_millis(200));
    }
    result
}

/// The watch's loop: reloads on changes and page commands, follows the worker.
fn follow(
    sup: &mut Supervisor,
    watcher: &mut notify::RecommendedWatcher,
    rx: &mpsc::Receiver<Input>,
    debounce: Duration,
) -> Result<()> {
    sup.seen = Some((Instant::now(), "start".to_string()));
    sup.reload()?;
    let mut burst: HashSet<PathBuf> = HashSet::new();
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
                burst.clear();
                sup.reload()?;
            }
            Some(Input::Page(c)) => {
                sup.command(c)?;
                // At once: a slider's first pass should come within a frame or two.
                reload_at = Some(reload_at.map_or(Instant::now(), |t| t.min(Instant::now())));
            }
            Some(Input::Changed(p)) => {
                // A change to a dependency (or any Lua file next to one: a new module); the
                // burst an editor writes is debounced.
                let c = canonical(&p);
                let relevant = sup.deps.contains(&c)
                    || (p.extension().is_some_and(|e| e == "lua")
                        && c.parent().is_some_and(|d| watched_dirs.contains(d)));
                if relevant && burst.insert(c.clone()) {
                    sup.file_changed = true;
                    let name = c.file_name().unwrap_or_default().to_string_lossy();
                    sup.saw(&format!("change seen: {name}"), format!("{name} changed"))?;
                }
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
