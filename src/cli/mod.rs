//! The `lustre` command line: `render`, `brdf`, `tabulate`, `watch`, `batch`, `bench`, `draft`,
//! `plugins` and `params`.

mod batch;
mod bench;
mod brdf;
mod draft;
pub mod lobes;
mod params;
mod plugins;
mod render;
mod tabulate;
mod watch;
mod worker;

pub use crate::app::{describe, output_path};

use clap::{Parser, Subcommand};
use std::path::PathBuf;

/// Lustre: a ray tracer for anisotropic materials.
#[derive(Parser, Debug)]
#[command(name = "lustre", version, about, propagate_version = true)]
pub struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand, Debug)]
enum Command {
    /// Render a scene to PNG (8-bit sRGB) or EXR (linear float).
    Render(render::RenderArgs),
    /// Evaluate or sample a material of a scene (JSON lines on stdin/stdout).
    Brdf(brdf::BrdfArgs),
    /// Tabulate a material's lighting model: the table as EXR and a PNG plot of its lobes.
    Tabulate(tabulate::TabulateArgs),
    /// Render progressively and re-render whenever a file the scene depends on changes.
    Watch(watch::WatchArgs),
    /// Run a Lua batch script: sweeps, galleries and contact sheets, optionally one shard of it.
    Batch(batch::BatchArgs),
    /// Measure error against time: RMSE to a high-spp reference over a ladder of sample counts,
    /// for each variant (sampling strategy, table or bake resolution, …), as CSV.
    Bench(bench::BenchArgs),
    /// Write a weaving draft's drawdown (a WIF file) as a PNG and print its size.
    Draft(draft::DraftArgs),
    /// List the plugins, or show one's parameters; generate the Lua API docs and editor types.
    Plugins(plugins::PluginsArgs),
    /// List a scene's own parameters (`lustre.params`): defaults, ranges, meanings, values.
    Params(params::ParamsArgs),
    /// Internal: run pipeline requests from stdin (used by watch and batch).
    #[command(name = "__worker", hide = true)]
    Worker(worker::WorkerArgs),
}

/// Options shared by every command that loads a scene.
#[derive(clap::Args, Debug, Clone)]
pub struct SceneArgs {
    /// The scene file (Lua).
    pub scene: PathBuf,
    /// Override a scene value: `key.path=value` (value as Lua, e.g. `camera.fov=30`,
    /// `shapes[2].radius=0.5`, `camera.origin={0,1,5}`); repeatable.
    #[arg(long = "set", value_name = "KEY=VALUE")]
    pub set: Vec<String>,
    /// Wall-time limit in seconds for running the scene script.
    #[arg(long, default_value_t = 2.0, value_name = "SECONDS")]
    pub time_limit: f64,
    /// Set one of the scene's own parameters (declared by `lustre.params` in its script; value as
    /// Lua, e.g. `tiles=12`, `warp={0.1,0.1,0.4}`); repeatable
    #[arg(long = "param", value_name = "NAME=VALUE")]
    pub param: Vec<String>,
}

impl SceneArgs {
    /// Load options from these arguments plus extra overrides applied last.
    pub fn load_options(&self, extra: Vec<String>) -> anyhow::Result<crate::load::LoadOptions> {
        if !(self.time_limit > 0.0 && self.time_limit.is_finite()) {
            anyhow::bail!(
                "--time-limit: expected a number of seconds > 0, got {}",
                self.time_limit
            );
        }
        let mut overrides = self.set.clone();
        overrides.extend(extra);
        Ok(crate::load::LoadOptions {
            overrides,
            time_limit: std::time::Duration::from_secs_f64(self.time_limit),
            params: self.params()?,
        })
    }

    /// The `--param NAME=VALUE` values.
    pub fn params(&self) -> anyhow::Result<Vec<crate::script::scene_params::Given>> {
        self.param
            .iter()
            .map(|s| crate::script::scene_params::Given::parse(s, true).map_err(anyhow::Error::msg))
            .collect()
    }
}

/// `--spp`, `--width`, `--height`: film overrides shared by the commands that render.
#[derive(clap::Args, Debug, Clone)]
pub struct FilmArgs {
    /// Samples per pixel (overrides film.spp).
    #[arg(long)]
    pub spp: Option<u32>,
    /// Image width (overrides film.width).
    #[arg(long)]
    pub width: Option<u32>,
    /// Image height (overrides film.height).
    #[arg(long)]
    pub height: Option<u32>,
}

impl FilmArgs {
    /// The given values as `film.*` overrides.
    pub fn overrides(&self) -> Vec<String> {
        [
            ("film.spp", self.spp),
            ("film.width", self.width),
            ("film.height", self.height),
        ]
        .into_iter()
        .filter_map(|(k, v)| v.map(|v| format!("{k}={v}")))
        .collect()
    }
}

/// Parses the arguments and runs the command; returns the process exit code.
pub fn main() -> i32 {
    let cli = match Cli::try_parse() {
        Ok(c) => c,
        Err(e) => {
            let code = if e.use_stderr() { 1 } else { 0 };
            let _ = e.print();
            return code;
        }
    };
    let result = match cli.command {
        Command::Render(a) => render::run(a),
        Command::Brdf(a) => brdf::run(a),
        Command::Tabulate(a) => tabulate::run(a),
        Command::Watch(a) => watch::run(a),
        Command::Batch(a) => batch::run(a),
        Command::Bench(a) => bench::run(a),
        Command::Draft(a) => draft::run(a),
        Command::Plugins(a) => plugins::run(a),
        Command::Params(a) => params::run(a),
        Command::Worker(a) => worker::run(a),
    };
    match result {
        Ok(()) => 0,
        // The reader of our output has gone (`lustre … | head -1`): end quietly.
        Err(e) if crate::app::is_broken_pipe(&e) => 0,
        Err(e) => {
            eprintln!("lustre: {}", describe(&e));
            1
        }
    }
}
