//! The application layer: one load → render → write pipeline ([`pipeline`]) shared by
//! `render`, `watch`, `batch` and `bench`; the [`session`] a pipeline loads through (the reuse
//! store and per-load counters); and the [`worker`] process that runs pipeline requests so a
//! runaway script ends only that process ([`protocol`] is what they say to each other).
//!
//! Nothing here knows about clap: `cli/` turns arguments into these types.

pub mod coarse;
pub mod draft;
pub mod pipeline;
pub mod protocol;
pub mod session;
pub mod worker;

use std::path::{Path, PathBuf};

/// The output image: `given` (`-o`), else the scene's `film.output`, else `SCENE.png` in the
/// current folder.
pub fn output_path(given: Option<&Path>, film: Option<&Path>, scene: &Path) -> PathBuf {
    given.or(film).map(PathBuf::from).unwrap_or_else(|| {
        let stem = scene
            .file_stem()
            .map(|s| s.to_string_lossy().into_owned())
            .unwrap_or("out".into());
        PathBuf::from(format!("{stem}.png"))
    })
}

/// An error and its causes, each shown once. A script error's message is complete (file, line,
/// reason), so the raw Lua error and traceback beneath it are not shown.
pub fn describe(e: &anyhow::Error) -> String {
    let mut msg = String::new();
    for cause in e.chain() {
        let text = cause.to_string();
        let is_script = cause.downcast_ref::<crate::script::ScriptError>().is_some();
        if msg.contains(&text) {
            continue;
        }
        if !msg.is_empty() {
            msg.push_str(": ");
        }
        msg.push_str(&text);
        if is_script {
            break;
        }
    }
    msg
}

/// Whether an error is a write to a closed pipe (`lustre … | head -1`): the reader has gone, so
/// the command ends quietly.
pub fn is_broken_pipe(e: &anyhow::Error) -> bool {
    e.chain().any(|c| {
        c.downcast_ref::<std::io::Error>()
            .is_some_and(|io| io.kind() == std::io::ErrorKind::BrokenPipe)
    })
}

/// Writes one line to standard output and flushes it; a closed pipe comes back as an error
/// (see [`is_broken_pipe`]) instead of a panic.
pub fn say(line: &str) -> std::io::Result<()> {
    use std::io::Write;
    let mut out = std::io::stdout().lock();
    writeln!(out, "{line}")?;
    out.flush()
}
