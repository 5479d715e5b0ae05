//! Checks of materials that transmit: reciprocity with the indices of refraction, the white
//! furnace counted in flux, and the per-input properties the stress suite checks.

use super::{Pcg32, UV};
use crate::brdf::Brdf;
use crate::math::{Vec2, Vec3};

/// For a material that transmits, with interior/exterior index ratio `eta`: the largest relative
/// difference between f(a, b)/n(a)² and f(b, a)/n(b)² (n(w) the index on w's side: `eta` below,
/// 1 above, only their ratio matters) over `n` pairs, half on the same side and half on
/// opposite sides (uniform, or near the refracted and mirror directions).
pub fn reciprocity_eta_max_error(brdf: &dyn Brdf, eta: f64, n: usize, seed: u64) -> f64 {
    let mut rng = Pcg32::new(seed, 0x3c6e_f372);
    let n2 = |w: Vec3| if w.z > 0.0 { 1.0 } else { eta * eta };
    let mut worst = 0.0f64;
    for i in 0..n {
        let a = rng.sphere();
        let b = match i % 4 {
            0 => rng.sphere(),
            1 => {
                let m = Vec3::new(-a.x, -a.y, a.z) + 0.2 * rng.next_f32() * rng.sphere();
                m.normalize_or_zero()
            }
            _ => {
                // Near the refracted direction (or a straight continuation under TIR).
                let e = if a.z > 0.0 { eta } else { 1.0 / eta } as f32;
                let t = Vec3::new(-a.x / e, -a.y / e, 0.0);
                let z = (1.0 - t.length_squared()).max(0.0).sqrt().copysign(-a.z);
                (Vec3::new(t.x, t.y, z) + 0.2 * rng.next_f32() * rng.sphere()).normalize_or_zero()
            }
        };
        if a.z == 0.0 || b.z == 0.0 {
            continue;
        }
        let fab = brdf.eval(a, b, UV).as_dvec3() / n2(a);
        let fba = brdf.eval(b, a, UV).as_dvec3() / n2(b);
        for c in 0..3 {
            let scale = fab[c].abs().max(fba[c].abs());
            if !(fab[c].is_finite() && fba[c].is_finite()) {
                return f64::INFINITY;
            }
            if scale > 1e-30 {
                worst = worst.max((fab[c] - fba[c]).abs() / scale);
            }
        }
    }
    worst
}

/// The directional albedo counted in flux rather than radiance, for a material that
/// transmits: the mean over `n` samples of the weight, times η² = (n(wo)/n(wi))² for a
/// transmitted `wo` (undoing the radiance scaling), `eta` the interior/exterior index ratio;
/// its largest channel. Energy conservation asks for ≤ 1.
pub fn flux_furnace(brdf: &dyn Brdf, eta: f64, wi: Vec3, n: usize, seed: u64) -> f64 {
    let mut rng = Pcg32::new(seed, 0x94d0_49bb);
    let mut sum = glam::DVec3::ZERO;
    for _ in 0..n {
        if let Some(s) = brdf.sample(wi, rng.next_2d(), UV) {
            let k = if s.wo.z * wi.z < 0.0 {
                let rel = if wi.z > 0.0 { eta } else { 1.0 / eta };
                rel * rel
            } else {
                1.0
            };
            sum += s.weight.as_dvec3() * k;
        }
    }
    (sum / n.max(1) as f64).max_element()
}

/// The properties of a material that transmits (its directions may lie on either side; see
/// `crate::brdf`): eval and pdf finite and non-negative everywhere and zero on the plane,
/// reciprocal on the same side, samples unit, off the plane, with finite non-negative weights
/// equal to eval·|cos θo|/pdf and pdf() at their direction; a delta sample is the mirror
/// direction or a refraction (the tangential part reversed and scaled, the side changed).
pub fn transmitting_case(brdf: &dyn Brdf, wi: Vec3, wo: Vec3, u: Vec2) -> Result<(), String> {
    let uv = UV;
    let f = brdf.eval(wi, wo, uv);
    let p = brdf.pdf(wi, wo, uv);
    if !(finite_nonneg(f) && p.is_finite() && p >= 0.0) {
        return Err(format!("eval(wi, wo) = {f}, pdf = {p}"));
    }
    if (wi.z == 0.0 || wo.z == 0.0) && (f != Vec3::ZERO || p != 0.0) {
        return Err(format!(
            "a direction on the plane but eval = {f}, pdf = {p}"
        ));
    }
    if wi.z * wo.z > 0.0 {
        let g = brdf.eval(wo, wi, uv);
        for c in 0..3 {
            if !rel_close(f[c] as f64, g[c] as f64, 1e-4, 1e-30) {
                return Err(format!("not reciprocal: f(wi, wo) = {f}, f(wo, wi) = {g}"));
            }
        }
    }
    let Some(s) = brdf.sample(wi, u, uv) else {
        return Ok(());
    };
    let delta = brdf.is_delta();
    if !(s.wo.is_finite() && (s.wo.length() - 1.0).abs() < 1e-4 && s.wo.z != 0.0 && wi.z != 0.0) {
        return Err(format!("sampled wo = {} (|wo| = {})", s.wo, s.wo.length()));
    }
    if !(s.pdf > 0.0 && (s.pdf.is_finite() || delta)) || !finite_nonneg(s.weight) {
        return Err(format!("sampled pdf = {}, weight = {}", s.pdf, s.weight));
    }
    if delta {
        let mirror = Vec3::new(-wi.x, -wi.y, wi.z);
        let refracted = s.wo.z * wi.z < 0.0
            && s.wo.x * wi.x <= 0.0
            && s.wo.y * wi.y <= 0.0
            && (s.wo.x * wi.y - s.wo.y * wi.x).abs() < 1e-4;
        if (s.wo - mirror).length() > 1e-5 && !refracted {
            return Err(format!(
                "delta sample {} is neither mirror nor refraction",
                s.wo
            ));
        }
        return Ok(());
    }
    let fs = brdf.eval(wi, s.wo, uv);
    let ps = brdf.pdf(wi, s.wo, uv);
    if !(finite_nonneg(fs) && ps.is_finite() && ps > 0.0) {
        return Err(format!("at the sampled wo = {}: eval {fs}, pdf {ps}", s.wo));
    }
    if !rel_close(ps as f64, s.pdf as f64, 1e-3, 0.0) {
        return Err(format!(
            "sampled pdf {} but pdf(wi, wo) = {ps} at wo = {}",
            s.pdf, s.wo
        ));
    }
    if s.pdf < f32::MIN_POSITIVE {
        return Ok(());
    }
    let expect = fs.as_dvec3() * ((s.wo.z as f64).abs() / s.pdf as f64);
    for c in 0..3 {
        if !rel_close(s.weight[c] as f64, expect[c], 1e-3, 1e-6) {
            return Err(format!(
                "sample weight {} but eval·|cos|/pdf = {expect} at wo = {}",
                s.weight, s.wo
            ));
        }
    }
    Ok(())
}

fn finite_nonneg(c: Vec3) -> bool {
    c.is_finite() && c.min_element() >= 0.0
}

fn rel_close(a: f64, b: f64, rel: f64, abs: f64) -> bool {
    (a - b).abs() <= rel * a.abs().max(b.abs()) + abs
}
