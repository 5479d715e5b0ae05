//! Choosing the light for next-event estimation: by a cheap estimate of each light's unshadowed
//! irradiance at the shading point, mixed with a uniform share (defensive sampling), or uniformly.
//!
//! A light gets probability zero only where it provably adds nothing through next-event
//! estimation or MIS: a point light or an area light entirely below the shading point's tangent
//! plane (at a vertex of a transmitting material both sides of the plane count), a point light
//! the BRDF reflects nothing towards, or the shading point behind a one-sided emitter. Every
//! other light keeps at least the uniform share, so no estimate, however poor, can make the
//! estimator biased.

use super::tree::LightTree;
use super::Light;
use crate::geometry::bvh::{Geometry, ShapeRef};
use crate::math::{luminance, Vec3, PI};

/// Lights beyond which the per-point estimate gives way to the light tree (the estimate costs
/// one pass over the lights per vertex).
pub const MAX_ESTIMATED: usize = 16;

/// Share of the probability spread uniformly over the lights that can contribute.
const DEFENSIVE: f32 = 0.1;

/// How next-event estimation picks a light.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Selection {
    /// Proportional to the estimated irradiance at the shading point (plus a uniform share) for
    /// up to [`MAX_ESTIMATED`] lights, through the light tree beyond.
    Importance,
    /// Through the light tree ([`LightTree`]) whatever the number of lights.
    Tree,
    /// Uniformly (as Mitsuba 3).
    Uniform,
}

/// The light-choice probabilities at one shading point.
#[derive(Clone, Copy, Debug)]
pub enum LightChoice<'a> {
    /// Uniform over `n` lights.
    Uniform {
        /// Number of lights.
        n: usize,
    },
    /// Per-point estimates of the first `n` lights.
    Estimated {
        /// Probability per light (the first `n` entries).
        probs: [f32; MAX_ESTIMATED],
        /// Number of lights.
        n: usize,
    },
    /// Through the light tree, at a point and its oriented normal.
    Tree {
        /// The scene's light tree.
        tree: &'a LightTree,
        /// Shading point.
        p: Vec3,
        /// Oriented geometric normal.
        ng: Vec3,
        /// Whether a constant environment is left to BRDF sampling.
        skip_env: bool,
        /// Whether the point is lit from both sides of `ng` (a transmitting material).
        two_sided: bool,
    },
}

impl<'a> LightChoice<'a> {
    /// No lights, or nothing chosen yet.
    pub const EMPTY: LightChoice<'static> = LightChoice::Uniform { n: 0 };

    /// The choice at `p` (as [`LightChoice::at`]) by the light tree when `selection` asks for it
    /// or, for [`Selection::Importance`], when there are more than [`MAX_ESTIMATED`] lights.
    pub fn with_tree(
        estimators: &[Estimator],
        tree: &'a LightTree,
        p: Vec3,
        ng: Vec3,
        selection: Selection,
        response: Option<&dyn Fn(Vec3) -> f32>,
        skip_environment: bool,
    ) -> LightChoice<'a> {
        Self::with_tree_sided(
            estimators,
            tree,
            p,
            ng,
            false,
            selection,
            response,
            skip_environment,
        )
    }

    /// [`LightChoice::with_tree`] at a point lit from both sides of `ng` when `two_sided` (a
    /// material that transmits): a light behind the tangent plane is not culled.
    #[allow(clippy::too_many_arguments)]
    #[inline]
    pub fn with_tree_sided(
        estimators: &[Estimator],
        tree: &'a LightTree,
        p: Vec3,
        ng: Vec3,
        two_sided: bool,
        selection: Selection,
        response: Option<&dyn Fn(Vec3) -> f32>,
        skip_environment: bool,
    ) -> LightChoice<'a> {
        let n = estimators.len();
        let by_tree = match selection {
            Selection::Tree => n > 0,
            Selection::Importance => n > MAX_ESTIMATED,
            Selection::Uniform => false,
        };
        if by_tree {
            LightChoice::Tree {
                tree,
                p,
                ng,
                skip_env: skip_environment,
                two_sided,
            }
        } else {
            LightChoice::at_sided(
                estimators,
                p,
                ng,
                two_sided,
                selection,
                response,
                skip_environment,
            )
        }
    }

    /// The probabilities at `p`, whose oriented geometric normal `ng` faces the lit side.
    /// `response`, for non-diffuse BRDFs, gives the BRDF's reflectance towards a world
    /// direction relative to its albedo (π f / albedo): point, spot and directional lights, whose
    /// direction is exact,
    /// are weighted by it. `skip_environment` leaves a constant environment to BRDF sampling
    /// (when that samples the whole lobe and its hits count with MIS).
    pub fn at(
        estimators: &[Estimator],
        p: Vec3,
        ng: Vec3,
        selection: Selection,
        response: Option<&dyn Fn(Vec3) -> f32>,
        skip_environment: bool,
    ) -> LightChoice<'a> {
        Self::at_impl::<false>(estimators, p, ng, selection, response, skip_environment)
    }

    /// [`LightChoice::at`] at a point lit from both sides of `ng` when `two_sided`: each light's
    /// estimate is the sum of the two one-sided ones.
    #[inline]
    pub fn at_sided(
        estimators: &[Estimator],
        p: Vec3,
        ng: Vec3,
        two_sided: bool,
        selection: Selection,
        response: Option<&dyn Fn(Vec3) -> f32>,
        skip_environment: bool,
    ) -> LightChoice<'a> {
        if two_sided {
            Self::at_impl::<true>(estimators, p, ng, selection, response, skip_environment)
        } else {
            Self::at_impl::<false>(estimators, p, ng, selection, response, skip_environment)
        }
    }

    /// [`LightChoice::at_sided`] with the side known at compile time (`TWO`: both sides), so
    /// the one-sided loop carries no test of it.
    fn at_impl<const TWO: bool>(
        estimators: &[Estimator],
        p: Vec3,
        ng: Vec3,
        selection: Selection,
        response: Option<&dyn Fn(Vec3) -> f32>,
        skip_environment: bool,
    ) -> LightChoice<'a> {
        let n = estimators.len();
        if selection == Selection::Uniform || n <= 1 || n > MAX_ESTIMATED {
            return LightChoice::Uniform { n };
        }
        let mut probs = [0.0f32; MAX_ESTIMATED];
        let (mut total, mut live) = (0.0f32, 0usize);
        for (w, e) in probs.iter_mut().zip(estimators) {
            *w = match e {
                Estimator::Constant { .. } if skip_environment => 0.0,
                _ if TWO => e.estimate_both_sides(p, ng),
                _ => e.estimate(p, ng),
            };
            if let (Some(f), Some(dir)) = (response, e.exact_direction(p)) {
                if *w > 0.0 {
                    *w *= f(dir);
                }
            }
            // Keep the sum finite (a point light almost at `p`); NaN (a NaN `p`) counts as zero.
            *w = if *w > 0.0 { w.min(1e30) } else { 0.0 };
            if *w > 0.0 {
                total += *w;
                live += 1;
            }
        }
        if live == 0 {
            return LightChoice::Estimated { probs, n };
        }
        let share = DEFENSIVE / live as f32;
        let scale = (1.0 - DEFENSIVE) / total;
        for w in probs.iter_mut().take(n) {
            if *w > 0.0 {
                *w = *w * scale + share;
            }
        }
        LightChoice::Estimated { probs, n }
    }

    /// The probability of choosing light `i`.
    #[inline]
    pub fn prob(&self, i: usize) -> f32 {
        match *self {
            LightChoice::Estimated { ref probs, n } => {
                if i < n {
                    probs[i]
                } else {
                    0.0
                }
            }
            LightChoice::Uniform { n } if i < n => 1.0 / n as f32,
            LightChoice::Uniform { .. } => 0.0,
            LightChoice::Tree {
                tree,
                p,
                ng,
                skip_env,
                two_sided,
            } => tree.pmf_sided(p, ng, skip_env, two_sided, i),
        }
    }

    /// Chooses a light from `u` ∈ [0, 1): (index, probability, `u` rescaled to [0, 1) within
    /// the chosen light's interval, so the sample's stratification carries over). `None` when
    /// no light can contribute.
    #[inline]
    pub fn choose(&self, u: f32) -> Option<(usize, f32, f32)> {
        let below_one = |x: f32| x.clamp(0.0, 1.0 - f32::EPSILON / 2.0);
        let (probs, n) = match *self {
            LightChoice::Uniform { n: 0 } => return None,
            LightChoice::Uniform { n } => {
                let scaled = u * n as f32;
                let i = (scaled as usize).min(n - 1);
                return Some((i, 1.0 / n as f32, below_one(scaled - i as f32)));
            }
            LightChoice::Tree {
                tree,
                p,
                ng,
                skip_env,
                two_sided,
            } => return tree.sample_sided(p, ng, skip_env, two_sided, u),
            LightChoice::Estimated { ref probs, n } => (probs, n),
        };
        let mut lo = 0.0f32;
        let mut last = None;
        for (i, &p) in probs.iter().enumerate().take(n) {
            if p <= 0.0 {
                continue;
            }
            if u < lo + p {
                return Some((i, p, below_one((u - lo) / p)));
            }
            lo += p;
            last = Some((i, p));
        }
        // Rounding left `u` past the last interval: it belongs to the last live light.
        last.map(|(i, p)| (i, p, below_one((u - (lo - p)) / p)))
    }
}

/// What the per-point estimate needs of one light, precomputed once per scene (no lookups
/// through the geometry per vertex).
#[derive(Clone, Copy, Debug)]
pub enum Estimator {
    /// A point light: position and luminous intensity.
    Point {
        /// Position.
        p: Vec3,
        /// Luminance of the intensity.
        lum: f32,
    },
    /// A one-sided rectangle: centre, front normal, half edges, luminance × area.
    Rect {
        /// Centre.
        c: Vec3,
        /// Front (emitting) normal.
        n: Vec3,
        /// Half edge along x.
        ex: Vec3,
        /// Half edge along y.
        ey: Vec3,
        /// Luminance of the radiance times the area.
        lum_area: f32,
        /// Luminance of the radiance times π (the irradiance cap).
        lum_pi: f32,
    },
    /// A sphere emitting outwards: centre, radius², luminance × π.
    Sphere {
        /// Centre.
        c: Vec3,
        /// Squared radius.
        r2: f32,
        /// Luminance of the radiance times π.
        lum_pi: f32,
    },
    /// An environment: luminance × π (its unoccluded irradiance).
    Constant {
        /// Luminance of the radiance times π.
        lum_pi: f32,
    },
    /// A spot light: position, axis, the cone's cosine and luminous intensity.
    Spot {
        /// Position.
        p: Vec3,
        /// Unit axis (the direction of full intensity).
        axis: Vec3,
        /// cos(cutoff angle).
        cos_cutoff: f32,
        /// Luminance of the intensity.
        lum: f32,
    },
    /// A directional light: the unit direction towards it and the luminance of its irradiance.
    Directional {
        /// Towards the light.
        wi: Vec3,
        /// Luminance of the irradiance.
        lum: f32,
    },
    /// An environment map: π × its mean luminance (its mean unoccluded irradiance); never left
    /// to BRDF sampling alone.
    Envmap {
        /// Mean luminance times π.
        lum_pi: f32,
    },
    /// Never chosen (not sampled by next-event estimation: BRDF sampling finds it).
    Never,
}

impl Estimator {
    /// The estimators of `lights`, in order.
    pub fn for_lights(lights: &[Light], geo: &Geometry) -> Vec<Estimator> {
        lights.iter().map(|l| Estimator::new(l, geo)).collect()
    }

    fn new(light: &Light, geo: &Geometry) -> Estimator {
        match light {
            Light::Point {
                position,
                intensity,
            } => Estimator::Point {
                p: *position,
                lum: luminance(*intensity),
            },
            Light::Constant { radiance } => Estimator::Constant {
                lum_pi: luminance(*radiance) * PI,
            },
            Light::Spot {
                position,
                to_local,
                intensity,
                cone,
            } => Estimator::Spot {
                p: *position,
                axis: to_local.row(2),
                cos_cutoff: cone.cos_cutoff,
                lum: luminance(*intensity),
            },
            Light::Directional {
                direction,
                irradiance,
            } => Estimator::Directional {
                wi: -*direction,
                lum: luminance(*irradiance),
            },
            Light::Envmap(map) => Estimator::Envmap {
                lum_pi: map.mean_luminance() * PI,
            },
            Light::Area { shape, radiance } => match geo.shapes[*shape as usize] {
                ShapeRef::Rect(i) => {
                    let r = &geo.rects[i as usize];
                    Estimator::Rect {
                        c: r.c,
                        n: r.n,
                        ex: r.ex,
                        ey: r.ey,
                        lum_area: luminance(*radiance) * r.area(),
                        lum_pi: luminance(*radiance) * PI,
                    }
                }
                ShapeRef::Sphere(i) => match geo.spheres[i as usize].radius {
                    Some(rad) => Estimator::Sphere {
                        c: geo.spheres[i as usize].center,
                        r2: rad * rad,
                        lum_pi: luminance(*radiance) * PI,
                    },
                    None => Estimator::Never, // an ellipsoid is not sampled
                },
                ShapeRef::Mesh(_) | ShapeRef::Cylinder(_) => Estimator::Never,
            },
        }
    }

    /// The one direction a delta light arrives from at `p` (point, spot, directional), for
    /// weighing it by the BRDF's response.
    #[inline]
    fn exact_direction(&self, p: Vec3) -> Option<Vec3> {
        match *self {
            Estimator::Point { p: q, .. } | Estimator::Spot { p: q, .. } => {
                Some((q - p).normalize())
            }
            Estimator::Directional { wi, .. } => Some(wi),
            _ => None,
        }
    }

    /// [`Estimator::estimate`] on both sides of the tangent plane, summed (a transmitting
    /// vertex; kept out of line so the one-sided loop stays as it was).
    #[inline(never)]
    fn estimate_both_sides(&self, p: Vec3, ng: Vec3) -> f32 {
        self.estimate(p, ng) + self.estimate(p, -ng)
    }

    /// A cheap estimate of the unshadowed irradiance (luminance) at `p` with normal `ng`;
    /// zero only where the light cannot contribute at all.
    #[inline(always)]
    fn estimate(&self, p: Vec3, ng: Vec3) -> f32 {
        match *self {
            Estimator::Point { p: q, lum } => {
                let d = q - p;
                let d2 = d.length_squared();
                let cos = ng.dot(d);
                if cos <= 0.0 || d2 == 0.0 {
                    return 0.0;
                }
                lum * cos / (d2 * d2.sqrt())
            }
            Estimator::Spot {
                p: q,
                axis,
                cos_cutoff,
                lum,
            } => {
                let d = q - p;
                let d2 = d.length_squared();
                let cos = ng.dot(d);
                // Outside the cone (seen from the light) nothing arrives.
                if cos <= 0.0 || d2 == 0.0 || -axis.dot(d) <= cos_cutoff * d2.sqrt() {
                    return 0.0;
                }
                lum * cos / (d2 * d2.sqrt())
            }
            Estimator::Directional { wi, lum } => lum * ng.dot(wi).max(0.0),
            Estimator::Constant { lum_pi } | Estimator::Envmap { lum_pi } => lum_pi,
            Estimator::Rect {
                c,
                n,
                ex,
                ey,
                lum_area,
                lum_pi,
            } => {
                let to_p = p - c;
                let h = to_p.dot(n);
                if h <= 0.0 {
                    return 0.0; // behind (or in) the one-sided emitter's plane
                }
                // The rectangle is convex, so it rises above the tangent plane iff a corner
                // does; the highest corner is at ng·(c − p) + |ng·ex| + |ng·ey|.
                let up = -ng.dot(to_p) + ng.dot(ex).abs() + ng.dot(ey).abs();
                if up <= 0.0 {
                    return 0.0;
                }
                // L A cos_l cos_s / d², with cos_l = h / d and cos_s ≈ up / d; the projected
                // solid angle cannot exceed π (a light close to the point).
                let d2 = to_p.length_squared();
                (lum_area * h * up / (d2 * d2)).min(lum_pi)
            }
            Estimator::Sphere { c, r2, lum_pi } => {
                let to_c = c - p;
                let d2 = to_c.length_squared();
                if d2 <= r2 {
                    return 0.0;
                }
                // Some of the sphere is above the tangent plane iff ng·(c − p) > −r.
                let above = ng.dot(to_c);
                if above <= 0.0 && above * above >= r2 {
                    return 0.0;
                }
                let cos_s = ((above + r2.sqrt()) * d2.sqrt().recip()).min(1.0);
                lum_pi * (r2 / d2) * cos_s
            }
            Estimator::Never => 0.0,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::bvh::GeometryBuilder;
    use crate::geometry::rectangle::Rectangle;
    use crate::geometry::transform::Transform;
    use crate::math::Rgb;
    use glam::Affine3A;

    fn scene() -> (Vec<Light>, Geometry) {
        let mut b = GeometryBuilder::default();
        // A downward-facing unit-half-size rectangle at height 4.
        let m = Affine3A::from_translation(Vec3::new(0.0, 4.0, 0.0))
            * Affine3A::from_rotation_x(std::f32::consts::FRAC_PI_2);
        let rect = b.add_rect(Rectangle::new(&Transform::new(m)));
        let lights = vec![
            Light::Point {
                position: Vec3::new(3.0, 3.0, 0.0),
                intensity: Rgb::splat(10.0),
            },
            Light::Area {
                shape: rect,
                radiance: Rgb::splat(5.0),
            },
            Light::Constant {
                radiance: Rgb::splat(0.1),
            },
        ];
        (lights, b.build())
    }

    /// The importance choice at `p` with normal `n`: no BRDF weighting, the sky sampled.
    fn importance(est: &[Estimator], p: Vec3, n: Vec3) -> LightChoice<'static> {
        LightChoice::at(est, p, n, Selection::Importance, None, false)
    }

    #[test]
    fn probabilities_sum_to_one_and_keep_a_uniform_share() {
        let (lights, geo) = scene();
        let c = importance(&Estimator::for_lights(&lights, &geo), Vec3::ZERO, Vec3::Y);
        let sum: f32 = (0..3).map(|i| c.prob(i)).sum();
        assert!((sum - 1.0).abs() < 1e-5, "{sum}");
        for i in 0..3 {
            assert!(
                c.prob(i) >= DEFENSIVE / 3.0 - 1e-6,
                "light {i}: {}",
                c.prob(i)
            );
        }
        // The bright area light overhead outweighs the dim sky.
        assert!(c.prob(1) > c.prob(2));
    }

    #[test]
    fn extreme_estimates_stay_finite_and_a_zero_response_excludes_a_point_light() {
        let (mut lights, geo) = scene();
        lights[0] = Light::Point {
            position: Vec3::new(0.0, 1e-19, 0.0),
            intensity: Rgb::splat(1e30),
        };
        let est = Estimator::for_lights(&lights, &geo);
        let c = importance(&est, Vec3::ZERO, Vec3::Y);
        let sum: f32 = (0..3).map(|i| c.prob(i)).sum();
        assert!(sum.is_finite() && (sum - 1.0).abs() < 1e-5, "{sum}");
        assert!((0..3).all(|i| c.prob(i) > 0.0));
        // A BRDF that reflects nothing towards the point light never picks it.
        let black = |_: Vec3| 0.0;
        let c = LightChoice::at(
            &est,
            Vec3::ZERO,
            Vec3::Y,
            Selection::Importance,
            Some(&black),
            false,
        );
        assert_eq!(c.prob(0), 0.0);
        assert!((c.prob(1) + c.prob(2) - 1.0).abs() < 1e-6);
        let nan = Vec3::splat(f32::NAN);
        let c = importance(&est, nan, Vec3::Y);
        assert!((0..3).all(|i| c.prob(i).is_finite()));
    }

    #[test]
    fn a_skipped_environment_gets_zero_and_the_rest_sum_to_one() {
        let (lights, geo) = scene();
        let est = Estimator::for_lights(&lights, &geo);
        let skipped = |n| LightChoice::at(&est, Vec3::ZERO, n, Selection::Importance, None, true);
        let c = skipped(Vec3::Y);
        assert_eq!(c.prob(2), 0.0);
        assert!((c.prob(0) + c.prob(1) - 1.0).abs() < 1e-6);
        // Facing down only the environment could contribute: skipped, nothing is chosen.
        let c = skipped(-Vec3::Y);
        assert!(c.choose(0.5).is_none());
    }

    #[test]
    fn lights_that_cannot_contribute_get_zero() {
        let (lights, geo) = scene();
        // Facing down, below both the point light and the rectangle: only the sky... which
        // also counts (it surrounds the point), so the two others must be exactly zero.
        let c = importance(&Estimator::for_lights(&lights, &geo), Vec3::ZERO, -Vec3::Y);
        assert_eq!(c.prob(0), 0.0);
        assert_eq!(c.prob(1), 0.0);
        assert!((c.prob(2) - 1.0).abs() < 1e-6);
        // Above the one-sided rectangle (behind it): zero for the rectangle.
        let c = importance(
            &Estimator::for_lights(&lights, &geo),
            Vec3::new(0.0, 6.0, 0.0),
            Vec3::Y,
        );
        assert_eq!(c.prob(1), 0.0);
    }

    #[test]
    fn choose_inverts_the_distribution_and_rescales_u() {
        let (lights, geo) = scene();
        let c = importance(&Estimator::for_lights(&lights, &geo), Vec3::ZERO, Vec3::Y);
        let n = 100_000;
        let mut counts = [0usize; 3];
        for k in 0..n {
            let u = (k as f32 + 0.5) / n as f32;
            let (i, p, v) = c.choose(u).unwrap();
            assert_eq!(p, c.prob(i));
            assert!((0.0..1.0).contains(&v));
            counts[i] += 1;
        }
        for (i, &k) in counts.iter().enumerate() {
            assert!((k as f32 / n as f32 - c.prob(i)).abs() < 1e-3, "light {i}");
        }
        let u = LightChoice::at(
            &Estimator::for_lights(&lights, &geo),
            Vec3::ZERO,
            Vec3::Y,
            Selection::Uniform,
            None,
            false,
        );
        assert_eq!(u.choose(0.5).unwrap().0, 1);
        assert!((u.prob(2) - 1.0 / 3.0).abs() < 1e-7);
        assert!(LightChoice::EMPTY.choose(0.3).is_none());
    }
}
