//! Kirchhoff tabulation: time against cells and height-field resolution for each method, and the
//! error of each against the quadrature reference (eq. 5 summed directly, per-point Fresnel).
//!
//!     cargo bench --bench tabulation [-- --quick]
//!
//! Error = √(Σ cos θo (f − f_ref)²) / √(Σ cos θo f_ref²) over 20 000 fixed random direction
//! pairs, f_ref the quadrature table with the same layout and height field.

use lustre::brdf::kirchhoff::{tabulate, Method, Settings};
use lustre::kirchhoff::fresnel::Fresnel;
use lustre::kirchhoff::incident::{IncidentGrid, Symmetry};
use lustre::kirchhoff::table::Table;
use lustre::kirchhoff::tabulate::Layout;
use lustre::microsurface::HeightField;
use num_complex::Complex64;
use std::f64::consts::PI;
use std::time::Instant;

/// A table shape: incident {θ, φ} nodes and lobe nodes per axis.
#[derive(Clone, Copy)]
struct Cells {
    n_theta: usize,
    n_phi: usize,
    lobe: usize,
}

impl Cells {
    fn count(&self) -> usize {
        self.n_theta * self.n_phi
    }
}

fn settings(cells: Cells, method: Method, fresnel: Fresnel) -> Settings {
    Settings {
        fresnel,
        wavelengths: vec![0.5],
        weights: vec![[1.0; 3]],
        layout: Layout {
            incident: IncidentGrid::new(cells.n_theta, cells.n_phi, Symmetry::NONE),
            lobe: cells.lobe,
            samples: 1,
        },
        method,
        random: false,
    }
}

fn pairs() -> Vec<(glam::Vec3, glam::Vec3)> {
    let mut rng = lustre::brdf::check::Pcg32::new(17, 3);
    (0..20_000)
        .map(|_| (rng.hemisphere(), rng.hemisphere()))
        .collect()
}

fn error(t: &Table, r: &Table) -> f64 {
    let (mut num, mut den) = (0.0, 0.0);
    for (wi, wo) in pairs() {
        let (a, b) = (t.eval(wi, wo).x as f64, r.eval(wi, wo).x as f64);
        num += wo.z as f64 * (a - b) * (a - b);
        den += wo.z as f64 * b * b;
    }
    (num / den).sqrt()
}

/// Mean relative difference of the directional albedos (the energy each incident node reflects).
fn albedo_error(t: &Table, r: &Table) -> f64 {
    let n = t.incident.count();
    (0..n)
        .map(|i| {
            let (a, b) = (t.slice_albedo(i).x as f64, r.slice_albedo(i).x as f64);
            (a - b).abs() / b.max(1e-9)
        })
        .sum::<f64>()
        / n as f64
}

fn main() {
    let quick = std::env::args().any(|a| a == "--quick");
    let size = 8.0;
    // A smooth "random" surface (sum of lattice sinusoids, rms ≈ 0.03 µm: g ≈ 0.5 at normal
    // incidence) and a rough one (rms ≈ 0.6 µm, slopes ≈ 0.5: the geometric regime).
    let waves = [
        (1, 0, 0.03, 0.3),
        (0, 2, 0.025, 1.1),
        (3, 1, 0.02, 2.0),
        (-2, 3, 0.015, 0.7),
    ];
    let smooth = |n: usize| {
        HeightField::from_fn(n, size, |x, y| {
            waves
                .iter()
                .map(|&(m, k, a, ph)| {
                    a * (2.0 * PI * (m as f64 * x + k as f64 * y) / size + ph).cos()
                })
                .sum()
        })
    };
    // Long, tall waves: heights ≈ 0.4 µm (g ≫ 1), slopes ≈ 0.2, curvature radii ≈ 6 µm ≫ λ, so
    // both Kirchhoff and its geometric limit apply. (The quadrature must resolve the phase
    // 2k·slope·spacing ≪ 1: it needs ≥ 128 samples here.)
    let rough_waves = [(1, 0, 0.25, 0.3), (0, 1, 0.2, 1.1), (1, 1, 0.15, 2.0)];
    let rough = |n: usize| {
        HeightField::from_fn(n, size, |x, y| {
            rough_waves
                .iter()
                .map(|&(m, k, a, ph)| {
                    a * (2.0 * PI * (m as f64 * x + k as f64 * y) / size + ph).cos()
                })
                .sum()
        })
    };
    let glass = Fresnel::Complex(Complex64::new(1.5, 0.0));
    let cell_sets: &[Cells] = if quick {
        &[Cells {
            n_theta: 5,
            n_phi: 20,
            lobe: 32,
        }]
    } else {
        &[
            Cells {
                n_theta: 5,
                n_phi: 20,
                lobe: 32,
            },
            Cells {
                n_theta: 8,
                n_phi: 32,
                lobe: 48,
            },
            Cells {
                n_theta: 16,
                n_phi: 64,
                lobe: 64,
            },
        ]
    };
    let resolutions: &[usize] = if quick { &[64] } else { &[64, 128, 256] };
    println!("| surface | cells | resolution | method | seconds | table error vs quadrature | albedo error |");
    println!("| --- | --- | ---: | --- | ---: | ---: | ---: |");
    for (name, surf) in [
        ("smooth (g≈0.5)", &smooth as &dyn Fn(usize) -> HeightField),
        ("rough (slopes≈0.2)", &rough),
    ] {
        for &cells in cell_sets {
            for &n in resolutions {
                let hf = surf(n);
                let hs = std::slice::from_ref(&hf);
                // The quadrature reference is O(orders × N²) per direction: only on the paper's
                // 5 × 20 incident nodes, at 64² (smooth) and 128² (rough, which needs it).
                let want_n = if name.starts_with("rough") { 128 } else { 64 };
                let big = cells.count() > 100 || n != want_n;
                let t0 = Instant::now();
                let reference =
                    (!big).then(|| tabulate(hs, &settings(cells, Method::Quadrature, glass)));
                let tq = t0.elapsed().as_secs_f64();
                if reference.is_some() {
                    println!(
                        "| {name} | {}×{}, lobe {} | {n} | quadrature | {tq:.2} | (reference) | |",
                        cells.n_theta, cells.n_phi, cells.lobe
                    );
                }
                for method in [Method::Fft, Method::Geometric] {
                    if method == Method::Fft && name.starts_with("rough") {
                        continue; // beyond the series' range (2k·max|h| ≫ 22)
                    }
                    let t0 = Instant::now();
                    let t = tabulate(hs, &settings(cells, method, glass));
                    let secs = t0.elapsed().as_secs_f64();
                    let err = reference.as_ref().map_or("– | –".to_string(), |r| {
                        format!("{:.3} | {:.3}", error(&t, r), albedo_error(&t, r))
                    });
                    println!(
                        "| {name} | {}×{}, lobe {} | {n} | {method:?} | {secs:.3} | {err} |",
                        cells.n_theta, cells.n_phi, cells.lobe
                    );
                }
            }
        }
    }
}
