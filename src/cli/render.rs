//! `lustre render`.

use super::{FilmArgs, SceneArgs};
use crate::app::output_path;
use crate::app::pipeline::{self, Quiet, Request};
use crate::app::session::Session;
use crate::film::output::{self, Format};
use crate::integrator::aov::Aov;
use crate::render::{render_aovs, RenderOptions};
use anyhow::{Context, Result};
use std::path::PathBuf;
use std::sync::atomic::AtomicBool;
use std::time::Instant;

/// Arguments of `lustre render`.
#[derive(clap::Args, Debug)]
pub struct RenderArgs {
    #[command(flatten)]
    scene: SceneArgs,
    /// Output image (.png or .exr); default: the scene's film.output, else SCENE.png.
    #[arg(short, long)]
    output: Option<PathBuf>,
    #[command(flatten)]
    film: FilmArgs,
    /// Worker threads (default: all cores).
    #[arg(long)]
    threads: Option<usize>,
    /// Seed of the sample streams.
    #[arg(long, default_value_t = 0)]
    seed: u64,
    /// Write timings and counters as JSON.
    #[arg(long, value_name = "STATS.json")]
    stats: Option<PathBuf>,
    /// No progress bar.
    #[arg(short, long)]
    quiet: bool,
    /// Also write first-hit AOVs beside the image as OUT.NAME.exr (comma-separated:
    /// tangent, binormal, normal, uv, albedo, depth, position).
    #[arg(long, value_name = "LIST")]
    aov: Option<String>,
}

/// Runs `lustre render`: the pipeline in this process (a script that no hook can interrupt
/// ends this one command, with the watchdog's message).
pub fn run(a: RenderArgs) -> Result<()> {
    let t0 = Instant::now();
    if let Some(out) = &a.output {
        Format::of(out)?;
    }
    let aovs = a.aov.as_deref().map(Aov::parse_list).transpose()?;
    let mut overrides = a.scene.set.clone();
    overrides.extend(a.film.overrides());
    let req = Request {
        seed: a.seed,
        progress_bar: !a.quiet,
        ..Request::new(&a.scene.scene, overrides)
            .with_time_limit(a.scene.time_limit)
            .with_params(a.scene.params()?)
    };
    req.load_options()?;
    let session = Session::new();
    let (loaded, info) = pipeline::load(&session, &req, &mut Quiet)?;
    for w in &info.warnings {
        eprintln!("lustre: warning: {w}");
    }
    let out = output_path(
        a.output.as_deref(),
        loaded.film.output.as_deref(),
        &a.scene.scene,
    );
    if let (None, Some(film)) = (&a.output, &loaded.film.output) {
        // The scene script chose this file: it may not pick one elsewhere to overwrite.
        if !crate::batch::api::inside_current_folder(film) {
            anyhow::bail!(
                "{}: film.output: {:?} is outside the current folder (a scene's output is a relative path inside it; give -o to write elsewhere)",
                a.scene.scene.display(),
                film.display().to_string()
            );
        }
    }
    Format::of(&out)?;
    let mut pool = rayon::ThreadPoolBuilder::new();
    if let Some(n) = a.threads {
        if n == 0 {
            anyhow::bail!("--threads: expected at least 1");
        }
        pool = pool.num_threads(n);
    }
    let pool = pool.build().context("cannot start worker threads")?;
    let never = AtomicBool::new(false);
    let rendered = pool
        .install(|| pipeline::render(&loaded, &req, &mut Quiet, &never))?
        .context("the render was cancelled")?;
    let t_aov = Instant::now();
    let mut aov_files = Vec::new();
    if let Some(aovs) = &aovs {
        let opts = RenderOptions {
            spp: rendered.spp,
            seed: a.seed,
            filter: loaded.film.filter,
            progress: !a.quiet,
        };
        let images = pool.install(|| {
            render_aovs(
                &loaded.scene,
                &loaded.camera,
                loaded.film.width,
                loaded.film.height,
                &opts,
                aovs,
            )
        });
        if let Some(e) = loaded.exact.take_failures().into_iter().next() {
            anyhow::bail!("{e}");
        }
        for (aov, img) in aovs.iter().zip(images) {
            let path = aov_path(&out, aov.name());
            output::write(&img, &path)?;
            aov_files.push(path.display().to_string());
        }
    }
    let aov_seconds = t_aov.elapsed().as_secs_f64();
    pipeline::write(&rendered.image, &out)?;
    let stats = rendered.stats;
    if stats.nan_samples > 0 {
        eprintln!(
            "lustre: warning: dropped {} NaN/Inf samples",
            stats.nan_samples
        );
    }
    if let Some(path) = &a.stats {
        let json = serde_json::json!({
            "seconds": {
                "load": info.script_seconds,
                "build": info.build_seconds,
                "bake": info.bake_seconds,
                "tabulate": info.tables.seconds,
                "render": rendered.seconds,
                "aov": aov_seconds,
                "total": t0.elapsed().as_secs_f64(),
            },
            "samples": stats.samples,
            "rays": stats.rays,
            "nan_samples": stats.nan_samples,
            "frame_fallbacks": stats.frame_fallbacks,
            "lod": stats.lod.to_json(),
            "bake_lua_calls": info.bake_lua_calls,
            "exact_lua_calls": rendered.exact_lua_calls,
            "cache": { "hits": info.tables.reused, "misses": info.tables.computed, "rejected": info.tables.rejected },
            "width": loaded.film.width,
            "height": loaded.film.height,
            "spp": rendered.spp,
            "threads": pool.current_num_threads(),
            "primitives": loaded.scene.geometry.primitive_count(),
            "output": out.display().to_string(),
            "aovs": aov_files,
            "tiles": info.tiles,
        });
        write_atomic(path, &serde_json::to_string_pretty(&json)?)?;
    }
    if !a.quiet {
        // The progress bar is gone (or never shown off a terminal): say what was written.
        eprintln!(
            "wrote {} ({}×{}, {} spp) in {:.2} s",
            out.display(),
            loaded.film.width,
            loaded.film.height,
            rendered.spp,
            t0.elapsed().as_secs_f64()
        );
    }
    Ok(())
}

/// Where AOV `name` of the image `out` goes: `dir/stem.name.exr`.
pub fn aov_path(out: &std::path::Path, name: &str) -> PathBuf {
    let stem = out
        .file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_else(|| "out".into());
    out.with_file_name(format!("{stem}.{name}.exr"))
}

/// Writes a text file via a temporary sibling and a rename.
pub fn write_atomic(path: &std::path::Path, text: &str) -> Result<()> {
    let tmp = path.with_extension("json.tmp");
    std::fs::write(&tmp, text).with_context(|| format!("{}: cannot write", path.display()))?;
    std::fs::rename(&tmp, path).with_context(|| format!("{}: cannot write", path.display()))
}
