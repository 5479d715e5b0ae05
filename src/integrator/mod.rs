//! Integrators: `path` (unidirectional path tracing with next-event estimation and MIS) and
//! `direct` (Whitted-style direct lighting, recursing only through delta BRDFs).
//!
//! Parameters (the scene's `integrator` table):
//! - `type` (`"path"` | `"direct"`, default `"path"`).
//! - `max_depth` (integer in [-1, 1048576], not 0; default -1 for `path`, as Mitsuba 3, and 16
//!   for `direct`'s specular chains): 1 = emitters only, 2 = direct light, -1 = unbounded.
//! - `rr_depth` (integer in [1, 1048576], default 5): depth from which Russian roulette may end
//!   paths.
//! - `strategy` (`"mis"` | `"brdf"` | `"light"`, default `"mis"`): which direct-light sampling
//!   strategies are used (for benchmarks).
//! - `light_selection` (`"importance"` | `"uniform"`, default `"importance"`): how next-event
//!   estimation picks a light: by its estimated irradiance at the shading point (with a uniform
//!   share), or uniformly as Mitsuba 3 does.

pub mod aov;

use crate::brdf::Brdf;
use crate::framemap::perturb;
use crate::geometry::{spawn_ray, Hit, Ray};
use crate::light::select::{LightChoice, Selection};
use crate::math::sampler::Sampler;
use crate::math::sampling::power_heuristic;
use crate::math::{luminance, max_channel, Frame, Rgb, Vec3};
use crate::params::Params;
use crate::params::{Entry, Param, Range, Registry};
use crate::scene::shading::{ShapeShading, Tangent};
use crate::scene::Scene;
use anyhow::Result;

/// Per-thread event counts, summed into the render statistics.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Counters {
    /// Rays traced (camera, bounce and shadow).
    pub rays: u64,
    /// Shading frames that were degenerate (bad tangent or frame-map value) and fell back.
    pub frame_fallbacks: u64,
}

impl std::ops::AddAssign for Counters {
    fn add_assign(&mut self, o: Counters) {
        self.rays += o.rays;
        self.frame_fallbacks += o.frame_fallbacks;
    }
}

/// The shading frame at a hit: the plain frame (tangent from ∂p/∂u or the shape's override,
/// Gram–Schmidt against the shading normal), then the shape's frame map. Degenerate inputs fall
/// back to a valid frame and are counted.
pub fn shading_frame(
    shading: &ShapeShading,
    hit: &Hit,
    ns: Vec3,
    counters: &mut Counters,
) -> Frame {
    let tangent = match shading.tangent {
        Tangent::Fixed(t) => t,
        _ => hit.dpdu,
    };
    let mut plain = Frame::from_tangent_normal(tangent, ns).unwrap_or_else(|| {
        counters.frame_fallbacks += 1;
        Frame::from_normal(ns)
    });
    if let Tangent::Angle(a) = shading.tangent {
        let (s, c) = a.sin_cos();
        let t = plain.t * c + plain.b * s;
        if t.is_finite() {
            plain = Frame {
                t,
                b: plain.n.cross(t),
                n: plain.n,
            };
        } else {
            // An angle beyond f32 (`tangent = 1e39` degrees) has no sine: keep the plain frame.
            counters.frame_fallbacks += 1;
        }
    }
    match &shading.frame_map {
        None => plain,
        Some(map) => {
            let (t, n) = map.eval(hit.uv, hit.p);
            perturb(&plain, t, n).unwrap_or_else(|| {
                counters.frame_fallbacks += 1;
                plain
            })
        }
    }
}

/// The oriented geometric normal and the shading frame at `hit` seen from `wi_world` (two-sided
/// shading: both normals face the viewer). The full frame (tangent, frame map) is built only when
/// the material or the shape needs it, or when `full` asks for it (AOVs); uvs likewise.
pub(crate) fn surface_frame(
    scene: &Scene,
    hit: &mut Hit,
    brdf: &dyn Brdf,
    wi_world: Vec3,
    full: bool,
    counters: &mut Counters,
) -> (Vec3, Frame) {
    let shading = &scene.shape_shading[hit.shape as usize];
    let needs_frame = full || brdf.needs_frame() || shading.maps_frame();
    if full || brdf.needs_uv() || shading.maps_frame() {
        scene.geometry.fill_uv(hit);
    } else if needs_frame {
        scene.geometry.fill_tangent(hit);
    }
    let (mut ng, mut ns) = (hit.ng, hit.ns);
    if wi_world.dot(ng) < 0.0 {
        ng = -ng;
        ns = -ns;
    }
    if wi_world.dot(ns) <= 0.0 {
        ns = ng;
    }
    let frame = if needs_frame {
        shading_frame(shading, hit, ns, counters)
    } else {
        Frame::from_normal(ns)
    };
    (ng, frame)
}

/// Which light transport to compute.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Kind {
    /// Full global illumination.
    Path,
    /// Direct light only, plus perfect specular chains.
    Direct,
}

/// Integrator settings.
#[derive(Clone, Copy, Debug)]
pub struct Integrator {
    /// Path or direct.
    pub kind: Kind,
    /// Longest path, counted as Mitsuba 3 does: 1 = emitters only, 2 = direct light, −1 = unbounded.
    pub max_depth: i32,
    /// Depth from which Russian roulette may end paths.
    pub rr_depth: i32,
    /// Which sampling strategies next-event/BRDF sampling use (for benchmarks).
    pub strategy: Strategy,
    /// How next-event estimation picks a light.
    pub light_selection: Selection,
}

/// Sampling strategy for direct light.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Strategy {
    /// Light sampling and BRDF sampling combined by the power heuristic.
    Mis,
    /// BRDF sampling only (emitters found by hitting them).
    Brdf,
    /// Light sampling only (emitters hit by BRDF rays add nothing, except from delta BRDFs).
    Light,
}

const DEPTH: Range = Range::closed(-1.0, (1 << 20) as f64);
const RR_DEPTH: Param = Param::integer(
    "rr_depth",
    Range::closed(1.0, (1 << 20) as f64),
    5,
    "depth from which Russian roulette may end paths",
);
const STRATEGY: Param = Param::choice(
    "strategy",
    &["mis", "brdf", "light"],
    "direct-light sampling: both strategies by MIS, BRDF sampling only, light sampling only",
);
const LIGHT_SELECTION: Param = Param::choice(
    "light_selection",
    &["importance", "uniform"],
    "how next-event estimation picks a light: by its estimated irradiance at the point (with a uniform share), or uniformly",
);

/// Every integrator, by scene name (the scene's `integrator` table; the default is `path`).
pub static INTEGRATORS: Registry<Integrator> = Registry {
    kind: crate::params::Kind::Integrator,
    common: &[],
    entries: &[
        Entry {
            name: "path",
            doc: "unidirectional path tracing with next-event estimation and MIS",
            params: &[
                Param::integer(
                    "max_depth",
                    DEPTH,
                    -1,
                    "longest path as in Mitsuba 3: 1 = emitters only, 2 = direct light, -1 = unbounded (not 0)",
                ),
                RR_DEPTH,
                STRATEGY,
                LIGHT_SELECTION,
            ],
            example: r#"{ type = "path", max_depth = 6 }"#,
            source: file!(),
            build: |p| Integrator::read(p, Kind::Path),
        },
        Entry {
            name: "direct",
            doc: "Whitted-style direct lighting, recursing only through delta BRDFs",
            params: &[
                Param::integer(
                    "max_depth",
                    DEPTH,
                    16,
                    "longest specular chain, counted as for path (-1 = unbounded, not 0)",
                ),
                RR_DEPTH,
                STRATEGY,
                LIGHT_SELECTION,
            ],
            example: r#"{ type = "direct" }"#,
            source: file!(),
            build: |p| Integrator::read(p, Kind::Direct),
        },
    ],
};

impl Integrator {
    /// Builds the integrator named by the bag's `type` (default `"path"`), see [`INTEGRATORS`].
    pub fn from_params(p: &mut Params) -> Result<Integrator> {
        INTEGRATORS.build(p, Some("path"))
    }

    fn read(p: &mut Params, kind: Kind) -> Result<Integrator> {
        let max_depth = p.integer("max_depth")? as i32;
        if max_depth == 0 {
            return Err(p.invalid("max_depth", "0"));
        }
        let rr_depth = p.integer("rr_depth")? as i32;
        let strategy = match p.choice("strategy")?.as_str() {
            "mis" => Strategy::Mis,
            "brdf" => Strategy::Brdf,
            _ => Strategy::Light,
        };
        let light_selection = match p.choice("light_selection")?.as_str() {
            "uniform" => Selection::Uniform,
            _ => Selection::Importance,
        };
        Ok(Integrator {
            kind,
            max_depth,
            rr_depth,
            strategy,
            light_selection,
        })
    }

    /// Radiance arriving along `ray`; `counters` gathers rays traced and frame fallbacks.
    pub fn li(
        &self,
        scene: &Scene,
        mut ray: Ray,
        sampler: &mut Sampler,
        counters: &mut Counters,
    ) -> Rgb {
        let geo = &scene.geometry;
        let n_lights = scene.lights.len();
        let max_depth = if self.max_depth < 0 {
            i32::MAX
        } else {
            self.max_depth
        };
        let mut l = Rgb::ZERO;
        let mut beta = Rgb::ONE;
        let mut depth = 0i32;
        // The previous vertex: BRDF pdf of the current ray, whether it was a delta bounce, its
        // position and oriented geometric normal (for the light pdf in MIS).
        let mut prev_pdf = 0.0f32;
        let mut prev_delta = true;
        let mut prev_p = ray.o;
        let mut prev_ng = Vec3::Z;
        // The light-choice probabilities at the previous vertex (for the light pdf in MIS).
        let mut prev_choice = LightChoice::EMPTY;
        let direct_only = self.kind == Kind::Direct;
        let use_brdf_hits = self.strategy != Strategy::Light;
        let use_nee = self.strategy != Strategy::Brdf;

        loop {
            counters.rays += 1;
            let Some(mut hit) = geo.intersect(&ray) else {
                if let Some(env) = scene.environment {
                    let light = &scene.lights[env as usize];
                    if let crate::light::Light::Constant { radiance } = light {
                        let w = if prev_delta {
                            1.0
                        } else if !use_brdf_hits {
                            0.0
                        } else if !use_nee {
                            1.0
                        } else {
                            let lp = light.pdf(geo, prev_p, prev_ng, ray.d, Vec3::ZERO, Vec3::ZERO);
                            power_heuristic(prev_pdf, lp * prev_choice.prob(env as usize))
                        };
                        l += beta * *radiance * w;
                    }
                }
                break;
            };

            // Emission from an area light that was hit.
            let light_id = scene.shape_light[hit.shape as usize];
            if light_id != u32::MAX {
                let light = &scene.lights[light_id as usize];
                let le = light.emitted(hit.ng, -ray.d);
                if le != Rgb::ZERO {
                    let w = if prev_delta {
                        1.0
                    } else if !use_brdf_hits {
                        0.0
                    } else if !use_nee {
                        1.0
                    } else {
                        let lp = light.pdf(geo, prev_p, prev_ng, ray.d, hit.p, hit.ng);
                        power_heuristic(prev_pdf, lp * prev_choice.prob(light_id as usize))
                    };
                    l += beta * le * w;
                }
            }
            if depth + 1 >= max_depth || (direct_only && !prev_delta) {
                break;
            }
            let mat = scene.shape_material[hit.shape as usize];
            if mat == u32::MAX {
                break; // a pure emitter: absorbs everything
            }
            let brdf = &*scene.materials[mat as usize];
            let wi_world = -ray.d;
            let (ng, frame) = surface_frame(scene, &mut hit, brdf, wi_world, false, counters);
            let wi = frame.to_local(wi_world);
            let is_delta = brdf.is_delta();

            // Next-event estimation.
            // One 2D sample picks the light (from x, rescaled) and the point on it, so the
            // stratification of the pair carries over to every light.
            let u_nee = sampler.next_2d();
            let chosen = if !is_delta && n_lights > 0 && use_nee {
                // Non-diffuse BRDFs weight point lights by their reflectance towards them.
                let weighs_by_brdf =
                    self.light_selection == Selection::Importance && !brdf.is_diffuse();
                let albedo = if weighs_by_brdf {
                    luminance(brdf.albedo(hit.uv))
                } else {
                    0.0
                };
                let response = |w: Vec3| {
                    let f = luminance(brdf.eval(wi, frame.to_local(w), hit.uv));
                    (f * std::f32::consts::PI / albedo).min(1e6)
                };
                let response: Option<&dyn Fn(Vec3) -> f32> =
                    (albedo > 0.0).then_some(&response as &dyn Fn(Vec3) -> f32);
                prev_choice = LightChoice::at(
                    &scene.light_estimators,
                    hit.p,
                    ng,
                    self.light_selection,
                    response,
                    use_brdf_hits && brdf.samples_whole_lobe(),
                );
                prev_choice.choose(u_nee.x)
            } else {
                None
            };
            if let Some((idx, select_pdf, ux)) = chosen {
                let u_pos = crate::math::Vec2::new(ux, u_nee.y);
                let light = &scene.lights[idx];
                if let Some(ls) = light.sample(geo, hit.p, ng, u_pos) {
                    let wo = frame.to_local(ls.wi);
                    if ls.wi.dot(ng) > 0.0 && wo.z > 0.0 {
                        let f = brdf.eval(wi, wo, hit.uv);
                        if f != Rgb::ZERO {
                            counters.rays += 1;
                            if !geo.occluded(&ls.shadow) {
                                let contrib = if light.is_delta() {
                                    f * wo.z * ls.li / select_pdf
                                } else {
                                    let pl = ls.pdf * select_pdf;
                                    let w = if use_brdf_hits {
                                        power_heuristic(pl, brdf.pdf(wi, wo, hit.uv))
                                    } else {
                                        1.0
                                    };
                                    f * wo.z * ls.li * (w / pl)
                                };
                                l += beta * contrib;
                            }
                        }
                    }
                }
            }

            // Continue the path by sampling the BRDF.
            let u_brdf = sampler.next_2d();
            let Some(bs) = brdf.sample(wi, u_brdf, hit.uv) else {
                break;
            };
            let wo_world = frame.to_world(bs.wo);
            if wo_world.dot(ng) <= 0.0 || bs.weight == Rgb::ZERO {
                break; // below the geometric surface: no transmission, no light leaks
            }
            beta *= bs.weight;
            prev_pdf = bs.pdf;
            prev_delta = is_delta;
            prev_p = hit.p;
            prev_ng = ng;
            ray = spawn_ray(hit.p, ng, wo_world);
            depth += 1;

            if depth >= self.rr_depth {
                let q = max_channel(beta).min(0.95);
                if sampler.next_1d() >= q {
                    break;
                }
                beta /= q;
            }
        }
        l
    }
}
