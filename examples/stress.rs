//! The long numerical stress run (issue 7 item 3): the same strategies and properties as
//! `tests/it/stress_*.rs` (`tests/it/common/stress.rs`), over many more cases, in parallel.
//!
//! ```sh
//! nice -n 19 cargo run --release --example stress -- --cases 1e8            # every family
//! nice -n 19 cargo run --release --example stress -- --cases 1e6 --family frame --seed 7
//! ```
//!
//! A case is one (material or map or mesh, input) tuple; inputs come in batches of
//! `stress::BATCH` per material. Each chunk of batches draws from its own deterministic stream
//! (seed, family, chunk), so a run is reproducible and a failure names its chunk. Exits 1 if any
//! property failed, printing the first failures with their inputs.

#[path = "../tests/it/common/stress.rs"]
mod stress;

use proptest::strategy::Strategy;
use rayon::prelude::*;
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::Mutex;
use std::time::Instant;

/// Batches per chunk (one stream each).
const CHUNK: u64 = 200;

fn run_family<S>(
    name: &str,
    family: u64,
    cases: u64,
    seed: u64,
    strategy: S,
    check: fn(&S::Value) -> Result<(), String>,
) -> bool
where
    S: Strategy + Sync,
    S::Value: std::fmt::Debug,
{
    let batches = cases.div_ceil(stress::BATCH as u64);
    let chunks = batches.div_ceil(CHUNK);
    let done = AtomicU64::new(0);
    let failures = Mutex::new(Vec::new());
    let t0 = Instant::now();
    let step = (chunks / 20).max(1);
    (0..chunks).into_par_iter().for_each(|c| {
        let n = CHUNK.min(batches - c * CHUNK);
        let stream = seed
            .wrapping_mul(0x100_0000_01b3)
            .wrapping_add(family << 40)
            .wrapping_add(c);
        let f = stress::run_chunk(stream, n, &strategy, &check, 3);
        if !f.is_empty() {
            let mut all = failures.lock().unwrap();
            all.extend(f.into_iter().map(|e| format!("{name} chunk {c}: {e}")));
        }
        let d = done.fetch_add(1, Ordering::Relaxed) + 1;
        if d.is_multiple_of(step) {
            eprintln!(
                "{name}: {:>5.1}% ({} cases, {:.0} s)",
                100.0 * d as f64 / chunks as f64,
                d * CHUNK * stress::BATCH as u64,
                t0.elapsed().as_secs_f64()
            );
        }
    });
    let secs = t0.elapsed().as_secs_f64();
    let checked = batches * stress::BATCH as u64;
    let failures = failures.into_inner().unwrap();
    println!(
        "{name}: {checked} cases in {secs:.1} s ({:.2} M cases/s, {} threads): {} failures",
        checked as f64 / secs / 1e6,
        rayon::current_num_threads(),
        failures.len()
    );
    for f in failures.iter().take(10) {
        println!("  {f}");
    }
    failures.is_empty()
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let arg = |flag: &str| {
        args.iter()
            .position(|a| a == flag)
            .and_then(|i| args.get(i + 1))
            .cloned()
    };
    let cases = arg("--cases")
        .map(|s| s.replace('_', "").parse::<f64>().expect("--cases N") as u64)
        .unwrap_or(stress::cases(100_000_000));
    let seed = arg("--seed")
        .map(|s| s.parse().expect("--seed S"))
        .unwrap_or(1);
    let family = arg("--family").unwrap_or_else(|| "all".into());
    let want = |f: &str| family == "all" || family == f;
    let t0 = Instant::now();
    let mut ok = true;
    if want("brdf") {
        stress::tables(); // built once, before the workers start
        ok &= run_family(
            "brdf",
            1,
            cases,
            seed,
            stress::brdf_batch(),
            stress::check_brdf_batch,
        );
    }
    if want("frame") {
        ok &= run_family(
            "frame",
            2,
            cases,
            seed,
            stress::frame_batch(),
            stress::check_frame_batch,
        );
    }
    if want("triangle") {
        ok &= run_family(
            "triangle",
            3,
            cases,
            seed,
            stress::triangle_batch(),
            stress::check_triangle_batch,
        );
    }
    println!("total {:.1} s", t0.elapsed().as_secs_f64());
    std::process::exit(if ok { 0 } else { 1 });
}
