//! The HDR preview of `lustre watch --serve`: `/image.bin` carries the render's own floats,
//! `/before.bin` the previous scene version's finished image (kept through a broken save), and in
//! headless Chromium the page's probe shows those floats and its canvas the colours exposure,
//! view and clipping make of them (read back from the canvas, compared with sRGB computed here).
//! The page takes its settings from the URL (`?exposure=1&mode=linear&probe=3,4&compare=diff`) and
//! writes what it computed into `#readout`'s data attributes, which `--dump-dom` shows.

use crate::common::write;
use crate::watch::{attr, browser_dom, get, start_with, status, text, Watch};
use std::path::Path;
use std::time::Duration;

/// A small sphere under a constant sky: the corners see the sky's radiance, exactly.
const SCENE: &str = r#"
return {
  film = { width = 40, height = 30, spp = 8 },
  camera = { origin = {0, 0, 4}, target = {0, 0, 0}, fov = 40 },
  lights = { { type = "constant", radiance = SKY } },
  materials = { m = { type = "lambert", reflectance = {0.8, 0.5, 0.2} } },
  shapes = { { type = "sphere", material = "m", radius = 0.6 } },
}"#;

const SKY_A: [f32; 3] = [0.05, 0.2, 0.4];
const SKY_B: [f32; 3] = [0.3, 0.1, 0.02];

fn scene_text(sky: [f32; 3]) -> String {
    SCENE.replace("SKY", &format!("{{{}, {}, {}}}", sky[0], sky[1], sky[2]))
}

/// Starts `lustre watch scene -o out --serve 0`; returns the watch and the page's address.
fn serve(scene: &Path, out: &Path) -> (Watch, String) {
    let mut w = start_with(scene, out, &["--serve", "0"], None);
    w.wait_for("serving the preview at http://", 10);
    let addr = w.seen.last().unwrap().split("http://").nth(1).unwrap();
    let addr = addr.trim_end_matches('/').to_string();
    (w, addr)
}

/// Decodes `/image.bin`: width, height and RGB pixels.
fn decode(bin: &[u8]) -> (u32, u32, Vec<[f32; 3]>) {
    assert_eq!(&bin[..4], b"LSF3");
    let u = |i: usize| u32::from_le_bytes(bin[i..i + 4].try_into().unwrap());
    let (w, h) = (u(4), u(8));
    assert_eq!(bin.len(), 12 + (w * h * 12) as usize);
    let f: Vec<f32> = bin[12..]
        .chunks_exact(4)
        .map(|c| f32::from_le_bytes(c.try_into().unwrap()))
        .collect();
    (
        w,
        h,
        f.chunks_exact(3).map(|c| [c[0], c[1], c[2]]).collect(),
    )
}

/// Asserts that `bin` holds exactly the floats of the EXR at `exr`.
fn assert_bin_is(bin: &[u8], exr: &Path) {
    let (w, h, px) = decode(bin);
    let img = lustre::film::output::read(exr).unwrap();
    assert_eq!((w, h), (img.width, img.height));
    for (p, q) in px.iter().zip(&img.pixels) {
        assert_eq!(*p, [q.x, q.y, q.z]);
    }
}

/// A fresh `lustre render` of `scene` to `out` (EXR).
fn render(scene: &Path, out: &Path) -> lustre::film::Image {
    let r = std::process::Command::new(env!("CARGO_BIN_EXE_lustre"))
        .args(["render", scene.to_str().unwrap(), "-o"])
        .arg(out)
        .arg("--quiet")
        .output()
        .unwrap();
    assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    lustre::film::output::read(out).unwrap()
}

#[test]
fn preview_serves_linear_images_and_keeps_the_one_before_an_edit() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let scene = write(d, "scene.lua", &scene_text(SKY_A));
    let out = d.join("out.exr");
    let (mut w, addr) = serve(&scene, &out);
    w.wait_for("done: 8 spp", 20);
    let (head, bin_a) = get(&addr, "/image.bin");
    assert!(head.contains("200"), "{head}");
    // The floats of the pass the watch wrote, exactly, and of a fresh render up to summation
    // order; the sky's pixels are its radiance.
    assert_bin_is(&bin_a, &out);
    let fresh = render(&scene, &d.join("fresh.exr"));
    let (_, _, px) = decode(&bin_a);
    for (p, q) in px.iter().zip(&fresh.pixels) {
        for c in 0..3 {
            assert!(
                (p[c] - q[c]).abs() <= 1e-5 * q[c].abs().max(1.0),
                "{p:?} vs {q}"
            );
        }
    }
    assert_eq!(px[0], SKY_A);
    let s = status(&addr);
    assert_eq!(
        (s["width"].as_u64(), s["height"].as_u64()),
        (Some(40), Some(30))
    );
    assert!(s["before_version"].is_null(), "{s}");
    assert_eq!(s["done"], true);
    assert_eq!(s["render"], 1);
    assert_eq!(s["eta_seconds"], 0.0);
    let noise = s["noise"].as_f64().unwrap();
    assert!(noise > 0.0 && noise < 0.5, "{s}");
    assert!(s["pass_seconds"].as_f64().unwrap() > 0.0, "{s}");
    assert!(get(&addr, "/before.bin").0.contains("404"));
    // An edit: the finished image of the first version becomes the before image.
    std::thread::sleep(Duration::from_millis(300));
    std::fs::write(&scene, scene_text(SKY_B)).unwrap();
    w.wait_for("loaded", 10);
    w.wait_for("done: 8 spp", 10);
    let (head, before) = get(&addr, "/before.bin");
    assert!(head.contains("200"), "{head}");
    assert_eq!(before, bin_a, "the before image is the first version's");
    let bin_b = get(&addr, "/image.bin").1;
    assert_bin_is(&bin_b, &out);
    assert_eq!(decode(&bin_b).2[0], SKY_B);
    let s = status(&addr);
    assert_eq!(s["render"], 2);
    let bv = s["before_version"].as_u64().unwrap();
    // A broken save keeps both images.
    std::fs::write(&scene, "return {\n  film = ").unwrap();
    w.wait_for("error: ", 10);
    let s = status(&addr);
    assert!(s["error"].as_str().unwrap().contains("scene.lua:"), "{s}");
    assert_eq!(s["before_version"].as_u64(), Some(bv));
    assert_eq!(get(&addr, "/before.bin").1, bin_a);
    assert_eq!(get(&addr, "/image.bin").1, bin_b);
}

/// The page's `#readout` after it ran with `query`: (data-linear, data-display, the DOM).
fn probe(url: &str, query: &str, profile: &Path) -> ([f32; 3], [u8; 3], String) {
    let dom = browser_dom(&format!("{url}?{query}"), profile).unwrap();
    let field =
        |name: &str| attr(&dom, "readout", name).unwrap_or_else(|| panic!("no {name} in {dom}"));
    let linear: Vec<f32> = field("data-linear")
        .split(',')
        .map(|v| v.parse::<f64>().unwrap() as f32)
        .collect();
    let shown: Vec<u8> = field("data-display")
        .split(',')
        .map(|v| v.parse().unwrap())
        .collect();
    (
        [linear[0], linear[1], linear[2]],
        [shown[0], shown[1], shown[2]],
        dom,
    )
}

/// 8-bit sRGB of a linear value, as PNG output writes it (computed here in f64).
fn srgb8(x: f64) -> u8 {
    let x = x.clamp(0.0, 1.0);
    let s = if x <= 0.003_130_8 {
        12.92 * x
    } else {
        1.055 * x.powf(1.0 / 2.4) - 0.055
    };
    (s * 255.0 + 0.5).floor() as u8
}

fn srgb8_of(v: [f32; 3], stops: f64) -> [u8; 3] {
    v.map(|c| srgb8(c as f64 * stops.exp2()))
}

fn url_of(addr: &str) -> String {
    format!("http://{addr}/")
}

fn chromium_or_fail(d: &Path) {
    assert!(
        browser_dom("about:blank", &d.join("probe")).is_some(),
        "the browser test cannot run: no /usr/bin/chromium or /usr/bin/chromium-browser"
    );
}

#[test]
#[ignore = "needs Chromium (apt-get install chromium; .ci/run installs it, then runs this with --ignored)"]
fn browser_probe_and_exposure_show_the_linear_values_as_computed() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    chromium_or_fail(d);
    let scene = write(d, "scene.lua", &scene_text(SKY_A));
    let out = d.join("out.png");
    let (mut w, addr) = serve(&scene, &out);
    w.wait_for("done: 8 spp", 20);
    let url = url_of(&addr);
    let fresh = render(&scene, &d.join("fresh.exr"));
    // The probe at a sky pixel shows the sky's radiance; the canvas shows its sRGB.
    let (lin, shown, dom) = probe(&url, "probe=0,0", &d.join("p0"));
    assert_eq!(lin, SKY_A);
    assert_eq!(shown, srgb8_of(SKY_A, 0.0));
    assert!(
        text(&dom, "probe").contains("(0, 0)"),
        "{}",
        text(&dom, "probe")
    );
    assert!(
        text(&dom, "pass-text").contains("8/8 spp"),
        "{}",
        text(&dom, "pass-text")
    );
    // +1 stop doubles the linear value before the sRGB curve; the probe stays linear.
    let (lin, shown, _) = probe(&url, "exposure=1&probe=0,0", &d.join("p1"));
    assert_eq!(lin, SKY_A);
    assert_eq!(shown, srgb8_of(SKY_A, 1.0));
    assert_ne!(shown, srgb8_of(SKY_A, 0.0));
    // The linear view: 255 · 2v.
    let (_, shown, _) = probe(&url, "exposure=1&mode=linear&probe=0,0", &d.join("p2"));
    assert_eq!(
        shown,
        SKY_A.map(|c| (c as f64 * 2.0 * 255.0 + 0.5).floor() as u8)
    );
    // +2 stops: blue reaches 1.6, clipped, shown magenta; without the indicator it saturates.
    let (_, shown, _) = probe(&url, "exposure=2&probe=0,0", &d.join("p3"));
    assert_eq!(shown, [255, 0, 255]);
    let (_, shown, _) = probe(&url, "exposure=2&clip=0&probe=0,0", &d.join("p4"));
    assert_eq!(shown, srgb8_of(SKY_A, 2.0));
    // False colour moves along its ramp with exposure.
    let (_, f0, _) = probe(&url, "mode=false&probe=0,0", &d.join("p5"));
    let (_, f1, _) = probe(&url, "mode=false&exposure=3&probe=0,0", &d.join("p6"));
    assert_ne!(f0, f1);
    assert_ne!(f0, srgb8_of(SKY_A, 0.0));
    // The page's sRGB table gives what the formula gives, at a million values.
    let dom = browser_dom(&format!("{url}?selftest=1"), &d.join("p8")).unwrap();
    assert_eq!(
        attr(&dom, "readout", "data-lut-mismatches").as_deref(),
        Some("0")
    );
    // A pixel on the sphere, zoomed in 8× (nearest neighbour): the probe shows the render's
    // EXR value there, the canvas its sRGB at −0.5 stops.
    let (x, y) = (20, 15);
    let (lin, shown, _) = probe(
        &url,
        &format!("zoom=8&exposure=-0.5&probe={x},{y}"),
        &d.join("p7"),
    );
    let q = fresh.get(x, y);
    for (c, v) in [q.x, q.y, q.z].into_iter().enumerate() {
        assert!((lin[c] - v).abs() <= 1e-5 * v.max(1.0), "{lin:?} vs {q}");
    }
    assert_ne!(lin, SKY_A, "a sphere pixel");
    assert_eq!(shown, srgb8_of(lin, -0.5));
}

#[test]
#[ignore = "needs Chromium (apt-get install chromium; .ci/run installs it, then runs this with --ignored)"]
fn browser_before_after_holds_the_previous_image_after_an_edit() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    chromium_or_fail(d);
    let scene = write(d, "scene.lua", &scene_text(SKY_A));
    let out = d.join("out.png");
    let (mut w, addr) = serve(&scene, &out);
    w.wait_for("done: 8 spp", 20);
    let url = url_of(&addr);
    let (_, _, dom) = probe(&url, "compare=before&probe=0,0", &d.join("p0"));
    assert!(
        attr(&dom, "readout", "data-before").is_none(),
        "no before yet"
    );
    assert!(text(&dom, "before-info").contains("no before image yet"));
    std::thread::sleep(Duration::from_millis(300));
    std::fs::write(&scene, scene_text(SKY_B)).unwrap();
    w.wait_for("loaded", 10);
    w.wait_for("done: 8 spp", 10);
    let before = |dom: &str| -> [f32; 3] {
        let v: Vec<f32> = attr(dom, "readout", "data-before")
            .unwrap()
            .split(',')
            .map(|v| v.parse::<f64>().unwrap() as f32)
            .collect();
        [v[0], v[1], v[2]]
    };
    // The before view shows the first version; the probe has both.
    let (lin, shown, dom) = probe(&url, "compare=before&probe=0,0", &d.join("p1"));
    assert_eq!((lin, before(&dom)), (SKY_B, SKY_A));
    assert_eq!(shown, srgb8_of(SKY_A, 0.0));
    assert_eq!(
        attr(&dom, "readout", "data-shown-layer").as_deref(),
        Some("before")
    );
    // The current view, and the split at either end.
    let (_, shown, _) = probe(&url, "compare=current&probe=0,0", &d.join("p2"));
    assert_eq!(shown, srgb8_of(SKY_B, 0.0));
    let (_, shown, _) = probe(&url, "compare=split&split=1&probe=0,0", &d.join("p3"));
    assert_eq!(shown, srgb8_of(SKY_A, 0.0));
    let (_, shown, _) = probe(&url, "compare=split&split=0&probe=0,0", &d.join("p4"));
    assert_eq!(shown, srgb8_of(SKY_B, 0.0));
    // The difference view: |B − A| through the same curve, +1 stop.
    let diff = [0, 1, 2].map(|c| srgb8(2.0 * (SKY_B[c] as f64 - SKY_A[c] as f64).abs()));
    let (_, shown, _) = probe(&url, "compare=diff&exposure=1&probe=0,0", &d.join("p5"));
    assert_eq!(shown, diff);
    // A broken save keeps both, and says so.
    std::fs::write(&scene, "return {\n  film = ").unwrap();
    w.wait_for("error: ", 10);
    let (lin, shown, dom) = probe(&url, "compare=before&probe=0,0", &d.join("p6"));
    assert_eq!((lin, before(&dom)), (SKY_B, SKY_A));
    assert_eq!(shown, srgb8_of(SKY_A, 0.0));
    assert!(
        text(&dom, "error").contains("scene.lua:"),
        "{}",
        text(&dom, "error")
    );
}

#[test]
#[ignore = "needs Firefox (apt-get install firefox-esr) and python3; not required in CI (the Chromium tests are)"]
fn firefox_runs_the_preview_page() {
    // benches/preview/firefox_check.py drives headless Firefox over WebDriver BiDi (Debian has
    // no geckodriver): push, probe, keyboard exposure, a parameter slider by keyboard, named
    // Tab stops, the stop message.
    let Some(firefox) = ["/usr/bin/firefox-esr", "/usr/bin/firefox"]
        .into_iter()
        .find(|p| Path::new(p).exists())
    else {
        eprintln!("skipped: no /usr/bin/firefox-esr or /usr/bin/firefox");
        return;
    };
    let script = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/benches/preview/firefox_check.py"
    );
    let out = std::process::Command::new("python3")
        .arg(script)
        .env("LUSTRE", env!("CARGO_BIN_EXE_lustre"))
        .env("FIREFOX", firefox)
        .output()
        .expect("python3");
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(
        out.status.success() && !text.contains("FAIL"),
        "{text}\n{}",
        String::from_utf8_lossy(&out.stderr)
    );
}
