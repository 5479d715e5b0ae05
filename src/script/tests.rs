//! Unit tests for the sandbox: return values, `require`, escapes, blocked globals, error
//! positions, and the memory and time limits (kept short so they are quick on a loaded machine).

use std::fs;
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

use super::*;

/// A temporary scene folder with `files` written into it.
fn scene_dir(files: &[(&str, &str)]) -> tempfile::TempDir {
    let dir = tempfile::tempdir().unwrap();
    for (name, text) in files {
        let p = dir.path().join(name);
        fs::create_dir_all(p.parent().unwrap()).unwrap();
        fs::write(p, text).unwrap();
    }
    dir
}

/// Options rooted at `dir` with `extra` search folders and a short time limit.
fn opts(dir: &Path, extra: &[PathBuf]) -> SandboxOptions {
    let mut search_path = vec![dir.to_path_buf()];
    search_path.extend_from_slice(extra);
    SandboxOptions {
        root: dir.to_path_buf(),
        search_path,
        memory_limit: 64 << 20,
        time_limit: Duration::from_millis(500),
        params: Vec::new(),
    }
}

/// A scene folder and a sandbox for it (Lua values die with the sandbox, so keep both).
struct Scene {
    dir: tempfile::TempDir,
    sb: Sandbox,
}

impl Scene {
    /// A fresh folder holding `files`, with a sandbox rooted there.
    fn new(files: &[(&str, &str)]) -> Scene {
        let dir = scene_dir(files);
        let sb = Sandbox::new(opts(dir.path(), &[])).unwrap();
        Scene { dir, sb }
    }

    /// Runs `name` from the folder.
    fn run(&self, name: &str) -> Result<mlua::Value, ScriptError> {
        self.sb.run_file(&self.dir.path().join(name))
    }
}

/// Runs `scene.lua` from a fresh folder holding `files` and expects an error.
fn run_err(files: &[(&str, &str)]) -> ScriptError {
    let scene = Scene::new(files);
    match scene.run("scene.lua") {
        Ok(v) => panic!("expected an error, got {v:?}"),
        Err(e) => e,
    }
}

/// Runs `scene.lua` with the given source and expects an error.
fn fails(src: &str) -> ScriptError {
    run_err(&[("scene.lua", src)])
}

fn assert_contains(msg: &str, part: &str) {
    assert!(
        msg.contains(part),
        "message {msg:?} does not contain {part:?}"
    );
}

#[test]
fn error_is_send_sync() {
    fn check<T: Send + Sync + std::error::Error + 'static>() {}
    check::<ScriptError>();
    fn send<T: Send>() {}
    send::<Sandbox>();
}

#[test]
fn script_returns_table() {
    let scene = Scene::new(&[("scene.lua", "return { film = { width = 64 }, name = 'x' }")]);
    let v = scene.run("scene.lua").unwrap();
    let mlua::Value::Table(t) = v else {
        panic!("not a table: {v:?}")
    };
    assert_eq!(t.get::<String>("name").unwrap(), "x");
    assert!(t.contains_key("film").unwrap());
}

#[test]
fn safe_libraries_work() {
    let src = "print('hello', 1.5, nil, {}) \
               local t = {} table.insert(t, math.floor(2.5)) \
               local co = coroutine.wrap(function() coroutine.yield(7) end) \
               local _, e = xpcall(error, function(m) return 'h' .. m end, 'E') \
               assert(pcall(function() return 1 end)) \
               return string.format('%d-%s-%d-%d-%s', t[1], utf8.char(72), co(), \
                                    collectgarbage('count') > 0 and 1 or 0, e)";
    let scene = Scene::new(&[("scene.lua", src)]);
    let v = scene.run("scene.lua").unwrap();
    assert_eq!(v.as_string().unwrap().to_string_lossy(), "2-H-7-1-hE");
}

#[test]
fn require_from_scene_folder_and_search_path() {
    let dir = scene_dir(&[
        (
            "scene.lua",
            "local a = require 'stripes' local b = require 'lib.weave' return a.n + b.n",
        ),
        ("stripes.lua", "return { n = 1 }"),
    ]);
    let plugins = scene_dir(&[("lib/weave/init.lua", "return { n = 41 }")]);
    let sb = Sandbox::new(opts(dir.path(), &[plugins.path().to_path_buf()])).unwrap();
    let v = sb.run_file(&dir.path().join("scene.lua")).unwrap();
    assert_eq!(v.as_integer(), Some(42));
}

#[test]
fn require_caches_modules() {
    let src = "local a = require 'm' local b = require 'm' return a == b and count == 1";
    let scene = Scene::new(&[
        ("scene.lua", src),
        ("m.lua", "count = (count or 0) + 1 return {}"),
    ]);
    assert_eq!(scene.run("scene.lua").unwrap().as_boolean(), Some(true));
}

#[test]
fn dependencies_are_transitive() {
    let dir = scene_dir(&[
        ("scene.lua", "require 'a' return 1"),
        ("a.lua", "require 'b' require 'b' return 1"),
        ("b.lua", "return 2"),
        ("unused.lua", "return 3"),
    ]);
    let sb = Sandbox::new(opts(dir.path(), &[])).unwrap();
    sb.run_file(&dir.path().join("scene.lua")).unwrap();
    let root = dir.path().canonicalize().unwrap();
    let want: Vec<PathBuf> = ["scene.lua", "a.lua", "b.lua"]
        .iter()
        .map(|f| root.join(f))
        .collect();
    assert_eq!(sb.dependencies(), want);
}

#[test]
fn dependencies_include_broken_files() {
    let dir = scene_dir(&[("scene.lua", "require 'bad'"), ("bad.lua", "return {")]);
    let sb = Sandbox::new(opts(dir.path(), &[])).unwrap();
    let err = sb.run_file(&dir.path().join("scene.lua")).unwrap_err();
    assert_eq!(err.kind(), ErrorKind::Syntax, "{err}");
    assert_contains(err.message(), "bad.lua:1:");
    assert_eq!(sb.dependencies().len(), 2);
}

#[test]
fn require_escapes_are_rejected() {
    let outside = scene_dir(&[("secret.lua", "return 'leaked'")]);
    let abs = outside.path().join("secret").to_string_lossy().into_owned();
    let dir = scene_dir(&[("sub/x.lua", "return 1")]);
    let sb = Sandbox::new(opts(&dir.path().join("sub"), &[])).unwrap();
    fs::write(dir.path().join("secret.lua"), "return 'leaked'").unwrap();
    for name in [
        "../secret",
        "..secret",
        "./x",
        abs.as_str(),
        "/etc/passwd",
        "",
    ] {
        let src = format!("return require {name:?}");
        fs::write(dir.path().join("sub/scene.lua"), &src).unwrap();
        let err = sb.run_file(&dir.path().join("sub/scene.lua")).unwrap_err();
        assert_contains(err.message(), "scene.lua:1: ");
        assert!(!err.message().contains("leaked"));
        assert!(
            err.message().contains("not allowed") || err.message().contains("empty"),
            "{err}"
        );
    }
}

#[test]
fn require_not_found_lists_candidates() {
    let err = fails("\nlocal m = require 'nope.lua'");
    assert_contains(err.message(), "scene.lua:2: module 'nope.lua' not found");
    assert_contains(err.message(), "without .lua");
    assert_contains(err.message(), "nope/lua.lua");
}

#[test]
fn require_cycle_is_reported() {
    let err = run_err(&[
        ("scene.lua", "require 'a'"),
        ("a.lua", "require 'b'"),
        ("b.lua", "\n\nrequire 'a'"),
    ]);
    assert_contains(err.message(), "b.lua:3: require cycle: ");
    assert_contains(err.message(), "a.lua → ");
    assert_contains(err.message(), "b.lua → ");
}

#[test]
fn blocked_globals_have_clear_messages() {
    for (src, name) in [
        ("local f = io.open('/etc/passwd')", "io"),
        ("os.execute('true')", "os"),
        ("dofile('x.lua')", "dofile"),
        ("local f = load('return 1')", "load"),
        ("loadfile('x.lua')", "loadfile"),
        ("local d = debug", "debug"),
        ("package.path = ''", "package"),
    ] {
        let err = fails(&format!("local x = 1\n{src}"));
        let want = format!("scene.lua:2: '{name}' is not available in Lustre scripts (sandboxed");
        assert_contains(err.message(), &want);
    }
    let err = fails("setmetatable({}, { __gc = function() end })");
    assert_contains(
        err.message(),
        "scene.lua:1: __gc metamethods are not available",
    );
    let err = fails("collectgarbage('stop')");
    assert_contains(
        err.message(),
        "scene.lua:1: collectgarbage(\"stop\") is not available",
    );
}

#[test]
fn undefined_globals_stay_nil_and_guard_is_protected() {
    let src = "assert(undefined_thing == nil) \
               assert(getmetatable(_G) == false) \
               assert(not pcall(setmetatable, _G, nil)) \
               assert(rawget(_G, 'io') == nil) return true";
    let scene = Scene::new(&[("scene.lua", src)]);
    assert_eq!(scene.run("scene.lua").unwrap().as_boolean(), Some(true));
}

#[test]
fn syntax_error_has_file_and_line() {
    let err = fails("local a = 1\nlocal b = = 2\n");
    assert_eq!(err.kind(), ErrorKind::Syntax);
    assert_contains(err.message(), "scene.lua:2:");
    assert!(!err.message().contains("[string"), "{err}");
}

#[test]
fn runtime_error_has_line() {
    let err = fails("local a = 1\n\nundefined_function()\n");
    assert_eq!(err.kind(), ErrorKind::Runtime);
    assert_contains(err.message(), "scene.lua:3: attempt to call a nil value");
    assert!(!err.message().contains("stack traceback"), "{err}");
    let err = run_err(&[("scene.lua", "require 'm'"), ("m.lua", "\nerror('boom')")]);
    assert_contains(err.message(), "m.lua:2: boom");
}

#[test]
fn missing_script_is_an_io_error() {
    let dir = scene_dir(&[]);
    let sb = Sandbox::new(opts(dir.path(), &[])).unwrap();
    let err = sb.run_file(&dir.path().join("nope.lua")).unwrap_err();
    assert_eq!(err.kind(), ErrorKind::Io);
    assert_contains(err.message(), "nope.lua: cannot read the script");
}

/// Asserts that `err` is the 0.5 s time-limit error at `place`, raised no earlier than the
/// limit after `start` (a loaded machine can only make it later). How soon after the limit it
/// comes is measured by `cargo bench --bench limits`, not here, where a bound was flaky.
fn assert_time_limit(err: &ScriptError, start: Instant, place: &str) {
    let elapsed = start.elapsed();
    assert_eq!(err.kind(), ErrorKind::TimeLimit, "{err}");
    assert_contains(err.message(), place);
    assert_contains(err.message(), "script ran longer than 0.5 s (time limit");
    assert!(
        elapsed >= Duration::from_millis(450),
        "stopped too early: {elapsed:?}"
    );
}

#[test]
fn endless_loop_hits_time_limit() {
    let start = Instant::now();
    let err = fails("local x = 0\nwhile true do x = x + 1 end");
    assert_time_limit(&err, start, "scene.lua:2: ");
}

#[test]
fn endless_loop_in_coroutine_or_pcall_hits_time_limit() {
    let start = Instant::now();
    let err = fails("coroutine.wrap(function()\n while true do end\nend)()");
    assert_time_limit(&err, start, "scene.lua:2: ");
    let start = Instant::now();
    let err = fails("while true do pcall(function()\n while true do end end) end");
    assert_time_limit(&err, start, "scene.lua:2: ");
    let start = Instant::now();
    let src = "local spin = function()\n while true do end end\n\
               while true do xpcall(spin, function() while true do end end) \
               coroutine.resume(coroutine.create(spin)) end";
    assert_time_limit(&fails(src), start, "scene.lua:");
}

#[test]
fn time_limit_applies_to_later_calls() {
    let dir = scene_dir(&[(
        "scene.lua",
        "return { ok = function(u) return u * 2 end,\n spin = function() while true do end end }",
    )]);
    let sb = Sandbox::new(opts(dir.path(), &[])).unwrap();
    let t: mlua::Table = match sb.run_file(&dir.path().join("scene.lua")).unwrap() {
        mlua::Value::Table(t) => t,
        other => panic!("{other:?}"),
    };
    let ok: Function = t.get("ok").unwrap();
    assert_eq!(sb.call::<f64>(&ok, 1.5).unwrap(), 3.0);
    let spin: Function = t.get("spin").unwrap();
    let start = Instant::now();
    let err = sb.call::<()>(&spin, ()).unwrap_err();
    assert_time_limit(&err, start, "scene.lua:2: ");
    // The same through with_time_limit and a plain mlua call, and the state is still usable.
    let start = Instant::now();
    let err = sb.with_time_limit(|| spin.call::<()>(())).unwrap_err();
    assert_time_limit(&sb.error(err, "scene.lua"), start, "scene.lua:2: ");
    assert_eq!(sb.call::<f64>(&ok, 2.0).unwrap(), 4.0);
}

#[test]
fn each_run_gets_a_fresh_deadline() {
    let dir = scene_dir(&[(
        "scene.lua",
        "local t = {} for i = 1, 1e5 do t[i] = i end return #t",
    )]);
    let sb = Sandbox::new(opts(dir.path(), &[])).unwrap();
    for _ in 0..3 {
        let v = sb.run_file(&dir.path().join("scene.lua")).unwrap();
        assert_eq!(v.as_integer(), Some(100_000));
    }
}

#[test]
fn memory_bombs_hit_memory_limit() {
    for src in [
        "local s = 'x' while true do s = s .. s end",
        "local s = string.rep('x', 1e9)",
        "local t = {} for i = 1, 1e9 do t[i] = string.rep('x', 1000) .. i end",
        "local t = {} for i = 1, 1e9 do t[i] = {i} end",
    ] {
        // A generous time limit, so only the memory limit can stop the bomb on a loaded machine:
        // the error's kind says which limit did. (How long it takes is measured by
        // `cargo bench --bench limits`.)
        let dir = scene_dir(&[("scene.lua", src)]);
        let o = SandboxOptions {
            memory_limit: 32 << 20,
            time_limit: Duration::from_secs(30),
            ..opts(dir.path(), &[])
        };
        let sb = Sandbox::new(o).unwrap();
        let err = sb.run_file(&dir.path().join("scene.lua")).unwrap_err();
        assert_eq!(err.kind(), ErrorKind::Memory, "{src}: {err}");
        assert_contains(
            err.message(),
            "scene.lua: script exceeded the memory limit of 32 MiB",
        );
    }
}

#[test]
fn huge_string_rep_is_refused() {
    let err = fails("local s = string.rep('x', 1e12)");
    assert_contains(err.message(), "scene.lua:1: resulting string too large");
}

#[test]
fn memory_is_reusable_after_a_bomb() {
    let dir = scene_dir(&[
        ("bomb.lua", "local s = string.rep('x', 1e12)"),
        ("ok.lua", "return 1"),
    ]);
    let sb = Sandbox::new(opts(dir.path(), &[])).unwrap();
    assert!(sb.run_file(&dir.path().join("bomb.lua")).is_err());
    assert_eq!(
        sb.run_file(&dir.path().join("ok.lua"))
            .unwrap()
            .as_integer(),
        Some(1)
    );
}

#[test]
fn for_scene_builds_search_path() {
    let o = SandboxOptions::with_search_path(PathBuf::from("scenes"), "/a:/b::");
    assert_eq!(o.root, PathBuf::from("scenes"));
    assert_eq!(o.search_path.len(), 4);
    assert_eq!(o.search_path[0], PathBuf::from("scenes"));
    assert!(o.search_path[1].ends_with("plugins"));
    assert_eq!(
        &o.search_path[2..],
        &[PathBuf::from("/a"), PathBuf::from("/b")]
    );
    assert_eq!(
        SandboxOptions::for_scene(Path::new("scene.lua")).root,
        PathBuf::from(".")
    );
    assert_eq!(o.memory_limit, 512 << 20);
    assert_eq!(o.time_limit, Duration::from_secs(2));
}

#[test]
fn formats() {
    assert_eq!(limits::format_bytes(512 << 20), "512 MiB");
    assert_eq!(limits::format_bytes(3 << 29), "1.5 GiB");
    assert_eq!(limits::format_duration(Duration::from_secs(2)), "2 s");
    assert_eq!(limits::format_duration(Duration::from_millis(500)), "0.5 s");
    assert_eq!(
        sandbox::display_path(Path::new("/w/s/a.lua"), Path::new("/w")),
        "s/a.lua"
    );
    assert_eq!(
        sandbox::display_path(Path::new("./a.lua"), Path::new("/w")),
        "a.lua"
    );
    assert_eq!(require::module_path("a.b/c").unwrap(), "a/b/c");
}

#[test]
fn pattern_functions_keep_the_callers_line_and_behave_as_before() {
    // The wrappers that note the caller's line (for the watchdog) change no result or message.
    let e = fails("local a = 1\nlocal x = ('abc'):find('%')\nreturn x");
    assert_contains(e.message(), "scene.lua:2: malformed pattern");
    let e = fails("local r = string.gsub('abc', '[a', 'x')\nreturn r");
    assert_contains(e.message(), "scene.lua:1: malformed pattern (missing ']')");
    let s = Scene::new(&[(
        "scene.lua",
        "local n = 0\nfor w in ('a b c'):gmatch('%a') do n = n + 1 end\nlocal r = ('x1y2'):gsub('%d', function(d) return '<' .. d .. '>' end)\nreturn { n, r, ('hello'):match('l+'), string.find('hello', 'll', 1, true) }",
    )]);
    let v = s.run("scene.lua").unwrap();
    let t = v.as_table().unwrap();
    assert_eq!(t.get::<i64>(1).unwrap(), 3);
    assert_eq!(t.get::<String>(2).unwrap(), "x<1>y<2>");
    assert_eq!(t.get::<String>(3).unwrap(), "ll");
    assert_eq!(t.get::<i64>(4).unwrap(), 3);
}
