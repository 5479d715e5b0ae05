//! Helpers shared by the benches that are plain binaries (`harness = false`).
#![allow(dead_code)]

pub mod chart;

use lustre::film::Image;

/// The value after `--name` on the command line, or `default`.
pub fn arg(name: &str, default: u32) -> u32 {
    let args: Vec<String> = std::env::args().collect();
    args.iter()
        .position(|a| a == name)
        .and_then(|i| args.get(i + 1))
        .and_then(|v| v.parse().ok())
        .unwrap_or(default)
}

/// Root-mean-square difference over all pixels and channels.
pub fn rmse(a: &Image, b: &Image) -> f64 {
    let s: f64 = a
        .pixels
        .iter()
        .zip(&b.pixels)
        .map(|(p, q)| (*p - *q).length_squared() as f64)
        .sum();
    (s / (3 * a.pixels.len()) as f64).sqrt()
}
