//! Tabulation time and error of a `microgeometry` yarn tile against paths per direction: the red
//! yarn of `scenes/three_levels.lua` (a `fibres{}` tile of 2 × 4 Kirchhoff fibres over a dyed
//! floor, 128 incident directions, 32 lobe nodes, `max_depth` 8) at 1024 … 8192 paths (the
//! shipped 8192) against a reference with 16× the shipped paths. Error = Σ |P − P_ref| / Σ P_ref
//! over 24 × 24 bins of the projected outgoing disk for 40 incident directions (θ ≤ 80°), each
//! bin's power integrated from the table's own lookups: the share of the reflected power put in
//! the wrong place.
//!
//!     cargo bench --bench tile_error     # run from the repository root (plugins/ is found there)

use lustre::brdf::Brdf;
use lustre::load::{load, LoadOptions};
use lustre::math::{Vec2, Vec3};
use std::time::Instant;

const BINS: usize = 24;

fn scene(samples: usize) -> String {
    format!(
        r#"local yt = require("yarn_tile")
local dye = {{0.32, 0.025, 0.04}}
local fibre = {{ type = "kirchhoff", ior = 1.55, realizations = 4, diffuse = dye,
  incident = {{8, 16}}, lobe = 32,
  microsurface = {{ type = "gaussian", sigma = 0.4, correlation = {{8, 2}}, size = 64,
                   resolution = 128, check_spacing = false }} }}
return {{ materials = {{ yarn = {{ type = "microgeometry", incident = {{8, 16}}, lobe = 32,
    samples = {samples}, max_depth = 8,
    tile = yt.fibres {{ fibres = 4, layers = 2, material = fibre,
                        floor = {{ type = "lambert", reflectance = dye }} }} }} }},
  shapes = {{ {{ type = "sphere", material = "yarn" }} }} }}"#
    )
}

/// The yarn material at `samples` paths per direction and the seconds its tile took.
fn yarn(samples: usize) -> (lustre::brdf::BrdfRef, f64) {
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("yarn.lua");
    std::fs::write(&p, scene(samples)).unwrap();
    let t0 = Instant::now();
    let l = load(&p, &LoadOptions::default()).unwrap_or_else(|e| panic!("{e:#}"));
    let secs = l
        .tiles
        .first()
        .map(|t| t.seconds)
        .unwrap_or_else(|| t0.elapsed().as_secs_f64());
    (l.scene.materials[0].clone(), secs)
}

/// Power per outgoing bin for each incident direction: ∫ f cos dω over each bin of the
/// projected disk, by the midpoint rule on 6 × 6 points per bin (the lookups themselves, no
/// sampling noise).
fn bins(b: &dyn Brdf, dirs: &[Vec3]) -> Vec<f64> {
    let q = 6;
    let n = BINS * q;
    let da = (2.0 / n as f64).powi(2);
    let mut out = vec![0.0; dirs.len() * BINS * BINS];
    for (k, &wi) in dirs.iter().enumerate() {
        for i in 0..n {
            for j in 0..n {
                let x = (i as f32 + 0.5) / n as f32 * 2.0 - 1.0;
                let y = (j as f32 + 0.5) / n as f32 * 2.0 - 1.0;
                let r2 = x * x + y * y;
                if r2 >= 1.0 {
                    continue;
                }
                let wo = Vec3::new(x, y, (1.0 - r2).sqrt());
                let f = b.eval(wi, wo, Vec2::ZERO);
                let f = (f.x + f.y + f.z) as f64 / 3.0;
                out[k * BINS * BINS + (j / q) * BINS + i / q] += f * da;
            }
        }
    }
    out
}

fn main() {
    let mut rng = lustre::brdf::check::Pcg32::new(41, 7);
    let dirs: Vec<Vec3> = std::iter::from_fn(|| Some(rng.hemisphere()))
        .filter(|w| w.z > 80f32.to_radians().cos())
        .take(40)
        .collect();
    let shipped = 8192;
    let (reference, ref_secs) = yarn(16 * shipped);
    let truth = bins(&*reference, &dirs);
    let total: f64 = truth.iter().sum();
    println!(
        "reference: {} paths per direction, {ref_secs:.1} s",
        16 * shipped
    );
    println!("| paths per direction | tabulation (s) | error against 16× the shipped paths |");
    println!("|---|---|---|");
    for samples in [1024, 2048, 4096, 8192, 32768] {
        let (b, secs) = yarn(samples);
        let p = bins(&*b, &dirs);
        let err: f64 = p
            .iter()
            .zip(&truth)
            .map(|(a, b)| (a - b).abs())
            .sum::<f64>()
            / total;
        println!("| {samples} | {secs:.2} | {err:.4} |");
    }
}
