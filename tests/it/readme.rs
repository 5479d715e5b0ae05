//! The README's Lua examples are real scenes: each ```lua block loads (and renders a few pixels).

use crate::common;
use common::write;
use lustre::load::{load, LoadOptions};

#[test]
fn readme_lua_examples_load() {
    let text = std::fs::read_to_string("README.md").unwrap();
    let blocks: Vec<&str> = text
        .split("```lua\n")
        .skip(1)
        .map(|b| b.split("```").next().unwrap())
        .collect();
    assert!(
        blocks.len() >= 2,
        "the README shows a scene and a maps example"
    );
    let dir = tempfile::tempdir().unwrap();
    std::fs::create_dir_all(dir.path().join("meshes")).unwrap();
    std::fs::copy(
        "scenes/meshes/torus.obj",
        dir.path().join("meshes/torus.obj"),
    )
    .unwrap();
    for (i, b) in blocks.iter().enumerate() {
        let path = write(dir.path(), &format!("readme{i}.lua"), b);
        let opts = LoadOptions {
            overrides: vec!["film.width=8".into(), "film.height=8".into()],
            ..LoadOptions::default()
        };
        let l = load(&path, &opts).unwrap_or_else(|e| panic!("README block {i}: {e:#}"));
        assert!(!l.scene.materials.is_empty(), "block {i}");
    }
}
