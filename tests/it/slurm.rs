//! A sharded batch run for real as a Slurm job array (`sbatch --array=0-2 --wait`, each task
//! running `lustre batch … --shard $SLURM_ARRAY_TASK_ID/3`) on the single-node cluster that
//! `.ci/slurm-setup.sh` starts: its outputs (images and the contact sheet, composed by whichever
//! task finished last) equal a one-machine run byte for byte.
//!
//! It needs `sbatch` and a cluster that answers, which a plain machine lacks, so it is
//! `#[ignore]`d: `cargo test` lists it as ignored with what it needs, instead of passing without
//! running. `.ci/run` starts the cluster and then runs it (`cargo test --release --tests --
//! --ignored slurm_`); run that way, a missing `sbatch` or cluster is a failure, not a skip.
//! The wait for the array is bounded; on timeout the array is cancelled.

use std::path::Path;
use std::process::{Command, Output, Stdio};
use std::time::{Duration, Instant};

/// How many array tasks (shards).
const TASKS: usize = 3;
/// The longest the array may take, queueing included.
const TIMEOUT: Duration = Duration::from_secs(300);

const SCENE: &str = r#"
return {
  film = { width = 32, height = 24, spp = 2 },
  camera = { origin = {0, 1, 4}, target = {0, 0.5, 0}, fov = 40 },
  lights = { { type = "constant", radiance = {0.6, 0.6, 0.7} },
             { type = "point", position = {2, 3, 2}, intensity = {10, 10, 10} } },
  materials = {
    floor = { type = "lambert", reflectance = {0.4, 0.4, 0.4} },
    steel = { type = "microfacet", alpha_u = 0.1, alpha_v = 0.3 },
  },
  shapes = {
    { type = "rectangle", to_world = { {scale = 4}, {rotate = {1, 0, 0, -90}} }, material = "floor" },
    { type = "sphere", radius = 0.5, material = "steel",
      to_world = { {rotate = {1, 0, 0, -90}}, {translate = {0, 0.5, 0}} } },
  },
}
"#;

const SCRIPT: &str = r#"
local orbit = {}
for i = 0, 4 do
  local t = math.rad(72 * i)
  orbit[#orbit + 1] = batch.job { scene = "scene.lua", params = { angle = 72 * i },
    set = { ["camera.origin"] = { 4 * math.sin(t), 1.5, 4 * math.cos(t) } },
    output = "out/orbit_{angle:03}.png" }
end
batch.sweep({ scene = "scene.lua", output = "out/rough_{alpha_u}.png" },
            "materials.steel.alpha_u", { 0.05, 0.3 })
batch.sheet { jobs = orbit, columns = 3, output = "out/sheet.png" }
batch.manifest("out/m.json")
"#;

fn project() -> tempfile::TempDir {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("scene.lua"), SCENE).unwrap();
    std::fs::write(dir.path().join("b.lua"), SCRIPT).unwrap();
    dir
}

/// Why Slurm cannot be used here, if it cannot.
fn unavailable() -> Option<String> {
    let run = |cmd: &str, args: &[&str]| Command::new(cmd).args(args).output();
    match run("sbatch", &["--version"]) {
        Err(e) => return Some(format!("sbatch is not installed ({e})")),
        Ok(o) if !o.status.success() => return Some("sbatch --version failed".into()),
        Ok(_) => {}
    }
    match run("sinfo", &["-h", "-o", "%T"]) {
        Ok(o) if o.status.success() && !o.stdout.is_empty() => None,
        Ok(o) => Some(format!(
            "no Slurm cluster answers (sinfo: {})",
            String::from_utf8_lossy(&o.stderr).trim()
        )),
        Err(e) => Some(format!("sinfo cannot run ({e})")),
    }
}

/// Runs `cmd` to completion or kills it after `timeout` (returns `None` then).
fn wait_bounded(mut cmd: Command, timeout: Duration) -> Option<Output> {
    let mut child = cmd
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let t0 = Instant::now();
    loop {
        if child.try_wait().unwrap().is_some() {
            return Some(child.wait_with_output().unwrap());
        }
        if t0.elapsed() > timeout {
            let _ = child.kill();
            let _ = child.wait();
            return None;
        }
        std::thread::sleep(Duration::from_millis(200));
    }
}

fn files(dir: &Path) -> Vec<(String, Vec<u8>)> {
    let mut v: Vec<_> = std::fs::read_dir(dir.join("out"))
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "png"))
        .filter(|p| !p.file_name().unwrap().to_string_lossy().starts_with('.'))
        .map(|p| {
            let name = p.file_name().unwrap().to_string_lossy().into_owned();
            (name, std::fs::read(&p).unwrap())
        })
        .collect();
    v.sort();
    v
}

#[test]
#[ignore = "needs sbatch and a Slurm cluster (.ci/slurm-setup.sh starts one; .ci/run then runs this with --ignored)"]
fn slurm_job_array_of_a_sharded_batch_matches_one_machine() {
    if let Some(why) = unavailable() {
        panic!("the Slurm test cannot run: {why} (start a cluster with .ci/slurm-setup.sh)");
    }
    let bin = env!("CARGO_BIN_EXE_lustre");

    let one = project();
    let o = Command::new(bin)
        .args(["batch", "b.lua", "--quiet"])
        .current_dir(one.path())
        .env("LUSTRE_CACHE", one.path().join("cache"))
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));

    let split = project();
    let d = split.path();
    let name = format!(
        "lustre-test-{}-{}",
        std::process::id(),
        std::time::SystemTime::now()
            .duration_since(std::time::UNIX_EPOCH)
            .unwrap()
            .subsec_nanos()
    );
    // $SLURM_ARRAY_TASK_ID is expanded by the task's shell, not here.
    let wrap = format!("'{bin}' batch b.lua --shard $SLURM_ARRAY_TASK_ID/{TASKS} --quiet");
    let mut cmd = Command::new("sbatch");
    cmd.args([
        &format!("--array=0-{}", TASKS - 1),
        "--wait",
        "--time=5",
        &format!("--job-name={name}"),
        &format!("--chdir={}", d.display()),
        &format!("--output={}/slurm-%a.out", d.display()),
        "--wrap",
        &wrap,
    ])
    .env("LUSTRE_CACHE", d.join("cache"));
    let Some(out) = wait_bounded(cmd, TIMEOUT) else {
        let _ = Command::new("scancel").args(["--name", &name]).status();
        panic!(
            "the job array did not finish within {TIMEOUT:?} (cancelled); sinfo/squeue show why"
        );
    };
    let logs: String = (0..TASKS)
        .map(|i| std::fs::read_to_string(d.join(format!("slurm-{i}.out"))).unwrap_or_default())
        .collect::<Vec<_>>()
        .join("\n");
    assert!(
        out.status.success(),
        "sbatch: {}{}\ntask logs:\n{logs}",
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    );

    // Each task rendered its own shard, and together they rendered every job once.
    let mut ids = Vec::new();
    for i in 0..TASKS {
        let p = d.join(format!("out/m.shard-{i}-of-{TASKS}.json"));
        let m: serde_json::Value = serde_json::from_str(
            &std::fs::read_to_string(&p)
                .unwrap_or_else(|e| panic!("{}: {e}\ntask logs:\n{logs}", p.display())),
        )
        .unwrap();
        assert_eq!(m["shard"]["index"], i);
        for j in m["jobs"].as_array().unwrap() {
            assert_eq!(j["status"], "rendered", "{j}");
            let id = j["id"].as_u64().unwrap() as usize;
            assert_eq!(id % TASKS, i);
            ids.push(id);
        }
    }
    ids.sort();
    assert_eq!(ids, (0..7).collect::<Vec<_>>());
    let (a, b) = (files(one.path()), files(d));
    assert_eq!(a.len(), 8, "7 images and the sheet");
    assert_eq!(
        a.iter().map(|f| &f.0).collect::<Vec<_>>(),
        b.iter().map(|f| &f.0).collect::<Vec<_>>(),
        "task logs:\n{logs}"
    );
    for ((n, x), (_, y)) in a.iter().zip(&b) {
        assert!(
            x == y,
            "{n} differs between the job array and the one-machine run"
        );
    }
}
