//! A bounding-volume hierarchy over the lights for choosing one per shading point in time
//! logarithmic in their number (Conty Estevez & Kulla 2018; built and traversed as pbrt-v4's
//! `BVHLightSampler` describes it, with its own code here).
//!
//! - **Build**: top-down, one light per leaf. Each node is split by the surface-area-orientation
//!   heuristic over 12 buckets of the centroids along each axis ([`LightBounds::cost`]); a node
//!   whose centroids coincide, or deeper than [`MAX_SAH_DEPTH`], is split at the median along
//!   its widest axis, so the depth stays below 64.
//! - **Choice**: from the root, a child is taken with probability proportional to its
//!   [`LightBounds::importance`] at the point, mixed with a share [`DEFENSIVE`] split between
//!   the children that can contribute; a child whose bound is zero is not taken while its
//!   sibling's is positive. So every light whose own bound is positive — every light that can
//!   contribute — keeps a positive probability (a parent's bound is never below a child's).
//!   A node whose bound is positive can have two children whose bounds are zero (the parent's
//!   box is looser); there the choice goes on in proportion to the children's `phi`, so the
//!   probabilities always sum to one (such a light adds nothing; pbrt-v4 returns no light
//!   instead, which costs the same sample).
//! - **Probability of a given light** (for MIS of emitters found by BRDF sampling): each light
//!   stores the bit trail of its leaf (bit k = the second child at depth k), so pmf(light | p)
//!   retraces the same choices.
//! - **Infinite lights** (constant, envmap, directional) stay outside the tree: each one that can
//!   contribute at the point, and the tree as a whole when its root bound is positive, get equal
//!   shares (as pbrt-v4's infinite-light probability).

use super::bounds::{Compact, LightBounds};
use super::Light;
use crate::geometry::bvh::Geometry;
use crate::math::Vec3;

/// Share of each node's choice split evenly between its live children.
pub const DEFENSIVE: f64 = 0.01;

/// Depth beyond which nodes are split at the median instead of by the heuristic.
pub const MAX_SAH_DEPTH: u32 = 40;

/// Buckets per axis of the split heuristic.
const BUCKETS: usize = 12;

#[derive(Clone, Copy, Debug)]
struct Node {
    bounds: Compact,
    /// The light (leaf) or the second child's node index (the first child follows the node).
    index: u32,
    leaf: bool,
}

/// Where a light's leaf is: the choices from the root.
#[derive(Clone, Copy, Debug)]
struct Trail {
    bits: u64,
    depth: u8,
}

/// An infinite light and what decides whether it can contribute at a point.
#[derive(Clone, Copy, Debug)]
enum Infinite {
    /// Arrives from `wi`: contributes where the normal faces it.
    Directional(Vec3),
    /// A constant environment (left to BRDF sampling when asked).
    Constant,
    /// An environment map: always live.
    Envmap,
}

/// The light BVH of a scene, with its infinite lights beside it.
#[derive(Clone, Debug, Default)]
pub struct LightTree {
    nodes: Vec<Node>,
    /// Per light (scene order): its leaf's trail, if the light is in the tree.
    trails: Vec<Option<Trail>>,
    /// Infinite lights: (scene index, kind).
    infinite: Vec<(u32, Infinite)>,
}

/// The probability of the first child from the two children's importances, or from their
/// `phi` when neither can contribute.
#[inline]
fn first_child_prob(i0: f32, i1: f32, phi0: f32, phi1: f32) -> f64 {
    match (i0 > 0.0, i1 > 0.0) {
        (false, false) => {
            let q = phi0 as f64 / (phi0 as f64 + phi1 as f64);
            if q.is_finite() {
                q
            } else {
                0.5 // phi summed past f32::MAX
            }
        }
        (true, false) => 1.0,
        (false, true) => 0.0,
        (true, true) => {
            let (a, b) = (i0 as f64, i1 as f64);
            (1.0 - DEFENSIVE) * a / (a + b) + DEFENSIVE * 0.5
        }
    }
}

/// A probability in f32 that stays positive when the f64 value is.
#[inline]
fn to_prob(p: f64) -> f32 {
    if p > 0.0 {
        (p as f32).max(f32::MIN_POSITIVE)
    } else {
        0.0
    }
}

impl LightTree {
    /// The tree over `lights` (in scene order) in `geo`.
    pub fn build(lights: &[Light], geo: &Geometry) -> LightTree {
        let mut tree = LightTree {
            trails: vec![None; lights.len()],
            ..LightTree::default()
        };
        let mut items = Vec::new();
        for (i, light) in lights.iter().enumerate() {
            let inf = match light {
                Light::Directional { direction, .. } => Some(Infinite::Directional(-*direction)),
                Light::Constant { .. } => Some(Infinite::Constant),
                Light::Envmap(_) => Some(Infinite::Envmap),
                _ => None,
            };
            if let Some(k) = inf {
                tree.infinite.push((i as u32, k));
            } else if let Some(b) = LightBounds::of(light, geo) {
                items.push((i as u32, b));
            }
        }
        if !items.is_empty() {
            tree.nodes.reserve(2 * items.len() - 1);
            tree.build_range(&mut items, 0, 0);
        }
        tree
    }

    /// Number of lights in the tree (not counting the infinite ones).
    pub fn len(&self) -> usize {
        self.nodes.len().div_ceil(2)
    }

    /// Whether the tree holds no light (there may still be infinite ones).
    pub fn is_empty(&self) -> bool {
        self.nodes.is_empty()
    }

    /// Depth of the deepest leaf (0 for a single light).
    pub fn depth(&self) -> usize {
        self.trails
            .iter()
            .flatten()
            .map(|t| t.depth as usize)
            .max()
            .unwrap_or(0)
    }

    /// Builds the subtree of `items`, returning its node index.
    fn build_range(&mut self, items: &mut [(u32, LightBounds)], bits: u64, depth: u32) -> u32 {
        let at = self.nodes.len() as u32;
        if let [(light, b)] = items {
            self.trails[*light as usize] = Some(Trail {
                bits,
                depth: depth as u8,
            });
            self.nodes.push(Node {
                bounds: b.compact(),
                index: *light,
                leaf: true,
            });
            return at;
        }
        let bounds = items[1..]
            .iter()
            .fold(items[0].1, |acc, (_, b)| acc.union(b));
        let mid = split(items, &bounds, depth);
        self.nodes.push(Node {
            bounds: bounds.compact(),
            index: 0,
            leaf: false,
        });
        let (left, right) = items.split_at_mut(mid);
        self.build_range(left, bits, depth + 1);
        let second = self.build_range(right, bits | (1u64 << depth), depth + 1);
        self.nodes[at as usize].index = second;
        at
    }

    /// The probability of taking child `c0` rather than `c1` at `p` with normal `n` (lit from
    /// both sides when `two`).
    #[inline]
    fn first_child_prob(&self, c0: usize, c1: usize, p: Vec3, n: Vec3, two: bool) -> f64 {
        let (b0, b1) = (&self.nodes[c0].bounds, &self.nodes[c1].bounds);
        first_child_prob(
            b0.importance_sided(p, n, two),
            b1.importance_sided(p, n, two),
            b0.phi,
            b1.phi,
        )
    }

    /// How many choices there are at `p` (live infinite lights, plus one for the tree when its
    /// root bound is positive), with the tree's flag.
    #[inline]
    fn shares(&self, p: Vec3, n: Vec3, skip_env: bool, two: bool) -> (usize, bool) {
        let live_inf = self
            .infinite
            .iter()
            .filter(|(_, k)| infinite_live(*k, n, skip_env, two))
            .count();
        let tree = self
            .nodes
            .first()
            .is_some_and(|r| r.bounds.importance_sided(p, n, two) > 0.0);
        (live_inf + tree as usize, tree)
    }

    /// Chooses a light for a point `p` with oriented geometric normal `n` from `u` ∈ [0, 1):
    /// (scene index, probability, `u` rescaled to [0, 1) within the choice). `skip_env` leaves a
    /// constant environment out. `None` when no light can contribute.
    pub fn sample(&self, p: Vec3, n: Vec3, skip_env: bool, u: f32) -> Option<(usize, f32, f32)> {
        self.sample_sided(p, n, skip_env, false, u)
    }

    /// [`LightTree::sample`] for a point lit from both sides of `n` when `two` (a transmitting
    /// material): lights behind the tangent plane count too.
    pub fn sample_sided(
        &self,
        p: Vec3,
        n: Vec3,
        skip_env: bool,
        two: bool,
        u: f32,
    ) -> Option<(usize, f32, f32)> {
        let (m, tree) = self.shares(p, n, skip_env, two);
        if m == 0 {
            return None;
        }
        let scaled = (u.clamp(0.0, 1.0) as f64) * m as f64;
        let slot = (scaled as usize).min(m - 1);
        let u = (scaled - slot as f64).clamp(0.0, 1.0);
        let share = 1.0 / m as f64;
        if let Some(&(light, _)) = self
            .infinite
            .iter()
            .filter(|(_, k)| infinite_live(*k, n, skip_env, two))
            .nth(slot)
        {
            return Some((light as usize, to_prob(share), below_one(u)));
        }
        debug_assert!(tree);
        // `u` stays where it is; the chosen interval [lo, lo + width) shrinks around it (no
        // division per level), and `u` is rescaled into the leaf's interval at the end.
        let mut prob = share;
        let (mut lo, mut width) = (0.0f64, 1.0f64);
        let mut i = 0usize;
        loop {
            let node = &self.nodes[i];
            if node.leaf {
                let v = if width > 0.0 { (u - lo) / width } else { 0.5 };
                return Some((node.index as usize, to_prob(prob), below_one(v)));
            }
            let (c0, c1) = (i + 1, node.index as usize);
            let p0 = self.first_child_prob(c0, c1, p, n, two);
            let split = width * p0;
            // A dead child is never taken, whatever the rounding of the interval.
            if p0 >= 1.0 || (p0 > 0.0 && u < lo + split) {
                width = split;
                prob *= p0;
                i = c0;
            } else {
                lo += split;
                width -= split;
                prob *= 1.0 - p0;
                i = c1;
            }
        }
    }

    /// The probability that [`LightTree::sample`] at `p` chooses light `light` (scene index).
    pub fn pmf(&self, p: Vec3, n: Vec3, skip_env: bool, light: usize) -> f32 {
        self.pmf_sided(p, n, skip_env, false, light)
    }

    /// The probability that [`LightTree::sample_sided`] chooses light `light`.
    pub fn pmf_sided(&self, p: Vec3, n: Vec3, skip_env: bool, two: bool, light: usize) -> f32 {
        if let Some((_, k)) = self.infinite.iter().find(|(i, _)| *i as usize == light) {
            if !infinite_live(*k, n, skip_env, two) {
                return 0.0;
            }
            return to_prob(1.0 / self.shares(p, n, skip_env, two).0 as f64);
        }
        let Some(trail) = self.trails.get(light).copied().flatten() else {
            return 0.0;
        };
        let (m, tree) = self.shares(p, n, skip_env, two);
        if !tree {
            return 0.0;
        }
        let mut prob = 1.0 / m as f64;
        let mut i = 0usize;
        for depth in 0..trail.depth {
            let node = &self.nodes[i];
            let (c0, c1) = (i + 1, node.index as usize);
            let p0 = self.first_child_prob(c0, c1, p, n, two);
            if trail.bits >> depth & 1 == 0 {
                prob *= p0;
                i = c0;
            } else {
                prob *= 1.0 - p0;
                i = c1;
            }
        }
        debug_assert!(self.nodes[i].leaf && self.nodes[i].index as usize == light);
        to_prob(prob)
    }
}

/// `x` clamped into [0, 1) as an f32.
#[inline]
fn below_one(x: f64) -> f32 {
    (x as f32).clamp(0.0, 1.0 - f32::EPSILON / 2.0)
}

/// Whether an infinite light can contribute at a point with normal `n` (lit from both sides
/// when `two`).
#[inline]
fn infinite_live(k: Infinite, n: Vec3, skip_env: bool, two: bool) -> bool {
    match k {
        Infinite::Directional(wi) => two || n.dot(wi) > 0.0,
        Infinite::Constant => !skip_env,
        Infinite::Envmap => true,
    }
}

/// Reorders `items` and returns the split point (both sides non-empty): the cheapest bucket
/// boundary by the surface-area-orientation heuristic, or the median along the widest axis of
/// the centroids.
fn split(items: &mut [(u32, LightBounds)], bounds: &LightBounds, depth: u32) -> usize {
    let (mut clo, mut chi) = (Vec3::splat(f32::INFINITY), Vec3::splat(f32::NEG_INFINITY));
    for (_, b) in items.iter() {
        clo = clo.min(b.centroid());
        chi = chi.max(b.centroid());
    }
    let extent = chi - clo;
    let region = (bounds.lo, bounds.hi);
    let bucket = |c: Vec3, dim: usize| {
        let t = (c[dim] - clo[dim]) / extent[dim];
        ((t * BUCKETS as f32) as usize).min(BUCKETS - 1)
    };
    let mut best: Option<(f32, usize, usize)> = None; // (cost, dim, last bucket below)
    if depth < MAX_SAH_DEPTH {
        for dim in 0..3 {
            if !(extent[dim] > 0.0) {
                continue;
            }
            let mut buckets: [Option<LightBounds>; BUCKETS] = [None; BUCKETS];
            for (_, b) in items.iter() {
                let k = bucket(b.centroid(), dim);
                buckets[k] = Some(buckets[k].map_or(*b, |a| a.union(b)));
            }
            let union = |bs: &[Option<LightBounds>]| {
                bs.iter()
                    .flatten()
                    .fold(None, |acc: Option<LightBounds>, b| {
                        Some(acc.map_or(*b, |a| a.union(b)))
                    })
            };
            for k in 0..BUCKETS - 1 {
                let (Some(lo), Some(hi)) = (union(&buckets[..=k]), union(&buckets[k + 1..])) else {
                    continue;
                };
                let cost = lo.cost(region, dim) + hi.cost(region, dim);
                if cost.is_finite() && best.is_none_or(|(c, _, _)| cost < c) {
                    best = Some((cost, dim, k));
                }
            }
        }
    }
    if let Some((_, dim, k)) = best {
        let mut mid = 0;
        for j in 0..items.len() {
            if bucket(items[j].1.centroid(), dim) <= k {
                items.swap(j, mid);
                mid += 1;
            }
        }
        if mid > 0 && mid < items.len() {
            return mid;
        }
    }
    let dim = extent.max_position();
    let mid = items.len() / 2;
    items.select_nth_unstable_by(mid, |a, b| {
        a.1.centroid()[dim].total_cmp(&b.1.centroid()[dim])
    });
    mid
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::bvh::GeometryBuilder;
    use crate::math::Rgb;

    fn points(n: usize) -> Vec<Light> {
        (0..n)
            .map(|i| Light::Point {
                position: Vec3::new(
                    (i % 10) as f32,
                    3.0 + (i / 100) as f32,
                    (i / 10 % 10) as f32,
                ),
                intensity: Rgb::splat(1.0 + (i % 7) as f32),
            })
            .collect()
    }

    #[test]
    fn every_light_gets_a_leaf_and_the_pmf_sums_to_one() {
        let mut lights = points(300);
        lights.push(Light::Constant {
            radiance: Rgb::splat(0.1),
        });
        let tree = LightTree::build(&lights, &GeometryBuilder::default().build());
        assert_eq!(tree.len(), 300);
        assert!(tree.depth() < 64);
        let p = Vec3::new(4.5, 0.0, 4.5);
        for skip in [false, true] {
            let sum: f32 = (0..lights.len())
                .map(|i| tree.pmf(p, Vec3::Y, skip, i))
                .sum();
            assert!((sum - 1.0).abs() < 1e-4, "{sum}");
            for k in 0..1000 {
                let u = (k as f32 + 0.5) / 1000.0;
                let (i, prob, v) = tree.sample(p, Vec3::Y, skip, u).unwrap();
                assert!((0.0..1.0).contains(&v));
                let want = tree.pmf(p, Vec3::Y, skip, i);
                assert!((prob - want).abs() <= 1e-5 * want, "{prob} vs {want}");
            }
        }
        // Facing down, below every light: the tree's root bound (a sphere around all the lights)
        // contains the point, so the tree keeps its share and picks a light that adds nothing.
        assert_eq!(tree.pmf(p, -Vec3::Y, false, 300), 0.5);
        let sum: f32 = (0..300).map(|i| tree.pmf(p, -Vec3::Y, false, i)).sum();
        assert!((sum - 0.5).abs() < 1e-4, "{sum}");
        // Far below, the root is dead too: only the sky, or nothing.
        let far = Vec3::new(4.5, -100.0, 4.5);
        assert_eq!(tree.sample(far, -Vec3::Y, true, 0.5), None);
        assert_eq!(tree.pmf(far, -Vec3::Y, false, 300), 1.0);
    }

    #[test]
    fn a_grid_of_lamps_gives_a_shallow_tree() {
        let lights: Vec<Light> = (0..1024)
            .map(|i| Light::Point {
                position: Vec3::new((i % 32) as f32 * 0.3, 2.6, (i / 32) as f32 * 0.3),
                intensity: Rgb::splat(1.0),
            })
            .collect();
        let tree = LightTree::build(&lights, &GeometryBuilder::default().build());
        assert!(tree.depth() <= 16, "{}", tree.depth());
    }

    #[test]
    fn absurd_intensities_keep_probabilities_finite() {
        let light = |y: f32, i: f32| Light::Point {
            position: Vec3::new(0.0, y, 0.0),
            intensity: Rgb::splat(i),
        };
        // Two lights whose phi sums past f32::MAX, both behind the point, beside a live one.
        let lights = vec![light(-2.0, 3e38), light(-3.0, 3e38), light(2.0, 1.0)];
        let tree = LightTree::build(&lights, &GeometryBuilder::default().build());
        for p in [
            Vec3::ZERO,
            Vec3::new(0.0, -2.5, 0.0),
            Vec3::new(0.0, -10.0, 0.0),
        ] {
            for n in [Vec3::Y, -Vec3::Y] {
                let pmf: Vec<f32> = (0..3).map(|i| tree.pmf(p, n, false, i)).collect();
                assert!(pmf.iter().all(|q| q.is_finite()), "{p} {n}: {pmf:?}");
                let sum: f32 = pmf.iter().sum();
                assert!(sum == 0.0 || (sum - 1.0).abs() < 1e-5, "{p} {n}: {sum}");
                if let Some((i, prob, _)) = tree.sample(p, n, false, 0.3) {
                    assert!(prob > 0.0 && prob == pmf[i]);
                }
            }
        }
    }

    #[test]
    fn coincident_lights_split_at_the_median() {
        let lights = vec![
            Light::Point {
                position: Vec3::ONE,
                intensity: Rgb::ONE,
            };
            1000
        ];
        let tree = LightTree::build(&lights, &GeometryBuilder::default().build());
        assert_eq!(tree.len(), 1000);
        assert!(tree.depth() <= 10, "{}", tree.depth());
        let sum: f32 = (0..1000)
            .map(|i| tree.pmf(Vec3::ZERO, Vec3::Y, false, i))
            .sum();
        assert!((sum - 1.0).abs() < 1e-4);
    }
}
