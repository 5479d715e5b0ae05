//! Scene loader fuzz target: arbitrary bytes as a scene script, run through the sandbox and
//! the loader (Lua value → scene description → built scene) with a short time limit. Any
//! outcome is fine except a panic, a crash or a hang (libFuzzer's -timeout catches hangs).
#![no_main]

use libfuzzer_sys::fuzz_target;
use lustre::load::{load, LoadOptions};
use std::path::PathBuf;
use std::sync::OnceLock;
use std::time::Duration;

/// One scene folder per process: the script, plus a small mesh and module it may use.
fn folder() -> &'static PathBuf {
    static DIR: OnceLock<PathBuf> = OnceLock::new();
    DIR.get_or_init(|| {
        std::env::set_var("LUSTRE_CACHE", "off");
        let dir = tempfile::tempdir().unwrap().keep();
        std::fs::write(
            dir.join("tri.obj"),
            "v 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\nvt 1 0\nvt 0 1\nf 1/1 2/2 3/3\n",
        )
        .unwrap();
        std::fs::write(
            dir.join("helper.lua"),
            "return { k = 2, f = function(u, v) return u, v, 0 end }",
        )
        .unwrap();
        dir
    })
}

fuzz_target!(|data: &[u8]| {
    let dir = folder();
    let path = dir.join("scene.lua");
    std::fs::write(&path, data).unwrap();
    let opts = LoadOptions {
        time_limit: Duration::from_millis(200),
        ..LoadOptions::default()
    };
    if let Ok(loaded) = load(&path, &opts) {
        // The built scene answers queries.
        let _ = loaded.scene.geometry.primitive_count();
    }
});
