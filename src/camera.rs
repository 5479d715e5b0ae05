//! The perspective pinhole camera (Mitsuba 3's `perspective`: look-at, fov along an axis).

use crate::geometry::Ray;
use crate::math::{Vec2, Vec3};
use crate::scene::params::Params;
use anyhow::Result;

/// A pinhole camera.
#[derive(Clone, Debug)]
pub struct Camera {
    origin: Vec3,
    forward: Vec3,
    right: Vec3,
    up: Vec3,
    /// tan(fov_x / 2) and tan(fov_y / 2).
    tan_half: Vec2,
    width: u32,
    height: u32,
}

impl Camera {
    /// Builds the camera from its parameters for a `width` × `height` film.
    ///
    /// Parameters: `type` ("perspective"), `origin` ({x,y,z}, default {0,0,0}), `target`
    /// (default {0,0,-1}), `up` (default {0,1,0}), `fov` (degrees in (0, 180), default 40),
    /// `fov_axis` ("x" | "y" | "diagonal" | "smaller" | "larger", default "x").
    pub fn from_params(p: &mut Params, width: u32, height: u32) -> Result<Camera> {
        let kind = p.choice("type", &["perspective"])?;
        debug_assert_eq!(kind, "perspective");
        let origin = p.vec3_or("origin", Vec3::ZERO)?;
        let target = p.vec3_or("target", Vec3::new(0.0, 0.0, -1.0))?;
        let up = p.vec3_or("up", Vec3::Y)?;
        let fov = p.number_or("fov", 40.0)?;
        if !(fov > 0.0 && fov < 180.0) {
            return Err(p.error_at("fov", &format!("expected degrees in (0, 180), got {fov}")));
        }
        let axis = p.choice("fov_axis", &["x", "y", "diagonal", "smaller", "larger"])?;
        let forward = (target - origin)
            .try_normalize()
            .ok_or_else(|| p.error_at("target", "equals origin"))?;
        let right = forward
            .cross(up)
            .try_normalize()
            .ok_or_else(|| p.error_at("up", "is parallel to the viewing direction"))?;
        let up = right.cross(forward);
        let aspect = width as f64 / height as f64;
        let t = (fov.to_radians() * 0.5).tan();
        let (tx, ty) = match axis.as_str() {
            "x" => (t, t / aspect),
            "y" => (t * aspect, t),
            "diagonal" => {
                let d = (1.0 + 1.0 / (aspect * aspect)).sqrt();
                (t / d, t / d / aspect)
            }
            "smaller" if aspect >= 1.0 => (t * aspect, t),
            "smaller" => (t, t / aspect),
            _ if aspect >= 1.0 => (t, t / aspect),
            _ => (t * aspect, t),
        };
        Ok(Camera {
            origin,
            forward,
            right,
            up,
            tan_half: Vec2::new(tx as f32, ty as f32),
            width,
            height,
        })
    }

    /// The primary ray through film position `film` (pixels, origin top-left, x right, y down).
    #[inline]
    pub fn ray(&self, film: Vec2) -> Ray {
        let sx = (2.0 * film.x / self.width as f32 - 1.0) * self.tan_half.x;
        let sy = (1.0 - 2.0 * film.y / self.height as f32) * self.tan_half.y;
        Ray::new(
            self.origin,
            (self.forward + sx * self.right + sy * self.up).normalize(),
        )
    }
}
