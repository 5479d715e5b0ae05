//! Criterion benchmarks: the cost of one lookup (eval), one pdf and one sample of a tabulated
//! lighting model, for the uniform-cell tables of session 5 (`kirchhoff::uniform`, 24 × 96 cells
//! per hemisphere, the old default) and the lobe tables (`kirchhoff::table`, the new default
//! layout), both from the fig6 steel microsurface (conductor threads, geometric optics).
//! Prints each table's size first.
//!
//! Run: `cargo bench --bench table_lookup`

use criterion::{criterion_group, criterion_main, Criterion};
use lustre::brdf::check::Pcg32;
use lustre::kirchhoff::cells::Cells;
use lustre::kirchhoff::fresnel::{Fresnel, Unit};
use lustre::kirchhoff::geometric::Facets;
use lustre::kirchhoff::incident::{IncidentGrid, Symmetry};
use lustre::kirchhoff::tabulate::{tabulate, Layout};
use lustre::kirchhoff::{table, uniform};
use lustre::microsurface::{Grid, HeightField};
use std::hint::black_box;

/// Parallel cylinders along x (radius 8 µm, 8 µm apart, 40 µm patch): fig6's steel.
fn threads() -> HeightField {
    let (r, spacing) = (8.0f64, 8.0f64);
    let grid = Grid { n: 256, size: 40.0 };
    HeightField::from_fn(grid.n, grid.size, |_, y| {
        let d = (y.rem_euclid(spacing) - spacing / 2.0).abs().min(r);
        (r * r - d * d).sqrt()
    })
}

fn tables() -> (uniform::Table, table::Table) {
    let hf = threads();
    let facets = Facets::new(&hf);
    let cells = Cells {
        n_theta: 24,
        n_phi: 96,
    };
    let e = uniform::transfer(cells, 2, |wi, out| {
        facets.scatter(wi, &Fresnel::Conductor, &mut *out)
    });
    let old = uniform::Table::from_transfer(cells, [&e, &e, &e]);
    let layout = Layout {
        incident: IncidentGrid::new(12, 24, Symmetry::BOTH),
        lobe: 48,
        samples: 2,
    };
    let new = tabulate(&layout, Some(Fresnel::Conductor), 1, &|_, with| {
        with(&|wi, out| facets.scatter(wi, &Unit, &mut *out), [1.0; 3])
    });
    (old, new)
}

fn lookups(c: &mut Criterion) {
    let (old, new) = tables();
    eprintln!(
        "uniform 24 × 96 cells: {:.1} MB; lobe table 12 × 24 incident, 48² lobe: {:.2} MB",
        (old.values().len() * 4) as f64 / 1e6,
        new.bytes() as f64 / 1e6
    );
    let mut rng = Pcg32::new(1, 2);
    let pairs: Vec<_> = (0..4096)
        .map(|_| (rng.hemisphere(), rng.hemisphere(), rng.next_2d()))
        .collect();
    let mut g = c.benchmark_group("table");
    let mut k = 0usize;
    let mut next = || {
        k = (k + 1) & 4095;
        pairs[k]
    };
    g.bench_function("uniform/eval", |b| {
        b.iter(|| {
            let (wi, wo, _) = next();
            black_box(old.eval(wi.as_dvec3(), wo.as_dvec3()))
        })
    });
    g.bench_function("lobe/eval", |b| {
        b.iter(|| {
            let (wi, wo, _) = next();
            black_box(new.eval(wi, wo))
        })
    });
    g.bench_function("uniform/pdf", |b| {
        b.iter(|| {
            let (wi, wo, _) = next();
            black_box(old.pdf(wi.as_dvec3(), wo.as_dvec3()))
        })
    });
    g.bench_function("lobe/pdf", |b| {
        b.iter(|| {
            let (wi, wo, _) = next();
            black_box(new.pdf(wi, wo))
        })
    });
    g.bench_function("uniform/sample", |b| {
        b.iter(|| {
            let (wi, _, u) = next();
            black_box(old.sample(wi.as_dvec3(), u.x as f64, u.y as f64))
        })
    });
    g.bench_function("lobe/sample", |b| {
        b.iter(|| {
            let (wi, _, u) = next();
            black_box(new.sample(wi, u.x, u.y))
        })
    });
    g.finish();
}

criterion_group!(benches, lookups);
criterion_main!(benches);
