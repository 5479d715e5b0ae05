//! How far a Gaussian surface's table is from the ensemble theory, as the renderer sees it: a
//! conductor Gaussian surface (σ 0.3 µm, T 3 µm, patch 48 µm by default) tabulated exactly as
//! the `kirchhoff` material does (`lustre::brdf::kirchhoff::tabulate`, the table `lustre brdf`
//! evaluates), against the rough limit of Beckmann's ensemble series, D(h) / (4 cos θi cos θo)
//! with slope parameter m = 2σ/T, at 3000 direction pairs near the mirror direction (θi ≤ 60°,
//! h drawn from D(h) cos θh, θo ≤ 70°, so masking is negligible).
//!
//! Reported per configuration: the power-weighted relative error Σ|f − f_ref| / Σ f_ref and the
//! median of |f / f_ref − 1| of the eval (luminance), the signed bias Σ(f − f_ref) / Σ f_ref, the
//! same error for T(wi, s) alone (the lobe of the incident direction, without the minimum over
//! the two directions that eval takes), the error of each channel against the full series at its
//! wavelength, and the tabulation time.
//!
//!     cargo bench --bench gaussian_error                   # the sweep (about 10 minutes)
//!     cargo bench --bench gaussian_error -- --one --realizations 8 --lobe 64 --method geometric
//!     cargo bench --bench gaussian_error -- --theory       # rough limit vs full series, by g
//!     cargo bench --bench gaussian_error -- --scatter      # the facets alone, by rings
//!     cargo bench --bench gaussian_error -- --slopes       # realizations' slope variance
//!     cargo bench --bench gaussian_error -- --one --diag   # bias by band, ring powers, nodes
//!
//! Options for `--one`: `--realizations R` (4), `--lobe L` (48), `--theta N` (12), `--phi N`
//! (24), `--samples S` (2), `--size µm` (48), `--method auto|geometric|fft` (auto), `--seed`.

use glam::{DVec3, Vec3};
use lustre::brdf::kirchhoff::{tabulate, Method, Settings, DEFAULT_INCIDENT, DEFAULT_LOBE};
use lustre::kirchhoff::fresnel::Fresnel;
use lustre::kirchhoff::incident::{IncidentGrid, Symmetry};
use lustre::kirchhoff::table::Table;
use lustre::kirchhoff::tabulate::Layout;
use lustre::microsurface::gaussian::Gaussian;
use lustre::microsurface::{default_resolution, Grid, HeightField, Microsurface};
use std::f64::consts::PI;
use std::time::Instant;

const SIGMA: f64 = 0.3;
const CORRELATION: f64 = 3.0;
const WAVELENGTHS: [f64; 3] = [0.65, 0.55, 0.45];

/// One table configuration.
#[derive(Clone, Debug)]
struct Config {
    realizations: u64,
    lobe: usize,
    theta: usize,
    phi: usize,
    samples: usize,
    size: f64,
    method: Method,
    seed: u64,
}

impl Default for Config {
    fn default() -> Self {
        Config {
            realizations: 4,
            lobe: DEFAULT_LOBE,
            theta: DEFAULT_INCIDENT[0],
            phi: DEFAULT_INCIDENT[1],
            samples: 2,
            size: 48.0,
            method: Method::Auto,
            seed: 1,
        }
    }
}

/// The measured errors of one configuration.
struct Errors {
    eval: f64,
    median: f64,
    bias: f64,
    incident_only: f64,
    series: [f64; 3],
    seconds: f64,
    parts: String,
}

fn beckmann_d(h: DVec3, m: f64) -> f64 {
    let c2 = h.z * h.z;
    let t2 = (1.0 - c2) / c2;
    (-t2 / (m * m)).exp() / (PI * m * m * c2 * c2)
}

/// The rough limit: the Beckmann microfacet lobe D(h) / (4 cos θi cos θo).
fn rough_limit(wi: DVec3, wo: DVec3) -> f64 {
    let m = 2.0 * SIGMA / CORRELATION;
    beckmann_d((wi + wo).normalize(), m) / (4.0 * wi.z * wo.z)
}

/// Beckmann's full ensemble series (no coherent term) as a BRDF at wavelength `lambda`:
/// f = ⟨|ρ|²⟩ A cos θi / (λ² cos θo), ⟨|ρ|²⟩ = e^{−g} π T² F3² / A Σ g^m / (m! m)
/// exp(−|v_xy|² T² / 4m).
fn full_series(wi: DVec3, wo: DVec3, lambda: f64) -> f64 {
    let k = 2.0 * PI / lambda;
    let t = CORRELATION;
    let (c1, c2) = (wi.z, wo.z);
    let vz = k * (c1 + c2);
    let vxy2 = k * k * ((wi.x + wo.x).powi(2) + (wi.y + wo.y).powi(2));
    let g = (vz * SIGMA).powi(2);
    let f3 = (1.0 + wi.dot(wo)) / (c1 * (c1 + c2));
    let terms = (g + 8.0 * g.sqrt() + 20.0) as usize;
    let mut sum = 0.0;
    let mut lf = 0.0;
    for m in 1..=terms {
        let mf = m as f64;
        lf += mf.ln();
        sum += (mf * g.ln() - lf - mf.ln() - vxy2 * t * t / (4.0 * mf) - g).exp();
    }
    PI * t * t * f3 * f3 * sum * c1 / (lambda * lambda * c2)
}

/// 3000 direction pairs near the mirror direction (`brdf::check::beckmann_mirror_pairs`).
fn pairs() -> Vec<(DVec3, DVec3)> {
    lustre::brdf::check::beckmann_mirror_pairs(2.0 * SIGMA / CORRELATION, 3000)
}

fn surfaces(c: &Config) -> Vec<HeightField> {
    let g = Gaussian::new(SIGMA, CORRELATION, c.seed);
    let grid = Grid {
        n: default_resolution(c.size, 0.45),
        size: c.size,
    };
    (0..c.realizations)
        .map(|r| g.realization(grid, r).expect("a valid Gaussian grid"))
        .collect()
}

fn settings(c: &Config) -> Settings {
    Settings {
        fresnel: Fresnel::Conductor,
        wavelengths: WAVELENGTHS.to_vec(),
        weights: vec![[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]],
        layout: Layout {
            incident: IncidentGrid::new(c.theta, c.phi, Symmetry::BOTH),
            lobe: c.lobe,
            samples: c.samples,
        },
        method: c.method,
        random: true,
    }
}

/// Which method each wavelength used, over the realizations (e.g. "fft 2/4, geo 2/4").
fn parts(hs: &[HeightField], c: &Config) -> String {
    WAVELENGTHS
        .iter()
        .map(|&l| {
            let fft = hs
                .iter()
                .filter(|h| match c.method {
                    Method::Auto => {
                        !lustre::brdf::kirchhoff::rough_enough(&hs[0], l)
                            && lustre::brdf::kirchhoff::auto_method(h, l) == Method::Fft
                    }
                    Method::Fft => lustre::brdf::kirchhoff::auto_method(h, l) == Method::Fft,
                    _ => false,
                })
                .count();
            format!("{fft}/{}", hs.len())
        })
        .collect::<Vec<_>>()
        .join(" ")
}

fn lum(v: Vec3) -> f64 {
    ((v.x + v.y + v.z) / 3.0) as f64
}

fn measure(c: &Config) -> Errors {
    let hs = surfaces(c);
    let t0 = Instant::now();
    let table: Table = tabulate(&hs, &settings(c));
    let seconds = t0.elapsed().as_secs_f64();
    let (mut abs, mut signed, mut sum, mut inc) = (0.0, 0.0, 0.0, 0.0);
    let mut rel = Vec::new();
    let (mut ser_abs, mut ser_sum) = ([0.0; 3], [0.0; 3]);
    for (wi, wo) in pairs() {
        let want = rough_limit(wi, wo);
        let (a, b) = (wi.as_vec3(), wo.as_vec3());
        let f = table.eval(a, b);
        let got = lum(f);
        abs += (got - want).abs();
        signed += got - want;
        sum += want;
        rel.push((got / want - 1.0).abs());
        let s = (a.x + b.x, a.y + b.y);
        inc += (lum(table.lobe(a, s)) - want).abs();
        for (ch, &l) in WAVELENGTHS.iter().enumerate() {
            let w = full_series(wi, wo, l);
            ser_abs[ch] += (f[ch] as f64 - w).abs();
            ser_sum[ch] += w;
        }
    }
    if std::env::args().any(|a| a == "--diag") {
        diagnose(&table);
    }
    rel.sort_by(f64::total_cmp);
    Errors {
        eval: abs / sum,
        median: rel[rel.len() / 2],
        bias: signed / sum,
        incident_only: inc / sum,
        series: [0, 1, 2].map(|ch| ser_abs[ch] / ser_sum[ch]),
        seconds,
        parts: parts(&hs, c),
    }
}

/// Bias by θi band and by tilt band (tan θh / m), and the stored albedo of the φ = 0 nodes.
fn diagnose(table: &Table) {
    let m = 2.0 * SIGMA / CORRELATION;
    let mut by = [(0.0, 0.0); 12];
    for (wi, wo) in pairs() {
        let want = rough_limit(wi, wo);
        let got = lum(table.eval(wi.as_vec3(), wo.as_vec3()));
        let h = (wi + wo).normalize();
        let tilt = ((1.0 - h.z * h.z).sqrt() / h.z / m).min(2.99);
        let ti = (wi.z.acos().to_degrees() / 20.0).min(2.99);
        let b = ti as usize * 3 + tilt as usize;
        by[b].0 += got - want;
        by[b].1 += want;
    }
    for (b, (d, w)) in by.iter().enumerate().take(9) {
        println!(
            "θi {}–{}°, tan θh/m {}–{}: bias {:+.1}%",
            b / 3 * 20,
            b / 3 * 20 + 20,
            b % 3,
            b % 3 + 1,
            100.0 * d / w
        );
    }
    let grid = table.incident;
    for t in 0..grid.n_theta {
        let a = table.slice_albedo(t * grid.phi_nodes());
        println!("node θ {t}: albedo {:.4}", lum(a));
    }
    println!("clamped nodes: {}", table.clamped);
    let x: Vec<String> = table.axes[0]
        .nodes()
        .iter()
        .map(|v| format!("{v:.3}"))
        .collect();
    println!("s_x nodes: {}", x.join(" "));
    // Ring powers of the table at normal incidence, integrated over s (power per unit s-area).
    let mut ring = [0.0; 6];
    let mut ring_wi = [0.0; 6];
    let k = 800;
    for j in 0..k {
        for i in 0..k {
            let (x, y) = (
                -1.0 + 2.0 * (i as f64 + 0.5) / k as f64,
                -1.0 + 2.0 * (j as f64 + 0.5) / k as f64,
            );
            let r2 = x * x + y * y;
            if r2 >= 1.0 {
                continue;
            }
            let wo = DVec3::new(x, y, (1.0 - r2).sqrt());
            let h = (wo + DVec3::Z).normalize();
            let r = (1.0 - h.z * h.z).sqrt() / h.z / m;
            let b = (r * 2.0) as usize;
            if b < 6 {
                ring[b] += lum(table.eval(Vec3::Z, wo.as_vec3())) * (2.0 / k as f64).powi(2);
                let s = (wo.x as f32, wo.y as f32);
                ring_wi[b] += lum(table.lobe(Vec3::Z, s)) * (2.0 / k as f64).powi(2);
            }
        }
    }
    for (b, got) in ring.iter().enumerate() {
        let (r1, r2) = (b as f64 * 0.5, b as f64 * 0.5 + 0.5);
        let want = (-r1 * r1).exp() - (-r2 * r2).exp();
        println!(
            "table at θi 0, tan θh/m {r1:.1}–{r2:.1}: {got:.5} vs {want:.5} ({:+.2}%), T(wi) alone {:+.2}%",
            100.0 * (got / want - 1.0),
            100.0 * (ring_wi[b] / want - 1.0)
        );
    }
}

fn method_name(m: Method) -> &'static str {
    match m {
        Method::Auto => "auto",
        Method::Fft => "fft",
        Method::Geometric => "geometric",
        Method::Quadrature => "quadrature",
    }
}

fn header() {
    println!(
        "| realizations | incident | lobe | samples | size µm | method | series parts (R G B) | eval error | median | bias | T(wi) alone | vs full series R G B | tabulate s |"
    );
    println!(
        "| ---: | --- | ---: | ---: | ---: | --- | --- | ---: | ---: | ---: | ---: | --- | ---: |"
    );
}

fn row(c: &Config) {
    let e = measure(c);
    println!(
        "| {} | {}×{} | {} | {} | {} | {} | {} | {:.1}% | {:.1}% | {:+.1}% | {:.1}% | {:.1} {:.1} {:.1}% | {:.1} |",
        c.realizations,
        c.theta,
        c.phi,
        c.lobe,
        c.samples,
        c.size,
        method_name(c.method),
        e.parts,
        100.0 * e.eval,
        100.0 * e.median,
        100.0 * e.bias,
        100.0 * e.incident_only,
        100.0 * e.series[0],
        100.0 * e.series[1],
        100.0 * e.series[2],
        e.seconds
    );
}

/// The value after `--name`, parsed, or `default`.
fn opt<T: std::str::FromStr>(name: &str, default: T) -> T {
    let args: Vec<String> = std::env::args().collect();
    args.iter()
        .position(|a| a == name)
        .and_then(|i| args.get(i + 1))
        .and_then(|v| v.parse().ok())
        .unwrap_or(default)
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let base = Config::default();
    if args.iter().any(|a| a == "--slopes") {
        let c = Config {
            realizations: opt("--realizations", 16),
            size: opt("--size", base.size),
            seed: opt("--seed", base.seed),
            ..base.clone()
        };
        let (mut h2, mut s2, mut n) = (0.0, 0.0, 0.0);
        for hf in surfaces(&c) {
            let k = hf.n as isize;
            for j in 0..k {
                for i in 0..k {
                    let (a, b) = hf.slopes(i, j);
                    s2 += a * a + b * b;
                    h2 += hf.get(i, j).powi(2);
                    n += 1.0;
                }
            }
        }
        let m = 2.0 * SIGMA / CORRELATION;
        println!(
            "height variance / σ² = {:.4}, slope variance per axis / (m²/2) = {:.4}",
            h2 / n / (SIGMA * SIGMA),
            s2 / (2.0 * n) / (m * m / 2.0)
        );
        return;
    }
    if args.iter().any(|a| a == "--theory") {
        // The rough limit against the full series over the same pairs, by g = (2kσ)² (λ chosen
        // for each g), and by θi band.
        println!("| g = (2kσ)² | λ µm | all pairs | θi 0–30° | θi 30–60° |");
        println!("| ---: | ---: | ---: | ---: | ---: |");
        for g in [3.0f64, 5.0, 10.0, 20.0, 30.0, 50.0, 100.0] {
            let lambda = 4.0 * PI * SIGMA / g.sqrt();
            let mut acc = [(0.0, 0.0); 3];
            for (wi, wo) in pairs() {
                let (r, f) = (rough_limit(wi, wo), full_series(wi, wo, lambda));
                let b = if wi.z > 30f64.to_radians().cos() {
                    1
                } else {
                    2
                };
                for i in [0, b] {
                    acc[i].0 += (r - f).abs();
                    acc[i].1 += f;
                }
            }
            let e = acc.map(|(d, w)| 100.0 * d / w);
            println!(
                "| {g} | {lambda:.3} | {:.1}% | {:.1}% | {:.1}% |",
                e[0], e[1], e[2]
            );
        }
        return;
    }
    if args.iter().any(|a| a == "--scatter") {
        // The geometric scatterer alone at normal incidence: power by rings of tan θh / m
        // against the Beckmann slope distribution, exp(−r1²) − exp(−r2²).
        let c = Config {
            realizations: opt("--realizations", 16),
            seed: opt("--seed", base.seed),
            ..base.clone()
        };
        let m = 2.0 * SIGMA / CORRELATION;
        let mut ring = [0.0; 6];
        let hs = surfaces(&c);
        for hf in &hs {
            let f = lustre::kirchhoff::geometric::Facets::new(hf);
            f.scatter(DVec3::Z, &lustre::kirchhoff::fresnel::Unit, |wo, p| {
                let h = (wo + DVec3::Z).normalize();
                let r = (1.0 - h.z * h.z).sqrt() / h.z / m;
                let b = (r * 2.0) as usize;
                if b < 6 {
                    ring[b] += p / hs.len() as f64;
                }
            });
        }
        for (b, got) in ring.iter().enumerate() {
            let (r1, r2) = (b as f64 * 0.5, b as f64 * 0.5 + 0.5);
            let want = (-r1 * r1).exp() - (-r2 * r2).exp();
            println!(
                "tan θh/m {r1:.1}–{r2:.1}: {got:.5} vs {want:.5} ({:+.2}%)",
                100.0 * (got / want - 1.0)
            );
        }
        return;
    }
    if args.iter().any(|a| a == "--one") {
        let c = Config {
            realizations: opt("--realizations", base.realizations),
            lobe: opt("--lobe", base.lobe),
            theta: opt("--theta", base.theta),
            phi: opt("--phi", base.phi),
            samples: opt("--samples", base.samples),
            size: opt("--size", base.size),
            method: match opt("--method", "auto".to_string()).as_str() {
                "geometric" => Method::Geometric,
                "fft" => Method::Fft,
                _ => Method::Auto,
            },
            seed: opt("--seed", base.seed),
        };
        header();
        row(&c);
        return;
    }
    header();
    // The session-6 choice (series where it converges, per realization) is `fft` here.
    let wave = Config {
        method: Method::Fft,
        ..base.clone()
    };
    let mut rows = vec![wave];
    for r in [1, 4, 16, 32, 64] {
        rows.push(Config {
            realizations: r,
            ..base.clone()
        });
    }
    let r32 = Config {
        realizations: 32,
        ..base.clone()
    };
    for lobe in [32, 64, 96] {
        rows.push(Config {
            lobe,
            ..r32.clone()
        });
    }
    for (theta, phi) in [(8, 16), (24, 48)] {
        rows.push(Config {
            theta,
            phi,
            ..r32.clone()
        });
    }
    for samples in [1, 4] {
        rows.push(Config {
            samples,
            ..r32.clone()
        });
    }
    for (size, realizations) in [(96.0, 8), (24.0, 128)] {
        rows.push(Config {
            size,
            realizations,
            ..r32.clone()
        });
    }
    for c in &rows {
        row(c);
    }
}
