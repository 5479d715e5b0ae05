//! Kirchhoff materials end to end: a second render of the same scene tabulates nothing (the
//! stats show the cache hit), an edit to the microsurface misses, and `lustre tabulate` writes
//! the table and the lobe plot.

use crate::common;
use common::write;
use std::process::Command;

const SCENE: &str = r#"
return {
  film = { width = 24, height = 16, spp = 2 },
  camera = { origin = {0, 0, 4}, target = {0, 0, 0}, fov = 40 },
  lights = { { type = "constant", radiance = 1 } },
  materials = { m = { type = "kirchhoff", incident = {6, 16}, lobe = 16,
    microsurface = { type = "grating", amplitude = AMP, period = 2, size = 8 } } },
  shapes = { { type = "sphere", material = "m" } },
}"#;

fn lustre(args: &[&str], cache: &std::path::Path) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_lustre"))
        .args(args)
        .env("LUSTRE_CACHE", cache)
        .output()
        .unwrap()
}

fn stats(path: &std::path::Path) -> serde_json::Value {
    serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap()
}

#[test]
fn the_second_render_hits_the_cache() {
    let dir = tempfile::tempdir().unwrap();
    let cache = dir.path().join("cache");
    let scene = write(dir.path(), "k.lua", &SCENE.replace("AMP", "0.05"));
    let out = dir.path().join("k.exr");
    let st = dir.path().join("s.json");
    let args = |s: &std::path::Path| {
        vec![
            "render".to_string(),
            scene.display().to_string(),
            "-o".into(),
            out.display().to_string(),
            "--quiet".into(),
            "--stats".into(),
            s.display().to_string(),
        ]
    };
    let run = |s: &std::path::Path| {
        let a = args(s);
        let a: Vec<&str> = a.iter().map(String::as_str).collect();
        let o = lustre(&a, &cache);
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    };
    run(&st);
    let first = stats(&st);
    assert_eq!(first["cache"]["misses"], 1);
    assert_eq!(first["cache"]["hits"], 0);
    assert!(first["seconds"]["tabulate"].as_f64().unwrap() > 0.0);
    let img1 = lustre::film::output::read(&out).unwrap();
    run(&st);
    let second = stats(&st);
    assert_eq!(second["cache"]["hits"], 1);
    assert_eq!(second["cache"]["misses"], 0);
    assert_eq!(second["seconds"]["tabulate"].as_f64().unwrap(), 0.0);
    let img2 = lustre::film::output::read(&out).unwrap();
    assert_eq!(
        img1.pixels, img2.pixels,
        "a cached table renders the same image"
    );
    // A different microsurface is a different table.
    std::fs::write(&scene, SCENE.replace("AMP", "0.06")).unwrap();
    run(&st);
    assert_eq!(stats(&st)["cache"]["misses"], 1);
}

#[test]
fn tabulate_writes_the_table_and_the_plot() {
    let dir = tempfile::tempdir().unwrap();
    let cache = dir.path().join("cache");
    let scene = write(dir.path(), "k.lua", &SCENE.replace("AMP", "0.05"));
    let exr = dir.path().join("t.exr");
    let png = dir.path().join("t.png");
    let o = lustre(
        &[
            "tabulate",
            scene.to_str().unwrap(),
            "--material",
            "m",
            "-o",
            exr.to_str().unwrap(),
            "--plot",
            png.to_str().unwrap(),
            "--plot-size",
            "64",
        ],
        &cache,
    );
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let t = lustre::film::output::read(&exr).unwrap();
    let meta: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(exr.with_extension("json")).unwrap())
            .unwrap();
    let len = |k: &str| meta[k].as_array().unwrap().len();
    let (nt, np) = (
        meta["incident"]["n_theta"].as_u64().unwrap() as usize,
        meta["incident"]["phi_nodes"].as_u64().unwrap() as usize,
    );
    assert_eq!(nt, 6);
    assert_eq!(
        (t.width as usize, t.height as usize),
        (np * len("s_x"), nt * len("s_y")),
        "one tile per incident node"
    );
    assert!(t
        .pixels
        .iter()
        .all(|p| p.is_finite() && p.min_element() >= 0.0));
    let p = lustre::film::output::read(&png).unwrap();
    let plot = lustre::cli::lobes::Layout::new(64, 4).size();
    assert_eq!(
        (p.width, p.height),
        plot,
        "4 panels of 64 pixels with axes and a colour bar"
    );
    let bad = lustre(
        &["tabulate", scene.to_str().unwrap(), "--material", "n"],
        &cache,
    );
    assert_eq!(bad.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&bad.stderr).contains("no material \"n\""));
}

#[test]
fn a_random_surfaces_key_counts_its_realizations_and_pins_its_seed() {
    // Realizations 1.. of a random surface are not hashed (nor generated on a hit): the key holds
    // realization 0's heights and the count. So the same scene hits, another count or another
    // seed misses.
    let dir = tempfile::tempdir().unwrap();
    let cache = dir.path().join("cache");
    let scene_with = |real: u32, seed: u32| {
        SCENE.replace(
            "microsurface = { type = \"grating\", amplitude = AMP, period = 2, size = 8 }",
            &format!(
                "realizations = {real}, microsurface = {{ type = \"gaussian\", sigma = 0.3, \
                 correlation = 1, size = 8, seed = {seed} }}"
            ),
        )
    };
    let out = dir.path().join("g.exr");
    let st = dir.path().join("s.json");
    let run = |real: u32, seed: u32| {
        let scene = write(dir.path(), "g.lua", &scene_with(real, seed));
        let o = lustre(
            &[
                "render",
                scene.to_str().unwrap(),
                "-o",
                out.to_str().unwrap(),
                "--quiet",
                "--stats",
                st.to_str().unwrap(),
            ],
            &cache,
        );
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        let s = stats(&st);
        (
            s["cache"]["hits"].as_u64().unwrap(),
            s["cache"]["misses"].as_u64().unwrap(),
            lustre::film::output::read(&out).unwrap().pixels,
        )
    };
    let (h, m, first) = run(4, 1);
    assert_eq!((h, m), (0, 1));
    let (h, m, again) = run(4, 1);
    assert_eq!((h, m), (1, 0), "the same surface and count hit");
    assert_eq!(first, again, "a cached table renders the same image");
    assert_eq!(run(5, 1).1, 1, "another realization count misses");
    assert_eq!(run(4, 2).1, 1, "another seed misses");
}
