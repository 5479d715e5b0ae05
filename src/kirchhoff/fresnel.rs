//! Fresnel reflectance for the Kirchhoff integral (the paper's appendix).
//!
//! - [`Fresnel::Conductor`]: the paper's perfect conductor (η → ∞), |R| = 1 at every angle.
//! - [`Fresnel::Complex`]: an interface to a medium of relative complex index η = n + iκ (a real
//!   metal, or a dielectric with κ = 0), unpolarized: R = (|r⊥|² + |r∥|²) / 2 — the physical
//!   default.
//! - [`Fresnel::Kajiya`]: the paper's formula (A1) for a dielectric, which is the mean of the two
//!   *amplitude* coefficients, (r⊥ + r∥)/2, squared for power. The two cancel at normal
//!   incidence, so A1 gives no reflection there and stays below the physical unpolarized
//!   reflectance at every angle, meeting it only at grazing (glass: 0 vs 0.040 at 0°, 0.054 vs
//!   0.089 at 60°, 0.372 vs 0.388 at 80°). (Its printed r∥ has a typo in the denominator; the
//!   standard one is η2 cos θi + η1 cos θt, which is what (A1) actually simplifies from.)

use num_complex::Complex64;

/// A Fresnel model.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Fresnel {
    /// Perfect conductor: reflectance 1.
    Conductor,
    /// Relative complex index of refraction, unpolarized reflectance.
    Complex(Complex64),
    /// Real relative index, the paper's (A1) amplitude average.
    Kajiya(f64),
}

impl Fresnel {
    /// Power reflectance |R|² for light arriving at `cos_i` to the (micro)facet normal;
    /// `cos_i` is clamped to [0, 1]. Always in [0, 1].
    pub fn reflectance(&self, cos_i: f64) -> f64 {
        let c = if cos_i.is_nan() {
            0.0
        } else {
            cos_i.clamp(0.0, 1.0)
        };
        let r = match *self {
            Fresnel::Conductor => 1.0,
            Fresnel::Complex(eta) => unpolarized(eta, c),
            Fresnel::Kajiya(eta) => {
                let a = kajiya_a1(1.0, eta, c);
                a * a
            }
        };
        if r.is_finite() {
            r.clamp(0.0, 1.0)
        } else {
            1.0
        }
    }

    /// The amplitude √|R|² used in the coherent integral (a real, non-negative factor).
    pub fn amplitude(&self, cos_i: f64) -> f64 {
        self.reflectance(cos_i).sqrt()
    }
}

/// Anything that gives a Fresnel reflectance as a function of the incidence cosine.
pub trait Reflectance: Sync {
    /// Power reflectance in [0, 1] at `cos_i`.
    fn reflectance(&self, cos_i: f64) -> f64;
    /// The amplitude √reflectance.
    fn amplitude(&self, cos_i: f64) -> f64 {
        self.reflectance(cos_i).sqrt()
    }
}

impl Reflectance for Fresnel {
    fn reflectance(&self, cos_i: f64) -> f64 {
        Fresnel::reflectance(self, cos_i)
    }
}

/// Reflectance 1 at every angle: tabulation passes it when the table factors the Fresnel term
/// out (and multiplies it back at lookup).
pub struct Unit;

impl Reflectance for Unit {
    fn reflectance(&self, _cos_i: f64) -> f64 {
        1.0
    }

    fn amplitude(&self, _cos_i: f64) -> f64 {
        1.0
    }
}

/// A Fresnel model sampled on a fine grid of cos θ (linear interpolation; the curves are smooth,
/// the error is below 1e-6): the tabulation loops call it hundreds of millions of times.
pub struct Lut {
    r: Vec<f64>,
    amp: Vec<f64>,
}

const LUT_SIZE: usize = 4096;

impl Lut {
    /// Samples `f`.
    pub fn new(f: &Fresnel) -> Lut {
        let r: Vec<f64> = (0..=LUT_SIZE)
            .map(|i| f.reflectance(i as f64 / LUT_SIZE as f64))
            .collect();
        let amp = r.iter().map(|x| x.sqrt()).collect();
        Lut { r, amp }
    }

    #[inline]
    fn lerp(table: &[f64], cos_i: f64) -> f64 {
        let x = if cos_i.is_nan() {
            0.0
        } else {
            cos_i.clamp(0.0, 1.0)
        } * LUT_SIZE as f64;
        let i = (x as usize).min(LUT_SIZE - 1);
        let t = x - i as f64;
        table[i] * (1.0 - t) + table[i + 1] * t
    }
}

impl Reflectance for Lut {
    #[inline]
    fn reflectance(&self, cos_i: f64) -> f64 {
        Lut::lerp(&self.r, cos_i)
    }

    #[inline]
    fn amplitude(&self, cos_i: f64) -> f64 {
        Lut::lerp(&self.amp, cos_i)
    }
}

/// The two amplitude coefficients (r⊥, r∥) for relative complex index `eta` at `cos_i`.
pub fn amplitudes(eta: Complex64, cos_i: f64) -> (Complex64, Complex64) {
    let ci = Complex64::new(cos_i, 0.0);
    let sin2 = (1.0 - cos_i * cos_i).max(0.0);
    // cos θt = √(1 − sin²θi / η²), on the branch with a non-negative real part.
    let mut ct = (Complex64::new(1.0, 0.0) - sin2 / (eta * eta)).sqrt();
    if ct.re < 0.0 {
        ct = -ct;
    }
    let rs = (ci - eta * ct) / (ci + eta * ct);
    let rp = (eta * ci - ct) / (eta * ci + ct);
    (rs, rp)
}

/// Unpolarized reflectance (|r⊥|² + |r∥|²)/2.
pub fn unpolarized(eta: Complex64, cos_i: f64) -> f64 {
    let (rs, rp) = amplitudes(eta, cos_i);
    0.5 * (rs.norm_sqr() + rp.norm_sqr())
}

/// The paper's (A1) from medium `eta1` into `eta2` at `cos_i` (real indices; total internal
/// reflection gives 1).
pub fn kajiya_a1(eta1: f64, eta2: f64, cos_i: f64) -> f64 {
    let sin_t2 = (eta1 / eta2).powi(2) * (1.0 - cos_i * cos_i);
    if sin_t2 >= 1.0 {
        return 1.0;
    }
    let ct = (1.0 - sin_t2).sqrt();
    let ci = cos_i;
    (ci * ci - ct * ct)
        / (ci * ci + ct * ct + (eta1 * eta1 + eta2 * eta2) / (eta1 * eta2) * ci * ct)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn normal_incidence_and_grazing() {
        let glass = Fresnel::Complex(Complex64::new(1.5, 0.0));
        assert!((glass.reflectance(1.0) - 0.04).abs() < 1e-12);
        assert!((glass.reflectance(0.0) - 1.0).abs() < 1e-12);
        assert_eq!(Fresnel::Conductor.reflectance(0.3), 1.0);
        // Gold at 0.55 µm, η ≈ 0.43 + 2.45i: R(0) = ((n−1)² + κ²)/((n+1)² + κ²).
        let (n, k) = (0.43, 2.45);
        let gold = Fresnel::Complex(Complex64::new(n, k));
        let r0 = ((n - 1.0f64).powi(2) + k * k) / ((n + 1.0f64).powi(2) + k * k);
        assert!((gold.reflectance(1.0) - r0).abs() < 1e-12);
    }

    #[test]
    fn a1_is_the_mean_of_the_amplitudes() {
        for eta in [1.0001, 1.33, 1.5, 2.4, 10.0] {
            for k in 0..=20 {
                let c = k as f64 / 20.0;
                let (rs, rp) = amplitudes(Complex64::new(eta, 0.0), c);
                let mean = 0.5 * (rs.re + rp.re);
                assert!(
                    (kajiya_a1(1.0, eta, c) - mean).abs() < 1e-12,
                    "η {eta}, cos {c}"
                );
            }
        }
        // A1 vanishes at normal incidence and stays below the physical reflectance.
        let glass = Fresnel::Kajiya(1.5);
        let phys = Fresnel::Complex(Complex64::new(1.5, 0.0));
        assert!(glass.reflectance(1.0) < 1e-12);
        assert!((glass.reflectance(0.5) - 0.0535).abs() < 1e-3);
        for k in 0..100 {
            let c = k as f64 / 100.0;
            assert!(glass.reflectance(c) <= phys.reflectance(c) + 1e-12);
        }
    }

    #[test]
    fn the_lut_matches_the_formulas() {
        for f in [
            Fresnel::Complex(Complex64::new(1.5, 0.0)),
            Fresnel::Complex(Complex64::new(0.43, 2.45)),
            Fresnel::Kajiya(1.33),
        ] {
            let lut = Lut::new(&f);
            for k in 0..=1000 {
                let c = k as f64 / 1000.0;
                assert!(
                    (Reflectance::reflectance(&lut, c) - f.reflectance(c)).abs() < 1e-6,
                    "{f:?} at {c}"
                );
            }
        }
    }

    #[test]
    fn reflectances_stay_in_range() {
        for eta in [1.0001, 1.5, 1e4] {
            for f in [
                Fresnel::Complex(Complex64::new(eta, 0.0)),
                Fresnel::Kajiya(eta),
            ] {
                for c in [-1.0, 0.0, 1e-9, 0.5, 1.0, 2.0, f64::NAN] {
                    let r = f.reflectance(c);
                    assert!((0.0..=1.0).contains(&r), "{f:?} at {c}: {r}");
                }
            }
        }
    }
}
