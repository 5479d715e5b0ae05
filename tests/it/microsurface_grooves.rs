//! Grooved Gaussian surfaces (two correlation lengths): the autocovariance along each axis and
//! the rms slopes match C(τ) = σ² exp(−τx²/Tx² − τy²/Ty²).

use crate::microsurface::{error, sample_variance, surface};
use lustre::microsurface::HeightField;

/// The autocovariance at lag `k` along x only, or along y only.
fn autocovariance_along(f: &HeightField, k: isize, along_x: bool) -> f64 {
    let n = f.n as isize;
    let m = f.mean();
    let mut s = 0.0;
    for j in 0..n {
        for i in 0..n {
            let o = if along_x {
                f.get(i + k, j)
            } else {
                f.get(i, j + k)
            };
            s += (f.get(i, j) - m) * (o - m);
        }
    }
    s / (n * n) as f64
}

#[test]
fn grooved_gaussian_surfaces_have_their_correlation_along_each_axis() {
    // C(τ) = σ² exp(−τx²/Tx² − τy²/Ty²): at lag Tx along x and at lag Ty along y the
    // autocovariance is σ²/e, and the rms slopes are √2 σ/Tx and √2 σ/Ty.
    let (sigma, tx, ty, l, n) = (0.1, 4.0, 1.0, 64.0, 256);
    let seeds = 12;
    let (mut var, mut cx, mut cy, mut sx, mut sy) = (0.0, 0.0, 0.0, 0.0, 0.0);
    for seed in 1..=seeds {
        let f = surface(
            &format!(
                "{{ type = 'gaussian', sigma = {sigma}, correlation = {{{tx}, {ty}}}, seed = {seed}, \
                 size = {l}, resolution = {n}, check_spacing = false }}"
            ),
            1.0,
        )
        .heights;
        let d = f.spacing();
        var += sample_variance(&f);
        cx += autocovariance_along(&f, (tx / d).round() as isize, true);
        cy += autocovariance_along(&f, (ty / d).round() as isize, false);
        let (mut gx, mut gy) = (0.0, 0.0);
        for j in 0..n as isize {
            for i in 0..n as isize {
                let (hx, hy) = f.slopes(i, j);
                gx += hx * hx;
                gy += hy * hy;
            }
        }
        sx += gx / (n * n) as f64;
        sy += gy / (n * n) as f64;
    }
    let k = seeds as f64;
    let s2 = sigma * sigma;
    assert!((var / k / s2 - 1.0).abs() < 0.05, "variance {}", var / k);
    for (c, what) in [(cx / k, "C(Tx, 0)"), (cy / k, "C(0, Ty)")] {
        assert!(
            (c / (s2 / std::f64::consts::E) - 1.0).abs() < 0.08,
            "{what} = {c}"
        );
    }
    // Central differences over 2d: E[(h(x + d) − h(x − d))²] / (2d)² = σ² (1 − e^{−4d²/T²}) / (2d²),
    // which tends to the continuous 2σ²/T² as d → 0.
    let d = l / n as f64;
    let want = |t: f64| s2 * (1.0 - (-4.0 * d * d / (t * t)).exp()) / (2.0 * d * d);
    let (want_x, want_y) = (want(tx), want(ty));
    assert!(want_x > 0.95 * 2.0 * s2 / (tx * tx) && want_y > 0.85 * 2.0 * s2 / (ty * ty));
    assert!(
        (sx / k / want_x - 1.0).abs() < 0.06,
        "slope² along x {} vs {want_x}",
        sx / k
    );
    assert!(
        (sy / k / want_y - 1.0).abs() < 0.06,
        "slope² along y {} vs {want_y}",
        sy / k
    );
    // A pair with a non-positive length is an error naming the key.
    let e = error(
        "{ type = 'gaussian', sigma = 0.1, correlation = {4, 0}, size = 64 }",
        1.0,
    );
    assert!(
        e.contains("materials.m.microsurface.correlation: both correlation lengths must be > 0"),
        "{e}"
    );
}
