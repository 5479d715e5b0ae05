//! Adaptive Gauss–Legendre quadrature over (cos θ, φ) cells: the expected χ² bin masses and
//! the normalization of a density over the sphere or the upper hemisphere.

use super::Domain;
use crate::math::Vec3;
use std::f64::consts::PI;

/// 5-point Gauss–Legendre nodes and weights on [−1, 1].
const GL5: [(f64, f64); 5] = [
    (-0.906_179_845_938_664, 0.236_926_885_056_189_1),
    (-0.538_469_310_105_683, 0.478_628_670_499_366_5),
    (0.0, 0.568_888_888_888_888_9),
    (0.538_469_310_105_683, 0.478_628_670_499_366_5),
    (0.906_179_845_938_664, 0.236_926_885_056_189_1),
];

/// Tensor Gauss–Legendre estimate of ∫∫ f over the (cos θ, φ) rectangle (dω = dz dφ).
fn gauss_cell(f: &dyn Fn(Vec3) -> f64, z0: f64, z1: f64, p0: f64, p1: f64) -> f64 {
    let (zc, zh) = (0.5 * (z0 + z1), 0.5 * (z1 - z0));
    let (pc, ph) = (0.5 * (p0 + p1), 0.5 * (p1 - p0));
    let mut sum = 0.0;
    for &(xz, wz) in &GL5 {
        let z = zc + zh * xz;
        let r = (1.0 - z * z).max(0.0).sqrt();
        for &(xp, wp) in &GL5 {
            let phi = pc + ph * xp;
            let w = Vec3::new((r * phi.cos()) as f32, (r * phi.sin()) as f32, z as f32);
            sum += wz * wp * f(w);
        }
    }
    sum * zh * ph
}

/// Adaptive refinement: splits into quadrants until they agree with the parent within `tol`.
#[allow(clippy::too_many_arguments)]
fn adapt(
    f: &dyn Fn(Vec3) -> f64,
    z0: f64,
    z1: f64,
    p0: f64,
    p1: f64,
    whole: f64,
    tol: f64,
    depth: u32,
) -> f64 {
    let (zm, pm) = (0.5 * (z0 + z1), 0.5 * (p0 + p1));
    let quads = [
        (z0, zm, p0, pm),
        (zm, z1, p0, pm),
        (z0, zm, pm, p1),
        (zm, z1, pm, p1),
    ];
    let parts = quads.map(|(a, b, c, d)| gauss_cell(f, a, b, c, d));
    let sum: f64 = parts.iter().sum();
    const MIN_DEPTH: u32 = 1;
    const MAX_DEPTH: u32 = 12;
    if depth >= MAX_DEPTH || (depth >= MIN_DEPTH && (sum - whole).abs() <= tol) {
        return sum;
    }
    quads
        .iter()
        .zip(parts)
        .map(|(&(a, b, c, d), part)| adapt(f, a, b, c, d, part, 0.5 * tol, depth + 1))
        .sum()
}

/// ∫∫ f dz dφ over one bin to an absolute tolerance, split at the horizon z = 0 if it straddles it.
pub(super) fn integrate_bin(
    f: &dyn Fn(Vec3) -> f64,
    z0: f64,
    z1: f64,
    p0: f64,
    p1: f64,
    tol: f64,
) -> f64 {
    let one = |a: f64, b: f64, t: f64| adapt(f, a, b, p0, p1, gauss_cell(f, a, b, p0, p1), t, 0);
    if z0 < 0.0 && z1 > 0.0 {
        one(z0, 0.0, 0.5 * tol) + one(0.0, z1, 0.5 * tol)
    } else {
        one(z0, z1, tol)
    }
}

/// ∫ f dω over the sphere or upper hemisphere by adaptive quadrature on a 51 × 100 grid of
/// (cos θ, φ) cells, to about `tol` absolute (e.g. the normalization of a distribution).
pub fn integrate_sphere(f: &dyn Fn(Vec3) -> f64, domain: Domain, tol: f64) -> f64 {
    let (nz, nphi) = (51usize, 100usize);
    let (zmin, zmax) = match domain {
        Domain::Sphere => (-1.0, 1.0),
        Domain::UpperHemisphere => (0.0, 1.0),
    };
    let dz = (zmax - zmin) / nz as f64;
    let dphi = 2.0 * PI / nphi as f64;
    let cell_tol = tol / (nz * nphi) as f64;
    let mut sum = 0.0;
    for iz in 0..nz {
        let (z0, z1) = (zmin + iz as f64 * dz, zmin + (iz + 1) as f64 * dz);
        for ip in 0..nphi {
            sum += integrate_bin(
                f,
                z0,
                z1,
                ip as f64 * dphi,
                (ip + 1) as f64 * dphi,
                cell_tol,
            );
        }
    }
    sum
}
