//! The manifest: one JSON file per run listing every job of the run (id, parameters, output,
//! status, error, hash, seconds and stats), the contact sheets (with each cell's rectangle) and
//! the reports. An unsharded run writes `PATH.json`; shard I of N writes
//! `PATH.shard-I-of-N.json`, so shards never clobber each other. It is rewritten (atomically)
//! after every job, so a long batch can be watched and a crashed one still leaves a record.

use super::shard::Shard;
use std::path::{Path, PathBuf};

/// Where the manifest of `shard` goes, given the unsharded path.
pub fn path_for(base: &Path, shard: Shard) -> PathBuf {
    if shard.is_all() {
        return base.to_path_buf();
    }
    let stem = base
        .file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_else(|| "manifest".into());
    base.with_file_name(format!(
        "{stem}.shard-{}-of-{}.json",
        shard.index, shard.count
    ))
}

/// Writes `manifest` to `path` atomically, pretty-printed.
pub fn write(path: &Path, manifest: &serde_json::Value) -> anyhow::Result<()> {
    let mut text = serde_json::to_string_pretty(manifest)?;
    text.push('\n');
    super::atomic::write(path, text.as_bytes())
}

/// Writes `manifest` (whose `jobs` field is left out) with the job entries `jobs` made one at a
/// time, so a manifest of thousands of jobs never exists as one JSON tree in memory.
pub fn write_streamed(
    path: &Path,
    manifest: &serde_json::Value,
    jobs: impl Iterator<Item = serde_json::Value>,
) -> anyhow::Result<()> {
    let mut head = serde_json::to_string_pretty(manifest)?;
    // Reopen the top-level object to append the jobs.
    let close = head.rfind('}').unwrap_or(head.len());
    head.truncate(close);
    let mut text = head.trim_end().to_string();
    if !text.ends_with('{') {
        text.push(',');
    }
    text.push_str("\n  \"jobs\": [");
    for (i, j) in jobs.enumerate() {
        text.push_str(if i == 0 { "\n    " } else { ",\n    " });
        text.push_str(&serde_json::to_string(&j)?);
    }
    text.push_str("\n  ]\n}\n");
    super::atomic::write(path, text.as_bytes())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn shards_get_their_own_files() {
        let base = Path::new("out/sweep.json");
        assert_eq!(path_for(base, Shard::ALL), base);
        assert_eq!(
            path_for(base, Shard { index: 2, count: 4 }),
            Path::new("out/sweep.shard-2-of-4.json")
        );
    }
}
