//! The footprint of a shading point in (u, v): the region of the surface parameterization one
//! pixel sample stands for (from the ray cone the integrator carries), as two half-axes of an
//! ellipse. Filtered color maps average over it ([`super::ColorMap::eval_filtered`]).
//!
//! The integrator makes the footprint of the vertex it shades *current* on its thread for the
//! duration of that vertex ([`Scope`]), so every color lookup of the vertex's material —
//! whichever material, however deep inside it — sees it without the BRDF interface carrying it.
//! Outside a scope (loading, tabulating, AOVs without footprints) the current footprint is a
//! point and lookups are point samples, as before.

use crate::math::Vec2;
use std::cell::Cell;

/// An ellipse in (u, v) centred on the shading point: half-axes `a` and `b` (not necessarily
/// orthogonal: any two conjugate half-diameters).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Footprint {
    /// First half-axis.
    pub a: Vec2,
    /// Second half-axis.
    pub b: Vec2,
}

impl Footprint {
    /// No extent: point sampling.
    pub const POINT: Footprint = Footprint {
        a: Vec2::ZERO,
        b: Vec2::ZERO,
    };

    /// An axis-aligned box footprint of half-widths `h` (for tests and callers that think in boxes).
    pub fn boxed(h: Vec2) -> Footprint {
        Footprint {
            a: Vec2::new(h.x, 0.0),
            b: Vec2::new(0.0, h.y),
        }
    }

    /// Whether the footprint has no extent (lookups are point samples).
    #[inline]
    pub fn is_point(&self) -> bool {
        self.a == Vec2::ZERO && self.b == Vec2::ZERO
    }

    /// Half-widths of the ellipse's bounding box along u and v.
    #[inline]
    pub fn half_extent(&self) -> Vec2 {
        let (a, b) = (self.a, self.b);
        Vec2::new(
            (a.x * a.x + b.x * b.x).sqrt(),
            (a.y * a.y + b.y * b.y).sqrt(),
        )
    }

    /// The footprint scaled by `s` per axis (a map that repeats `s` times per unit of u and v).
    #[inline]
    pub fn scaled(&self, s: Vec2) -> Footprint {
        Footprint {
            a: self.a * s,
            b: self.b * s,
        }
    }
}

thread_local! {
    static CURRENT: Cell<Footprint> = const { Cell::new(Footprint::POINT) };
}

/// The footprint current on this thread ([`Footprint::POINT`] outside a [`Scope`]).
#[inline]
pub fn current() -> Footprint {
    CURRENT.with(|c| c.get())
}

/// Makes a footprint current on this thread until dropped (then the point footprint is current
/// again). An inactive scope does nothing, so callers that need no footprint pay nothing.
pub struct Scope {
    active: bool,
}

impl Scope {
    /// Makes `fp` current.
    #[inline]
    pub fn set(fp: Footprint) -> Scope {
        CURRENT.with(|c| c.set(fp));
        Scope { active: true }
    }

    /// A scope that changes nothing.
    #[inline]
    pub fn none() -> Scope {
        Scope { active: false }
    }
}

impl Drop for Scope {
    #[inline]
    fn drop(&mut self) {
        if self.active {
            CURRENT.with(|c| c.set(Footprint::POINT));
        }
    }
}

/// The integral of the indicator of odd unit intervals, ∫₀ˣ [⌊t⌋ odd] dt (a staircase with
/// ramps): the antiderivative behind the analytic box filters of checkers and stripes.
#[inline]
fn odd_integral(x: f64) -> f64 {
    let k = (x * 0.5).floor();
    let r = x - 2.0 * k;
    k + (r - 1.0).max(0.0)
}

/// The mean of the square wave s(x) = +1 on even unit intervals, −1 on odd ones, over
/// [x − h, x + h]: the box-filtered wave (exactly s(x) for h = 0).
#[inline]
pub fn box_square_wave(x: f32, h: f32) -> f32 {
    if !(h > 0.0) || !x.is_finite() {
        return if (x.floor() as i64).rem_euclid(2) == 0 {
            1.0
        } else {
            -1.0
        };
    }
    if !h.is_finite() || h > 1e6 {
        return 0.0;
    }
    // Shift by whole periods so large coordinates keep their precision.
    let x = x as f64;
    let base = 2.0 * (x * 0.5).floor();
    let (x0, x1) = (x - base - h as f64, x - base + h as f64);
    let odd = (odd_integral(x1) - odd_integral(x0)) / (x1 - x0);
    (1.0 - 2.0 * odd) as f32
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_box_filtered_square_wave_is_its_mean_over_the_box() {
        for &(x, h) in &[
            (0.3f32, 0.1f32),
            (0.9, 0.3),
            (-2.7, 0.05),
            (5.5, 2.0),
            (1e5 + 0.25, 0.7),
        ] {
            let n = 20000;
            let mean: f64 = (0..n)
                .map(|i| {
                    let t = x as f64 - h as f64 + 2.0 * h as f64 * (i as f64 + 0.5) / n as f64;
                    if (t.floor() as i64).rem_euclid(2) == 0 {
                        1.0
                    } else {
                        -1.0
                    }
                })
                .sum::<f64>()
                / n as f64;
            let got = box_square_wave(x, h);
            assert!(
                (got as f64 - mean).abs() < 1e-3,
                "x {x} h {h}: {got} vs {mean}"
            );
        }
        // A whole number of periods averages to zero; no width is the point value.
        assert!(box_square_wave(0.37, 3.0).abs() < 1e-6);
        assert_eq!(box_square_wave(0.5, 0.0), 1.0);
        assert_eq!(box_square_wave(1.5, 0.0), -1.0);
    }

    #[test]
    fn a_scope_makes_its_footprint_current_until_dropped() {
        assert!(current().is_point());
        let fp = Footprint::boxed(Vec2::new(0.1, 0.2));
        {
            let _s = Scope::set(fp);
            assert_eq!(current(), fp);
            let _n = Scope::none();
        }
        assert!(current().is_point());
        assert_eq!(fp.half_extent(), Vec2::new(0.1, 0.2));
    }
}
