//! Tabulated lighting models: a flat conductor's table reflects everything into the mirror cell,
//! tables are exactly reciprocal, never create energy, pass the χ² test of their sampling, and
//! the cache returns the same table and rebuilds a corrupt entry.

use glam::DVec3;
use lustre::brdf::check::{direction, weight_matches_eval, white_furnace};
use lustre::brdf::tabulated::TableBrdf;
use lustre::brdf::Brdf;
use lustre::kirchhoff::cache;
use lustre::kirchhoff::cells::Cells;
use lustre::kirchhoff::fresnel::Fresnel;
use lustre::kirchhoff::lattice::Series;
use lustre::kirchhoff::table::{transfer, Table};
use lustre::microsurface::HeightField;
use std::f64::consts::PI;
use std::sync::Arc;

const CELLS: Cells = Cells {
    n_theta: 8,
    n_phi: 32,
};

fn series_table(hf: &HeightField, lambda: f64, fresnel: Fresnel) -> Table {
    let k = 2.0 * PI / lambda;
    let s = Series::new(hf, 2.0 * k, (2.0 * hf.size / lambda) as usize + 1).unwrap();
    let e = transfer(CELLS, 2, |wi, out| {
        s.orders(wi, lambda, &fresnel, &mut *out)
    });
    Table::from_transfer(CELLS, [&e, &e, &e])
}

/// A crossed sinusoidal grating: anisotropic lobes with many orders.
fn crossed() -> HeightField {
    HeightField::from_fn(96, 16.0, |x, y| {
        0.05 * (2.0 * PI * x / 2.0).cos() + 0.02 * (2.0 * PI * y / 4.0).cos()
    })
}

#[test]
fn a_flat_conductor_table_keeps_all_energy_in_the_mirror_cell() {
    let flat = HeightField::from_fn(32, 8.0, |_, _| 0.0);
    let t = series_table(&flat, 0.5, Fresnel::Conductor);
    for i in 0..CELLS.count() {
        let a = t.albedo(i);
        assert!((a.x - 1.0).abs() < 1e-3, "cell {i}: albedo {a}");
    }
    assert_eq!(t.clamped_rows(), 0);
    // The interpolated lobe carries the same energy (integrated by sampling).
    let b = TableBrdf::new(Arc::new(t));
    for theta in [0.0, 40.0, 80.0] {
        let e = white_furnace(&b, direction(theta, 0.0), 400_000, 3);
        assert!((e - 1.0).abs() < 0.02, "θ {theta}: {e}");
    }
}

#[test]
fn tables_are_reciprocal_and_conserve_energy() {
    let t = Arc::new(series_table(&crossed(), 0.5, Fresnel::Conductor));
    let b = TableBrdf::new(t.clone());
    let mut rng = lustre::brdf::check::Pcg32::new(3, 1);
    for _ in 0..2000 {
        let (wi, wo) = (rng.hemisphere(), rng.hemisphere());
        let (f1, f2) = (
            b.eval(wi, wo, Default::default()),
            b.eval(wo, wi, Default::default()),
        );
        assert!(
            (f1 - f2).abs().max_element() <= 1e-6 * f1.max_element().max(1.0),
            "{f1} vs {f2}"
        );
    }
    for i in 0..CELLS.count() {
        assert!(
            t.albedo(i).max_element() <= 1.0 + 1e-5,
            "cell {i}: {}",
            t.albedo(i)
        );
    }
    for theta in [0.0, 30.0, 60.0, 85.0, 89.9] {
        let e = white_furnace(&b, direction(theta, 10.0), 200_000, 7);
        assert!(e <= 1.01, "θ {theta}: E = {e}");
    }
}

/// χ² of `sample` against `pdf` with bins that follow the table's own cells, each split into
/// 2 × 2 sub-cells of equal solid angle: the pdf is constant on each cell, so the expected counts
/// are exact (a generic (cos θ, φ) grid would cut cells and need quadrature of a discontinuous
/// density). Returns (χ², degrees of freedom, p-value).
fn table_chi2(b: &TableBrdf, wi: glam::Vec3, n: usize, seed: u64) -> (f64, usize, f64) {
    let cells = b.table.cells;
    let wi64 = wi.as_dvec3();
    let sub = |w: DVec3| {
        let j = cells.index_of(w);
        let (t, p) = cells.split(j);
        let (a, bb) = (t as f64 * cells.d_theta(), (t + 1) as f64 * cells.d_theta());
        let (ca, cb) = (a.cos(), bb.cos());
        let u0 = ((ca - w.z) / (ca - cb)).clamp(0.0, 0.999_999);
        let (_, phi) = Cells::angles(w);
        let u1 = (phi / cells.d_phi() - p as f64).clamp(0.0, 0.999_999);
        j * 4 + (u0 * 2.0) as usize * 2 + (u1 * 2.0) as usize
    };
    let mut observed = vec![0.0f64; cells.count() * 4];
    let mut rng = lustre::brdf::check::Pcg32::new(seed, 9);
    for _ in 0..n {
        let s = b.sample(wi, rng.next_2d(), Default::default());
        if let Some(s) = s {
            observed[sub(s.wo.as_dvec3())] += 1.0;
        }
    }
    let mut expected = vec![0.0f64; cells.count() * 4];
    let eps = lustre::kirchhoff::table::DEFENSIVE;
    for j in 0..cells.count() {
        // The table part of the pdf is constant on cell j: a quarter of its mass per sub-cell;
        // the defensive cosine part integrates analytically over each sub-cell.
        let mass = (1.0 - eps) * b.table.cell_pdf(wi64, j) * cells.solid_angle(j);
        let (t, _) = cells.split(j);
        let (ca, cb) = (
            (t as f64 * cells.d_theta()).cos(),
            ((t + 1) as f64 * cells.d_theta()).cos(),
        );
        let cm = 0.5 * (ca + cb);
        for q in 0..4 {
            let (c0, c1) = if q / 2 == 0 { (ca, cm) } else { (cm, cb) };
            let cosine = eps * (c0 * c0 - c1 * c1) / 2.0 * (cells.d_phi() / 2.0) / PI;
            expected[j * 4 + q] = (mass / 4.0 + cosine) * n as f64;
        }
    }
    // Pool bins with expected < 5 (in order), then χ².
    let (mut chi2, mut dof, mut eo, mut ee) = (0.0, 0usize, 0.0, 0.0);
    for (o, e) in observed.iter().zip(&expected) {
        if *e <= 0.0 {
            assert_eq!(*o, 0.0, "a sample where the pdf is zero");
            continue;
        }
        eo += o;
        ee += e;
        if ee >= 5.0 {
            chi2 += (eo - ee) * (eo - ee) / ee;
            dof += 1;
            eo = 0.0;
            ee = 0.0;
        }
    }
    if ee > 0.0 {
        chi2 += (eo - ee) * (eo - ee) / ee;
        dof += 1;
    }
    let dof = dof.saturating_sub(1).max(1);
    let p = statrs::function::gamma::checked_gamma_ur(dof as f64 / 2.0, chi2 / 2.0).unwrap_or(0.0);
    (chi2, dof, p)
}

#[test]
fn table_sampling_passes_chi2_and_weights_match() {
    let t = Arc::new(series_table(&crossed(), 0.5, Fresnel::Conductor));
    let b = TableBrdf::new(t);
    let thetas = [5.0, 35.0, 70.0, 88.0];
    let threshold = lustre::brdf::check::sidak_threshold(0.01, thetas.len());
    for (i, theta) in thetas.iter().enumerate() {
        let wi = direction(*theta, 20.0 + 50.0 * i as f64);
        let (chi2, dof, p) = table_chi2(&b, wi, 1_000_000, 11 + i as u64);
        assert!(
            p >= threshold,
            "θ {theta}: χ² = {chi2:.1}, dof = {dof}, p = {p:.3e}"
        );
        weight_matches_eval(&b, wi, 20_000, 5).unwrap_or_else(|e| panic!("θ {theta}: {e}"));
    }
    // The χ² test does catch a wrong density.
    let (_, _, p) = {
        let other = TableBrdf::new(Arc::new(series_table(&crossed(), 0.6, Fresnel::Conductor)));
        let mixed = Mixed {
            sample_from: &other,
            pdf_from: &b,
        };
        mixed_chi2(&mixed, direction(35.0, 70.0))
    };
    assert!(p < 1e-6, "a sampler/pdf mismatch must fail (p = {p})");
    // No NaN, Inf or negative for grazing or degenerate directions.
    let g = [
        DVec3::new(1.0, 0.0, 1e-9).normalize().as_vec3(),
        glam::Vec3::new(0.0, 0.0, 1.0),
        glam::Vec3::new(0.0, 0.0, -1.0),
        glam::Vec3::ZERO,
        glam::Vec3::splat(f32::NAN),
    ];
    for a in g {
        for c in g {
            let f = b.eval(a, c, Default::default());
            let p = b.pdf(a, c, Default::default());
            assert!(f.is_finite() && f.min_element() >= 0.0 && p.is_finite() && p >= 0.0);
        }
        if let Some(s) = b.sample(a, glam::Vec2::new(0.3, 0.7), Default::default()) {
            assert!(s.weight.is_finite() && s.pdf > 0.0);
        }
    }
}

/// Samples with one table and reports another's pdf.
struct Mixed<'a> {
    sample_from: &'a TableBrdf,
    pdf_from: &'a TableBrdf,
}

fn mixed_chi2(m: &Mixed, wi: glam::Vec3) -> (f64, usize, f64) {
    // Re-use table_chi2 with a TableBrdf whose samples come from another table: emulate by
    // sampling `sample_from` and binning against `pdf_from`'s expected counts.
    let cells = m.pdf_from.table.cells;
    let n = 200_000;
    let mut rng = lustre::brdf::check::Pcg32::new(5, 5);
    let mut observed = vec![0.0f64; cells.count()];
    for _ in 0..n {
        if let Some(s) = m.sample_from.sample(wi, rng.next_2d(), Default::default()) {
            observed[cells.index_of(s.wo.as_dvec3())] += 1.0;
        }
    }
    let (mut chi2, mut dof) = (0.0, 0usize);
    for (j, o) in observed.iter().enumerate() {
        let e =
            m.pdf_from.table.pdf(wi.as_dvec3(), cells.center(j)) * cells.solid_angle(j) * n as f64;
        if e >= 5.0 {
            chi2 += (o - e) * (o - e) / e;
            dof += 1;
        }
    }
    let p = statrs::function::gamma::checked_gamma_ur(dof as f64 / 2.0, chi2 / 2.0).unwrap_or(0.0);
    (chi2, dof, p)
}

#[test]
fn the_cache_returns_the_table_and_rebuilds_corrupt_entries() {
    let dir = tempfile::tempdir().unwrap();
    // No memory tier, so every lookup goes to the disk.
    let cache = cache::TableCache::in_dir(Some(dir.path().to_path_buf()), 0);
    let flat = HeightField::from_fn(32, 8.0, |_, _| 0.5 * 0.0);
    let build = || series_table(&flat, 0.5, Fresnel::Conductor);
    let mut calls = 0;
    let t1 = cache.get_or_build("k1", || {
        calls += 1;
        build()
    });
    let t2 = cache.get_or_build("k1", || {
        calls += 1;
        build()
    });
    assert_eq!(calls, 1, "the second lookup is a hit");
    assert_eq!(t1.values(), t2.values());
    // Corrupt the entry: it is detected and rebuilt.
    let path = dir.path().join("k1.ltab");
    let mut bytes = std::fs::read(&path).unwrap();
    let mid = bytes.len() / 2;
    bytes[mid] ^= 0xff;
    std::fs::write(&path, &bytes).unwrap();
    let t3 = cache.get_or_build("k1", || {
        calls += 1;
        build()
    });
    assert_eq!(calls, 2);
    assert_eq!(t3.values(), t1.values());
    // Truncated files too; and a different key never reads this entry.
    std::fs::write(&path, &bytes[..100]).unwrap();
    cache.get_or_build("k1", || {
        calls += 1;
        build()
    });
    assert_eq!(calls, 3);
    std::fs::copy(&path, dir.path().join("k2.ltab")).unwrap();
    cache.get_or_build("k2", || {
        calls += 1;
        build()
    });
    assert_eq!(calls, 4, "an entry stored under another key is stale");
    let st = cache.stats();
    assert_eq!((st.hits, st.misses, st.rejected), (1, 4, 3), "{st:?}");
    // With a memory tier, a repeat is served from memory even when the disk entry is gone.
    let mem = cache::TableCache::in_dir(Some(dir.path().to_path_buf()), 2);
    let a = mem.get_or_build("k3", build);
    std::fs::remove_file(dir.path().join("k3.ltab")).unwrap();
    let b = mem.get_or_build("k3", || unreachable!("a memory hit"));
    assert!(std::sync::Arc::ptr_eq(&a, &b));
    assert_eq!(mem.stats().memory_hits, 1);
    // Two sessions do not share memory or counters.
    let other = cache::TableCache::in_dir(None, 2);
    assert_eq!(other.stats(), cache::TableStats::default());
}
