//! Hemisphere cells (the paper's step 1): `n_theta` equal bands of latitude θ ∈ [0, π/2] times
//! `n_phi` equal sectors of azimuth φ ∈ [0, 2π), in the surface frame (x = tangent, y = binormal,
//! z = normal).

use glam::DVec3;
use std::f64::consts::{FRAC_PI_2, PI};

/// A cell layout of the upper hemisphere.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct Cells {
    /// Bands of latitude.
    pub n_theta: usize,
    /// Sectors of azimuth.
    pub n_phi: usize,
}

impl Cells {
    /// Number of cells.
    pub fn count(&self) -> usize {
        self.n_theta * self.n_phi
    }

    /// Width of a band, radians.
    pub fn d_theta(&self) -> f64 {
        FRAC_PI_2 / self.n_theta as f64
    }

    /// Width of a sector, radians.
    pub fn d_phi(&self) -> f64 {
        2.0 * PI / self.n_phi as f64
    }

    /// (band, sector) of cell `c`.
    pub fn split(&self, c: usize) -> (usize, usize) {
        (c / self.n_phi, c % self.n_phi)
    }

    /// Spherical angles (θ, φ ∈ [0, 2π)) of a direction.
    pub fn angles(w: DVec3) -> (f64, f64) {
        let theta = w.z.clamp(-1.0, 1.0).acos();
        let mut phi = w.y.atan2(w.x);
        if phi < 0.0 {
            phi += 2.0 * PI;
        }
        (theta, phi)
    }

    /// The cell containing the upper-hemisphere direction `w`.
    pub fn index_of(&self, w: DVec3) -> usize {
        let (theta, phi) = Self::angles(w);
        let t = ((theta / self.d_theta()) as usize).min(self.n_theta - 1);
        let p = ((phi / self.d_phi()) as usize).min(self.n_phi - 1);
        t * self.n_phi + p
    }

    /// Solid angle of cell `c`.
    pub fn solid_angle(&self, c: usize) -> f64 {
        let t = self.split(c).0 as f64;
        let (a, b) = (t * self.d_theta(), (t + 1.0) * self.d_theta());
        (a.cos() - b.cos()) * self.d_phi()
    }

    /// Projected solid angle ∫ cos θ dω of cell `c`.
    pub fn projected(&self, c: usize) -> f64 {
        let t = self.split(c).0 as f64;
        let (a, b) = (t * self.d_theta(), (t + 1.0) * self.d_theta());
        0.5 * (b.sin().powi(2) - a.sin().powi(2)) * self.d_phi()
    }

    /// ∫ B_c cos θ dω for the interpolation basis B_c of cell `c`'s centre (the tent of
    /// [`Cells::neighbours`]: linear between centres, clamped beyond the first and last). The
    /// interpolated function Σ f_c B_c has ∫ cos dω = Σ f_c · this, so tables store
    /// f = power / this to keep the interpolant's energy exact.
    pub fn basis_projected(&self, c: usize) -> f64 {
        let t = self.split(c).0;
        let steps = 4000;
        let dt = self.d_theta();
        let mut sum = 0.0;
        for k in 0..steps {
            let theta = (k as f64 + 0.5) / steps as f64 * std::f64::consts::FRAC_PI_2;
            let ft = (theta / dt - 0.5).clamp(0.0, (self.n_theta - 1) as f64);
            let w = (1.0 - (ft - t as f64).abs()).max(0.0);
            sum += w * theta.sin() * theta.cos();
        }
        sum * std::f64::consts::FRAC_PI_2 / steps as f64 * self.d_phi()
    }

    /// A direction in cell `c`, uniform in solid angle for uniform `(u0, u1)` ∈ [0, 1)².
    pub fn sample(&self, c: usize, u0: f64, u1: f64) -> DVec3 {
        let (t, p) = self.split(c);
        let (a, b) = (t as f64 * self.d_theta(), (t + 1) as f64 * self.d_theta());
        let cos_t = a.cos() - u0 * (a.cos() - b.cos());
        let sin_t = (1.0 - cos_t * cos_t).max(0.0).sqrt();
        let phi = (p as f64 + u1) * self.d_phi();
        DVec3::new(sin_t * phi.cos(), sin_t * phi.sin(), cos_t)
    }

    /// The direction at the centre of cell `c` (mid-θ, mid-φ).
    pub fn center(&self, c: usize) -> DVec3 {
        let (t, p) = self.split(c);
        let theta = (t as f64 + 0.5) * self.d_theta();
        let phi = (p as f64 + 0.5) * self.d_phi();
        DVec3::new(
            theta.sin() * phi.cos(),
            theta.sin() * phi.sin(),
            theta.cos(),
        )
    }

    /// The four cells whose centres surround `w`, with bilinear weights in (θ, φ); φ wraps
    /// around, θ is clamped at the pole and at the horizon.
    pub fn neighbours(&self, w: DVec3) -> [(usize, f64); 4] {
        let (theta, phi) = Self::angles(w);
        let ft = (theta / self.d_theta() - 0.5).clamp(0.0, (self.n_theta - 1) as f64);
        let fp = phi / self.d_phi() - 0.5;
        let (t0, p0) = (ft.floor(), fp.floor());
        let (at, ap) = (ft - t0, fp - p0);
        let t0 = t0 as usize;
        let t1 = (t0 + 1).min(self.n_theta - 1);
        let n = self.n_phi as i64;
        let p0i = (p0 as i64).rem_euclid(n) as usize;
        let p1i = (p0 as i64 + 1).rem_euclid(n) as usize;
        [
            (t0 * self.n_phi + p0i, (1.0 - at) * (1.0 - ap)),
            (t0 * self.n_phi + p1i, (1.0 - at) * ap),
            (t1 * self.n_phi + p0i, at * (1.0 - ap)),
            (t1 * self.n_phi + p1i, at * ap),
        ]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn cells_tile_the_hemisphere() {
        let c = Cells {
            n_theta: 7,
            n_phi: 20,
        };
        let omega: f64 = (0..c.count()).map(|i| c.solid_angle(i)).sum();
        let proj: f64 = (0..c.count()).map(|i| c.projected(i)).sum();
        assert!((omega - 2.0 * PI).abs() < 1e-12 && (proj - PI).abs() < 1e-12);
        let basis: f64 = (0..c.count()).map(|i| c.basis_projected(i)).sum();
        assert!(
            (basis - PI).abs() < 1e-6,
            "the tents are a partition of unity: {basis}"
        );
        for i in 0..c.count() {
            for (u0, u1) in [(0.01, 0.02), (0.5, 0.5), (0.99, 0.98)] {
                assert_eq!(c.index_of(c.sample(i, u0, u1)), i);
            }
            assert_eq!(c.index_of(c.center(i)), i);
            let w: f64 = c.neighbours(c.center(i)).iter().map(|x| x.1).sum();
            assert!((w - 1.0).abs() < 1e-12);
        }
    }
}
