//! AOVs (arbitrary output variables): surface quantities at the first hit of each camera ray,
//! averaged over the pixel's samples like the image, so a user can see the frame field and the
//! color maps a scene scripted. Vectors are world space; misses are zero.

use super::{surface_frame, Counters};
use crate::geometry::Ray;
use crate::math::Rgb;
use crate::params::suggest;
use crate::scene::Scene;
use anyhow::{bail, Result};

/// One output variable.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Aov {
    /// The shading tangent (after the tangent override and the frame map).
    Tangent,
    /// The shading binormal, normal × tangent.
    Binormal,
    /// The shading normal (after the frame map), facing the camera.
    Normal,
    /// The surface parameterization, (u, v, 0).
    Uv,
    /// The material's albedo at the hit (color maps included).
    Albedo,
    /// Distance along the camera ray, in all three channels.
    Depth,
    /// The hit point.
    Position,
}

/// Every AOV by its command-line name.
pub const AOVS: &[(&str, Aov)] = &[
    ("tangent", Aov::Tangent),
    ("binormal", Aov::Binormal),
    ("normal", Aov::Normal),
    ("uv", Aov::Uv),
    ("albedo", Aov::Albedo),
    ("depth", Aov::Depth),
    ("position", Aov::Position),
];

impl Aov {
    /// The command-line name.
    pub fn name(self) -> &'static str {
        AOVS.iter()
            .find(|(_, a)| *a == self)
            .map(|(n, _)| *n)
            .unwrap_or("aov")
    }

    /// Parses a comma-separated list (`tangent,normal,uv,albedo`); repeats are dropped.
    pub fn parse_list(s: &str) -> Result<Vec<Aov>> {
        let names: Vec<&str> = AOVS.iter().map(|(n, _)| *n).collect();
        let mut out = Vec::new();
        for name in s.split(',').map(str::trim).filter(|n| !n.is_empty()) {
            let Some((_, a)) = AOVS.iter().find(|(n, _)| *n == name) else {
                bail!("--aov: unknown AOV {name:?}{}", suggest(name, &names));
            };
            if !out.contains(a) {
                out.push(*a);
            }
        }
        if out.is_empty() {
            bail!(
                "--aov: expected a comma-separated list of {}",
                names.join(", ")
            );
        }
        Ok(out)
    }
}

/// Writes the value of each of `aovs` at the first hit of `ray` into `out` (zero on a miss).
pub fn eval(scene: &Scene, ray: &Ray, aovs: &[Aov], out: &mut [Rgb], counters: &mut Counters) {
    counters.rays += 1;
    out.fill(Rgb::ZERO);
    let Some(mut hit) = scene.geometry.intersect(ray) else {
        return;
    };
    let mat = scene.shape_material[hit.shape as usize];
    let grey = crate::brdf::lambert::Lambert {
        reflectance: Rgb::ZERO.into(),
    };
    let brdf: &dyn crate::brdf::Brdf = if mat == u32::MAX {
        &grey // emitters without a material: black, but still a surface with a frame
    } else {
        &*scene.materials[mat as usize]
    };
    let (_, frame) = surface_frame(scene, &mut hit, brdf, -ray.d, true, counters);
    for (o, a) in out.iter_mut().zip(aovs) {
        *o = match a {
            Aov::Tangent => frame.t,
            Aov::Binormal => frame.b,
            Aov::Normal => frame.n,
            Aov::Uv => Rgb::new(hit.uv.x, hit.uv.y, 0.0),
            Aov::Albedo => brdf.albedo(hit.uv),
            Aov::Depth => Rgb::splat(hit.t),
            Aov::Position => hit.p,
        };
        if !o.is_finite() {
            *o = Rgb::ZERO;
        }
    }
}
