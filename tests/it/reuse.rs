//! Incremental rebuilds through `scene::load_with`: an unchanged part is reused, a changed one
//! rebuilt — by the content of its value, the Lua code and captured values behind it, and the
//! files it read — and an undone edit finds the part from before it.

use crate::common;
use common::write;
use lustre::load::reuse::Reuse;
use lustre::load::{load_with, LoadOptions};

const SCENE: &str = r#"
local k = K
return {
  film = { width = 8, height = 6, spp = 1 },
  camera = { origin = {0, 0, 5}, target = {0, 0, 0}, fov = FOV },
  lights = { { type = "constant", radiance = 1 } },
  materials = {
    textured = { type = "lambert", reflectance = { type = "image", file = "t.png" } },
    plain = { type = "lambert", reflectance = 0.5 },
  },
  shapes = {
    { type = "sphere", material = "plain",
      frame_map = { fn = function(u, v) return {math.cos(k * u), math.sin(k * u), 0}, {0, 0, 1} end,
                    resolution = 16 } },
    { type = "mesh", file = "m.obj", material = "textured" },
  },
}"#;

fn png(path: &std::path::Path, grey: u8) {
    image::RgbImage::from_pixel(4, 4, image::Rgb([grey, grey, grey]))
        .save(path)
        .unwrap();
}

/// The kinds and paths a load rebuilt, e.g. `["map shapes[1].frame_map"]`.
fn rebuilt(l: &lustre::load::Loaded) -> Vec<String> {
    l.rebuild
        .rebuilt
        .iter()
        .map(|p| format!("{} {}", p.kind, p.path))
        .collect()
}

#[test]
fn only_changed_parts_are_rebuilt() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let text = |fov: &str, k: &str| SCENE.replace("FOV", fov).replace('K', k);
    let scene = write(d, "scene.lua", &text("40", "3"));
    write(d, "m.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n");
    png(&d.join("t.png"), 100);
    let reuse = Reuse::new();
    let opts = LoadOptions::default();
    let load = || load_with(&scene, &opts, &reuse).unwrap();
    let mut all = rebuilt(&load());
    all.sort();
    assert_eq!(
        all,
        [
            "bvh shapes",
            "map shapes[1].frame_map",
            "material materials.plain",
            "material materials.textured",
            "mesh shapes[2]",
        ]
    );
    // Nothing changed: nothing is rebuilt, and the reused parts still report their files.
    let l = load();
    assert_eq!(rebuilt(&l), Vec::<String>::new());
    assert_eq!(l.rebuild.reused["material"], 2);
    assert!(l.dependencies.iter().any(|p| p.ends_with("t.png")));
    // The camera: nothing.
    std::fs::write(&scene, text("30", "3")).unwrap();
    assert_eq!(rebuilt(&load()), Vec::<String>::new());
    // A value the map function captures: that map.
    std::fs::write(&scene, text("30", "4")).unwrap();
    assert_eq!(rebuilt(&load()), ["map shapes[1].frame_map"]);
    // Undoing it finds the map from before the edit.
    std::fs::write(&scene, text("30", "3")).unwrap();
    assert_eq!(rebuilt(&load()), Vec::<String>::new());
    // An image the material reads, rewritten with the same size: that material.
    std::thread::sleep(std::time::Duration::from_millis(20));
    png(&d.join("t.png"), 200);
    assert_eq!(rebuilt(&load()), ["material materials.textured"]);
    // Rewritten with the same contents (a touch): nothing.
    std::thread::sleep(std::time::Duration::from_millis(20));
    png(&d.join("t.png"), 200);
    assert_eq!(rebuilt(&load()), Vec::<String>::new());
    // The mesh file: that mesh and the BVH over the shapes.
    write(d, "m.obj", "v 0 0 0\nv 2 0 0\nv 0 1 0\nf 1 2 3\n");
    assert_eq!(rebuilt(&load()), ["mesh shapes[2]", "bvh shapes"]);
    // Written back as it was: the mesh is read again, and the BVH over the shapes is found by
    // the mesh's content (not by where the new mesh happens to live in memory).
    std::thread::sleep(std::time::Duration::from_millis(20));
    write(d, "m.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n");
    assert_eq!(rebuilt(&load()), ["mesh shapes[2]"]);
    // A broken save loses nothing.
    std::fs::write(&scene, "return {").unwrap();
    assert!(load_with(&scene, &opts, &reuse).is_err());
    std::fs::write(&scene, text("30", "3")).unwrap();
    assert_eq!(rebuilt(&load()), Vec::<String>::new());
}

#[test]
fn exact_maps_and_fresh_stores_always_build() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let scene = write(
        d,
        "scene.lua",
        r#"return {
  film = { width = 8, height = 6, spp = 1 },
  shapes = { { type = "sphere",
    frame_map = { fn = function(u, v) return {1, 0, 0}, {0, 0, 1} end, mode = "exact" } } },
}"#,
    );
    let reuse = Reuse::new();
    let opts = LoadOptions::default();
    for _ in 0..2 {
        // An exact map evaluates Lua while rendering, so it holds the VM of its own load.
        let l = load_with(&scene, &opts, &reuse).unwrap();
        assert_eq!(l.rebuild.built("map"), 1);
    }
    // `scene::load` starts from an empty store.
    let l = lustre::load::load(&scene, &opts).unwrap();
    assert_eq!(l.rebuild.built("bvh"), 1);
}
