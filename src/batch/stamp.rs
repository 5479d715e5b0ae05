//! Stamps: what makes a rerun skip a job (and a contact sheet). Beside each output `DIR/F` a
//! hidden sidecar `DIR/.F.lustre.json` records the job's description hash, the SHA-256 of every
//! file the scene read (scene, required modules, meshes, textures), the SHA-256 of the output
//! and what the render measured. An output is up to date when its stamp exists, the description
//! hash matches, every input still has its recorded hash and the output file still has its
//! own: a crashed or interrupted batch resumes where it stopped, and an edited scene, module or
//! mesh renders again.

use super::job::hex;
use sha2::{Digest, Sha256};
use std::collections::HashMap;
use std::path::{Path, PathBuf};
use std::sync::Mutex;

/// Format version of stamps.
const VERSION: u64 = 1;

/// A job's (or sheet's) stamp.
#[derive(Clone, Debug)]
pub struct Stamp {
    /// The description hash ([`super::job::Job::hash`]).
    pub hash: String,
    /// Input files and their SHA-256.
    pub inputs: Vec<(String, String)>,
    /// SHA-256 of the output file.
    pub output_sha256: String,
    /// What the run that wrote the output measured (seconds, stats), for manifests.
    pub record: serde_json::Value,
}

/// File hashes computed in this run (inputs are shared by many jobs).
#[derive(Default)]
pub struct Hasher {
    memo: Mutex<HashMap<PathBuf, Option<String>>>,
}

impl Hasher {
    /// The SHA-256 of a file's contents, or `None` if it cannot be read.
    pub fn file(&self, path: &Path) -> Option<String> {
        let mut memo = self.memo.lock().unwrap_or_else(|e| e.into_inner());
        memo.entry(path.to_path_buf())
            .or_insert_with(|| sha256_file(path))
            .clone()
    }

    /// Forgets a file's hash (after this run rewrote it).
    pub fn forget(&self, path: &Path) {
        let mut memo = self.memo.lock().unwrap_or_else(|e| e.into_inner());
        memo.remove(path);
    }
}

/// The SHA-256 of a file's contents, or `None` if it cannot be read.
pub fn sha256_file(path: &Path) -> Option<String> {
    let bytes = std::fs::read(path).ok()?;
    Some(hex(&Sha256::digest(&bytes)))
}

/// Where the stamp of `output` lives: `DIR/.NAME.lustre.json`.
pub fn sidecar(output: &Path) -> PathBuf {
    let name = output
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default();
    output.with_file_name(format!(".{name}.lustre.json"))
}

/// The stamp of `output`, if there is a readable one.
pub fn read(output: &Path) -> Option<Stamp> {
    let text = std::fs::read_to_string(sidecar(output)).ok()?;
    let v: serde_json::Value = serde_json::from_str(&text).ok()?;
    if v["version"].as_u64() != Some(VERSION) {
        return None;
    }
    let inputs = v["inputs"]
        .as_array()?
        .iter()
        .map(|i| {
            Some((
                i["path"].as_str()?.to_string(),
                i["sha256"].as_str()?.to_string(),
            ))
        })
        .collect::<Option<Vec<_>>>()?;
    Some(Stamp {
        hash: v["hash"].as_str()?.to_string(),
        inputs,
        output_sha256: v["output_sha256"].as_str()?.to_string(),
        record: v["record"].clone(),
    })
}

/// The stamp of `output` if the output is up to date for description hash `hash`.
pub fn up_to_date(output: &Path, hash: &str, hasher: &Hasher) -> Option<Stamp> {
    let stamp = read(output)?;
    if stamp.hash != hash {
        return None;
    }
    if hasher.file(output).as_deref() != Some(stamp.output_sha256.as_str()) {
        return None;
    }
    for (path, sha) in &stamp.inputs {
        if hasher.file(Path::new(path)).as_deref() != Some(sha.as_str()) {
            return None;
        }
    }
    Some(stamp)
}

/// Writes the stamp of `output` (just written) with input files `inputs`.
pub fn write(
    output: &Path,
    hash: &str,
    inputs: &[PathBuf],
    record: serde_json::Value,
    hasher: &Hasher,
) -> anyhow::Result<Stamp> {
    hasher.forget(output);
    let output_sha256 = hasher
        .file(output)
        .ok_or_else(|| anyhow::anyhow!("{}: cannot read the output back", output.display()))?;
    let mut listed = Vec::with_capacity(inputs.len());
    for p in inputs {
        let sha = hasher
            .file(p)
            .ok_or_else(|| anyhow::anyhow!("{}: cannot read an input back", p.display()))?;
        listed.push((p.display().to_string(), sha));
    }
    let json = serde_json::json!({
        "version": VERSION,
        "hash": hash,
        "inputs": listed.iter().map(|(p, s)| serde_json::json!({"path": p, "sha256": s})).collect::<Vec<_>>(),
        "output_sha256": output_sha256,
        "record": record,
    });
    super::atomic::write(
        &sidecar(output),
        serde_json::to_string_pretty(&json)?.as_bytes(),
    )?;
    Ok(Stamp {
        hash: hash.to_string(),
        inputs: listed,
        output_sha256,
        record: json["record"].clone(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_stamp_holds_until_an_input_or_the_output_changes() {
        let dir = tempfile::tempdir().unwrap();
        let input = dir.path().join("scene.lua");
        let out = dir.path().join("o.png");
        std::fs::write(&input, "return {}").unwrap();
        std::fs::write(&out, "image").unwrap();
        let h = Hasher::default();
        write(
            &out,
            "abc",
            std::slice::from_ref(&input),
            serde_json::json!({"s": 1}),
            &h,
        )
        .unwrap();
        let fresh = || Hasher::default();
        assert!(up_to_date(&out, "abc", &fresh()).is_some());
        assert_eq!(up_to_date(&out, "abc", &fresh()).unwrap().record["s"], 1);
        assert!(
            up_to_date(&out, "abd", &fresh()).is_none(),
            "another description"
        );
        std::fs::write(&input, "return { }").unwrap();
        assert!(
            up_to_date(&out, "abc", &fresh()).is_none(),
            "an edited input"
        );
        std::fs::write(&input, "return {}").unwrap();
        assert!(up_to_date(&out, "abc", &fresh()).is_some(), "reverted");
        std::fs::write(&out, "imagf").unwrap();
        assert!(
            up_to_date(&out, "abc", &fresh()).is_none(),
            "a modified output"
        );
        std::fs::remove_file(&out).unwrap();
        assert!(
            up_to_date(&out, "abc", &fresh()).is_none(),
            "a missing output"
        );
    }
}
