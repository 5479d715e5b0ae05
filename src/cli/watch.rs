//! `lustre watch`: the arguments; the watch itself is [`crate::watch`].

use super::{FilmArgs, SceneArgs};
use anyhow::Result;
use std::path::PathBuf;
use std::time::Duration;

/// Arguments of `lustre watch`.
#[derive(clap::Args, Debug)]
pub struct WatchArgs {
    #[command(flatten)]
    scene: SceneArgs,
    /// Output image (.png or .exr), rewritten after every pass; default: film.output, else
    /// SCENE.png.
    #[arg(short, long)]
    output: Option<PathBuf>,
    #[command(flatten)]
    film: FilmArgs,
    /// Seed of the sample streams.
    #[arg(long, default_value_t = 0)]
    seed: u64,
    /// Serve a live preview page at this address (a bare port binds 127.0.0.1).
    #[arg(long, value_name = "ADDR")]
    serve: Option<String>,
    /// Also send every pass to the tev viewer listening at this address (`HOST:PORT`; a bare
    /// port means 127.0.0.1; tev listens on 127.0.0.1:14158 by default).
    #[arg(long, value_name = "ADDR")]
    tev: Option<String>,
    /// Quiet period after a change before reloading, in milliseconds (editors write in bursts).
    #[arg(long, default_value_t = 20)]
    debounce_ms: u64,
    /// Bake a Lua map of more than 256² texels coarsely first (1/8 per axis, at least 128²) when
    /// its full bake would take longer than this many seconds; the full bake, run at once in
    /// the background, replaces it (`inf`: never).
    #[arg(long, value_name = "SECONDS", default_value_t = crate::params::lua_fn::COARSE_WORTH)]
    coarse_after: f64,
}

/// Runs `lustre watch` (until interrupted).
pub fn run(a: WatchArgs) -> Result<()> {
    let mut overrides = a.scene.set.clone();
    overrides.extend(a.film.overrides());
    let params = a.scene.params()?;
    if a.coarse_after.is_nan() || a.coarse_after < 0.0 {
        anyhow::bail!(
            "--coarse-after: expected seconds >= 0 (or inf), got {}",
            a.coarse_after
        );
    }
    crate::watch::run(crate::watch::Options {
        scene: a.scene.scene,
        overrides,
        time_limit: a.scene.time_limit,
        output: a.output,
        seed: a.seed,
        serve: a.serve,
        tev: a.tev,
        debounce: Duration::from_millis(a.debounce_ms),
        params,
        coarse_after: a.coarse_after,
    })
}
