//! The batch API: declaration order, templates, errors worded like plugin errors, the plan-time
//! key-path check, and declarations whose examples run.

use super::job::{finish, Spec};
use super::keys::{check_path, describe};
use super::*;
use crate::params::overrides::parse_path;

fn plan_in(dir: &Path, src: &str, args: &[(&str, &str)]) -> Result<Plan> {
    let p = dir.join("b.lua");
    std::fs::write(&p, src).unwrap();
    let args: Vec<(String, String)> = args
        .iter()
        .map(|(k, v)| (k.to_string(), v.to_string()))
        .collect();
    declare(&p, &args, Duration::from_secs(2))
}

fn plan(src: &str, args: &[(&str, &str)]) -> Result<Plan> {
    let dir = tempfile::tempdir().unwrap();
    plan_in(dir.path(), src, args)
}

fn err_in(dir: &Path, src: &str) -> String {
    match plan_in(dir, src, &[]) {
        Ok(_) => panic!("expected an error"),
        Err(e) => format!("{e:#}"),
    }
}

fn err(src: &str) -> String {
    match plan(src, &[]) {
        Ok(_) => panic!("expected an error"),
        Err(e) => format!("{e:#}"),
    }
}

/// A small scene with a plain table, plugins in a list and named materials.
const SCENE: &str = r#"
return {
  film = { width = 16, height = 12, spp = 1 },
  camera = { origin = {0, 1, 4}, target = {0, 0.5, 0}, fov = 40 },
  lights = { { type = "point", position = {2, 3, 2}, intensity = {10, 10, 10} } },
  materials = { steel = { type = "microfacet", alpha_u = 0.1, alpha_v = 0.3 } },
  shapes = {
    { type = "sphere", radius = 0.5, material = "steel",
      frame_map = { type = "stripes", count = 4 } },
  },
}
"#;

#[test]
fn sweeps_and_grids_declare_jobs_in_order() {
    let p = plan(
        r#"
local base = { scene = "s.lua", spp = 2, output = "out/{scene}_{alpha_u}_{alpha_v}.png" }
batch.grid(base, { {"materials.m.alpha_u", {0.1, 0.2}}, {"materials.m.alpha_v", {1, 2, 3}} })
local h = batch.sweep({ scene = "s.lua", output = "o/{fov}.exr", label = "fov {fov:.1}" },
                      "camera.fov", batch.range(30, 50, 3))
batch.sheet{ output = "o/sheet.png", jobs = h, columns = 2 }
batch.sheet{ output = "o/all.png" }
"#,
        &[],
    )
    .unwrap();
    assert_eq!(p.jobs.len(), 9);
    let outs: Vec<String> = p
        .jobs
        .iter()
        .map(|j| j.output.display().to_string())
        .collect();
    assert_eq!(outs[0], "out/s_0.1_1.png");
    assert_eq!(outs[1], "out/s_0.1_2.png");
    assert_eq!(outs[3], "out/s_0.2_1.png");
    assert_eq!(outs[6..], ["o/30.exr", "o/40.exr", "o/50.exr"]);
    assert_eq!(p.jobs[7].label, "fov 40.0");
    assert_eq!(p.jobs[4].label, "alpha_u=0.2 alpha_v=2");
    assert_eq!(p.sheets[0].jobs, [6, 7, 8]);
    assert_eq!(p.sheets[1].jobs.len(), 9);
    assert_eq!(p.sheets[1].columns, 3);
    assert_eq!(p.manifest, PathBuf::from("b.manifest.json"));
    assert_eq!(
        p.jobs[4].overrides().unwrap(),
        ["materials.m.alpha_u=0.2", "materials.m.alpha_v=2"]
    );
}

#[test]
fn a_grid_axis_map_is_taken_in_key_order() {
    let p = plan(
        r#"batch.grid({ scene = "s.lua", output = "{b}_{a}.png" }, { b = {1, 2}, a = {"x", "y"} })"#,
        &[],
    )
    .unwrap();
    let outs: Vec<String> = p
        .jobs
        .iter()
        .map(|j| j.output.display().to_string())
        .collect();
    assert_eq!(outs, ["1_x.png", "2_x.png", "1_y.png", "2_y.png"]);
}

#[test]
fn args_are_typed_and_must_be_read() {
    let src = r#"
local n = batch.args.n or 2
assert(type(n) == "number")
for i = 1, n do batch.job{ scene = "s.lua", output = "o" .. i .. (batch.args.ext or ".png") } end
"#;
    assert_eq!(plan(src, &[("n", "3")]).unwrap().jobs.len(), 3);
    assert_eq!(plan(src, &[]).unwrap().jobs.len(), 2);
    let e = match plan(src, &[("m", "3")]) {
        Err(e) => format!("{e:#}"),
        Ok(_) => panic!(),
    };
    assert!(e.contains("--arg m") && e.contains("reads: ext, n"), "{e}");
}

#[test]
fn mistakes_name_the_line() {
    let e = err("batch.job{ scene = 's.lua', outptu = 'x.png' }");
    assert!(e.contains("b.lua:1:") && e.contains("\"output\""), "{e}");
    let e = err("\n\nbatch.job{ scene = 's.lua', output = '{nope}.png' }");
    assert!(e.contains("b.lua:3:") && e.contains("nope"), "{e}");
    let e = err("batch.job{ scene = 's.lua', output = 'x.jpg' }");
    assert!(e.contains(".png or .exr"), "{e}");
    let e = err("batch.job{ scene = 's.lua' }\nbatch.job{ scene = 's.lua', name = 's_0' }");
    assert!(
        e.contains("b.lua:2: job 1") && e.contains("b.lua:1: job 0"),
        "{e}"
    );
    let e = err("batch.job{ scene = 's.lua', set = { ['a.b'] = function() end } }");
    assert!(e.contains("set[\"a.b\"]") && e.contains("function"), "{e}");
    let e = err("local x = nil\nx.y = 1");
    assert!(e.contains("b.lua:2:"), "{e}");
    assert!(err("-- nothing").contains("declares no jobs"));
    let e = err("batch.job{ scene = 's.lua' }\nbatch.sheet{ output = 's.png', jobs = {5} }");
    assert!(
        e.contains("b.lua:2:") && e.contains("no job with id 5"),
        "{e}"
    );
    let e = err("batch.args.x = 1");
    assert!(e.contains("read-only"), "{e}");
    let e = err("io.write('x')");
    assert!(e.contains("sandboxed"), "{e}");
    let e = err("batch.job{ scene = 's.lua' }\nbatch.compare(0, 0)");
    assert!(
        e.contains("b.lua:2:") && e.contains("inside a report"),
        "{e}"
    );
}

#[test]
fn errors_are_worded_like_plugin_errors() {
    // Unknown keys: the key, then the nearest declared names and all of them.
    let e = err("batch.job{ scene = 's.lua', outptu = 'x.png' }");
    assert!(
        e.contains("b.lua:1: batch.job: outptu: unknown key; did you mean \"output\"? (known: scene, set, params"),
        "{e}"
    );
    // A misspelt key is reported before the required key its absence leaves missing.
    let e = err("batch.job{ scen = 's.lua' }");
    assert!(
        e.contains("scen: unknown key; did you mean \"scene\""),
        "{e}"
    );
    // Values: the declared meaning and range.
    let e = err("batch.job{ scene = 's.lua', spp = 0 }");
    assert!(
        e.contains("batch.job: spp: samples per pixel, an integer in [1, 16777216]; got 0"),
        "{e}"
    );
    let e = err("batch.job{ output = 'x.png' }");
    assert!(
        e.contains("batch.job: scene: the scene file") && e.contains("; missing"),
        "{e}"
    );
    // Positional arguments are named, tables inside them get a key path.
    let e = err("batch.sweep({ scene = 's.lua', spp = -1 }, 'camera.fov', {1})");
    assert!(
        e.contains("b.lua:1: batch.sweep: base.spp: samples per pixel"),
        "{e}"
    );
    let e = err("batch.sweep({ scene = 's.lua' }, 'camera.fov', {})");
    assert!(
        e.contains("batch.sweep: values:") && e.contains("non-empty list"),
        "{e}"
    );
    let e = err("batch.range(0, 1, 0)");
    assert!(
        e.contains("batch.range: n: how many values, an integer in [1, 100000]; got 0"),
        "{e}"
    );
    let e = err("batch.logrange(0, 1, 3)");
    assert!(
        e.contains("batch.logrange: a: the first value, a number > 0; got 0"),
        "{e}"
    );
    let e = err("batch.job{ scene = 's.lua' }\nbatch.sheet{ output = 's.png', colums = 2 }");
    assert!(
        e.contains("b.lua:2: batch.sheet: colums: unknown key; did you mean \"columns\""),
        "{e}"
    );
    let e = err("batch.job{ scene = 's.lua' }\nbatch.report{ output = 'r.csv' }");
    assert!(
        e.contains("batch.report: rows:") && e.contains("missing"),
        "{e}"
    );
    let e = err("batch.manifest('m.json', 2)");
    assert!(
        e.contains("batch.manifest: expected at most 1 arguments (path), got 2"),
        "{e}"
    );
    let e = err("batch.grid({ scene = 's.lua' }, { {'camera.fov'} })");
    assert!(e.contains("batch.grid: axes[1][2]:"), "{e}");
}

#[test]
fn range_and_logrange_hit_both_ends() {
    let p = plan(
        "for _, x in ipairs(batch.logrange(0.01, 1, 3)) do batch.job{ scene = 's.lua', output = string.format('%g.png', x) } end",
        &[],
    )
    .unwrap();
    let outs: Vec<String> = p
        .jobs
        .iter()
        .map(|j| j.output.display().to_string())
        .collect();
    assert_eq!(outs, ["0.01.png", "0.1.png", "1.png"]);
    assert_eq!(values::spaced(30.0, 50.0, 3, false), [30.0, 40.0, 50.0]);
}

#[test]
fn scene_paths_are_relative_to_the_script() {
    let st = State {
        dir: PathBuf::from("scripts"),
        cwd: PathBuf::from("/nowhere"),
        ..State::default()
    };
    let sp = Spec {
        scene: "../scenes/metal.lua".into(),
        set: BTreeMap::new(),
        params: BTreeMap::new(),
        name: "{scene}_{id}".into(),
        label: None,
        output: "{name}.png".into(),
        spp: None,
        width: None,
        height: None,
        seed: 0,
    };
    let j = finish(sp, 4, &st, "x", "batch.job").unwrap();
    assert_eq!(j.scene, PathBuf::from("scenes/metal.lua"));
    assert_eq!(j.name, "metal_4");
    assert_eq!(j.output, PathBuf::from("metal_4.png"));
    assert_eq!(
        normalize(Path::new("./a/../../b/./c")),
        PathBuf::from("../b/c")
    );
}

/// The error of `path` in [`SCENE`], or `None` when it checks.
fn path_error(path: &str) -> Option<String> {
    let dir = tempfile::tempdir().unwrap();
    let scene = dir.path().join("scene.lua");
    std::fs::write(&scene, SCENE).unwrap();
    let (_, root) = describe(&scene, Duration::from_secs(2)).unwrap();
    let steps = parse_path(path).unwrap();
    check_path(&Value::Table(root), &steps).err()
}

#[test]
fn key_paths_are_checked_against_the_declarations() {
    for good in [
        "camera.fov",
        "camera.origin",
        "camera.origin[2]",
        "film.width",
        "integrator.max_depth",
        "materials.steel.alpha_u",
        "materials.steel.distribution",
        "materials.gold",
        "shapes[1].radius",
        "shapes[1].material",
        "shapes[1].to_world",
        "shapes[1].frame_map.count",
        "shapes[1].frame_map.resolution",
        "shapes[2]",
        "lights[1].intensity",
    ] {
        assert_eq!(path_error(good), None, "{good}");
    }
    let e = path_error("camera.fvo").unwrap();
    assert!(
        e.starts_with("camera.fvo: unknown key; did you mean \"fov\"?"),
        "{e}"
    );
    let e = path_error("materials.steel.alpah_u").unwrap();
    assert!(
        e.starts_with("materials.steel.alpah_u: unknown key; did you mean \"alpha_u\""),
        "{e}"
    );
    let e = path_error("materials.stel.alpha_u").unwrap();
    assert!(
        e.contains("materials.stel: no entry \"stel\" in materials; did you mean \"steel\""),
        "{e}"
    );
    let e = path_error("shapes[1].radious").unwrap();
    assert!(
        e.contains("shapes[1].radious: unknown key; did you mean \"radius\""),
        "{e}"
    );
    let e = path_error("shapes[1].frame_map.cuont").unwrap();
    assert!(e.contains("did you mean \"count\""), "{e}");
    let e = path_error("camera.fov.x").unwrap();
    assert!(
        e.starts_with("camera.fov: ") && e.contains("no key \"x\""),
        "{e}"
    );
    let e = path_error("flim.width").unwrap();
    assert!(e.contains("did you mean \"film\""), "{e}");
}

/// Every key path to every value of `v`, below `at`.
fn all_paths(v: &Value, at: &str, out: &mut Vec<String>) {
    let join = |k: &str| {
        if at.is_empty() {
            k.to_string()
        } else {
            format!("{at}.{k}")
        }
    };
    match v {
        Value::Table(t) => {
            for (k, x) in t {
                out.push(join(k));
                all_paths(x, &join(k), out);
            }
        }
        Value::List(l) => {
            for (i, x) in l.iter().enumerate() {
                let p = format!("{at}[{}]", i + 1);
                out.push(p.clone());
                all_paths(x, &p, out);
            }
        }
        _ => {}
    }
}

#[test]
fn every_key_path_of_every_shipped_scene_checks() {
    let mut checked = 0;
    for entry in std::fs::read_dir("scenes").unwrap() {
        let path = entry.unwrap().path();
        if path.extension().is_none_or(|e| e != "lua") {
            continue;
        }
        let (_, root) = describe(&path, Duration::from_secs(20)).unwrap();
        let root = Value::Table(root);
        let mut paths = Vec::new();
        all_paths(&root, "", &mut paths);
        for p in paths {
            let steps = parse_path(&p).unwrap();
            if let Err(e) = check_path(&root, &steps) {
                panic!("{}: {p}: {e}", path.display());
            }
            checked += 1;
        }
    }
    assert!(checked > 100, "only {checked} paths");
}

#[test]
fn a_bad_key_path_fails_the_plan_and_a_good_one_plans() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("scene.lua"), SCENE).unwrap();
    let good = r#"
batch.sweep({ scene = "scene.lua", output = "o/{fov}.png" }, "camera.fov", {30, 40})
batch.job { scene = "scene.lua", output = "o/m.png",
            set = { ["shapes[1].frame_map"] = { type = "weave" }, ["shapes[1].frame_map.tiles"] = 4 } }
batch.job { scene = "missing.lua", set = { ["camera.fvo"] = 1 } }
"#;
    assert_eq!(plan_in(dir.path(), good, &[]).unwrap().jobs.len(), 4);
    let bad = r#"
batch.job { scene = "scene.lua", output = "o/a.png" }
batch.sweep({ scene = "scene.lua", output = "o/{fvo}.png" },
            "camera.fvo", {30, 40})
"#;
    let e = err_in(dir.path(), bad);
    assert!(
        e.contains("b.lua:3: job 1 (scene_1): set: ")
            && e.contains("scene.lua: camera.fvo: unknown key; did you mean \"fov\"?"),
        "{e}"
    );
    let e = err_in(
        dir.path(),
        "batch.job { scene = 'scene.lua', set = { ['shapes[3].radius'] = 1 } }",
    );
    assert!(
        e.contains("shapes[3].radius") && e.contains("out of range"),
        "{e}"
    );
}

#[test]
fn the_api_is_declared_and_its_examples_run() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::create_dir_all(dir.path().join("scenes")).unwrap();
    std::fs::write(dir.path().join("scenes/metal.lua"), SCENE).unwrap();
    let names: Vec<&str> = BATCH.functions.iter().map(|f| f.name).collect();
    for f in BATCH.functions {
        assert!(!f.doc.is_empty() && !f.example.is_empty(), "{}", f.name);
        assert!(
            f.example.contains(f.name),
            "{}: the example does not call it",
            f.name
        );
        for a in f.args.iter().chain(f.returns) {
            assert!(!a.doc.is_empty(), "{}: {}", f.name, a.name);
        }
        // Each example runs in a script that has a job, a handle list and results.
        let script = format!(
            "local handles = {{ batch.job {{ scene = '../scenes/metal.lua', output = 'x/{{id}}.png' }} }}\n\
             local results = {{ {{ id = 0 }} }}\n\
             if {:?} == 'batch.compare' then return end\n{}\n",
            f.name, f.example
        );
        std::fs::create_dir_all(dir.path().join("scripts")).unwrap();
        plan_in(&dir.path().join("scripts"), &script, &[])
            .unwrap_or_else(|e| panic!("{}: {e:#}", f.name));
    }
    for n in [
        "batch.job",
        "batch.sweep",
        "batch.grid",
        "batch.sheet",
        "batch.report",
    ] {
        assert!(names.contains(&n), "{n}");
    }
    for t in BATCH.tables {
        for p in t.params {
            assert!(!p.doc.is_empty(), "{}.{}", t.name, p.name);
        }
    }
}
