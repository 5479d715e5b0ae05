//! The live preview's parameter sliders and event stream: a slider move (`POST /set`, as the page
//! sends it) re-renders exactly as `lustre render --set` with that value would and rebuilds only
//! the part it names (a material's roughness that material, a microsurface that material's
//! table); a declared scene parameter moved by a slider, given by `--param` and by a batch job
//! gives one image; a save of the file wins over slider values and says so; `/events` pushes
//! every change and ends when the watch does. In headless Chromium, `?set=` moves the page's
//! own slider and the page shows the flag to copy.

use crate::common::{assert_same_image, write};
use crate::watch::{attr, browser_dom, start_with, status, text, Watch};
use std::io::{BufRead, BufReader, Read, Write};
use std::path::Path;
use std::process::Command;
use std::time::Duration;

/// A brushed sphere over a matte floor.
const SCENE: &str = r#"
return {
  film = { width = 40, height = 30, spp = 4 },
  camera = { origin = {0, 1, 4}, target = {0, 0, 0}, fov = 40 },
  lights = { { type = "constant", radiance = 0.5 },
             { type = "point", position = {2, 4, 3}, intensity = {20, 20, 20} } },
  materials = {
    steel = { type = "microfacet", alpha_u = ALPHA, alpha_v = 0.3 },
    paint = { type = "lambert", reflectance = {0.6, 0.5, 0.4} },
  },
  shapes = {
    { type = "sphere", material = "steel", radius = 0.7 },
    { type = "rectangle", material = "paint",
      to_world = { { scale = {4, 4, 1} }, { rotate = {1, 0, 0, -90} }, { translate = {0, -0.7, 0} } } },
  },
}"#;

/// Starts `lustre watch scene -o out --serve 0 EXTRA…`; returns the watch and the address.
pub(crate) fn serve(scene: &Path, out: &Path, extra: &[&str]) -> (Watch, String) {
    let mut args = vec!["--serve", "0"];
    args.extend_from_slice(extra);
    let mut w = start_with(scene, out, &args, None);
    w.wait_for("serving the preview at http://", 10);
    let addr = w.seen.last().unwrap().split("http://").nth(1).unwrap();
    let addr = addr.trim_end_matches('/').to_string();
    (w, addr)
}

/// A POST on loopback with a JSON body (and `content_type`); returns (status line, body).
fn post(addr: &str, path: &str, body: &str, content_type: &str) -> (String, serde_json::Value) {
    let mut s = std::net::TcpStream::connect(addr).unwrap();
    write!(
        s,
        "POST {path} HTTP/1.1\r\nHost: {addr}\r\nContent-Type: {content_type}\r\nContent-Length: {}\r\nConnection: close\r\n\r\n{body}",
        body.len()
    )
    .unwrap();
    let mut buf = Vec::new();
    s.read_to_end(&mut buf).unwrap();
    let text = String::from_utf8_lossy(&buf).to_string();
    let (head, body) = text.split_once("\r\n\r\n").unwrap();
    (
        head.lines().next().unwrap().to_string(),
        serde_json::from_str(body).unwrap_or(serde_json::Value::Null),
    )
}

fn set(addr: &str, path: &str, value: &str) -> (String, serde_json::Value) {
    post(
        addr,
        "/set",
        &format!(r#"{{"path": "{path}", "value": {value}}}"#),
        "application/json",
    )
}

/// `lustre ARGS…` in `dir`, which must succeed.
fn lustre(dir: &Path, args: &[&str]) {
    let o = Command::new(env!("CARGO_BIN_EXE_lustre"))
        .args(args)
        .current_dir(dir)
        .output()
        .unwrap();
    assert!(
        o.status.success(),
        "{args:?}: {}",
        String::from_utf8_lossy(&o.stderr)
    );
}

/// The `rebuilt:` line of the next reload, after waiting for its render to finish.
fn next_rebuild(w: &mut Watch, spp: &str) -> String {
    w.wait_for("rebuilt:", 30);
    let line = w.seen.last().unwrap().clone();
    w.wait_for(&format!("done: {spp} spp"), 30);
    line
}

#[test]
fn a_slider_move_renders_as_render_set_and_rebuilds_only_its_material() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let scene = write(d, "scene.lua", &SCENE.replace("ALPHA", "0.05"));
    let out = d.join("out.exr");
    let (mut w, addr) = serve(&scene, &out, &[]);
    w.wait_for("first pass", 20);
    w.wait_for("done: 4 spp", 20);
    // The sliders: the scene's ranged values with their declared ranges and meanings.
    let s = status(&addr);
    let sliders = s["sliders"].as_array().unwrap();
    let find = |p: &str| sliders.iter().find(|x| x["path"] == p).cloned();
    let a = find("materials.steel.alpha_u").unwrap_or_else(|| panic!("{s}"));
    assert_eq!(
        (a["min"].as_f64(), a["max"].as_f64()),
        (Some(1e-4), Some(1.0))
    );
    assert_eq!(a["value"], serde_json::json!([0.05]));
    assert!(a["doc"].as_str().unwrap().contains("roughness"), "{a}");
    assert_eq!(
        find("materials.paint.reflectance").unwrap()["kind"],
        "color"
    );
    assert!(find("camera.fov").is_some() && find("lights[2].intensity").is_some());
    assert!(s["log"].as_array().unwrap().len() >= 2, "{s}");
    assert!(s["first_pass_ms"].as_f64().unwrap() > 0.0, "{s}");
    // Bad moves are refused with the reason; nothing re-renders.
    let (head, e) = set(&addr, "materials.steel.alpha_u", "2");
    assert!(
        head.contains("400") && e["error"].as_str().unwrap().contains("[0.0001, 1]"),
        "{e}"
    );
    let (head, e) = set(&addr, "materials.steel.nope", "0.2");
    assert!(head.contains("404"), "{head} {e}");
    let (head, _) = post(
        &addr,
        "/set",
        r#"{"path": "materials.steel.alpha_u", "value": 0.3}"#,
        "text/plain",
    );
    assert!(head.contains("403"), "{head}");
    // A move: the same image as `lustre render --set`, and only that material rebuilt.
    let (head, r) = set(&addr, "materials.steel.alpha_u", "0.35");
    assert!(head.contains("200"), "{head} {r}");
    assert_eq!(r["flag"], "--set materials.steel.alpha_u=0.35");
    w.wait_for("slider: --set materials.steel.alpha_u=0.35", 10);
    let line = next_rebuild(&mut w, "4");
    assert!(
        line.starts_with("rebuilt: material materials.steel ")
            && line
                .split("; reused: ")
                .nth(1)
                .is_some_and(|r| r.contains("1 material")),
        "{line}"
    );
    assert!(w
        .seen
        .iter()
        .any(|l| l.contains("first pass") && l.contains("ms after the change")));
    lustre(
        d,
        &[
            "render",
            "scene.lua",
            "-o",
            "set.exr",
            "--set",
            "materials.steel.alpha_u=0.35",
            "--quiet",
        ],
    );
    assert_same_image(&out, &d.join("set.exr"));
    let s = status(&addr);
    assert_eq!(
        s["slides"][0]["flag"], "--set materials.steel.alpha_u=0.35",
        "{s}"
    );
    let a = s["sliders"]
        .as_array()
        .unwrap()
        .iter()
        .find(|x| x["path"] == "materials.steel.alpha_u")
        .unwrap()
        .clone();
    assert_eq!(
        a["value"],
        serde_json::json!([0.35]),
        "the slider shows the value in use"
    );
    // A colour slider: the lambert alone.
    let (_, r) = set(&addr, "materials.paint.reflectance", "[0.2, 0.4, 0.6]");
    assert_eq!(
        r["flag"],
        "--set materials.paint.reflectance={0.2, 0.4, 0.6}"
    );
    let line = next_rebuild(&mut w, "4");
    assert!(
        line.starts_with("rebuilt: material materials.paint "),
        "{line}"
    );
    // A save wins over the sliders, and says so; the image is the file's.
    std::thread::sleep(Duration::from_millis(300));
    std::fs::write(&scene, SCENE.replace("ALPHA", "0.2")).unwrap();
    w.wait_for("a save wins over the sliders", 10);
    w.wait_for("done: 4 spp", 30);
    let s = status(&addr);
    assert!(
        s["notice"]
            .as_str()
            .unwrap()
            .contains("materials.steel.alpha_u=0.35"),
        "{s}"
    );
    assert_eq!(s["slides"], serde_json::json!([]));
    lustre(d, &["render", "scene.lua", "-o", "file.exr", "--quiet"]);
    assert_same_image(&out, &d.join("file.exr"));
}

/// Two Kirchhoff materials over small grating tables.
const KSCENE: &str = r#"
return {
  film = { width = 24, height = 16, spp = 2 },
  camera = { origin = {0, 0, 4}, target = {0, 0, 0}, fov = 40 },
  lights = { { type = "constant", radiance = 1 } },
  materials = {
    a = { type = "kirchhoff", incident = {6, 16}, lobe = 16,
          microsurface = { type = "grating", amplitude = 0.05, period = 2, size = 8 } },
    b = { type = "kirchhoff", incident = {6, 16}, lobe = 16,
          microsurface = { type = "grating", amplitude = 0.08, period = 2, size = 8 } },
  },
  shapes = { { type = "sphere", material = "a", center = {-0.6, 0, 0}, radius = 0.5 },
             { type = "sphere", material = "b", center = {0.6, 0, 0}, radius = 0.5 } },
}"#;

#[test]
fn a_microsurface_slider_retabulates_only_its_table() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let scene = write(d, "k.lua", KSCENE);
    let out = d.join("out.exr");
    let mut w = start_with(&scene, &out, &["--serve", "0"], Some(&d.join("cache")));
    w.wait_for("serving the preview at http://", 10);
    let addr = w
        .seen
        .last()
        .unwrap()
        .split("http://")
        .nth(1)
        .unwrap()
        .trim_end_matches('/')
        .to_string();
    w.wait_for("done: 2 spp", 60);
    let path = "materials.a.microsurface.amplitude";
    let (head, r) = set(&addr, path, "0.06");
    assert!(head.contains("200"), "{head} {r}");
    w.wait_for("loaded in", 60);
    let loaded = w.seen.last().unwrap().clone();
    let line = next_rebuild(&mut w, "2");
    assert!(loaded.contains("tables: 1 computed"), "{loaded}");
    assert!(
        line.starts_with("rebuilt: material materials.a ")
            && line
                .split("; reused: ")
                .nth(1)
                .is_some_and(|r| r.contains("1 material")),
        "{line}"
    );
}

/// A cloth whose weave repeats are a declared parameter.
const PSCENE: &str = r#"
local P = lustre.params { tiles = { default = 2, min = 1, max = 50, doc = "weave repeats" } }
return {
  film = { width = 24, height = 24, spp = 2 },
  camera = { origin = {0, 0, 3} },
  lights = { { type = "point", position = {0, 1, 3}, intensity = {5, 5, 5} } },
  materials = { cloth = { type = "lambert", reflectance = { type = "yarn", warp = {0.6, 0.1, 0.1}, weft = {0.1, 0.1, 0.5} } } },
  shapes = { { type = "rectangle", material = "cloth",
               frame_map = { type = "weave", pattern = "plain", tiles = {P.tiles, P.tiles} } } },
}"#;

#[test]
fn a_scene_parameter_by_slider_param_and_batch_job_gives_one_image() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let scene = write(d, "scene.lua", PSCENE);
    let out = d.join("out.exr");
    let (mut w, addr) = serve(&scene, &out, &[]);
    w.wait_for("done: 2 spp", 20);
    let s = status(&addr);
    let t = s["sliders"]
        .as_array()
        .unwrap()
        .iter()
        .find(|x| x["path"] == "tiles")
        .cloned();
    let t = t.unwrap_or_else(|| panic!("{s}"));
    assert_eq!(
        (t["via"].as_str(), t["min"].as_f64(), t["max"].as_f64()),
        (Some("param"), Some(1.0), Some(50.0))
    );
    assert!(t["doc"].as_str().unwrap().contains("weave repeats"));
    let (_, r) = set(&addr, "tiles", "5");
    assert_eq!(r["flag"], "--param tiles=5");
    next_rebuild(&mut w, "2");
    drop(w);
    lustre(
        d,
        &[
            "render",
            "scene.lua",
            "-o",
            "param.exr",
            "--param",
            "tiles=5",
            "--quiet",
        ],
    );
    write(
        d,
        "b.lua",
        "batch.job { scene = 'scene.lua', params = { tiles = 5 }, output = 'batch.exr' }",
    );
    lustre(d, &["batch", "b.lua", "--quiet"]);
    assert_same_image(&out, &d.join("param.exr"));
    assert_same_image(&out, &d.join("batch.exr"));
    let (a, b) = (
        lustre::film::output::read(&d.join("param.exr")).unwrap(),
        lustre::film::output::read(&d.join("batch.exr")).unwrap(),
    );
    assert_eq!(
        a.pixels, b.pixels,
        "the batch job and --param agree exactly"
    );
}

#[test]
fn events_push_every_change_and_end_with_the_watch() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let scene = write(d, "scene.lua", &SCENE.replace("ALPHA", "0.05"));
    let (mut w, addr) = serve(&scene, &d.join("out.png"), &[]);
    w.wait_for("done: 4 spp", 20);
    let mut s = std::net::TcpStream::connect(&addr).unwrap();
    write!(s, "GET /events HTTP/1.1\r\nHost: {addr}\r\n\r\n").unwrap();
    s.set_read_timeout(Some(Duration::from_secs(20))).unwrap();
    let mut r = BufReader::new(s);
    let mut head = String::new();
    r.read_line(&mut head).unwrap();
    assert!(head.contains("200"), "{head}");
    // Each event is the status; the first is the current one.
    let mut next = || loop {
        let mut l = String::new();
        assert!(r.read_line(&mut l).unwrap() > 0, "the stream ended");
        if let Some(j) = l.strip_prefix("data: ") {
            return serde_json::from_str::<serde_json::Value>(j).unwrap();
        }
    };
    let first = next();
    assert_eq!(
        (first["render"].as_u64(), first["done"].as_bool()),
        (Some(1), Some(true))
    );
    std::thread::sleep(Duration::from_millis(300));
    std::fs::write(&scene, SCENE.replace("ALPHA", "0.1")).unwrap();
    // The edit arrives without asking: the change seen, the reload, then the finished render.
    let mut texts = vec![];
    loop {
        let e = next();
        texts.extend(
            e["log"]
                .as_array()
                .unwrap()
                .iter()
                .map(|l| l["text"].as_str().unwrap().to_string()),
        );
        if e["render"] == 2 && e["done"] == true {
            break;
        }
    }
    assert!(
        texts.iter().any(|t| t == "change seen: scene.lua"),
        "{texts:?}"
    );
    assert!(
        texts.iter().any(|t| t == "reloading: scene.lua changed"),
        "{texts:?}"
    );
    // The watch ends: so does the stream.
    drop(w);
    let mut rest = Vec::new();
    assert!(
        r.read_to_end(&mut rest).is_ok(),
        "the stream ends with the watch"
    );
}

fn chromium_or_fail(d: &Path) {
    assert!(
        browser_dom("about:blank", &d.join("probe")).is_some(),
        "the browser test cannot run: no /usr/bin/chromium or /usr/bin/chromium-browser"
    );
}

#[test]
#[ignore = "needs Chromium (apt-get install chromium; .ci/run installs it, then runs this with --ignored)"]
fn browser_sliders_render_as_set_and_param_and_show_the_flag() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    chromium_or_fail(d);
    let scene = write(d, "scene.lua", &SCENE.replace("ALPHA", "0.05"));
    let out = d.join("out.exr");
    let (mut w, addr) = serve(&scene, &out, &[]);
    w.wait_for("done: 4 spp", 20);
    // The page lists the sliders by key path, with the declared meaning as tooltip.
    let dom = browser_dom(
        &format!("http://{addr}/?set=materials.steel.alpha_u=0.35"),
        &d.join("p1"),
    )
    .unwrap();
    assert_eq!(
        attr(&dom, "readout", "data-transport").as_deref(),
        Some("events"),
        "pushed, not polled"
    );
    let row = dom
        .find("data-path=\"materials.steel.alpha_u\"")
        .unwrap_or_else(|| panic!("{dom}"));
    assert!(
        dom[row..row + 300].contains("roughness"),
        "{}",
        &dom[row..row + 300]
    );
    assert!(dom.contains("<legend>materials.steel</legend>"));
    // The move: the page shows the flag to copy; the watch re-renders as `render --set`, the
    // steel alone.
    assert_eq!(text(&dom, "set-line"), "--set materials.steel.alpha_u=0.35");
    w.wait_for("slider: --set materials.steel.alpha_u=0.35", 10);
    let line = next_rebuild(&mut w, "4");
    assert!(
        line.starts_with("rebuilt: material materials.steel "),
        "{line}"
    );
    lustre(
        d,
        &[
            "render",
            "scene.lua",
            "-o",
            "set.exr",
            "--set",
            "materials.steel.alpha_u=0.35",
            "--quiet",
        ],
    );
    assert_same_image(&out, &d.join("set.exr"));
    // The page then shows the value in use and the command line of every slider value.
    let dom = browser_dom(&format!("http://{addr}/"), &d.join("p2")).unwrap();
    assert!(
        text(&dom, "command").contains("--set materials.steel.alpha_u=0.35"),
        "{}",
        text(&dom, "command")
    );
    assert!(!text(&dom, "first-pass").is_empty());
    drop(w);
    // A declared parameter moved on the page: the same image as --param.
    let pscene = write(d, "p.lua", PSCENE);
    let pout = d.join("pout.exr");
    let (mut w, addr) = serve(&pscene, &pout, &[]);
    w.wait_for("done: 2 spp", 20);
    let dom = browser_dom(&format!("http://{addr}/?set=tiles=5"), &d.join("p3")).unwrap();
    assert_eq!(text(&dom, "set-line"), "--param tiles=5");
    w.wait_for("slider: --param tiles=5", 10);
    next_rebuild(&mut w, "2");
    lustre(
        d,
        &[
            "render",
            "p.lua",
            "-o",
            "param.exr",
            "--param",
            "tiles=5",
            "--quiet",
        ],
    );
    assert_same_image(&pout, &d.join("param.exr"));
}

#[test]
#[ignore = "needs Chromium (apt-get install chromium; .ci/run installs it, then runs this with --ignored)"]
fn browser_every_control_is_a_named_tab_stop() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    chromium_or_fail(d);
    let scene = write(d, "scene.lua", &SCENE.replace("ALPHA", "0.05"));
    let (mut w, addr) = serve(&scene, &d.join("out.exr"), &[]);
    w.wait_for("done: 4 spp", 20);
    let dom = browser_dom(&format!("http://{addr}/?a11y=1"), &d.join("p1")).unwrap();
    let stops = attr(&dom, "readout", "data-tab-stops").unwrap_or_else(|| panic!("{dom}"));
    let stops: Vec<&str> = stops.split(' ').collect();
    // Every control of the page, the image and the sliders (a range and a number field per
    // value) are reached by Tab, in reading order.
    let controls = [
        "exp-down", "exposure", "exp-up", "mode", "clip", "fit", "one", "compare", "split", "png",
        "view", "copy", "reset",
    ];
    let at = |id: &str| stops.iter().position(|s| *s == id);
    let mut last = 0;
    for c in controls {
        let i = at(c).unwrap_or_else(|| panic!("{c} is no Tab stop: {stops:?}"));
        assert!(i >= last, "{c} out of order: {stops:?}");
        last = i;
    }
    assert!(
        at("sl-materials_steel_alpha_u").is_some(),
        "the roughness slider: {stops:?}"
    );
    assert!(
        stops.iter().filter(|s| **s == "input").count() >= 2,
        "{stops:?}"
    );
    assert_eq!(
        attr(&dom, "readout", "data-unnamed").as_deref(),
        Some(""),
        "every Tab stop has a name"
    );
}
