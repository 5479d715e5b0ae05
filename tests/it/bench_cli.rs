//! `lustre bench`: a CSV row per (variant, spp) whose error falls as samples grow, a cached
//! reference, and clear errors for bad arguments.

use std::process::Command;

fn lustre(dir: &std::path::Path, args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_lustre"))
        .args(args)
        .current_dir(dir)
        .output()
        .unwrap()
}

#[test]
fn bench_writes_error_against_time() {
    let dir = tempfile::tempdir().unwrap();
    let scene = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes/spheres.lua");
    let scene = scene.to_str().unwrap();
    let args = [
        "bench",
        scene,
        "--width",
        "48",
        "--height",
        "36",
        "--ladder",
        "1,16",
        "--reference-spp",
        "512",
        "--repeats",
        "1",
        "--study",
        "strategy",
        "--variant",
        "mis",
        "--variant",
        "brdf:integrator.strategy=\"brdf\"",
        "--csv",
        "e.csv",
    ];
    let out = lustre(dir.path(), &args);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let csv = std::fs::read_to_string(dir.path().join("e.csv")).unwrap();
    let rows: Vec<Vec<&str>> = csv
        .lines()
        .skip(1)
        .map(|l| l.split(',').collect())
        .collect();
    assert_eq!(rows.len(), 4, "{csv}");
    let rmse = |variant: &str, spp: &str| -> f64 {
        rows.iter()
            .find(|r| r[2] == variant && r[3] == spp)
            .unwrap_or_else(|| panic!("{variant} {spp} in {csv}"))[7]
            .parse()
            .unwrap()
    };
    for v in ["mis", "brdf"] {
        // Monte Carlo error falls as 1/√spp: 16× the samples, about a quarter of the error.
        let (e1, e16) = (rmse(v, "1"), rmse(v, "16"));
        assert!(e16 < 0.5 * e1 && e16 > 0.0, "{v}: {e1} -> {e16}");
    }
    // CPU time is measured (all threads; the kernel updates it at scheduler ticks, so a render
    // of a millisecond may read 0): never negative, and positive for the larger renders.
    for r in &rows {
        let cpu: f64 = r[6].parse().unwrap();
        assert!(cpu >= 0.0 && cpu.is_finite(), "{csv}");
    }
    let cpu16: f64 = rows
        .iter()
        .filter(|r| r[3] == "16")
        .map(|r| r[6].parse::<f64>().unwrap())
        .sum();
    assert!(cpu16 > 0.0, "{csv}");
    // The point light cannot be hit by BRDF sampling: MIS is far better at equal spp.
    assert!(rmse("mis", "16") < 0.5 * rmse("brdf", "16"), "{csv}");
    // The reference was kept: a second run appends rows and renders no new reference.
    let out = lustre(dir.path(), &args);
    assert!(String::from_utf8_lossy(&out.stderr).contains("(cached)"));
    let csv = std::fs::read_to_string(dir.path().join("e.csv")).unwrap();
    assert_eq!(csv.lines().count(), 1 + 8);
}

#[test]
fn bench_rejects_bad_arguments() {
    let dir = tempfile::tempdir().unwrap();
    let scene = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes/spheres.lua");
    let out = lustre(
        dir.path(),
        &[
            "bench",
            scene.to_str().unwrap(),
            "--ladder",
            "1,x",
            "--csv",
            "e.csv",
        ],
    );
    assert_eq!(out.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&out.stderr).contains("--ladder"));
    let out = lustre(
        dir.path(),
        &[
            "bench",
            scene.to_str().unwrap(),
            "--reference",
            "missing.exr",
            "--csv",
            "e.csv",
        ],
    );
    assert_eq!(out.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&out.stderr).contains("missing.exr"));
}
