//! Tabulated lighting models: a flat conductor's table keeps all its energy, a flat dielectric's
//! reflects exactly its Fresnel reflectance at every angle (the factor is taken out of the table),
//! tables are close to reciprocal and never create energy, their sampling passes the χ² test
//! against their pdf, mirror symmetries are found, a grating's order powers come out of the
//! renderer's sampling as the Bessel series says, and the cache returns the same table and
//! rebuilds a corrupt entry.

use lustre::brdf::check::{chi2_test, direction, white_furnace};
use lustre::brdf::tabulated::TableBrdf;
use lustre::brdf::{Brdf, BrdfSample};
use lustre::kirchhoff::cache;
use lustre::kirchhoff::fresnel::{Fresnel, Unit};
use lustre::kirchhoff::incident::{IncidentGrid, Symmetry};
use lustre::kirchhoff::lattice::Series;
use lustre::kirchhoff::table::Table;
use lustre::kirchhoff::tabulate::{tabulate, Layout};
use lustre::math::{Rgb, Vec2, Vec3};
use lustre::microsurface::HeightField;
use num_complex::Complex64;
use std::f64::consts::PI;
use std::sync::Arc;

fn layout(symmetry: Symmetry) -> Layout {
    Layout {
        incident: IncidentGrid::new(8, 16, symmetry),
        lobe: 40,
        samples: 2,
    }
}

fn series_table_with(hf: &HeightField, lambda: f64, fresnel: Fresnel, l: Layout) -> Table {
    let k = 2.0 * PI / lambda;
    let s = Series::new(hf, 2.0 * k, (2.0 * hf.size / lambda) as usize + 1).unwrap();
    tabulate(&l, Some(fresnel), 1, &|_, with| {
        with(&|wi, out| s.orders(wi, lambda, &Unit, &mut *out), [1.0; 3])
    })
}

fn series_table(hf: &HeightField, lambda: f64, fresnel: Fresnel) -> Table {
    series_table_with(hf, lambda, fresnel, layout(Symmetry::NONE))
}

/// A crossed sinusoidal grating: anisotropic lobes with many orders.
fn crossed() -> HeightField {
    HeightField::from_fn(96, 16.0, |x, y| {
        0.05 * (2.0 * PI * x / 2.0).cos() + 0.02 * (2.0 * PI * y / 4.0).cos()
    })
}

fn flat() -> HeightField {
    HeightField::from_fn(32, 8.0, |_, _| 0.0)
}

#[test]
fn a_flat_conductor_table_keeps_all_its_energy() {
    let t = series_table(&flat(), 0.5, Fresnel::Conductor);
    // Every node but the last band (89°, whose mirror peak straddles the horizon).
    for s in 0..t.incident.count() - t.incident.phi_nodes() {
        let a = t.slice_albedo(s);
        assert!((a.x - 1.0).abs() < 2e-3, "slice {s}: albedo {a}");
    }
    assert_eq!(t.clamped, 0);
    let b = TableBrdf::new(Arc::new(t));
    for theta in [0.0, 40.0, 80.0] {
        let e = white_furnace(&b, direction(theta, 10.0), 200_000, 3);
        assert!((e - 1.0).abs() < 0.005, "θ {theta}: {e}");
    }
}

#[test]
fn a_flat_dielectric_reflects_its_fresnel_reflectance_at_every_angle() {
    let f = Fresnel::Complex(Complex64::new(1.5, 0.0));
    let t = series_table(&flat(), 0.5, f);
    let b = TableBrdf::new(Arc::new(t));
    for theta in [0.0f64, 20.0, 45.0, 60.0, 70.0, 80.0] {
        let want = f.reflectance(theta.to_radians().cos());
        let got = white_furnace(&b, direction(theta, 33.0), 200_000, 5);
        assert!(
            (got - want).abs() <= 0.005 * want,
            "θ {theta}: {got:.5} vs Fresnel {want:.5}"
        );
    }
}

#[test]
fn tables_are_nearly_reciprocal_and_conserve_energy() {
    let t = Arc::new(series_table(&crossed(), 0.5, Fresnel::Conductor));
    let b = TableBrdf::new(t.clone());
    // Power-weighted reciprocity error: Σ |f(a, b) − f(b, a)| / Σ (f(a, b) + f(b, a)) / 2 over
    // pairs drawn by sampling (so the lobes, not the empty space, are compared).
    let mut rng = lustre::brdf::check::Pcg32::new(3, 1);
    let (mut diff, mut sum) = (0.0f64, 0.0f64);
    for _ in 0..20_000 {
        let wi = rng.hemisphere();
        if let Some(s) = b.sample(wi, rng.next_2d(), Default::default()) {
            let f1 = b.eval(wi, s.wo, Default::default()).x as f64;
            let f2 = b.eval(s.wo, wi, Default::default()).x as f64;
            diff += (f1 - f2).abs() * s.wo.z as f64 / s.pdf as f64;
            sum += 0.5 * (f1 + f2) * s.wo.z as f64 / s.pdf as f64;
        }
    }
    assert!(diff / sum < 0.15, "reciprocity error {:.3}", diff / sum);
    for s in 0..t.incident.count() {
        assert!(
            t.slice_albedo(s).max_element() <= 1.0 + 2e-3,
            "slice {s}: {}",
            t.slice_albedo(s)
        );
    }
    for theta in [0.0, 30.0, 60.0, 85.0, 89.9] {
        let e = white_furnace(&b, direction(theta, 10.0), 200_000, 7);
        assert!(e <= 1.01, "θ {theta}: E = {e}");
    }
}

/// Samples with one table and reports another's pdf and eval.
struct Mixed {
    sample_from: TableBrdf,
    pdf_from: TableBrdf,
}

impl Brdf for Mixed {
    fn eval(&self, wi: Vec3, wo: Vec3, uv: Vec2) -> Rgb {
        self.pdf_from.eval(wi, wo, uv)
    }
    fn pdf(&self, wi: Vec3, wo: Vec3, uv: Vec2) -> f32 {
        self.pdf_from.pdf(wi, wo, uv)
    }
    fn sample(&self, wi: Vec3, u: Vec2, uv: Vec2) -> Option<BrdfSample> {
        let s = self.sample_from.sample(wi, u, uv)?;
        Some(BrdfSample {
            pdf: self.pdf(wi, s.wo, uv),
            ..s
        })
    }
    fn albedo(&self, uv: Vec2) -> Rgb {
        self.pdf_from.albedo(uv)
    }
}

/// Length of [lo, hi] ∩ [c − r, c + r].
fn overlap(lo: f64, hi: f64, c: f64, r: f64) -> f64 {
    (hi.min(c + r) - lo.max(c - r)).max(0.0)
}

/// χ² of `b.sample` for `wi` with one bin per s cell of the table (in folded coordinates) that
/// lies wholly above the horizon, and one bin for the rest (cells the horizon cuts, whose samples
/// beyond it are dropped, and dropped samples): the table part of the density is bilinear on each
/// cell, so its mass per bin is exact; the defensive cosine part is uniform over the disk of
/// s = wi_xy + wo_xy, integrated per cell along x. Returns (χ², degrees of freedom, p-value).
fn table_chi2(b: &TableBrdf, wi: Vec3, n: usize, seed: u64) -> (f64, usize, f64) {
    let t = &b.table;
    let fold = t.fold_of(wi);
    let (nx, ny) = (t.axes[0].len() - 1, t.axes[1].len() - 1);
    let (cx, cy) = fold.apply((wi.x, wi.y));
    let inside = |ix: usize, iy: usize| {
        [(ix, iy), (ix + 1, iy), (ix, iy + 1), (ix + 1, iy + 1)]
            .iter()
            .all(|&(i, j)| {
                let (x, y) = (t.axes[0].nodes()[i] - cx, t.axes[1].nodes()[j] - cy);
                x * x + y * y < 0.999
            })
    };
    let mut observed = vec![0.0f64; nx * ny + 1];
    let mut rng = lustre::brdf::check::Pcg32::new(seed, 9);
    for _ in 0..n {
        let Some(s) = b.sample(wi, rng.next_2d(), Default::default()) else {
            observed[nx * ny] += 1.0;
            continue;
        };
        let (sx, sy) = fold.apply((wi.x + s.wo.x, wi.y + s.wo.y));
        match (t.axes[0].locate(sx), t.axes[1].locate(sy)) {
            (Some((ix, _)), Some((iy, _))) if inside(ix, iy) => observed[iy * nx + ix] += 1.0,
            _ => observed[nx * ny] += 1.0,
        }
    }
    let eps = lustre::kirchhoff::table::DEFENSIVE as f64;
    let mut expected = vec![0.0f64; nx * ny + 1];
    for iy in 0..ny {
        for ix in 0..nx {
            if !inside(ix, iy) {
                continue;
            }
            let (x0, x1) = (
                t.axes[0].nodes()[ix] as f64,
                t.axes[0].nodes()[ix + 1] as f64,
            );
            let (y0, y1) = (
                t.axes[1].nodes()[iy] as f64,
                t.axes[1].nodes()[iy + 1] as f64,
            );
            let steps = 200;
            let mut disk = 0.0;
            for k in 0..steps {
                let x = x0 + (k as f64 + 0.5) / steps as f64 * (x1 - x0);
                let h = 1.0 - (x - cx as f64).powi(2);
                if h > 0.0 {
                    disk += overlap(y0, y1, cy as f64, h.sqrt()) * (x1 - x0) / steps as f64;
                }
            }
            let table = t.cell_probability(wi, ix, iy);
            expected[iy * nx + ix] = ((1.0 - eps) * table + eps * disk / PI) * n as f64;
        }
    }
    let binned: f64 = expected.iter().sum();
    expected[nx * ny] = (n as f64 - binned).max(0.0);
    let (mut chi2, mut dof, mut eo, mut ee) = (0.0, 0usize, 0.0, 0.0);
    for (o, e) in observed.iter().zip(&expected) {
        eo += o;
        ee += e;
        if ee >= 20.0 {
            chi2 += (eo - ee) * (eo - ee) / ee;
            dof += 1;
            eo = 0.0;
            ee = 0.0;
        }
    }
    let dof = dof.saturating_sub(1).max(1);
    let p = statrs::function::gamma::checked_gamma_ur(dof as f64 / 2.0, chi2 / 2.0).unwrap_or(0.0);
    (chi2, dof, p)
}

#[test]
fn table_sampling_passes_chi2_and_weights_match() {
    let b = TableBrdf::new(Arc::new(series_table(&crossed(), 0.5, Fresnel::Conductor)));
    let thetas = [5.0, 35.0, 70.0, 88.0];
    let threshold = lustre::brdf::check::sidak_threshold(0.01, thetas.len());
    for (i, theta) in thetas.iter().enumerate() {
        let wi = direction(*theta, 20.0 + 50.0 * i as f64);
        let (chi2, dof, p) = table_chi2(&b, wi, 1_000_000, 11 + i as u64);
        assert!(
            p >= threshold,
            "θ {theta}: χ² = {chi2:.1}, dof = {dof}, p = {p:.3e}"
        );
        lustre::brdf::check::weight_matches_eval(&b, wi, 20_000, 5)
            .unwrap_or_else(|e| panic!("θ {theta}: {e}"));
    }
    // The χ² test does catch a wrong density.
    let other = TableBrdf::new(Arc::new(series_table(&crossed(), 0.6, Fresnel::Conductor)));
    let mixed = Mixed {
        sample_from: other,
        pdf_from: b,
    };
    let r = chi2_test(&mixed, direction(35.0, 70.0), 200_000, 5);
    assert!(
        r.p_value < 1e-6,
        "a sampler/pdf mismatch must fail: {}",
        r.summary()
    );
    let (_, _, p) = table_chi2(&mixed.sample_from, direction(35.0, 70.0), 200_000, 5);
    assert!(p > 1e-4, "its own density passes");
    // No NaN, Inf or negative for grazing or degenerate directions.
    let b = &mixed.pdf_from;
    let g = [
        Vec3::new(1.0, 0.0, 1e-9).normalize(),
        Vec3::new(0.0, 0.0, 1.0),
        Vec3::new(0.0, 0.0, -1.0),
        Vec3::ZERO,
        Vec3::splat(f32::NAN),
    ];
    for a in g {
        for c in g {
            let f = b.eval(a, c, Default::default());
            let p = b.pdf(a, c, Default::default());
            assert!(f.is_finite() && f.min_element() >= 0.0 && p.is_finite() && p >= 0.0);
        }
        if let Some(s) = b.sample(a, Vec2::new(0.3, 0.7), Default::default()) {
            assert!(s.weight.is_finite() && s.pdf > 0.0);
        }
    }
}

#[test]
fn a_symmetric_table_stores_a_quarter_and_agrees_with_the_full_one() {
    // A grating along x with a symmetric profile: mirror-symmetric across both axes.
    let hf = HeightField::from_fn(64, 16.0, |x, _| 0.06 * (2.0 * PI * x / 4.0).cos());
    assert_eq!(hf.mirrors(), [true, true]);
    assert_eq!(crossed().mirrors(), [true, true]);
    let skew = HeightField::from_fn(64, 16.0, |x, y| {
        0.05 * (2.0 * PI * (x + y) / 4.0).sin() + 0.03 * (2.0 * PI * 2.0 * x / 16.0).sin()
    });
    assert_ne!(skew.mirrors(), [true, true]);
    let full = series_table_with(&hf, 0.5, Fresnel::Conductor, layout(Symmetry::NONE));
    let quarter = series_table_with(&hf, 0.5, Fresnel::Conductor, layout(Symmetry::BOTH));
    assert!(quarter.incident.count() * 3 < full.incident.count());
    let (bf, bq) = (
        TableBrdf::new(Arc::new(full)),
        TableBrdf::new(Arc::new(quarter)),
    );
    for (theta, phi) in [(10.0, 30.0), (40.0, 135.0), (60.0, 250.0), (75.0, 300.0)] {
        let wi = direction(theta, phi);
        let (ef, eq) = (
            white_furnace(&bf, wi, 100_000, 1),
            white_furnace(&bq, wi, 100_000, 1),
        );
        assert!((ef - eq).abs() < 0.01, "θ {theta} φ {phi}: {ef} vs {eq}");
        // The mirrored direction sees the mirrored lobe.
        let m = Vec3::new(-wi.x, wi.y, wi.z);
        for k in 0..50 {
            let wo = direction(5.0 + k as f64 * 1.6, k as f64 * 7.3);
            let a = bq.eval(wi, wo, Default::default());
            let b = bq.eval(m, Vec3::new(-wo.x, wo.y, wo.z), Default::default());
            assert!((a - b).abs().max_element() <= 1e-4 * a.max_element().max(1.0));
        }
    }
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
    assert_eq!(t1.parts().0, t2.parts().0);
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
    assert_eq!(t3.parts().0, t1.parts().0);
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

/// J_m(x) by its power series (|m| ≤ 8, x ≤ 10 here).
fn bessel_j(m: i32, x: f64) -> f64 {
    let m = m.unsigned_abs() as i32;
    let mut term = (x / 2.0).powi(m) / (1..=m).map(f64::from).product::<f64>();
    let mut sum = 0.0;
    for k in 0..80 {
        sum += term;
        let k = k as f64;
        term *= -(x / 2.0).powi(2) / ((k + 1.0) * (k + 1.0 + m as f64));
    }
    sum
}

#[test]
fn grating_order_powers_through_the_renderers_sampling_match_bessel() {
    // A conductor grating (amplitude 0.1 µm, period 2 µm along x, λ 0.5 µm) at the default
    // layout: each order's power, as the mean sample weight of the samples near the order in s,
    // against F3² J_m(v_z a)² cos θ1 / cos θ2, within 0.005 + 2% of it.
    let (lambda, d, a) = (0.5, 2.0, 0.1);
    let hf = HeightField::from_fn(128, 16.0, |x, _| a * (2.0 * PI * x / d).cos());
    let default = Layout {
        incident: IncidentGrid::new(12, 24, Symmetry::BOTH),
        lobe: 48,
        samples: 2,
    };
    let b = TableBrdf::new(Arc::new(series_table_with(
        &hf,
        lambda,
        Fresnel::Conductor,
        default,
    )));
    let mut checked = 0;
    for (theta, phi) in [(0.0, 0.0), (30.0, 0.0), (60.0, 0.0), (30.0, 45.0)] {
        let wi = direction(theta, phi);
        let n = 400_000;
        let mut got = std::collections::HashMap::new();
        let mut rng = lustre::brdf::check::Pcg32::new(7, 7);
        for _ in 0..n {
            if let Some(s) = b.sample(wi, rng.next_2d(), Default::default()) {
                let sx = (wi.x + s.wo.x) as f64;
                let m = (sx / (lambda / d)).round() as i32;
                if (sx - m as f64 * lambda / d).abs() < 0.1 && (wi.y + s.wo.y).abs() < 0.1 {
                    *got.entry(m).or_insert(0.0) += s.weight.x as f64 / n as f64;
                }
            }
        }
        let wi = wi.as_dvec3();
        for m in -4i32..=4 {
            let (ox, oy) = (-wi.x + m as f64 * lambda / d, -wi.y);
            let s2 = ox * ox + oy * oy;
            if s2 >= 1.0 {
                continue;
            }
            let wo = glam::DVec3::new(ox, oy, (1.0 - s2).sqrt());
            let f3 = (1.0 + wi.dot(wo)) / (wi.z * (wi.z + wo.z));
            let vz = 2.0 * PI / lambda * (wi.z + wo.z);
            let want = f3 * f3 * bessel_j(m, vz * a).powi(2) * wi.z / wo.z;
            if want < 1e-3 {
                continue;
            }
            let g = got.get(&m).copied().unwrap_or(0.0);
            assert!(
                (g - want).abs() <= 0.005 + 0.02 * want,
                "θ {theta} φ {phi} order {m}: table {g:.4} vs {want:.4}"
            );
            checked += 1;
        }
    }
    assert!(checked >= 20, "{checked} orders");
}

#[test]
fn a_table_bound_to_a_vertex_agrees_with_the_per_call_lookups() {
    use lustre::brdf::hit::HitBrdf;
    use lustre::math::luminance;
    let table = Arc::new(series_table(
        &crossed(),
        0.5,
        Fresnel::Complex(Complex64::new(1.5, 0.0)),
    ));
    let plain = TableBrdf::new(table.clone());
    let based = TableBrdf::new(table).with_diffuse(Rgb::new(0.5, 0.2, 0.1).into());
    let mut rng = lustre::brdf::check::Pcg32::new(3, 4);
    let uv = Vec2::new(0.3, 0.7);
    let (mut nonzero, mut bounded) = (0, 0);
    for b in [&plain, &based] {
        for _ in 0..4000 {
            let (wi, wo, u) = (rng.hemisphere(), rng.hemisphere(), rng.next_2d());
            let h = HitBrdf::new(b, wi, uv);
            assert!(
                matches!(h, HitBrdf::Table(_)),
                "tables bind their own vertex form"
            );
            // The per-call methods normalize `wo`; the vertex form takes it as given.
            let wn = wo.normalize_or_zero();
            let (f, pdf) = (b.eval(wi, wo, uv), b.pdf(wi, wo, uv));
            assert_eq!(h.eval(wn), f, "wi {wi} wo {wo}");
            assert_eq!(h.eval_with_pdf(wn), (f, Some(pdf)));
            assert_eq!(h.pdf(wn), pdf);
            let (s1, s2) = (h.sample(u), b.sample(wi, u, uv));
            assert_eq!(
                s1.map(|s| (s.wo, s.weight, s.pdf)),
                s2.map(|s| (s.wo, s.weight, s.pdf))
            );
            let wo = wn;
            // The light-choice response bounds f and is zero only where f is.
            let (r, f) = (h.response(wo), h.eval(wo));
            assert!(r >= luminance(f), "{r} < {f}");
            assert!(r > 0.0 || f == Rgb::ZERO);
            if luminance(f) > 0.0 {
                nonzero += 1;
                bounded += usize::from(r > luminance(f) * 1.001);
            }
        }
    }
    assert!(
        nonzero > 1000 && bounded > 0,
        "{nonzero} pairs with f > 0, {bounded} bounded strictly"
    );
}
