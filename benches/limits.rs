//! How long the sandbox's limits and the loader's errors take to end a bad script: the timings
//! that used to be upper bounds inside the tests, where they flaked on a loaded machine. The
//! budgets are the old bounds:
//!
//! - a 0.5 s time limit stops an endless loop (plain, in a coroutine, in pcall) within 2 s;
//! - a 32 MiB memory limit stops a memory bomb within 10 s;
//! - `lustre render` on each malformed scene in `tests/bad_scenes/` exits within 5 s.
//!
//! The tests keep the functional checks (the error's kind and message, exit status 1); this
//! reports the median and the slowest of `--runs` runs, marks those over budget, and exits 1 if a
//! median is over its budget. Run it on a quiet machine:
//!
//!     cargo bench --bench limits [-- --runs 3]

mod common;
use common::arg;
use lustre::script::{ErrorKind, Sandbox, SandboxOptions};
use std::path::Path;
use std::process::Command;
use std::time::{Duration, Instant};

/// Endless loops that only the time limit can stop.
const LOOPS: [&str; 3] = [
    "local x = 0\nwhile true do x = x + 1 end",
    "coroutine.wrap(function()\n while true do end\nend)()",
    "while true do pcall(function()\n while true do end end) end",
];

/// Memory bombs that only the memory limit can stop (the time limit is 30 s).
const BOMBS: [&str; 4] = [
    "local s = 'x' while true do s = s .. s end",
    "local s = string.rep('x', 1e9)",
    "local t = {} for i = 1, 1e9 do t[i] = string.rep('x', 1000) .. i end",
    "local t = {} for i = 1, 1e9 do t[i] = {i} end",
];

/// One line of the report.
struct Row {
    what: String,
    times: Vec<Duration>,
    budget: Duration,
    /// What went wrong besides the time (wrong error kind, exit status), if anything.
    problem: Option<String>,
}

impl Row {
    fn median(&self) -> Duration {
        let mut t = self.times.clone();
        t.sort();
        t[t.len() / 2]
    }
}

/// Runs `src` as `scene.lua` in a fresh sandbox `runs` times, expecting an error of `kind`.
fn script(src: &str, opts: SandboxOptions, kind: ErrorKind, runs: u32, budget: Duration) -> Row {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("scene.lua");
    std::fs::write(&path, src).unwrap();
    let mut row = Row {
        what: src.replace('\n', " "),
        times: Vec::new(),
        budget,
        problem: None,
    };
    for _ in 0..runs {
        let sb = Sandbox::new(SandboxOptions {
            root: dir.path().to_path_buf(),
            search_path: vec![dir.path().to_path_buf()],
            ..opts.clone()
        })
        .unwrap();
        let t0 = Instant::now();
        let res = sb.run_file(&path);
        row.times.push(t0.elapsed());
        match res {
            Err(e) if e.kind() == kind => {}
            Err(e) => row.problem = Some(format!("{:?}: {e}", e.kind())),
            Ok(_) => row.problem = Some("no error".into()),
        }
    }
    row
}

/// Runs `lustre render` on a malformed scene `runs` times, expecting exit status 1.
fn bad_scene(scene: &Path, runs: u32) -> Row {
    let out = tempfile::tempdir().unwrap();
    let mut row = Row {
        what: scene.display().to_string(),
        times: Vec::new(),
        budget: Duration::from_secs(5),
        problem: None,
    };
    for _ in 0..runs {
        let t0 = Instant::now();
        let o = Command::new(env!("CARGO_BIN_EXE_lustre"))
            .arg("render")
            .arg(scene)
            .arg("-o")
            .arg(out.path().join("keep.png"))
            .args(["--quiet", "--spp", "1"])
            .output()
            .unwrap();
        row.times.push(t0.elapsed());
        if o.status.code() != Some(1) {
            row.problem = Some(format!("exit status {:?}", o.status.code()));
        }
    }
    row
}

fn main() {
    let runs = arg("--runs", 3).max(1);
    let mut rows = Vec::new();
    let short = SandboxOptions {
        time_limit: Duration::from_millis(500),
        memory_limit: 64 << 20,
        ..SandboxOptions::default()
    };
    for src in LOOPS {
        let budget = Duration::from_secs(2);
        rows.push(script(
            src,
            short.clone(),
            ErrorKind::TimeLimit,
            runs,
            budget,
        ));
    }
    let small = SandboxOptions {
        time_limit: Duration::from_secs(30),
        memory_limit: 32 << 20,
        ..SandboxOptions::default()
    };
    for src in BOMBS {
        let budget = Duration::from_secs(10);
        rows.push(script(src, small.clone(), ErrorKind::Memory, runs, budget));
    }
    let mut scenes: Vec<_> = std::fs::read_dir("tests/bad_scenes")
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "lua"))
        .collect();
    scenes.sort();
    for scene in &scenes {
        rows.push(bad_scene(scene, runs));
    }

    println!("{:>9} {:>9} {:>7}  what", "median", "slowest", "budget");
    let mut over = 0;
    for r in &rows {
        let late = r.median() > r.budget;
        over += usize::from(late || r.problem.is_some());
        println!(
            "{:>8.3}s {:>8.3}s {:>6.1}s  {}{}{}",
            r.median().as_secs_f64(),
            r.times.iter().max().unwrap().as_secs_f64(),
            r.budget.as_secs_f64(),
            r.what,
            if late { "  OVER BUDGET" } else { "" },
            r.problem
                .as_ref()
                .map(|p| format!("  WRONG: {p}"))
                .unwrap_or_default()
        );
    }
    if over > 0 {
        eprintln!("{over} of {} over budget or wrong", rows.len());
        std::process::exit(1);
    }
}
