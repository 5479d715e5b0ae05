//! `lustre watch` driven for real: edits to the camera, a required module, a broken save and a
//! save by rename each re-render (or report the error and keep going), and the final image equals
//! a fresh `lustre render` of the final files.

use crate::common;
use common::write;
use std::io::{BufRead, BufReader};
use std::process::{Child, Command, Stdio};
use std::sync::mpsc::{self, Receiver};
use std::time::{Duration, Instant};

const SCENE: &str = r#"
local look = require("look")
return {
  film = { width = 40, height = 30, spp = 8 },
  camera = { origin = {0, 0, 4}, target = {0, 0, 0}, fov = FOV },
  lights = { { type = "constant", radiance = 1 } },
  materials = { m = { type = "lambert", reflectance = look.color } },
  shapes = { { type = "sphere", material = "m" } },
}"#;

pub(crate) struct Watch {
    pub(crate) child: Child,
    pub(crate) lines: Receiver<String>,
    pub(crate) seen: Vec<String>,
}

impl Watch {
    /// Waits for a line containing `text`; panics with the transcript after `secs`.
    pub(crate) fn wait_for(&mut self, text: &str, secs: u64) {
        let end = Instant::now() + Duration::from_secs(secs);
        loop {
            let left = end.saturating_duration_since(Instant::now());
            match self.lines.recv_timeout(left) {
                Ok(l) => {
                    let hit = l.contains(text);
                    self.seen.push(l);
                    if hit {
                        return;
                    }
                }
                Err(_) => panic!(
                    "no {text:?} within {secs} s; output so far:\n{}",
                    self.seen.join("\n")
                ),
            }
        }
    }
}

impl Drop for Watch {
    fn drop(&mut self) {
        let _ = self.child.kill();
        let _ = self.child.wait();
    }
}

/// Starts `lustre watch scene -o out`.
fn start(scene: &std::path::Path, out: &std::path::Path) -> Watch {
    start_with(scene, out, &[], None)
}

/// Starts `lustre watch scene -o out EXTRA…`, with `LUSTRE_CACHE` set when given.
pub(crate) fn start_with(
    scene: &std::path::Path,
    out: &std::path::Path,
    extra: &[&str],
    cache: Option<&std::path::Path>,
) -> Watch {
    let mut cmd = Command::new(env!("CARGO_BIN_EXE_lustre"));
    cmd.args([
        "watch",
        scene.to_str().unwrap(),
        "-o",
        out.to_str().unwrap(),
    ])
    .args(extra)
    .stdout(Stdio::piped())
    .stderr(Stdio::null());
    if let Some(c) = cache {
        cmd.env("LUSTRE_CACHE", c);
    }
    let mut child = cmd.spawn().unwrap();
    let stdout = child.stdout.take().unwrap();
    let (tx, rx) = mpsc::channel();
    std::thread::spawn(move || {
        for l in BufReader::new(stdout).lines().map_while(Result::ok) {
            let _ = tx.send(l);
        }
    });
    Watch {
        child,
        lines: rx,
        seen: vec![],
    }
}

#[test]
fn watch_follows_edits_and_survives_broken_ones() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    write(d, "look.lua", "return { color = {0.8, 0.2, 0.2} }");
    let scene = write(d, "scene.lua", &SCENE.replace("FOV", "40"));
    let out = d.join("out.exr");
    let mut w = start(&scene, &out);
    w.wait_for("done: 8 spp", 20);
    assert!(out.is_file());
    // Give the watcher a moment to arm on the folder, then edit in place: the camera.
    std::thread::sleep(Duration::from_millis(300));
    std::fs::write(&scene, SCENE.replace("FOV", "30")).unwrap();
    w.wait_for("loaded", 10);
    w.wait_for("done: 8 spp", 10);
    // A required module.
    std::fs::write(d.join("look.lua"), "return { color = {0.2, 0.7, 0.3} }").unwrap();
    w.wait_for("loaded", 10);
    w.wait_for("done: 8 spp", 10);
    // A broken save: the error is reported with its line, the last image stays.
    std::fs::write(&scene, "return {\n  film = ").unwrap();
    w.wait_for("error: ", 10);
    assert!(
        w.seen.last().unwrap().contains("scene.lua:"),
        "{:?}",
        w.seen.last()
    );
    assert!(out.is_file());
    // A save by rename (as vim and VS Code do) recovers.
    let tmp = write(d, "scene.lua.tmp~", &SCENE.replace("FOV", "50"));
    std::fs::rename(&tmp, &scene).unwrap();
    w.wait_for("loaded", 10);
    w.wait_for("done: 8 spp", 10);
    drop(w);
    // The final image is the fresh render of the final files.
    common::assert_fresh_render(&scene, &out);
}

#[test]
fn a_soak_of_rapid_edits_ends_with_the_right_image() {
    // 300 saves a few milliseconds apart, every fifth one broken (syntax, runtime, bad value),
    // some by rename: the watcher must neither crash nor stall, and settle on the last save.
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    write(d, "look.lua", "return { color = {0.5, 0.5, 0.5} }");
    let scene = write(d, "scene.lua", &SCENE.replace("FOV", "40"));
    let out = d.join("out.exr");
    let mut w = start(&scene, &out);
    w.wait_for("done: 8 spp", 20);
    std::thread::sleep(Duration::from_millis(300));
    let broken = [
        "return {",
        "error('boom')",
        "return { film = { width = -1 } }",
    ];
    for i in 0..300 {
        let text = if i % 5 == 4 {
            broken[i % 3].to_string()
        } else {
            SCENE.replace("FOV", &(30 + i % 20).to_string())
        };
        if i % 7 == 0 {
            let tmp = write(d, "scene.lua.swp", &text);
            std::fs::rename(&tmp, &scene).unwrap();
        } else {
            std::fs::write(&scene, text).unwrap();
        }
        std::thread::sleep(Duration::from_millis(3));
    }
    std::fs::write(&scene, SCENE.replace("FOV", "49")).unwrap();
    // Wait for the render that follows the last write: a "done" with silence after it.
    let end = Instant::now() + Duration::from_secs(60);
    loop {
        w.wait_for("done: 8 spp", 30);
        match w.lines.recv_timeout(Duration::from_millis(1500)) {
            Err(_) => break,
            Ok(l) => w.seen.push(l),
        }
        assert!(Instant::now() < end, "never settled");
    }
    assert!(w.child.try_wait().unwrap().is_none(), "the watcher exited");
    drop(w);
    common::assert_fresh_render(&scene, &out);
}

/// A blocking HTTP GET on loopback; returns (status line, body).
pub(crate) fn get(addr: &str, path: &str) -> (String, Vec<u8>) {
    use std::io::{Read, Write};
    let mut s = std::net::TcpStream::connect(addr).unwrap();
    write!(
        s,
        "GET {path} HTTP/1.1\r\nHost: {addr}\r\nConnection: close\r\n\r\n"
    )
    .unwrap();
    let mut buf = Vec::new();
    s.read_to_end(&mut buf).unwrap();
    let split = buf.windows(4).position(|w| w == b"\r\n\r\n").unwrap();
    let head = String::from_utf8_lossy(&buf[..split]).to_string();
    (
        head.lines().next().unwrap().to_string(),
        buf[split + 4..].to_vec(),
    )
}

pub(crate) fn status(addr: &str) -> serde_json::Value {
    serde_json::from_slice(&get(addr, "/status").1).unwrap()
}

#[test]
fn the_preview_server_shows_passes_and_errors() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    write(d, "look.lua", "return { color = {0.8, 0.2, 0.2} }");
    let scene = write(d, "scene.lua", &SCENE.replace("FOV", "40"));
    let out = d.join("out.png");
    let mut w = start_with(&scene, &out, &["--serve", "0"], None);
    w.wait_for("serving the preview at http://", 10);
    let line = w.seen.last().unwrap().clone();
    let addr = line
        .split("http://")
        .nth(1)
        .unwrap()
        .trim_end_matches('/')
        .to_string();
    assert!(
        addr.starts_with("127.0.0.1:"),
        "a bare port binds loopback: {addr}"
    );
    w.wait_for("done: 8 spp", 20);
    let (head, page) = get(&addr, "/");
    assert!(head.contains("200"), "{head}");
    let page = String::from_utf8(page).unwrap();
    assert!(page.contains("/status") && page.contains("/image.bin") && page.contains("/image.png"));
    let s = status(&addr);
    assert_eq!(s["spp"], 8);
    assert_eq!(s["total_spp"], 8);
    assert!(s["error"].is_null());
    let (head, png) = get(&addr, "/image.png");
    assert!(head.contains("200"));
    assert_eq!(&png[..8], b"\x89PNG\r\n\x1a\n", "a PNG");
    // A broken edit shows in place; the image stays.
    std::thread::sleep(Duration::from_millis(300));
    let v0 = s["version"].as_u64().unwrap();
    std::fs::write(&scene, "return {\n  film = ").unwrap();
    w.wait_for("error: ", 10);
    let s = status(&addr);
    assert!(s["error"].as_str().unwrap().contains("scene.lua:"), "{s}");
    assert!(s["version"].as_u64().unwrap() > v0);
    assert_eq!(&get(&addr, "/image.png").1[..8], b"\x89PNG\r\n\x1a\n");
    // The fix clears it.
    std::fs::write(&scene, SCENE.replace("FOV", "35")).unwrap();
    w.wait_for("done: 8 spp", 10);
    let s = status(&addr);
    assert!(s["error"].is_null());
    // The status says what the reload rebuilt: a camera edit, so nothing; the material is
    // reused.
    assert_eq!(s["reload"]["rebuilt"], serde_json::json!([]), "{s}");
    assert_eq!(s["reload"]["reused"]["material"], 1, "{s}");
    assert!(get(&addr, "/nope").0.contains("404"));
}

/// The page as headless Chromium sees it after its scripts ran (`None` without Chromium). The
/// page is asked to `settle`: to close its event stream once it has nothing more to wait for,
/// so that the browser's virtual time (which an open stream holds) runs out and it prints.
pub(crate) fn browser_dom(url: &str, profile: &std::path::Path) -> Option<String> {
    let url = if !url.starts_with("http") {
        url.to_string()
    } else if url.contains('?') {
        format!("{url}&settle=1")
    } else {
        format!("{url}?settle=1")
    };
    let chromium = ["/usr/bin/chromium", "/usr/bin/chromium-browser"]
        .into_iter()
        .find(|p| std::path::Path::new(p).exists())?;
    let out = Command::new(chromium)
        .args([
            "--headless",
            "--no-sandbox",
            "--disable-gpu",
            "--disable-quic",
            "--no-first-run",
            "--disable-background-networking",
            "--disable-component-update",
            "--disable-sync",
            "--virtual-time-budget=3000",
            "--dump-dom",
        ])
        .arg(format!("--user-data-dir={}", profile.display()))
        .arg(&url)
        .stderr(Stdio::null())
        .output()
        .ok()?;
    Some(String::from_utf8_lossy(&out.stdout).to_string())
}

/// The value of `attr="…"` on the element with `id="id"` in a DOM dump.
pub(crate) fn attr(dom: &str, id: &str, attr: &str) -> Option<String> {
    let start = dom.find(&format!("id=\"{id}\""))?;
    let tag_start = dom[..start].rfind('<')?;
    let tag_end = start + dom[start..].find('>')?;
    let tag = &dom[tag_start..tag_end];
    let key = format!("{attr}=\"");
    let i = tag.find(&key)? + key.len();
    Some(tag[i..i + tag[i..].find('"')?].to_string())
}

/// The text inside the element with `id="id"`.
pub(crate) fn text(dom: &str, id: &str) -> String {
    let start = dom.find(&format!("id=\"{id}\"")).unwrap();
    let open = start + dom[start..].find('>').unwrap() + 1;
    dom[open..open + dom[open..].find('<').unwrap()].to_string()
}

/// Needs Chromium, which a plain machine lacks: ignored, so that `cargo test` lists it as such
/// instead of passing without running. `.ci/run` installs Chromium and then runs it with
/// `--ignored`, where a missing browser is a failure.
#[test]
#[ignore = "needs Chromium (apt-get install chromium; .ci/run installs it, then runs this with --ignored)"]
fn browser_shows_the_preview_page_updating() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    assert!(
        browser_dom("about:blank", &d.join("probe")).is_some(),
        "the browser test cannot run: no /usr/bin/chromium or /usr/bin/chromium-browser"
    );
    write(d, "look.lua", "return { color = {0.8, 0.2, 0.2} }");
    let scene = write(d, "scene.lua", &SCENE.replace("FOV", "40"));
    let out = d.join("out.png");
    let mut w = start_with(&scene, &out, &["--serve", "0"], None);
    w.wait_for("serving the preview at http://", 10);
    let url = w
        .seen
        .last()
        .unwrap()
        .split("at ")
        .nth(1)
        .unwrap()
        .to_string();
    w.wait_for("done: 8 spp", 20);
    let dom = browser_dom(&url, &d.join("p1")).unwrap();
    assert!(
        text(&dom, "status").contains("8/8 spp"),
        "{}",
        text(&dom, "status")
    );
    assert_eq!(
        attr(&dom, "image", "data-width").as_deref(),
        Some("40"),
        "the image loaded"
    );
    let shown1: u64 = attr(&dom, "image", "data-shown").unwrap().parse().unwrap();
    // An edit: the page shows a newer image.
    std::thread::sleep(Duration::from_millis(300));
    std::fs::write(&scene, SCENE.replace("FOV", "30")).unwrap();
    w.wait_for("loaded", 10);
    w.wait_for("done: 8 spp", 10);
    let dom = browser_dom(&url, &d.join("p2")).unwrap();
    let shown2: u64 = attr(&dom, "image", "data-shown").unwrap().parse().unwrap();
    assert!(shown2 > shown1, "image version {shown1} → {shown2}");
    assert!(text(&dom, "error").is_empty());
    // A broken edit: the error appears in place, the last image stays.
    std::fs::write(&scene, "return {\n  film = ").unwrap();
    w.wait_for("error: ", 10);
    let dom = browser_dom(&url, &d.join("p3")).unwrap();
    assert!(
        text(&dom, "error").contains("scene.lua:"),
        "{}",
        text(&dom, "error")
    );
    assert_eq!(attr(&dom, "image", "data-width").as_deref(), Some("40"));
}

const KSCENE: &str = r#"
return {
  film = { width = 24, height = 16, spp = 2 },
  camera = { origin = {0, 0, 4}, target = {0, 0, 0}, fov = FOV },
  lights = { { type = "constant", radiance = 1 } },
  materials = { m = { type = "kirchhoff", incident = {6, 16}, lobe = 16,
    microsurface = { type = "grating", amplitude = AMP, period = 2, size = 8 } } },
  shapes = { { type = "sphere", material = "m" } },
}"#;

#[test]
fn reloads_reuse_tables_that_did_not_change() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let scene = write(
        d,
        "k.lua",
        &KSCENE.replace("FOV", "40").replace("AMP", "0.05"),
    );
    let out = d.join("out.exr");
    let mut w = start_with(&scene, &out, &[], Some(&d.join("cache")));
    // The "loaded in" line and the "rebuilt:" line after it.
    let reload = |w: &mut Watch| -> String {
        w.wait_for("loaded in", 20);
        let loaded = w.seen.last().unwrap().clone();
        w.wait_for("rebuilt:", 20);
        let rebuilt = w.seen.last().unwrap().clone();
        w.wait_for("done: 2 spp", 20);
        format!("{loaded}\n{rebuilt}")
    };
    let l = reload(&mut w);
    assert!(
        l.contains("tables: 1 computed") && l.contains("material materials.m"),
        "{l}"
    );
    std::thread::sleep(Duration::from_millis(300));
    // A camera edit rebuilds nothing: the material (and its table) is reused whole.
    std::fs::write(&scene, KSCENE.replace("FOV", "30").replace("AMP", "0.05")).unwrap();
    let l = reload(&mut w);
    assert!(
        l.contains("tables: 0 computed")
            && l.contains("rebuilt: nothing;")
            && l.contains("1 material"),
        "{l}"
    );
    // A microsurface edit rebuilds that material and tabulates its table; reverting it finds
    // the old material.
    std::fs::write(&scene, KSCENE.replace("FOV", "30").replace("AMP", "0.06")).unwrap();
    let l = reload(&mut w);
    assert!(
        l.contains("tables: 1 computed") && l.contains("rebuilt: material materials.m"),
        "{l}"
    );
    std::fs::write(&scene, KSCENE.replace("FOV", "30").replace("AMP", "0.05")).unwrap();
    let l = reload(&mut w);
    assert!(
        l.contains("tables: 0 computed")
            && l.contains("rebuilt: nothing;")
            && l.contains("1 material"),
        "{l}"
    );
    drop(w);
    // A new session (memory empty) finds the reverted table in the disk cache.
    let mut w = start_with(&scene, &out, &[], Some(&d.join("cache")));
    let l = reload(&mut w);
    assert!(
        l.contains("tables: 0 computed") && l.contains("1 reused"),
        "{l}"
    );
}

const ISCENE: &str = r#"
local look = require("look")
local k = COUNT
return {
  film = { width = 32, height = 24, spp = 2 },
  camera = { origin = {0, 1, 5}, target = {0, 0, 0}, fov = FOV },
  lights = { { type = "constant", radiance = 1 },
             { type = "point", position = {2, 4, 3}, intensity = 20 } },
  materials = {
    brushed = { type = "microfacet", alpha_u = ALPHA, alpha_v = 0.3 },
    matte = { type = "lambert", reflectance = look.color },
  },
  shapes = {
    { type = "sphere", center = {-1, 0, 0}, radius = 0.8, material = "brushed",
      frame_map = { fn = function(u, v)
        local a = math.sin(k * 6.2832 * u)
        return {a, 1 - math.abs(a), 0}, {0, 0, 1}
      end, resolution = 32 } },
    { type = "mesh", file = "tri.obj", material = "matte" },
    { type = "rectangle", material = "matte",
      to_world = { { scale = {4, 4, 1} }, { rotate = {1, 0, 0, -90} }, { translate = {0, -1, 0} } } },
  },
}"#;

const OBJ: &str = "v 0 -1 0\nv 1.5 -1 0\nv 0.7 Y 0\nf 1 2 3\n";

#[test]
fn reloads_rebuild_only_the_parts_that_changed() {
    // Camera, frame map, material, required module and mesh edits (one by rename, with a
    // broken save between): each re-renders, the `rebuilt:` line names exactly the parts the
    // edit touched, and the final image equals a fresh render of the final files.
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let scene_text = |fov: &str, count: &str, alpha: &str| {
        ISCENE
            .replace("FOV", fov)
            .replace("COUNT", count)
            .replace("ALPHA", alpha)
    };
    write(d, "look.lua", "return { color = {0.6, 0.6, 0.6} }");
    write(d, "tri.obj", &OBJ.replace('Y', "0.6"));
    let scene = write(d, "scene.lua", &scene_text("40", "4", "0.05"));
    let out = d.join("out.exr");
    let mut w = start(&scene, &out);
    let rebuilt = |w: &mut Watch| -> String {
        w.wait_for("rebuilt:", 20);
        let line = w.seen.last().unwrap().clone();
        w.wait_for("done: 2 spp", 20);
        line
    };
    let first = rebuilt(&mut w);
    for part in [
        "material materials.brushed",
        "material materials.matte",
        "map shapes[1].frame_map",
        "mesh shapes[2]",
        "bvh shapes",
    ] {
        assert!(first.contains(part), "{part} not in {first}");
    }
    std::thread::sleep(Duration::from_millis(300));
    let only = |line: &str, parts: &[&str]| {
        let built = line
            .strip_prefix("rebuilt: ")
            .and_then(|l| l.split("; reused").next())
            .unwrap_or_else(|| panic!("{line}"));
        let names: Vec<String> = if built == "nothing" {
            vec![]
        } else {
            built
                .split(", ")
                .map(|p| p.rsplitn(3, ' ').nth(2).unwrap().to_string())
                .collect()
        };
        assert_eq!(names, parts, "{line}");
    };
    // The camera: nothing is rebuilt.
    std::fs::write(&scene, scene_text("30", "4", "0.05")).unwrap();
    only(&rebuilt(&mut w), &[]);
    // The frame map (a local it captures): that map alone.
    std::fs::write(&scene, scene_text("30", "7", "0.05")).unwrap();
    only(&rebuilt(&mut w), &["map shapes[1].frame_map"]);
    // A material: that material alone.
    std::fs::write(&scene, scene_text("30", "7", "0.2")).unwrap();
    only(&rebuilt(&mut w), &["material materials.brushed"]);
    // A required module read by the other material: that material alone.
    std::fs::write(d.join("look.lua"), "return { color = {0.2, 0.5, 0.7} }").unwrap();
    only(&rebuilt(&mut w), &["material materials.matte"]);
    // A broken save keeps the session; a save by rename of the mesh rebuilds that mesh (and the
    // top-level BVH over the shapes).
    std::fs::write(&scene, "return { film = ").unwrap();
    w.wait_for("error: ", 10);
    std::fs::write(&scene, scene_text("30", "7", "0.2")).unwrap();
    only(&rebuilt(&mut w), &[]);
    let tmp = write(d, "tri.obj.tmp~", &OBJ.replace('Y', "0.9"));
    std::fs::rename(&tmp, d.join("tri.obj")).unwrap();
    only(&rebuilt(&mut w), &["mesh shapes[2]", "bvh shapes"]);
    drop(w);
    common::assert_fresh_render(&scene, &out);
}

/// One tev packet: type and payload.
fn read_packet(s: &mut std::net::TcpStream) -> Option<(u8, Vec<u8>)> {
    use std::io::Read;
    let mut len = [0u8; 4];
    s.read_exact(&mut len).ok()?;
    let len = u32::from_le_bytes(len) as usize;
    let mut rest = vec![0u8; len - 4];
    s.read_exact(&mut rest).ok()?;
    Some((rest[0], rest[1..].to_vec()))
}

/// Reads a NUL-terminated string at `*at`.
fn cstr(b: &[u8], at: &mut usize) -> String {
    let end = b[*at..].iter().position(|&c| c == 0).unwrap() + *at;
    let s = String::from_utf8(b[*at..end].to_vec()).unwrap();
    *at = end + 1;
    s
}

fn int<const N: usize>(b: &[u8], at: &mut usize) -> i64 {
    let mut v = [0u8; 8];
    v[..N].copy_from_slice(&b[*at..*at + N]);
    *at += N;
    if N == 4 {
        i32::from_le_bytes(v[..4].try_into().unwrap()) as i64
    } else {
        i64::from_le_bytes(v)
    }
}

#[test]
fn passes_reach_a_tev_viewer() {
    // A stand-in for tev on loopback decodes the packets as tev's protocol defines them
    // (CreateImage, then UpdateImage v3 blocks); the last full update must equal the output.
    let listener = std::net::TcpListener::bind("127.0.0.1:0").unwrap();
    let port = listener.local_addr().unwrap().port().to_string();
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    write(d, "look.lua", "return { color = {0.8, 0.3, 0.1} }");
    let scene = write(d, "scene.lua", &SCENE.replace("FOV", "40"));
    let out = d.join("out.exr");
    let mut w = start_with(&scene, &out, &["--tev", &port], None);
    let (mut s, _) = listener.accept().unwrap();
    s.set_read_timeout(Some(Duration::from_secs(20))).unwrap();
    let (kind, b) = read_packet(&mut s).unwrap();
    assert_eq!(kind, 4, "CreateImage first");
    let mut at = 1; // grab focus
    assert!(cstr(&b, &mut at).ends_with("scene.lua"));
    let (width, height) = (int::<4>(&b, &mut at), int::<4>(&b, &mut at));
    assert_eq!((width, height), (40, 30));
    assert_eq!(int::<4>(&b, &mut at), 3);
    let names: Vec<String> = (0..3).map(|_| cstr(&b, &mut at)).collect();
    assert_eq!(names, ["R", "G", "B"]);
    w.wait_for("done: 8 spp", 20);
    drop(w);
    // Every update: a block of rows, channels at offsets 0, 1, 2 with stride 3.
    let mut image = vec![[f32::NAN; 3]; 40 * 30];
    let mut updates = 0;
    while let Some((kind, b)) = read_packet(&mut s) {
        assert_eq!(kind, 6, "UpdateImage v3");
        updates += 1;
        let mut at = 1;
        cstr(&b, &mut at);
        assert_eq!(int::<4>(&b, &mut at), 3);
        (0..3).for_each(|_| {
            cstr(&b, &mut at);
        });
        let (x, y, bw, bh) = (
            int::<4>(&b, &mut at),
            int::<4>(&b, &mut at),
            int::<4>(&b, &mut at),
            int::<4>(&b, &mut at),
        );
        assert_eq!((x, bw), (0, 40));
        let offsets: Vec<i64> = (0..3).map(|_| int::<8>(&b, &mut at)).collect();
        let strides: Vec<i64> = (0..3).map(|_| int::<8>(&b, &mut at)).collect();
        assert_eq!((offsets, strides), (vec![0, 1, 2], vec![3, 3, 3]));
        let floats: Vec<f32> = b[at..]
            .chunks_exact(4)
            .map(|c| f32::from_le_bytes(c.try_into().unwrap()))
            .collect();
        assert_eq!(floats.len() as i64, bw * bh * 3);
        for (i, px) in floats.chunks_exact(3).enumerate() {
            image[y as usize * 40 + i] = [px[0], px[1], px[2]];
        }
    }
    assert!(
        updates >= 5,
        "the preview and every pass: {updates} updates"
    );
    let last = lustre::film::output::read(&out).unwrap();
    for (p, q) in image.iter().zip(&last.pixels) {
        for c in 0..3 {
            assert!((p[c] - q[c]).abs() <= 1e-6, "{p:?} vs {q}");
        }
    }
}

#[test]
fn a_missing_tev_viewer_is_a_warning_not_an_error() {
    // Nothing listens on the port: the watch warns once and renders on.
    let port = {
        let l = std::net::TcpListener::bind("127.0.0.1:0").unwrap();
        l.local_addr().unwrap().port().to_string()
    };
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    write(d, "look.lua", "return { color = {0.5, 0.5, 0.5} }");
    let scene = write(d, "scene.lua", &SCENE.replace("FOV", "40"));
    let out = d.join("out.exr");
    let mut w = start_with(&scene, &out, &["--tev", &port], None);
    w.wait_for("done: 8 spp", 20);
    let warnings = w.seen.iter().filter(|l| l.contains("--tev")).count();
    assert_eq!(warnings, 1, "{:?}", w.seen);
}
