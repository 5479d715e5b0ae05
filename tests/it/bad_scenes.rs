//! Every malformed scene in `tests/bad_scenes/` must make `lustre render` exit 1 with a message
//! naming the file and the line or key path (the `-- expect:` text on the file's first line),
//! without a panic and without touching an existing output file.
//!
//! How long that takes is measured by `cargo bench --bench limits` (budget 5 s a scene), not
//! here, where a loaded machine made a time bound flaky. A run still in progress after
//! [`HANG`] is killed and counted as hung, so a regression cannot hang the suite.

use std::path::Path;
use std::process::Command;
use std::time::{Duration, Instant};

/// After this long a run is taken to hang: far above any time a bad scene takes (the slowest,
/// those stopped by the 2 s script time limit, take about 2 s).
const HANG: Duration = Duration::from_secs(120);

fn expectation(path: &Path) -> String {
    let text = std::fs::read_to_string(path).unwrap();
    let first = text.lines().next().unwrap_or_default();
    first
        .strip_prefix("-- expect:")
        .unwrap_or_else(|| panic!("{}: no -- expect: line", path.display()))
        .trim()
        .to_string()
}

/// Runs the command, killing it if it outlives `deadline` (so a regression cannot hang the
/// suite); the flag says whether it was killed.
fn run_with_deadline(cmd: &mut Command, deadline: Duration) -> (std::process::Output, bool) {
    use std::process::Stdio;
    let mut child = cmd
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let start = Instant::now();
    let mut killed = false;
    while child.try_wait().unwrap().is_none() {
        if start.elapsed() > deadline {
            let _ = child.kill();
            killed = true;
            break;
        }
        std::thread::sleep(Duration::from_millis(20));
    }
    (child.wait_with_output().unwrap(), killed)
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
        let (res, hung) = run_with_deadline(
            Command::new(env!("CARGO_BIN_EXE_lustre")).args([
                "render",
                scene.to_str().unwrap(),
                "-o",
                out.to_str().unwrap(),
                "--quiet",
                "--spp",
                "1",
            ]),
            HANG,
        );
        let stderr = String::from_utf8_lossy(&res.stderr);
        let name = scene.file_name().unwrap().to_string_lossy();
        let mut problems = Vec::new();
        if hung {
            problems.push(format!("still running after {HANG:?} (killed)"));
        } else if res.status.code() != Some(1) {
            problems.push(format!("exit code {:?}", res.status.code()));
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
