//! Batch renders: `lustre batch SCRIPT.lua [--shard I/N] [--dry-run]`.
//!
//! A Lua batch script, run once in the scene sandbox, declares jobs (a scene, overrides at any
//! key path, film settings, an output name from a template), contact sheets and reports
//! ([`api`]). Then, in order:
//!
//! 1. the jobs of this shard are chosen ([`shard`]: job `id` goes to shard `id mod N`);
//! 2. jobs whose output is up to date are skipped ([`stamp`]: the description hash, the input
//!    files' and the output's SHA-256 in a sidecar), so a crashed batch resumes;
//! 3. the rest are rendered one after another in a worker process ([`crate::app::worker`]),
//!    each on all its threads, every scene load going through the worker's one session (built
//!    parts shared between jobs by content hash, Kirchhoff tables through their cache); a
//!    failing job is recorded with its error and the others go on — also when its script ran
//!    away inside a call no hook can interrupt: the watchdog ends the worker, the job fails
//!    with the watchdog's message (file, line, limit) and a fresh worker takes the next job;
//! 4. the manifest of the run is written ([`manifest`]), after every job;
//! 5. each contact sheet whose cells are all present (rendered by this run or any other shard)
//!    is composed ([`sheet`]), and once every job is present the reports run ([`report`]).
//!
//! Renders use deterministic per-pixel sample streams, so a job's output is bit-identical
//! whichever shard, machine or thread count renders it. See `docs/batch.md`.

pub mod api;
pub mod atomic;
pub mod compare;
pub mod font;
pub mod job;
pub mod literal;
pub mod manifest;
pub mod report;
pub mod shard;
pub mod sheet;
pub mod stamp;
pub mod template;

use crate::app::pipeline::Request;
use crate::app::protocol::{self, FromWorker, ToWorker};
use crate::app::worker::{Heard, Worker};
use crate::film::output;
use anyhow::{anyhow, Context, Result};
use job::Job;
use serde_json::json;
use shard::Shard;
use std::io::Write;
use std::path::{Path, PathBuf};
use std::sync::mpsc;
use std::time::{Duration, Instant};

/// How to run a batch.
#[derive(Clone, Debug)]
pub struct Options {
    /// The batch script.
    pub script: PathBuf,
    /// Which jobs this run renders.
    pub shard: Shard,
    /// Print the job list (one JSON object a line) instead of rendering.
    pub dry_run: bool,
    /// Render even jobs whose output is up to date.
    pub force: bool,
    /// `--arg key=value` values for the script (`batch.args`).
    pub args: Vec<(String, String)>,
    /// Worker threads (`None`: all cores).
    pub threads: Option<usize>,
    /// Time limit for the batch script and for each scene script.
    pub time_limit: Duration,
    /// No progress lines.
    pub quiet: bool,
}

/// What happened to a job in this run.
#[derive(Clone, Debug, PartialEq)]
pub enum Status {
    /// Not reached yet (only seen in a manifest written while the batch runs).
    Pending,
    /// Rendered by this run.
    Rendered,
    /// Skipped: the output was up to date.
    UpToDate,
    /// Failed, with the error message.
    Failed(String),
}

impl Status {
    fn name(&self) -> &'static str {
        match self {
            Status::Pending => "pending",
            Status::Rendered => "rendered",
            Status::UpToDate => "up_to_date",
            Status::Failed(_) => "failed",
        }
    }
}

/// The result of a run.
#[derive(Clone, Debug, Default)]
pub struct Summary {
    /// Jobs in this shard.
    pub jobs: usize,
    /// Jobs rendered.
    pub rendered: usize,
    /// Jobs skipped as up to date.
    pub up_to_date: usize,
    /// Failed jobs: id, name, error.
    pub failed: Vec<(usize, String, String)>,
    /// The manifest written.
    pub manifest: PathBuf,
}

/// A job of this run and its outcome.
struct Entry<'a> {
    job: &'a Job,
    hash: String,
    status: Status,
    /// What the render measured, as compact JSON (kept as text: a batch holds one per job).
    record: String,
}

impl Entry<'_> {
    fn record(&self) -> serde_json::Value {
        serde_json::from_str(&self.record).unwrap_or(serde_json::Value::Null)
    }
}

/// Runs a batch: declares, then renders (or with `dry_run` lists) this shard's jobs, writes the
/// manifest and composes what can be composed. Failed jobs are in the summary, not an `Err`.
pub fn run(opts: &Options) -> Result<Summary> {
    let t0 = Instant::now();
    let plan = api::declare(&opts.script, &opts.args, opts.time_limit)?;
    let hasher = stamp::Hasher::default();
    let mut entries: Vec<Entry> = plan
        .jobs
        .iter()
        .filter(|j| opts.shard.contains(j.id))
        .map(|job| Entry {
            hash: job.hash(),
            job,
            status: Status::Pending,
            record: "null".into(),
        })
        .collect();
    for e in &mut entries {
        if opts.force {
            continue;
        }
        if let Some(st) = stamp::up_to_date(&e.job.output, &e.hash, &hasher) {
            e.status = Status::UpToDate;
            e.record = st.record.to_string();
        }
    }
    let manifest_path = manifest::path_for(&plan.manifest, opts.shard);
    if opts.dry_run {
        let mut out = std::io::stdout().lock();
        for e in &entries {
            let mut line = e.job.describe();
            line["shard"] = json!(opts.shard.of(e.job.id));
            line["hash"] = json!(e.hash);
            line["up_to_date"] = json!(e.status == Status::UpToDate);
            // A closed pipe (`--dry-run | head -1`) is an error the caller ends quietly on.
            writeln!(out, "{line}")?;
        }
        out.flush()?;
        return Ok(Summary {
            jobs: entries.len(),
            up_to_date: entries
                .iter()
                .filter(|e| e.status == Status::UpToDate)
                .count(),
            manifest: manifest_path,
            ..Summary::default()
        });
    }

    if opts.threads == Some(0) {
        return Err(anyhow!("--threads: expected at least 1"));
    }
    let mut runner = Runner::new(opts.threads);
    let mut cache = CacheTotals::default();
    let say = |line: String| {
        if !opts.quiet {
            eprintln!("lustre batch: {line}");
        }
    };
    let total = entries.len();
    let write_manifest =
        |entries: &[Entry], cache: &CacheTotals, extra: serde_json::Value| -> Result<()> {
            write_manifest_file(&manifest_path, &plan, opts, entries, t0, cache, extra)
        };
    // While jobs run the manifest is rewritten at most about once a second (each rewrite is
    // as long as the batch): resuming relies on the stamps, not on it.
    let mut written = Instant::now() - Duration::from_secs(1);
    for i in 0..entries.len() {
        let e = &entries[i];
        let tag = format!("[{}/{total}] job {} ({})", i + 1, e.job.id, e.job.name);
        if e.status == Status::UpToDate {
            say(format!("{tag}: {} is up to date", e.job.output.display()));
            continue;
        }
        let job = e.job;
        let hash = e.hash.clone();
        let result = runner
            .render(job, opts.time_limit)
            .and_then(|(record, deps)| {
                stamp::write(&job.output, &hash, &deps, record.clone(), &hasher)?;
                Ok(record)
            });
        let e = &mut entries[i];
        match result {
            Ok(record) => {
                cache.add(&record);
                let secs = record["seconds"]["total"].as_f64().unwrap_or(0.0);
                say(format!(
                    "{tag}: rendered {} in {secs:.2} s",
                    job.output.display()
                ));
                e.status = Status::Rendered;
                e.record = record.to_string();
            }
            Err(err) => {
                let msg = crate::app::describe(&err);
                say(format!("{tag}: FAILED: {msg}"));
                e.status = Status::Failed(msg);
            }
        }
        if written.elapsed() >= Duration::from_secs(1) || i + 1 == entries.len() {
            write_manifest(&entries, &cache, json!(null))?;
            written = Instant::now();
        }
    }
    drop(runner);

    // What every job of the whole batch looks like now (other shards' outputs via their stamps).
    let done: Vec<Option<bool>> = plan
        .jobs
        .iter()
        .map(|j| match entries.iter().find(|e| e.job.id == j.id) {
            Some(e) => match e.status {
                Status::Rendered | Status::UpToDate => Some(true),
                Status::Failed(_) => Some(false),
                Status::Pending => None,
            },
            None => stamp::up_to_date(&j.output, &j.hash(), &hasher).map(|_| true),
        })
        .collect();
    let mut sheets_json = Vec::new();
    for s in &plan.sheets {
        let r = compose_sheet(s, &plan.jobs, &done, &hasher)
            .with_context(|| format!("{}: the sheet {}", s.declared_at, s.output.display()))?;
        say(format!(
            "sheet {}: {}",
            s.output.display(),
            r["status"].as_str().unwrap_or("")
        ));
        sheets_json.push(r);
    }
    let mut reports_json = Vec::new();
    let all_done = done.iter().all(|d| *d == Some(true));
    if !plan.reports.is_empty() {
        api::install_compare(
            plan.sandbox.lua(),
            plan.jobs.iter().map(|j| j.output.clone()).collect(),
        )
        .map_err(|e| anyhow!("cannot set up batch.compare: {e}"))?;
    }
    for r in &plan.reports {
        if !all_done {
            let waiting = done.iter().filter(|d| **d != Some(true)).count();
            reports_json.push(json!({"output": r.output.display().to_string(),
                "status": "waiting", "missing_jobs": waiting}));
            continue;
        }
        let results = results_json(&plan.jobs, &entries, &hasher);
        let (csv, rows) = report::run(&plan.sandbox, r, &results)?;
        atomic::write(&r.output, csv.as_bytes())?;
        let mut out = std::io::stdout().lock();
        writeln!(out, "{}:\n{csv}", r.output.display())?;
        out.flush()?;
        reports_json.push(json!({"output": r.output.display().to_string(),
            "status": "written", "rows": rows}));
    }
    write_manifest(
        &entries,
        &cache,
        json!({"sheets": sheets_json, "reports": reports_json}),
    )?;

    let summary = Summary {
        jobs: total,
        rendered: entries
            .iter()
            .filter(|e| e.status == Status::Rendered)
            .count(),
        up_to_date: entries
            .iter()
            .filter(|e| e.status == Status::UpToDate)
            .count(),
        failed: entries
            .iter()
            .filter_map(|e| match &e.status {
                Status::Failed(m) => Some((e.job.id, e.job.name.clone(), m.clone())),
                _ => None,
            })
            .collect(),
        manifest: manifest_path,
    };
    let c = &cache;
    say(format!(
        "{} jobs{}: {} rendered, {} up to date, {} failed in {:.2} s; Kirchhoff tables: {} computed, \
         {} from the cache ({} from memory); manifest {}",
        summary.jobs,
        if opts.shard.is_all() { String::new() } else { format!(" (shard {})", opts.shard) },
        summary.rendered,
        summary.up_to_date,
        summary.failed.len(),
        t0.elapsed().as_secs_f64(),
        c.misses,
        c.hits,
        c.memory_hits,
        summary.manifest.display()
    ));
    Ok(summary)
}

/// Kirchhoff table counts summed over the jobs this run rendered (from their records).
#[derive(Clone, Copy, Debug, Default)]
struct CacheTotals {
    hits: u64,
    misses: u64,
    memory_hits: u64,
    seconds: f64,
}

impl CacheTotals {
    fn add(&mut self, record: &serde_json::Value) {
        let n = |k: &str| record["cache"][k].as_u64().unwrap_or(0);
        self.hits += n("hits");
        self.misses += n("misses");
        self.memory_hits += n("memory_hits");
        self.seconds += record["seconds"]["tabulate"].as_f64().unwrap_or(0.0);
    }
}

/// Runs jobs in a worker process, one at a time, starting a fresh worker after one died.
struct Runner {
    threads: Option<usize>,
    worker: Option<Worker>,
    serial: u64,
    next_id: u64,
    tx: mpsc::Sender<(u64, Heard)>,
    rx: mpsc::Receiver<(u64, Heard)>,
}

impl Runner {
    fn new(threads: Option<usize>) -> Runner {
        let (tx, rx) = mpsc::channel();
        Runner {
            threads,
            worker: None,
            serial: 0,
            next_id: 0,
            tx,
            rx,
        }
    }

    /// Loads, renders and writes one job; what it measured and the files it read.
    fn render(
        &mut self,
        job: &Job,
        time_limit: Duration,
    ) -> Result<(serde_json::Value, Vec<PathBuf>)> {
        let request = Request {
            seed: job.seed,
            spp: job.spp,
            ..Request::new(&job.scene, job.overrides()?)
                .with_time_limit(time_limit.as_secs_f64())
                .with_params(job.scene_params())
        };
        if self.worker.is_none() {
            self.serial += 1;
            let tx = self.tx.clone();
            self.worker = Some(Worker::start(self.threads, self.serial, move |s, h| {
                let _ = tx.send((s, h));
            })?);
        }
        self.next_id += 1;
        let id = self.next_id;
        let worker = self.worker.as_mut().expect("started above");
        worker.send(&ToWorker::Run(protocol::Job {
            id,
            request,
            output: Some(job.output.clone()),
            images: false,
        }));
        loop {
            let (serial, heard) = self
                .rx
                .recv()
                .map_err(|_| anyhow!("the worker process is gone"))?;
            if serial != self.serial {
                continue;
            }
            match heard {
                Heard::Message(msg, _) if msg.id() == id => match msg {
                    FromWorker::Done {
                        record,
                        dependencies,
                        ..
                    } => return Ok((record, dependencies)),
                    FromWorker::Error { message, .. } => return Err(anyhow!(message)),
                    FromWorker::Cancelled { .. } => return Err(anyhow!("cancelled")),
                    FromWorker::Loaded { .. } | FromWorker::Pass { .. } => {}
                },
                Heard::Message(..) => {}
                Heard::Died(why) => {
                    self.worker = None;
                    return Err(anyhow!(why));
                }
            }
        }
    }
}

/// Composes a sheet if all its cells are present; its status and layout as JSON.
fn compose_sheet(
    s: &sheet::Sheet,
    jobs: &[Job],
    done: &[Option<bool>],
    hasher: &stamp::Hasher,
) -> Result<serde_json::Value> {
    let out = s.output.display().to_string();
    let missing: Vec<usize> = s
        .jobs
        .iter()
        .copied()
        .filter(|&i| done[i].is_none())
        .collect();
    if !missing.is_empty() {
        return Ok(json!({"output": out, "status": "waiting", "missing_jobs": missing}));
    }
    let complete = s.jobs.iter().all(|&i| done[i] == Some(true));
    let hash = sheet_hash(s, jobs);
    let inputs: Vec<PathBuf> = s.jobs.iter().map(|&i| jobs[i].output.clone()).collect();
    if complete && stamp::up_to_date(&s.output, &hash, hasher).is_some() {
        return Ok(json!({"output": out, "status": "up_to_date", "jobs": s.jobs}));
    }
    let images = s
        .jobs
        .iter()
        .map(|&i| match done[i] {
            Some(true) => output::read(&jobs[i].output).map(Some),
            _ => Ok(None),
        })
        .collect::<Result<Vec<_>>>()?;
    let (img, cells) = sheet::compose(s, &images);
    atomic::write(&s.output, &output::png_bytes(&img)?)?;
    if complete {
        stamp::write(&s.output, &hash, &inputs, json!({}), hasher)?;
    } else {
        let _ = std::fs::remove_file(stamp::sidecar(&s.output));
    }
    Ok(json!({
        "output": out,
        "status": if complete { "composed" } else { "composed_with_failures" },
        "jobs": s.jobs,
        "width": img.width,
        "height": img.height,
        "cells": cells.iter().zip(&s.labels).map(|(c, label)| json!({"job": c.job, "x": c.x,
            "y": c.y, "w": c.w, "h": c.h, "label_y": c.label_y, "label": label})).collect::<Vec<_>>(),
    }))
}

/// What determines a sheet's pixels besides its cells' images.
fn sheet_hash(s: &sheet::Sheet, jobs: &[Job]) -> String {
    use sha2::{Digest, Sha256};
    let desc = json!({
        "lustre": env!("CARGO_PKG_VERSION"),
        "outputs": s.jobs.iter().map(|&i| jobs[i].output.display().to_string()).collect::<Vec<_>>(),
        "columns": s.columns,
        "width": s.cell_width,
        "title": s.title,
        "labels": s.labels,
    });
    job::hex(&Sha256::digest(desc.to_string().as_bytes()))
}

/// The results a report's `rows` function receives: one table per job, in id order.
fn results_json(jobs: &[Job], entries: &[Entry], hasher: &stamp::Hasher) -> serde_json::Value {
    let list = jobs
        .iter()
        .map(|j| {
            let (status, record) = match entries.iter().find(|e| e.job.id == j.id) {
                Some(e) => (e.status.name(), e.record()),
                None => (
                    "up_to_date",
                    stamp::up_to_date(&j.output, &j.hash(), hasher)
                        .map(|s| s.record)
                        .unwrap_or_default(),
                ),
            };
            let mut r = j.describe();
            r["status"] = json!(status);
            if let serde_json::Value::Object(m) = record {
                for (k, v) in m {
                    r[k.as_str()] = v;
                }
            }
            r
        })
        .collect();
    serde_json::Value::Array(list)
}

fn write_manifest_file(
    path: &Path,
    plan: &api::Plan,
    opts: &Options,
    entries: &[Entry],
    t0: Instant,
    c: &CacheTotals,
    extra: serde_json::Value,
) -> Result<()> {
    let count = |s: &str| entries.iter().filter(|e| e.status.name() == s).count();
    let mut m = json!({
        "lustre": env!("CARGO_PKG_VERSION"),
        "script": plan.script.display().to_string(),
        "args": serde_json::Value::Object(plan.args.iter().map(|(k, v)| (k.clone(), json!(v))).collect()),
        "shard": {"index": opts.shard.index, "count": opts.shard.count},
        "seconds": t0.elapsed().as_secs_f64(),
        "summary": {
            "jobs": entries.len(),
            "rendered": count("rendered"),
            "up_to_date": count("up_to_date"),
            "failed": count("failed"),
            "pending": count("pending"),
        },
        "cache": {
            "hits": c.hits,
            "misses": c.misses,
            "memory_hits": c.memory_hits,
            "tabulate_seconds": c.seconds,
        },
    });
    if let serde_json::Value::Object(x) = extra {
        for (k, v) in x {
            m[k.as_str()] = v;
        }
    }
    let jobs = entries.iter().map(|e| {
        let mut j = e.job.describe();
        j["declared_at"] = json!(e.job.declared_at);
        j["hash"] = json!(e.hash);
        j["status"] = json!(e.status.name());
        j["error"] = match &e.status {
            Status::Failed(m) => json!(m),
            _ => json!(null),
        };
        j["record"] = e.record();
        j
    });
    manifest::write_streamed(path, &m, jobs)
}

/// Parses `--arg KEY=VALUE`.
pub fn parse_arg(s: &str) -> Result<(String, String)> {
    let (k, v) = s
        .split_once('=')
        .ok_or_else(|| anyhow!("--arg {s}: expected KEY=VALUE"))?;
    let k = k.trim();
    if k.is_empty() || !k.chars().all(|c| c.is_alphanumeric() || c == '_') {
        return Err(anyhow!(
            "--arg {s}: the key must be a name (letters, digits, _)"
        ));
    }
    Ok((k.to_string(), v.to_string()))
}

/// Reads the manifest at `path` (for tests and tools).
pub fn read_manifest(path: &Path) -> Result<serde_json::Value> {
    let text = std::fs::read_to_string(path)
        .with_context(|| format!("{}: cannot read the manifest", path.display()))?;
    serde_json::from_str(&text).with_context(|| format!("{}: not JSON", path.display()))
}
