//! Soaks (ignored by default; see docs/stress.md for the commands and the figures):
//!
//! - `lustre watch` through 500 saves of a scene, one in five broken (syntax, runtime, bad
//!   value) and one in 25 stuck in a call no hook can interrupt: every error is reported, the
//!   watch never exits, its memory stays flat (RSS of the watch and its worker after save 500
//!   within 10% of after save 50) and its last image equals a fresh render;
//! - `lustre batch` over 500 small jobs: peak RSS within 10% of a 50-job run.
//!
//! `LUSTRE_SOAK_SAVES` and `LUSTRE_SOAK_JOBS` change the counts.

use crate::common;
use common::write;
use std::io::{BufRead, BufReader};
use std::process::{Command, Stdio};
use std::sync::mpsc;
use std::time::{Duration, Instant};

const SCENE: &str = r#"
return {
  film = { width = 48, height = 36, spp = 4 },
  camera = { origin = {0, 0.5, 4}, target = {0, 0, 0}, fov = FOV },
  lights = { { type = "constant", radiance = 0.5 }, { type = "point", position = {2, 3, 3}, intensity = 20 } },
  materials = { m = { type = "microfacet", alpha_u = 0.05, alpha_v = 0.3 },
                floor = { type = "lambert", reflectance = 0.5 } },
  shapes = { { type = "sphere", material = "m", frame_map = { fn = function(u, v)
                 return {math.cos(9 * u), math.sin(9 * u), 0}, {0, 0, 1} end, resolution = 32 } },
             { type = "rectangle", material = "floor",
               to_world = { { scale = 3 }, { rotate = {1, 0, 0, -90} }, { translate = {0, -1, 0} } } } },
}"#;

/// Resident set size of a process in KiB (0 if it is gone).
fn rss_kib(pid: u32) -> u64 {
    std::fs::read_to_string(format!("/proc/{pid}/status"))
        .ok()
        .and_then(|s| {
            s.lines()
                .find(|l| l.starts_with("VmRSS:"))
                .and_then(|l| l.split_whitespace().nth(1)?.parse().ok())
        })
        .unwrap_or(0)
}

/// The direct children of a process.
fn children(pid: u32) -> Vec<u32> {
    std::fs::read_to_string(format!("/proc/{pid}/task/{pid}/children"))
        .unwrap_or_default()
        .split_whitespace()
        .filter_map(|p| p.parse().ok())
        .collect()
}

/// RSS of a process and its children, KiB: (itself, total).
fn tree_rss(pid: u32) -> (u64, u64) {
    let own = rss_kib(pid);
    (
        own,
        own + children(pid).into_iter().map(rss_kib).sum::<u64>(),
    )
}

fn count(var: &str, default: usize) -> usize {
    std::env::var(var)
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(default)
}

#[test]
#[ignore]
fn watch_soak() {
    let saves = count("LUSTRE_SOAK_SAVES", 500);
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let scene = write(d, "scene.lua", &SCENE.replace("FOV", "40"));
    let mut child = Command::new(env!("CARGO_BIN_EXE_lustre"))
        .args(["watch", "scene.lua", "-o", "out.exr", "--time-limit", "0.3"])
        .args(["--debounce-ms", "30"])
        .current_dir(d)
        .env("LUSTRE_CACHE", "off")
        .stdout(Stdio::piped())
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    let pid = child.id();
    let (tx, rx) = mpsc::channel::<String>();
    let stdout = child.stdout.take().unwrap();
    std::thread::spawn(move || {
        for l in BufReader::new(stdout).lines().map_while(Result::ok) {
            let _ = tx.send(l);
        }
    });
    let mut transcript: Vec<String> = Vec::new();
    // The next outcome line: `done: …` or `error: …`.
    let outcome = |transcript: &mut Vec<String>| -> String {
        loop {
            let l = rx
                .recv_timeout(Duration::from_secs(60))
                .unwrap_or_else(|_| {
                    panic!(
                        "stalled; last lines:\n{}",
                        transcript[transcript.len().saturating_sub(20)..].join("\n")
                    )
                });
            transcript.push(l.clone());
            if l.starts_with("done: ") || l.starts_with("error: ") {
                return l;
            }
        }
    };
    assert!(outcome(&mut transcript).starts_with("done: "));
    std::thread::sleep(Duration::from_millis(300));
    let t0 = Instant::now();
    let (mut broken, mut stuck, mut errors) = (0, 0, 0);
    let (mut rss50, mut rss_last, mut peak) = ((0, 0), (0, 0), 0u64);
    let mut stuck_seconds = 0.0;
    for i in 0..saves {
        let (text, expect) = if i % 25 == 12 {
            stuck += 1;
            (
                format!("local s = string.rep('a', 40)\nlocal x = s:find(string.rep('a*', 30) .. 'b') -- {i}\nreturn {{}}\n"),
                Some("scene.lua:2: script ran longer than 0.3 s".to_string()),
            )
        } else if i % 5 == 4 {
            broken += 1;
            match i % 3 {
                0 => (
                    "return {\n  film = ".to_string(),
                    Some("scene.lua:".to_string()),
                ),
                1 => (
                    format!("error('broken save {i}')"),
                    Some(format!("broken save {i}")),
                ),
                _ => (
                    format!("return {{ film = {{ width = -{i} }} }}"),
                    Some(format!("-{i}")),
                ),
            }
        } else {
            (SCENE.replace("FOV", &(30 + i % 20).to_string()), None)
        };
        let ts = Instant::now();
        if i % 7 == 0 {
            let tmp = write(d, "scene.lua.swp", &text);
            std::fs::rename(&tmp, &scene).unwrap();
        } else {
            std::fs::write(&scene, &text).unwrap();
        }
        let got = outcome(&mut transcript);
        match &expect {
            None => assert!(got.starts_with("done: "), "save {i}: {got}"),
            Some(e) => {
                assert!(
                    got.starts_with("error: ") && got.contains(e.as_str()),
                    "save {i}: expected {e:?}, got {got}"
                );
                errors += 1;
            }
        }
        if i % 25 == 12 {
            stuck_seconds += ts.elapsed().as_secs_f64();
        }
        assert!(
            child.try_wait().unwrap().is_none(),
            "the watch exited at save {i}"
        );
        let r = tree_rss(pid);
        peak = peak.max(r.1);
        if i + 1 == 50 {
            rss50 = r;
        }
        rss_last = r;
    }
    let seconds = t0.elapsed().as_secs_f64();
    std::fs::write(&scene, SCENE.replace("FOV", "49")).unwrap();
    assert!(outcome(&mut transcript).starts_with("done: "));
    // Nothing more comes.
    std::thread::sleep(Duration::from_millis(500));
    while let Ok(l) = rx.try_recv() {
        assert!(!l.starts_with("done: ") && !l.starts_with("error: "), "{l}");
    }
    let _ = child.kill();
    let _ = child.wait();
    let fresh = d.join("fresh.exr");
    let o = Command::new(env!("CARGO_BIN_EXE_lustre"))
        .args(["render", "scene.lua", "-o", "fresh.exr", "--quiet"])
        .current_dir(d)
        .env("LUSTRE_CACHE", "off")
        .output()
        .unwrap();
    assert!(o.status.success());
    let (a, b) = (
        lustre::film::output::read(&d.join("out.exr")).unwrap(),
        lustre::film::output::read(&fresh).unwrap(),
    );
    let mut worst = 0f32;
    for (p, q) in a.pixels.iter().zip(&b.pixels) {
        worst = worst.max((*p - *q).abs().max_element() / q.max_element().max(1.0));
    }
    eprintln!(
        "watch soak: {saves} saves ({broken} broken, {stuck} stuck) in {seconds:.1} s ({:.2} s per stuck save); {errors} errors reported; \
         RSS after save 50: {} KiB (watch {} KiB), after save {saves}: {} KiB (watch {} KiB), ratio {:.3}; peak {peak} KiB; \
         last image vs fresh render: max relative difference {worst:e}",
        stuck_seconds / stuck.max(1) as f64,
        rss50.1, rss50.0, rss_last.1, rss_last.0,
        rss_last.1 as f64 / rss50.1.max(1) as f64,
    );
    assert_eq!(errors, broken + stuck, "every error reported");
    assert!(worst <= 1e-5, "the last image is the fresh render: {worst}");
    if saves >= 50 {
        assert!(
            rss_last.1 as f64 <= 1.1 * rss50.1 as f64,
            "memory grew: {rss50:?} → {rss_last:?} KiB"
        );
    }
}

/// Runs a batch of `n` small jobs in a fresh folder; (peak RSS of the batch and its worker in
/// KiB, peak of the batch alone, seconds).
fn batch_run(n: usize) -> (u64, u64, f64) {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    write(d, "scene.lua", &SCENE.replace("FOV", "40"));
    write(
        d,
        "b.lua",
        &format!(
            r#"
for i = 1, {n} do
  batch.job {{ scene = "scene.lua", output = "out/" .. i .. ".png", spp = 2,
              set = {{ ["camera.fov"] = 20 + i % 40, ["materials.m.alpha_u"] = 0.02 + (i % 50) / 100 }} }}
end
batch.manifest("out/m.json")
"#
        ),
    );
    let t0 = Instant::now();
    let mut child = Command::new(env!("CARGO_BIN_EXE_lustre"))
        .args(["batch", "b.lua", "--quiet"])
        .current_dir(d)
        .env("LUSTRE_CACHE", "off")
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    let (mut peak, mut peak_own) = (0, 0);
    while child.try_wait().unwrap().is_none() {
        let (own, total) = tree_rss(child.id());
        peak = peak.max(total);
        peak_own = peak_own.max(own);
        std::thread::sleep(Duration::from_millis(5));
    }
    assert!(child.wait().unwrap().success());
    (peak, peak_own, t0.elapsed().as_secs_f64())
}

#[test]
#[ignore]
fn batch_soak() {
    let n = count("LUSTRE_SOAK_JOBS", 500);
    let (p50, own50, s50) = batch_run(50);
    let (p, own, s) = batch_run(n);
    eprintln!(
        "batch soak: 50 jobs in {s50:.1} s, peak RSS {p50} KiB (batch {own50} KiB); {n} jobs in {s:.1} s, peak RSS {p} KiB (batch {own} KiB); ratio {:.3}",
        p as f64 / p50 as f64
    );
    assert!(p as f64 <= 1.1 * p50 as f64, "{p50} → {p} KiB");
}
