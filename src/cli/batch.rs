//! `lustre batch`.

use crate::batch::{self, shard::Shard};
use anyhow::{anyhow, Result};
use std::path::PathBuf;

/// Arguments of `lustre batch`.
#[derive(clap::Args, Debug)]
pub struct BatchArgs {
    /// The batch script (Lua).
    script: PathBuf,
    /// Render only shard I of N (0-based): the jobs whose id is I mod N.
    #[arg(long, value_name = "I/N")]
    shard: Option<String>,
    /// Print this shard's jobs, one JSON object a line, and render nothing.
    #[arg(long)]
    dry_run: bool,
    /// A value for the script, read as `batch.args.KEY` (a number, true/false or a string);
    /// repeatable.
    #[arg(long = "arg", value_name = "KEY=VALUE")]
    args: Vec<String>,
    /// Render every job, even those whose output is up to date.
    #[arg(long)]
    force: bool,
    /// Worker threads per job (default: all cores).
    #[arg(long)]
    threads: Option<usize>,
    /// Wall-time limit in seconds for the batch script and for each scene script.
    #[arg(long, default_value_t = 2.0, value_name = "SECONDS")]
    time_limit: f64,
    /// No progress lines.
    #[arg(short, long)]
    quiet: bool,
}

/// Runs `lustre batch`; fails (exit 1) with a summary when any job failed.
pub fn run(a: BatchArgs) -> Result<()> {
    let shard = match &a.shard {
        Some(s) => s.parse::<Shard>()?,
        None => Shard::ALL,
    };
    if !(a.time_limit > 0.0 && a.time_limit.is_finite()) {
        return Err(anyhow!(
            "--time-limit: expected a number of seconds > 0, got {}",
            a.time_limit
        ));
    }
    let args = a
        .args
        .iter()
        .map(|s| batch::parse_arg(s))
        .collect::<Result<Vec<_>>>()?;
    let opts = batch::Options {
        script: a.script,
        shard,
        dry_run: a.dry_run,
        force: a.force,
        args,
        threads: a.threads,
        time_limit: std::time::Duration::from_secs_f64(a.time_limit),
        quiet: a.quiet,
    };
    let summary = batch::run(&opts)?;
    if summary.failed.is_empty() {
        return Ok(());
    }
    let mut msg = format!(
        "{} of {} jobs failed (the others finished; see {}):",
        summary.failed.len(),
        summary.jobs,
        summary.manifest.display()
    );
    for (id, name, err) in &summary.failed {
        msg.push_str(&format!("\n  job {id} ({name}): {err}"));
    }
    Err(anyhow!(msg))
}
