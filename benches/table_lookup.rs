//! Criterion benchmarks: the cost of one lookup (eval), one pdf and one sample of a tabulated
//! lighting model, for the uniform-cell tables of session 5 (`kirchhoff::uniform`, 24 × 96 cells
//! per hemisphere, the old default) and the lobe tables (`kirchhoff::table`, the new default
//! layout), both from the fig6 steel microsurface (conductor threads, geometric optics).
//! Prints each table's size first. The `vertex` pair costs one shading vertex's table work as the
//! path tracer does it (light-choice response, next-event eval and pdf, a BRDF sample with its
//! eval and pdf): through the per-call `Brdf` methods, as before session 7, and through the
//! vertex-bound form (`brdf::hit`), which locates wi once and shares blends.
//!
//! Run: `cargo bench --bench table_lookup`

use criterion::{criterion_group, criterion_main, Criterion};
use lustre::brdf::check::Pcg32;
use lustre::brdf::hit::HitBrdf;
use lustre::brdf::tabulated::TableBrdf;
use lustre::brdf::Brdf;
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
    // Vertices see their lobes: wo (the light's direction) drawn from the table itself.
    let lobe_pairs: Vec<_> = pairs
        .iter()
        .map(|&(wi, wo, u)| {
            let w = new.sample(wi, u.y, u.x).unwrap_or(wo);
            (wi, w, u)
        })
        .collect();
    let brdf = TableBrdf::new(std::sync::Arc::new(new));
    let uv = lustre::math::Vec2::ZERO;
    let mut k = 0usize;
    let mut next = || {
        k = (k + 1) & 4095;
        lobe_pairs[k]
    };
    g.bench_function("vertex/per-call", |b| {
        b.iter(|| {
            let (wi, wo, u) = next();
            let r = brdf.eval(wi, wo, uv);
            let f = brdf.eval(wi, wo, uv);
            let p = brdf.pdf(wi, wo, uv);
            let s = brdf.sample(wi, u, uv);
            black_box((r, f, p, s))
        })
    });
    g.bench_function("vertex/bound", |b| {
        b.iter(|| {
            let (wi, wo, u) = next();
            let h = HitBrdf::new(&brdf, wi, uv);
            let r = h.response(wo);
            let fp = h.eval_with_pdf(wo);
            let s = h.sample(u);
            black_box((r, fp, s))
        })
    });
    g.finish();
}

criterion_group!(benches, lookups);
criterion_main!(benches);
