//! Weaving drafts: hand-checked drawdowns for each rule (rising and sinking shed, tie-up with
//! treadling and liftplan, several treadles per pick, several shafts per end, an end on no
//! shaft), equal through `lustre draft`, the built-in `weave` map (WIF file and Lua table) and
//! `plugins/weave.lua`; malformed WIF files fail with their file and line; a scene's WIF file is a
//! dependency and rebuilds its map when it changes.

use crate::common::write;
use lustre::framemap::{lua, FrameMap, FRAME_MAPS};
use lustre::math::{Vec2, Vec3};
use lustre::params::value::Value;
use lustre::params::Params;
use lustre::script::{Sandbox, SandboxOptions};
use std::path::Path;
use std::process::Command;

/// A hand-checked case: the draft as WIF sections and as a Lua draft table, and the drawdown
/// worked out by hand from the rule (rows = picks, 1 = warp on top).
struct Case {
    name: &'static str,
    wif: &'static str,
    lua: &'static str,
    expect: &'static [&'static [u8]],
}

const TWILL_WIF: &str = "[WEAVING]\nShafts=4\nTreadles=4\nRising Shed=true\n[WARP]\nThreads=4\n[WEFT]\nThreads=4\n\
    [THREADING]\n1=1\n2=2\n3=3\n4=4\n[TIEUP]\n1=1,2\n2=2,3\n3=3,4\n4=4,1\n[TREADLING]\n1=1\n2=2\n3=3\n4=4\n";

// Ends 1-4 on shafts 1-4, end 5 on none, end 6 on shafts 1 and 2; a direct tie-up (treadle t
// moves shaft t); pick 1 presses treadles 1 and 3, pick 2 treadle 2, pick 3 treadles 2 and 4,
// pick 4 none.
const MULTI_WIF: &str = "[WEAVING]\nShafts=4\nTreadles=4\nRising Shed=SHED\n[WARP]\nThreads=6\n[WEFT]\nThreads=4\n\
    [THREADING]\n1=1\n2=2\n3=3\n4=4\n6=1,2\n[TIEUP]\n1=1\n2=2\n3=3\n4=4\n[TREADLING]\n1=1,3\n2=2\n3=2,4\n4=0\n";
const MULTI_LIFT_WIF: &str =
    "[WEAVING]\nShafts=4\nTreadles=0\nRising Shed=SHED\n[WARP]\nThreads=6\n[WEFT]\nThreads=4\n\
    [THREADING]\n1=1\n2=2\n3=3\n4=4\n5=0\n6=1,2\n[LIFTPLAN]\n1=1,3\n2=2\n3=2,4\n";

const RISING_MULTI: &[&[u8]] = &[
    &[1, 0, 1, 0, 0, 1],
    &[0, 1, 0, 0, 0, 1],
    &[0, 1, 0, 1, 0, 1],
    &[0, 0, 0, 0, 0, 0],
];
const SINKING_MULTI: &[&[u8]] = &[
    &[0, 1, 0, 1, 0, 0],
    &[1, 0, 1, 1, 0, 0],
    &[1, 0, 1, 0, 0, 0],
    &[1, 1, 1, 1, 0, 1],
];

fn cases() -> Vec<Case> {
    let multi_lua = "threading = {1, 2, 3, 4, 0, {1, 2}}, tieup = {{1}, {2}, {3}, {4}}, treadling = {{1, 3}, 2, {2, 4}, 0}";
    let lift_lua = "threading = {1, 2, 3, 4, 0, {1, 2}}, liftplan = {{1, 3}, {2}, {2, 4}, {}}";
    vec![
        Case {
            name: "twill_rising",
            wif: TWILL_WIF,
            lua: "threading = {1, 2, 3, 4}, tieup = {{1, 2}, {2, 3}, {3, 4}, {4, 1}}, treadling = {1, 2, 3, 4}",
            expect: &[&[1, 1, 0, 0], &[0, 1, 1, 0], &[0, 0, 1, 1], &[1, 0, 0, 1]],
        },
        Case {
            name: "multi_rising",
            wif: leak(MULTI_WIF.replace("SHED", "yes")),
            lua: multi_lua,
            expect: RISING_MULTI,
        },
        Case {
            name: "multi_sinking",
            wif: leak(MULTI_WIF.replace("SHED", "no")),
            lua: leak(format!("{multi_lua}, shed = 'sinking'")),
            expect: SINKING_MULTI,
        },
        Case {
            name: "liftplan_rising",
            wif: leak(MULTI_LIFT_WIF.replace("SHED", "1")),
            lua: lift_lua,
            expect: RISING_MULTI,
        },
        Case {
            name: "liftplan_sinking",
            wif: leak(MULTI_LIFT_WIF.replace("SHED", "false")),
            lua: leak(format!("{lift_lua}, shed = 'sinking'")),
            expect: SINKING_MULTI,
        },
    ]
}

fn leak(s: String) -> &'static str {
    Box::leak(s.into_boxed_str())
}

fn rows(expect: &[&[u8]]) -> Vec<Vec<u8>> {
    expect.iter().map(|r| r.to_vec()).collect()
}

fn sandbox() -> Sandbox {
    let mut opts = SandboxOptions::for_scene(Path::new("plugins/x.lua"));
    opts.search_path = vec!["plugins".into()];
    Sandbox::new(opts).unwrap()
}

fn builtin(sb: &Sandbox, table: &str, dir: &Path) -> std::sync::Arc<dyn FrameMap> {
    let v: mlua::Value = sb.lua().load(format!("return {table}")).eval().unwrap();
    let mut p = Params::from_value(
        "test",
        "frame_map",
        Value::from_lua(v, "").unwrap().unwrap(),
    )
    .unwrap()
    .with_dir(dir);
    FRAME_MAPS
        .build(&mut p, None)
        .unwrap_or_else(|e| panic!("{table}: {e:#}"))
}

/// The drawdown a frame map shows with one repeat over the unit square: warp on top where the
/// tangent at a cell's centre runs along v.
fn map_drawdown(map: &dyn FrameMap, ends: usize, picks: usize) -> Vec<Vec<u8>> {
    (0..picks)
        .map(|j| {
            (0..ends)
                .map(|i| {
                    let uv = Vec2::new(
                        (i as f32 + 0.5) / ends as f32,
                        (j as f32 + 0.5) / picks as f32,
                    );
                    let (t, _) = map.eval(uv, Vec3::ZERO);
                    u8::from(t.y.abs() > 0.99)
                })
                .collect()
        })
        .collect()
}

/// `lustre draft` on `wif`, the drawdown read back from its image (black = warp on top).
fn cli_drawdown(wif: &Path, out: &Path, scale: u32) -> (String, Vec<Vec<u8>>) {
    let res = Command::new(env!("CARGO_BIN_EXE_lustre"))
        .args([
            "draft",
            wif.to_str().unwrap(),
            "-o",
            out.to_str().unwrap(),
            "--scale",
        ])
        .arg(scale.to_string())
        .output()
        .unwrap();
    let stdout = String::from_utf8_lossy(&res.stdout).to_string();
    assert!(
        res.status.success(),
        "{}",
        String::from_utf8_lossy(&res.stderr)
    );
    let img = image::open(out).unwrap().to_rgb8();
    let (w, h) = (img.width() / scale, img.height() / scale);
    let rows = (0..h)
        .map(|j| {
            (0..w)
                .map(|i| {
                    let px = |dx, dy| img.get_pixel(i * scale + dx, j * scale + dy).0;
                    let c = px(0, 0);
                    assert_eq!(
                        c,
                        px(scale - 1, scale - 1),
                        "cell ({i}, {j}) is not one colour"
                    );
                    match c {
                        [0, 0, 0] => 1,
                        [255, 255, 255] => 0,
                        other => panic!("cell ({i}, {j}): {other:?} is neither black nor white"),
                    }
                })
                .collect()
        })
        .collect();
    (stdout, rows)
}

#[test]
fn drawdowns_follow_the_weaving_rule_everywhere() {
    let dir = tempfile::tempdir().unwrap();
    let sb = sandbox();
    for c in cases() {
        let want = rows(c.expect);
        let (picks, ends) = (want.len(), want[0].len());
        let wif = write(dir.path(), &format!("{}.wif", c.name), c.wif);
        // lustre draft: one cell per K × K pixels, end 1 on the left, pick 1 on top.
        let (said, got) = cli_drawdown(&wif, &dir.path().join(format!("{}.png", c.name)), 3);
        assert_eq!(got, want, "{}: lustre draft", c.name);
        assert!(
            said.contains(&format!("{ends} ends × {picks} picks")),
            "{said}"
        );
        // The built-in map, from the WIF file and from the Lua table.
        for table in [
            format!(
                "{{ type = 'weave', draft = '{}.wif', tiles = {{1, 1}} }}",
                c.name
            ),
            format!(
                "{{ type = 'weave', draft = {{ {} }}, tiles = {{1, 1}} }}",
                c.lua
            ),
        ] {
            let m = builtin(&sb, &table, dir.path());
            assert_eq!(map_drawdown(&*m, ends, picks), want, "{}: {table}", c.name);
        }
        // plugins/weave.lua: weave.draft returns the pattern matrix.
        let lua: Vec<Vec<u8>> = sb
            .lua()
            .load(format!("return require('weave').draft {{ {} }}", c.lua))
            .eval::<Vec<Vec<u8>>>()
            .unwrap_or_else(|e| panic!("{}: {e}", c.name));
        assert_eq!(lua, want, "{}: weave.draft", c.name);
    }
}

#[test]
fn the_lua_map_equals_the_builtin_for_drafts_with_uneven_spacing() {
    let sb = sandbox();
    let dir = Path::new(".");
    for (draft, extra) in [
        (
            "threading = {1, 2, 3, 4, 5, 6}, tieup = {{1, 2, 3}, {2, 3, 4}, {3, 4, 5}, {4, 5, 6}, {5, 6, 1}, {6, 1, 2}}, \
             treadling = {1, 2, 3, 4, 5, 6}, warp = { spacing = {1, 1, 2, 1, 1, 2}, thickness = {0.8, 0.9, 1.5, 0.8, 0.9, 1.5} }, \
             weft = { spacing = 1.5, thickness = 1.2 }",
            "tiles = 3",
        ),
        ("threading = {1, 2, 3, 4}, liftplan = {{1}, {2}, {3}, {4}, {3}, {2}}, weft = { thickness = 2 }", "tiles = {2, 3}, width = 0.7"),
        ("threading = {1, 2, 0, 3}, liftplan = {{1, 3}, {2}}, shed = 'sinking'", "tiles = 5"),
    ] {
        let opts = format!("draft = {{ {draft} }}, {extra}, bulge = 40, crossing = 15");
        let rust = builtin(&sb, &format!("{{ type = 'weave', {opts} }}"), dir);
        let t: mlua::Table = sb
            .lua()
            .load(format!("return require('weave').map {{ {opts} }}"))
            .eval()
            .unwrap();
        let f: mlua::Function = t.get("fn").unwrap();
        let mut agree = 0;
        for k in 0..20_000 {
            let uv = Vec2::new((k as f32 * 0.618_034 + 0.1).fract(), (k as f32 * 0.414_214 + 0.3).fract());
            let (rt, rn) = rust.eval(uv, Vec3::ZERO);
            let (lt, ln) = lua::call(&sb, &f, uv, Vec3::ZERO, false).unwrap().unwrap();
            if (rt - lt).length().max((rn - ln).length()) < 1e-4 {
                agree += 1;
            }
        }
        // f32 and f64 may put a point a hair from a cell edge on different sides.
        assert!(agree > 19_900, "{draft}: only {agree} of 20000 points agree");
    }
}

#[test]
fn tiles_mean_repeats_and_cells_stay_square() {
    let sb = sandbox();
    // A 4-end, 2-pick pattern with tiles = 2: 8 cells across u, and v follows (4 repeats, 8 cells).
    let m = builtin(
        &sb,
        "{ type = 'weave', pattern = {{1, 0, 1, 1}, {0, 1, 0, 0}}, tiles = 2 }",
        Path::new("."),
    );
    let got = map_drawdown(&*m, 8, 8);
    let row0 = vec![1, 0, 1, 1, 1, 0, 1, 1];
    let row1 = vec![0, 1, 0, 0, 0, 1, 0, 0];
    assert_eq!(
        got,
        vec![
            row0.clone(),
            row1.clone(),
            row0.clone(),
            row1.clone(),
            row0.clone(),
            row1.clone(),
            row0,
            row1
        ]
    );
    // The Lua plugin means the same.
    let t: mlua::Table = sb
        .lua()
        .load("return require('weave').map { pattern = {{1, 0, 1, 1}, {0, 1, 0, 0}}, tiles = 2 }")
        .eval()
        .unwrap();
    let f: mlua::Function = t.get("fn").unwrap();
    for (j, row) in got.iter().enumerate() {
        for (i, &cell) in row.iter().enumerate() {
            let uv = Vec2::new((i as f32 + 0.5) / 8.0, (j as f32 + 0.5) / 8.0);
            let (lt, _) = lua::call(&sb, &f, uv, Vec3::ZERO, false).unwrap().unwrap();
            assert_eq!(u8::from(lt.y.abs() > 0.99), cell, "lua at cell ({i}, {j})");
        }
    }
}

#[test]
fn real_world_wif_quirks_are_read() {
    let dir = tempfile::tempdir().unwrap();
    // BOM, CRLF, comments, lower-case keys, a private section with odd lines, a sparse threading
    // (end 3 unlisted: on no shaft), `index,r,g,b` colour references, a 0-999 palette.
    let text = "\u{feff}; exported by some program\r\n[wif]\r\nversion=1.1\r\n[PRIVATE FOO BAR]\r\nnot a key line\r\n\
        [weaving]\r\nshafts=2 ; two\r\ntreadles=2\r\n[color palette]\r\nrange=0,999\r\nentries=2\r\n\
        [color table]\r\n1=999,0,0\r\n2=0,0,999\r\n[warp]\r\nthreads=3\r\ncolor=1,999,0,0\r\n[weft]\r\nthreads=2\r\ncolor=2\r\n\
        [threading]\r\n1=1\r\n2=2\r\n\r\n[tieup]\r\n1=1\r\n2=2\r\n[treadling]\r\n1=1\r\n2=2\r\n";
    let wif = write(dir.path(), "quirks.wif", text);
    let out = dir.path().join("q.png");
    let res = Command::new(env!("CARGO_BIN_EXE_lustre"))
        .args(["draft", wif.to_str().unwrap(), "-o", out.to_str().unwrap()])
        .output()
        .unwrap();
    assert!(
        res.status.success(),
        "{}",
        String::from_utf8_lossy(&res.stderr)
    );
    let img = image::open(&out).unwrap().to_rgb8();
    let red = [255, 0, 0];
    let blue = [0, 0, 255];
    let got: Vec<[u8; 3]> = img.pixels().map(|p| p.0).collect();
    // Pick 1 lifts end 1 (red over blue); pick 2 lifts end 2; end 3 is never lifted.
    assert_eq!(got, vec![red, blue, blue, blue, red, blue]);
}

#[test]
fn malformed_wif_files_fail_with_file_and_line() {
    let mut files: Vec<_> = std::fs::read_dir("tests/bad_scenes/wif")
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "wif"))
        .collect();
    files.sort();
    assert!(files.len() >= 10, "the corpus lost files: {files:?}");
    let out_dir = tempfile::tempdir().unwrap();
    let out = out_dir.path().join("keep.png");
    let mut failures = Vec::new();
    for f in &files {
        std::fs::write(&out, b"previous image").unwrap();
        let text = std::fs::read_to_string(f).unwrap();
        let expect = text
            .lines()
            .next()
            .and_then(|l| l.strip_prefix("; expect:"))
            .unwrap_or_else(|| panic!("{}: no ; expect: line", f.display()))
            .trim()
            .to_string();
        let res = Command::new(env!("CARGO_BIN_EXE_lustre"))
            .args(["draft", f.to_str().unwrap(), "-o", out.to_str().unwrap()])
            .output()
            .unwrap();
        let stderr = String::from_utf8_lossy(&res.stderr);
        let want = format!("{}:{expect}", f.display());
        if res.status.code() != Some(1) || !stderr.contains(&want) || stderr.contains("panick") {
            failures.push(format!(
                "{}: exit {:?}, wanted {want:?} in {stderr}",
                f.display(),
                res.status.code()
            ));
        }
        if std::fs::read(&out).unwrap() != b"previous image" {
            failures.push(format!("{}: the output was touched", f.display()));
        }
    }
    assert!(failures.is_empty(), "\n{}", failures.join("\n"));
}

#[test]
fn a_scene_depends_on_its_wif_file_and_rebuilds_when_it_changes() {
    use lustre::load::{load_with, reuse::Reuse, LoadOptions};
    let dir = tempfile::tempdir().unwrap();
    let wif = write(dir.path(), "cloth.wif", TWILL_WIF);
    let scene = write(
        dir.path(),
        "s.lua",
        "return { film = { width = 8, height = 8, spp = 1 }, camera = { origin = {0, 0, 3} },\n\
         lights = { { type = 'point', position = {0, 0, 3}, intensity = {5, 5, 5} } },\n\
         materials = { m = { type = 'phong_aniso', nu = 100, nv = 4 } },\n\
         shapes = { { type = 'rectangle', material = 'm', frame_map = { type = 'weave', draft = 'cloth.wif' } } } }",
    );
    let reuse = Reuse::new();
    let opts = LoadOptions::default();
    let l = load_with(&scene, &opts, &reuse).unwrap();
    let canon = |p: &Path| p.canonicalize().unwrap();
    assert!(
        l.dependencies.iter().any(|d| canon(d) == canon(&wif)),
        "{:?}",
        l.dependencies
    );
    let l = load_with(&scene, &opts, &reuse).unwrap();
    assert!(
        l.rebuild.rebuilt.iter().all(|p| p.kind != "map"),
        "{:?}",
        l.rebuild.rebuilt
    );
    std::fs::write(&wif, TWILL_WIF.replace("1=1,2\n2=2,3", "1=1\n2=2")).unwrap();
    let l = load_with(&scene, &opts, &reuse).unwrap();
    assert!(
        l.rebuild.rebuilt.iter().any(|p| p.kind == "map"),
        "{:?}",
        l.rebuild.rebuilt
    );
}

/// A one-shape scene: a rectangle with `material` and `frame_map`, under `materials`.
fn cloth_scene(dir: &Path, materials: &str, material: &str, frame_map: &str) -> std::path::PathBuf {
    write(
        dir,
        "yarns.lua",
        &format!(
            "return {{ film = {{ width = 8, height = 8, spp = 1 }}, camera = {{ origin = {{0, 0, 3}} }},\n\
             lights = {{ {{ type = 'point', position = {{0, 0, 3}}, intensity = {{5, 5, 5}} }} }},\n\
             materials = {{ {materials} }},\n\
             shapes = {{ {{ type = 'rectangle', material = {material}, frame_map = {frame_map} }} }} }}"
        ),
    )
}

/// The shape's albedo at the centre of cell (end i, pick j) of an `ends` × `picks` repeat over
/// the unit square, and at a cell corner (a gap between the yarns).
fn albedos(l: &lustre::load::Loaded, ends: usize, picks: usize) -> (Vec<Vec<[f32; 3]>>, [f32; 3]) {
    let m = &l.scene.materials[l.scene.shape_material[0] as usize];
    let at = |u: f32, v: f32| m.albedo(Vec2::new(u, v)).to_array();
    let cells = (0..picks)
        .map(|j| {
            (0..ends)
                .map(|i| {
                    at(
                        (i as f32 + 0.5) / ends as f32,
                        (j as f32 + 0.5) / picks as f32,
                    )
                })
                .collect()
        })
        .collect();
    (cells, at(0.01 / ends as f32, 0.01 / picks as f32))
}

const SILK: [f32; 3] = [0.6, 0.1, 0.1];
const WOOL: [f32; 3] = [0.1, 0.1, 0.5];
const GAP: [f32; 3] = [0.02, 0.02, 0.02];

#[test]
fn the_yarns_material_and_the_yarn_map_pick_the_yarn_on_top_of_the_shapes_weave() {
    use lustre::load::{load, LoadOptions};
    let dir = tempfile::tempdir().unwrap();
    let mats = "silk = { type = 'lambert', reflectance = {0.6, 0.1, 0.1} },\n\
                wool = { type = 'lambert', reflectance = {0.1, 0.1, 0.5} },\n\
                dark = { type = 'lambert', reflectance = {0.02, 0.02, 0.02} },\n\
                cloth = { type = 'yarns', warp = 'silk', weft = 'wool', gap = 'dark' },\n\
                dyed = { type = 'lambert', reflectance = { type = 'yarn', warp = {0.6, 0.1, 0.1}, weft = {0.1, 0.1, 0.5} } }";
    for c in cases() {
        let want = rows(c.expect);
        let (picks, ends) = (want.len(), want[0].len());
        let expect = |cell: u8| if cell == 1 { SILK } else { WOOL };
        // The material and the colour map follow the shape's own weave map: its draft and tiles
        // are written once, on the frame map.
        for (material, gap) in [("'cloth'", GAP), ("'dyed'", WOOL)] {
            let fm = format!(
                "{{ type = 'weave', draft = {{ {} }}, tiles = {{1, 1}}, width = 0.8 }}",
                c.lua
            );
            let l = load(
                &cloth_scene(dir.path(), mats, material, &fm),
                &LoadOptions::default(),
            )
            .unwrap_or_else(|e| panic!("{}: {e:#}", c.name));
            let (got, corner) = albedos(&l, ends, picks);
            for (j, row) in want.iter().enumerate() {
                for (i, &cell) in row.iter().enumerate() {
                    assert_eq!(
                        got[j][i],
                        expect(cell),
                        "{} {material}: cell ({i}, {j})",
                        c.name
                    );
                }
            }
            assert_eq!(corner, gap, "{} {material}: the gap", c.name);
        }
    }
    // A sweep of the frame map's tiles moves the yarns with it: with 2 repeats, cell (0, 0) of
    // the unit square's 4 × 4 grid of the twill shows the same yarns as the drawdown's.
    let fm = "{ type = 'weave', pattern = 'twill', tiles = {1, 1} }";
    let scene = cloth_scene(dir.path(), mats, "'cloth'", fm);
    let opts = LoadOptions {
        overrides: vec!["shapes[1].frame_map.tiles={2, 2}".into()],
        ..LoadOptions::default()
    };
    let l = load(&scene, &opts).unwrap();
    let (got, _) = albedos(&l, 8, 8);
    let twill: [[u8; 4]; 4] = [[1, 1, 0, 0], [0, 1, 1, 0], [0, 0, 1, 1], [1, 0, 0, 1]];
    for (j, row) in got.iter().enumerate() {
        for (i, a) in row.iter().enumerate() {
            let want = if twill[j % 4][i % 4] == 1 { SILK } else { WOOL };
            assert_eq!(*a, want, "tiles 2: cell ({i}, {j})");
        }
    }
}

#[test]
fn the_yarn_map_takes_a_wif_files_colours_and_its_own_keys() {
    use lustre::load::{load, LoadOptions};
    let dir = tempfile::tempdir().unwrap();
    std::fs::create_dir_all(dir.path().join("drafts")).unwrap();
    std::fs::copy(
        "scenes/drafts/denim_3x1_twill.wif",
        dir.path().join("drafts/denim.wif"),
    )
    .unwrap();
    let srgb = |c: [f32; 3]| c.map(|x| lustre::film::output::srgb_decode(x / 255.0));
    let (indigo, ecru) = (srgb([31.0, 45.0, 84.0]), srgb([228.0, 222.0, 204.0]));
    // Its own weave keys (no frame map needed), the draft's colours.
    let mats = "m = { type = 'lambert', reflectance = { type = 'yarn', draft = 'drafts/denim.wif', tiles = {1, 1} } }";
    let l = load(
        &cloth_scene(dir.path(), mats, "'m'", "nil"),
        &LoadOptions::default(),
    )
    .unwrap();
    let (got, _) = albedos(&l, 4, 4);
    // 3/1 twill: pick 1 lifts ends 1-3, each pick steps the weft float one end to the right.
    let denim: [[u8; 4]; 4] = [[1, 1, 1, 0], [0, 1, 1, 1], [1, 0, 1, 1], [1, 1, 0, 1]];
    for (j, row) in got.iter().enumerate() {
        for (i, a) in row.iter().enumerate() {
            let want = if denim[j][i] == 1 { indigo } else { ecru };
            for k in 0..3 {
                assert!(
                    (a[k] - want[k]).abs() < 1e-6,
                    "cell ({i}, {j}): {a:?} vs {want:?}"
                );
            }
        }
    }
}

#[test]
fn yarn_colour_orders_repeat_on_their_own_across_the_pattern_repeats() {
    use lustre::load::{load, LoadOptions};
    // A 2 × 2 plain weave, 3 repeats across u and v: 6 ends, 6 picks. A 3-colour warp order and a
    // 4-colour weft order repeat over all the ends and picks, not within the pattern's repeat, as
    // a weaver's warping plan does (here end e takes warp[e mod 3], pick p weft[p mod 4]).
    let dir = tempfile::tempdir().unwrap();
    let warp = [[0.9, 0.0, 0.0], [0.0, 0.9, 0.0], [0.0, 0.0, 0.9]];
    let weft = [
        [0.1, 0.1, 0.1],
        [0.3, 0.3, 0.3],
        [0.5, 0.5, 0.5],
        [0.7, 0.7, 0.7],
    ];
    let list = |c: &[[f32; 3]]| {
        let items: Vec<String> = c
            .iter()
            .map(|x| format!("{{{}, {}, {}}}", x[0], x[1], x[2]))
            .collect();
        format!("{{ {} }}", items.join(", "))
    };
    let mats = format!(
        "m = {{ type = 'lambert', reflectance = {{ type = 'yarn', warp = {}, weft = {} }} }}",
        list(&warp),
        list(&weft)
    );
    let fm = "{ type = 'weave', pattern = 'plain', tiles = {3, 3} }";
    let l = load(
        &cloth_scene(dir.path(), &mats, "'m'", fm),
        &LoadOptions::default(),
    )
    .unwrap();
    let (got, _) = albedos(&l, 6, 6);
    for (p, row) in got.iter().enumerate() {
        for (e, a) in row.iter().enumerate() {
            // Plain weave: the warp is on top where end + pick is even.
            let want = if (e + p) % 2 == 0 {
                warp[e % 3]
            } else {
                weft[p % 4]
            };
            assert_eq!(*a, want, "end {e}, pick {p}");
        }
    }
}
