//! Fast f32 approximations for hot lookups (table neighbours), with their error bounds tested.

/// atan2(y, x) in (−π, π], absolute error below 2 · 10⁻⁵ rad; 0 for (0, 0).
#[inline]
pub fn atan2(y: f32, x: f32) -> f32 {
    let (ax, ay) = (x.abs(), y.abs());
    let (lo, hi) = (ax.min(ay), ax.max(ay));
    if hi == 0.0 {
        return 0.0;
    }
    let a = lo / hi;
    let s = a * a;
    // Minimax polynomial for atan on [0, 1] (odd, degree 11).
    let mut r = ((((-0.011_721_2 * s + 0.052_653_3) * s - 0.116_432_3) * s + 0.193_543_5) * s
        - 0.332_623_5)
        * s
        + 0.999_977_3;
    r *= a;
    if ay > ax {
        r = std::f32::consts::FRAC_PI_2 - r;
    }
    if x < 0.0 {
        r = std::f32::consts::PI - r;
    }
    if y < 0.0 {
        -r
    } else {
        r
    }
}

#[cfg(test)]
mod tests {
    #[test]
    fn atan2_is_within_its_bound() {
        let mut worst = 0.0f64;
        for i in 0..20_000 {
            let phi = (i as f64 / 20_000.0) * 2.0 * std::f64::consts::PI - std::f64::consts::PI;
            for r in [1e-3, 0.5, 1.0, 7.0] {
                let (y, x) = ((r * phi.sin()) as f32, (r * phi.cos()) as f32);
                let e = (super::atan2(y, x) as f64 - (y as f64).atan2(x as f64)).abs();
                let e = e.min((e - 2.0 * std::f64::consts::PI).abs());
                worst = worst.max(e);
            }
        }
        assert!(worst < 2e-5, "{worst}");
        assert_eq!(super::atan2(0.0, 0.0), 0.0);
    }
}
