//! Content hashes of scene values: equal for the same scene run in two VMs, different when a
//! function's code or a value it captures changes, and `None` for what cannot be hashed.

use crate::common;
use common::write;
use lustre::load::digest::{Digest, Digester};
use lustre::params::value::Value;
use lustre::script::{Sandbox, SandboxOptions};

/// Runs `src` as a scene file and hashes the value it returns.
fn digest_of(dir: &std::path::Path, src: &str) -> Option<Digest> {
    let path = write(dir, "scene.lua", src);
    let sb = Sandbox::new(SandboxOptions::for_scene(&path)).unwrap();
    let ret = sb.run_file(&path).unwrap();
    let v = Value::from_lua(ret, "").unwrap().unwrap();
    Digester::new(sb.lua()).value(&v)
}

const MAP: &str = r#"
local k = K
local helper = { scale = 2 }
-- padding
return { map = function(u, v)
  local a = math.sin(k * u) * helper.scale
  return {a, 1, 0}, {0, 0, 1}
end, other = OTHER }"#;

#[test]
fn the_same_scene_in_two_vms_hashes_the_same() {
    let d = tempfile::tempdir().unwrap();
    let src = MAP.replace('K', "4").replace("OTHER", "1");
    let a = digest_of(d.path(), &src).expect("hashable");
    let b = digest_of(d.path(), &src).expect("hashable");
    assert_eq!(a, b);
}

#[test]
fn captured_values_and_code_are_part_of_a_functions_hash() {
    let d = tempfile::tempdir().unwrap();
    let f = |src: String| {
        let path = write(d.path(), "scene.lua", &src);
        let sb = Sandbox::new(SandboxOptions::for_scene(&path)).unwrap();
        let ret = sb.run_file(&path).unwrap();
        let Some(Value::Table(t)) = Value::from_lua(ret, "").unwrap() else {
            panic!()
        };
        Digester::new(sb.lua()).value(&t["map"]).expect("hashable")
    };
    let base = f(MAP.replace('K', "4").replace("OTHER", "1"));
    // A value elsewhere in the scene does not touch the function.
    assert_eq!(base, f(MAP.replace('K', "4").replace("OTHER", "2")));
    // A captured local does.
    assert_ne!(base, f(MAP.replace('K', "5").replace("OTHER", "1")));
    // So does a value inside a captured table, and the code itself.
    assert_ne!(
        base,
        f(MAP
            .replace('K', "4")
            .replace("OTHER", "1")
            .replace("scale = 2", "scale = 3"))
    );
    assert_ne!(
        base,
        f(MAP
            .replace('K', "4")
            .replace("OTHER", "1")
            .replace("math.sin", "math.cos"))
    );
    // A global the function reads is part of it too.
    let g = "GAIN = @\nreturn { map = function(u, v) return {GAIN * u, 1, 0}, {0, 0, 1} end }";
    assert_ne!(f(g.replace("@", "1")), f(g.replace("@", "2")));
    assert_eq!(f(g.replace("@", "1")), f(g.replace("@", "1")));
}
