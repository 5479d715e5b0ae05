//! The watch's coarse first look at a big Lua map (`src/app/coarse.rs`): the first passes come
//! from a coarse bake, the full bake replaces it and the render then ends on the image
//! `lustre render` makes; coarse parts never stay in the reuse store; `render` never bakes
//! coarsely.

use crate::common::{self, write};
use crate::watch::start_with;
use lustre::app::pipeline::{self, Pass, Request, Sink};
use lustre::app::session::{LoadInfo, Session};
use lustre::film::Image;
use lustre::load::{BakeMode, LoadOptions};
use std::sync::atomic::AtomicBool;
use std::time::Duration;

/// A sphere with a Lua colour map of RES² texels (FREQ: the edit).
const SCENE: &str = r#"
local FREQ = 40
return {
  film = { width = 40, height = 30, spp = 4 },
  camera = { origin = {0, 0, 3}, target = {0, 0, 0}, fov = 40 },
  lights = { { type = "constant", radiance = 1 } },
  materials = { paint = { type = "lambert", reflectance = { resolution = RES, fn = function(u, v)
    return 0.5 + 0.4 * math.sin(FREQ * u) * math.cos(FREQ * v), 0.3, 0.5 + 0.3 * math.sin(9 * u)
  end } } },
  shapes = { { type = "sphere", material = "paint" } },
}"#;

/// What a pipeline said: each load, and each pass with the number of loads before it.
#[derive(Default)]
struct Record {
    loads: Vec<LoadInfo>,
    passes: Vec<(usize, u32, u32, Image)>,
}

impl Sink for Record {
    fn loaded(&mut self, info: &LoadInfo) -> anyhow::Result<()> {
        self.loads.push(info.clone());
        Ok(())
    }
    fn pass(&mut self, p: &Pass) -> anyhow::Result<()> {
        self.passes
            .push((self.loads.len(), p.pass, p.spp, p.image.clone()));
        Ok(())
    }
}

fn request(scene: &std::path::Path, coarse: Option<f64>, overrides: &[&str]) -> Request {
    Request {
        progressive: true,
        coarse_first: coarse,
        ..Request::new(scene, overrides.iter().map(|s| s.to_string()).collect())
    }
}

fn run(session: &Session, req: &Request) -> (Record, Image) {
    let mut rec = Record::default();
    let (_, r) = pipeline::run(session, req, &mut rec, &AtomicBool::new(false))
        .unwrap()
        .expect("not cancelled");
    (rec, r.image)
}

fn bits(img: &Image) -> Vec<[u32; 3]> {
    img.pixels
        .iter()
        .map(|p| p.to_array().map(f32::to_bits))
        .collect()
}

#[test]
fn a_coarse_bake_renders_first_and_the_full_one_replaces_it() {
    let dir = tempfile::tempdir().unwrap();
    let scene = write(dir.path(), "scene.lua", &SCENE.replace("RES", "512"));
    let session = Session::new();
    // Limit 0: every map over 256² is baked coarsely first, however fast this machine is.
    let (rec, last) = run(&session, &request(&scene, Some(0.0), &[]));
    assert_eq!(rec.loads.len(), 2, "a coarse load, then the full one");
    let c = &rec.loads[0].coarse;
    assert_eq!(c.len(), 1, "{c:?}");
    assert_eq!(
        (c[0].path.as_str(), c[0].resolution, c[0].coarse),
        ("materials.paint.reflectance.fn", 512, 128)
    );
    assert!(rec.loads[1].coarse.is_empty());
    // The coarse scene renders its preview and first pass, then the full one from the start.
    let order: Vec<(usize, u32, u32)> = rec.passes.iter().map(|p| (p.0, p.1, p.2)).collect();
    assert_eq!(
        order,
        [
            (1, 0, 0),
            (1, 1, 1),
            (2, 0, 0),
            (2, 1, 1),
            (2, 2, 2),
            (2, 3, 4)
        ]
    );
    // The coarse first pass is the scene with its map baked at 128², 1 spp.
    let (_, at128) = run(
        &Session::new(),
        &Request {
            spp: Some(1),
            ..request(
                &scene,
                None,
                &["materials.paint.reflectance.resolution=128"],
            )
        },
    );
    assert_eq!(
        bits(&rec.passes[1].3),
        bits(&at128),
        "the coarse first pass"
    );
    // …which is not the full scene's first pass: the coarse bake really was replaced.
    assert_ne!(bits(&rec.passes[1].3), bits(&rec.passes[3].3));
    // The final image is the render without a coarse bake, bit for bit (same passes).
    let (plain, full) = run(&Session::new(), &request(&scene, None, &[]));
    assert_eq!(plain.loads.len(), 1);
    assert_eq!(bits(&last), bits(&full), "the final image");
    // A slow enough limit bakes in full at once: one load.
    let (once, _) = run(&Session::new(), &request(&scene, Some(f64::INFINITY), &[]));
    assert_eq!(once.loads.len(), 1);
    assert!(once.loads[0].coarse.is_empty());
    // The next run in the session reuses the full material: no coarse bake, one load.
    let (again, img) = run(&session, &request(&scene, Some(0.0), &[]));
    assert_eq!(again.loads.len(), 1, "the full part is reused");
    assert_eq!(again.loads[0].rebuild["reused"]["material"], 1);
    assert_eq!(bits(&img), bits(&full));
}

#[test]
fn a_coarse_part_is_never_reused_as_the_full_one() {
    let dir = tempfile::tempdir().unwrap();
    let scene = write(dir.path(), "scene.lua", &SCENE.replace("RES", "512"));
    let session = Session::new();
    let opts = LoadOptions::default();
    let coarse = BakeMode {
        coarse: Some(0.0),
        cancel: None,
    };
    let (_, info) = session.load_mode(&scene, &opts, &coarse).unwrap();
    assert_eq!(info.coarse.len(), 1);
    // A full load after it (as when the coarse one's full load was cancelled) bakes again.
    let (full, info) = session.load(&scene, &opts).unwrap();
    assert!(info.coarse.is_empty());
    assert_eq!(info.tables.computed, 0);
    let rebuilt: Vec<&str> = info.rebuild["rebuilt"]
        .as_array()
        .unwrap()
        .iter()
        .filter_map(|p| p["path"].as_str())
        .collect();
    assert!(rebuilt.contains(&"materials.paint"), "{rebuilt:?}");
    assert_eq!(info.bake_lua_calls, 512 * 512);
    // And its image is a fresh load's.
    let fresh = lustre::load::load(&scene, &opts).unwrap();
    let req = Request {
        spp: Some(2),
        ..request(&scene, None, &[])
    };
    let never = AtomicBool::new(false);
    let a = pipeline::render(&full, &req, &mut pipeline::Quiet, &never)
        .unwrap()
        .unwrap();
    let b = pipeline::render(&fresh, &req, &mut pipeline::Quiet, &never)
        .unwrap()
        .unwrap();
    assert_eq!(bits(&a.image), bits(&b.image));
}

#[test]
fn a_watch_shows_the_coarse_bake_first_and_ends_on_the_full_render() {
    // The brief's case: a 1024² Lua colour map, edited while the watch runs.
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let text = SCENE.replace("RES", "1024");
    let scene = write(d, "scene.lua", &text);
    let out = d.join("out.exr");
    let mut w = start_with(&scene, &out, &["--coarse-after", "0"], None);
    w.wait_for("done: 4 spp", 60);
    std::thread::sleep(Duration::from_millis(300));
    let from = w.seen.len();
    std::fs::write(&scene, text.replace("FREQ = 40", "FREQ = 23")).unwrap();
    w.wait_for("done: 4 spp", 60);
    let after: Vec<&String> = w.seen[from..].iter().collect();
    let at = |s: &str| {
        after
            .iter()
            .position(|l| l.contains(s))
            .unwrap_or_else(|| panic!("no {s:?} in {after:#?}"))
    };
    let coarse = at("coarse bake: materials.paint.reflectance.fn 128² (of 1024²)");
    let first = at("] first pass ");
    let full = at("full bake in: ");
    let shown = at("full bake on the page ");
    let done = at("done: 4 spp");
    assert!(
        coarse < first && first < full && full < shown && shown < done,
        "{after:#?}"
    );
    // Between the coarse first pass and the full bake only the coarse preview and pass 1 ran.
    let coarse_passes = after[first..full]
        .iter()
        .filter(|l| l.starts_with("pass "))
        .count();
    assert!(coarse_passes <= 1, "{after:#?}");
    drop(w);
    // The final image is a fresh `lustre render` of the edited scene (which bakes in full).
    common::assert_fresh_render(&scene, &out);
}

#[test]
fn render_never_bakes_coarsely() {
    let dir = tempfile::tempdir().unwrap();
    let scene = write(dir.path(), "scene.lua", &SCENE.replace("RES", "512"));
    let (rec, _) = run(&Session::new(), &request(&scene, None, &[]));
    assert_eq!(rec.loads.len(), 1);
    assert!(rec.loads[0].coarse.is_empty());
    assert_eq!(rec.loads[0].bake_lua_calls, 512 * 512);
}
