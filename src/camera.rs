//! The perspective pinhole camera (Mitsuba 3's `perspective`: look-at, fov along an axis).
//!
//! Parameters (the scene's `camera` table):
//! - `type` (`"perspective"`, default `"perspective"`): the only camera.
//! - `origin` ({x, y, z}, default {0, 0, 0}): the eye.
//! - `target` ({x, y, z}, default {0, 0, -1}): the point looked at.
//! - `up` ({x, y, z}, default {0, 1, 0}): the up direction.
//! - `fov` (degrees in (0, 180), default 40): the field of view along `fov_axis`.
//! - `fov_axis` (`"x"` | `"y"` | `"diagonal"` | `"smaller"` | `"larger"`, default `"x"`).

use crate::geometry::Ray;
use crate::math::{Vec2, Vec3};
use crate::params::Params;
use crate::params::{Default, Param, Range, Schema, Type};
use anyhow::Result;

/// The `camera` table.
pub static CAMERA: Schema = Schema {
    name: "camera",
    title: "The `camera` table",
    doc: "a perspective pinhole camera looking from origin at target",
    params: &[
        Param::choice("type", &["perspective"], "the camera model"),
        Param::new(
            "origin",
            Type::Vec3,
            Default::Numbers(&[0.0, 0.0, 0.0]),
            "the eye",
        ),
        Param::new(
            "target",
            Type::Vec3,
            Default::Numbers(&[0.0, 0.0, -1.0]),
            "the point looked at",
        ),
        Param::new(
            "up",
            Type::Vec3,
            Default::Numbers(&[0.0, 1.0, 0.0]),
            "the up direction",
        ),
        Param::number(
            "fov",
            Range::open(0.0, 180.0),
            40.0,
            "the field of view in degrees along fov_axis",
        ),
        Param::choice(
            "fov_axis",
            &["x", "y", "diagonal", "smaller", "larger"],
            "the image axis fov is measured along",
        ),
    ],
    example: r#"{ type = "perspective", origin = {0, 1.6, 6}, target = {0, 1, 0}, up = {0, 1, 0}, fov = 40 }"#,
};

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
    /// Builds the camera from its parameters ([`CAMERA`]) for a `width` × `height` film.
    pub fn from_params(p: &mut Params, width: u32, height: u32) -> Result<Camera> {
        p.add_declarations(CAMERA.params);
        let kind = p.choice("type")?;
        debug_assert_eq!(kind, "perspective");
        let origin = p.vec3("origin")?;
        let target = p.vec3("target")?;
        let up = p.vec3("up")?;
        let fov = p.number("fov")?;
        let axis = p.choice("fov_axis")?;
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

    /// The angle one pixel subtends at the image centre (radians): the spread of a camera ray's
    /// cone.
    pub fn pixel_spread(&self) -> f32 {
        (2.0 * self.tan_half.x / self.width as f32).atan()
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
