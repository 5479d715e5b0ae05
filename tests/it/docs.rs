//! The docs come from the declarations and their examples run: `docs/lua-api.md` and
//! `types/lustre.lua` equal what the registry generates, every ```lua block of the README and
//! of `docs/` renders at a tiny size, and the tutorial's commands make its images.

use crate::common;
use common::write;
use lustre::docs as doc;
use lustre::film::{output, Image};
use lustre::load::{load, LoadOptions};
use lustre::math::Rgb;
use lustre::render::{render, RenderOptions};
use std::path::{Path, PathBuf};

/// Where the committed text differs from the generated one, or `None` when they agree.
fn first_difference(committed: &str, generated: &str) -> Option<String> {
    if committed == generated {
        return None;
    }
    let line = committed
        .lines()
        .zip(generated.lines())
        .position(|(a, b)| a != b)
        .unwrap_or_else(|| committed.lines().count().min(generated.lines().count()));
    Some(format!(
        "first difference at line {}:\n  committed: {:?}\n  generated: {:?}",
        line + 1,
        committed.lines().nth(line).unwrap_or("<end>"),
        generated.lines().nth(line).unwrap_or("<end>")
    ))
}

#[test]
fn lua_api_reference_is_generated_from_the_declarations() {
    let committed = std::fs::read_to_string("docs/lua-api.md").unwrap_or_default();
    if let Some(d) = first_difference(&committed, &doc::markdown()) {
        panic!(
            "docs/lua-api.md is stale ({d}); regenerate it with\n  {}",
            doc::MARKDOWN_COMMAND
        );
    }
}

#[test]
fn luals_annotations_are_generated_from_the_declarations_and_parse() {
    let committed = std::fs::read_to_string("types/lustre.lua").unwrap_or_default();
    if let Some(d) = first_difference(&committed, &doc::luals()) {
        panic!(
            "types/lustre.lua is stale ({d}); regenerate it with\n  {}",
            doc::LUALS_COMMAND
        );
    }
    assert!(committed.starts_with("---@meta"));
    // Valid Lua (annotations are comments; the file must still load).
    let lua = mlua::Lua::new();
    lua.load(&committed)
        .set_name("@types/lustre.lua")
        .exec()
        .unwrap_or_else(|e| panic!("{e}"));
    // Every class and alias a field refers to is defined.
    let defined: Vec<&str> = committed
        .lines()
        .filter_map(|l| {
            l.strip_prefix("---@class ")
                .or_else(|| l.strip_prefix("---@alias "))
                .and_then(|r| r.split([' ', ':']).next())
        })
        .collect();
    for line in committed.lines() {
        let types = if let Some(f) = line.strip_prefix("---@field ") {
            f.split_whitespace().nth(1).unwrap_or_default().to_string()
        } else if let Some(v) = line.strip_prefix("---| ") {
            v.to_string()
        } else {
            continue;
        };
        for word in types.split(['|', '<', '>', ',', ' ', '(', ')']) {
            let name = word.trim_end_matches("[]").trim_end_matches('?');
            if name.starts_with("lustre.") {
                assert!(
                    defined.contains(&name),
                    "{name} is used but not defined: {line}"
                );
            }
        }
    }
}

/// A folder with what the examples refer to: meshes and small images.
fn example_dir() -> tempfile::TempDir {
    let dir = tempfile::tempdir().unwrap();
    std::fs::create_dir_all(dir.path().join("meshes")).unwrap();
    for m in ["torus.obj", "cloth.obj"] {
        std::fs::copy(
            Path::new("scenes/meshes").join(m),
            dir.path().join("meshes").join(m),
        )
        .unwrap();
    }
    let mut img = Image::new(16, 16);
    for y in 0..16 {
        for x in 0..16 {
            img.pixels[(y * 16 + x) as usize] =
                Rgb::new(x as f32 / 15.0, y as f32 / 15.0, ((x + y) % 2) as f32 * 0.5);
        }
    }
    output::write(&img, &dir.path().join("texture.png")).unwrap();
    output::write(&img, &dir.path().join("heights.png")).unwrap();
    dir
}

/// Loads `path` with a tiny film and renders it at 1 spp; the image must be finite and not black.
fn render_tiny(path: &Path, what: &str) {
    let opts = LoadOptions {
        overrides: vec![
            "film.width=32".into(),
            "film.height=24".into(),
            "film.spp=1".into(),
        ],
        ..LoadOptions::default()
    };
    let l = load(path, &opts).unwrap_or_else(|e| panic!("{what}: {e:#}"));
    let ro = RenderOptions {
        spp: 1,
        seed: 0,
        filter: l.film.filter,
        progress: false,
    };
    let (img, stats) = render(&l.scene, &l.camera, &l.integrator, 32, 24, &ro);
    assert_eq!(stats.nan_samples, 0, "{what}");
    assert!(img.pixels.iter().all(|p| p.is_finite()), "{what}");
    assert!(
        img.pixels.iter().any(|p| p.max_element() > 0.0),
        "{what}: black"
    );
}

fn markdown_files() -> Vec<PathBuf> {
    let mut files = vec![PathBuf::from("README.md")];
    let mut docs: Vec<PathBuf> = std::fs::read_dir("docs")
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "md"))
        .collect();
    docs.sort();
    files.extend(docs);
    files
}

#[test]
fn every_lua_example_in_the_docs_runs() {
    // The tables the examples tabulate stay out of the user's cache.
    crate::common::private_cache();
    let dir = example_dir();
    let mut ran = 0;
    let mut contexts = std::collections::BTreeSet::new();
    for file in markdown_files() {
        let text = std::fs::read_to_string(&file).unwrap();
        for (i, ex) in doc::examples(&text).into_iter().enumerate() {
            let what = format!("{}:{} ({})", file.display(), ex.line, ex.context);
            if ex.context == "none" {
                continue;
            }
            if let Some(module) = ex.context.strip_prefix("module ") {
                // A module the scenes require: shown as it is on disk (the scenes run it).
                let on_disk = std::fs::read_to_string(module)
                    .unwrap_or_else(|e| panic!("{what}: {module}: {e}"));
                assert_eq!(on_disk.trim_end(), ex.code.trim_end(), "{what}: differs");
                continue;
            }
            if let Some(scene) = ex.context.strip_prefix("file ") {
                let on_disk = std::fs::read_to_string(scene)
                    .unwrap_or_else(|e| panic!("{what}: {scene}: {e}"));
                assert_eq!(
                    on_disk.trim_end(),
                    ex.code.trim_end(),
                    "{what}: the block differs from {scene}"
                );
                render_tiny(Path::new(scene), &what);
            } else {
                if ex.context == "scene" {
                    assert!(
                        ex.code.contains("return"),
                        "{what}: not a whole scene; mark it with <!-- example: KIND -->"
                    );
                }
                let code = doc::example_scene(&ex.context, &ex.code)
                    .unwrap_or_else(|e| panic!("{what}: {e}"));
                let path = write(dir.path(), &format!("example{ran}_{i}.lua"), &code);
                render_tiny(&path, &what);
            }
            contexts.insert(ex.context.split_whitespace().next().unwrap().to_string());
            ran += 1;
        }
    }
    // The reference alone has one example per plugin and table.
    let plugins = lustre::docs::catalog::plugins().len();
    assert!(ran > plugins + 10, "only {ran} examples ran");
    for kind in lustre::params::Kind::ALL {
        assert!(
            contexts.contains(kind.slug()),
            "no {} example ran",
            kind.word()
        );
    }
}
/// `(scene, output, width, height)` of every `lustre render` command in the tutorial.
fn tutorial_commands(text: &str) -> Vec<(String, String, u32, u32)> {
    let mut out = Vec::new();
    for line in text.lines() {
        let Some(rest) = line.trim().strip_prefix("lustre render ") else {
            continue;
        };
        let args: Vec<&str> = rest.split_whitespace().collect();
        let after = |flag: &str| {
            args.iter()
                .position(|a| *a == flag)
                .and_then(|i| args.get(i + 1))
                .map(|s| s.to_string())
        };
        out.push((
            args[0].to_string(),
            after("-o").expect("the tutorial's commands name their output"),
            after("--width").expect("--width").parse().unwrap(),
            after("--height").expect("--height").parse().unwrap(),
        ));
    }
    out
}

#[test]
fn the_tutorial_shows_each_step_with_the_image_its_command_makes() {
    let text = std::fs::read_to_string("docs/tutorial.md").unwrap();
    let commands = tutorial_commands(&text);
    assert!(commands.len() >= 5, "{commands:?}");
    for (scene, image, w, h) in &commands {
        assert!(Path::new(scene).is_file(), "{scene}");
        let shown = image.strip_prefix("docs/").unwrap_or(image);
        assert!(
            text.contains(&format!("]({shown})")),
            "the tutorial does not show {image}"
        );
        let img = output::read(Path::new(image)).unwrap_or_else(|e| panic!("{image}: {e:#}"));
        assert_eq!((img.width, img.height), (*w, *h), "{image}");
        assert!(
            text.contains(&format!("<!-- example: file {scene} -->")),
            "the tutorial does not show {scene}"
        );
    }
}
