//! The shipped batch scripts (`scripts/*.lua`): each documents itself and its parameters, declares
//! the jobs it says it does, and runs at a tiny size; the Kirchhoff table sweep's report shows
//! the error against the fine reference falling as the table gets finer.

use serde_json::Value;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn script(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("scripts")
        .join(name)
}

fn lustre(dir: &Path, args: &[&str]) -> Output {
    let o = Command::new(env!("CARGO_BIN_EXE_lustre"))
        .args(args)
        .current_dir(dir)
        .env("LUSTRE_CACHE", dir.join("cache"))
        .output()
        .unwrap();
    assert!(
        o.status.success(),
        "{args:?}: {}",
        String::from_utf8_lossy(&o.stderr)
    );
    o
}

fn dry_run(name: &str, args: &[&str]) -> Vec<Value> {
    let dir = tempfile::tempdir().unwrap();
    let s = script(name);
    let mut a = vec!["batch", s.to_str().unwrap(), "--dry-run"];
    a.extend_from_slice(args);
    String::from_utf8(lustre(dir.path(), &a).stdout)
        .unwrap()
        .lines()
        .map(|l| serde_json::from_str(l).unwrap())
        .collect()
}

#[test]
fn every_script_says_what_it_does_and_its_parameters() {
    let mut n = 0;
    for e in std::fs::read_dir(Path::new(env!("CARGO_MANIFEST_DIR")).join("scripts")).unwrap() {
        let p = e.unwrap().path();
        if p.extension().is_none_or(|x| x != "lua") {
            continue;
        }
        let text = std::fs::read_to_string(&p).unwrap();
        assert!(
            text.starts_with("-- "),
            "{}: starts with a comment",
            p.display()
        );
        let head: String = text.lines().take_while(|l| l.starts_with("--")).collect();
        assert!(
            head.contains("Parameters (--arg):"),
            "{}: lists its parameters",
            p.display()
        );
        // Every parameter the script reads (`a.NAME`, with `local a = batch.args`) is in it.
        assert!(text.contains("local a = batch.args"), "{}", p.display());
        for (i, _) in text.match_indices("a.") {
            let standalone = text[..i]
                .chars()
                .next_back()
                .is_none_or(|c| !(c.is_alphanumeric() || c == '_'));
            let name: String = text[i + 2..]
                .chars()
                .take_while(|c| c.is_alphanumeric() || *c == '_')
                .collect();
            if standalone && !name.is_empty() {
                assert!(
                    head.contains(&name),
                    "{}: parameter {name} is not documented",
                    p.display()
                );
            }
        }
        n += 1;
    }
    assert!(n >= 4, "the shipped scripts");
}

#[test]
fn the_scripts_declare_their_jobs() {
    let cam = dry_run("camera_sweep.lua", &[]);
    assert_eq!(cam.len(), 16);
    assert!(cam
        .iter()
        .all(|j| j["scene"].as_str().unwrap().ends_with("scenes/grating.lua")));
    let rough = dry_run("roughness_sweep.lua", &["--arg", "n=3"]);
    assert_eq!(rough.len(), 9);
    assert_eq!(rough[1]["params"]["alpha_v"], rough[0]["params"]["alpha_v"]);
    assert_ne!(rough[1]["params"]["alpha_u"], rough[0]["params"]["alpha_u"]);
    let weave = dry_run("weave_gallery.lua", &[]);
    assert_eq!(weave.len(), 9);
    let patterns: std::collections::BTreeSet<&str> = weave
        .iter()
        .map(|j| j["params"]["pattern"].as_str().unwrap())
        .collect();
    assert_eq!(
        patterns.into_iter().collect::<Vec<_>>(),
        ["plain", "satin", "twill"]
    );
    let k = dry_run("kirchhoff_tables.lua", &["--arg", "lobe=12,16"]);
    assert_eq!(k.len(), 4, "reference, its noise twin and two resolutions");
    assert_eq!(k[2]["set"]["materials.cd.lobe"], serde_json::json!(12));
}

#[test]
fn the_draft_gallery_weaves_every_shipped_draft() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let jobs = dry_run("draft_gallery.lua", &[]);
    let mut drafts: Vec<String> = jobs
        .iter()
        .map(|j| {
            assert!(j["scene"].as_str().unwrap().ends_with("scenes/swatch.lua"));
            let d = j["set"]["shapes[1].frame_map.draft"].as_str().unwrap();
            assert!(root.join("scenes").join(d).is_file(), "{d}");
            assert!(j["set"]["shapes[1].frame_map.tiles"].as_f64().unwrap() >= 1.0);
            d.trim_start_matches("drafts/").to_string()
        })
        .collect();
    drafts.sort();
    let mut shipped: Vec<String> = std::fs::read_dir(root.join("scenes/drafts"))
        .unwrap()
        .filter_map(|e| e.ok().map(|e| e.file_name().to_string_lossy().into_owned()))
        .filter(|n| n.ends_with(".wif"))
        .collect();
    shipped.sort();
    assert_eq!(drafts, shipped, "one job per shipped draft");
    assert!(drafts.len() >= 8);
}

#[test]
fn the_kirchhoff_sweep_reports_error_falling_with_resolution() {
    let dir = tempfile::tempdir().unwrap();
    let s = script("kirchhoff_tables.lua");
    let args = [
        "batch",
        s.to_str().unwrap(),
        "--quiet",
        "--arg",
        "width=48",
        "--arg",
        "spp=8",
        "--arg",
        "lobe=8,24",
        "--arg",
        "reference=64",
    ];
    lustre(dir.path(), &args);
    let csv = std::fs::read_to_string(dir.path().join("out/kirchhoff_tables/error.csv")).unwrap();
    let rows: Vec<Vec<&str>> = csv
        .lines()
        .skip(1)
        .map(|l| l.split(',').collect())
        .collect();
    assert_eq!(rows.len(), 2, "{csv}");
    assert_eq!((rows[0][0], rows[1][0]), ("8", "24"));
    let rmse = |r: &[&str]| r[3].parse::<f64>().unwrap();
    let floor = rows[0][5].parse::<f64>().unwrap();
    assert!(floor > 0.0, "another seed is another image");
    assert!(
        rmse(&rows[1]) < rmse(&rows[0]),
        "finer tables are closer to the reference: {csv}"
    );
    assert!(
        rows.iter().all(|r| r[1].parse::<f64>().unwrap() > 0.0),
        "each table was tabulated: {csv}"
    );
}

#[test]
fn the_roughness_sweep_runs_and_makes_its_sheet() {
    let dir = tempfile::tempdir().unwrap();
    let s = script("roughness_sweep.lua");
    let args = [
        "batch",
        s.to_str().unwrap(),
        "--quiet",
        "--arg",
        "n=2",
        "--arg",
        "width=24",
        "--arg",
        "spp=1",
    ];
    lustre(dir.path(), &args);
    let out = dir.path().join("out/roughness_sweep");
    let m: Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("manifest.json")).unwrap()).unwrap();
    assert_eq!(m["summary"]["rendered"], 4);
    assert_eq!(m["sheets"][0]["status"], "composed");
    assert!(out.join("sheet.png").exists());
    assert!(out.join("metal_u0.020_v0.500.png").exists());
}

#[test]
fn the_documented_batch_examples_run() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let mut n = 0;
    for doc in ["README.md", "docs/batch.md"] {
        let text = std::fs::read_to_string(root.join(doc)).unwrap();
        for block in text.split("```lua batch\n").skip(1) {
            let src = block.split("```").next().unwrap();
            // Examples live in scripts/ and name scenes from there.
            let dir = tempfile::tempdir().unwrap();
            std::fs::create_dir_all(dir.path().join("scripts")).unwrap();
            std::fs::create_dir_all(dir.path().join("scenes")).unwrap();
            std::fs::copy(
                root.join("scenes/metal.lua"),
                dir.path().join("scenes/metal.lua"),
            )
            .unwrap();
            std::fs::write(dir.path().join("scripts/example.lua"), src).unwrap();
            let o = lustre(dir.path(), &["batch", "scripts/example.lua", "--dry-run"]);
            let jobs = String::from_utf8(o.stdout).unwrap().lines().count();
            assert_eq!(jobs, 8, "{doc}: {src}");
            n += 1;
        }
    }
    assert_eq!(n, 2, "one example in the README, one in docs/batch.md");
}
