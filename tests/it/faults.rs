//! Faults stay where they happen: a script that no hook can interrupt (a pattern that
//! backtracks without end in `string.find`) ends one load of `lustre watch` or one job of
//! `lustre batch`, with a message naming the file, line and limit, and the watch or batch goes
//! on; a bake's time limit bounds its total time; exact-mode limit failures reach the watch; a
//! closed standard output ends a command quietly; a batch killed halfway resumes.

use crate::common;
use common::write;
use serde_json::Value;
use std::io::{BufRead, BufReader, Read};
use std::path::Path;
use std::process::{Child, Command, Output, Stdio};
use std::sync::mpsc::{self, Receiver};
use std::time::{Duration, Instant};

/// A small scene; `FOV` is replaced.
const SCENE: &str = r#"
return {
  film = { width = 40, height = 30, spp = 4 },
  camera = { origin = {0, 0, 4}, target = {0, 0, 0}, fov = FOV },
  lights = { { type = "constant", radiance = 1 } },
  materials = { m = { type = "lambert", reflectance = {0.7, 0.3, 0.2} } },
  shapes = { { type = "sphere", material = "m" } },
}"#;

/// A scene whose second line runs one `string.find` that backtracks for ever.
const STUCK: &str = "local s = string.rep(\"a\", 40)\nlocal x = s:find(string.rep(\"a*\", 30) .. \"b\")\nreturn {}\n";

fn lustre(dir: &Path, args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_lustre"))
        .args(args)
        .current_dir(dir)
        .env("LUSTRE_CACHE", "off")
        .output()
        .unwrap()
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

/// `lustre watch` with its stdout lines on a channel.
struct Watch {
    child: Child,
    lines: Receiver<String>,
    seen: Vec<String>,
}

impl Watch {
    fn start(dir: &Path, scene: &str, extra: &[&str]) -> Watch {
        let mut child = Command::new(env!("CARGO_BIN_EXE_lustre"))
            .args(["watch", scene, "-o", "out.exr"])
            .args(extra)
            .current_dir(dir)
            .env("LUSTRE_CACHE", "off")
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

    /// The next line containing `text` (panics with the transcript after `secs`).
    fn wait_for(&mut self, text: &str, secs: u64) -> String {
        let end = Instant::now() + Duration::from_secs(secs);
        loop {
            let left = end.saturating_duration_since(Instant::now());
            match self.lines.recv_timeout(left) {
                Ok(l) => {
                    self.seen.push(l.clone());
                    if l.contains(text) {
                        return l;
                    }
                }
                Err(_) => panic!(
                    "no {text:?} within {secs} s; output so far:\n{}",
                    self.seen.join("\n")
                ),
            }
        }
    }

    fn alive(&mut self) -> bool {
        self.child.try_wait().unwrap().is_none()
    }
}

impl Drop for Watch {
    fn drop(&mut self) {
        let _ = self.child.kill();
        let _ = self.child.wait();
    }
}

/// Asserts that `out` equals a fresh `lustre render` of `scene` (up to summation order).
fn assert_fresh(dir: &Path, scene: &str, out: &str) {
    let o = lustre(dir, &["render", scene, "-o", "fresh.exr", "--quiet"]);
    assert!(o.status.success(), "{}", stderr(&o));
    crate::common::assert_same_image(&dir.join(out), &dir.join("fresh.exr"));
}

#[test]
fn watch_survives_a_call_no_hook_can_interrupt() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    write(d, "scene.lua", &SCENE.replace("FOV", "40"));
    let mut w = Watch::start(d, "scene.lua", &["--time-limit", "0.3", "--serve", "0"]);
    let line = w.wait_for("serving the preview at http://", 20);
    let addr = line
        .split("http://")
        .nth(1)
        .unwrap()
        .trim_end_matches('/')
        .to_string();
    w.wait_for("done: 4 spp", 20);
    std::thread::sleep(Duration::from_millis(300));
    std::fs::write(d.join("scene.lua"), STUCK).unwrap();
    let err = w.wait_for("error: ", 30);
    assert!(
        err.contains("scene.lua:2:"),
        "names the file and line: {err}"
    );
    assert!(err.contains("0.3 s"), "names the limit: {err}");
    assert!(err.contains("cannot be interrupted"), "{err}");
    assert!(w.alive(), "the watch goes on");
    // The page shows it too, and keeps the last image.
    let status: Value = serde_json::from_slice(&http_get(&addr, "/status")).unwrap();
    assert!(
        status["error"].as_str().unwrap().contains("scene.lua:2:"),
        "{status}"
    );
    assert_eq!(&http_get(&addr, "/image.png")[..4], b"\x89PNG");
    // The next good save renders.
    std::fs::write(d.join("scene.lua"), SCENE.replace("FOV", "30")).unwrap();
    w.wait_for("done: 4 spp", 30);
    assert!(w.alive());
    drop(w);
    assert_fresh(d, "scene.lua", "out.exr");
}

/// A blocking HTTP GET on loopback; the body.
fn http_get(addr: &str, path: &str) -> Vec<u8> {
    use std::io::Write;
    let mut s = std::net::TcpStream::connect(addr).unwrap();
    write!(
        s,
        "GET {path} HTTP/1.1\r\nHost: {addr}\r\nConnection: close\r\n\r\n"
    )
    .unwrap();
    let mut buf = Vec::new();
    s.read_to_end(&mut buf).unwrap();
    let split = buf.windows(4).position(|w| w == b"\r\n\r\n").unwrap();
    buf[split + 4..].to_vec()
}

/// A scene whose frame map is exact and loops for ever away from the point load checks.
const EXACT_LOOP: &str = r#"
return {
  film = { width = 24, height = 18, spp = 2 },
  camera = { origin = {0, 0, 4}, target = {0, 0, 0}, fov = 40 },
  lights = { { type = "constant", radiance = 1 } },
  materials = { m = { type = "microfacet", alpha_u = 0.05, alpha_v = 0.3 } },
  shapes = { { type = "sphere", material = "m",
    frame_map = { mode = "exact", fn = function(u, v)
      if u < 0.4 then while true do end end
      return {1, 0, 0}, {0, 0, 1}
    end } } },
}"#;

#[test]
fn watch_reports_exact_map_limit_failures() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    write(d, "scene.lua", &SCENE.replace("FOV", "40"));
    let mut w = Watch::start(d, "scene.lua", &["--time-limit", "0.2"]);
    w.wait_for("done: 4 spp", 20);
    std::thread::sleep(Duration::from_millis(300));
    std::fs::write(d.join("scene.lua"), EXACT_LOOP).unwrap();
    let err = w.wait_for("error: ", 60);
    assert!(
        err.contains("shapes[1].frame_map") && err.contains("while rendering"),
        "{err}"
    );
    assert!(err.contains("scene.lua:"), "{err}");
    std::fs::write(d.join("scene.lua"), SCENE.replace("FOV", "35")).unwrap();
    w.wait_for("done: 4 spp", 30);
    assert!(w.alive());
}

#[test]
fn a_batch_job_that_runs_away_fails_alone() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    write(d, "scene.lua", &SCENE.replace("FOV", "40"));
    write(d, "stuck.lua", STUCK);
    write(
        d,
        "b.lua",
        r#"
batch.job { scene = "scene.lua", output = "out/a.png" }
batch.job { scene = "stuck.lua", output = "out/stuck.png" }
batch.job { scene = "scene.lua", output = "out/b.png", set = { ["camera.fov"] = 30 } }
batch.manifest("out/m.json")
"#,
    );
    let o = lustre(d, &["batch", "b.lua", "--time-limit", "0.3", "--quiet"]);
    let err = stderr(&o);
    assert_eq!(o.status.code(), Some(1), "{err}");
    assert!(!err.contains("panicked"), "{err}");
    assert!(err.contains("1 of 3 jobs failed"), "{err}");
    let m: Value =
        serde_json::from_str(&std::fs::read_to_string(d.join("out/m.json")).unwrap()).unwrap();
    let status: Vec<&str> = m["jobs"]
        .as_array()
        .unwrap()
        .iter()
        .map(|j| j["status"].as_str().unwrap())
        .collect();
    assert_eq!(status, ["rendered", "failed", "rendered"]);
    let msg = m["jobs"][1]["error"].as_str().unwrap();
    assert!(
        msg.contains("stuck.lua:2:") && msg.contains("0.3 s"),
        "names the file, line and limit: {msg}"
    );
    assert!(d.join("out/a.png").is_file() && d.join("out/b.png").is_file());
    assert!(!d.join("out/stuck.png").exists());
}

#[test]
fn a_bake_gets_the_time_limit_once_not_per_call() {
    // Each call takes about 2 ms, far below the 0.3 s limit, but 4096 of them take seconds.
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    write(
        d,
        "scene.lua",
        r#"
return {
  film = { width = 8, height = 8, spp = 1 },
  materials = { m = { type = "microfacet", alpha_u = 0.05, alpha_v = 0.3 } },
  shapes = { { type = "sphere", material = "m",
    frame_map = { resolution = 64, fn = function(u, v)
      local x = 0
      for i = 1, 100000 do x = x + i end
      return {1, 0, 0}, {0, 0, 1}
    end } } },
}"#,
    );
    let o = lustre(
        d,
        &["render", "scene.lua", "--time-limit", "0.3", "--quiet"],
    );
    let err = stderr(&o);
    assert_eq!(o.status.code(), Some(1), "{err}");
    assert!(
        err.contains("script ran longer than 0.3 s")
            && err.contains("`shapes[1].frame_map.fn` bake (scene.lua), over all its calls"),
        "{err}"
    );
    assert!(err.contains("scene.lua:"), "{err}");
}

/// Runs `lustre ARGS` with stdout a pipe that is closed after the first line; (status, stderr).
fn with_stdout_closed_early(dir: &Path, args: &[&str]) -> (Option<i32>, String) {
    let mut child = Command::new(env!("CARGO_BIN_EXE_lustre"))
        .args(args)
        .current_dir(dir)
        .env("LUSTRE_CACHE", "off")
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let mut out = BufReader::new(child.stdout.take().unwrap());
    let mut first = String::new();
    out.read_line(&mut first).unwrap();
    assert!(!first.is_empty());
    drop(out);
    let mut err = String::new();
    child
        .stderr
        .take()
        .unwrap()
        .read_to_string(&mut err)
        .unwrap();
    (child.wait().unwrap().code(), err)
}

#[test]
fn a_closed_stdout_ends_commands_quietly() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    write(d, "scene.lua", &SCENE.replace("FOV", "40"));
    // Many jobs, so the dry run is still printing when the pipe closes.
    write(
        d,
        "b.lua",
        "for i = 1, 20000 do batch.job { scene = 'scene.lua', output = 'out/' .. i .. '.png', set = { ['camera.fov'] = 20 + i % 40 } } end",
    );
    let (code, err) = with_stdout_closed_early(d, &["batch", "b.lua", "--dry-run"]);
    assert_eq!(code, Some(0), "{err}");
    assert!(
        !err.contains("panic") && !err.contains("Broken pipe"),
        "{err}"
    );
    let (code, err) = with_stdout_closed_early(d, &["plugins", "--markdown"]);
    assert_eq!(code, Some(0), "{err}");
    assert!(err.is_empty(), "{err}");
    let (code, err) = with_stdout_closed_early(
        d,
        &[
            "brdf",
            "scene.lua",
            "--material",
            "m",
            "--sample",
            "200000",
            "--wi",
            "0,0,1",
        ],
    );
    assert_eq!(code, Some(0), "{err}");
    assert!(err.is_empty(), "{err}");
}

#[test]
fn render_says_what_it_wrote_unless_quiet() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    write(d, "scene.lua", &SCENE.replace("FOV", "40"));
    let o = lustre(d, &["render", "scene.lua", "-o", "a.png"]);
    let err = stderr(&o);
    assert!(o.status.success(), "{err}");
    assert!(err.contains("wrote a.png (40×30, 4 spp) in "), "{err}");
    let o = lustre(d, &["render", "scene.lua", "-o", "b.png", "--quiet"]);
    assert!(o.status.success());
    assert!(o.stderr.is_empty() && o.stdout.is_empty(), "{}", stderr(&o));
}

#[test]
fn a_batch_killed_halfway_resumes_with_only_the_rest() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    write(d, "scene.lua", &SCENE.replace("FOV", "40"));
    write(
        d,
        "b.lua",
        r#"
for i = 1, 40 do
  batch.job { scene = "scene.lua", output = "out/" .. i .. ".png", spp = 64,
              set = { ["camera.fov"] = 20 + i } }
end
batch.manifest("out/m.json")
"#,
    );
    let mut child = Command::new(env!("CARGO_BIN_EXE_lustre"))
        .args(["batch", "b.lua", "--quiet"])
        .current_dir(d)
        .env("LUSTRE_CACHE", "off")
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    let stamps = |d: &Path| {
        std::fs::read_dir(d.join("out"))
            .map(|r| {
                r.filter(|e| {
                    e.as_ref()
                        .is_ok_and(|e| e.file_name().to_string_lossy().ends_with(".lustre.json"))
                })
                .count()
            })
            .unwrap_or(0)
    };
    let end = Instant::now() + Duration::from_secs(120);
    while stamps(d) < 10 {
        assert!(Instant::now() < end, "no progress");
        assert!(child.try_wait().unwrap().is_none(), "finished too soon");
        std::thread::sleep(Duration::from_millis(5));
    }
    child.kill().unwrap(); // SIGKILL
    child.wait().unwrap();
    let done = stamps(d);
    assert!(done < 40, "killed halfway: {done} done");
    // The worker went with it: nothing writes into out/ any more.
    std::thread::sleep(Duration::from_millis(500));
    let listing = |d: &Path| {
        let mut v: Vec<String> = std::fs::read_dir(d.join("out"))
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .collect();
        v.sort();
        v
    };
    let before = listing(d);
    std::thread::sleep(Duration::from_millis(500));
    assert_eq!(listing(d), before, "a worker outlived its batch");
    let o = lustre(d, &["batch", "b.lua", "--quiet"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let m: Value =
        serde_json::from_str(&std::fs::read_to_string(d.join("out/m.json")).unwrap()).unwrap();
    let up = m["summary"]["up_to_date"].as_u64().unwrap() as usize;
    let rendered = m["summary"]["rendered"].as_u64().unwrap() as usize;
    assert_eq!(up, done, "every job stamped before the kill is up to date");
    assert_eq!(up + rendered, 40);
    for i in 1..=40 {
        let img = lustre::film::output::read(&d.join(format!("out/{i}.png")))
            .unwrap_or_else(|e| panic!("out/{i}.png: {e:#}"));
        assert_eq!((img.width, img.height), (40, 30));
    }
    // And a third run renders nothing.
    let o = lustre(d, &["batch", "b.lua", "--quiet"]);
    assert!(o.status.success());
    let m: Value =
        serde_json::from_str(&std::fs::read_to_string(d.join("out/m.json")).unwrap()).unwrap();
    assert_eq!(m["summary"]["up_to_date"], 40);
}
