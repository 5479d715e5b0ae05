//! Measured-material files made from an analytic model, the way the RGL pipeline turns a
//! measurement into one: from the microfacet normal distribution D it tabulates `ndf`, integrates
//! the projected area σ(w) = ∫ D(m) ⟨w·m⟩ dm (`sigma`), derives the visible-normal density
//! D(m) ⟨wi·m⟩ / σ(wi) per incident direction (`vndf`, in half-vector coordinates u_m with their
//! Jacobian), places the n × n "measurement" directions by warping a uniform grid through that
//! VNDF, and stores there the model's f · cos θo · 4σ(wi) / D(m) (`rgb`, with `jacobian` = 1) or
//! f · cos θo (`jacobian` = 0), and its luminance (`luminance`, the sampling density).
//!
//! Used by the tests and the docs' examples; any [`Brdf`] with its D works (for a microfacet
//! model, [`from_microfacet`]).

use super::data::{Colors, Rgl};
use super::warp::{Params, Warp};
use super::{half_jacobian, half_vector};
use crate::brdf::microfacet::Microfacet;
use crate::brdf::Brdf;
use crate::math::{luminance, Vec2};
use glam::DVec3;
use std::f64::consts::PI;

/// Resolutions and symmetry of a synthesized file.
#[derive(Clone, Debug)]
pub struct Layout {
    /// Incident elevations, evenly spaced over [0, `theta_max`].
    pub theta_i: usize,
    /// Largest incident elevation (radians).
    pub theta_max: f64,
    /// Incident azimuths, evenly spaced over the range the `reduction` implies, both ends
    /// included (ignored when `isotropic`: one azimuth, 0).
    pub phi_i: usize,
    /// Side of the VNDF grid (u_m).
    pub vndf: usize,
    /// Side of the colour and luminance grids (the warp's input square).
    pub n: usize,
    /// Side of the NDF and σ grids.
    pub ndf: usize,
    /// Midpoints per side of the quadrature for σ.
    pub quadrature: usize,
    /// Write an isotropic file (half-vector azimuths relative to φi).
    pub isotropic: bool,
    /// 1, 2 or 4: φi covers 360°, 180° (−180°…0°) or 90° (−180°…−90°).
    pub reduction: u32,
    /// Store f·cos θo · 4σ/D (true) or f·cos θo (false).
    pub jacobian: bool,
}

impl Default for Layout {
    fn default() -> Layout {
        Layout {
            theta_i: 12,
            theta_max: 85f64.to_radians(),
            phi_i: 25,
            vndf: 48,
            n: 32,
            ndf: 64,
            quadrature: 256,
            isotropic: false,
            reduction: 1,
            jacobian: true,
        }
    }
}

/// Evenly spaced values from `a` to `b` inclusive (just `a` for one value).
fn linspace(a: f64, b: f64, count: usize) -> Vec<f32> {
    (0..count)
        .map(|k| {
            let t = if count > 1 {
                k as f64 / (count - 1) as f64
            } else {
                0.0
            };
            (a + t * (b - a)) as f32
        })
        .collect()
}

/// Midpoint quadrature of the hemisphere in half-vector coordinates: (m, D(m) dω).
fn quadrature(ndf: &dyn Fn(DVec3) -> f64, k: usize) -> Vec<(DVec3, f64)> {
    let mut out = Vec::with_capacity(k * k);
    for a in 0..k {
        for b in 0..k {
            let u = [(a as f64 + 0.5) / k as f64, (b as f64 + 0.5) / k as f64];
            let m = half_vector(u, 0.0);
            let st = (1.0 - m.z * m.z).max(0.0).sqrt();
            out.push((m, ndf(m) * half_jacobian(u[0], st) / (k * k) as f64));
        }
    }
    out
}

/// σ(w) = ∫ D(m) max(0, w·m) dm by the quadrature.
fn projected_area(q: &[(DVec3, f64)], w: DVec3) -> f64 {
    q.iter().map(|(m, dw)| dw * w.dot(*m).max(0.0)).sum()
}

/// The file of `brdf` (f without the cosine, as Lustre evaluates it) whose normal distribution
/// is `ndf` (per solid angle, normalized so ∫ D cos θ = 1).
pub fn synthesize(
    brdf: &dyn Brdf,
    ndf: &dyn Fn(DVec3) -> f64,
    layout: &Layout,
    description: &str,
) -> Rgl {
    let q = quadrature(ndf, layout.quadrature);
    let grid_2d = |f: &dyn Fn(DVec3) -> f64| {
        let k = layout.ndf;
        let mut v = Vec::with_capacity(k * k);
        for j in 0..k {
            for i in 0..k {
                let u = [i as f64 / (k - 1) as f64, j as f64 / (k - 1) as f64];
                v.push(f(half_vector(u, 0.0)) as f32);
            }
        }
        (k, k, v)
    };
    let ndf_table = grid_2d(&|m| ndf(m));
    let sigma_table = grid_2d(&|w| projected_area(&q, w));
    let theta_i = linspace(0.0, layout.theta_max, layout.theta_i);
    let phi_i = if layout.isotropic {
        vec![0.0]
    } else {
        let r = layout.reduction.max(1) as f64;
        linspace(-PI, -PI + 2.0 * PI / r, layout.phi_i)
    };
    let (nv, n) = (layout.vndf, layout.n);
    let mut vndf = Vec::with_capacity(phi_i.len() * theta_i.len() * nv * nv);
    let mut rgb = Vec::with_capacity(phi_i.len() * theta_i.len() * 3 * n * n);
    let mut lum = Vec::with_capacity(phi_i.len() * theta_i.len() * n * n);
    for &phi in &phi_i {
        for &theta in &theta_i {
            let (phi, theta) = (phi as f64, theta as f64);
            let wi = DVec3::new(
                theta.sin() * phi.cos(),
                theta.sin() * phi.sin(),
                theta.cos(),
            );
            let sigma = projected_area(&q, wi);
            let phi0 = if layout.isotropic { phi } else { 0.0 };
            let start = vndf.len();
            for j in 0..nv {
                for i in 0..nv {
                    let u = [i as f64 / (nv - 1) as f64, j as f64 / (nv - 1) as f64];
                    let m = half_vector(u, phi0);
                    let st = (1.0 - m.z * m.z).max(0.0).sqrt();
                    let v = ndf(m) * wi.dot(m).max(0.0) / sigma * half_jacobian(u[0], st);
                    vndf.push(if v.is_finite() { v as f32 } else { 0.0 });
                }
            }
            let warp = Warp::new(nv, nv, Params::none(), &vndf[start..]);
            let one = Params::none().weights(&[]);
            let mut slice = vec![[0.0f32; 3]; n * n];
            for (k, value) in slice.iter_mut().enumerate() {
                let s = [
                    (k % n) as f64 / (n - 1) as f64,
                    (k / n) as f64 / (n - 1) as f64,
                ];
                let Some((u_m, _)) = warp.sample(s, &one) else {
                    continue;
                };
                let m = half_vector(u_m, phi0);
                let wo = 2.0 * wi.dot(m) * m - wi;
                let d = ndf(m);
                if !(wo.z > 1e-9 && d > 0.0) {
                    continue;
                }
                let f = brdf.eval(wi.as_vec3(), wo.as_vec3(), Vec2::ZERO).as_dvec3();
                let scale = if layout.jacobian {
                    wo.z * 4.0 * sigma / d
                } else {
                    wo.z
                };
                let c = f * scale;
                if c.is_finite() {
                    *value = c.as_vec3().to_array();
                }
            }
            for c in 0..3 {
                rgb.extend(slice.iter().map(|v| v[c]));
            }
            lum.extend(
                slice
                    .iter()
                    .map(|v| luminance(glam::Vec3::from_array(*v)).max(0.0)),
            );
        }
    }
    Rgl {
        description: description.to_string(),
        jacobian: layout.jacobian,
        theta_i,
        phi_i,
        ndf: ndf_table,
        sigma: sigma_table,
        vndf: (nv, nv, vndf),
        luminance: lum,
        n,
        colors: Colors::Rgb(rgb),
    }
}

/// The file of a microfacet model (its own D).
pub fn from_microfacet(mf: &Microfacet, layout: &Layout) -> Rgl {
    let description = format!(
        "synthetic {:?} microfacet, alpha_u = {}, alpha_v = {} (lustre)",
        mf.distribution, mf.alpha_u, mf.alpha_v
    );
    synthesize(mf, &|m| mf.d(m), layout, &description)
}

/// Writes the small anisotropic GGX file (αu = 0.1, αv = 0.3, a warm grey) that the plugin's
/// catalog example and the docs' examples name `measured.bsdf`.
pub fn write_example(path: &std::path::Path) -> anyhow::Result<()> {
    let mf = Microfacet::new(
        crate::brdf::microfacet::Distribution::Ggx,
        crate::brdf::microfacet::Shadowing::Separable,
        0.1,
        0.3,
        crate::math::Rgb::new(0.9, 0.8, 0.7),
    );
    let layout = Layout {
        theta_i: 6,
        phi_i: 9,
        vndf: 24,
        n: 16,
        ndf: 32,
        quadrature: 96,
        ..Layout::default()
    };
    from_microfacet(&mf, &layout).to_tensor().write(path)
}
