//! Light paths through a tile: light arrives from above along −wi, uniformly over the tile's
//! area (each path carries an equal share of the power falling on one period), bounces by each
//! hit material's own sampling (shadowing, masking and interreflection are the tracer's), and
//! leaves above (reflected), below (transmitted), or is lost: absorbed, ended by Russian
//! roulette, past `max_depth` bounces, or running along the surface for too many cells.

use super::tile::{Tile, Trace};
use crate::brdf::hit::HitBrdf;
use crate::geometry::offset_origin;
use crate::integrator::{surface_frame, Counters};
use crate::math::sampler::Sampler;
use crate::math::{max_channel, Rgb, Vec3};
use crate::scene::NONE;

/// Bounces after which Russian roulette may end a path. Its survival probability is the
/// path's largest channel of throughput, capped at 1, so a survivor's weight never exceeds 1: a
/// white trap (light bouncing under a sphere resting on a floor) keeps its paths at weight 1
/// rather than growing rare heavy ones, which made a mean of 40 000 paths 2% low.
const RR_DEPTH: u32 = 2;

/// How one path ended.
#[derive(Clone, Copy, Debug)]
pub enum Exit {
    /// It left the tile's slab going up (`dir.z > 0`) or down, carrying `power`.
    Out {
        /// The direction it left in (tile frame, unit).
        dir: Vec3,
        /// Its power, as a share of the power it started with.
        power: Rgb,
    },
    /// Absorbed, or ended by Russian roulette (no power leaves).
    Absorbed,
    /// Past `max_depth` bounces, with the power it still carried.
    TooDeep(Rgb),
    /// Lost running along the surface, with the power it still carried.
    GaveUp(Rgb),
}

/// Traces one path entering along −`wi` (unit): from above when `wi.z > 0`, from below when
/// `wi.z < 0`; `sampler` gives the entry point (first dimension) and every bounce.
///
/// Light paths carry power, so a transmitting material's radiance weight (which scales by
/// 1/η² on entering a denser medium) is off by η² inside a dielectric; a path that leaves
/// enters and exits the same medium, so the factors cancel in what it deposits.
pub fn path(
    tile: &Tile,
    wi: Vec3,
    max_depth: u32,
    sampler: &mut Sampler,
    counters: &mut Counters,
) -> Exit {
    let scene = &tile.scene;
    let u = sampler.next_2d();
    let margin = 1e-3 * tile.size.max_element();
    let start = if wi.z >= 0.0 {
        tile.z.1 + margin
    } else {
        tile.z.0 - margin
    };
    let mut o = Vec3::new(u.x * tile.size.x, u.y * tile.size.y, start);
    let mut d = -wi;
    let mut beta = Rgb::ONE;
    let mut depth = 0u32;
    loop {
        counters.rays += 1;
        let (mut hit, off) = match tile.trace(o, d) {
            Trace::Left if d.z != 0.0 => {
                return Exit::Out {
                    dir: d,
                    power: beta,
                }
            }
            Trace::Left | Trace::GaveUp => return Exit::GaveUp(beta),
            Trace::Hit(h, off) => (h, off),
        };
        if depth >= max_depth {
            return Exit::TooDeep(beta);
        }
        let mat = scene.shape_material[hit.shape as usize];
        if mat == NONE {
            return Exit::Absorbed;
        }
        let brdf = &*scene.materials[mat as usize];
        let ng_front = hit.ng;
        let (_, frame) = surface_frame(scene, &mut hit, brdf, -d, false, counters);
        let wi_local = frame.to_local(-d);
        let Some(bs) = HitBrdf::new(brdf, wi_local, hit.uv).sample(sampler.next_2d()) else {
            return Exit::Absorbed;
        };
        let wo = frame.to_world(bs.wo);
        // The local z is the front normal or its flip (two-sided materials face the arriving
        // light); a direction whose side disagrees with the geometric normal would leak.
        let front = frame.n.dot(ng_front) > 0.0;
        let goes_front = wo.dot(ng_front) > 0.0;
        if goes_front != ((bs.wo.z > 0.0) == front) || !wo.is_finite() {
            return Exit::Absorbed;
        }
        beta *= bs.weight;
        if !(max_channel(beta) > 0.0) || !beta.is_finite() {
            return Exit::Absorbed;
        }
        depth += 1;
        if depth >= RR_DEPTH {
            let q = max_channel(beta).min(1.0);
            if q < 1.0 {
                if sampler.next_1d() >= q {
                    return Exit::Absorbed;
                }
                beta /= q;
            }
        }
        o = tile.wrap(offset_origin(hit.p + off, ng_front, wo));
        d = wo.normalize();
    }
}
