//! The command line: `lustre brdf` evaluation and sampling, `--set`, `--stats`, atomic output.

use std::io::Write;
use std::process::{Command, Stdio};

const SCENE: &str = r#"
return {
  film = { width = 16, height = 12, spp = 2 },
  camera = { origin = {0, 0, 4}, target = {0, 0, 0} },
  lights = { { type = "constant", radiance = {1, 1, 1} } },
  materials = {
    grey = { type = "lambert", reflectance = {0.5, 0.25, 1} },
    steel = { type = "microfacet", alpha_u = 0.1, alpha_v = 0.3 },
  },
  shapes = { { type = "sphere", material = "grey" } },
}
"#;

fn lustre(args: &[&str], stdin: Option<&str>) -> std::process::Output {
    let mut child = Command::new(env!("CARGO_BIN_EXE_lustre"))
        .args(args)
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    if let Some(text) = stdin {
        child
            .stdin
            .take()
            .unwrap()
            .write_all(text.as_bytes())
            .unwrap();
    }
    drop(child.stdin.take());
    child.wait_with_output().unwrap()
}

#[test]
fn brdf_eval_matches_lambert() {
    let dir = tempfile::tempdir().unwrap();
    let scene = dir.path().join("s.lua");
    std::fs::write(&scene, SCENE).unwrap();
    let input = "{\"wi\":[0,0,1],\"wo\":[0.6,0,0.8]}\n{\"wi\":[0,0,1],\"wo\":[0,0,-1]}\n";
    let out = lustre(
        &["brdf", scene.to_str().unwrap(), "--material", "grey"],
        Some(input),
    );
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let lines: Vec<serde_json::Value> = String::from_utf8(out.stdout)
        .unwrap()
        .lines()
        .map(|l| serde_json::from_str(l).unwrap())
        .collect();
    assert_eq!(lines.len(), 2);
    let f: Vec<f64> = lines[0]["f"]
        .as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_f64().unwrap())
        .collect();
    let pi = std::f64::consts::PI;
    for (got, want) in f.iter().zip([0.5 / pi, 0.25 / pi, 1.0 / pi]) {
        assert!((got - want).abs() < 1e-6, "{got} vs {want}");
    }
    assert!((lines[0]["pdf"].as_f64().unwrap() - 0.8 / pi).abs() < 1e-6);
    assert_eq!(lines[1]["pdf"].as_f64().unwrap(), 0.0, "below the horizon");
}

#[test]
fn brdf_sampling_gives_consistent_weights() {
    let dir = tempfile::tempdir().unwrap();
    let scene = dir.path().join("s.lua");
    std::fs::write(&scene, SCENE).unwrap();
    let out = lustre(
        &[
            "brdf",
            scene.to_str().unwrap(),
            "--material",
            "steel",
            "--sample",
            "200",
            "--wi",
            "0.3,-0.2,0.9",
            "--seed",
            "5",
        ],
        None,
    );
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let samples: Vec<serde_json::Value> = String::from_utf8(out.stdout)
        .unwrap()
        .lines()
        .map(|l| serde_json::from_str(l).unwrap())
        .collect();
    assert_eq!(samples.len(), 200);
    // Re-evaluate each sampled direction through the eval interface: weight = f·cos/pdf.
    let mut input = String::new();
    let wi = glam::Vec3::new(0.3, -0.2, 0.9).normalize();
    let mut kept = Vec::new();
    for s in &samples {
        if s["wo"].is_null() {
            continue;
        }
        let wo: Vec<f64> = s["wo"]
            .as_array()
            .unwrap()
            .iter()
            .map(|x| x.as_f64().unwrap())
            .collect();
        input += &format!(
            "{{\"wi\":[{},{},{}],\"wo\":[{},{},{}]}}\n",
            wi.x, wi.y, wi.z, wo[0], wo[1], wo[2]
        );
        kept.push(s);
    }
    assert!(kept.len() > 150);
    let out = lustre(
        &["brdf", scene.to_str().unwrap(), "--material", "steel"],
        Some(&input),
    );
    let evals: Vec<serde_json::Value> = String::from_utf8(out.stdout)
        .unwrap()
        .lines()
        .map(|l| serde_json::from_str(l).unwrap())
        .collect();
    for (s, e) in kept.iter().zip(&evals) {
        let cos = s["wo"][2].as_f64().unwrap();
        let (pdf_s, pdf_e) = (s["pdf"].as_f64().unwrap(), e["pdf"].as_f64().unwrap());
        assert!(
            (pdf_s - pdf_e).abs() <= 1e-3 * pdf_e,
            "pdf {pdf_s} vs {pdf_e}"
        );
        let w = s["weight"][0].as_f64().unwrap();
        let f = e["f"][0].as_f64().unwrap();
        assert!(
            (w - f * cos / pdf_e).abs() <= 2e-3 * w.max(1e-3),
            "weight {w} vs {}",
            f * cos / pdf_e
        );
    }
}

#[test]
fn render_writes_stats_and_honours_set_and_flags() {
    let dir = tempfile::tempdir().unwrap();
    let scene = dir.path().join("s.lua");
    std::fs::write(&scene, SCENE).unwrap();
    let out_img = dir.path().join("o.exr");
    let stats = dir.path().join("stats.json");
    let out = lustre(
        &[
            "render",
            scene.to_str().unwrap(),
            "-o",
            out_img.to_str().unwrap(),
            "--width",
            "20",
            "--spp",
            "3",
            "--set",
            "film.height=10",
            "--set",
            "materials.grey.reflectance={1,1,1}",
            "--stats",
            stats.to_str().unwrap(),
            "--quiet",
        ],
        None,
    );
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let img = lustre::film::output::read(&out_img).unwrap();
    assert_eq!((img.width, img.height), (20, 10));
    // White furnace through --set: every pixel is exactly the environment.
    assert!(
        img.pixels.iter().all(|p| (p.x - 1.0).abs() < 1e-4),
        "{:?}",
        img.mean()
    );
    let s: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&stats).unwrap()).unwrap();
    assert_eq!(s["samples"].as_u64(), Some(20 * 10 * 3));
    assert_eq!(s["nan_samples"].as_u64(), Some(0));
    assert!(s["rays"].as_u64().unwrap() >= 600);
    for k in ["load", "build", "render", "total"] {
        assert!(s["seconds"][k].as_f64().unwrap() >= 0.0, "{k}");
    }
    assert!(s["cache"]["hits"].is_u64() && s["cache"]["misses"].is_u64());
    // A bad --set names the key and fails without output.
    let bad = dir.path().join("bad.png");
    let out = lustre(
        &[
            "render",
            scene.to_str().unwrap(),
            "-o",
            bad.to_str().unwrap(),
            "--set",
            "shapes[1].radius=-2",
        ],
        None,
    );
    assert_eq!(out.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&out.stderr)
        .contains("shapes[1].radius: the sphere's radius, a number > 0; got -2"));
    assert!(!bad.exists());
    let leftovers: Vec<_> = std::fs::read_dir(dir.path())
        .unwrap()
        .filter_map(|e| e.ok())
        .filter(|e| e.file_name().to_string_lossy().contains(".tmp"))
        .collect();
    assert!(leftovers.is_empty(), "temporary files left behind");
}

#[test]
fn png_round_trip_is_srgb() {
    let dir = tempfile::tempdir().unwrap();
    let img = lustre::film::Image {
        width: 2,
        height: 1,
        pixels: vec![glam::Vec3::new(0.0, 0.214, 1.0), glam::Vec3::splat(0.5)],
    };
    let p = dir.path().join("x.png");
    lustre::film::output::write(&img, &p).unwrap();
    let back = lustre::film::output::read(&p).unwrap();
    // 0.214 linear is ~0.5 encoded; 8 bits keep it within half a step.
    for (a, b) in img.pixels.iter().zip(&back.pixels) {
        assert!((*a - *b).abs().max_element() < 0.01, "{a} vs {b}");
    }
    let e = dir.path().join("x.exr");
    lustre::film::output::write(&img, &e).unwrap();
    assert_eq!(
        lustre::film::output::read(&e).unwrap(),
        img,
        "EXR is lossless linear float"
    );
}
