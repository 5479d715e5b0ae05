//! Bake versus exact for Lua maps on `scenes/fig5_stripes.lua`: for bake resolutions 64 … 4096,
//! the image error against the exact render (same seed and spp, so only the maps differ) and the
//! time of each phase; then the cost of one exact-mode Lua call per shading point.
//!
//!     cargo bench --bench bake_vs_exact [-- --spp 16 --size 512]

use lustre::film::Image;

mod common;
use common::{arg, rmse};
use lustre::load::{load, LoadOptions};
use lustre::render::{render, RenderOptions};
use std::path::Path;
use std::time::Instant;

/// The scene's Lua maps: two color maps and two frame maps.
const MAPS: [&str; 4] = [
    "materials.red_stripes.rd",
    "materials.blue_bands.rd",
    "shapes[4].frame_map",
    "shapes[5].frame_map",
];

struct Run {
    image: Image,
    load: f64,
    bake: f64,
    render: f64,
    lua_calls: u64,
}

fn run(overrides: Vec<String>, spp: u32, size: u32) -> Run {
    let mut overrides = overrides;
    overrides.push(format!("film.width={size}"));
    overrides.push(format!("film.height={size}"));
    let t0 = Instant::now();
    let opts = LoadOptions {
        overrides,
        ..LoadOptions::default()
    };
    let l = load(Path::new("scenes/fig5_stripes.lua"), &opts).unwrap_or_else(|e| panic!("{e:#}"));
    let load_s = t0.elapsed().as_secs_f64();
    let calls0 = l.exact.calls();
    let t1 = Instant::now();
    let ropts = RenderOptions {
        spp,
        seed: 1,
        filter: l.film.filter,
        progress: false,
    };
    let (image, stats) = render(&l.scene, &l.camera, &l.integrator, size, size, &ropts);
    assert_eq!(stats.nan_samples, 0);
    Run {
        image,
        load: load_s,
        bake: l.bake_seconds,
        render: t1.elapsed().as_secs_f64(),
        lua_calls: l.exact.calls() - calls0,
    }
}

fn main() {
    let spp = arg("--spp", 16);
    let size = arg("--size", 512);
    let threads = rayon::current_num_threads();
    println!("fig5_stripes.lua, {size}², {spp} spp, {threads} threads");
    let exact_set: Vec<String> = MAPS.iter().map(|m| format!("{m}.mode=\"exact\"")).collect();
    let ex = run(exact_set, spp, size);
    let mean: f64 = ex
        .image
        .pixels
        .iter()
        .map(|p| (p.x + p.y + p.z) as f64 / 3.0)
        .sum::<f64>()
        / ex.image.pixels.len() as f64;
    println!(
        "exact: load {:.3} s, render {:.3} s, {} Lua calls",
        ex.load, ex.render, ex.lua_calls
    );
    println!("| resolution | bake s | load s | render s | RMSE vs exact | RMSE / mean |");
    println!("| ---: | ---: | ---: | ---: | ---: | ---: |");
    let mut baked_render = 0.0;
    for res in [64, 128, 256, 512, 1024, 2048, 4096] {
        let set: Vec<String> = MAPS
            .iter()
            .map(|m| format!("{m}.resolution={res}"))
            .collect();
        let b = run(set, spp, size);
        let e = rmse(&b.image, &ex.image);
        println!(
            "| {res} | {:.3} | {:.3} | {:.3} | {e:.3e} | {:.2e} |",
            b.bake,
            b.load,
            b.render,
            e / mean
        );
        if res == 512 {
            baked_render = b.render;
        }
    }
    // Exact mode pays one Lua call per shading point of a mapped surface, in parallel.
    let per_call = (ex.render - baked_render) * threads as f64 / ex.lua_calls.max(1) as f64;
    println!(
        "exact-mode Lua cost: ({:.3} − {:.3}) s × {threads} threads / {} calls = {:.2} µs per call",
        ex.render,
        baked_render,
        ex.lua_calls,
        per_call * 1e6
    );
    // And a single-thread microbenchmark of the call itself.
    let sb = lustre::script::Sandbox::new(lustre::script::SandboxOptions::for_scene(Path::new(
        "scenes/fig5_stripes.lua",
    )))
    .unwrap();
    let t: mlua::Table = sb
        .lua()
        .load("return require('stripes').alternating { count = 12 }")
        .eval()
        .unwrap();
    let f: mlua::Function = t.get("fn").unwrap();
    let n = 1_000_000;
    let t0 = Instant::now();
    let mut acc = 0.0f64;
    for i in 0..n {
        let u = (i as f32 * 0.618_034).fract();
        let r: mlua::MultiValue = sb.call(&f, (u, 0.5f32)).unwrap();
        if let Some(mlua::Value::Number(x)) = r.iter().next() {
            acc += x;
        }
    }
    let dt = t0.elapsed().as_secs_f64();
    println!(
        "one frame-map call through the sandbox (single thread): {:.3} µs ({n} calls, checksum {acc:.1})",
        dt / n as f64 * 1e6
    );
}
