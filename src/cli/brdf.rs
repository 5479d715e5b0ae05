//! `lustre brdf`: evaluate (JSON lines on stdin) or sample a scene's material.

use super::SceneArgs;
use crate::math::sampler::Sampler;
use crate::math::{Vec2, Vec3};
use crate::params::suggest;
use anyhow::{anyhow, bail, Result};
use std::io::{BufRead, Write};

/// Arguments of `lustre brdf`.
#[derive(clap::Args, Debug)]
pub struct BrdfArgs {
    #[command(flatten)]
    scene: SceneArgs,
    /// The material's name in the scene's `materials` table.
    #[arg(long)]
    material: String,
    /// Draw N samples instead of evaluating stdin lines.
    #[arg(long, value_name = "N")]
    sample: Option<u64>,
    /// Incident direction for --sample, `x,y,z` in the local shading frame.
    #[arg(long, allow_hyphen_values = true)]
    wi: Option<String>,
    /// Surface uv for color maps, `u,v`.
    #[arg(long, default_value = "0.5,0.5")]
    uv: String,
    /// Seed for --sample.
    #[arg(long, default_value_t = 0)]
    seed: u64,
}

fn parse_floats(s: &str, n: usize, what: &str) -> Result<Vec<f32>> {
    let v: Vec<f32> = s
        .split(',')
        .map(|x| x.trim().parse::<f32>())
        .collect::<Result<_, _>>()
        .map_err(|_| anyhow!("{what}: expected {n} comma-separated numbers, got {s:?}"))?;
    if v.len() != n || v.iter().any(|x| !x.is_finite()) {
        bail!("{what}: expected {n} finite comma-separated numbers, got {s:?}");
    }
    Ok(v)
}

fn unit(v: Vec3, what: &str) -> Result<Vec3> {
    v.try_normalize()
        .ok_or_else(|| anyhow!("{what}: the direction is zero or not finite"))
}

fn json_vec(v: &serde_json::Value, key: &str, line: usize) -> Result<Vec3> {
    let a = v
        .get(key)
        .and_then(|x| x.as_array())
        .ok_or_else(|| anyhow!("stdin:{line}: missing {key:?} (a list of 3 numbers)"))?;
    let f: Vec<f32> = a
        .iter()
        .filter_map(|x| x.as_f64())
        .map(|x| x as f32)
        .collect();
    if f.len() != 3 || a.len() != 3 {
        bail!("stdin:{line}: {key:?} must be a list of 3 numbers");
    }
    unit(Vec3::new(f[0], f[1], f[2]), &format!("stdin:{line}: {key}"))
}

fn finite(x: f32) -> f64 {
    if x.is_finite() {
        x as f64
    } else if x > 0.0 {
        f64::MAX
    } else {
        0.0
    }
}

/// Runs `lustre brdf`.
pub fn run(a: BrdfArgs) -> Result<()> {
    let loaded = crate::load::load(&a.scene.scene, &a.scene.load_options(vec![])?)?;
    let scene = &loaded.scene;
    let brdf = &*find_material(scene, &a.scene.scene, &a.material)?;
    let uv = parse_floats(&a.uv, 2, "--uv")?;
    let uv = Vec2::new(uv[0], uv[1]);
    let stdout = std::io::stdout();
    let mut out = std::io::BufWriter::new(stdout.lock());
    if let Some(n) = a.sample {
        let wi =
            a.wi.as_deref()
                .ok_or_else(|| anyhow!("--sample needs --wi x,y,z"))?;
        let w = parse_floats(wi, 3, "--wi")?;
        let wi = unit(Vec3::new(w[0], w[1], w[2]), "--wi")?;
        for i in 0..n {
            let mut s = Sampler::new(a.seed, 0, 0, i as u32);
            let line = match brdf.sample(wi, s.next_2d(), uv) {
                Some(bs) => serde_json::json!({
                    "wo": [bs.wo.x, bs.wo.y, bs.wo.z],
                    "weight": [bs.weight.x, bs.weight.y, bs.weight.z],
                    "pdf": finite(bs.pdf),
                }),
                None => serde_json::json!({ "wo": null, "weight": [0.0, 0.0, 0.0], "pdf": 0.0 }),
            };
            writeln!(out, "{line}")?;
        }
        return Ok(());
    }
    for (i, line) in std::io::stdin().lock().lines().enumerate() {
        let line = line?;
        if line.trim().is_empty() {
            continue;
        }
        let v: serde_json::Value =
            serde_json::from_str(&line).map_err(|e| anyhow!("stdin:{}: not JSON: {e}", i + 1))?;
        let wi = json_vec(&v, "wi", i + 1)?;
        let wo = json_vec(&v, "wo", i + 1)?;
        let f = brdf.eval(wi, wo, uv);
        let pdf = brdf.pdf(wi, wo, uv);
        writeln!(
            out,
            "{}",
            serde_json::json!({ "f": [f.x, f.y, f.z], "pdf": finite(pdf) })
        )?;
    }
    Ok(())
}

/// The material called `name` in `scene` (loaded from `file`), or an error suggesting names.
pub fn find_material(
    scene: &crate::scene::Scene,
    file: &std::path::Path,
    name: &str,
) -> Result<crate::brdf::BrdfRef> {
    let idx = scene
        .material_names
        .iter()
        .position(|n| n == name)
        .ok_or_else(|| {
            let names: Vec<&str> = scene.material_names.iter().map(String::as_str).collect();
            anyhow!(
                "{}: no material {:?}{}",
                file.display(),
                name,
                suggest(name, &names)
            )
        })?;
    Ok(scene.materials[idx].clone())
}
