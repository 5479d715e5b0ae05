//! Kirchhoff scattering against the analytic results of design §3: a flat patch reflects exactly
//! the Fresnel reflectance into the specular order; a sinusoidal grating puts
//! R² F3² J_n(v_z a)² cos θ1 / cos θ2 into the orders of the grating equation; the fast series
//! agrees with the direct quadrature of eq. 5.

use glam::DVec3;
use lustre::kirchhoff::fresnel::Fresnel;
use lustre::kirchhoff::lattice::Series;
use lustre::kirchhoff::quadrature;
use lustre::microsurface::HeightField;
use num_complex::Complex64;
use std::f64::consts::PI;

/// J_n(x) by the trapezoid rule on its periodic integral (exact to rounding for |x| ≲ 100).
fn bessel_j(n: i64, x: f64) -> f64 {
    let m = 512;
    (0..m)
        .map(|k| {
            let t = 2.0 * PI * k as f64 / m as f64;
            (n as f64 * t - x * t.sin()).cos()
        })
        .sum::<f64>()
        / m as f64
}

fn dir(theta_deg: f64, phi_deg: f64) -> DVec3 {
    let (t, p) = (theta_deg.to_radians(), phi_deg.to_radians());
    DVec3::new(t.sin() * p.cos(), t.sin() * p.sin(), t.cos())
}

fn all_orders(s: &Series, wi: DVec3, lambda: f64, f: &Fresnel) -> Vec<(DVec3, f64)> {
    let mut v = Vec::new();
    s.orders(wi, lambda, f, |wo, p| v.push((wo, p)));
    v
}

#[test]
fn flat_patch_reflects_the_fresnel_reflectance() {
    let hf = HeightField::from_fn(64, 16.0, |_, _| 0.0);
    let lambda = 0.55;
    let k = 2.0 * PI / lambda;
    let s = Series::new(&hf, 2.0 * k, 40).unwrap();
    let glass = Fresnel::Complex(Complex64::new(1.5, 0.0));
    for fresnel in [Fresnel::Conductor, glass, Fresnel::Kajiya(1.5)] {
        for theta in [0.0, 20.0, 45.0, 70.0, 85.0] {
            let wi = dir(theta, 30.0);
            let orders = all_orders(&s, wi, lambda, &fresnel);
            let total: f64 = orders.iter().map(|o| o.1).sum();
            let want = fresnel.reflectance(wi.z);
            assert!(
                (total - want).abs() <= 5e-3 * want,
                "{fresnel:?} θ {theta}: {total} vs {want}"
            );
            // All of it in the mirror direction.
            let mirror = DVec3::new(-wi.x, -wi.y, wi.z);
            let spec: f64 = orders
                .iter()
                .filter(|o| (o.0 - mirror).length() < 1e-9)
                .map(|o| o.1)
                .sum();
            assert!((spec - total).abs() < 1e-12);
            // The direct quadrature agrees.
            let q = quadrature::power(&hf, lambda, &fresnel, wi, mirror);
            assert!(
                (q - want).abs() <= 5e-3 * want,
                "quadrature {fresnel:?} θ {theta}: {q}"
            );
        }
    }
}

#[test]
fn sinusoidal_grating_orders_follow_the_grating_equation_and_bessel_powers() {
    // h = a cos(2π x / Λ) on a tile of side L = 4Λ; grooves across the tangent, incidence in the
    // xz plane, so orders leave at sin θ2 = sin θ1 + n λ / Λ (towards −x for ωo, as ωi is at +x).
    let (period, amp, lambda) = (4.0, 0.08, 0.5);
    let size = 4.0 * period;
    let hf = HeightField::from_fn(256, size, |x, _| amp * (2.0 * PI * x / period).cos());
    let k = 2.0 * PI / lambda;
    let s = Series::new(&hf, 2.0 * k, 64).unwrap();
    for theta in [0.0, 25.0, 50.0] {
        let wi = dir(theta, 0.0);
        let orders = all_orders(&s, wi, lambda, &Fresnel::Conductor);
        let mut found = 0;
        for n in -8i64..=8 {
            let sin2 = wi.x + n as f64 * lambda / period;
            if sin2.abs() >= 1.0 {
                continue;
            }
            let wo = DVec3::new(-sin2, 0.0, (1.0 - sin2 * sin2).sqrt());
            let (c1, c2) = (wi.z, wo.z);
            let vz = -k * (c1 + c2);
            let f3 = (1.0 + wi.dot(wo)) / (c1 * (c1 + c2));
            let want = (f3 * bessel_j(n, vz * amp)).powi(2) * c1 / c2;
            let got: f64 = orders
                .iter()
                .filter(|o| (o.0 - wo).length() < 1e-9)
                .map(|o| o.1)
                .sum();
            if want > 1e-6 {
                assert!(
                    (got - want).abs() <= 5e-3 * want,
                    "θ {theta}, order {n}: {got} vs {want}"
                );
                found += 1;
                // The direct quadrature of eq. 5 (per-point R = 1) agrees within 1%.
                let q = quadrature::power(&hf, lambda, &Fresnel::Conductor, wi, wo);
                assert!(
                    (q - want).abs() <= 1e-2 * want,
                    "quadrature θ {theta}, order {n}: {q} vs {want}"
                );
            } else {
                assert!(got < 1e-5, "θ {theta}, order {n}: {got}");
            }
        }
        assert!(found >= 3, "θ {theta}: only {found} orders");
        // Nothing leaves outside the grating orders.
        for (wo, p) in &orders {
            if wo.y.abs() > 1e-9 || p < &1e-9 {
                continue;
            }
            let n = ((-wo.x - wi.x) * period / lambda).round();
            assert!(
                ((-wo.x - wi.x) * period / lambda - n).abs() < 1e-6,
                "stray order at {wo}"
            );
        }
    }
}

#[test]
fn the_series_refuses_surfaces_too_high_for_it() {
    let hf = HeightField::from_fn(64, 16.0, |x, _| 2.0 * (2.0 * PI * x / 4.0).cos());
    assert!(Series::new(&hf, 2.0 * 2.0 * PI / 0.5, 20).is_none());
}

#[test]
fn the_series_agrees_with_the_quadrature_on_a_rough_patch() {
    // A smooth random-looking surface (a sum of lattice sinusoids), g ≈ 1: many orders carry
    // power. For a conductor the integration by parts behind the series is exact, so the two
    // agree to discretization error; for glass the series' R(θd) stands in for the per-point
    // Fresnel of the quadrature (within 10% here, orders up to 50° from the mirror direction).
    let size = 8.0;
    let waves = [
        (1, 0, 0.03, 0.3),
        (0, 2, 0.025, 1.1),
        (3, 1, 0.02, 2.0),
        (-2, 3, 0.015, 0.7),
    ];
    let hf = HeightField::from_fn(128, size, |x, y| {
        waves
            .iter()
            .map(|&(m, n, a, ph)| a * (2.0 * PI * (m as f64 * x + n as f64 * y) / size + ph).cos())
            .sum()
    });
    let lambda = 0.5;
    let k = 2.0 * PI / lambda;
    let s = Series::new(&hf, 2.0 * k, 40).unwrap();
    let glass = Fresnel::Complex(Complex64::new(1.5, 0.0));
    for (fresnel, tol) in [(Fresnel::Conductor, 0.01), (glass, 0.1)] {
        for theta in [10.0, 40.0] {
            let wi = dir(theta, 15.0);
            let mut orders = all_orders(&s, wi, lambda, &fresnel);
            orders.sort_by(|a, b| b.1.total_cmp(&a.1));
            for (wo, p) in orders.iter().take(12) {
                let q = quadrature::power(&hf, lambda, &fresnel, wi, *wo);
                assert!(
                    (q - p).abs() <= tol * p,
                    "{fresnel:?} θ {theta}, wo {wo}: series {p:.5e}, quadrature {q:.5e}"
                );
            }
        }
    }
}

/// (1/N²) Σ exp(i v_z (h − mean)) exp(+2πi (m i + n j) / N): the integral the series expands,
/// summed directly.
fn direct_integral(hf: &HeightField, m: i64, n: i64, vz: f64) -> Complex64 {
    let mean = hf.mean();
    let nn = hf.n;
    let mut acc = Complex64::new(0.0, 0.0);
    for j in 0..nn {
        for i in 0..nn {
            let phase = vz * (hf.h[j * nn + i] - mean)
                + 2.0 * PI * (m * i as i64 + n * j as i64) as f64 / nn as f64;
            acc += Complex64::from_polar(1.0, phase);
        }
    }
    acc / (nn * nn) as f64
}

/// Σ_{k ≥ from} x^k / k!, the bound on the series' truncation error at x.
fn tail(x: f64, from: usize) -> f64 {
    let mut term: f64 = (1..=from).map(|k| x / k as f64).product();
    let mut sum = 0.0;
    for k in from..from + 200 {
        sum += term;
        term *= x / (k + 1) as f64;
    }
    sum
}

#[test]
fn the_series_keeps_the_active_orders_and_matches_the_direct_sum() {
    // A crossed grating (every order of a few rows and columns) and parallel threads along x
    // (cylinder caps, h depends on y only: the orders (0, n) alone), both with x = 2k·max|h − h̄|
    // between 10 and 20, where the series cancels most.
    let lambda = 0.5;
    let k = 2.0 * PI / lambda;
    let crossed = HeightField::from_fn(64, 8.0, |x, y| {
        0.3 * (2.0 * PI * x / 4.0).cos() + 0.2 * (2.0 * PI * y / 2.0).sin()
    });
    let threads = HeightField::from_fn(64, 8.0, |_, y| {
        let d = (y.rem_euclid(2.0) - 1.0).abs();
        (1.1f64 * 1.1 - d * d).max(0.0).sqrt()
    });
    for (name, hf, half) in [("crossed", &crossed, 20usize), ("threads", &threads, 20)] {
        let x = 2.0 * k * hf.max_deviation();
        assert!((10.0..=20.0).contains(&x), "{name}: x = {x}");
        let s = Series::new(hf, 2.0 * k, half).unwrap();
        let k_max = (std::f64::consts::E * x + 10.0).ceil() as usize;
        let h = half as i64;
        let mut active = 0;
        for n in -h..=h {
            for m in -h..=h {
                for vz in [-2.0 * k, -1.3 * k, -0.4 * k] {
                    let got = s.integral(m, n, vz);
                    let want = direct_integral(hf, m, n, vz);
                    if got == Complex64::new(0.0, 0.0) {
                        // A dropped order carries no power.
                        let tol = 1e-7 + tail(2.0 * k * hf.max_deviation(), k_max + 1);
                        assert!(want.norm() < tol, "{name} ({m}, {n}) vz {vz}: {want}");
                    } else {
                        // Within the truncation bound of the k_max + 1 terms kept.
                        let xv = vz.abs() * hf.max_deviation();
                        let tol = tail(xv, k_max + 1) + 1e-10;
                        assert!(
                            (got - want).norm() <= tol,
                            "{name} ({m}, {n}) vz {vz}: series {got} vs direct {want}"
                        );
                        active += 1;
                    }
                }
            }
        }
        assert_eq!(active, 3 * s.active_orders(), "{name}");
        if name == "threads" {
            // Only the orders (0, n) are kept: the terms of one row instead of the whole block.
            assert!(s.active_orders() <= 2 * half + 1, "{}", s.active_orders());
            let full = (2 * half + 1).pow(2) * (k_max + 1) * 16;
            assert!(s.bytes() * 20 < full, "{} of {full} bytes", s.bytes());
        } else {
            assert!(s.active_orders() >= 20, "{}", s.active_orders());
        }
    }
}
