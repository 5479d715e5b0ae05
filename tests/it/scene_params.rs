//! Scene parameters (`lustre.params`): one declared value drives several places of a scene; it
//! is set by `--param` (render, `lustre params`), by a batch job's `params` where a name
//! matches, and reaches the per-thread Lua VMs of exact maps; bad values and unknown names are
//! errors that name the file and line or the parameter.

use crate::common::write;
use lustre::load::{load, LoadOptions};
use lustre::math::Vec2;
use lustre::script::scene_params::Given;
use std::process::Command;

/// A cloth whose weave tiles and warp colour are parameters, used by the frame map and by an
/// exact Lua colour map (which runs in per-thread VMs rebuilt from the scene).
const SCENE: &str = r#"
local P = lustre.params {
  tiles = { default = 2, min = 1, max = 50, doc = "weave repeats" },
  warp = { default = {0.6, 0.1, 0.1}, min = 0, max = 1, doc = "warp colour" },
  shade = { default = 0.25, min = 0, max = 1 },
}
return {
  film = { width = 8, height = 8, spp = 1 },
  camera = { origin = {0, 0, 3} },
  lights = { { type = "point", position = {0, 0, 3}, intensity = {5, 5, 5} } },
  materials = {
    cloth = { type = "lambert", reflectance = { type = "yarn", warp = P.warp, weft = {0.1, 0.1, 0.5} } },
    lua = { type = "lambert", reflectance = { fn = function(u, v) return P.shade, P.shade, P.shade end,
                                              mode = "exact" } },
  },
  shapes = {
    { type = "rectangle", material = "cloth",
      frame_map = { type = "weave", pattern = "plain", tiles = {P.tiles, P.tiles} } },
    { type = "sphere", material = "lua", center = {0, 0, -5}, radius = 0.5 },
  },
}
"#;

fn given(specs: &[&str]) -> Vec<Given> {
    specs
        .iter()
        .map(|s| Given::parse(s, true).unwrap())
        .collect()
}

fn opts(specs: &[&str]) -> LoadOptions {
    LoadOptions {
        params: given(specs),
        ..LoadOptions::default()
    }
}

#[test]
fn one_parameter_drives_the_weave_and_its_colours() {
    let dir = tempfile::tempdir().unwrap();
    let scene = write(dir.path(), "scene.lua", SCENE);
    let albedo = |l: &lustre::load::Loaded, shape: usize, uv: Vec2| {
        let m = &l.scene.materials[l.scene.shape_material[shape] as usize];
        m.albedo(uv).to_array()
    };
    // Defaults: 2 plain repeats, so the cell (0, 0) of 4 × 4 has the warp on top.
    let l = load(&scene, &LoadOptions::default()).unwrap();
    assert_eq!(albedo(&l, 0, Vec2::new(0.125, 0.125)), [0.6, 0.1, 0.1]);
    assert_eq!(albedo(&l, 0, Vec2::new(0.375, 0.125)), [0.1, 0.1, 0.5]);
    let names: Vec<&str> = l.scene_params.iter().map(|d| d.name.as_str()).collect();
    assert_eq!(names, ["shade", "tiles", "warp"]);
    assert!(l.scene_params.iter().all(|d| !d.given));
    // tiles = 4: the yarn map follows (cell (1, 0) of 8 × 8 is now the weft); warp recoloured.
    let l = load(&scene, &opts(&["tiles=4", "warp={0.2, 0.7, 0.2}"])).unwrap();
    assert_eq!(albedo(&l, 0, Vec2::new(0.0625, 0.0625)), [0.2, 0.7, 0.2]);
    assert_eq!(albedo(&l, 0, Vec2::new(0.1875, 0.0625)), [0.1, 0.1, 0.5]);
    let tiles = l.scene_params.iter().find(|d| d.name == "tiles").unwrap();
    assert!(tiles.given && tiles.value == "4" && tiles.default == "2");
    assert_eq!((tiles.min, tiles.max), (Some(1.0), Some(50.0)));
    // The exact Lua map runs in VMs made from the scene again on other threads: they see the
    // given value too, not the default.
    let l = load(&scene, &opts(&["shade=0.75"])).unwrap();
    let here = albedo(&l, 1, Vec2::new(0.3, 0.3));
    let there = std::thread::scope(|s| {
        s.spawn(|| albedo(&l, 1, Vec2::new(0.3, 0.3)))
            .join()
            .unwrap()
    });
    assert_eq!(here, [0.75; 3]);
    assert_eq!(there, [0.75; 3]);
}

#[test]
fn bad_values_and_unknown_names_are_clear_errors() {
    let dir = tempfile::tempdir().unwrap();
    let scene = write(dir.path(), "scene.lua", SCENE);
    let err = |specs: &[&str]| format!("{:#}", load(&scene, &opts(specs)).err().expect("an error"));
    let e = err(&["tiles=500"]);
    assert!(
        e.contains("scene.lua:2: --param tiles=500: outside [1, 50] (weave repeats)"),
        "{e}"
    );
    let e = err(&["tiles=many"]);
    assert!(
        e.contains("--param tiles=many: expected a number (the default is 2)"),
        "{e}"
    );
    let e = err(&["warp={1, 0}"]);
    assert!(e.contains("expected a list of 3 numbers"), "{e}");
    let e = err(&["tile=3"]);
    assert!(
        e.contains("--param tile:")
            && e.contains("declares no parameter named 'tile'")
            && e.contains("did you mean \"tiles\""),
        "{e}"
    );
    assert!(Given::parse("tiles", true)
        .unwrap_err()
        .contains("expected NAME=VALUE"));
    // Declarations are checked where they are written.
    let bad = write(
        dir.path(),
        "bad.lua",
        "local P = lustre.params { n = { default = 5, max = 2 } }\nreturn {}",
    );
    let e = format!("{:#}", load(&bad, &LoadOptions::default()).err().unwrap());
    assert!(
        e.contains("bad.lua:1: lustre.params: n.default: 5 is outside [-inf, 2]"),
        "{e}"
    );
    let bad = write(
        dir.path(),
        "bad2.lua",
        "local P = lustre.params { n = { defualt = 5 } }\nreturn {}",
    );
    let e = format!("{:#}", load(&bad, &LoadOptions::default()).err().unwrap());
    assert!(e.contains("n.defualt: unknown key"), "{e}");
}

#[test]
fn lustre_params_lists_them_and_batch_jobs_set_them_by_name() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    write(d, "scene.lua", SCENE);
    let lustre = |args: &[&str]| {
        let o = Command::new(env!("CARGO_BIN_EXE_lustre"))
            .args(args)
            .current_dir(d)
            .env("LUSTRE_CACHE", "off")
            .output()
            .unwrap();
        assert!(
            o.status.success(),
            "{args:?}: {}",
            String::from_utf8_lossy(&o.stderr)
        );
        String::from_utf8(o.stdout).unwrap()
    };
    let text = lustre(&["params", "scene.lua", "--param", "tiles=7"]);
    assert!(text.contains("3 parameters"), "{text}");
    assert!(
        text.contains("tiles") && text.contains("number in [1, 50], default 2  value 7 (given)"),
        "{text}"
    );
    assert!(text.contains("weave repeats"), "{text}");
    let json: serde_json::Value =
        serde_json::from_str(&lustre(&["params", "scene.lua", "--json"])).unwrap();
    assert_eq!(json["params"][1]["name"], "tiles");
    assert_eq!(json["params"][1]["max"], 50.0);
    // A batch job's params set the scene's parameters of those names (`angle` only annotates),
    // and the manifest records the values used.
    write(
        d,
        "b.lua",
        "batch.job { scene = 'scene.lua', params = { tiles = 5, angle = 30 }, output = 'out/a.png' }\n\
         batch.job { scene = 'scene.lua', output = 'out/b.png' }\n\
         batch.manifest('out/m.json')",
    );
    lustre(&["batch", "b.lua", "--quiet"]);
    let m: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(d.join("out/m.json")).unwrap()).unwrap();
    let used = |i: usize| m["jobs"][i]["record"]["scene_params"]["tiles"].clone();
    assert_eq!(used(0), "5", "{}", m["jobs"][0]);
    assert_eq!(used(1), "2");
    // The same as a render with --param.
    lustre(&[
        "render",
        "scene.lua",
        "-o",
        "out/c.png",
        "--param",
        "tiles=5",
        "--quiet",
    ]);
    let (a, c) = (
        lustre::film::output::read(&d.join("out/a.png")).unwrap(),
        lustre::film::output::read(&d.join("out/c.png")).unwrap(),
    );
    assert_eq!(a.pixels, c.pixels);
}
