//! Image error of `scenes/fig6_weave.lua` against the Kirchhoff table layout (both materials:
//! incident θ × φ nodes and lobe nodes per axis), against the finest layout; with the noise floor
//! (the finest table rendered with another seed) so differences below it mean "converged", and
//! the tables' size in memory.
//!
//!     cargo bench --bench fig6_tables [-- --size 256 --spp 64]
//!
//! Tables are tabulated fresh (the cache is turned off for this process).

use lustre::film::Image;

mod common;
use common::{arg, rmse};
use lustre::load::{load, LoadOptions};
use lustre::render::{render, RenderOptions};
use std::path::Path;
use std::time::Instant;

fn main() {
    std::env::set_var("LUSTRE_CACHE", "off");
    let size = arg("--size", 256);
    let spp = arg("--spp", 64);
    let run = |cells: (u32, u32, u32), seed: u64| -> (Image, f64, f64, f64) {
        let c = format!("{{{}, {}}}", cells.0, cells.1);
        let opts = LoadOptions {
            overrides: vec![
                format!("materials.silk.incident={c}"),
                format!("materials.steel.incident={c}"),
                format!("materials.silk.lobe={}", cells.2),
                format!("materials.steel.lobe={}", cells.2),
                format!("film.width={size}"),
                format!("film.height={size}"),
            ],
            ..LoadOptions::default()
        };
        let l = load(Path::new("scenes/fig6_weave.lua"), &opts).unwrap_or_else(|e| panic!("{e:#}"));
        let tab = l.tables.seconds;
        let mb: f64 = l
            .scene
            .materials
            .iter()
            .filter_map(|m| m.table())
            .map(|t| t.bytes() as f64 / 1e6)
            .sum();
        let t0 = Instant::now();
        let ro = RenderOptions {
            spp,
            seed,
            filter: l.film.filter,
            progress: false,
        };
        let (img, st) = render(&l.scene, &l.camera, &l.integrator, size, size, &ro);
        assert_eq!(st.nan_samples, 0);
        (img, tab, t0.elapsed().as_secs_f64(), mb)
    };
    println!(
        "fig6_weave.lua at {size}², {spp} spp, {} threads",
        rayon::current_num_threads()
    );
    let finest = (24, 48, 96);
    let (reference, tab_ref, r_ref, mb_ref) = run(finest, 1);
    let (noise, _, _, _) = run(finest, 2);
    let floor = rmse(&noise, &reference);
    println!(
        "| incident, lobe | MB (2 tables) | tabulate s (2 tables) | render s | RMSE vs {}×{}, {} |",
        finest.0, finest.1, finest.2
    );
    println!("| --- | ---: | ---: | ---: | ---: |");
    for cells in [(6, 12, 24), (8, 16, 32), (12, 24, 48), (16, 32, 64)] {
        let (img, tab, r, mb) = run(cells, 1);
        println!(
            "| {}×{}, {} | {mb:.2} | {tab:.2} | {r:.2} | {:.4} |",
            cells.0,
            cells.1,
            cells.2,
            rmse(&img, &reference)
        );
    }
    println!(
        "| {}×{}, {} | {mb_ref:.2} | {tab_ref:.2} | {r_ref:.2} | (reference; noise floor, seed 2 vs 1: {floor:.4}) |",
        finest.0, finest.1, finest.2
    );
}
