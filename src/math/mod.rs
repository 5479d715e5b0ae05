//! Small numeric building blocks: frames, sampling warps, the quasi-random sampler, colors.

pub mod approx;
pub mod distribution;
pub mod frame;
pub mod grid2d;
pub mod sampler;
pub mod sampling;
pub mod shared_exp;
pub mod spectrum;

pub use frame::Frame;
pub use glam::{Vec2, Vec3};

/// Linear RGB radiance or reflectance.
pub type Rgb = Vec3;

/// π as f32.
pub const PI: f32 = std::f32::consts::PI;
/// 1/π as f32.
pub const INV_PI: f32 = std::f32::consts::FRAC_1_PI;

/// The largest of the three channels.
#[inline]
pub fn max_channel(c: Rgb) -> f32 {
    c.x.max(c.y).max(c.z)
}

/// Luminance of a linear sRGB color (Rec. 709 weights).
#[inline]
pub fn luminance(c: Rgb) -> f32 {
    0.2126 * c.x + 0.7152 * c.y + 0.0722 * c.z
}

/// Square root clamped at zero, so rounding never produces NaN.
#[inline]
pub fn safe_sqrt(x: f32) -> f32 {
    x.max(0.0).sqrt()
}

/// Reflects `w` about the normal `n` (both pointing away from the surface).
#[inline]
pub fn reflect(w: Vec3, n: Vec3) -> Vec3 {
    2.0 * w.dot(n) * n - w
}
