//! Lua functions evaluated while rendering (`mode = "exact"` maps): each worker thread re-runs
//! the scene script once in its own sandbox and finds the function again at its key path, so
//! no Lua state is shared between threads.

use super::shared::{ExactCounters, Shared};
use super::value::Value;
use crate::math::Vec2;
use crate::script::{Sandbox, SandboxOptions};
use mlua::Function;
use std::cell::RefCell;
use std::collections::HashMap;
use std::path::PathBuf;
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::{Arc, Mutex};
use std::time::Duration;
use std::time::Instant;

/// Where to find a function again: the scene, the overrides, and the key path.
#[derive(Clone, Debug)]
pub struct Origin {
    /// The scene file.
    pub scene: PathBuf,
    /// `--set` overrides applied after the script ran.
    pub overrides: Vec<String>,
    /// Time limit per call.
    pub time_limit: Duration,
    /// Key path of the function (`shapes[2].frame_map`).
    pub key_path: String,
    /// Values given for the scene's parameters.
    pub params: Vec<crate::script::scene_params::Given>,
}

static NEXT_ID: AtomicU64 = AtomicU64::new(1);

/// Ids of dropped [`ThreadFunction`]s whose per-thread VMs can be freed.
static DEAD: Mutex<Vec<u64>> = Mutex::new(Vec::new());

thread_local! {
    static VMS: RefCell<HashMap<u64, Option<(Sandbox, Function)>>> = RefCell::new(HashMap::new());
}

/// A Lua function with one instance per worker thread.
pub struct ThreadFunction {
    id: u64,
    origin: Origin,
    /// The session's counters: every call is counted there, a limit failure recorded there.
    counters: Arc<ExactCounters>,
    /// Set once the function went over a limit while rendering: it is not called again.
    failed: std::sync::atomic::AtomicBool,
}

impl ThreadFunction {
    /// The function found at `origin` (instantiated lazily, once per thread), counted in
    /// `counters`.
    pub fn new(origin: Origin, counters: Arc<ExactCounters>) -> ThreadFunction {
        ThreadFunction {
            id: NEXT_ID.fetch_add(1, Ordering::Relaxed),
            origin,
            counters,
            failed: std::sync::atomic::AtomicBool::new(false),
        }
    }

    /// Where the function lives.
    pub fn origin(&self) -> &Origin {
        &self.origin
    }

    /// Runs `f` with this thread's sandbox and function; `None` if the scene could not be re-run
    /// (it ran at load, so only a script that changed on disk since then fails here).
    ///
    /// A call that goes over the time or memory limit is recorded in the session's
    /// [`ExactCounters`] (the caller reports it instead of the image) and
    /// makes every later call return `None` at once (a map that loops forever somewhere would
    /// otherwise cost the time limit at every shading point).
    pub fn with<R>(&self, f: impl FnOnce(&Sandbox, &Function) -> R) -> Option<R> {
        if self.failed.load(Ordering::Relaxed) {
            return None;
        }
        self.counters.count_call();
        self.with_uncounted(|sb, func| {
            let r = f(sb, func);
            match sb.take_limit_error() {
                None => Some(r),
                Some(e) => {
                    if !self.failed.swap(true, Ordering::Relaxed) {
                        self.counters.record_failure(format!(
                            "{e} (in `{}`, while rendering)",
                            self.origin.key_path
                        ));
                    }
                    None
                }
            }
        })
        .flatten()
    }

    /// Like [`ThreadFunction::with`] without counting the call as an exact-mode call (bakes).
    fn with_uncounted<R>(&self, f: impl FnOnce(&Sandbox, &Function) -> R) -> Option<R> {
        VMS.with(|vms| {
            let mut vms = vms.borrow_mut();
            if !vms.contains_key(&self.id) {
                // Free the VMs of maps that no longer exist (e.g. after a reload).
                let dead = DEAD.lock().unwrap_or_else(|e| e.into_inner());
                vms.retain(|id, _| !dead.contains(id));
            }
            let entry = vms.entry(self.id).or_insert_with(|| self.instantiate());
            entry.as_ref().map(|(sb, func)| f(sb, func))
        })
    }

    fn instantiate(&self) -> Option<(Sandbox, Function)> {
        let mut opts = SandboxOptions::for_scene(&self.origin.scene);
        opts.time_limit = self.origin.time_limit;
        opts.params = self.origin.params.clone();
        let sandbox = Sandbox::new(opts).ok()?;
        let ret = sandbox.run_file(&self.origin.scene).ok()?;
        let Some(Value::Table(mut root)) = Value::from_lua(ret, "").ok()? else {
            return None;
        };
        for o in &self.origin.overrides {
            super::overrides::apply(&mut root, o, &sandbox).ok()?;
        }
        match super::overrides::get(&Value::Table(root), &self.origin.key_path)? {
            Value::Function(f) => Some((sandbox, f.clone())),
            _ => None,
        }
    }
}

impl Drop for ThreadFunction {
    fn drop(&mut self) {
        DEAD.lock().unwrap_or_else(|e| e.into_inner()).push(self.id);
    }
}

/// A bake gets the time limit once per this many texels (256²): a 256² map that takes 2 s in all
/// meets the default limit, a 1024² one may take 16 times as long.
pub const BAKE_TEXELS: usize = 256 * 256;

/// The time a bake of `texels` texels may take in all: `limit` per [`BAKE_TEXELS`] texels, and
/// at least `limit`.
pub fn bake_budget(limit: Duration, texels: usize) -> Duration {
    limit.mul_f64((texels as f64 / BAKE_TEXELS as f64).max(1.0))
}

/// What building Lua maps needs: the scene's VM (bakes and validation calls go through it),
/// where the scene came from (for exact maps' per-thread VMs), and the bake statistics.
pub struct LuaContext {
    /// The VM that ran the scene.
    pub sandbox: Sandbox,
    /// Scene file, overrides and time limit; `key_path` is empty.
    pub origin: Origin,
    /// What this load shares with the session's other loads (counters, plugin caches).
    pub shared: Shared,
    stats: Mutex<BakeStats>,
    files: Mutex<Vec<PathBuf>>,
    /// Bake big maps coarsely first when their full bake would take longer than this many
    /// seconds ([`LuaContext::bake_grid`]); `lustre watch` only.
    coarse: Option<f64>,
    /// Set when the load is no longer wanted: bakes stop between rows.
    cancel: Option<Arc<std::sync::atomic::AtomicBool>>,
    coarse_bakes: Mutex<Vec<CoarseBake>>,
}

/// A map baked at a lower resolution than the scene asks for (a watch's first look).
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct CoarseBake {
    /// Key path of the function (`materials.paint.reflectance.fn`).
    pub path: String,
    /// Texels per side the scene asks for (of a table: realizations).
    pub resolution: usize,
    /// Texels per side of the coarse bake (of a table: realizations).
    pub coarse: usize,
    /// Seconds the coarse bake took.
    pub seconds: f64,
    /// A Kirchhoff table of fewer realizations of a random surface (on half the incident
    /// nodes per axis), not a map.
    #[serde(default)]
    pub table: bool,
}

impl CoarseBake {
    /// For people: `materials.paint.reflectance.fn 128² (of 1024²)`, or
    /// `materials.steel.microsurface: a table of 1 realization (of 8) on half the incident nodes`.
    pub fn describe(&self) -> String {
        if self.table {
            format!(
                "{}: a table of {} realization (of {}) on half the incident nodes",
                self.path, self.coarse, self.resolution
            )
        } else {
            format!("{} {}² (of {}²)", self.path, self.coarse, self.resolution)
        }
    }
}

/// Bakes of more than this many texels per side may be baked coarsely first.
pub const COARSE_ABOVE: usize = 256;

/// `lustre watch` keeps a coarse bake (instead of baking in full at once) when the full bake is
/// estimated to take longer than this, in seconds (`--coarse-after`).
pub const COARSE_WORTH: f64 = 0.15;

/// The coarse resolution of a `res`² bake: 1/8 per axis, at least 128.
pub fn coarse_resolution(res: usize) -> usize {
    (res / 8).max(128).min(res)
}

/// Time and Lua calls spent baking maps at load.
#[derive(Clone, Copy, Debug, Default)]
pub struct BakeStats {
    /// Seconds spent baking.
    pub seconds: f64,
    /// Lua calls made while baking.
    pub lua_calls: u64,
}

impl LuaContext {
    /// A context over the scene's `sandbox`, in the session that `shared` belongs to.
    pub fn new(sandbox: Sandbox, origin: Origin, shared: Shared) -> LuaContext {
        LuaContext {
            sandbox,
            origin,
            shared,
            stats: Mutex::new(BakeStats::default()),
            files: Mutex::new(Vec::new()),
            coarse: None,
            cancel: None,
            coarse_bakes: Mutex::new(Vec::new()),
        }
    }

    /// The context baking big maps coarsely first when their full bake would take longer than
    /// `coarse` seconds ([`LuaContext::bake_grid`]), and stopping its bakes when `cancel` is set.
    pub fn with_mode(
        mut self,
        coarse: Option<f64>,
        cancel: Option<Arc<std::sync::atomic::AtomicBool>>,
    ) -> LuaContext {
        self.coarse = coarse;
        self.cancel = cancel;
        self
    }

    /// The limit of a coarse context: parts whose full build would take longer than this many
    /// seconds are built coarsely first (`None`: build everything in full).
    pub fn coarse_limit(&self) -> Option<f64> {
        self.coarse
    }

    /// Records a part built coarsely (a Kirchhoff table of fewer realizations): the load is a
    /// first look, and no part built over it is kept.
    pub fn note_coarse(&self, bake: CoarseBake) {
        self.coarse_bakes
            .lock()
            .unwrap_or_else(|e| e.into_inner())
            .push(bake);
    }

    /// The maps this context baked coarsely so far.
    pub fn coarse_bakes(&self) -> Vec<CoarseBake> {
        self.coarse_bakes
            .lock()
            .unwrap_or_else(|e| e.into_inner())
            .clone()
    }

    /// Number of coarse bakes so far (a mark: a part built across a coarse bake is coarse).
    pub fn coarse_count(&self) -> usize {
        self.coarse_bakes
            .lock()
            .unwrap_or_else(|e| e.into_inner())
            .len()
    }

    /// Like [`LuaContext::bake`], on a grid of its own choosing: the asked `res`, or — in a
    /// coarse context, for a map of more than [`COARSE_ABOVE`] texels a side whose full bake
    /// would take longer than the context's limit (estimated from the coarse one) — the
    /// [`coarse_resolution`], recorded in [`LuaContext::coarse_bakes`]. Returns the resolution
    /// and the texels.
    pub fn bake_grid<T: Send>(
        &self,
        f: &Function,
        key_path: &str,
        res: usize,
        eval: impl Fn(&Sandbox, &Function, Vec2) -> anyhow::Result<T> + Sync,
    ) -> anyhow::Result<(usize, Vec<T>)> {
        let Some(worth) = self.coarse.filter(|_| res > COARSE_ABOVE) else {
            return Ok((res, self.bake(f, key_path, res, eval)?));
        };
        let c = coarse_resolution(res);
        let t0 = Instant::now();
        let texels = self.bake(f, key_path, c, &eval)?;
        let seconds = t0.elapsed().as_secs_f64();
        let full = seconds * (res * res) as f64 / (c * c) as f64;
        if full <= worth {
            return Ok((res, self.bake(f, key_path, res, eval)?));
        }
        self.note_coarse(CoarseBake {
            path: key_path.to_string(),
            resolution: res,
            coarse: c,
            seconds,
            table: false,
        });
        Ok((c, texels))
    }

    fn cancelled(&self) -> bool {
        self.cancel
            .as_ref()
            .is_some_and(|c| c.load(Ordering::Relaxed))
    }

    /// The origin of the function at `key_path`.
    pub fn origin_of(&self, key_path: &str) -> Origin {
        Origin {
            key_path: key_path.to_string(),
            ..self.origin.clone()
        }
    }

    /// An exact-mode handle to the function at `key_path`, counted in the session.
    pub fn function(&self, key_path: &str) -> ThreadFunction {
        ThreadFunction::new(self.origin_of(key_path), self.shared.exact.clone())
    }

    /// Records a file a plugin read (texture, height map), for the dependency set.
    pub fn record_file(&self, path: &std::path::Path) {
        self.files
            .lock()
            .unwrap_or_else(|e| e.into_inner())
            .push(path.to_path_buf());
    }

    /// Every file plugins read so far, once each, in first-read order.
    pub fn files(&self) -> Vec<PathBuf> {
        let mut out: Vec<PathBuf> = Vec::new();
        for f in self.reads_since(0) {
            if !out.contains(&f) {
                out.push(f);
            }
        }
        out
    }

    /// Number of file reads recorded so far (a mark for [`LuaContext::reads_since`]).
    pub fn reads(&self) -> usize {
        self.files.lock().unwrap_or_else(|e| e.into_inner()).len()
    }

    /// The files read since the mark `n` (repeats included).
    pub fn reads_since(&self, n: usize) -> Vec<PathBuf> {
        let f = self.files.lock().unwrap_or_else(|e| e.into_inner());
        f.get(n..).map(<[PathBuf]>::to_vec).unwrap_or_default()
    }

    /// Adds one bake's cost.
    pub fn record(&self, seconds: f64, lua_calls: u64) {
        let mut s = self.stats.lock().unwrap_or_else(|e| e.into_inner());
        s.seconds += seconds;
        s.lua_calls += lua_calls;
    }

    /// Evaluates the Lua function `f` (found at `key_path`) at the texel centres of a
    /// `res` × `res` grid, row by row (row 0 at v = 0), in parallel with one VM per worker
    /// thread. Rows a worker cannot compute (its VM failed, or `eval` returned an error) are
    /// redone on the scene's own VM, so errors carry the scene's messages. Records the cost.
    pub fn bake<T: Send>(
        &self,
        f: &Function,
        key_path: &str,
        res: usize,
        eval: impl Fn(&Sandbox, &Function, Vec2) -> anyhow::Result<T> + Sync,
    ) -> anyhow::Result<Vec<T>> {
        use rayon::prelude::*;
        let t0 = Instant::now();
        // One deadline over the whole bake: its total time is bounded by the time limit per
        // BAKE_TEXELS texels (at least the limit), not by the limit per call.
        let end = t0 + bake_budget(self.origin.time_limit, res * res);
        // The file too: a watchdog's message for an uninterruptible call has no other place.
        let file = self
            .origin
            .scene
            .file_name()
            .unwrap_or_default()
            .to_string_lossy();
        let what = format!("the `{key_path}` bake ({file})");
        let uv = |i: usize, y: usize| {
            Vec2::new((i as f32 + 0.5) / res as f32, (y as f32 + 0.5) / res as f32)
        };
        let on_scene_vm =
            |g: &dyn Fn() -> anyhow::Result<()>| self.sandbox.with_deadline(end, &what, g);
        // The first texel on the scene's VM: a broken map fails fast, with its message.
        let first = self
            .sandbox
            .with_deadline(end, &what, || eval(&self.sandbox, f, uv(0, 0)));
        first?;
        let workers = self.function(key_path);
        // After the first row that fails, the others are skipped and that row is redone first:
        // a map that loops forever somewhere must cost the time limit twice, not once per row.
        let first_failed = std::sync::atomic::AtomicUsize::new(usize::MAX);
        let rows: Vec<Option<Vec<T>>> = (0..res)
            .into_par_iter()
            .map(|y| {
                if first_failed.load(Ordering::Relaxed) != usize::MAX || self.cancelled() {
                    return None;
                }
                let row = workers
                    .with_uncounted(|sb, wf| {
                        sb.with_deadline(end, &what, || {
                            (0..res)
                                .map(|x| eval(sb, wf, uv(x, y)))
                                .collect::<anyhow::Result<Vec<T>>>()
                                .ok()
                        })
                    })
                    .flatten();
                if row.is_none() {
                    first_failed.fetch_min(y, Ordering::Relaxed);
                }
                row
            })
            .collect();
        if self.cancelled() {
            return Err(anyhow::anyhow!("{what}: cancelled (a newer change came)"));
        }
        let failed = first_failed.into_inner();
        if failed != usize::MAX {
            on_scene_vm(&|| {
                for x in 0..res {
                    eval(&self.sandbox, f, uv(x, failed))?;
                }
                Ok(())
            })?;
        }
        let mut out = Vec::with_capacity(res * res);
        for (y, row) in rows.into_iter().enumerate() {
            match row {
                Some(r) => out.extend(r),
                None => {
                    let redo = self.sandbox.with_deadline(end, &what, || {
                        (0..res)
                            .map(|x| eval(&self.sandbox, f, uv(x, y)))
                            .collect::<anyhow::Result<Vec<T>>>()
                    });
                    out.extend(redo?);
                }
            }
        }
        self.record(t0.elapsed().as_secs_f64(), (res * res) as u64);
        Ok(out)
    }

    /// The bake cost so far.
    pub fn stats(&self) -> BakeStats {
        *self.stats.lock().unwrap_or_else(|e| e.into_inner())
    }
}
