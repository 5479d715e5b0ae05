//! Batch renders: `lustre batch SCRIPT.lua [--shard I/N] [--dry-run]`.
//!
//! A Lua batch script, run once in the scene sandbox, declares jobs (a scene, overrides at any
//! key path, film settings, an output name from a template), contact sheets and reports
//! ([`api`]). Then, in order:
//!
//! 1. the jobs of this shard are chosen ([`shard`]: job `id` goes to shard `id mod N`);
//! 2. jobs whose output is up to date are skipped ([`stamp`]: the description hash, the input
//!    files' and the output's SHA-256 in a sidecar), so a crashed batch resumes;
//! 3. the rest are rendered one after another, each on all worker threads, every scene load
//!    going through [`loader::Loader::load`] (built parts shared between jobs by content hash,
//!    Kirchhoff tables through their cache); a failing job is recorded with its error and the
//!    others go on;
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
pub mod loader;
pub mod manifest;
pub mod report;
pub mod shard;
pub mod sheet;
pub mod stamp;
pub mod template;

use crate::film::output;
use crate::kirchhoff::cache;
use crate::render::{render, RenderOptions};
use anyhow::{anyhow, Context, Result};
use job::Job;
use serde_json::json;
use shard::Shard;
use std::path::{Path, PathBuf};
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
    record: serde_json::Value,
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
            record: serde_json::Value::Null,
        })
        .collect();
    for e in &mut entries {
        if opts.force {
            continue;
        }
        if let Some(st) = stamp::up_to_date(&e.job.output, &e.hash, &hasher) {
            e.status = Status::UpToDate;
            e.record = st.record;
        }
    }
    let manifest_path = manifest::path_for(&plan.manifest, opts.shard);
    if opts.dry_run {
        for e in &entries {
            let mut line = e.job.describe();
            line["shard"] = json!(opts.shard.of(e.job.id));
            line["hash"] = json!(e.hash);
            line["up_to_date"] = json!(e.status == Status::UpToDate);
            println!("{line}");
        }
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

    let mut pool = rayon::ThreadPoolBuilder::new();
    if let Some(n) = opts.threads {
        if n == 0 {
            return Err(anyhow!("--threads: expected at least 1"));
        }
        pool = pool.num_threads(n);
    }
    let pool = pool.build().context("cannot start worker threads")?;
    let cache0 = cache::stats();
    let mut loader = loader::Loader::new(opts.time_limit);
    let say = |line: String| {
        if !opts.quiet {
            eprintln!("lustre batch: {line}");
        }
    };
    let total = entries.len();
    let write_manifest = |entries: &[Entry], extra: serde_json::Value| -> Result<()> {
        let m = manifest_json(&plan, opts, entries, t0, cache0, extra);
        manifest::write(&manifest_path, &m)
    };
    for i in 0..entries.len() {
        let e = &entries[i];
        let tag = format!("[{}/{total}] job {} ({})", i + 1, e.job.id, e.job.name);
        if e.status == Status::UpToDate {
            say(format!("{tag}: {} is up to date", e.job.output.display()));
            continue;
        }
        let job = e.job;
        let hash = e.hash.clone();
        let result = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
            render_job(job, &hash, &mut loader, &pool, &hasher)
        }))
        .unwrap_or_else(|p| {
            let msg = p
                .downcast_ref::<String>()
                .cloned()
                .or_else(|| p.downcast_ref::<&str>().map(|s| s.to_string()))
                .unwrap_or_else(|| "unknown".into());
            Err(anyhow!("internal error (panic: {msg})"))
        });
        let e = &mut entries[i];
        match result {
            Ok(record) => {
                let secs = record["seconds"]["total"].as_f64().unwrap_or(0.0);
                say(format!(
                    "{tag}: rendered {} in {secs:.2} s",
                    job.output.display()
                ));
                e.status = Status::Rendered;
                e.record = record;
            }
            Err(err) => {
                let msg = crate::cli::describe(&err);
                say(format!("{tag}: FAILED: {msg}"));
                e.status = Status::Failed(msg);
            }
        }
        write_manifest(&entries, json!(null))?;
    }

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
        println!("{}:\n{csv}", r.output.display());
        reports_json.push(json!({"output": r.output.display().to_string(),
            "status": "written", "rows": rows}));
    }
    write_manifest(
        &entries,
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
    let c = cache::stats();
    say(format!(
        "{} jobs{}: {} rendered, {} up to date, {} failed in {:.2} s; Kirchhoff tables: {} computed, \
         {} from the cache ({} from memory); manifest {}",
        summary.jobs,
        if opts.shard.is_all() { String::new() } else { format!(" (shard {})", opts.shard) },
        summary.rendered,
        summary.up_to_date,
        summary.failed.len(),
        t0.elapsed().as_secs_f64(),
        c.misses - cache0.misses,
        c.hits - cache0.hits,
        c.memory_hits - cache0.memory_hits,
        summary.manifest.display()
    ));
    Ok(summary)
}

/// Loads, renders and writes one job and its stamp; returns what it measured.
fn render_job(
    job: &Job,
    hash: &str,
    loader: &mut loader::Loader,
    pool: &rayon::ThreadPool,
    hasher: &stamp::Hasher,
) -> Result<serde_json::Value> {
    let t0 = Instant::now();
    let overrides = job.overrides()?;
    let c0 = cache::stats();
    let l = loader.load(&job.scene, &overrides)?;
    let c1 = cache::stats();
    let load_seconds = t0.elapsed().as_secs_f64();
    let spp = job.spp.unwrap_or(l.film.spp);
    let opts = RenderOptions {
        spp,
        seed: job.seed,
        filter: l.film.filter,
        progress: false,
    };
    let t1 = Instant::now();
    let (image, stats) = pool.install(|| {
        render(
            &l.scene,
            &l.camera,
            &l.integrator,
            l.film.width,
            l.film.height,
            &opts,
        )
    });
    let render_seconds = t1.elapsed().as_secs_f64();
    output::write(&image, &job.output)?;
    let record = json!({
        "seconds": {
            "load": load_seconds,
            "script": l.load_seconds,
            "build": l.build_seconds,
            "bake": l.bake_seconds,
            "tabulate": c1.seconds - c0.seconds,
            "render": render_seconds,
            "total": t0.elapsed().as_secs_f64(),
        },
        "parts": loader::rebuild_json(&l.rebuild),
        "samples": stats.samples,
        "rays": stats.rays,
        "nan_samples": stats.nan_samples,
        "frame_fallbacks": stats.frame_fallbacks,
        "cache": {
            "hits": c1.hits - c0.hits,
            "misses": c1.misses - c0.misses,
            "memory_hits": c1.memory_hits - c0.memory_hits,
        },
        "width": l.film.width,
        "height": l.film.height,
        "spp": spp,
        "threads": pool.current_num_threads(),
    });
    stamp::write(&job.output, hash, &l.dependencies, record.clone(), hasher)?;
    Ok(record)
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
                Some(e) => (e.status.name(), e.record.clone()),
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

fn manifest_json(
    plan: &api::Plan,
    opts: &Options,
    entries: &[Entry],
    t0: Instant,
    cache0: cache::Stats,
    extra: serde_json::Value,
) -> serde_json::Value {
    let c = cache::stats();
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
            "hits": c.hits - cache0.hits,
            "misses": c.misses - cache0.misses,
            "memory_hits": c.memory_hits - cache0.memory_hits,
            "tabulate_seconds": c.seconds - cache0.seconds,
        },
        "jobs": entries.iter().map(|e| {
            let mut j = e.job.describe();
            j["declared_at"] = json!(e.job.declared_at);
            j["hash"] = json!(e.hash);
            j["status"] = json!(e.status.name());
            j["error"] = match &e.status { Status::Failed(m) => json!(m), _ => json!(null) };
            j["record"] = e.record.clone();
            j
        }).collect::<Vec<_>>(),
    });
    if let serde_json::Value::Object(x) = extra {
        for (k, v) in x {
            m[k.as_str()] = v;
        }
    }
    m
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
