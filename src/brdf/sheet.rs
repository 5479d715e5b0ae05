//! A tabulated thin sheet that reflects and transmits (a `microgeometry` tile with
//! `transmission = true`): for light from each side, a reflection table and a transmission
//! table over the mirrored outgoing directions ([`crate::kirchhoff::tabulate::TwoTables`]).
//!
//! The frame's z is the sheet's front normal (the tile's +z); light arriving from behind
//! (`wi.z < 0`) is looked up in the back side's tables, which were tabulated in the frame
//! turned over (z → −z). Both sides use the same medium, so there is no 1/η² scaling.
//!
//! - **Reflection** on either side is that side's table lookup (reciprocal by construction).
//! - **Transmission** from the front towards `wo` below uses the front's T(wi, s) and the
//!   back's T(wo turned over, s) at the same planar sum s = wi_xy + wo_xy, and takes their
//!   minimum, as reflection tables do: f_t(wi, wo) = f_t(wo, wi) exactly, and the value never
//!   exceeds T(wi, s), which the sampling follows.
//! - **Sampling** picks reflection or transmission by their directional albedos at `wi`, then
//!   samples that table; the density is the chosen side's mixture weight times its table's.

use super::{Brdf, BrdfSample};
use crate::kirchhoff::table::Table;
use crate::math::{Rgb, Vec2, Vec3};
use std::sync::Arc;

/// The two tables of light arriving on one side of a sheet.
#[derive(Clone)]
pub struct Side {
    /// Light sent back to the side it came from.
    pub reflection: Arc<Table>,
    /// Light passing through, over the mirrored outgoing directions (straight through at s = 0).
    pub transmission: Arc<Table>,
}

/// A reflecting and transmitting tabulated sheet.
pub struct Sheet {
    /// Lit from the front (+z).
    pub front: Side,
    /// Lit from the back, in the frame turned over.
    pub back: Side,
}

/// `w` turned over (z → −z).
#[inline]
fn turn(w: Vec3) -> Vec3 {
    Vec3::new(w.x, w.y, -w.z)
}

fn mean(c: Rgb) -> f32 {
    (c.x + c.y + c.z) / 3.0
}

impl Sheet {
    /// The sheet of two sides' tables.
    pub fn new(front: Side, back: Side) -> Sheet {
        Sheet { front, back }
    }

    /// The side lit from `wi`, its opposite, and `wi` and `wo` in that side's frame.
    #[inline]
    fn lit(&self, wi: Vec3, wo: Vec3) -> (&Side, &Side, Vec3, Vec3) {
        if wi.z >= 0.0 {
            (&self.front, &self.back, wi, wo)
        } else {
            (&self.back, &self.front, turn(wi), turn(wo))
        }
    }

    /// The share of samples sent through, from the two directional albedos at `wi` (side frame).
    #[inline]
    fn through_share(side: &Side, wi: Vec3) -> f32 {
        let (r, t) = (
            mean(side.reflection.albedo(wi)).max(0.0),
            mean(side.transmission.albedo(wi)).max(0.0),
        );
        if r + t > 0.0 {
            (t / (r + t)).clamp(0.02, 0.98)
        } else {
            0.5
        }
    }

    /// f and the sampling density, in the lit side's frame (`wi.z > 0`, `wo` unit).
    fn eval_pdf_side(lit: &Side, other: &Side, wi: Vec3, wo: Vec3) -> (Rgb, f32) {
        if !(wi.z > 0.0) || wo.z == 0.0 {
            return (Rgb::ZERO, 0.0);
        }
        let pt = Sheet::through_share(lit, wi);
        if wo.z > 0.0 {
            let q = lit.reflection.incident_at(wi);
            let (f, p) = lit.reflection.eval_pdf(&q, wo);
            (f, (1.0 - pt) * p)
        } else {
            // wo passes below: the transmission table holds it mirrored, (x, y, −z).
            let m = turn(wo);
            let q = lit.transmission.incident_at(wi);
            let ti = lit.transmission.bound(&q, m);
            let f = if ti == Rgb::ZERO {
                ti
            } else {
                // The reverse path: light from the other side arriving along `wo` (turned
                // over, it is above) and leaving along wi (mirrored in that frame: the same s).
                let qo = other.transmission.incident_at(m);
                ti.min(other.transmission.bound(&qo, wi))
            };
            (f, pt * lit.transmission.pdf_at(&q, m))
        }
    }
}

impl Brdf for Sheet {
    fn eval(&self, wi: Vec3, wo: Vec3, _uv: Vec2) -> Rgb {
        let (lit, other, wi, wo) = self.lit(wi.normalize_or_zero(), wo.normalize_or_zero());
        Sheet::eval_pdf_side(lit, other, wi, wo).0
    }

    fn pdf(&self, wi: Vec3, wo: Vec3, _uv: Vec2) -> f32 {
        let (lit, other, wi, wo) = self.lit(wi.normalize_or_zero(), wo.normalize_or_zero());
        Sheet::eval_pdf_side(lit, other, wi, wo).1
    }

    fn sample(&self, wi: Vec3, u: Vec2, _uv: Vec2) -> Option<BrdfSample> {
        let back = wi.z < 0.0;
        let (lit, other, wi, _) = self.lit(wi.normalize_or_zero(), Vec3::Z);
        if !(wi.z > 0.0) {
            return None;
        }
        let pt = Sheet::through_share(lit, wi);
        let wo = if u.x < pt {
            let ux = (u.x / pt).min(1.0 - f32::EPSILON);
            let q = lit.transmission.incident_at(wi);
            turn(lit.transmission.sample_at(&q, ux, u.y)?)
        } else {
            let ux = ((u.x - pt) / (1.0 - pt)).min(1.0 - f32::EPSILON);
            let q = lit.reflection.incident_at(wi);
            lit.reflection.sample_at(&q, ux, u.y)?
        };
        let wo = wo.normalize_or_zero();
        let (f, pdf) = Sheet::eval_pdf_side(lit, other, wi, wo);
        if !(pdf > 0.0) {
            return None;
        }
        let weight = f * (wo.z.abs() / pdf);
        let wo = if back { turn(wo) } else { wo };
        weight.is_finite().then_some(BrdfSample { wo, weight, pdf })
    }

    fn needs_frame(&self) -> bool {
        true
    }

    fn transmits(&self) -> bool {
        true
    }

    fn albedo(&self, _uv: Vec2) -> Rgb {
        self.front.reflection.albedo(Vec3::Z) + self.front.transmission.albedo(Vec3::Z)
    }

    fn table(&self) -> Option<&Table> {
        Some(&self.front.reflection)
    }
}
