//! `lustre bench`: error against time. Renders a scene at a ladder of sample counts for each
//! variant (a set of `--set` overrides: a sampling strategy, a table or bake resolution, …),
//! times every render, and measures its RMSE against a high-spp reference. Writes one CSV row
//! per (variant, spp); `benches/error_time/plot.py` draws them log-log.
//!
//! The reference is rendered once with the base overrides (or `--reference-set` ones) at
//! `--reference-spp` and a different seed, and kept under `target/bench-refs/` keyed by the
//! scene's contents and the settings, so reruns reuse it.

use super::{FilmArgs, SceneArgs};
use crate::app::pipeline::{self, Quiet, Request};
use crate::app::session::Session;
use crate::film::{output, Image};
use crate::load::LoadOptions;
use anyhow::{anyhow, bail, Context, Result};
use sha2::{Digest, Sha256};
use std::io::Write;
use std::path::{Path, PathBuf};
use std::time::Instant;

/// Arguments of `lustre bench`.
#[derive(clap::Args, Debug)]
pub struct BenchArgs {
    #[command(flatten)]
    scene: SceneArgs,
    #[command(flatten)]
    film: FilmArgs,
    /// Sample counts to measure (comma-separated).
    #[arg(long, default_value = "1,2,4,8,16,32,64", value_name = "LIST")]
    ladder: String,
    /// A variant: `NAME` or `NAME:key=value;key=value` (overrides on top of --set); repeatable.
    /// Default: the scene as it is, named "default".
    #[arg(long = "variant", value_name = "NAME:SETS")]
    variants: Vec<String>,
    /// Reference image (EXR); default: rendered at --reference-spp and cached.
    #[arg(long, value_name = "REF.exr")]
    reference: Option<PathBuf>,
    /// Samples per pixel of the rendered reference.
    #[arg(long, default_value_t = 4096)]
    reference_spp: u32,
    /// Overrides for the reference only (`key=value;key=value`), e.g. a finer table.
    #[arg(long, value_name = "SETS")]
    reference_set: Option<String>,
    /// Renders per point; the fastest counts (timing noise only ever adds time).
    #[arg(long, default_value_t = 3)]
    repeats: u32,
    /// CSV output (appended to when it exists, so several scenes can share one file).
    #[arg(long, value_name = "OUT.csv")]
    csv: PathBuf,
    /// Worker threads (default: all cores).
    #[arg(long)]
    threads: Option<usize>,
    /// What the variants compare (a CSV column, so one file holds several studies).
    #[arg(long, default_value = "variants")]
    study: String,
}

/// A named set of overrides.
struct Variant {
    name: String,
    sets: Vec<String>,
}

fn parse_sets(s: &str) -> Vec<String> {
    s.split(';')
        .map(str::trim)
        .filter(|x| !x.is_empty())
        .map(String::from)
        .collect()
}

fn parse_variant(s: &str) -> Result<Variant> {
    let (name, sets) = match s.split_once(':') {
        Some((n, rest)) => (n.trim(), parse_sets(rest)),
        None => (s.trim(), vec![]),
    };
    if name.is_empty() || name.contains(',') {
        bail!("--variant {s:?}: expected NAME or NAME:key=value;key=value (a name without commas)");
    }
    Ok(Variant {
        name: name.to_string(),
        sets,
    })
}

fn ladder(s: &str) -> Result<Vec<u32>> {
    s.split(',')
        .map(|x| {
            x.trim()
                .parse::<u32>()
                .ok()
                .filter(|&n| n > 0)
                .ok_or_else(|| anyhow!("--ladder: expected sample counts ≥ 1, got {x:?}"))
        })
        .collect()
}

/// Root-mean-square error over all pixels and channels, and the relative MSE
/// (mean of d² / (ref² + 0.01)).
pub fn errors(img: &Image, reference: &Image) -> Result<(f64, f64)> {
    if (img.width, img.height) != (reference.width, reference.height) {
        bail!(
            "the reference is {}×{}, the render {}×{}",
            reference.width,
            reference.height,
            img.width,
            img.height
        );
    }
    let (mut se, mut rel) = (0.0f64, 0.0f64);
    for (p, q) in img.pixels.iter().zip(&reference.pixels) {
        for c in 0..3 {
            let d = (p[c] - q[c]) as f64;
            se += d * d;
            rel += d * d / ((q[c] as f64).powi(2) + 0.01);
        }
    }
    let n = (img.pixels.len() * 3) as f64;
    Ok(((se / n).sqrt(), rel / n))
}

/// CPU time of each thread of this process (from `/proc/self/task/*/schedstat`, in
/// nanoseconds, by thread id), or `None` off Linux. Unlike wall time it does not grow when other
/// processes share the cores, so error-against-time curves measured on a busy machine stay
/// comparable.
fn thread_cpu() -> Option<std::collections::HashMap<String, u64>> {
    let mut out = std::collections::HashMap::new();
    for t in std::fs::read_dir("/proc/self/task").ok()? {
        let t = t.ok()?;
        let stat = std::fs::read_to_string(t.path().join("schedstat")).ok()?;
        let ns = stat.split_whitespace().next()?.parse::<u64>().ok()?;
        out.insert(t.file_name().to_string_lossy().into_owned(), ns);
    }
    Some(out)
}

/// Seconds of CPU the threads spent between two [`thread_cpu`] readings (threads that exited in
/// between are not counted; new ones count from zero), never negative.
fn cpu_between(
    before: &std::collections::HashMap<String, u64>,
    after: &std::collections::HashMap<String, u64>,
) -> f64 {
    after
        .iter()
        .map(|(tid, ns)| ns.saturating_sub(before.get(tid).copied().unwrap_or(0)))
        .sum::<u64>() as f64
        * 1e-9
}

fn render_once(
    scene: &Path,
    opts: &LoadOptions,
    spp: u32,
    seed: u64,
) -> Result<(Image, f64, f64, f64, u64)> {
    let req = Request {
        seed,
        spp: Some(spp),
        ..Request::new(scene, opts.overrides.clone()).with_time_limit(opts.time_limit.as_secs_f64())
    };
    let t0 = Instant::now();
    let (l, _) = pipeline::load(&Session::new(), &req, &mut Quiet)?;
    let load_s = t0.elapsed().as_secs_f64();
    let t1 = Instant::now();
    let c1 = thread_cpu();
    let never = std::sync::atomic::AtomicBool::new(false);
    let r = pipeline::render(&l, &req, &mut Quiet, &never)?.context("cancelled")?;
    let wall = t1.elapsed().as_secs_f64();
    let cpu = match (c1, thread_cpu()) {
        (Some(a), Some(b)) => cpu_between(&a, &b),
        _ => f64::NAN,
    };
    Ok((r.image, load_s, wall, cpu, r.stats.nan_samples))
}

/// The cached reference for these settings, rendered when missing.
fn reference(a: &BenchArgs, base: &[String]) -> Result<Image> {
    if let Some(r) = &a.reference {
        return output::read(r).with_context(|| format!("--reference {}", r.display()));
    }
    let mut sets = base.to_vec();
    sets.extend(
        a.reference_set
            .as_deref()
            .map(parse_sets)
            .unwrap_or_default(),
    );
    let src = std::fs::read(&a.scene.scene)
        .with_context(|| format!("{}: cannot read", a.scene.scene.display()))?;
    let mut h = Sha256::new();
    h.update(&src);
    h.update(format!("{sets:?} {}", a.reference_spp));
    let key: String = h.finalize()[..8]
        .iter()
        .map(|b| format!("{b:02x}"))
        .collect();
    let stem = a
        .scene
        .scene
        .file_stem()
        .map(|s| s.to_string_lossy().to_string())
        .unwrap_or_default();
    let path =
        PathBuf::from("target/bench-refs").join(format!("{stem}-{}spp-{key}.exr", a.reference_spp));
    if path.is_file() {
        eprintln!("reference: {} (cached)", path.display());
        return output::read(&path);
    }
    eprintln!(
        "reference: rendering {} spp to {} …",
        a.reference_spp,
        path.display()
    );
    let opts = a.scene.load_options(sets)?;
    // A different seed: the reference's noise must not correlate with the measured renders.
    let (img, _, secs, _, _) = render_once(&a.scene.scene, &opts, a.reference_spp, 0x5eed_f4ef)?;
    std::fs::create_dir_all("target/bench-refs")?;
    output::write(&img, &path)?;
    eprintln!("reference: done in {secs:.1} s");
    Ok(img)
}

/// Runs `lustre bench`.
pub fn run(a: BenchArgs) -> Result<()> {
    let rungs = ladder(&a.ladder)?;
    let variants = if a.variants.is_empty() {
        vec![Variant {
            name: "default".into(),
            sets: vec![],
        }]
    } else {
        a.variants
            .iter()
            .map(|v| parse_variant(v))
            .collect::<Result<_>>()?
    };
    if a.repeats == 0 {
        bail!("--repeats: expected at least 1");
    }
    let mut pool = rayon::ThreadPoolBuilder::new();
    if let Some(n) = a.threads {
        pool = pool.num_threads(n.max(1));
    }
    let pool = pool.build().context("cannot start worker threads")?;
    let base = a.film.overrides();
    let reference = pool.install(|| reference(&a, &base))?;
    let new_file = !a.csv.is_file();
    let mut csv = std::fs::OpenOptions::new()
        .create(true)
        .append(true)
        .open(&a.csv)
        .with_context(|| format!("{}: cannot open", a.csv.display()))?;
    if new_file {
        writeln!(
            csv,
            "scene,study,variant,spp,load_seconds,render_seconds,cpu_seconds,rmse,relmse,nan_samples"
        )?;
    }
    let scene_name = a.scene.scene.display().to_string();
    for v in &variants {
        let mut sets = base.clone();
        sets.extend(v.sets.iter().cloned());
        let opts = a.scene.load_options(sets)?;
        for &spp in &rungs {
            let mut best: Option<(f64, f64, f64)> = None;
            let mut last = None;
            for _ in 0..a.repeats {
                let (img, load_s, render_s, cpu_s, nans) =
                    pool.install(|| render_once(&a.scene.scene, &opts, spp, 0))?;
                if best.is_none_or(|b| render_s < b.1) {
                    best = Some((load_s, render_s, cpu_s));
                }
                last = Some((img, nans));
            }
            let (img, nans) = last.expect("at least one repeat");
            let (load_s, render_s, cpu_s) = best.expect("at least one repeat");
            let (rmse, relmse) = errors(&img, &reference)?;
            writeln!(
                csv,
                "{scene_name},{},{},{spp},{load_s:.6},{render_s:.6},{cpu_s:.6},{rmse:.6e},{relmse:.6e},{nans}",
                a.study, v.name
            )?;
            csv.flush()?;
            eprintln!(
                "{scene_name} {}: {spp} spp in {render_s:.3} s, RMSE {rmse:.4e}",
                v.name
            );
        }
    }
    Ok(())
}
