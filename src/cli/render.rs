//! `lustre render`.

use super::{FilmArgs, SceneArgs};
use crate::film::output::{self, Format};
use crate::integrator::aov::Aov;
use crate::render::{render, render_aovs, RenderOptions};
use anyhow::{Context, Result};
use std::path::PathBuf;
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

/// Runs `lustre render`.
pub fn run(a: RenderArgs) -> Result<()> {
    let t0 = Instant::now();
    let extra = a.film.overrides();
    if let Some(out) = &a.output {
        Format::of(out)?;
    }
    let aovs = a.aov.as_deref().map(Aov::parse_list).transpose()?;
    let loaded = crate::load::load(&a.scene.scene, &a.scene.load_options(extra)?)?;
    let out = super::output_path(
        a.output.as_deref(),
        loaded.film.output.as_deref(),
        &a.scene.scene,
    );
    if let (None, Some(film)) = (&a.output, &loaded.film.output) {
        // The scene script chose this file: it may not pick one elsewhere to overwrite.
        if !crate::batch::script::inside_current_folder(film) {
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
    let opts = RenderOptions {
        spp: loaded.film.spp,
        seed: a.seed,
        filter: loaded.film.filter,
        progress: !a.quiet,
    };
    let exact_calls_before = crate::params::lua_fn::exact_calls();
    crate::params::lua_fn::take_failures();
    let t_render = Instant::now();
    let (image, stats) = pool.install(|| {
        render(
            &loaded.scene,
            &loaded.camera,
            &loaded.integrator,
            loaded.film.width,
            loaded.film.height,
            &opts,
        )
    });
    let render_seconds = t_render.elapsed().as_secs_f64();
    let exact_lua_calls = crate::params::lua_fn::exact_calls() - exact_calls_before;
    // An exact-mode map that went over its time or memory limit fails the render (no image).
    let exact_failure = || match crate::params::lua_fn::take_failures().into_iter().next() {
        Some(e) => Err(anyhow::anyhow!("{e}")),
        None => Ok(()),
    };
    exact_failure()?;
    let t_aov = Instant::now();
    let mut aov_files = Vec::new();
    if let Some(aovs) = &aovs {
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
        exact_failure()?;
        for (aov, img) in aovs.iter().zip(images) {
            let path = aov_path(&out, aov.name());
            output::write(&img, &path)?;
            aov_files.push(path.display().to_string());
        }
    }
    let aov_seconds = t_aov.elapsed().as_secs_f64();
    output::write(&image, &out)?;
    if stats.nan_samples > 0 {
        eprintln!(
            "lustre: warning: dropped {} NaN/Inf samples",
            stats.nan_samples
        );
    }
    if let Some(path) = &a.stats {
        let cache = crate::kirchhoff::cache::stats();
        let json = serde_json::json!({
            "seconds": {
                "load": loaded.load_seconds,
                "build": loaded.build_seconds,
                "bake": loaded.bake_seconds,
                "tabulate": cache.seconds,
                "render": render_seconds,
                "aov": aov_seconds,
                "total": t0.elapsed().as_secs_f64(),
            },
            "samples": stats.samples,
            "rays": stats.rays,
            "nan_samples": stats.nan_samples,
            "frame_fallbacks": stats.frame_fallbacks,
            "bake_lua_calls": loaded.bake_lua_calls,
            "exact_lua_calls": exact_lua_calls,
            "cache": { "hits": cache.hits, "misses": cache.misses, "rejected": cache.rejected },
            "width": loaded.film.width,
            "height": loaded.film.height,
            "spp": loaded.film.spp,
            "threads": pool.current_num_threads(),
            "primitives": loaded.scene.geometry.primitive_count(),
            "output": out.display().to_string(),
            "aovs": aov_files,
        });
        write_atomic(path, &serde_json::to_string_pretty(&json)?)?;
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
