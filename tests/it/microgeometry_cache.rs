//! `microgeometry` tables and the cache: a warm load reads the tile's table back without tracing
//! (or building) the tile, still lists the files the tile names as dependencies (so `watch`
//! sees them), and an edit of such a file tabulates again.

use crate::common;
use common::write;
use lustre::load::{load, LoadOptions};

/// A unit quad at z = 0 covering the period [0, 1]², as an OBJ.
const QUAD: &str = "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nf 1 2 3\nf 1 3 4\n";

const SCENE: &str = r#"return { materials = { m = { type = "microgeometry", incident = {4, 8}, lobe = 12,
    samples = 2000, seed = 77,
    tile = { size = {1, 1},
             materials = { w = { type = "lambert", reflectance = 0.6 } },
             shapes = { { type = "mesh", file = "quad.obj", material = "w" } } } } },
  shapes = { { type = "sphere", material = "m" } } }"#;

#[test]
fn a_warm_load_reads_the_tile_back_and_an_edit_of_its_mesh_tabulates_again() {
    common::private_cache();
    let dir = tempfile::tempdir().unwrap();
    let obj = write(dir.path(), "quad.obj", QUAD);
    let scene = write(dir.path(), "s.lua", SCENE);
    let cold = load(&scene, &LoadOptions::default()).unwrap_or_else(|e| panic!("{e:#}"));
    assert_eq!(cold.tiles.len(), 1, "the first load traces the tile");
    assert!(cold.dependencies.contains(&obj), "{:?}", cold.dependencies);
    let r = cold.tiles[0].reflected;
    assert!(
        (r - 0.6).abs() < 0.02,
        "a flat 0.6 Lambert tile reflects {r}"
    );

    let warm = load(&scene, &LoadOptions::default()).unwrap_or_else(|e| panic!("{e:#}"));
    assert!(warm.tiles.is_empty(), "a warm load traces nothing");
    assert_eq!(warm.tables.misses, 0, "{:?}", warm.tables);
    assert!(warm.tables.hits >= 1, "{:?}", warm.tables);
    assert!(
        warm.dependencies.contains(&obj),
        "a warm load still depends on the tile's mesh: {:?}",
        warm.dependencies
    );

    // Half the quad: another tile, traced again, and light now passes through the gap.
    std::fs::write(&obj, "v 0 0 0\nv 1 0 0\nv 1 1 0\nf 1 2 3\n").unwrap();
    let edited = load(&scene, &LoadOptions::default()).unwrap_or_else(|e| panic!("{e:#}"));
    assert_eq!(edited.tiles.len(), 1, "the edited mesh is traced again");
    let t = edited.tiles[0].transmitted;
    assert!(
        (t - 0.5).abs() < 0.05,
        "half the light passes the half quad: {t}"
    );
    assert!(
        edited.warnings.iter().any(|w| w.contains("passes through")),
        "{:?}",
        edited.warnings
    );
}

#[test]
fn errors_inside_a_tile_name_the_whole_key_path() {
    let dir = tempfile::tempdir().unwrap();
    let scene = write(
        dir.path(),
        "bad.lua",
        r#"return { materials = { cloth = { type = "microgeometry", samples = 64,
    tile = { size = {1, 1},
             materials = { gloss = { type = "roughconductor" } },
             shapes = { { type = "rectangle", material = "gloss" },
                        { type = "sphere", radius = -1 } } } } },
  shapes = { { type = "sphere", material = "cloth" } } }"#,
    );
    let e = format!("{:#}", load(&scene, &LoadOptions::default()).err().unwrap());
    assert!(
        e.contains("bad.lua") && e.contains("materials.cloth.tile.materials.gloss.type"),
        "{e}"
    );
    let text = std::fs::read_to_string(&scene)
        .unwrap()
        .replace("roughconductor", "lambert");
    std::fs::write(&scene, text).unwrap();
    let e = format!("{:#}", load(&scene, &LoadOptions::default()).err().unwrap());
    assert!(e.contains("materials.cloth.tile.shapes[2].radius"), "{e}");
}
