//! The path loop: at each vertex, emission found by the ray (weighted by MIS against light
//! sampling), next-event estimation, and the BRDF-sampled continuation with Russian roulette.

use super::footprint::{uv_footprint, Cone};
use super::{surface_frame_with, Counters, Integrator, Kind, Strategy};
use crate::brdf::hit::HitBrdf;
use crate::brdf::{Brdf, Caps};
use crate::geometry::{spawn_ray, Hit, Ray};
use crate::light::select::{LightChoice, Selection, MAX_ESTIMATED};
use crate::math::sampler::Sampler;
use crate::math::sampling::power_heuristic;
use crate::math::{luminance, max_channel, Frame, Rgb, Vec2, Vec3};
use crate::scene::{Scene, NONE};
use crate::texture::footprint::Scope;

/// What MIS needs of the vertex the current ray left: its BRDF pdf for the ray, whether that
/// bounce was a delta one, its position and oriented geometric normal, whether it was lit from
/// both sides (a transmitting material), and the light-choice probabilities there.
struct PrevVertex<'s> {
    pdf: f32,
    delta: bool,
    p: Vec3,
    ng: Vec3,
    two_sided: bool,
    choice: LightChoice<'s>,
}

/// A surface vertex ready for shading: the hit, its material (and that material bound to the
/// vertex to the incident direction), geometric normal oriented towards the incident
/// direction, shading frame, and whether the material transmits (then the frame's z is the
/// front-side normal and directions on both sides count, see `surface_frame`).
struct Vertex<'a> {
    hit: Hit,
    brdf: &'a dyn Brdf,
    caps: Caps,
    bsdf: HitBrdf<'a>,
    ng: Vec3,
    frame: Frame,
    transmits: bool,
    /// Keeps the vertex's footprint current for its color lookups while it is shaded.
    _footprint: Scope,
}

impl Integrator {
    /// Radiance arriving along `ray`, a camera ray of one pixel's angle `spread` (radians: its
    /// ray cone, for footprints); `counters` gathers rays traced, frame fallbacks and levels of
    /// detail.
    pub fn li(
        &self,
        scene: &Scene,
        mut ray: Ray,
        spread: f32,
        sampler: &mut Sampler,
        counters: &mut Counters,
    ) -> Rgb {
        let max_depth = if self.max_depth < 0 {
            i32::MAX
        } else {
            self.max_depth
        };
        let mut l = Rgb::ZERO;
        let mut beta = Rgb::ONE;
        let mut depth = 0i32;
        let mut cone = Cone::camera(spread);
        let mut prev = PrevVertex {
            pdf: 0.0,
            delta: true,
            p: ray.o,
            ng: Vec3::Z,
            two_sided: false,
            choice: LightChoice::EMPTY,
        };
        loop {
            counters.rays += 1;
            let Some(hit) = scene.geometry.intersect(&ray) else {
                if let Some((le, w)) = self.environment_hit(scene, &ray, &prev) {
                    l += beta * le * w;
                }
                break;
            };
            if let Some((le, w)) = self.emitter_hit(scene, &ray, &hit, &prev) {
                l += beta * le * w;
            }
            if depth + 1 >= max_depth || (self.kind == Kind::Direct && !prev.delta) {
                break;
            }
            let Some(mut v) = self.vertex(scene, hit, &ray, &cone, counters) else {
                break; // a pure emitter: absorbs everything
            };
            // One 2D sample picks the light (from x, rescaled) and the point on it, so the
            // stratification of the pair carries over to every light.
            let u_nee = sampler.next_2d();
            if let Some(c) = self.next_event(scene, &v, u_nee, &mut prev.choice, counters) {
                l += beta * c;
            }
            let Some((weight, pdf, wo_world)) = Self::bounce(&mut v, sampler) else {
                break;
            };
            beta *= weight;
            prev.pdf = pdf;
            prev.delta = v.caps.has(Caps::DELTA);
            prev.p = v.hit.p;
            prev.ng = v.ng;
            prev.two_sided = v.transmits;
            if self.footprints {
                cone.bounce(v.hit.t, prev.delta, pdf);
            }
            // The offset follows the side of `wo_world`: through the surface for a refraction.
            ray = spawn_ray(v.hit.p, v.ng, wo_world);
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

    /// The MIS weight of emission found by a BRDF-sampled ray, given the light-sampling pdf of
    /// the same direction (light choice included), which is computed only when needed.
    fn emitter_weight(&self, prev: &PrevVertex<'_>, light_pdf: impl FnOnce() -> f32) -> f32 {
        if prev.delta {
            1.0
        } else if self.strategy == Strategy::Light {
            0.0
        } else if self.strategy == Strategy::Brdf {
            1.0
        } else {
            power_heuristic(prev.pdf, light_pdf())
        }
    }

    /// Radiance of the environment seen by a ray that left the scene, and its MIS weight.
    fn environment_hit(
        &self,
        scene: &Scene,
        ray: &Ray,
        prev: &PrevVertex<'_>,
    ) -> Option<(Rgb, f32)> {
        let env = scene.environment?;
        let light = &scene.lights[env as usize];
        let le = light.environment(ray.d);
        if le == Rgb::ZERO {
            return None;
        }
        let w = self.emitter_weight(prev, || {
            let lp = light.pdf_sided(
                &scene.geometry,
                prev.p,
                prev.ng,
                prev.two_sided,
                ray.d,
                Vec3::ZERO,
                Vec3::ZERO,
            );
            lp * prev.choice.prob(env as usize)
        });
        Some((le, w))
    }

    /// Emission of an area light the ray hit (when not zero), and its MIS weight.
    fn emitter_hit(
        &self,
        scene: &Scene,
        ray: &Ray,
        hit: &Hit,
        prev: &PrevVertex<'_>,
    ) -> Option<(Rgb, f32)> {
        let light_id = scene.shape_light[hit.shape as usize];
        if light_id == NONE {
            return None;
        }
        let light = &scene.lights[light_id as usize];
        let le = light.emitted(hit.ng, -ray.d);
        if le == Rgb::ZERO {
            return None;
        }
        let w = self.emitter_weight(prev, || {
            let lp = light.pdf(&scene.geometry, prev.p, prev.ng, ray.d, hit.p, hit.ng);
            lp * prev.choice.prob(light_id as usize)
        });
        Some((le, w))
    }

    /// The shading vertex at `hit` reached by a ray with cone `cone`, or `None` for a shape
    /// without a material.
    fn vertex<'a>(
        &self,
        scene: &'a Scene,
        mut hit: Hit,
        ray: &Ray,
        cone: &Cone,
        counters: &mut Counters,
    ) -> Option<Vertex<'a>> {
        let mat = scene.shape_material[hit.shape as usize];
        if mat == NONE {
            return None;
        }
        let brdf = &*scene.materials[mat as usize];
        let lod = match self.footprints {
            true => scene.shape_shading[hit.shape as usize].lod.as_deref(),
            false => None,
        };
        let footprint = match lod {
            Some(lod) if lod.colors => {
                scene.geometry.fill_uv(&mut hit);
                counters.lod.filtered += 1;
                Scope::set(uv_footprint(scene, &hit, ray.d, cone.width_at(hit.t)))
            }
            _ => Scope::none(),
        };
        let caps = scene.material_caps[mat as usize];
        let wi_world = -ray.d;
        let transmits = caps.has(Caps::TRANSMITS);
        let (ng, frame) = surface_frame_with(scene, &mut hit, caps, wi_world, false, counters);
        let wi = frame.to_local(wi_world);
        Some(Vertex {
            bsdf: HitBrdf::new(brdf, wi, hit.uv),
            hit,
            brdf,
            caps,
            ng,
            frame,
            transmits,
            _footprint: footprint,
        })
    }

    /// Next-event estimation at `v`: one light chosen with `u.x` (rescaled, then reused for the
    /// point on it), a shadow ray, MIS against BRDF sampling; `None` when nothing is added. `choice` receives the light-choice
    /// probabilities at `v` (the MIS weight of the next emitter hit needs them).
    fn next_event<'s>(
        &self,
        scene: &'s Scene,
        v: &Vertex,
        u: Vec2,
        choice: &mut LightChoice<'s>,
        counters: &mut Counters,
    ) -> Option<Rgb> {
        let use_brdf_hits = self.strategy != Strategy::Light;
        if v.caps.has(Caps::DELTA) || scene.lights.is_empty() || self.strategy == Strategy::Brdf {
            return None;
        }
        *choice = self.light_choice(scene, v, use_brdf_hits);
        let (idx, select_pdf, ux) = choice.choose(u.x)?;
        let light = &scene.lights[idx];
        let u = Vec2::new(ux, u.y);
        let ls = light.sample_sided(&scene.geometry, v.hit.p, v.ng, v.transmits, u)?;
        let wo = v.frame.to_local(ls.wi);
        let cos = if v.transmits {
            // Either side, when the frame and the geometry agree on which.
            if !(ls.wi.dot(v.hit.ng) * wo.z > 0.0) {
                return None;
            }
            wo.z.abs()
        } else {
            if !(ls.wi.dot(v.ng) > 0.0 && wo.z > 0.0) {
                return None;
            }
            wo.z
        };
        let (f, pdf) = v.bsdf.eval_with_pdf(wo);
        if f == Rgb::ZERO {
            return None;
        }
        counters.rays += 1;
        if scene.geometry.occluded(&ls.shadow) {
            return None;
        }
        Some(if light.is_delta() {
            f * cos * ls.li / select_pdf
        } else {
            let pl = ls.pdf * select_pdf;
            let w = if use_brdf_hits {
                power_heuristic(pl, pdf.unwrap_or_else(|| v.bsdf.pdf(wo)))
            } else {
                1.0
            };
            f * cos * ls.li * (w / pl)
        })
    }

    /// The light-choice probabilities at `v`: by estimated irradiance (non-diffuse BRDFs also
    /// weigh point lights by their reflectance towards them), or uniform.
    fn light_choice<'s>(
        &self,
        scene: &'s Scene,
        v: &Vertex,
        use_brdf_hits: bool,
    ) -> LightChoice<'s> {
        let brdf = v.brdf;
        // Only the per-point estimate (a few lights) weighs delta lights by the BRDF.
        let weighs_by_brdf = self.light_selection == Selection::Importance
            && scene.lights.len() <= MAX_ESTIMATED
            && !v.caps.has(Caps::DIFFUSE);
        let albedo = if weighs_by_brdf {
            luminance(brdf.albedo(v.hit.uv))
        } else {
            0.0
        };
        let response = |w: Vec3| {
            let f = v.bsdf.response(v.frame.to_local(w));
            (f * std::f32::consts::PI / albedo).min(1e6)
        };
        let response: Option<&dyn Fn(Vec3) -> f32> =
            (albedo > 0.0).then_some(&response as &dyn Fn(Vec3) -> f32);
        LightChoice::with_tree_sided(
            &scene.light_estimators,
            &scene.light_tree,
            v.hit.p,
            v.ng,
            v.transmits,
            self.light_selection,
            response,
            use_brdf_hits && v.caps.has(Caps::WHOLE_LOBE),
        )
    }

    /// Samples the BRDF at `v` for the continuation: (weight f·cos/pdf, pdf, world direction),
    /// or `None` when the path ends (no sample, or one on the wrong side of the geometric
    /// surface).
    fn bounce(v: &mut Vertex, sampler: &mut Sampler) -> Option<(Rgb, f32, Vec3)> {
        let bs = v.bsdf.sample(sampler.next_2d())?;
        let wo_world = v.frame.to_world(bs.wo);
        if v.transmits {
            // Reflected or refracted: the frame's side must be the geometry's, else light leaks.
            if !(wo_world.dot(v.hit.ng) * bs.wo.z > 0.0) || bs.weight == Rgb::ZERO {
                return None;
            }
        } else if wo_world.dot(v.ng) <= 0.0 || bs.weight == Rgb::ZERO {
            return None; // below the geometric surface: no transmission, no light leaks
        }
        Some((bs.weight, bs.pdf, wo_world))
    }
}
