//! `grating`: a sinusoidal grating h = a·cos(2π x′/period), with x′ = x cos θ + y sin θ measured
//! along the direction θ = `angle` degrees from the tangent (θ = 0: h varies along x, so the
//! grooves run across the tangent, along the binormal).
//!
//! Parameters:
//! - `amplitude` (number > 0, µm, required): a.
//! - `period` (number > 0, µm, required): the grating period.
//! - `angle` (number, degrees, default 0): direction θ of the wave vector from the tangent.
//! - `crossed` (boolean, default `false`): add the same grating turned by 90° (h then spans
//!   [−2a, 2a]).
//!
//! Periodicity: the wave vector is snapped to the nearest vector of the patch's Fourier lattice,
//! (m, n)·2π/size with m = round(size·cos θ / period) and n = round(size·sin θ / period), so the
//! grating tiles the patch exactly. The surface then has period size/√(m² + n²) along
//! θ′ = atan2(n, m). It is an error if the snapped period differs from `period` by more than 1%
//! or the snapped direction from `angle` by more than 1°; the message suggests a patch size that
//! fits (for θ = 0, any multiple of the period). Both orders ±(m, n) must lie strictly inside the
//! grid's band (|m|, |n| < resolution/2).

use super::{location, num, Grid, HeightField, Microsurface, MicrosurfaceRef};
use crate::params::value::show_number;
use crate::params::Params;
use crate::params::{Entry, Param, Range, Type};
use anyhow::{anyhow, Result};
use std::f64::consts::TAU;
use std::sync::Arc;

/// Largest relative change of the period allowed by the snapping.
const PERIOD_TOLERANCE: f64 = 0.01;
/// Largest change of direction allowed by the snapping, in degrees.
const ANGLE_TOLERANCE: f64 = 1.0;

/// A (possibly crossed) sinusoidal grating.
#[derive(Clone, Debug)]
pub struct Grating {
    /// Amplitude a, µm.
    pub amplitude: f64,
    /// Requested period, µm.
    pub period: f64,
    /// Requested direction of the wave vector, degrees from the tangent.
    pub angle: f64,
    /// Whether the grating turned by 90° is added.
    pub crossed: bool,
    at: String,
}

/// The registered plugin and its parameters.
pub const ENTRY: Entry<MicrosurfaceRef> = Entry {
    name: "grating",
    doc: "a sinusoidal grating h = a·cos(2π x′/period), optionally crossed",
    params: &[
        Param::required(
            "amplitude",
            Type::Number(Range::POSITIVE),
            "a, the height amplitude in µm",
        ),
        Param::required(
            "period",
            Type::Number(Range::POSITIVE),
            "the grating period in µm",
        ),
        Param::number(
            "angle",
            Range::ANY,
            0.0,
            "direction of the wave vector from the tangent, in degrees (0: grooves across the tangent)",
        ),
        Param::bool(
            "crossed",
            false,
            "add the same grating turned by 90°",
        ),
    ],
    example: r#"{ type = "grating", amplitude = 0.1, period = 2, size = 8 }"#,
    source: file!(),
    build,
};

/// Builds a [`Grating`] from its parameters.
pub fn build(p: &mut Params) -> Result<MicrosurfaceRef> {
    let amplitude = p.number("amplitude")?;
    let period = p.number("period")?;
    let angle = p.number("angle")?;
    let crossed = p.bool("crossed")?;
    Ok(Arc::new(Grating {
        amplitude,
        period,
        angle,
        crossed,
        at: location(p, "period"),
    }))
}

/// The lattice vector nearest to the wave vector of `period` along `angle` on a patch of `size`,
/// with the relative period error and the direction error in degrees.
fn snap(size: f64, period: f64, angle: f64) -> ((i64, i64), f64, f64) {
    let t = angle.to_radians();
    let m = (size * t.cos() / period).round() as i64;
    let n = (size * t.sin() / period).round() as i64;
    if m == 0 && n == 0 {
        return ((0, 0), f64::INFINITY, f64::INFINITY);
    }
    let snapped = size / ((m * m + n * n) as f64).sqrt();
    let dir = (n as f64).atan2(m as f64);
    let turn = (dir - t + std::f64::consts::PI).rem_euclid(TAU) - std::f64::consts::PI;
    (
        (m, n),
        (snapped - period).abs() / period,
        turn.abs().to_degrees(),
    )
}

impl Grating {
    /// A grating with these parameters (`at` = `"file: key.path"` for errors).
    pub fn new(amplitude: f64, period: f64, angle: f64, crossed: bool) -> Grating {
        Grating {
            amplitude,
            period,
            angle,
            crossed,
            at: "grating.period".into(),
        }
    }

    /// The snapped wave vector (m, n) in cycles per patch of side `size` µm, or an error when
    /// the patch does not fit the period (see the module documentation).
    pub fn lattice_vector(&self, size: f64) -> Result<(i64, i64)> {
        let (mn, dp, da) = snap(size, self.period, self.angle);
        if dp <= PERIOD_TOLERANCE && da <= ANGLE_TOLERANCE {
            return Ok(mn);
        }
        // Suggest the nearest patch size that fits exactly: period · |(m, n)| for a lattice
        // vector (m, n) whose direction is within a quarter of the tolerance.
        let t = self.angle.to_radians();
        let (c, s) = (t.cos(), t.sin());
        let kmax = (4.0 * size / self.period).ceil() as i64 + 2;
        let suggestion = (1..=kmax)
            .map(|k| {
                let k = k as f64;
                if c.abs() >= s.abs() {
                    (k * c.signum(), (k * c.signum() * s / c).round())
                } else {
                    ((k * s.signum() * c / s).round(), k * s.signum())
                }
            })
            .filter(|(m, n)| {
                let turn =
                    (n.atan2(*m) - t + std::f64::consts::PI).rem_euclid(TAU) - std::f64::consts::PI;
                turn.abs().to_degrees() <= ANGLE_TOLERANCE / 4.0
            })
            .map(|(m, n)| self.period * (m * m + n * n).sqrt())
            .min_by(|a, b| (a - size).abs().total_cmp(&(b - size).abs()))
            .map(|s| format!("; a patch size of {} µm fits", num(s)))
            .unwrap_or_default();
        let got = if mn == (0, 0) {
            "the period is longer than the patch".to_string()
        } else {
            let snapped = size / ((mn.0 * mn.0 + mn.1 * mn.1) as f64).sqrt();
            let dir = (mn.1 as f64).atan2(mn.0 as f64).to_degrees();
            let accept = if da > ANGLE_TOLERANCE {
                format!("period = {}, angle = {}", num(snapped), num(dir))
            } else {
                format!("period = {}", num(snapped))
            };
            format!(
                "a periodic patch of {} µm only holds a period of {} µm at {}° (off by {}%, {}°; \
                 {accept} would be accepted)",
                show_number(size),
                num(snapped),
                num(dir),
                num(dp * 100.0),
                num(da),
            )
        };
        Err(anyhow!(
            "{}: period {} µm at angle {}°: {got}; use a patch size that is a multiple of the \
             period along the grating's direction{suggestion}",
            self.at,
            show_number(self.period),
            show_number(self.angle)
        ))
    }
}

impl Microsurface for Grating {
    fn sample(&self, grid: Grid) -> Result<HeightField> {
        let (m, n) = self.lattice_vector(grid.size)?;
        let ng = grid.n as i64;
        if 2 * m.abs().max(n.abs()) >= ng {
            return Err(anyhow!(
                "{}: a period of {} µm is not resolved by a grid spacing of {} µm; use resolution > {}",
                self.at,
                num(grid.size / ((m * m + n * n) as f64).sqrt()),
                num(grid.size / grid.n as f64),
                2 * m.abs().max(n.abs())
            ));
        }
        let a = self.amplitude;
        // The phase in cycles, (m i + n j) / N, reduced exactly with integers.
        let wave = |i: i64, j: i64, m: i64, n: i64| {
            a * (TAU * (m * i + n * j).rem_euclid(ng) as f64 / ng as f64).cos()
        };
        let mut h = Vec::with_capacity(grid.n * grid.n);
        for j in 0..ng {
            for i in 0..ng {
                let mut z = wave(i, j, m, n);
                if self.crossed {
                    z += wave(i, j, -n, m);
                }
                h.push(z);
            }
        }
        Ok(HeightField {
            n: grid.n,
            size: grid.size,
            h,
        })
    }
}
