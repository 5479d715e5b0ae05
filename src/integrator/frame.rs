//! Shading frames at a hit: the plain frame (tangent override, Gram–Schmidt), the frame map on
//! top, and the orientation (two-sided, or front-side for transmitting materials); isotropic
//! materials get only a normal.

use super::Counters;
use crate::brdf::{Brdf, Caps};
use crate::framemap::perturb;
use crate::geometry::Hit;
use crate::math::{Frame, Vec3};
use crate::scene::shading::{ShapeShading, Tangent};
use crate::scene::Scene;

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

/// The oriented geometric normal and the shading frame at `hit` seen from `wi_world`. The
/// returned geometric normal always faces `wi_world` (for ray offsets and light culling). The
/// frame's normal depends on the material:
/// - a material that does not [transmit](Brdf::transmits) is two-sided: the shading normal is
///   turned to face the viewer too (and replaced by the geometric normal when it still faces
///   away), so `wi.z > 0` in the frame;
/// - a material that transmits keeps the shape's front-side shading normal `hit.ns` (the side
///   of `hit.ng`, the exterior), replaced by the front geometric normal `hit.ng` where `wi_world`
///   sees the two on different sides; so in the frame the sign of `wi.z` is the side of
///   `wi_world` against `hit.ng`: `wi.z < 0` means the path arrives from inside.
///
/// Callers of a transmitting material accept a direction `wo` on either side when the sign of
/// `wo.z` equals the sign of its world direction against `hit.ng`. The full frame (tangent,
/// frame map) is built only when the material or the shape needs it, or when `full` asks for it
/// (AOVs); uvs likewise.
pub(crate) fn surface_frame(
    scene: &Scene,
    hit: &mut Hit,
    brdf: &dyn Brdf,
    wi_world: Vec3,
    full: bool,
    counters: &mut Counters,
) -> (Vec3, Frame) {
    surface_frame_with(scene, hit, Caps::of(brdf), wi_world, full, counters)
}

/// [`surface_frame`] with the material's capabilities already known (the path loop reads them
/// from [`Scene::material_caps`]).
#[inline]
pub(crate) fn surface_frame_with(
    scene: &Scene,
    hit: &mut Hit,
    caps: Caps,
    wi_world: Vec3,
    full: bool,
    counters: &mut Counters,
) -> (Vec3, Frame) {
    let shading = &scene.shape_shading[hit.shape as usize];
    let transmits = caps.has(Caps::TRANSMITS);
    let needs_frame = full || caps.has(Caps::NEEDS_FRAME) || shading.maps_frame();
    if full || caps.has(Caps::NEEDS_UV) || shading.maps_frame() {
        scene.geometry.fill_uv(hit);
    } else if needs_frame {
        scene.geometry.fill_tangent(hit);
    }
    let (mut ng, mut ns) = (hit.ng, hit.ns);
    if transmits {
        let side = wi_world.dot(ng);
        if !(side * wi_world.dot(ns) > 0.0) {
            ns = ng;
        }
        if side < 0.0 {
            ng = -ng;
        }
    } else {
        if wi_world.dot(ng) < 0.0 {
            ng = -ng;
            ns = -ns;
        }
        if wi_world.dot(ns) <= 0.0 {
            ns = ng;
        }
    }
    let frame = if needs_frame {
        shading_frame(shading, hit, ns, counters)
    } else {
        Frame::from_normal(ns)
    };
    (ng, frame)
}
