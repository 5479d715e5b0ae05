//! Image error of `scenes/fig6_weave.lua` against the Kirchhoff table resolution (both materials),
//! from the paper's 5 × 20 cells up to 32 × 128, against the finest table; with the noise floor
//! (the finest table rendered with another seed) so differences below it mean "converged".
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
    let run = |cells: (u32, u32), seed: u64| -> (Image, f64, f64) {
        let c = format!("{{{}, {}}}", cells.0, cells.1);
        let opts = LoadOptions {
            overrides: vec![
                format!("materials.silk.cells={c}"),
                format!("materials.steel.cells={c}"),
                format!("film.width={size}"),
                format!("film.height={size}"),
            ],
            ..LoadOptions::default()
        };
        let l = load(Path::new("scenes/fig6_weave.lua"), &opts).unwrap_or_else(|e| panic!("{e:#}"));
        let tab = l.tables.seconds;
        let t0 = Instant::now();
        let ro = RenderOptions {
            spp,
            seed,
            filter: l.film.filter,
            progress: false,
        };
        let (img, st) = render(&l.scene, &l.camera, &l.integrator, size, size, &ro);
        assert_eq!(st.nan_samples, 0);
        (img, tab, t0.elapsed().as_secs_f64())
    };
    println!(
        "fig6_weave.lua at {size}², {spp} spp, {} threads",
        rayon::current_num_threads()
    );
    let finest = (32, 128);
    let (reference, tab_ref, r_ref) = run(finest, 1);
    let (noise, _, _) = run(finest, 2);
    let floor = rmse(&noise, &reference);
    println!(
        "| cells | tabulate s (2 tables) | render s | RMSE vs {}×{} |",
        finest.0, finest.1
    );
    println!("| --- | ---: | ---: | ---: |");
    for cells in [(5, 20), (8, 32), (12, 48), (16, 64), (24, 96)] {
        let (img, tab, r) = run(cells, 1);
        println!(
            "| {}×{} | {tab:.2} | {r:.2} | {:.4} |",
            cells.0,
            cells.1,
            rmse(&img, &reference)
        );
    }
    println!(
        "| {}×{} | {tab_ref:.2} | {r_ref:.2} | (reference; noise floor, seed 2 vs 1: {floor:.4}) |",
        finest.0, finest.1
    );
}
