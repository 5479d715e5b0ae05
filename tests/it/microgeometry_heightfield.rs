//! A random height-field tile of mirror facets, traced by the tile tracer, against the Smith
//! microfacet model it is the ground truth for: its slopes are Gaussian, so its normals follow
//! the Beckmann distribution of roughness α = √⟨s_x² + s_y²⟩ (measured on the facets). Paths cut
//! after one bounce must give Smith's single-scattering lobe (height-correlated G2); paths of
//! any length must reflect everything, gaining the energy that single scattering misses at high
//! roughness.

use crate::common;
use common::write;
use lustre::brdf::check::{direction, Pcg32};
use lustre::integrator::Counters;
use lustre::load::{load, LoadOptions};
use lustre::math::sampler::Sampler;
use lustre::math::{Vec2, Vec3};
use lustre::micro::tile::Tile;
use lustre::micro::walk::{path, Exit};
use std::f64::consts::PI;

/// Grid cells per side of the height field.
const N: usize = 200;

/// A periodic Gaussian height field on [0, 1]² (a sum of 1200 cosines of integer wave numbers
/// with random phases, |k| ≤ 20 cycles per period, so one period holds some 400 independent
/// bumps) scaled to slope variance `alpha²/2` per axis,
/// written as an OBJ of 2 N² mirror facets; returns the α measured on the facets.
fn height_field(dir: &std::path::Path, alpha: f64, seed: u64) -> (std::path::PathBuf, f64) {
    let mut rng = Pcg32::new(seed, 5);
    let mut waves = Vec::new();
    while waves.len() < 1200 {
        let (m, n) = (
            (rng.next_f32() * 41.0) as i32 - 20,
            (rng.next_f32() * 41.0) as i32 - 20,
        );
        let k2 = (m * m + n * n) as f64;
        if k2 == 0.0 || k2 > 400.0 {
            continue;
        }
        waves.push((m as f64, n as f64, rng.next_f32() as f64 * 2.0 * PI));
    }
    // Slope variance per axis of unit amplitudes: Σ (2π m)² / 2.
    let var: f64 = waves.iter().map(|w| (2.0 * PI * w.0).powi(2) / 2.0).sum();
    let a = (alpha * alpha / 2.0 / var).sqrt();
    let h = |i: usize, j: usize| -> f64 {
        let (x, y) = ((i % N) as f64 / N as f64, (j % N) as f64 / N as f64);
        waves
            .iter()
            .map(|&(m, n, p)| a * (2.0 * PI * (m * x + n * y) + p).cos())
            .sum()
    };
    let mut obj = String::new();
    let mut z = vec![0.0; (N + 1) * (N + 1)];
    for j in 0..=N {
        for i in 0..=N {
            z[j * (N + 1) + i] = h(i, j);
            obj += &format!(
                "v {} {} {}\n",
                i as f64 / N as f64,
                j as f64 / N as f64,
                z[j * (N + 1) + i]
            );
        }
    }
    let (mut s2, mut cells) = (0.0, 0);
    let d = 1.0 / N as f64;
    for j in 0..N {
        for i in 0..N {
            let v = |a: usize, b: usize| b * (N + 1) + a + 1;
            let (p00, p10, p11, p01) = (v(i, j), v(i + 1, j), v(i + 1, j + 1), v(i, j + 1));
            obj += &format!("f {p00} {p10} {p11}\nf {p00} {p11} {p01}\n");
            let zz = |a: usize, b: usize| z[b * (N + 1) + a];
            // The two facets' slopes (each half of the cell).
            let (sx1, sy1) = (
                (zz(i + 1, j) - zz(i, j)) / d,
                (zz(i + 1, j + 1) - zz(i + 1, j)) / d,
            );
            let (sx2, sy2) = (
                (zz(i + 1, j + 1) - zz(i, j + 1)) / d,
                (zz(i, j + 1) - zz(i, j)) / d,
            );
            s2 += sx1 * sx1 + sy1 * sy1 + sx2 * sx2 + sy2 * sy2;
            cells += 2;
        }
    }
    let p = write(dir, &format!("hf{seed}.obj"), &obj);
    (p, (s2 / cells as f64).sqrt())
}

/// The tile of mirror facets over `obj`.
fn tile(dir: &std::path::Path, obj: &std::path::Path) -> Tile {
    let text = format!(
        "return {{ materials = {{ m = {{ type = \"mirror\" }} }}, shapes = {{ {{ type = \"mesh\", file = {:?}, material = \"m\" }} }} }}",
        obj.file_name().unwrap().to_string_lossy()
    );
    let p = write(dir, "hf.lua", &text);
    let l = load(&p, &LoadOptions::default()).unwrap_or_else(|e| panic!("{e:#}"));
    Tile::new(l.scene, Vec2::ONE).unwrap()
}

/// Smith's Λ for Beckmann roughness `alpha` at cos θ = `c`.
fn lambda(alpha: f64, c: f64) -> f64 {
    let t = (1.0 - c * c).max(0.0).sqrt() / c;
    if t < 1e-9 {
        return 0.0;
    }
    let a = 1.0 / (alpha * t);
    (erf(a) - 1.0) / 2.0 + (-a * a).exp() / (2.0 * a * PI.sqrt())
}

/// erf by Abramowitz–Stegun 7.1.26 (|error| < 1.5e-7).
fn erf(x: f64) -> f64 {
    let s = x.signum();
    let x = x.abs();
    let t = 1.0 / (1.0 + 0.3275911 * x);
    let y = 1.0
        - (((((1.061405429 * t - 1.453152027) * t) + 1.421413741) * t - 0.284496736) * t
            + 0.254829592)
            * t
            * (-x * x).exp();
    s * y
}

/// Smith single scattering of a Beckmann mirror: the share of light from `wi` leaving with
/// cos θo in each of `bands` equal bands of θo over [0°, 90°), by the midpoint rule.
fn smith_bands(alpha: f64, wi: Vec3, bands: usize) -> Vec<f64> {
    let wi = wi.as_dvec3();
    let mut out = vec![0.0; bands];
    let (nt, np) = (600, 600);
    for a in 0..nt {
        let th = (a as f64 + 0.5) / nt as f64 * PI / 2.0;
        for b in 0..np {
            let ph = (b as f64 + 0.5) / np as f64 * 2.0 * PI;
            let wo = glam::DVec3::new(th.sin() * ph.cos(), th.sin() * ph.sin(), th.cos());
            let h = (wi + wo).normalize();
            let c2 = h.z * h.z;
            let d = (-(1.0 - c2) / c2 / (alpha * alpha)).exp() / (PI * alpha * alpha * c2 * c2);
            let g = 1.0 / (1.0 + lambda(alpha, wi.z) + lambda(alpha, wo.z));
            // f cos θo dω = D G / (4 cos θi) · sin θ dθ dφ.
            let dw = th.sin() * (PI / 2.0 / nt as f64) * (2.0 * PI / np as f64);
            out[(th / (PI / 2.0) * bands as f64) as usize] += d * g / (4.0 * wi.z) * dw;
        }
    }
    out
}

/// The share of light from `wi` leaving the tile in each θo band, after at most `depth` bounces.
fn traced_bands(tile: &Tile, wi: Vec3, depth: u32, n: u32, bands: usize) -> Vec<f64> {
    let mut out = vec![0.0; bands];
    let mut counters = Counters::default();
    for i in 0..n {
        let mut s = Sampler::new(3, 0, 0, i);
        if let Exit::Out { dir, power } = path(tile, wi, depth, &mut s, &mut counters) {
            assert!(dir.z > 0.0, "light left below a closed height field");
            let th = dir.z.clamp(0.0, 1.0).acos() as f64;
            out[((th / (PI / 2.0) * bands as f64) as usize).min(bands - 1)] +=
                power.x as f64 / n as f64;
        }
    }
    out
}

#[test]
fn one_bounce_off_a_gaussian_height_field_is_smiths_single_scattering() {
    common::private_cache();
    let dir = tempfile::tempdir().unwrap();
    let (obj, alpha) = height_field(dir.path(), 0.35, 1);
    assert!((alpha - 0.35).abs() < 0.03, "facet roughness {alpha}");
    let t = tile(dir.path(), &obj);
    let bands = 9;
    for th in [0.0, 30.0, 60.0] {
        let wi = direction(th, 25.0);
        let smith = smith_bands(alpha, wi, bands);
        let traced = traced_bands(&t, wi, 1, 60_000, bands);
        let (es, et): (f64, f64) = (smith.iter().sum(), traced.iter().sum());
        assert!(
            (es - et).abs() < 0.01,
            "θi = {th}°: single scattering {et:.4} against Smith's {es:.4}"
        );
        for (b, (s, x)) in smith.iter().zip(&traced).enumerate() {
            assert!(
                (s - x).abs() < 0.01 + 0.06 * s,
                "θi = {th}°, θo band {b}: traced {x:.4}, Smith {s:.4}\n  traced {traced:.3?}\n  Smith  {smith:.3?}"
            );
        }
    }
}

#[test]
fn a_rough_height_field_gains_the_energy_single_scattering_misses() {
    common::private_cache();
    let dir = tempfile::tempdir().unwrap();
    let (obj, alpha) = height_field(dir.path(), 0.9, 2);
    let t = tile(dir.path(), &obj);
    for th in [0.0, 45.0, 70.0] {
        let wi = direction(th, 60.0);
        let single: f64 = traced_bands(&t, wi, 1, 40_000, 1)[0];
        let smith: f64 = smith_bands(alpha, wi, 1)[0];
        let all: f64 = traced_bands(&t, wi, 64, 40_000, 1)[0];
        eprintln!(
            "θi = {th}°, α = {alpha:.3}: Smith {smith:.4}, one bounce {single:.4}, all {all:.4}"
        );
        // At α ≈ 0.9 and 70° the field's single scattering is 2.5% above Smith's (whose
        // masking ignores the correlation of heights along a ray).
        assert!(
            (single - smith).abs() < 0.03,
            "θi = {th}°: single scattering {single:.4}, Smith {smith:.4} (α = {alpha:.3})"
        );
        assert!(
            smith < 0.95 && all > 0.995,
            "θi = {th}°: Smith keeps {smith:.4}, all bounces {all:.4}: the mirror field should give back everything"
        );
    }
}
