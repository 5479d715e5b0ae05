//! `lustre watch` driven for real: edits to the camera, a required module, a broken save and a
//! save by rename each re-render (or report the error and keep going), and the final image equals
//! a fresh `lustre render` of the final files.

mod common;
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

struct Watch {
    child: Child,
    lines: Receiver<String>,
    seen: Vec<String>,
}

impl Watch {
    /// Waits for a line containing `text`; panics with the transcript after `secs`.
    fn wait_for(&mut self, text: &str, secs: u64) {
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
    let mut child = Command::new(env!("CARGO_BIN_EXE_lustre"))
        .args([
            "watch",
            scene.to_str().unwrap(),
            "-o",
            out.to_str().unwrap(),
        ])
        .stdout(Stdio::piped())
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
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

/// Asserts that `out` equals a fresh `lustre render` of `scene` (up to float summation order).
fn assert_fresh(scene: &std::path::Path, out: &std::path::Path) {
    let fresh = out.with_file_name("fresh.exr");
    let r = Command::new(env!("CARGO_BIN_EXE_lustre"))
        .args([
            "render",
            scene.to_str().unwrap(),
            "-o",
            fresh.to_str().unwrap(),
            "--quiet",
        ])
        .output()
        .unwrap();
    assert!(r.status.success());
    let (a, b) = (
        lustre::film::output::read(out).unwrap(),
        lustre::film::output::read(&fresh).unwrap(),
    );
    for (p, q) in a.pixels.iter().zip(&b.pixels) {
        assert!(
            (*p - *q).abs().max_element() <= 1e-5 * q.max_element().max(1.0),
            "{p} vs {q}"
        );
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
    assert_fresh(&scene, &out);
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
    assert_fresh(&scene, &out);
}
