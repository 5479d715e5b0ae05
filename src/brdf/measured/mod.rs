//! `measured`: a measured BRDF read from a `.bsdf` file of the EPFL RGL material database
//! (Dupuy & Jakob 2018, "An Adaptive Parameterization for Efficient Material Acquisition and
//! Rendering"), rendered like Mitsuba 3's `measured` plugin.
//!
//! Parameters:
//! - `filename` (file name, required): the material file (RGB or spectral), relative to the
//!   scene's folder; `lustre watch` reloads the scene when it changes.
//!
//! The file (a Mitsuba tensor file, see [`tensor`]; the fields in `docs/measured.md` and
//! [`data`]) holds, per incident direction (θi, φi) of its grid, the distribution of visible
//! half vectors (VNDF) as a bilinear density over u_m = (√(2θm/π), (φm + π)/2π), and colour
//! values on a uniform n × n grid of the VNDF warp's *input* square: the measurement directions
//! are the images of that grid, so they cluster where the lobe is. Evaluating f(wi, wo) finds
//! the half vector m, its u_m, the point of the square the VNDF warp maps there (the warp's
//! inverse), and interpolates the colour there; with the `jacobian` flag set the colour is
//! multiplied by D(m) / (4 σ(wi)) (the tabulated NDF and projected area), which gives f · cos θo.
//! Sampling draws a point of the square from the `luminance` density, warps it through the VNDF
//! and reflects wi about the half vector; its density is luminance · vndf / |∂ω/∂u_m| with
//! |∂ω/∂u_m| = 2π² u_θ sin θm · 4 (wi · m). Between the incident grid's nodes every table is
//! interpolated linearly in (φi, θi), the warps as mixtures of the neighbouring slices (exactly
//! invertible). Files with at most two φi nodes are isotropic (φm is taken relative to φi, and
//! no tangent frame is needed); a φi range of 180° or 90° means the material is symmetric under
//! a half turn or under mirroring, and directions are folded into that range first.
//!
//! The material is one-sided: zero when either direction is below the surface.

pub mod data;
pub mod synth;
pub mod tensor;
pub mod warp;

use super::{Brdf, BrdfRef, BrdfSample};
use crate::math::{Rgb, Vec2, Vec3};
use crate::params::Params as Bag;
use crate::params::{Entry, Param, Type};
use anyhow::Result;
use data::Rgl;
use glam::DVec3;
use std::f64::consts::PI;
use std::path::Path;
use std::sync::Arc;
use warp::{Params, Table, Warp, Weights};

/// The registered plugin and its parameters.
pub const ENTRY: Entry<BrdfRef> = Entry {
    name: "measured",
    doc: "a measured BRDF from an RGL .bsdf file (Dupuy & Jakob 2018)",
    params: &[Param::required(
        "filename",
        Type::File,
        "the RGL material file (.bsdf, RGB or spectral)",
    )],
    example: r#"{ type = "measured", filename = "measured.bsdf" }"#,
    source: file!(),
    build,
};

/// Builds a [`Measured`] from its parameters.
pub fn build(p: &mut Bag) -> Result<BrdfRef> {
    let path = p.file_path("filename")?;
    let label = path
        .strip_prefix(p.dir())
        .unwrap_or(&path)
        .display()
        .to_string();
    let m = Measured::read(&path, &label).map_err(|e| p.error_at("filename", &format!("{e:#}")))?;
    Ok(Arc::new(m))
}

/// A measured material, ready to evaluate and sample.
pub struct Measured {
    description: String,
    ndf: Table,
    sigma: Table,
    vndf: Warp,
    luminance: Warp,
    rgb: Table,
    isotropic: bool,
    jacobian: bool,
    reduction: u32,
    albedo: Rgb,
}

/// u_θ of an elevation.
#[inline]
fn theta2u(theta: f64) -> f64 {
    (theta * (2.0 / PI)).max(0.0).sqrt()
}

/// u_φ of an azimuth in [−π, π].
#[inline]
fn phi2u(phi: f64) -> f64 {
    (phi + PI) * (0.5 / PI)
}

/// The elevation of a unit vector, accurate near the pole (2 asin(|w − z| / 2)).
#[inline]
fn elevation(w: DVec3) -> f64 {
    let d = (w.x * w.x + w.y * w.y + (w.z - 1.0) * (w.z - 1.0)).sqrt();
    2.0 * (0.5 * d).min(1.0).asin()
}

/// The unit vector of half-vector coordinates u_m, its azimuth shifted by `phi0`.
pub fn half_vector(u_m: [f64; 2], phi0: f64) -> DVec3 {
    let theta = u_m[0] * u_m[0] * (0.5 * PI);
    let phi = (2.0 * u_m[1] - 1.0) * PI + phi0;
    let (st, ct) = theta.sin_cos();
    let (sp, cp) = phi.sin_cos();
    DVec3::new(cp * st, sp * st, ct)
}

/// |∂ω/∂u_m|: solid angle per unit area of half-vector coordinates at u_θ and sin θm.
#[inline]
pub fn half_jacobian(u_theta: f64, sin_theta: f64) -> f64 {
    2.0 * PI * PI * u_theta * sin_theta
}

/// The incident direction's place in the tables.
struct Incident {
    /// The interpolation weights of the (φi, θi) slices.
    w: Weights,
    /// (u_θ, u_φ) of wi, for σ.
    u_wi: [f64; 2],
    /// φi.
    phi: f64,
}

impl Measured {
    /// Reads the file at `path`; errors name the file and what is wrong with it.
    pub fn open(path: &Path) -> Result<Measured> {
        Measured::read(path, &path.display().to_string())
    }

    /// Reads the file at `path`, calling it `label` in errors.
    pub fn read(path: &Path, label: &str) -> Result<Measured> {
        let bytes =
            std::fs::read(path).map_err(|e| anyhow::anyhow!("{label}: cannot read: {e}"))?;
        let t = tensor::TensorFile::parse(&bytes, label)?;
        let rgl = Rgl::from_tensor(&t, label)?;
        Ok(Measured::new(&rgl))
    }

    /// The material of checked tables.
    pub fn new(rgl: &Rgl) -> Measured {
        let incident = || Params::new(vec![rgl.phi_i.clone(), rgl.theta_i.clone()]);
        let n = rgl.n;
        let (vr, vc, vv) = &rgl.vndf;
        let mut m = Measured {
            description: rgl.description.clone(),
            ndf: Table::new(rgl.ndf.1, rgl.ndf.0, 1, Params::none(), rgl.ndf.2.clone()),
            sigma: Table::new(
                rgl.sigma.1,
                rgl.sigma.0,
                1,
                Params::none(),
                rgl.sigma.2.clone(),
            ),
            vndf: Warp::new(*vc, *vr, incident(), vv),
            luminance: Warp::new(n, n, incident(), &rgl.luminance),
            rgb: Table::new(n, n, 3, incident(), rgl.rgb()),
            isotropic: rgl.isotropic(),
            jacobian: rgl.jacobian,
            reduction: rgl.reduction().unwrap_or(1),
            albedo: Rgb::ZERO,
        };
        m.albedo = m.directional_albedo(Vec3::Z, 32);
        m
    }

    /// The file's description.
    pub fn description(&self) -> &str {
        &self.description
    }

    /// Bytes held by the tables.
    pub fn bytes(&self) -> usize {
        self.ndf.bytes()
            + self.sigma.bytes()
            + self.vndf.bytes()
            + self.luminance.bytes()
            + self.rgb.bytes()
    }

    /// The mean sample weight at `wi` over a stratified k × k grid of sample points.
    pub fn directional_albedo(&self, wi: Vec3, k: usize) -> Rgb {
        let mut sum = glam::DVec3::ZERO;
        for a in 0..k {
            for b in 0..k {
                let u = Vec2::new((a as f32 + 0.5) / k as f32, (b as f32 + 0.5) / k as f32);
                if let Some(s) = self.sample(wi, u, Vec2::ZERO) {
                    sum += s.weight.as_dvec3();
                }
            }
        }
        (sum / (k * k) as f64).as_vec3()
    }

    /// Signs (sx, sy) that fold a direction into the stored azimuth range (the same for wi and wo).
    fn fold(&self, wi: DVec3) -> (f64, f64) {
        let flip = |v: f64| if v >= 0.0 { -1.0 } else { 1.0 };
        match self.reduction {
            2 => (flip(wi.y), flip(wi.y)),
            4 => (flip(wi.x), flip(wi.y)),
            _ => (1.0, 1.0),
        }
    }

    fn incident(&self, wi: DVec3) -> Incident {
        let theta = elevation(wi);
        let phi = wi.y.atan2(wi.x);
        Incident {
            w: self.vndf.weights(&[phi, theta]),
            u_wi: [theta2u(theta), phi2u(phi)],
            phi,
        }
    }

    /// D(m) / (4 σ(wi)), or 1 for files without the `jacobian` flag.
    fn ndf_factor(&self, inc: &Incident, u_m: [f64; 2]) -> f64 {
        if !self.jacobian {
            return 1.0;
        }
        let one = Params::none().weights(&[]);
        let sigma = self.sigma.eval(inc.u_wi, &one, 0);
        let d = self.ndf.eval(u_m, &one, 0);
        if sigma > 0.0 {
            d / (4.0 * sigma)
        } else {
            0.0
        }
    }

    /// f(wi, wo) and the sampling density of wo, for unit vectors above the surface (zero
    /// otherwise).
    fn eval_pdf(&self, wi: DVec3, wo: DVec3, want_f: bool) -> (DVec3, f64) {
        if !(wi.z > 0.0 && wo.z > 0.0) {
            return (DVec3::ZERO, 0.0);
        }
        let (sx, sy) = self.fold(wi);
        let wi = DVec3::new(sx * wi.x, sy * wi.y, wi.z);
        let wo = DVec3::new(sx * wo.x, sy * wo.y, wo.z);
        let Some(m) = (wi + wo).try_normalize() else {
            return (DVec3::ZERO, 0.0);
        };
        let inc = self.incident(wi);
        let theta_m = elevation(m);
        let mut phi_m = m.y.atan2(m.x);
        if self.isotropic {
            phi_m -= inc.phi;
        }
        let uy = phi2u(phi_m);
        let u_m = [theta2u(theta_m), uy - uy.floor()];
        let Some((s, vndf_pdf)) = self.vndf.invert(u_m, &inc.w) else {
            return (DVec3::ZERO, 0.0);
        };
        let jac = half_jacobian(u_m[0], theta_m.sin()).max(1e-6) * 4.0 * wi.dot(m);
        let pdf = vndf_pdf * self.luminance.pdf(s, &inc.w) / jac;
        let pdf = if pdf.is_finite() && pdf > 0.0 {
            pdf
        } else {
            0.0
        };
        if !want_f {
            return (DVec3::ZERO, pdf);
        }
        let k = self.ndf_factor(&inc, u_m) / wo.z;
        let f = DVec3::new(
            self.rgb.eval(s, &inc.w, 0),
            self.rgb.eval(s, &inc.w, 1),
            self.rgb.eval(s, &inc.w, 2),
        ) * k;
        let f = if f.is_finite() {
            f.max(DVec3::ZERO)
        } else {
            DVec3::ZERO
        };
        (f, pdf)
    }
}

/// `v` in f64, normalized (zero when it has no length or is not finite).
fn unit(v: Vec3) -> DVec3 {
    v.as_dvec3().try_normalize().unwrap_or(DVec3::ZERO)
}

fn to_f32(v: f64) -> f32 {
    v.min(f32::MAX as f64) as f32
}

impl Brdf for Measured {
    fn eval(&self, wi: Vec3, wo: Vec3, _uv: Vec2) -> Rgb {
        let f = self.eval_pdf(unit(wi), unit(wo), true).0;
        f.min(DVec3::splat(f32::MAX as f64)).as_vec3()
    }

    fn pdf(&self, wi: Vec3, wo: Vec3, _uv: Vec2) -> f32 {
        to_f32(self.eval_pdf(unit(wi), unit(wo), false).1)
    }

    fn sample(&self, wi: Vec3, u: Vec2, _uv: Vec2) -> Option<BrdfSample> {
        let wi64 = unit(wi);
        if !(wi64.z > 0.0) {
            return None;
        }
        let (sx, sy) = self.fold(wi64);
        let wf = DVec3::new(sx * wi64.x, sy * wi64.y, wi64.z);
        let inc = self.incident(wf);
        let (s, _) = self.luminance.sample([u.x as f64, u.y as f64], &inc.w)?;
        let (u_m, _) = self.vndf.sample(s, &inc.w)?;
        let m = half_vector(u_m, if self.isotropic { inc.phi } else { 0.0 });
        let wo = 2.0 * wf.dot(m) * m - wf;
        if !(wo.z > 0.0) {
            return None;
        }
        let wo = DVec3::new(sx * wo.x, sy * wo.y, wo.z)
            .as_vec3()
            .try_normalize()?;
        if !(wo.z > 0.0) {
            return None;
        }
        // The density and value from the direction as returned, so they agree with pdf() and
        // eval() to rounding.
        let (f, pdf) = self.eval_pdf(wi64, unit(wo), true);
        let pdf32 = to_f32(pdf);
        if !(pdf32 > 0.0) {
            return None;
        }
        let weight = f * (wo.z as f64 / pdf);
        Some(BrdfSample {
            wo,
            weight: weight.min(DVec3::splat(f32::MAX as f64)).as_vec3(),
            pdf: pdf32,
        })
    }

    fn needs_frame(&self) -> bool {
        !self.isotropic
    }

    fn albedo(&self, _uv: Vec2) -> Rgb {
        self.albedo
    }
}
