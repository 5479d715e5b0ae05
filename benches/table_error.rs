//! Table error against table size, for the uniform-cell tables of session 5 and the lobe tables,
//! on a conductor grating (wave optics, the series) and on fig6's steel threads (geometric
//! optics). The ground truth is the scatterer itself: for 160 incident directions (θ ≤ 80°) the
//! power it sends into each of 24 × 24 bins of the projected outgoing disk, against the power the
//! table puts there (∫ f cos dω over the bin, estimated by the table's own importance sampling,
//! 40 000 samples per direction, which resolves peaks of any width). Error = Σ |P_table − P_true|
//! / Σ P_true: the share of the reflected power a table puts in the wrong place (the sampling
//! noise adds a floor of about 0.01).
//!
//!     cargo bench --bench table_error    # prints a table, writes docs/images/table_error.svg

mod common;

use glam::{DVec3, Vec3};
use lustre::kirchhoff::cells::Cells;
use lustre::kirchhoff::fresnel::{Fresnel, Reflectance, Unit};
use lustre::kirchhoff::geometric::Facets;
use lustre::kirchhoff::incident::{IncidentGrid, Symmetry};
use lustre::kirchhoff::lattice::Series;
use lustre::kirchhoff::tabulate::{tabulate, Layout};
use lustre::kirchhoff::uniform;
use lustre::microsurface::HeightField;
use std::f64::consts::PI;
use std::path::Path;

const BINS: usize = 24;

/// A scatterer, called with the Fresnel model to use.
type Scatter<'a> = &'a (dyn Fn(DVec3, &dyn Reflectance, &mut dyn FnMut(DVec3, f64)) + Sync);

fn bin_of(wo: DVec3) -> Option<usize> {
    let x = ((wo.x + 1.0) / 2.0 * BINS as f64) as isize;
    let y = ((wo.y + 1.0) / 2.0 * BINS as f64) as isize;
    (x >= 0 && y >= 0 && (x as usize) < BINS && (y as usize) < BINS)
        .then(|| y as usize * BINS + x as usize)
}

fn incident() -> Vec<DVec3> {
    let mut rng = lustre::brdf::check::Pcg32::new(41, 7);
    let mut out = Vec::new();
    while out.len() < 160 {
        let w = rng.hemisphere().as_dvec3();
        if w.z >= 80f64.to_radians().cos() {
            out.push(w);
        }
    }
    out
}

fn truth(scatter: Scatter, fresnel: &Fresnel) -> Vec<Vec<f64>> {
    incident()
        .iter()
        .map(|&wi| {
            let mut p = vec![0.0; BINS * BINS];
            scatter(wi, fresnel, &mut |wo, q| {
                if let Some(b) = bin_of(wo) {
                    p[b] += q;
                }
            });
            p
        })
        .collect()
}

/// One importance sample of a table: (wo, f·cos/pdf).
type Sampler<'a> = &'a (dyn Fn(Vec3, f32, f32) -> Option<(Vec3, f64)> + Sync);

/// Σ |P_table − P_true| / Σ P_true for a table given by its sampler.
fn error(sample: Sampler, truth: &[Vec<f64>]) -> f64 {
    use rayon::prelude::*;
    let n = 40_000;
    let (num, den) = incident()
        .par_iter()
        .zip(truth)
        .enumerate()
        .map(|(i, (wi, t))| {
            let mut rng = lustre::brdf::check::Pcg32::new(i as u64, 3);
            let mut p = vec![0.0f64; BINS * BINS];
            for _ in 0..n {
                let u = rng.next_2d();
                if let Some((wo, w)) = sample(wi.as_vec3(), u.x, u.y) {
                    if let Some(b) = bin_of(wo.as_dvec3()) {
                        p[b] += w / n as f64;
                    }
                }
            }
            let num: f64 = p.iter().zip(t).map(|(a, b)| (a - b).abs()).sum();
            (num, t.iter().sum::<f64>())
        })
        .reduce(|| (0.0, 0.0), |a, b| (a.0 + b.0, a.1 + b.1));
    num / den
}

fn main() {
    // A conductor grating: period 2 µm along x, 1.5 µm along y (crossed), at λ = 0.55 µm.
    let grating = HeightField::from_fn(128, 12.0, |x, y| {
        0.06 * (2.0 * PI * x / 2.0).cos() + 0.04 * (2.0 * PI * y / 1.5).cos()
    });
    let lambda = 0.55;
    let k = 2.0 * PI / lambda;
    let series = Series::new(&grating, 2.0 * k, (2.0 * 12.0 / lambda) as usize + 1).unwrap();
    let grating_scatter = |wi: DVec3, r: &dyn Reflectance, out: &mut dyn FnMut(DVec3, f64)| {
        series.orders(wi, lambda, &Wrap(r), &mut *out)
    };
    // fig6's steel: conductor cylinders of radius 8 µm, 8 µm apart, along x.
    let threads = HeightField::from_fn(256, 40.0, |_, y| {
        let d = (y.rem_euclid(8.0) - 4.0).abs().min(8.0);
        (64.0 - d * d).sqrt()
    });
    let facets = Facets::new(&threads);
    let thread_scatter = |wi: DVec3, r: &dyn Reflectance, out: &mut dyn FnMut(DVec3, f64)| {
        facets.scatter(wi, &Wrap(r), &mut *out)
    };
    let conductor = Fresnel::Conductor;
    let mut series_out: Vec<(String, Vec<(f64, f64)>)> = Vec::new();
    println!("| model | representation | layout | MB | error |");
    println!("| --- | --- | --- | ---: | ---: |");
    for (name, scatter) in [
        ("grating", &grating_scatter as Scatter),
        ("threads", &thread_scatter),
    ] {
        let t = truth(scatter, &conductor);
        let mut old = Vec::new();
        for (nt, np) in [(6, 24), (8, 32), (12, 48), (16, 64), (24, 96)] {
            let cells = Cells {
                n_theta: nt,
                n_phi: np,
            };
            let e = uniform::transfer(cells, 2, |wi, out| scatter(wi, &conductor, out));
            let table = uniform::Table::from_transfer(cells, [&e, &e, &e]);
            let mb = (table.values().len() * 4) as f64 / 1e6;
            let err = error(
                &|wi, u0, u1| {
                    let a = wi.as_dvec3();
                    let wo = table.sample(a, u0 as f64, u1 as f64)?;
                    let pdf = table.pdf(a, wo);
                    (pdf > 0.0).then(|| (wo.as_vec3(), table.eval(a, wo).x as f64 * wo.z / pdf))
                },
                &t,
            );
            println!("| {name} | uniform cells | {nt}×{np} | {mb:.2} | {err:.4} |");
            old.push((mb, err));
        }
        let mut new = Vec::new();
        for (nt, np, lobe) in [
            (6, 12, 24),
            (8, 16, 32),
            (12, 24, 48),
            (16, 32, 64),
            (24, 48, 96),
        ] {
            let layout = Layout {
                incident: IncidentGrid::new(nt, np, Symmetry::BOTH),
                lobe,
                samples: 2,
            };
            let table = tabulate(&layout, Some(conductor), 1, &|_, with| {
                with(&|wi, out| scatter(wi, &Unit, out), [1.0; 3])
            });
            let mb = table.bytes() as f64 / 1e6;
            let err = error(
                &|wi, u0, u1| {
                    let wo = table.sample(wi, u0, u1)?;
                    let pdf = table.pdf(wi, wo) as f64;
                    (pdf > 0.0).then(|| (wo, table.eval(wi, wo).x as f64 * wo.z as f64 / pdf))
                },
                &t,
            );
            println!("| {name} | lobe table | {nt}×{np}, {lobe} | {mb:.2} | {err:.4} |");
            new.push((mb, err));
        }
        series_out.push((format!("{name}, uniform cells"), old));
        series_out.push((format!("{name}, lobe tables"), new));
    }
    let refs: Vec<(&str, Vec<(f64, f64)>)> = series_out
        .iter()
        .map(|(n, v)| (n.as_str(), v.clone()))
        .collect();
    common::chart::log_log(
        Path::new("docs/images/table_error.svg"),
        "Misplaced power against table size",
        "table size in memory (MB)",
        "Σ|P_table − P_true| / Σ P_true",
        &refs,
    )
    .expect("write the chart");
    println!("wrote docs/images/table_error.svg");
}

/// A `&dyn Reflectance` as a sized `Reflectance`.
struct Wrap<'a>(&'a dyn Reflectance);

impl Reflectance for Wrap<'_> {
    fn reflectance(&self, c: f64) -> f64 {
        self.0.reflectance(c)
    }
    fn amplitude(&self, c: f64) -> f64 {
        self.0.amplitude(c)
    }
}
