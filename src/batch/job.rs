//! A declared job: one scene, its overrides and film settings, one output. Its description
//! hash (with the contents of the files it read, see [`super::stamp`]) decides whether a rerun
//! can skip it.

use super::literal;
use crate::params::value::Value;
use sha2::{Digest, Sha256};
use std::collections::BTreeMap;
use std::path::PathBuf;

/// One render of a batch.
#[derive(Clone, Debug)]
pub struct Job {
    /// Index in declaration order (0-based); shards and manifests use it.
    pub id: usize,
    /// Short name (`{name}` in templates); default `SCENE_ID`.
    pub name: String,
    /// Caption in contact sheets.
    pub label: String,
    /// The scene file (resolved against the batch script's folder).
    pub scene: PathBuf,
    /// `key.path` → value overrides, in the order they apply.
    pub set: Vec<(String, Value)>,
    /// Named values for templates, labels, the manifest and reports.
    pub params: BTreeMap<String, Value>,
    /// Samples per pixel (`None`: the scene's `film.spp`).
    pub spp: Option<u32>,
    /// Image width (`None`: the scene's).
    pub width: Option<u32>,
    /// Image height (`None`: the scene's).
    pub height: Option<u32>,
    /// Seed of the sample streams.
    pub seed: u64,
    /// The output image (`.png` or `.exr`), relative to the current folder.
    pub output: PathBuf,
    /// Where the script declared it (`script.lua:12`).
    pub declared_at: String,
}

impl Job {
    /// The overrides passed to the scene loader: `set` (as Lua literals), then `film.width` and
    /// `film.height`. (`spp` goes to the renderer directly.) Fails on values that cannot be
    /// written (functions, NaN).
    pub fn overrides(&self) -> anyhow::Result<Vec<String>> {
        let mut out = Vec::with_capacity(self.set.len() + 3);
        for (k, v) in &self.set {
            let lit = literal::lua(v).map_err(|e| anyhow::anyhow!("set {k:?}: {e}"))?;
            out.push(format!("{k}={lit}"));
        }
        for (k, v) in [("film.width", self.width), ("film.height", self.height)] {
            if let Some(v) = v {
                out.push(format!("{k}={v}"));
            }
        }
        Ok(out)
    }

    /// The job's `params` as values for the scene's own parameters: those the scene declares
    /// (`lustre.params`) take them, the others only annotate the job.
    pub fn scene_params(&self) -> Vec<crate::script::scene_params::Given> {
        self.params
            .iter()
            .filter_map(|(k, v)| {
                let text = literal::lua(v).ok()?;
                Some(crate::script::scene_params::Given {
                    name: k.clone(),
                    text,
                    strict: false,
                })
            })
            .collect()
    }

    /// The description as JSON (manifest, dry run and the hash all use this).
    pub fn describe(&self) -> serde_json::Value {
        serde_json::json!({
            "id": self.id,
            "name": self.name,
            "label": self.label,
            "scene": self.scene.display().to_string(),
            "set": serde_json::Value::Object(
                self.set.iter().map(|(k, v)| (k.clone(), literal::json(v))).collect()
            ),
            "overrides": self.overrides().unwrap_or_default(),
            "params": serde_json::Value::Object(
                self.params.iter().map(|(k, v)| (k.clone(), literal::json(v))).collect()
            ),
            "spp": self.spp,
            "width": self.width,
            "height": self.height,
            "seed": self.seed,
            "output": self.output.display().to_string(),
        })
    }

    /// A SHA-256 of what determines the image: the Lustre version, the scene path, the
    /// overrides, the params (a scene that declares one of their names reads it), spp, the seed
    /// and the output path (not the name or label, which only annotate). Input file contents are
    /// checked separately, from the job's stamp.
    pub fn hash(&self) -> String {
        let mut h = Sha256::new();
        let mut put = |label: &str, s: &str| {
            h.update((label.len() as u64).to_le_bytes());
            h.update(label.as_bytes());
            h.update((s.len() as u64).to_le_bytes());
            h.update(s.as_bytes());
        };
        put("lustre", env!("CARGO_PKG_VERSION"));
        put("scene", &self.scene.display().to_string());
        for o in self.overrides().unwrap_or_default() {
            put("set", &o);
        }
        for g in self.scene_params() {
            put("param", &format!("{}={}", g.name, g.text));
        }
        put("spp", &format!("{:?}", self.spp));
        put("seed", &self.seed.to_string());
        put("output", &self.output.display().to_string());
        hex(&h.finalize())
    }
}

/// Lower-case hex of bytes.
pub fn hex(bytes: &[u8]) -> String {
    bytes.iter().map(|b| format!("{b:02x}")).collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn job() -> Job {
        Job {
            id: 3,
            name: "metal_3".into(),
            label: "α".into(),
            scene: "scenes/metal.lua".into(),
            set: vec![("materials.steel.alpha_u".into(), Value::Number(0.1))],
            params: BTreeMap::new(),
            spp: Some(4),
            width: Some(32),
            height: None,
            seed: 0,
            output: "out/a.png".into(),
            declared_at: "s.lua:1".into(),
        }
    }

    #[test]
    fn overrides_and_hash_follow_what_changes_the_image() {
        let j = job();
        assert_eq!(
            j.overrides().unwrap(),
            ["materials.steel.alpha_u=0.1", "film.width=32"]
        );
        let mut relabelled = j.clone();
        relabelled.label = "other".into();
        relabelled.name = "x".into();
        relabelled.id = 9;
        assert_eq!(j.hash(), relabelled.hash());
        let mut other = j.clone();
        other.set[0].1 = Value::Number(0.1000000001);
        assert_ne!(j.hash(), other.hash());
        let mut seeded = j.clone();
        seeded.seed = 1;
        assert_ne!(j.hash(), seeded.hash());
        let mut spp = j.clone();
        spp.spp = Some(8);
        assert_ne!(j.hash(), spp.hash());
    }
}
