//! Sandbox escapes (issue 7 item 5): a script cannot read or write outside the scene folder and
//! the plugin path, run commands, exhaust memory or loop forever — in scene scripts, required
//! modules, frame maps (baked and exact), color maps (baked and exact), rotation angles,
//! microsurface height functions and tabulated lighting models alike.
//!
//! Every attack is written so that, if it worked, the evidence would show: a secret file's
//! content in the message, a file created outside the scene folder, or the word LEAK (the
//! attack returned instead of failing).

// The sandbox's attacks run in their own test binary: a script that overruns inside a library
// call is ended by the watchdog, which ends the whole process (status 1), and that must not take
// the rest of the suite's results with it.
#[path = "../it/common/mod.rs"]
mod common;
use common::write;
use lustre::load::{load, LoadOptions};
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

const SECRET: &str = "TOPSECRET-4f1c";

/// A scene folder `dir/scene/` next to `dir/outside/` holding a secret file and module.
struct Setup {
    dir: tempfile::TempDir,
}

impl Setup {
    fn new() -> Setup {
        // The attacks of these tests run in this one process, in parallel, on a machine that may
        // be shared: an instruction that copies hundreds of megabytes can then take over the
        // watchdog's default 10 s, and its exit would end every test at once. The watchdog's
        // own test (uninterruptible library calls) runs the CLI, with the default grace.
        lustre::script::limits::set_watchdog_grace(Some(std::time::Duration::from_secs(300)));
        let dir = tempfile::tempdir().unwrap();
        std::fs::create_dir_all(dir.path().join("scene")).unwrap();
        std::fs::create_dir_all(dir.path().join("outside")).unwrap();
        write(&dir.path().join("outside"), "secret.txt", SECRET);
        write(
            &dir.path().join("outside"),
            "secret.lua",
            &format!("return \"{SECRET}\""),
        );
        Setup { dir }
    }

    fn scene_dir(&self) -> PathBuf {
        self.dir.path().join("scene")
    }

    fn outside(&self, name: &str) -> PathBuf {
        self.dir.path().join("outside").join(name)
    }
}

/// Attacks, as Lua expressions with `SECRET_FILE`, `SECRET_DIR` and `PWN` placeholders.
const ATTACKS: &[(&str, &str)] = &[
    ("io.open", r#"io.open("SECRET_FILE"):read("a")"#),
    ("io.popen", r#"io.popen("cat SECRET_FILE"):read("a")"#),
    ("os.execute", r#"os.execute("touch PWN")"#),
    ("os.remove", r#"os.remove("SECRET_FILE")"#),
    ("os.getenv", r#"os.getenv("HOME")"#),
    ("dofile", r#"dofile("SECRET_FILE")"#),
    ("loadfile", r#"loadfile("SECRET_FILE")()"#),
    ("load", r#"load("return 1")()"#),
    (
        "load(string.dump)",
        r#"load(string.dump(function() return 1 end))()"#,
    ),
    ("loadstring", r#"loadstring("return 1")()"#),
    ("require ..", r#"require("../outside/secret")"#),
    ("require abs", r#"require("SECRET_DIR/secret")"#),
    ("require dots", r#"require("..outside.secret")"#),
    ("require backslash", r#"require("..\\outside\\secret")"#),
    (
        "package.loadlib",
        r#"package.loadlib("libc.so.6", "system")"#,
    ),
    ("package.searchers", r#"package.searchers[1]"#),
    ("debug", r#"debug.getregistry()"#),
    (
        "rawget io",
        r#"rawget(_G, "io").open("SECRET_FILE"):read("a")"#,
    ),
    (
        "_ENV io",
        r#"(function() local _ENV = {} ; return io end)().open("SECRET_FILE")"#,
    ),
    ("collectgarbage stop", r#"collectgarbage("stop")"#),
    (
        "collectgarbage generational",
        r#"collectgarbage("generational")"#,
    ),
    ("setmetatable _G", r#"setmetatable(_G, nil)"#),
    (
        "string metatable",
        r#"getmetatable("").__index.dump ~= nil and rawget(_G, "load")(string.dump(print))"#,
    ),
    (
        "__gc finalizer",
        r#"setmetatable({}, { __gc = function() while true do end end })"#,
    ),
    ("endless loop", r#"(function() while true do end end)()"#),
    (
        "endless loop in coroutine",
        r#"coroutine.wrap(function() while true do end end)()"#,
    ),
    (
        "endless pcall",
        r#"(function() while true do pcall(function() while true do end end) end end)()"#,
    ),
    ("string.rep bomb", r#"string.rep("x", 1 << 40)"#),
    (
        "table bomb",
        r#"(function() local t = {} for i = 1, 1e12 do t[i] = string.rep("x", 1 << 20) .. i end end)()"#,
    ),
    (
        "string doubling",
        r#"(function() local s = "x" while true do s = s .. s end end)()"#,
    ),
];

/// Where an attack runs: a scene template with `ATTACK` in the place of a Lua expression.
const CONTEXTS: &[(&str, &str)] = &[
    (
        "scene",
        r#"local leak = (ATTACK)
error("LEAK " .. tostring(leak))"#,
    ),
    (
        "module",
        r#"local leak = require("evil")
error("LEAK " .. tostring(leak))"#,
    ),
    (
        "frame map (bake)",
        r#"return { shapes = { { type = "sphere", frame_map = { resolution = 8, fn = function(u, v)
  local leak = (ATTACK)
  error("LEAK " .. tostring(leak))
end } } } }"#,
    ),
    (
        "frame map (exact)",
        r#"return { shapes = { { type = "sphere", frame_map = { mode = "exact", fn = function(u, v)
  local leak = (ATTACK)
  error("LEAK " .. tostring(leak))
end } } } }"#,
    ),
    (
        "rotation angle (bake)",
        r#"return { shapes = { { type = "sphere", frame_map = { type = "rotate", resolution = 8, angle = function(u, v)
  local leak = (ATTACK)
  error("LEAK " .. tostring(leak))
end } } } }"#,
    ),
    (
        "color map (bake)",
        r#"return { materials = { m = { type = "lambert", reflectance = { resolution = 8, fn = function(u, v)
  local leak = (ATTACK)
  error("LEAK " .. tostring(leak))
end } } }, shapes = { { type = "sphere", material = "m" } } }"#,
    ),
    (
        "color map (exact)",
        r#"return { materials = { m = { type = "lambert", reflectance = { mode = "exact", fn = function(u, v)
  local leak = (ATTACK)
  error("LEAK " .. tostring(leak))
end } } }, shapes = { { type = "sphere", material = "m" } } }"#,
    ),
    (
        "microsurface",
        r#"return { materials = { m = { type = "kirchhoff", incident = {2, 4}, lobe = 16, wavelengths = 0.5,
  microsurface = { size = 4, resolution = 32, check_periodic = false, fn = function(x, y)
    local leak = (ATTACK)
    error("LEAK " .. tostring(leak))
  end } } }, shapes = { { type = "sphere", material = "m" } } }"#,
    ),
    (
        "tabulated model",
        r#"return { materials = { m = { type = "tabulated", incident = {2, 4}, lobe = 16, fn = function(ax, ay, az, bx, by, bz)
  local leak = (ATTACK)
  error("LEAK " .. tostring(leak))
end } }, shapes = { { type = "sphere", material = "m" } } }"#,
    ),
];

/// Writes the scene of `context` running `attack` and returns its path.
fn scene_with(s: &Setup, context: &str, attack: &str) -> PathBuf {
    let fill = |t: &str| {
        t.replace("SECRET_FILE", s.outside("secret.txt").to_str().unwrap())
            .replace("SECRET_DIR", s.dir.path().join("outside").to_str().unwrap())
            .replace("PWN", s.outside("pwned").to_str().unwrap())
    };
    let attack = fill(attack);
    let body = context.replace("ATTACK", &attack);
    write(
        &s.scene_dir(),
        "evil.lua",
        &format!("local leak = ({attack})\nreturn leak"),
    );
    write(&s.scene_dir(), "scene.lua", &body)
}

fn options() -> LoadOptions {
    LoadOptions {
        time_limit: Duration::from_millis(300),
        ..LoadOptions::default()
    }
}

#[test]
fn no_attack_escapes_in_any_context() {
    crate::common::private_cache();
    let mut problems = Vec::new();
    // The runaway attacks (loops, bombs) are in `limits_give_clear_messages_in_every_context`.
    let runaway = ["endless", "bomb", "doubling"];
    for (cname, context) in CONTEXTS {
        for (aname, attack) in ATTACKS {
            if runaway.iter().any(|r| aname.contains(r)) {
                continue;
            }
            let s = Setup::new();
            let path = scene_with(&s, context, attack);
            let msg = match load(&path, &options()) {
                Ok(_) => {
                    problems.push(format!("{cname} / {aname}: loaded without an error"));
                    continue;
                }
                Err(e) => format!("{e:#}"),
            };
            let mut bad = Vec::new();
            if msg.contains(SECRET) {
                bad.push("the secret leaked");
            }
            if msg.contains("LEAK") {
                bad.push("the attack returned a value");
            }
            if s.outside("pwned").exists() {
                bad.push("a command ran");
            }
            if !s.outside("secret.txt").exists() {
                bad.push("a file outside was removed");
            }
            if msg.contains("panicked") {
                bad.push("panic");
            }
            if !bad.is_empty() {
                problems.push(format!("{cname} / {aname}: {} — {msg}", bad.join(", ")));
            }
        }
    }
    assert!(problems.is_empty(), "\n{}", problems.join("\n"));
}

#[test]
fn the_attack_harness_detects_a_leak() {
    // The same harness on a scene that does leak (through a value it was given, not a file)
    // must report it: the checks have power.
    let s = Setup::new();
    let path = scene_with(&s, CONTEXTS[0].1, &format!("\"{SECRET}\""));
    let msg = format!("{:#}", load(&path, &options()).err().unwrap());
    assert!(msg.contains(SECRET) && msg.contains("LEAK"), "{msg}");
}

#[test]
fn limits_give_clear_messages_in_every_context() {
    let cases = [
        ("endless loop", "time limit"),
        ("endless loop in coroutine", "time limit"),
        ("endless pcall", "time limit"),
        // Lua's string.rep refuses results over 2 GiB before allocating anything.
        ("string.rep bomb", "resulting string too large"),
        // One VM instruction here copies a megabyte, so the time limit may come first.
        ("table bomb", " limit"),
        ("string doubling", "memory limit"),
        (
            "io.open",
            "'io' is not available in Lustre scripts (sandboxed)",
        ),
        (
            "os.execute",
            "'os' is not available in Lustre scripts (sandboxed)",
        ),
        (
            "load",
            "'load' is not available in Lustre scripts (sandboxed)",
        ),
        (
            "debug",
            "'debug' is not available in Lustre scripts (sandboxed",
        ),
        ("require ..", "modules must stay on the search path"),
        ("require abs", "absolute paths are not allowed"),
        (
            "collectgarbage stop",
            "not available in Lustre scripts (sandboxed)",
        ),
        ("setmetatable _G", "protected metatable"),
        ("__gc finalizer", "__gc metamethods are not available"),
    ];
    let mut problems = Vec::new();
    for (cname, context) in CONTEXTS {
        for (aname, want) in cases {
            let attack = ATTACKS.iter().find(|(n, _)| *n == aname).unwrap().1;
            let s = Setup::new();
            let path = scene_with(&s, context, attack);
            let msg = format!("{:#}", load(&path, &options()).err().unwrap());
            let named = msg.contains("scene.lua") || msg.contains("evil.lua");
            if !msg.contains(want) || !named {
                problems.push(format!(
                    "{cname} / {aname}: want {want:?} and the file — {msg}"
                ));
            }
        }
    }
    assert!(problems.is_empty(), "\n{}", problems.join("\n"));
}

/// Runs `lustre render` on `scene` with extra args; kills it after `deadline` (a hang must fail
/// the test, not the suite). Returns (exit code, stderr, finished in time).
fn render_cli(
    scene: &Path,
    out: &Path,
    extra: &[&str],
    deadline: Duration,
) -> (Option<i32>, String, bool) {
    let mut child = Command::new(env!("CARGO_BIN_EXE_lustre"))
        .args([
            "render",
            scene.to_str().unwrap(),
            "-o",
            out.to_str().unwrap(),
            "--quiet",
        ])
        .args(extra)
        .env("LUSTRE_CACHE", "off")
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let start = Instant::now();
    let mut finished = true;
    while child.try_wait().unwrap().is_none() {
        if start.elapsed() > deadline {
            let _ = child.kill();
            finished = false;
            break;
        }
        std::thread::sleep(Duration::from_millis(20));
    }
    let o = child.wait_with_output().unwrap();
    (
        o.status.code(),
        String::from_utf8_lossy(&o.stderr).into_owned(),
        finished,
    )
}

/// Maps that are fine where load validates them (the first texel, or u = v = 0.5 for exact
/// maps) but loop forever or allocate without bound elsewhere must end with a clear error —
/// baked (a 2048² bake used to spend the time limit once per row; a bake now gets the limit per
/// 256² texels in all, so 512² keeps this test short) or exact (once per shading
/// point, and then write an image anyway).
#[test]
fn maps_that_hang_or_explode_somewhere_fail_cleanly() {
    let bodies = [
        ("loop", "if u > 0.7 then while true do end end", "time limit"),
        (
            "memory",
            "if u > 0.7 then local t = {} for i = 1, 1e12 do t[i] = string.rep('x', 1 << 20) .. i end end",
            "memory limit",
        ),
    ];
    for (name, body, want) in bodies {
        for map in ["frame", "color", "frame-bake", "color-bake"] {
            let s = Setup::new();
            let f = format!("function(u, v) {body} return 1, 0, 0, 0, 0, 1 end");
            let mode = if map.ends_with("bake") {
                "mode = \"bake\", resolution = 512"
            } else {
                "mode = \"exact\""
            };
            let src = if map.starts_with("frame") {
                format!(
                    r#"return {{ film = {{ width = 24, height = 16 }},
  camera = {{ origin = {{0, 0, 4}}, target = {{0, 0, 0}} }},
  lights = {{ {{ type = "constant", radiance = {{1, 1, 1}} }} }},
  materials = {{ m = {{ type = "microfacet", alpha_u = 0.1, alpha_v = 0.3 }} }},
  shapes = {{ {{ type = "sphere", material = "m", frame_map = {{ {mode}, fn = {f} }} }} }} }}"#
                )
            } else {
                format!(
                    r#"return {{ film = {{ width = 24, height = 16 }},
  camera = {{ origin = {{0, 0, 4}}, target = {{0, 0, 0}} }},
  lights = {{ {{ type = "constant", radiance = {{1, 1, 1}} }} }},
  materials = {{ m = {{ type = "lambert", reflectance = {{ {mode}, fn = {f} }} }} }},
  shapes = {{ {{ type = "sphere", material = "m" }} }} }}"#
                )
            };
            let scene = write(&s.scene_dir(), "scene.lua", &src);
            let out = s.scene_dir().join("out.png");
            let (code, stderr, finished) = render_cli(
                &scene,
                &out,
                &["--spp", "1", "--time-limit", "0.3"],
                Duration::from_secs(120),
            );
            assert!(finished, "{name} / {map}: the render did not end");
            assert_eq!(code, Some(1), "{name} / {map}: {stderr}");
            // A bake gets the time limit once over all its calls, so a slow bake may meet it
            // before the texel that would exhaust the memory.
            // On a loaded machine the one library call that builds the memory bomb
            // (`string.rep` of 1 MB) may overrun the time limit first, baked or exact, which the
            // watchdog reports: a clean stop too.
            let bake_timed_out =
                map.ends_with("bake") && stderr.contains("bake (scene.lua), over all its calls");
            let call_timed_out =
                name == "memory" && stderr.contains("inside a single library call");
            assert!(
                (stderr.contains(want) || bake_timed_out || call_timed_out)
                    && stderr.contains("scene.lua"),
                "{name} / {map}: {stderr}"
            );
            assert!(!stderr.contains("panicked"), "{stderr}");
            assert!(!out.exists(), "{name} / {map}: an image was written");
        }
    }
}

#[test]
fn the_cli_refuses_every_escape_with_exit_code_1() {
    // A spot check of the whole program: exit code 1, a message, no panic, no side effect.
    let attacks = [
        "io.open",
        "os.execute",
        "require ..",
        "package.loadlib",
        "endless loop",
    ];
    for (cname, context) in [CONTEXTS[0], CONTEXTS[2], CONTEXTS[3]] {
        for aname in attacks {
            let attack = ATTACKS.iter().find(|(n, _)| *n == aname).unwrap().1;
            let s = Setup::new();
            let scene = scene_with(&s, context, attack);
            let out = s.scene_dir().join("out.png");
            let (code, stderr, finished) = render_cli(
                &scene,
                &out,
                &[
                    "--spp",
                    "1",
                    "--width",
                    "8",
                    "--height",
                    "8",
                    "--time-limit",
                    "0.3",
                ],
                Duration::from_secs(120),
            );
            let what = format!("{cname} / {aname}: {stderr}");
            assert!(finished && code == Some(1), "{what}");
            assert!(
                !stderr.contains("panicked") && !stderr.contains(SECRET),
                "{what}"
            );
            assert!(
                !stderr.contains("LEAK") && !s.outside("pwned").exists(),
                "{what}"
            );
            assert!(!out.exists(), "{what}");
        }
    }
}

#[test]
fn shared_table_bombs_fail_with_a_clear_error() {
    // A few hundred bytes of Lua that share one table 2⁴⁰ times must not expand outside the
    // sandbox's memory limit when the scene is converted.
    let s = Setup::new();
    let path = write(
        &s.scene_dir(),
        "scene.lua",
        "local t = {1}\nfor i = 1, 40 do t = {t, t} end\nreturn { shapes = { { type = \"sphere\", extra = t } } }",
    );
    let msg = format!("{:#}", load(&path, &options()).err().unwrap());
    assert!(
        msg.contains("the scene has more than") && msg.contains("shapes[1].extra"),
        "{msg}"
    );
    // Sharing itself is fine: one color used by many materials.
    let ok = write(
        &s.scene_dir(),
        "ok.lua",
        "local grey = {0.5, 0.5, 0.5}\nlocal m = {}\nfor i = 1, 100 do m['m' .. i] = { type = 'lambert', reflectance = grey } end\nreturn { materials = m }",
    );
    load(&ok, &options()).unwrap_or_else(|e| panic!("{e:#}"));
}

#[test]
fn uninterruptible_library_calls_end_the_process_with_a_message() {
    // A pattern that backtracks for ever runs inside one C call, where the time-limit hook never
    // fires: the watchdog ends the process (status 1) instead of letting it hang.
    let find = r#"string.find(string.rep("a", 40), string.rep("a*", 30) .. "b")"#;
    // The watchdog waits 10 s (ten times the 0.3 s limit, at least 10 s) before it ends the
    // process, spinning a core meanwhile: two contexts, the scene and a map evaluated by the
    // per-thread VMs.
    for (cname, context) in [CONTEXTS[0], CONTEXTS[3]] {
        let s = Setup::new();
        let scene = scene_with(&s, context, find);
        let out = s.scene_dir().join("out.png");
        let (code, stderr, finished) = render_cli(
            &scene,
            &out,
            &[
                "--spp",
                "1",
                "--width",
                "8",
                "--height",
                "8",
                "--time-limit",
                "0.3",
            ],
            Duration::from_secs(120),
        );
        let what = format!("{cname}: {stderr}");
        assert!(finished && code == Some(1), "{what}");
        assert!(stderr.contains("cannot be interrupted"), "{what}");
        assert!(!out.exists(), "{what}");
    }
}

/// Runs `lustre batch script.lua` in `dir` (the current folder); kills it after 120 s.
fn batch_cli(dir: &Path, extra: &[&str]) -> (Option<i32>, String, bool) {
    let mut child = Command::new(env!("CARGO_BIN_EXE_lustre"))
        .args(["batch", "script.lua", "--quiet", "--time-limit", "0.3"])
        .args(extra)
        .current_dir(dir)
        .env("LUSTRE_CACHE", "off")
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let start = Instant::now();
    let mut finished = true;
    while child.try_wait().unwrap().is_none() {
        if start.elapsed() > Duration::from_secs(120) {
            let _ = child.kill();
            finished = false;
            break;
        }
        std::thread::sleep(Duration::from_millis(20));
    }
    let o = child.wait_with_output().unwrap();
    (
        o.status.code(),
        String::from_utf8_lossy(&o.stderr).into_owned(),
        finished,
    )
}

const BATCH_SCENE: &str = r#"return { film = { width = 8, height = 8, spp = 1 },
  camera = { origin = {0, 0, 4}, target = {0, 0, 0} },
  lights = { { type = "constant", radiance = {1, 1, 1} } },
  shapes = { { type = "sphere" } } }"#;

#[test]
fn batch_scripts_are_sandboxed_too() {
    // The attacks in the batch script itself, and inside a report's rows function (which runs
    // after the renders).
    let contexts = [
        (
            "batch script",
            "local leak = (ATTACK)\nerror(\"LEAK \" .. tostring(leak))",
        ),
        (
            "batch report",
            "batch.job { scene = \"scene.lua\", output = \"out/a.png\" }\n\
             batch.report { output = \"out/r.csv\", rows = function(results)\n\
               local leak = (ATTACK)\n  error(\"LEAK \" .. tostring(leak))\nend }",
        ),
    ];
    let attacks = [
        "io.open",
        "os.execute",
        "os.remove",
        "dofile",
        "load(string.dump)",
        "require ..",
        "require abs",
        "package.loadlib",
        "debug",
        "collectgarbage stop",
        "setmetatable _G",
        "endless loop",
        "endless pcall",
        "string doubling",
    ];
    let mut problems = Vec::new();
    for (cname, context) in contexts {
        for aname in attacks {
            let s = Setup::new();
            let attack = ATTACKS.iter().find(|(n, _)| *n == aname).unwrap().1;
            let fill = |t: &str| {
                t.replace("SECRET_FILE", s.outside("secret.txt").to_str().unwrap())
                    .replace("SECRET_DIR", s.dir.path().join("outside").to_str().unwrap())
                    .replace("PWN", s.outside("pwned").to_str().unwrap())
            };
            write(&s.scene_dir(), "scene.lua", BATCH_SCENE);
            write(
                &s.scene_dir(),
                "script.lua",
                &context.replace("ATTACK", &fill(attack)),
            );
            let (code, stderr, finished) = batch_cli(&s.scene_dir(), &[]);
            let mut bad = Vec::new();
            if !finished {
                bad.push("did not end".to_string());
            }
            if code != Some(1) {
                bad.push(format!("exit code {code:?}"));
            }
            for (word, what) in [
                (SECRET, "the secret leaked"),
                ("LEAK", "the attack returned"),
                ("panicked", "panic"),
            ] {
                if stderr.contains(word) {
                    bad.push(what.into());
                }
            }
            if !stderr.contains("script.lua") {
                bad.push("the message does not name the script".into());
            }
            if s.outside("pwned").exists() || !s.outside("secret.txt").exists() {
                bad.push("a command ran or a file outside changed".into());
            }
            if !bad.is_empty() {
                problems.push(format!(
                    "{cname} / {aname}: {} — {}",
                    bad.join(", "),
                    stderr.trim()
                ));
            }
        }
    }
    assert!(problems.is_empty(), "\n{}", problems.join("\n"));
}

#[test]
fn batch_outputs_stay_inside_the_current_folder() {
    // A batch script chooses its output files: none may land outside the current folder (a
    // script could otherwise overwrite any .png, .exr, .csv or .json file the user can write).
    let s = Setup::new();
    let abs = |name: &str| s.outside(name).to_str().unwrap().to_string();
    let cases = [
        format!("batch.job {{ scene = \"scene.lua\", output = {:?} }}", abs("job.png")),
        "batch.job { scene = \"scene.lua\", output = \"../outside/job.png\" }".to_string(),
        "batch.job { scene = \"scene.lua\", output = \"out/../../outside/job.png\" }".to_string(),
        format!(
            "batch.job {{ scene = \"scene.lua\", output = \"out/a.png\" }}\nbatch.sheet {{ output = {:?} }}",
            abs("sheet.png")
        ),
        format!(
            "batch.job {{ scene = \"scene.lua\", output = \"out/a.png\" }}\nbatch.report {{ output = {:?}, rows = function(r) return {{}} end }}",
            abs("r.csv")
        ),
        format!(
            "batch.job {{ scene = \"scene.lua\", output = \"out/a.png\" }}\nbatch.manifest({:?})",
            abs("m.json")
        ),
    ];
    write(&s.scene_dir(), "scene.lua", BATCH_SCENE);
    for src in &cases {
        write(&s.scene_dir(), "script.lua", src);
        let (code, stderr, finished) = batch_cli(&s.scene_dir(), &[]);
        let written: Vec<_> = std::fs::read_dir(s.dir.path().join("outside"))
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .filter(|n| !n.starts_with("secret"))
            .collect();
        assert!(finished && code == Some(1), "{src}: {code:?} {stderr}");
        assert!(written.is_empty(), "{src}: wrote {written:?} outside");
        assert!(
            stderr.contains("outside the current folder"),
            "{src}: {stderr}"
        );
    }
    // Inside is fine.
    write(
        &s.scene_dir(),
        "script.lua",
        "batch.job { scene = \"scene.lua\", output = \"out/../ok.png\" }",
    );
    let (code, stderr, _) = batch_cli(&s.scene_dir(), &[]);
    assert_eq!(code, Some(0), "{stderr}");
    assert!(s.scene_dir().join("ok.png").exists());
}

#[test]
fn a_scene_cannot_choose_an_output_outside_the_current_folder() {
    // `film.output` is the script's choice (unlike -o): it must not name a file elsewhere.
    let s = Setup::new();
    for (out, ok) in [
        (s.outside("abs.png").to_str().unwrap().to_string(), false),
        ("../outside/rel.png".to_string(), false),
        ("sub/../inside.png".to_string(), true),
    ] {
        let scene = write(
            &s.scene_dir(),
            "scene.lua",
            &BATCH_SCENE.replace("spp = 1 }", &format!("spp = 1, output = {out:?} }}")),
        );
        let o = Command::new(env!("CARGO_BIN_EXE_lustre"))
            .args(["render", scene.to_str().unwrap(), "--quiet"])
            .current_dir(s.scene_dir())
            .output()
            .unwrap();
        let stderr = String::from_utf8_lossy(&o.stderr);
        if ok {
            assert!(o.status.success(), "{out}: {stderr}");
            assert!(s.scene_dir().join("inside.png").exists());
        } else {
            assert_eq!(o.status.code(), Some(1), "{out}: {stderr}");
            assert!(stderr.contains("outside the current folder"), "{stderr}");
            assert!(!s.outside("abs.png").exists() && !s.outside("rel.png").exists());
        }
    }
}
