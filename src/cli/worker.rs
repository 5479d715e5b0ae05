//! `lustre __worker` (hidden): the worker process of `watch` and `batch` ([`crate::app::worker`]).

use anyhow::Result;

/// Arguments of the worker.
#[derive(clap::Args, Debug)]
pub struct WorkerArgs {
    /// Render threads (default: all cores).
    #[arg(long)]
    threads: Option<usize>,
}

/// Runs the worker until its input closes.
pub fn run(a: WorkerArgs) -> Result<()> {
    crate::app::worker::serve(a.threads)
}
