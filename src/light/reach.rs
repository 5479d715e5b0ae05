//! Whether a light's emission reaches any shape: an area light facing away from everything, or
//! a spot aimed at nothing, lights nothing, and the loader says so instead of rendering a dark
//! scene without a word. The test sends up to [`RAYS`] stratified rays the way the light emits
//! (from points on an area light over its front hemisphere, from a spot through its cone) and
//! reports the light when none hits a shape other than its own. A scene with many lights shares
//! a budget of [`BUDGET`] rays between them (at least [`MIN_RAYS`] each), so loading stays fast.

use super::Light;
use crate::geometry::bvh::{Geometry, ShapeRef};
use crate::geometry::{spawn_ray, Ray};
use crate::math::sampling::{cosine_hemisphere, uniform_cone};
use crate::math::{Frame, Vec2};

/// Most rays sent per light.
pub const RAYS: usize = 1024;

/// Rays shared by all the checked lights of a scene.
pub const BUDGET: usize = 1 << 16;

/// Fewest rays sent per light.
pub const MIN_RAYS: usize = 16;

/// Rays sent per checked light when `lights` are in the scene (a square number).
pub fn rays_per_light(lights: &[Light]) -> usize {
    let checked = lights
        .iter()
        .filter(|l| matches!(l, Light::Area { .. } | Light::Spot { .. }))
        .count()
        .max(1);
    let side = ((BUDGET / checked).clamp(MIN_RAYS, RAYS) as f64).sqrt() as usize;
    side * side
}

/// The indices of the lights in `lights` none of whose [`rays_per_light`] rays hits a shape of
/// `geo`.
pub fn unreached(lights: &[Light], geo: &Geometry) -> Vec<usize> {
    let side = (rays_per_light(lights) as f64).sqrt() as usize;
    let grid = |k: usize| {
        // Two interleaved strata: (cell of the light's surface, direction).
        let (a, b) = (k % side, k / side);
        let u = Vec2::new(
            (a as f32 + 0.5) / side as f32,
            (b as f32 + 0.5) / side as f32,
        );
        let v = Vec2::new(
            ((a * 7 + b * 3) % side) as f32 / side as f32 + 0.5 / side as f32,
            ((a * 5 + b * 11) % side) as f32 / side as f32 + 0.5 / side as f32,
        );
        (u, v)
    };
    let hits_other =
        |ray: &Ray, own: Option<u32>| geo.intersect(ray).is_some_and(|h| Some(h.shape) != own);
    let mut out = Vec::new();
    for (i, light) in lights.iter().enumerate() {
        let reached = match light {
            Light::Area { shape, .. } => match geo.shapes[*shape as usize] {
                ShapeRef::Rect(r) => {
                    let rect = &geo.rects[r as usize];
                    let frame = Frame::from_normal(rect.n);
                    (0..side * side).any(|k| {
                        let (u, v) = grid(k);
                        let p = rect.point(2.0 * u.x - 1.0, 2.0 * u.y - 1.0);
                        let d = frame.to_world(cosine_hemisphere(v));
                        hits_other(&spawn_ray(p, rect.n, d), Some(*shape))
                    })
                }
                _ => true,
            },
            Light::Spot {
                position,
                to_local,
                cone,
                ..
            } => {
                let frame = Frame {
                    t: to_local.row(0),
                    b: to_local.row(1),
                    n: to_local.row(2),
                };
                (0..side * side).any(|k| {
                    let d = frame.to_world(uniform_cone(grid(k).0, cone.cos_cutoff));
                    hits_other(&Ray::new(*position, d), None)
                })
            }
            _ => true,
        };
        if !reached {
            out.push(i);
        }
    }
    out
}
