//! `lustre params SCENE [--param NAME=VALUE …] [--json]`: the scene's own parameters (declared by
//! `lustre.params` in its script) with their defaults, ranges, meanings and the values a render
//! with these `--param`s would use. Only the script runs: nothing is built or tabulated.

use crate::script::scene_params::{Declared, Given};
use crate::script::{Sandbox, SandboxOptions};
use anyhow::{anyhow, Result};
use std::path::PathBuf;
use std::time::Duration;

/// Arguments of `lustre params`.
#[derive(clap::Args, Debug)]
pub struct ParamsArgs {
    /// The scene file (Lua).
    pub scene: PathBuf,
    /// A value for one of the scene's parameters (value as Lua); repeatable.
    #[arg(long = "param", value_name = "NAME=VALUE")]
    pub param: Vec<String>,
    /// Print JSON (one object: scene, params [{name, default, min, max, doc, value, given, at}]).
    #[arg(long)]
    pub json: bool,
    /// Wall-time limit in seconds for running the scene script.
    #[arg(long, default_value_t = 2.0, value_name = "SECONDS")]
    pub time_limit: f64,
}

/// The declarations of `scene` with `given` values (the script runs once).
pub fn declared(
    scene: &std::path::Path,
    given: Vec<Given>,
    time_limit: f64,
) -> Result<Vec<Declared>> {
    let file = scene.display().to_string();
    if !scene.is_file() {
        return Err(anyhow!("{file}: scene file not found"));
    }
    if !(time_limit > 0.0 && time_limit.is_finite()) {
        return Err(anyhow!(
            "--time-limit: expected a number of seconds > 0, got {time_limit}"
        ));
    }
    let mut opts = SandboxOptions::for_scene(scene);
    opts.time_limit = Duration::from_secs_f64(time_limit);
    opts.params = given;
    let sb = Sandbox::new(opts)?;
    sb.run_file(scene)?;
    sb.check_params(&file).map_err(|e| anyhow!(e))?;
    Ok(sb.scene_params())
}

/// The type and range of `d`: `number in [1, 200]`.
fn kind(d: &Declared) -> String {
    let t = d.kind.trim_start_matches("a ");
    if d.min.is_none() && d.max.is_none() {
        return t.to_string();
    }
    let s =
        |x: Option<f64>, inf: &str| x.map_or(inf.to_string(), crate::params::value::show_number);
    format!("{t} in [{}, {}]", s(d.min, "-inf"), s(d.max, "inf"))
}

/// Runs `lustre params`.
pub fn run(a: ParamsArgs) -> Result<()> {
    let given = a
        .param
        .iter()
        .map(|s| Given::parse(s, true).map_err(anyhow::Error::msg))
        .collect::<Result<Vec<_>>>()?;
    let ds = declared(&a.scene, given, a.time_limit)?;
    if a.json {
        let params: Vec<serde_json::Value> = ds
            .iter()
            .map(|d| {
                serde_json::json!({
                    "name": d.name, "default": d.default, "min": d.min, "max": d.max,
                    "doc": d.doc, "value": d.value, "given": d.given, "at": d.at,
                })
            })
            .collect();
        let out = serde_json::json!({ "scene": a.scene.display().to_string(), "params": params });
        crate::app::say(&out.to_string())?;
        return Ok(());
    }
    let mut out = format!(
        "{}: {} parameter{} (set with --param NAME=VALUE)",
        a.scene.display(),
        ds.len(),
        if ds.len() == 1 { "" } else { "s" }
    );
    let w = ds.iter().map(|d| d.name.len()).max().unwrap_or(0);
    for d in &ds {
        let value = if d.given {
            format!("  value {} (given)", d.value)
        } else {
            String::new()
        };
        out.push_str(&format!(
            "\n  {:<w$}  {}, default {}{value}  ({})",
            d.name,
            kind(d),
            d.default,
            d.at
        ));
        if !d.doc.is_empty() {
            out.push_str(&format!("\n  {:<w$}  {}", "", d.doc));
        }
    }
    crate::app::say(&out)?;
    Ok(())
}
