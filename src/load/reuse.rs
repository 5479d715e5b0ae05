//! Incremental rebuilds: built parts of a scene (meshes with their BVHs, baked frame maps,
//! materials with their tables and color maps, the top-level BVH) kept by content hash between
//! loads, so a reload rebuilds only what changed — and says what that was.
//!
//! A part is looked up by the digest of its scene value ([`super::digest`]) and by the files it
//! read while it was built (an image, an OBJ): a file counts as unchanged when its size and
//! modification time match, or else when its contents still hash the same. Parts used by the
//! last two successful loads are kept, so undoing an edit finds the part from before it.
//! A part built over a coarse bake (`lustre watch`'s first look at a big Lua map) is never
//! kept, and a load that baked coarsely does not count as a load here.

use super::digest::{self, Digest};
use crate::params::lua_fn::LuaContext;
use crate::params::Shared;
use anyhow::Result;
use serde::Serialize;
use std::any::Any;
use std::collections::{BTreeMap, HashMap};
use std::path::{Path, PathBuf};
use std::sync::Mutex;
use std::time::{Instant, SystemTime};

/// One part that a load built (rather than reused).
#[derive(Clone, Debug, Serialize)]
pub struct Part {
    /// What it is: `"mesh"`, `"map"`, `"material"` or `"bvh"`.
    pub kind: &'static str,
    /// Where it is in the scene (`materials.silk`, `shapes[2].frame_map`, …).
    pub path: String,
    /// Seconds the build took.
    pub seconds: f64,
}

/// What a load built and what it took from earlier loads.
#[derive(Clone, Debug, Default, Serialize)]
pub struct RebuildReport {
    /// Parts built by this load, in build order.
    pub rebuilt: Vec<Part>,
    /// Parts reused from an earlier load, counted by kind.
    pub reused: BTreeMap<&'static str, u32>,
}

impl RebuildReport {
    /// Number of parts of `kind` this load built.
    pub fn built(&self, kind: &str) -> usize {
        self.rebuilt.iter().filter(|p| p.kind == kind).count()
    }

    /// One line for people: `rebuilt: map shapes[1].frame_map 41 ms; reused: 2 materials, 1 mesh`.
    pub fn line(&self) -> String {
        let built = if self.rebuilt.is_empty() {
            "nothing".to_string()
        } else {
            self.rebuilt
                .iter()
                .map(|p| format!("{} {} {:.1} ms", p.kind, p.path, p.seconds * 1e3))
                .collect::<Vec<_>>()
                .join(", ")
        };
        let reused: Vec<String> = self
            .reused
            .iter()
            .map(|(k, n)| match (*k, *n) {
                (k, 1) => format!("1 {k}"),
                ("mesh", n) => format!("{n} meshes"),
                (k, n) => format!("{n} {k}s"),
            })
            .collect();
        let reused = if reused.is_empty() {
            "nothing".to_string()
        } else {
            reused.join(", ")
        };
        format!("rebuilt: {built}; reused: {reused}")
    }
}

#[derive(Clone)]
struct FileStamp {
    path: PathBuf,
    len: u64,
    modified: Option<SystemTime>,
    digest: Digest,
}

impl FileStamp {
    fn of(path: &Path) -> Option<FileStamp> {
        let meta = std::fs::metadata(path).ok()?;
        let bytes = std::fs::read(path).ok()?;
        Some(FileStamp {
            path: path.to_path_buf(),
            len: meta.len(),
            modified: meta.modified().ok(),
            digest: digest::of_bytes("file", &bytes),
        })
    }

    fn unchanged(&self) -> bool {
        let Ok(meta) = std::fs::metadata(&self.path) else {
            return false;
        };
        if meta.len() == self.len && meta.modified().ok() == self.modified {
            return true;
        }
        meta.len() == self.len
            && std::fs::read(&self.path).is_ok_and(|b| digest::of_bytes("file", &b) == self.digest)
    }
}

struct Stored {
    value: Box<dyn Any + Send + Sync>,
    files: Vec<FileStamp>,
    used: u64,
}

#[derive(Default)]
struct Store {
    generation: u64,
    parts: HashMap<Digest, Stored>,
}

/// Built parts kept between loads of a scene (by `lustre watch`; one per session), and the
/// session state plugins share between loads (exact-call counters, the table cache).
#[derive(Default)]
pub struct Reuse {
    store: Mutex<Store>,
    shared: Shared,
}

impl Reuse {
    /// An empty store.
    pub fn new() -> Reuse {
        Reuse::default()
    }

    /// The session state every load of this store is handed.
    pub fn shared(&self) -> &Shared {
        &self.shared
    }

    fn lock(&self) -> std::sync::MutexGuard<'_, Store> {
        self.store.lock().unwrap_or_else(|e| e.into_inner())
    }

    /// Ends a successful load: parts that neither it nor the load before it used are dropped
    /// (a failed load changes nothing, so a broken save loses no part).
    pub(crate) fn commit(&self) {
        let mut s = self.lock();
        s.generation += 1;
        let keep = s.generation.saturating_sub(2);
        s.parts.retain(|_, p| p.used >= keep);
    }

    /// Number of parts held.
    pub fn len(&self) -> usize {
        self.lock().parts.len()
    }

    /// Whether no part is held.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// The part of `kind` with digest `key` from an earlier load, or `build()` (recorded in
    /// `report`). `key = None` means the part cannot be hashed: it is always built. Files the
    /// build reads through `lua` (recorded there) become part of the key.
    pub(crate) fn part<T: Clone + Send + Sync + 'static>(
        &self,
        kind: &'static str,
        key: Option<Digest>,
        path: &str,
        lua: Option<&LuaContext>,
        report: &mut RebuildReport,
        build: impl FnOnce() -> Result<T>,
    ) -> Result<T> {
        let key = key.map(|k| digest::combine(kind, &[k]));
        if let Some(k) = key {
            let mut s = self.lock();
            let generation = s.generation;
            if let Some(p) = s.parts.get_mut(&k) {
                if p.files.iter().all(FileStamp::unchanged) {
                    if let Some(v) = p.value.downcast_ref::<T>() {
                        p.used = generation;
                        if let Some(lua) = lua {
                            for f in &p.files {
                                lua.record_file(&f.path);
                            }
                        }
                        *report.reused.entry(kind).or_default() += 1;
                        return Ok(v.clone());
                    }
                }
            }
        }
        let before = lua.map(|l| l.reads()).unwrap_or(0);
        let coarse0 = lua.map(|l| l.coarse_count()).unwrap_or(0);
        let t0 = Instant::now();
        let value = build()?;
        // A part built over a coarse bake (a watch's first look) is not the part the scene
        // asks for: it is never kept, so the full load after it builds the real one.
        let key = key.filter(|_| lua.map(|l| l.coarse_count()).unwrap_or(0) == coarse0);
        report.rebuilt.push(Part {
            kind,
            path: path.to_string(),
            seconds: t0.elapsed().as_secs_f64(),
        });
        if let Some(k) = key {
            let mut read = lua.map(|l| l.reads_since(before)).unwrap_or_default();
            read.sort();
            read.dedup();
            let files: Option<Vec<FileStamp>> = read.iter().map(|f| FileStamp::of(f)).collect();
            if let Some(files) = files {
                let mut s = self.lock();
                let used = s.generation;
                s.parts.insert(
                    k,
                    Stored {
                        value: Box::new(value.clone()),
                        files,
                        used,
                    },
                );
            }
        }
        Ok(value)
    }
}
