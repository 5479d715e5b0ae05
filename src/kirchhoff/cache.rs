//! The on-disk table cache: tables are content-addressed by a SHA-256 of everything they depend
//! on (sampled heights, wavelengths, Fresnel, method, layout, sampling, format version), so a second
//! render of the same scene tabulates nothing. A random surface's further realizations are
//! deterministic in its first one's parameters: the key holds realization 0's heights and the
//! count, and the others are generated only on a miss. Entries are written atomically (temporary file +
//! rename) and carry their key and a checksum of the payload; an entry that does not verify
//! (corrupt, truncated, from another version) is reported, rebuilt and rewritten.
//!
//! Location: `$LUSTRE_CACHE`, else `$XDG_CACHE_HOME/lustre`, else `~/.cache/lustre`, else
//! `.lustre-cache` in the current folder. `LUSTRE_CACHE=off` disables it.

use super::fresnel::Fresnel;
use super::incident::{IncidentGrid, Symmetry};
use super::table::Table;
use crate::math::grid2d::Axis;
use sha2::{Digest, Sha256};
use std::path::PathBuf;
use std::sync::{Arc, Mutex};

/// Bumped whenever the table format or the tabulation changes meaning.
pub const VERSION: u32 = 3;
const MAGIC: &[u8; 8] = b"LUSTRETB";

/// Cache and tabulation counters of one [`TableCache`].
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct TableStats {
    /// Tables found in the cache.
    pub hits: u64,
    /// Tables computed (not found, or invalid).
    pub misses: u64,
    /// Entries found but rejected (corrupt or stale) and rebuilt.
    pub rejected: u64,
    /// Hits served from memory (included in `hits`).
    pub memory_hits: u64,
    /// Seconds spent tabulating (misses only).
    pub seconds: f64,
}

impl TableStats {
    /// What happened between `before` and `self` (both from one cache).
    pub fn since(&self, before: &TableStats) -> TableStats {
        TableStats {
            hits: self.hits - before.hits,
            misses: self.misses - before.misses,
            rejected: self.rejected - before.rejected,
            memory_hits: self.memory_hits - before.memory_hits,
            seconds: self.seconds - before.seconds,
        }
    }
}

/// A cache key under construction.
pub struct Key(Sha256);

impl Default for Key {
    fn default() -> Self {
        Self::new()
    }
}

impl Key {
    /// An empty key (already holding the format version).
    pub fn new() -> Key {
        let mut h = Sha256::new();
        h.update(MAGIC);
        h.update(VERSION.to_le_bytes());
        Key(h)
    }

    /// Adds a labelled string.
    pub fn text(mut self, label: &str, s: &str) -> Key {
        self.0.update((label.len() as u64).to_le_bytes());
        self.0.update(label.as_bytes());
        self.0.update((s.len() as u64).to_le_bytes());
        self.0.update(s.as_bytes());
        self
    }

    /// Adds labelled numbers (exact bit patterns).
    pub fn numbers(mut self, label: &str, xs: &[f64]) -> Key {
        self = self.text(label, "");
        self.0.update((xs.len() as u64).to_le_bytes());
        for x in xs {
            self.0.update(x.to_bits().to_le_bytes());
        }
        self
    }

    /// The hex digest.
    pub fn finish(self) -> String {
        self.0
            .finalize()
            .iter()
            .map(|b| format!("{b:02x}"))
            .collect()
    }
}

/// The cache folder, or `None` when disabled.
pub fn dir() -> Option<PathBuf> {
    if let Some(d) = std::env::var_os("LUSTRE_CACHE") {
        if d == "off" {
            return None;
        }
        return Some(PathBuf::from(d));
    }
    if let Some(d) = std::env::var_os("XDG_CACHE_HOME") {
        return Some(PathBuf::from(d).join("lustre"));
    }
    if let Some(h) = std::env::var_os("HOME") {
        return Some(PathBuf::from(h).join(".cache").join("lustre"));
    }
    Some(PathBuf::from(".lustre-cache"))
}

/// Little-endian readers over a payload, each failing with "truncated".
struct Reader<'a>(&'a [u8]);

impl Reader<'_> {
    fn take(&mut self, n: usize) -> Result<&[u8], String> {
        if self.0.len() < n {
            return Err("truncated".into());
        }
        let (a, b) = self.0.split_at(n);
        self.0 = b;
        Ok(a)
    }
    fn u32(&mut self) -> Result<u32, String> {
        Ok(u32::from_le_bytes(self.take(4)?.try_into().expect("4")))
    }
    fn f64(&mut self) -> Result<f64, String> {
        Ok(f64::from_le_bytes(self.take(8)?.try_into().expect("8")))
    }
    fn f32s(&mut self, n: usize) -> Result<Vec<f32>, String> {
        let b = self.take(n.checked_mul(4).ok_or("wrong table size")?)?;
        Ok(b.chunks_exact(4)
            .map(|c| f32::from_le_bytes(c.try_into().expect("4")))
            .collect())
    }
    fn u32s(&mut self, n: usize) -> Result<Vec<u32>, String> {
        let b = self.take(n.checked_mul(4).ok_or("wrong table size")?)?;
        Ok(b.chunks_exact(4)
            .map(|c| u32::from_le_bytes(c.try_into().expect("4")))
            .collect())
    }
}

/// The stored form of a Fresnel model: kind and two numbers.
fn fresnel_words(f: Option<Fresnel>) -> (u32, f64, f64) {
    match f {
        None => (0, 0.0, 0.0),
        Some(Fresnel::Conductor) => (1, 0.0, 0.0),
        Some(Fresnel::Complex(c)) => (2, c.re, c.im),
        Some(Fresnel::Kajiya(e)) => (3, e, 0.0),
    }
}

/// The entry's bytes: header, then the payload as the table holds it in memory (layout, axes,
/// per-slice scales, shared-exponent node values), then a SHA-256 of the payload.
fn encode(key: &str, t: &Table) -> Vec<u8> {
    let (values, scale) = t.parts();
    let mut payload = Vec::with_capacity(values.len() * 4 + scale.len() * 4 + 1024);
    payload.extend_from_slice(key.as_bytes());
    let g = t.incident;
    let (kind, a, b) = fresnel_words(t.fresnel);
    for w in [
        g.n_theta as u32,
        g.n_phi as u32,
        g.symmetry.mirror_x as u32 | (g.symmetry.mirror_y as u32) << 1,
        t.axes[0].len() as u32,
        t.axes[1].len() as u32,
        kind,
        t.clamped as u32,
    ] {
        payload.extend_from_slice(&w.to_le_bytes());
    }
    payload.extend_from_slice(&a.to_le_bytes());
    payload.extend_from_slice(&b.to_le_bytes());
    for axis in &t.axes {
        for x in axis.nodes() {
            payload.extend_from_slice(&x.to_le_bytes());
        }
    }
    for x in scale {
        payload.extend_from_slice(&x.to_le_bytes());
    }
    for v in values {
        payload.extend_from_slice(&v.to_le_bytes());
    }
    let sum = Sha256::digest(&payload);
    let mut out = Vec::with_capacity(payload.len() + 52);
    out.extend_from_slice(MAGIC);
    out.extend_from_slice(&VERSION.to_le_bytes());
    out.extend_from_slice(&(payload.len() as u64).to_le_bytes());
    out.extend_from_slice(&payload);
    out.extend_from_slice(&sum);
    out
}

/// Decodes an entry; `Err` names what is wrong with it.
fn decode(key: &str, bytes: &[u8]) -> Result<Table, String> {
    let head = 8 + 4 + 8;
    if bytes.len() < head + 32 || &bytes[..8] != MAGIC {
        return Err("not a Lustre table".into());
    }
    let version = u32::from_le_bytes(bytes[8..12].try_into().expect("4 bytes"));
    if version != VERSION {
        return Err(format!("format version {version}, expected {VERSION}"));
    }
    let len = u64::from_le_bytes(bytes[12..20].try_into().expect("8 bytes")) as usize;
    if bytes.len() != head + len + 32 {
        return Err("truncated".into());
    }
    let payload = &bytes[head..head + len];
    if Sha256::digest(payload).as_slice() != &bytes[head + len..] {
        return Err("checksum mismatch".into());
    }
    if len < key.len() || &payload[..key.len()] != key.as_bytes() {
        return Err("stale (different key)".into());
    }
    let mut r = Reader(&payload[key.len()..]);
    let (nt, np, sym) = (r.u32()? as usize, r.u32()? as usize, r.u32()?);
    let (nx, ny) = (r.u32()? as usize, r.u32()? as usize);
    let (kind, clamped) = (r.u32()?, r.u32()? as usize);
    let (a, b) = (r.f64()?, r.f64()?);
    let fresnel = match kind {
        0 => None,
        1 => Some(Fresnel::Conductor),
        2 => Some(Fresnel::Complex(num_complex::Complex64::new(a, b))),
        3 => Some(Fresnel::Kajiya(a)),
        _ => return Err("unknown Fresnel model".into()),
    };
    let symmetry = Symmetry {
        mirror_x: sym & 1 != 0,
        mirror_y: sym & 2 != 0,
    };
    if !(2..=90).contains(&nt)
        || !(4..=360).contains(&np)
        || !(2..=4096).contains(&nx)
        || !(2..=4096).contains(&ny)
    {
        return Err("wrong table size".into());
    }
    let incident = IncidentGrid::new(nt, np, symmetry);
    if incident
        != (IncidentGrid {
            n_theta: nt,
            n_phi: np,
            symmetry,
        })
    {
        return Err("wrong table size".into());
    }
    let axis = |v: Vec<f32>| Axis::new(v).ok_or_else(|| "invalid axis".to_string());
    let axes = [axis(r.f32s(nx)?)?, axis(r.f32s(ny)?)?];
    let count = incident.count();
    let scale = r.f32s(count)?;
    let values = r.u32s(count * nx * ny)?;
    if !r.0.is_empty() || scale.iter().any(|s| !(s.is_finite() && *s > 0.0)) {
        return Err("wrong table size".into());
    }
    Ok(Table::from_parts(
        incident, axes, fresnel, values, scale, clamped,
    ))
}

/// How many tables a session keeps in memory by default.
const MEMORY_TABLES: usize = 8;

/// A session's table cache: the most recent tables in memory (so a reload in `lustre watch` or a
/// second material with the same key costs nothing), the rest on disk, with counters. One lives in
/// each session's shared state (`params::Shared::resource`), none in a static.
pub struct TableCache {
    dir: Option<PathBuf>,
    capacity: usize,
    /// Most recently used last.
    memory: Mutex<Vec<(String, Arc<Table>)>>,
    stats: Mutex<TableStats>,
}

impl Default for TableCache {
    /// The cache in [`dir`], keeping the last 8 tables in memory.
    fn default() -> Self {
        TableCache::in_dir(dir(), MEMORY_TABLES)
    }
}

impl TableCache {
    /// A cache in `dir` (`None`: no disk cache) keeping `memory_tables` tables in memory.
    pub fn in_dir(dir: Option<PathBuf>, memory_tables: usize) -> TableCache {
        TableCache {
            dir,
            capacity: memory_tables,
            memory: Mutex::new(Vec::new()),
            stats: Mutex::new(TableStats::default()),
        }
    }

    /// Whether the table for `key` is in memory or (as a file) in the disk cache, without
    /// reading it.
    pub fn has(&self, key: &str) -> bool {
        let m = self.memory.lock().unwrap_or_else(|e| e.into_inner());
        m.iter().any(|(k, _)| k == key)
            || self
                .dir
                .as_ref()
                .is_some_and(|d| d.join(format!("{key}.ltab")).is_file())
    }

    /// The counters so far.
    pub fn stats(&self) -> TableStats {
        *self.stats.lock().unwrap_or_else(|e| e.into_inner())
    }

    fn update(&self, f: impl FnOnce(&mut TableStats)) {
        f(&mut self.stats.lock().unwrap_or_else(|e| e.into_inner()));
    }

    /// The table for `key`: from memory, else from the disk cache when a valid entry exists,
    /// else from `build` (timed and stored in both). Problems with the cache folder never fail a
    /// render; they are reported.
    pub fn get_or_build(&self, key: &str, build: impl FnOnce() -> Table) -> Arc<Table> {
        match self.get_or_try_build(key, || Ok::<_, std::convert::Infallible>(build())) {
            Ok(t) => t,
            Err(never) => match never {},
        }
    }

    /// [`TableCache::get_or_build`] with a build that can fail (its error is returned, nothing
    /// is cached).
    pub fn get_or_try_build<E>(
        &self,
        key: &str,
        build: impl FnOnce() -> Result<Table, E>,
    ) -> Result<Arc<Table>, E> {
        {
            let mut m = self.memory.lock().unwrap_or_else(|e| e.into_inner());
            if let Some(i) = m.iter().position(|(k, _)| k == key) {
                let entry = m.remove(i);
                let t = entry.1.clone();
                m.push(entry);
                self.update(|s| {
                    s.hits += 1;
                    s.memory_hits += 1;
                });
                return Ok(t);
            }
        }
        let t = Arc::new(self.disk_or_build(key, build)?);
        if self.capacity > 0 {
            let mut m = self.memory.lock().unwrap_or_else(|e| e.into_inner());
            m.push((key.to_string(), t.clone()));
            if m.len() > self.capacity {
                m.remove(0);
            }
        }
        Ok(t)
    }

    fn disk_or_build<E>(
        &self,
        key: &str,
        build: impl FnOnce() -> Result<Table, E>,
    ) -> Result<Table, E> {
        let path = self.dir.as_ref().map(|d| d.join(format!("{key}.ltab")));
        if let Some(p) = &path {
            if let Ok(bytes) = std::fs::read(p) {
                match decode(key, &bytes) {
                    Ok(t) => {
                        self.update(|s| s.hits += 1);
                        return Ok(t);
                    }
                    Err(why) => {
                        eprintln!(
                            "lustre: cache entry {} is invalid ({why}); tabulating again",
                            p.display()
                        );
                        self.update(|s| s.rejected += 1);
                    }
                }
            }
        }
        let t0 = std::time::Instant::now();
        let table = build()?;
        let secs = t0.elapsed().as_secs_f64();
        self.update(|s| {
            s.misses += 1;
            s.seconds += secs;
        });
        if let Some(p) = path {
            if let Err(e) = write_entry(&p, key, &table) {
                eprintln!("lustre: cannot write the table cache {}: {e}", p.display());
            }
        }
        Ok(table)
    }
}

/// Writes an entry atomically (temporary file, then rename).
fn write_entry(p: &std::path::Path, key: &str, table: &Table) -> std::io::Result<()> {
    if let Some(d) = p.parent() {
        std::fs::create_dir_all(d)?;
    }
    let tmp = p.with_extension(format!("tmp{}", std::process::id()));
    std::fs::write(&tmp, encode(key, table))?;
    std::fs::rename(&tmp, p)
}
