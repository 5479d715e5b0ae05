//! Every malformed scene in `tests/bad_scenes/` must make `lustre render` exit 1 within 5 s,
//! with a message naming the file and the line or key path (the `-- expect:` text on the file's
//! first line), without a panic and without touching an existing output file.

use std::path::Path;
use std::process::Command;
use std::time::{Duration, Instant};

fn expectation(path: &Path) -> String {
    let text = std::fs::read_to_string(path).unwrap();
    let first = text.lines().next().unwrap_or_default();
    first
        .strip_prefix("-- expect:")
        .unwrap_or_else(|| panic!("{}: no -- expect: line", path.display()))
        .trim()
        .to_string()
}

/// Runs the command, killing it if it outlives `deadline` (so a regression cannot hang the suite).
fn run_with_deadline(cmd: &mut Command, deadline: Duration) -> std::process::Output {
    use std::process::Stdio;
    let mut child = cmd
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let start = Instant::now();
    while child.try_wait().unwrap().is_none() {
        if start.elapsed() > deadline {
            let _ = child.kill();
            break;
        }
        std::thread::sleep(Duration::from_millis(20));
    }
    child.wait_with_output().unwrap()
}

#[test]
fn every_bad_scene_fails_cleanly() {
    let dir = Path::new("tests/bad_scenes");
    let pwned = Path::new("/tmp/lustre_pwned");
    let _ = std::fs::remove_file(pwned);
    let out_dir = tempfile::tempdir().unwrap();
    let out = out_dir.path().join("keep.png");
    let mut scenes: Vec<_> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "lua"))
        .collect();
    scenes.sort();
    assert!(scenes.len() >= 15, "the corpus lost files: {scenes:?}");
    let mut failures = Vec::new();
    for scene in &scenes {
        std::fs::write(&out, b"previous image").unwrap();
        let expect = expectation(scene);
        let start = Instant::now();
        let res = run_with_deadline(
            Command::new(env!("CARGO_BIN_EXE_lustre")).args([
                "render",
                scene.to_str().unwrap(),
                "-o",
                out.to_str().unwrap(),
                "--quiet",
                "--spp",
                "1",
            ]),
            Duration::from_secs(20),
        );
        let elapsed = start.elapsed();
        let stderr = String::from_utf8_lossy(&res.stderr);
        let name = scene.file_name().unwrap().to_string_lossy();
        let mut problems = Vec::new();
        if res.status.code() != Some(1) {
            problems.push(format!("exit code {:?}", res.status.code()));
        }
        if elapsed > Duration::from_secs(5) {
            problems.push(format!("took {elapsed:?}"));
        }
        if stderr.contains("panicked") || stderr.contains("RUST_BACKTRACE") {
            problems.push("panicked".into());
        }
        if stderr.contains("stack traceback") || stderr.matches(&*expect).count() > 1 {
            problems.push("the message repeats itself or carries a Lua traceback".into());
        }
        if !stderr.contains(&expect) {
            problems.push(format!("message lacks {expect:?}"));
        }
        if !stderr.contains(&*name) {
            problems.push("message does not name the file".into());
        }
        if std::fs::read(&out).unwrap() != b"previous image" {
            problems.push("the existing output was modified".into());
        }
        if !problems.is_empty() {
            failures.push(format!(
                "{name}: {} — stderr: {}",
                problems.join(", "),
                stderr.trim()
            ));
        }
    }
    assert!(failures.is_empty(), "\n{}", failures.join("\n"));
    assert!(!pwned.exists(), "os.execute ran");
}
