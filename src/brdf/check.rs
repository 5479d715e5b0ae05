//! A test harness for BRDFs: a χ² goodness-of-fit test of `sample` against `pdf`, and checks of
//! the sample weight, energy conservation (white furnace), reciprocity and numeric sanity.
//!
//! Every check takes a `&dyn Brdf`, an incident direction in the local frame and a seed, and is
//! deterministic. Materials that transmit are binned over the whole sphere; their reciprocity
//! carries the indices ([`reciprocity_eta_max_error`]) and their energy is counted in flux
//! ([`flux_furnace`]). Random numbers come from [`Pcg32`], independent uniform points (not the
//! renderer's low-discrepancy sampler, whose correlations would void the χ² statistics).
//!
//! The χ² test (design §3, as in Mitsuba 3 and pbrt-v4): directions are binned over (φ, cos θ),
//! bins of equal solid angle, with an odd number of cos θ bins on the full sphere so that no bin
//! edge sits at cos θ = 0. Expected counts come from integrating `pdf` over each bin with adaptive
//! tensor Gauss–Legendre quadrature (a bin that straddles the horizon is integrated in two parts, as
//! BRDF densities jump there). Calls of `sample` that return `None` form one more cell, whose
//! expected count is the density mass missing from the sphere (1 − ∫ pdf). Cells with an expected
//! count below 5 are pooled; the p-value is the upper tail of the χ² distribution. A test passes
//! when p ≥ the Šidák-corrected significance 1 − (1 − 0.01)^{1/n} for the n tests the caller
//! runs, and no sample failed outright: a returned sample whose reported pdf is not positive and
//! finite, whose `pdf()` is zero or differs from the reported pdf by more than
//! [`Chi2Config::pdf_tolerance`], whose weight is not finite or negative, or whose direction is
//! not a unit vector.
//!
//! The quadrature refines each bin until its quadrants agree to 0.01 / samples (absolute
//! probability, at most 12 levels), which resolves lobes down to α ≈ 0.05 on the default 51 × 100
//! grid; for sharper lobes raise [`Chi2Config::cos_bins`] / [`Chi2Config::phi_bins`] (the
//! χ² test also loses power when a whole lobe falls into a few bins).

// `!(x > 0.0)` is deliberate throughout: NaN must take the rejecting branch.

mod quadrature;
mod transmission;

use super::Brdf;
use crate::math::{Rgb, Vec2, Vec3};
use quadrature::integrate_bin;
pub use quadrature::integrate_sphere;
use statrs::function::gamma::checked_gamma_ur;
use std::f64::consts::PI;
pub use transmission::{flux_furnace, reciprocity_eta_max_error, transmitting_case};

/// The surface parameterization point passed to the BRDF in all checks.
const UV: Vec2 = Vec2::new(0.5, 0.5);

/// A small PCG32 generator (O'Neill's XSH-RR variant): independent uniform numbers for tests.
#[derive(Clone, Debug)]
pub struct Pcg32 {
    state: u64,
    inc: u64,
}

impl Pcg32 {
    /// A generator for `seed` on the stream `stream` (different streams are independent).
    pub fn new(seed: u64, stream: u64) -> Pcg32 {
        let mut r = Pcg32 {
            state: 0,
            inc: (stream << 1) | 1,
        };
        r.next_u32();
        r.state = r.state.wrapping_add(seed);
        r.next_u32();
        r
    }

    /// The next uniform 32-bit integer.
    pub fn next_u32(&mut self) -> u32 {
        let old = self.state;
        self.state = old
            .wrapping_mul(6_364_136_223_846_793_005)
            .wrapping_add(self.inc);
        let xorshifted = (((old >> 18) ^ old) >> 27) as u32;
        xorshifted.rotate_right((old >> 59) as u32)
    }

    /// A uniform f32 in [0, 1) (24 random bits).
    pub fn next_f32(&mut self) -> f32 {
        (self.next_u32() >> 8) as f32 * (1.0 / 16_777_216.0)
    }

    /// A uniform f64 in [0, 1) (53 random bits).
    pub fn next_f64(&mut self) -> f64 {
        let hi = (self.next_u32() as u64) << 21;
        let lo = (self.next_u32() >> 11) as u64;
        (hi | lo) as f64 * (1.0 / 9_007_199_254_740_992.0)
    }

    /// A uniform point of [0, 1)².
    pub fn next_2d(&mut self) -> Vec2 {
        Vec2::new(self.next_f32(), self.next_f32())
    }

    /// A uniform direction on the unit sphere.
    pub fn sphere(&mut self) -> Vec3 {
        let z = 1.0 - 2.0 * self.next_f64();
        let r = (1.0 - z * z).max(0.0).sqrt();
        let phi = 2.0 * PI * self.next_f64();
        Vec3::new((r * phi.cos()) as f32, (r * phi.sin()) as f32, z as f32)
    }

    /// A uniform direction on the upper hemisphere (z > 0).
    pub fn hemisphere(&mut self) -> Vec3 {
        loop {
            let w = self.sphere();
            if w.z != 0.0 {
                return Vec3::new(w.x, w.y, w.z.abs());
            }
        }
    }
}

/// A direction from spherical angles in degrees: `theta` from the normal, `phi` about it from +x.
pub fn direction(theta_deg: f64, phi_deg: f64) -> Vec3 {
    let (t, p) = (theta_deg.to_radians(), phi_deg.to_radians());
    Vec3::new(
        (t.sin() * p.cos()) as f32,
        (t.sin() * p.sin()) as f32,
        t.cos() as f32,
    )
}

/// `n` direction pairs around the mirror direction of a Beckmann surface of slope `m`: θi ≤ 60°
/// uniform in cos θi, the half vector from D(h) cos θh, θo ≤ 70° (a fixed seed: the same pairs
/// every call), for comparing a rough material against its microfacet limit.
pub fn beckmann_mirror_pairs(m: f64, n: usize) -> Vec<(glam::DVec3, glam::DVec3)> {
    use glam::DVec3;
    let mut rng = Pcg32::new(2024, 14);
    let cos_o = 70f64.to_radians().cos();
    let mut out = Vec::with_capacity(n);
    while out.len() < n {
        let ci = 1.0 - rng.next_f64() * (1.0 - 60f64.to_radians().cos());
        let pi = 2.0 * PI * rng.next_f64();
        let si = (1.0 - ci * ci).sqrt();
        let wi = DVec3::new(si * pi.cos(), si * pi.sin(), ci);
        let t2 = -m * m * (1.0 - rng.next_f64()).ln();
        let ph = 2.0 * PI * rng.next_f64();
        let ch = 1.0 / (1.0 + t2).sqrt();
        let sh = (1.0 - ch * ch).sqrt();
        let h = DVec3::new(sh * ph.cos(), sh * ph.sin(), ch);
        let wo = 2.0 * wi.dot(h) * h - wi;
        if wo.z >= cos_o {
            out.push((wi, wo));
        }
    }
    out
}

/// The Šidák-corrected significance level for `tests` independent tests at overall level `alpha`.
pub fn sidak_threshold(alpha: f64, tests: usize) -> f64 {
    -((-alpha).ln_1p() / tests.max(1) as f64).exp_m1()
}

/// The region of directions the χ² test bins.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Domain {
    /// The whole sphere, cos θ ∈ [−1, 1] (use an odd number of cos θ bins).
    Sphere,
    /// The upper hemisphere, cos θ ∈ [0, 1]; a sample below it fails the test.
    UpperHemisphere,
}

/// Settings of [`chi2_test_with`].
#[derive(Clone, Debug)]
pub struct Chi2Config {
    /// Number of `sample` calls.
    pub samples: usize,
    /// Seed of the random numbers.
    pub seed: u64,
    /// Bins along cos θ (odd on the full sphere, so no edge sits at cos θ = 0).
    pub cos_bins: usize,
    /// Bins along φ ∈ [0, 2π).
    pub phi_bins: usize,
    /// Region that is binned.
    pub domain: Domain,
    /// Cells with an expected count below this are pooled (5 is customary).
    pub min_expected: f64,
    /// Largest accepted relative difference between a sample's pdf and `pdf()` at its direction.
    pub pdf_tolerance: f64,
}

impl Default for Chi2Config {
    fn default() -> Chi2Config {
        Chi2Config {
            samples: 1_000_000,
            seed: 1,
            cos_bins: 51,
            phi_bins: 100,
            domain: Domain::Sphere,
            min_expected: 5.0,
            pdf_tolerance: 1e-3,
        }
    }
}

/// The outcome of a χ² test.
#[derive(Clone, Debug)]
pub struct Chi2Result {
    /// The χ² statistic over the pooled cells.
    pub chi2: f64,
    /// Degrees of freedom (pooled cells − 1).
    pub dof: usize,
    /// Probability of a statistic at least this large if `sample` follows `pdf`.
    pub p_value: f64,
    /// Number of `sample` calls.
    pub samples: usize,
    /// Fraction of `sample` calls that returned `None`.
    pub none_fraction: f64,
    /// ∫ pdf over the binned domain: ≤ 1, and 1 − the below-horizon loss for reflection models.
    pub pdf_integral: f64,
    /// Largest relative difference between a sample's pdf and `pdf()` at its direction.
    pub max_pdf_rel_error: f64,
    /// Number of samples that failed outright.
    pub bad_samples: usize,
    /// Descriptions of the first few outright failures.
    pub failures: Vec<String>,
}

impl Chi2Result {
    /// Whether the test passes at overall level 0.01 when the caller runs `tests` tests.
    pub fn passed(&self, tests: usize) -> bool {
        self.bad_samples == 0
            && self.failures.is_empty()
            && self.p_value >= sidak_threshold(0.01, tests)
    }

    /// A one-paragraph report, for assertion messages.
    pub fn summary(&self) -> String {
        let mut s = format!(
            "chi2 = {:.1}, dof = {}, p = {:.3e}, samples = {}, none = {:.4}, integral(pdf) = {:.6}, \
             max pdf rel error = {:.2e}, bad samples = {}",
            self.chi2,
            self.dof,
            self.p_value,
            self.samples,
            self.none_fraction,
            self.pdf_integral,
            self.max_pdf_rel_error,
            self.bad_samples
        );
        for f in &self.failures {
            s.push_str("\n  ");
            s.push_str(f);
        }
        s
    }
}

/// The χ² test with the default settings ([`Chi2Config::default`]), `samples` calls and `seed`.
pub fn chi2_test(brdf: &dyn Brdf, wi: Vec3, samples: usize, seed: u64) -> Chi2Result {
    chi2_test_with(
        brdf,
        wi,
        &Chi2Config {
            samples,
            seed,
            ..Chi2Config::default()
        },
    )
}

/// The χ² goodness-of-fit test of `brdf.sample` against `brdf.pdf` for the incident direction `wi`.
pub fn chi2_test_with(brdf: &dyn Brdf, wi: Vec3, cfg: &Chi2Config) -> Chi2Result {
    let grid = Grid::new(cfg);
    let mut h = histogram(brdf, wi, cfg, &grid);
    let n = cfg.samples as f64;
    let mass = expected_mass(brdf, wi, &grid, 0.01 / n.max(1.0));
    let integral: f64 = mass[..grid.none_cell()].iter().sum();
    let pooled = pool(&mass, &h.observed, n, cfg.min_expected);
    let (chi2, dof, p_value) = statistic(&pooled, &mut h.failures);
    Chi2Result {
        chi2,
        dof,
        p_value,
        samples: cfg.samples,
        none_fraction: h.observed[grid.none_cell()] as f64 / n.max(1.0),
        pdf_integral: integral,
        max_pdf_rel_error: h.max_pdf_err,
        bad_samples: h.bad,
        failures: h.failures,
    }
}

/// The χ² bins: `nz` bands of equal cos θ over the domain times `nphi` sectors of φ, plus one
/// cell for "no sample".
struct Grid {
    nz: usize,
    nphi: usize,
    zmin: f64,
    zmax: f64,
}

impl Grid {
    fn new(cfg: &Chi2Config) -> Grid {
        let (zmin, zmax) = match cfg.domain {
            Domain::Sphere => (-1.0, 1.0),
            Domain::UpperHemisphere => (0.0, 1.0),
        };
        Grid {
            nz: cfg.cos_bins.max(1),
            nphi: cfg.phi_bins.max(1),
            zmin,
            zmax,
        }
    }

    /// The index of the "no sample" cell (after the direction bins).
    fn none_cell(&self) -> usize {
        self.nz * self.nphi
    }

    /// The bin of a unit direction at or above `zmin`.
    fn cell(&self, wo: Vec3) -> usize {
        let z = wo.z as f64;
        let iz = (((z - self.zmin) / (self.zmax - self.zmin) * self.nz as f64) as usize)
            .min(self.nz - 1);
        let phi = (wo.y as f64).atan2(wo.x as f64).rem_euclid(2.0 * PI);
        let ip = ((phi / (2.0 * PI) * self.nphi as f64) as usize).min(self.nphi - 1);
        iz * self.nphi + ip
    }
}

/// The sampled histogram and what went wrong on the way.
struct Histogram {
    observed: Vec<u64>,
    max_pdf_err: f64,
    bad: usize,
    failures: Vec<String>,
}

/// Draws `cfg.samples` samples and bins them; a sample that is not a unit vector, has a bad pdf
/// or weight, disagrees with `pdf()` or falls below the domain is counted as bad (the first 8
/// are described) and not binned.
fn histogram(brdf: &dyn Brdf, wi: Vec3, cfg: &Chi2Config, grid: &Grid) -> Histogram {
    let mut h = Histogram {
        observed: vec![0u64; grid.none_cell() + 1],
        max_pdf_err: 0.0,
        bad: 0,
        failures: Vec::new(),
    };
    if brdf.is_delta() {
        h.failures
            .push("a delta BRDF has no density to test".into());
    }
    let mut rng = Pcg32::new(cfg.seed, 0x5851_f42d);
    for i in 0..cfg.samples {
        let u = rng.next_2d();
        let Some(s) = brdf.sample(wi, u, UV) else {
            h.observed[grid.none_cell()] += 1;
            continue;
        };
        match check_sample(brdf, wi, &s, cfg, grid, &mut h.max_pdf_err) {
            Ok(()) => h.observed[grid.cell(s.wo)] += 1,
            Err(why) => {
                h.bad += 1;
                if h.failures.len() < 8 {
                    h.failures.push(format!("sample {i} (u = {u}): {why}"));
                }
            }
        }
    }
    h
}

/// Why a sample is bad, if it is; tracks the largest relative pdf disagreement.
fn check_sample(
    brdf: &dyn Brdf,
    wi: Vec3,
    s: &super::BrdfSample,
    cfg: &Chi2Config,
    grid: &Grid,
    max_pdf_err: &mut f64,
) -> Result<(), String> {
    let wo = s.wo;
    if !wo.is_finite() || (wo.length() - 1.0).abs() > 1e-3 {
        return Err(format!("direction {wo} is not a unit vector"));
    }
    if !(s.pdf > 0.0 && s.pdf.is_finite()) {
        return Err(format!("wo = {wo}, reported pdf {}", s.pdf));
    }
    if !s.weight.is_finite() || s.weight.min_element() < 0.0 {
        return Err(format!("wo = {wo}, weight {}", s.weight));
    }
    let p = brdf.pdf(wi, wo, UV);
    if !(p > 0.0 && p.is_finite()) {
        return Err(format!("wo = {wo}, pdf() = {p} at a sampled direction"));
    }
    let err = (s.pdf as f64 - p as f64).abs() / (s.pdf.max(p) as f64);
    *max_pdf_err = max_pdf_err.max(err);
    if err > cfg.pdf_tolerance {
        return Err(format!("wo = {wo}, reported pdf {} but pdf() = {p}", s.pdf));
    }
    if (wo.z as f64) < grid.zmin {
        return Err(format!("wo = {wo} is below the binned domain"));
    }
    Ok(())
}

/// Each bin's probability from the integrated pdf (to `tol`); the "no sample" cell gets what
/// the bins leave of 1.
fn expected_mass(brdf: &dyn Brdf, wi: Vec3, grid: &Grid, tol: f64) -> Vec<f64> {
    let pdf = |w: Vec3| brdf.pdf(wi, w, UV) as f64;
    let dz = (grid.zmax - grid.zmin) / grid.nz as f64;
    let dphi = 2.0 * PI / grid.nphi as f64;
    let mut mass = vec![0.0f64; grid.none_cell() + 1];
    for iz in 0..grid.nz {
        let (z0, z1) = (grid.zmin + iz as f64 * dz, grid.zmin + (iz + 1) as f64 * dz);
        for ip in 0..grid.nphi {
            let (p0, p1) = (ip as f64 * dphi, (ip + 1) as f64 * dphi);
            mass[iz * grid.nphi + ip] = integrate_bin(&pdf, z0, z1, p0, p1, tol);
        }
    }
    let integral: f64 = mass[..grid.none_cell()].iter().sum();
    mass[grid.none_cell()] = (1.0 - integral).max(0.0);
    mass
}

/// (expected, observed) per cell, with the cells expected below `min_expected` pooled into one
/// (merged into the smallest regular cell when the pool is itself too small).
fn pool(mass: &[f64], observed: &[u64], n: f64, min_expected: f64) -> Vec<(f64, u64)> {
    let mut cells: Vec<(f64, u64)> = mass
        .iter()
        .map(|m| m * n)
        .zip(observed.iter().copied())
        .collect();
    cells.sort_by(|a, b| a.0.total_cmp(&b.0));
    let mut pooled: Vec<(f64, u64)> = Vec::new();
    let (mut pool_e, mut pool_o) = (0.0f64, 0u64);
    for &(e, o) in &cells {
        if e < min_expected {
            pool_e += e;
            pool_o += o;
        } else {
            pooled.push((e, o));
        }
    }
    if pool_e > 0.0 || pool_o > 0 {
        if pool_e < min_expected && !pooled.is_empty() {
            pooled[0].0 += pool_e;
            pooled[0].1 += pool_o;
        } else {
            pooled.push((pool_e, pool_o));
        }
    }
    pooled
}

/// The χ² statistic, its degrees of freedom and p-value; samples where the integrated pdf is
/// zero make it infinite (and are described).
fn statistic(pooled: &[(f64, u64)], failures: &mut Vec<String>) -> (f64, usize, f64) {
    let mut chi2 = 0.0;
    for &(e, o) in pooled {
        let d = o as f64 - e;
        if e > 0.0 {
            chi2 += d * d / e;
        } else if o > 0 {
            chi2 = f64::INFINITY;
            failures.push(format!("{o} samples fell where the integrated pdf is zero"));
        }
    }
    let dof = pooled.len().saturating_sub(1);
    let p_value = if dof == 0 || chi2 <= 0.0 {
        1.0
    } else if !chi2.is_finite() {
        0.0
    } else {
        checked_gamma_ur(dof as f64 / 2.0, chi2 / 2.0).unwrap_or(0.0)
    };
    (chi2, dof, p_value)
}

/// Checks that each sampled weight equals `eval · |cos θo| / pdf` within relative 1e-3 over `n`
/// samples; returns the largest relative difference, or a description of the first mismatch.
pub fn weight_matches_eval(brdf: &dyn Brdf, wi: Vec3, n: usize, seed: u64) -> Result<f64, String> {
    let mut rng = Pcg32::new(seed, 0xda3e_39cb);
    let mut worst = 0.0f64;
    for i in 0..n {
        let u = rng.next_2d();
        let Some(s) = brdf.sample(wi, u, UV) else {
            continue;
        };
        if brdf.is_delta() {
            continue;
        }
        let f = brdf.eval(wi, s.wo, UV);
        let expect = f.as_dvec3() * ((s.wo.z as f64).abs() / s.pdf as f64);
        let got = s.weight.as_dvec3();
        for c in 0..3 {
            let (a, b) = (got[c], expect[c]);
            let scale = a.abs().max(b.abs());
            let err = if scale > 0.0 {
                (a - b).abs() / scale
            } else {
                0.0
            };
            if !err.is_finite() || !a.is_finite() || !b.is_finite() {
                return Err(format!(
                    "sample {i} (u = {u}): weight {} vs eval·cos/pdf {expect}",
                    s.weight
                ));
            }
            if err > 1e-3 && (a - b).abs() > 1e-7 {
                return Err(format!(
                    "sample {i} (u = {u}): wo = {}, weight {} but eval·cos/pdf = {expect} (rel. error {err:.2e})",
                    s.wo, s.weight
                ));
            }
            worst = worst.max(err);
        }
    }
    Ok(worst)
}

/// The white-furnace estimate of the directional albedo: the mean sample weight over `n` calls
/// (`None` counts as zero), its largest channel; NaN if any weight is not finite.
pub fn white_furnace(brdf: &dyn Brdf, wi: Vec3, n: usize, seed: u64) -> f64 {
    let mut rng = Pcg32::new(seed, 0x94d0_49bb);
    let mut sum = glam::DVec3::ZERO;
    for _ in 0..n {
        if let Some(s) = brdf.sample(wi, rng.next_2d(), UV) {
            if !s.weight.is_finite() {
                return f64::NAN;
            }
            sum += s.weight.as_dvec3();
        }
    }
    (sum / n.max(1) as f64).max_element()
}

/// The largest relative difference |f(a, b) − f(b, a)| / max(f(a, b), f(b, a)) over `n` pairs of
/// directions above the horizon: half uniform, half near the mirror configuration.
pub fn reciprocity_max_error(brdf: &dyn Brdf, n: usize, seed: u64) -> f64 {
    let mut rng = Pcg32::new(seed, 0x2545_f491);
    let mut worst = 0.0f64;
    for i in 0..n {
        let a = rng.hemisphere();
        let b = if i % 2 == 0 {
            rng.hemisphere()
        } else {
            let spread = 0.2 * rng.next_f32();
            let m = Vec3::new(-a.x, -a.y, a.z) + spread * rng.sphere();
            match m.try_normalize() {
                Some(m) if m.z > 0.0 => m,
                _ => continue,
            }
        };
        let fab = brdf.eval(a, b, UV).as_dvec3();
        let fba = brdf.eval(b, a, UV).as_dvec3();
        for c in 0..3 {
            let scale = fab[c].abs().max(fba[c].abs());
            if !(fab[c].is_finite() && fba[c].is_finite()) {
                return f64::INFINITY;
            }
            if scale > 0.0 {
                worst = worst.max((fab[c] - fba[c]).abs() / scale);
            }
        }
    }
    worst
}

/// Checks that `eval`, `pdf` and `sample` are finite and non-negative for `wi` (any direction,
/// including grazing and below the horizon) over `n` random `wo` and sample points, plus the
/// corners of the sample square; returns a description of the first problem.
pub fn sanity_check(brdf: &dyn Brdf, wi: Vec3, n: usize, seed: u64) -> Result<(), String> {
    let mut rng = Pcg32::new(seed, 0x1405_7b7e);
    let top = 1.0 - f32::EPSILON / 2.0;
    let corners = [
        Vec2::ZERO,
        Vec2::new(0.0, top),
        Vec2::new(top, 0.0),
        Vec2::splat(top),
        Vec2::splat(0.5),
        Vec2::new(0.5, 0.0),
        Vec2::new(0.0, 0.5),
    ];
    for i in 0..n + corners.len() {
        let u = if i < corners.len() {
            corners[i]
        } else {
            rng.next_2d()
        };
        let wo = if i % 2 == 0 {
            rng.sphere()
        } else {
            rng.hemisphere()
        };
        let f = brdf.eval(wi, wo, UV);
        if !f.is_finite() || f.min_element() < 0.0 {
            return Err(format!("eval(wi = {wi}, wo = {wo}) = {f}"));
        }
        let p = brdf.pdf(wi, wo, UV);
        if !p.is_finite() || p < 0.0 {
            return Err(format!("pdf(wi = {wi}, wo = {wo}) = {p}"));
        }
        if let Some(s) = brdf.sample(wi, u, UV) {
            let ok_pdf = s.pdf > 0.0 && (s.pdf.is_finite() || brdf.is_delta());
            let ok_w = s.weight.is_finite() && s.weight.min_element() >= 0.0;
            let ok_wo = s.wo.is_finite() && (s.wo.length() - 1.0).abs() < 1e-3;
            if !(ok_pdf && ok_w && ok_wo) {
                return Err(format!(
                    "sample(wi = {wi}, u = {u}) = wo {}, weight {}, pdf {}",
                    s.wo, s.weight, s.pdf
                ));
            }
            if !brdf.is_delta() {
                let f = brdf.eval(wi, s.wo, UV);
                let p = brdf.pdf(wi, s.wo, UV);
                if !f.is_finite() || f.min_element() < 0.0 || !p.is_finite() || p <= 0.0 {
                    return Err(format!(
                        "at sampled wo = {} of wi = {wi}: eval {f}, pdf {p}",
                        s.wo
                    ));
                }
            }
        }
    }
    Ok(())
}

/// Samples with one BRDF but reports the density of another: a χ² test must reject it (used to
/// check that the tests have power).
pub struct Mismatched {
    /// The BRDF whose `sample` is used.
    pub sampler: super::BrdfRef,
    /// The BRDF whose `eval` and `pdf` are reported.
    pub density: super::BrdfRef,
}

impl Brdf for Mismatched {
    fn eval(&self, wi: Vec3, wo: Vec3, uv: Vec2) -> Rgb {
        self.density.eval(wi, wo, uv)
    }
    fn pdf(&self, wi: Vec3, wo: Vec3, uv: Vec2) -> f32 {
        self.density.pdf(wi, wo, uv)
    }
    fn sample(&self, wi: Vec3, u: Vec2, uv: Vec2) -> Option<super::BrdfSample> {
        let s = self.sampler.sample(wi, u, uv)?;
        let pdf = self.density.pdf(wi, s.wo, uv);
        (pdf > 0.0).then_some(super::BrdfSample { pdf, ..s })
    }
    fn albedo(&self, uv: Vec2) -> Rgb {
        self.density.albedo(uv)
    }
}
