//! The docs come from the declarations and their examples run: `docs/lua-api.md` and
//! `types/lustre.lua` equal what the registry generates, every ```lua block of the README and
//! of `docs/` renders at a tiny size, and the tutorial's commands write into `out/` and make
//! its images: rendered here with few samples, each matches its committed illustration in
//! 16 × 16 block means within the measured noise.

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

/// A folder with what the examples refer to: meshes, small images and a measured material.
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
    lustre::brdf::measured::synth::write_example(&dir.path().join("measured.bsdf")).unwrap();
    std::fs::copy("scenes/envmaps/sky.exr", dir.path().join("sky.exr")).unwrap();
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
/// One `lustre render` command of the tutorial and the image shown after it.
#[derive(Debug)]
struct TutorialStep {
    scene: String,
    output: String,
    width: u32,
    height: u32,
    /// The committed illustration (`docs/images/tutorial/…`) shown after the command.
    shown: String,
}

/// Every `lustre render` command in the tutorial, with the first image shown after it.
fn tutorial_steps(text: &str) -> Vec<TutorialStep> {
    let lines: Vec<&str> = text.lines().collect();
    let mut out = Vec::new();
    for (n, line) in lines.iter().enumerate() {
        let Some(rest) = line.trim().strip_prefix("lustre render ") else {
            continue;
        };
        let args: Vec<&str> = rest.split_whitespace().collect();
        let after = |flag: &str| {
            args.iter()
                .position(|a| *a == flag)
                .and_then(|i| args.get(i + 1))
                .map(|s| s.to_string())
                .unwrap_or_else(|| panic!("docs/tutorial.md:{}: no {flag}", n + 1))
        };
        let shown = lines[n..]
            .iter()
            .find_map(|l| {
                l.trim()
                    .strip_prefix("![")?
                    .split_once("](")?
                    .1
                    .strip_suffix(')')
            })
            .unwrap_or_else(|| panic!("docs/tutorial.md:{}: no image after the command", n + 1));
        out.push(TutorialStep {
            scene: args[0].to_string(),
            output: after("-o"),
            width: after("--width").parse().unwrap(),
            height: after("--height").parse().unwrap(),
            shown: format!("docs/{shown}"),
        });
    }
    out
}

/// The mean of each 16 × 16 block of `img` (whole blocks only), per channel.
fn blocks(img: &Image) -> Vec<Rgb> {
    const B: u32 = 16;
    let mut out = Vec::new();
    for by in 0..img.height / B {
        for bx in 0..img.width / B {
            let mut s = Rgb::ZERO;
            for y in by * B..by * B + B {
                for x in bx * B..bx * B + B {
                    s += img.get(x, y);
                }
            }
            out.push(s / (B * B) as f32);
        }
    }
    out
}

/// Samples per pixel of the test's renders of the tutorial (its commands use 64).
const TUTORIAL_SPP: u32 = 8;
/// A block that differs from the illustration by more than this many σ fails.
const TUTORIAL_Z: f32 = 8.0;

/// A tutorial step rendered twice at [`TUTORIAL_SPP`] and passed through PNG: its block means,
/// the σ of their difference from an illustration's, and which blocks to leave out.
struct TutorialRender {
    mean: Vec<Rgb>,
    sigma: Vec<Rgb>,
    /// Blocks with a pixel at 1 (white after the PNG's clamp) in a render or the illustration:
    /// the mean of clamped pixels depends on the sample count, so these are not compared.
    clamped: Vec<bool>,
}

impl TutorialRender {
    /// Renders `l` twice (seeds 1 and 2) through PNG files in `tmp`, against `committed`.
    fn new(l: &lustre::load::Loaded, committed: &Image, tmp: &Path) -> TutorialRender {
        let (w, h) = (committed.width, committed.height);
        let pair: Vec<Image> = [1, 2]
            .map(|seed| {
                let ro = RenderOptions {
                    spp: TUTORIAL_SPP,
                    seed,
                    filter: l.film.filter,
                    progress: false,
                };
                let (img, _) = render(&l.scene, &l.camera, &l.integrator, w, h, &ro);
                let png = tmp.join(format!("{seed}.png"));
                output::write(&img, &png).unwrap();
                output::read(&png).unwrap()
            })
            .into();
        let mut d2 = Image::new(w, h);
        let mut white = Image::new(w, h);
        for i in 0..d2.pixels.len() {
            let (a, b) = (pair[0].pixels[i], pair[1].pixels[i]);
            d2.pixels[i] = (a - b) * (a - b);
            let top = a.max(b).max(committed.pixels[i]).max_element();
            white.pixels[i] = Rgb::splat(f32::from(u8::from(top >= 0.999)));
        }
        let (a, b) = (blocks(&pair[0]), blocks(&pair[1]));
        // Per pixel E[(a − b)²] = 2v, v the variance at TUTORIAL_SPP; the pair's block mean has
        // variance v / 2 / 256 and the 64-spp illustration's v · TUTORIAL_SPP / 64 / 256.
        let k = (0.25 + TUTORIAL_SPP as f32 / 128.0) / 256.0;
        TutorialRender {
            mean: a.iter().zip(&b).map(|(x, y)| (*x + *y) * 0.5).collect(),
            sigma: blocks(&d2)
                .iter()
                .map(|v| (*v * k).to_array().map(f32::sqrt).into())
                .collect(),
            clamped: blocks(&white).iter().map(|v| v.x > 0.0).collect(),
        }
    }

    /// The largest |difference| / σ from `reference`'s blocks over the compared blocks, and
    /// where it is. σ has a floor of 1e-4 for blocks without noise (the sky), whose pixels are
    /// equal but for rounding.
    fn worst(&self, reference: &[Rgb]) -> (f32, String) {
        let mut worst = (0.0, String::new());
        for (i, (m, c)) in self.mean.iter().zip(reference).enumerate() {
            if self.clamped[i] {
                continue;
            }
            let (m, c, s) = (m.to_array(), c.to_array(), self.sigma[i].to_array());
            for k in 0..3 {
                let z = (m[k] - c[k]).abs() / (s[k] + 1e-4);
                if z > worst.0 {
                    worst = (z, format!("block {i}, channel {k}: {} vs {}", m[k], c[k]));
                }
            }
        }
        worst
    }
}

#[test]
fn the_tutorial_commands_write_to_out_and_make_the_images_it_shows() {
    // The commands write into out/ (ignored by git), not over the illustrations. Each
    // illustration is what its command makes: the test renders the step's scene at the
    // command's size with TUTORIAL_SPP samples, twice, through the same 8-bit sRGB PNG encoding,
    // and compares 16 × 16 block means with the illustration's, within TUTORIAL_Z σ of the noise
    // measured from the pair. Over the six steps the largest difference is 4.6σ (of 5,300
    // block-channels), and the nearest other step's illustration is 66σ away: the check tells
    // the built-in stripes from the same stripes written in Lua. Blocks with clamped white
    // pixels (the highlights: 2% of the blocks) are left out.
    crate::common::private_cache();
    let text = std::fs::read_to_string("docs/tutorial.md").unwrap();
    let steps = tutorial_steps(&text);
    assert!(steps.len() >= 5, "{steps:?}");
    let tmp = tempfile::tempdir().unwrap();
    let mut renders = Vec::new();
    let mut references = Vec::new();
    for step in &steps {
        let TutorialStep {
            scene,
            output,
            width: w,
            height: h,
            shown,
        } = step;
        assert!(Path::new(scene).is_file(), "{scene}");
        assert!(
            text.contains(&format!("<!-- example: file {scene} -->")),
            "the tutorial does not show {scene}"
        );
        assert!(
            output.starts_with("out/"),
            "{scene}: the command writes {output}, not into out/"
        );
        let committed = output::read(Path::new(shown)).unwrap_or_else(|e| panic!("{shown}: {e:#}"));
        assert_eq!((committed.width, committed.height), (*w, *h), "{shown}");
        let opts = LoadOptions {
            overrides: vec![format!("film.width={w}"), format!("film.height={h}")],
            ..LoadOptions::default()
        };
        let l = load(Path::new(scene), &opts).unwrap_or_else(|e| panic!("{scene}: {e:#}"));
        let r = TutorialRender::new(&l, &committed, tmp.path());
        let left_out = r.clamped.iter().filter(|c| **c).count();
        assert!(
            left_out * 10 < r.clamped.len(),
            "{scene}: {left_out} blocks clamped"
        );
        references.push(blocks(&committed));
        renders.push(r);
    }
    for (i, (step, r)) in steps.iter().zip(&renders).enumerate() {
        let (z, at) = r.worst(&references[i]);
        assert!(
            z <= TUTORIAL_Z,
            "{} does not look like what `lustre render {}` makes: {z}σ at {at}; \
             rerun the tutorial's command and copy {} over it",
            step.shown,
            step.scene,
            step.output
        );
        // The check has power: every other step's illustration fails.
        for (j, other) in steps.iter().enumerate().filter(|(j, _)| *j != i) {
            let (z, _) = r.worst(&references[j]);
            assert!(
                z > TUTORIAL_Z,
                "{} passes as {} ({z}σ)",
                step.scene,
                other.shown
            );
        }
    }
    // And so do small changes to the first step's scene (its load is quick), each of which
    // would leave the illustration stale: the larger light 3% brighter, the smaller one 10%,
    // the view half a degree narrower, the cloth 2.5% darker (10σ to 27σ, measured).
    let first = &steps[0];
    let committed = output::read(Path::new(&first.shown)).unwrap();
    for change in [
        "lights[1].radiance={9.27, 9.27, 9.27}",
        "lights[2].intensity={5.5, 5.5, 5.5}",
        "camera.fov=41.5",
        "materials.cloth.reflectance=0.39",
    ] {
        let opts = LoadOptions {
            overrides: vec![
                format!("film.width={}", first.width),
                format!("film.height={}", first.height),
                change.to_string(),
            ],
            ..LoadOptions::default()
        };
        let l = load(Path::new(&first.scene), &opts).unwrap_or_else(|e| panic!("{change}: {e:#}"));
        let r = TutorialRender::new(&l, &committed, tmp.path());
        let (z, _) = r.worst(&references[0]);
        assert!(
            z > TUTORIAL_Z,
            "{} with {change} passes ({z}σ)",
            first.scene
        );
    }
}
