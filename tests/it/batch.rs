//! `lustre batch` end to end: the manifest and a contact sheet with the right cells, shards that
//! together render every job exactly once with outputs identical to a one-machine run, reruns
//! that render nothing (and resume after a crash), failures that are contained and reported,
//! reports, Kirchhoff tables tabulated once per sweep, and clear errors for bad input.

use crate::common;
use common::write;
use serde_json::Value;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

/// A 32 × 24 sphere on a floor, 2 spp: fast, and every camera sees something different.
const SCENE: &str = r#"
return {
  film = { width = 32, height = 24, spp = 2 },
  camera = { origin = {0, 1, 4}, target = {0, 0.5, 0}, fov = 40 },
  lights = { { type = "constant", radiance = {0.6, 0.6, 0.7} },
             { type = "point", position = {2, 3, 2}, intensity = {10, 10, 10} } },
  materials = {
    floor = { type = "lambert", reflectance = {0.4, 0.4, 0.4} },
    steel = { type = "microfacet", alpha_u = 0.1, alpha_v = 0.3 },
  },
  shapes = {
    { type = "rectangle", to_world = { {scale = 4}, {rotate = {1, 0, 0, -90}} }, material = "floor" },
    { type = "sphere", radius = 0.5, center = {0, 0.5, 0}, material = "steel",
      to_world = { {rotate = {1, 0, 0, -90}}, {translate = {0, 0.5, 0}} } },
  },
}
"#;

/// A camera orbit over six angles and a roughness sweep over three values, with a sheet of each.
const SWEEP: &str = r#"
local jobs = {}
for i = 0, 5 do
  local t = math.rad(60 * i)
  jobs[#jobs + 1] = batch.job { scene = "scene.lua", params = { angle = 60 * i },
    set = { ["camera.origin"] = { 4 * math.sin(t), 1.5, 4 * math.cos(t) } },
    output = "out/orbit_{angle:03}.png", label = "{angle}°" }
end
local rough = batch.sweep({ scene = "scene.lua", spp = 3, output = "out/rough_{alpha_u}.exr" },
                          "materials.steel.alpha_u", { 0.05, 0.2, 0.6 })
batch.sheet { jobs = jobs, columns = 4, output = "out/orbit.png", title = "orbit" }
batch.sheet { jobs = rough, output = "out/rough.png" }
batch.manifest("out/sweep.json")
"#;

fn lustre(dir: &Path, args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_lustre"))
        .args(args)
        .current_dir(dir)
        .env("LUSTRE_CACHE", dir.join("cache"))
        .output()
        .unwrap()
}

fn ok(o: &Output) {
    assert!(
        o.status.success(),
        "exit {:?}\n{}",
        o.status.code(),
        String::from_utf8_lossy(&o.stderr)
    );
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

fn json(path: &Path) -> Value {
    serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap()
}

/// A folder with the scene and the batch script.
fn project(script: &str) -> tempfile::TempDir {
    let dir = tempfile::tempdir().unwrap();
    write(dir.path(), "scene.lua", SCENE);
    write(dir.path(), "b.lua", script);
    dir
}

/// Every rendered file under `dir/out` (images and sheets, not stamps or manifests), with bytes.
fn outputs(dir: &Path) -> Vec<(String, Vec<u8>)> {
    let mut v: Vec<(String, Vec<u8>)> = std::fs::read_dir(dir.join("out"))
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| matches!(p.extension().and_then(|e| e.to_str()), Some("png" | "exr")))
        .filter(|p| !p.file_name().unwrap().to_string_lossy().starts_with('.'))
        .map(|p| {
            (
                p.file_name().unwrap().to_string_lossy().into_owned(),
                std::fs::read(&p).unwrap(),
            )
        })
        .collect();
    v.sort();
    v
}

fn ids_with_status(m: &Value, status: &str) -> Vec<u64> {
    m["jobs"]
        .as_array()
        .unwrap()
        .iter()
        .filter(|j| j["status"] == status)
        .map(|j| j["id"].as_u64().unwrap())
        .collect()
}

#[test]
fn a_sweep_writes_the_manifest_and_a_sheet_with_the_right_cells() {
    // Five jobs that see only a constant environment of known radiance: uniform images whose
    // colours identify them on the sheet.
    let dir = project(
        r#"
local h = {}
for i, r in ipairs({0.05, 0.2, 0.35, 0.5, 0.8}) do
  h[i] = batch.job { scene = "scene.lua", name = "c" .. i, params = { r = r },
    set = { ["lights"] = { { type = "constant", radiance = { r, 1 - r, 0.5 } } },
            ["shapes"] = {} },
    output = "out/{name}.png", label = "r={r}" }
end
batch.sheet { jobs = { h[5], h[4], h[3], h[2], h[1] }, columns = 2, output = "out/sheet.png" }
batch.manifest("out/m.json")
"#,
    );
    let o = lustre(dir.path(), &["batch", "b.lua", "--quiet"]);
    ok(&o);
    let m = json(&dir.path().join("out/m.json"));
    assert_eq!(m["summary"]["jobs"], 5);
    assert_eq!(m["summary"]["rendered"], 5);
    let jobs = m["jobs"].as_array().unwrap();
    let rs = [0.05, 0.2, 0.35, 0.5, 0.8];
    for (i, j) in jobs.iter().enumerate() {
        assert_eq!(j["id"], i);
        assert_eq!(j["status"], "rendered");
        assert_eq!(j["output"], format!("out/c{}.png", i + 1));
        assert_eq!(j["params"]["r"], rs[i]);
        assert_eq!(j["record"]["samples"], 32 * 24 * 2);
        assert!(j["record"]["seconds"]["render"].as_f64().unwrap() >= 0.0);
        assert_eq!(j["hash"].as_str().unwrap().len(), 64);
    }
    let srgb8 = |x: f32| (lustre::film::output::srgb_encode(x) * 255.0 + 0.5) as u8;
    let sheet = image::open(dir.path().join("out/sheet.png"))
        .unwrap()
        .to_rgb8();
    let s = &m["sheets"][0];
    assert_eq!(s["status"], "composed");
    assert_eq!(
        (s["width"].as_u64().unwrap(), s["height"].as_u64().unwrap()),
        (sheet.width() as u64, sheet.height() as u64)
    );
    let cells = s["cells"].as_array().unwrap();
    assert_eq!(cells.len(), 5);
    let mut last = (0, 0);
    for (k, c) in cells.iter().enumerate() {
        let job = c["job"].as_u64().unwrap() as usize;
        assert_eq!(job, 4 - k, "cells in the order listed");
        let r = rs[job] as f32;
        let (x, y, w, h) = ["x", "y", "w", "h"]
            .map(|f| c[f].as_u64().unwrap() as u32)
            .into();
        assert_eq!(w * 3, h * 4, "the outputs' aspect");
        // Every thumbnail pixel is the job's colour.
        let want = [srgb8(r), srgb8(1.0 - r), srgb8(0.5)];
        for (px, py) in [(x, y), (x + w - 1, y + h - 1), (x + w / 2, y + h / 2)] {
            let got = sheet.get_pixel(px, py).0;
            for ch in 0..3 {
                assert!(
                    got[ch].abs_diff(want[ch]) <= 1,
                    "cell {k} at ({px},{py}): {got:?} vs {want:?}"
                );
            }
        }
        // Row-major layout, two columns.
        if k % 2 == 1 {
            assert!(
                x > last.0 && y == last.1,
                "cell {k} to the right of cell {}",
                k - 1
            );
        } else if k > 0 {
            assert!(y > last.1, "cell {k} starts a new row");
        }
        last = (x, y);
        // A label in the strip below the thumbnail: light text on the dark background.
        let ly = c["label_y"].as_u64().unwrap() as u32;
        let ink = (ly..ly + 12)
            .flat_map(|yy| (x..x + w).map(move |xx| (xx, yy)))
            .filter(|&(xx, yy)| sheet.get_pixel(xx, yy).0[0] > 200)
            .count();
        assert!(ink > 10, "cell {k} has a label");
        assert_eq!(c["label"], format!("r={}", rs[job]));
    }
}

#[test]
fn shards_together_render_every_job_once_and_match_one_machine() {
    let one = project(SWEEP);
    ok(&lustre(one.path(), &["batch", "b.lua", "--quiet"]));
    let whole = json(&one.path().join("out/sweep.json"));
    assert_eq!(whole["summary"]["rendered"], 9);
    // In one run the orbit builds the scene once: the other camera positions rebuild nothing.
    let built: Vec<usize> = whole["jobs"].as_array().unwrap()[..6]
        .iter()
        .map(|j| j["record"]["parts"]["built"].as_object().unwrap().len())
        .collect();
    assert!(built[0] > 0, "{}", whole["jobs"][0]["record"]["parts"]);
    assert_eq!(built[1..], [0; 5]);

    let n = 4;
    let split = project(SWEEP);
    let mut dry = Vec::new();
    let mut rendered = Vec::new();
    for i in 0..n {
        let shard = format!("{i}/{n}");
        let o = lustre(
            split.path(),
            &["batch", "b.lua", "--shard", &shard, "--dry-run"],
        );
        ok(&o);
        for line in String::from_utf8(o.stdout).unwrap().lines() {
            let v: Value = serde_json::from_str(line).unwrap();
            assert_eq!(v["shard"], i);
            assert_eq!(v["up_to_date"], false);
            dry.push(v["id"].as_u64().unwrap());
        }
        ok(&lustre(
            split.path(),
            &["batch", "b.lua", "--shard", &shard, "--quiet"],
        ));
        let m = json(
            &split
                .path()
                .join(format!("out/sweep.shard-{i}-of-{n}.json")),
        );
        assert_eq!(m["shard"]["index"], i);
        let ids = ids_with_status(&m, "rendered");
        assert!(ids.iter().all(|id| id % n == i), "shard {i}: {ids:?}");
        rendered.extend(ids);
    }
    dry.sort();
    rendered.sort();
    assert_eq!(
        dry,
        (0..9).collect::<Vec<_>>(),
        "dry runs list each job once"
    );
    assert_eq!(
        rendered,
        (0..9).collect::<Vec<_>>(),
        "shards render each job once"
    );
    // The last shard found every cell present and composed the sheets: everything is
    // byte-identical to the one-machine run (outputs and sheets).
    let (a, b) = (outputs(one.path()), outputs(split.path()));
    assert_eq!(a.len(), 11, "9 images and 2 sheets");
    assert_eq!(
        a.iter().map(|x| &x.0).collect::<Vec<_>>(),
        b.iter().map(|x| &x.0).collect::<Vec<_>>()
    );
    for ((name, x), (_, y)) in a.iter().zip(&b) {
        assert!(
            x == y,
            "{name} differs between the sharded and the one-machine run"
        );
    }
    // A final unsharded run is the merge step: nothing to render, the full manifest, with the
    // measurements of the shards that rendered each job.
    ok(&lustre(split.path(), &["batch", "b.lua", "--quiet"]));
    let merged = json(&split.path().join("out/sweep.json"));
    assert_eq!(merged["summary"]["up_to_date"], 9);
    assert_eq!(merged["summary"]["rendered"], 0);
    assert!(merged["jobs"][3]["record"]["rays"].as_u64().unwrap() > 0);
    assert_eq!(merged["sheets"][0]["status"], "up_to_date");
}

#[test]
fn a_sheet_waits_for_cells_of_other_shards() {
    let dir = project(SWEEP);
    ok(&lustre(
        dir.path(),
        &["batch", "b.lua", "--shard", "0/2", "--quiet"],
    ));
    let m = json(&dir.path().join("out/sweep.shard-0-of-2.json"));
    assert_eq!(m["sheets"][0]["status"], "waiting");
    assert_eq!(m["sheets"][0]["missing_jobs"], serde_json::json!([1, 3, 5]));
    assert!(!dir.path().join("out/orbit.png").exists());
    ok(&lustre(
        dir.path(),
        &["batch", "b.lua", "--shard", "1/2", "--quiet"],
    ));
    let m = json(&dir.path().join("out/sweep.shard-1-of-2.json"));
    assert_eq!(m["sheets"][0]["status"], "composed");
    assert!(dir.path().join("out/orbit.png").exists());
}

#[test]
fn a_rerun_renders_nothing_and_a_crashed_batch_resumes() {
    let dir = project(SWEEP);
    let d = dir.path();
    ok(&lustre(d, &["batch", "b.lua", "--quiet"]));
    let first = outputs(d);
    let o = lustre(d, &["batch", "b.lua"]);
    ok(&o);
    let m = json(&d.join("out/sweep.json"));
    assert_eq!(m["summary"]["rendered"], 0);
    assert_eq!(m["summary"]["up_to_date"], 9);
    assert!(
        stderr(&o).contains("9 jobs: 0 rendered, 9 up to date"),
        "{}",
        stderr(&o)
    );
    assert_eq!(outputs(d), first);
    // A lost output (a crash before it was written) and a damaged one render again, alone.
    std::fs::remove_file(d.join("out/orbit_120.png")).unwrap();
    std::fs::write(d.join("out/rough_0.2.exr"), b"truncated").unwrap();
    ok(&lustre(d, &["batch", "b.lua", "--quiet"]));
    let m = json(&d.join("out/sweep.json"));
    assert_eq!(ids_with_status(&m, "rendered"), [2, 7]);
    assert_eq!(outputs(d), first, "the same bytes again");
    // An edited scene renders everything again; --force does too.
    std::fs::write(
        d.join("scene.lua"),
        SCENE.replace("0.6, 0.6, 0.7", "0.6, 0.6, 0.8"),
    )
    .unwrap();
    ok(&lustre(d, &["batch", "b.lua", "--quiet"]));
    assert_eq!(json(&d.join("out/sweep.json"))["summary"]["rendered"], 9);
    ok(&lustre(d, &["batch", "b.lua", "--quiet", "--force"]));
    assert_eq!(json(&d.join("out/sweep.json"))["summary"]["rendered"], 9);
    // The dry run sees it all up to date.
    let o = lustre(d, &["batch", "b.lua", "--dry-run"]);
    let lines: Vec<Value> = String::from_utf8(o.stdout)
        .unwrap()
        .lines()
        .map(|l| serde_json::from_str(l).unwrap())
        .collect();
    assert_eq!(lines.len(), 9);
    assert!(lines.iter().all(|l| l["up_to_date"] == true));
}

#[test]
fn a_failing_job_is_reported_and_the_rest_finish() {
    let dir = project(
        r#"
batch.job { scene = "scene.lua", output = "out/a.png" }
batch.job { scene = "scene.lua", output = "out/range.png", set = { ["materials.steel.alpha_u"] = -1 } }
batch.job { scene = "scene.lua", output = "out/b.png", set = { ["camera.fov"] = 30 } }
batch.job { scene = "scene.lua", output = "out/type.png", set = { ["camera.fov"] = "wide" } }
batch.job { scene = "scene.lua", output = "out/range2.png", set = { ["film.spp"] = 0 } }
batch.job { scene = "missing.lua", output = "out/missing.png" }
batch.job { scene = "scene.lua", output = "out/c.png", set = { ["camera.fov"] = 50 } }
batch.sheet { output = "out/sheet.png" }
batch.manifest("out/m.json")
"#,
    );
    let d = dir.path();
    let o = lustre(d, &["batch", "b.lua"]);
    let err = stderr(&o);
    assert_eq!(o.status.code(), Some(1), "{err}");
    assert!(!err.contains("panicked"), "{err}");
    assert!(err.contains("4 of 7 jobs failed"), "{err}");
    assert!(
        err.contains("materials.steel.alpha_u") && err.contains("-1"),
        "{err}"
    );
    assert!(
        err.contains("camera.fov") && err.contains("\"wide\""),
        "{err}"
    );
    assert!(err.contains("film.spp") && err.contains("got 0"), "{err}");
    assert!(err.contains("missing.lua: scene file not found"), "{err}");
    for f in ["a", "b", "c"] {
        assert!(d.join(format!("out/{f}.png")).exists(), "{f}");
    }
    let m = json(&d.join("out/m.json"));
    assert_eq!(ids_with_status(&m, "rendered"), [0, 2, 6]);
    assert_eq!(ids_with_status(&m, "failed"), [1, 3, 4, 5]);
    assert!(m["jobs"][1]["error"].as_str().unwrap().contains("alpha_u"));
    assert_eq!(m["sheets"][0]["status"], "composed_with_failures");
    // The failed jobs are tried again on the next run; the good ones are not.
    let o = lustre(d, &["batch", "b.lua", "--quiet"]);
    assert_eq!(o.status.code(), Some(1));
    let m = json(&d.join("out/m.json"));
    assert_eq!(ids_with_status(&m, "up_to_date"), [0, 2, 6]);
    assert_eq!(ids_with_status(&m, "failed"), [1, 3, 4, 5]);
}

#[test]
fn a_bad_key_path_stops_the_batch_when_it_is_planned() {
    let cases: &[(&str, &[&str])] = &[
        (
            "camera.fvo",
            &["job 1 (scene_1): set: scene.lua: camera.fvo: unknown key; did you mean \"fov\"?"],
        ),
        (
            "materials.steel.alpah_u",
            &["materials.steel.alpah_u: unknown key", "\"alpha_u\""],
        ),
        (
            "materials.stel.alpha_u",
            &["materials.stel", "did you mean \"steel\""],
        ),
        ("shapes[0].radius", &["shapes[0].radius", "start at 1"]),
        ("shapes[5].radius", &["shapes[5].radius", "out of range"]),
    ];
    for (path, wants) in cases {
        let dir = project(&format!(
            "batch.job {{ scene = 'scene.lua', output = 'out/a.png' }}\n\
             batch.job {{ scene = 'scene.lua', output = 'out/b.png', set = {{ [{path:?}] = 1 }} }}"
        ));
        for args in [&["batch", "b.lua", "--dry-run"][..], &["batch", "b.lua"]] {
            let o = lustre(dir.path(), args);
            let err = stderr(&o);
            assert_eq!(o.status.code(), Some(1), "{path}: {err}");
            assert!(err.contains("b.lua:2: "), "{path}: the line: {err}");
            for w in *wants {
                assert!(err.contains(w), "{path}: {w:?} not in {err}");
            }
            assert!(o.stdout.is_empty(), "{path}: no job listed");
            assert!(!dir.path().join("out").exists(), "{path}: nothing rendered");
        }
    }
    // A good path plans, and a path inside a plugin set by an earlier override checks against it.
    let dir = project(
        "batch.job { scene = 'scene.lua', output = 'out/a.png', set = { ['camera.fov'] = 30,\n\
           ['shapes[2].frame_map'] = { type = 'stripes' }, ['shapes[2].frame_map.count'] = 4 } }",
    );
    let o = lustre(dir.path(), &["batch", "b.lua", "--dry-run"]);
    ok(&o);
    assert_eq!(String::from_utf8_lossy(&o.stdout).lines().count(), 1);
}

#[test]
fn bad_input_is_a_clear_error_not_a_panic() {
    let cases: &[(&str, &[&str], &[&str])] = &[
        (
            "batch.job { scene = 'scene.lua' }\n\nlocal x = nil + 1",
            &[],
            &["b.lua:3:", "arithmetic"],
        ),
        (
            "batch.job { scene = 'scene.lua', sppp = 2 }",
            &[],
            &["b.lua:1:", "sppp", "\"spp\""],
        ),
        (
            "batch.job { scene = 'scene.lua', output = 'o/{alpha}.png' }",
            &[],
            &["b.lua:1:", "alpha"],
        ),
        (
            "batch.job { scene = 'scene.lua' }",
            &["--shard", "2/2"],
            &["--shard 2/2", "0..=1"],
        ),
        (
            "batch.job { scene = 'scene.lua' }",
            &["--shard", "x"],
            &["--shard x", "I/N"],
        ),
        (
            "batch.job { scene = 'scene.lua' }",
            &["--arg", "n=2"],
            &["--arg n", "never reads"],
        ),
        (
            "batch.job { scene = 'scene.lua' }",
            &["--arg", "n"],
            &["--arg n", "KEY=VALUE"],
        ),
        (
            "while true do end",
            &["--time-limit", "0.2"],
            &["b.lua:1:", "time limit"],
        ),
        ("os.exit(1)", &[], &["b.lua:1:", "'os' is not available"]),
        (
            "batch.sweep({ scene = 'scene.lua' }, 'camera.fov', {})",
            &[],
            &["b.lua:1:", "non-empty list"],
        ),
    ];
    for (script, args, wants) in cases {
        let dir = project(script);
        let mut a = vec!["batch", "b.lua"];
        a.extend_from_slice(args);
        let o = lustre(dir.path(), &a);
        let err = stderr(&o);
        assert_eq!(o.status.code(), Some(1), "{script}: {err}");
        assert!(!err.contains("panicked"), "{err}");
        for w in *wants {
            assert!(err.contains(w), "{script} {args:?}: {w:?} not in {err}");
        }
        assert!(!dir.path().join("out").exists(), "nothing rendered");
    }
    let o = lustre(Path::new("."), &["batch", "no/such/script.lua"]);
    assert_eq!(o.status.code(), Some(1));
    assert!(stderr(&o).contains("no/such/script.lua: batch script not found"));
}

#[test]
fn a_report_compares_outputs_against_a_reference() {
    let dir = project(
        r#"
local ref = batch.job { scene = "scene.lua", spp = 16, output = "out/ref.exr", name = "ref" }
local same = batch.job { scene = "scene.lua", spp = 16, output = "out/same.exr", name = "same" }
local rough = batch.sweep({ scene = "scene.lua", spp = 16, output = "out/a_{alpha_u}.exr" },
                          "materials.steel.alpha_u", { 0.1, 0.4 })
batch.report { output = "out/err.csv", columns = { "name", "rmse", "spp", "seconds" },
  rows = function(results)
    local rows = {}
    for _, r in ipairs(results) do
      local e = batch.compare(r, ref)
      rows[#rows + 1] = { name = r.name, rmse = e.rmse, spp = r.spp, seconds = r.seconds.render }
    end
    return rows
  end }
"#,
    );
    let d = dir.path();
    let o = lustre(d, &["batch", "b.lua", "--quiet"]);
    ok(&o);
    let csv = std::fs::read_to_string(d.join("out/err.csv")).unwrap();
    let rows: Vec<Vec<&str>> = csv.lines().map(|l| l.split(',').collect()).collect();
    assert_eq!(rows[0], ["name", "rmse", "spp", "seconds"]);
    assert_eq!(rows.len(), 5);
    let rmse = |i: usize| rows[i][1].parse::<f64>().unwrap();
    assert_eq!(rmse(1), 0.0, "the reference against itself");
    assert_eq!(rmse(2), 0.0, "the same job renders the same image");
    assert_eq!(
        rmse(3),
        0.0,
        "alpha_u = 0.1 is the scene's own value: {csv}"
    );
    assert!(rmse(4) > 1e-3, "alpha_u = 0.4 differs: {csv}");
    let read = |f: &str| lustre::film::output::read(&d.join(f)).unwrap();
    let e = lustre::batch::compare::error(&read("out/a_0.4.exr"), &read("out/ref.exr")).unwrap();
    assert!(
        (rmse(4) - e.rmse).abs() <= 1e-12 * e.rmse.max(1.0),
        "{csv} vs {}",
        e.rmse
    );
    assert_eq!(rows[1][2], "16");
    assert!(String::from_utf8_lossy(&o.stdout).contains("out/err.csv"));
}

#[test]
fn a_camera_sweep_tabulates_its_kirchhoff_table_once() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    write(
        d,
        "k.lua",
        r#"
return {
  film = { width = 24, height = 16, spp = 2 },
  camera = { origin = {0, 0, 4}, target = {0, 0, 0}, fov = 40 },
  lights = { { type = "constant", radiance = 1 } },
  materials = { m = { type = "kirchhoff", incident = {6, 16}, lobe = 16,
    microsurface = { type = "grating", amplitude = 0.05, period = 2, size = 8 } } },
  shapes = { { type = "sphere", material = "m" } },
}"#,
    );
    write(
        d,
        "b.lua",
        r#"
for i = 0, 7 do
  local t = math.rad(45 * i)
  batch.job { scene = "k.lua", set = { ["camera.origin"] = { 4 * math.sin(t), 0, 4 * math.cos(t) } },
              output = "out/cam_{id}.png" }
end
-- The diffuse base is not part of the table: the material is rebuilt, its table found in memory.
batch.sweep({ scene = "k.lua", output = "out/d_{diffuse}.png" }, "materials.m.diffuse", { 0.1, 0.2, 0.3 })
batch.manifest("out/m.json")
"#,
    );
    ok(&lustre(d, &["batch", "b.lua", "--quiet"]));
    let m = json(&d.join("out/m.json"));
    assert_eq!(m["cache"]["misses"], 1, "tabulated once: {}", m["cache"]);
    assert_eq!(m["cache"]["memory_hits"], 3, "{}", m["cache"]);
    assert_eq!(m["cache"]["hits"], 3, "{}", m["cache"]);
    let jobs = m["jobs"].as_array().unwrap();
    assert_eq!(jobs[0]["record"]["cache"]["misses"], 1);
    for j in &jobs[1..8] {
        let parts = &j["record"]["parts"];
        assert_eq!(
            parts["built"],
            serde_json::json!({}),
            "a camera move builds nothing"
        );
        assert!(
            parts["reused"]["material"].as_u64().unwrap() >= 1,
            "{parts}"
        );
        assert_eq!(j["record"]["cache"]["misses"], 0);
    }
    for j in &jobs[8..] {
        assert_eq!(j["record"]["parts"]["built"]["material"], 1);
        assert_eq!(j["record"]["cache"]["memory_hits"], 1);
    }
    // The same images as eight separate `lustre render` runs.
    for (i, j) in jobs.iter().enumerate().step_by(3) {
        let mut args = vec![
            "render".to_string(),
            "k.lua".into(),
            "-o".into(),
            format!("r{i}.png"),
            "--quiet".into(),
        ];
        for o in j["overrides"].as_array().unwrap() {
            args.push("--set".into());
            args.push(o.as_str().unwrap().into());
        }
        let a: Vec<&str> = args.iter().map(String::as_str).collect();
        ok(&lustre(d, &a));
        let out = PathBuf::from(j["output"].as_str().unwrap());
        assert_eq!(
            std::fs::read(d.join(format!("r{i}.png"))).unwrap(),
            std::fs::read(d.join(out)).unwrap(),
            "job {i}"
        );
    }
}
