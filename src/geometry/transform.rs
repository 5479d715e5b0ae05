//! `to_world` transforms: lists of scale / rotate / translate / matrix / look_at steps.

use crate::math::Vec3;
use crate::params::value::Value;
use crate::params::{Param, Params, Range, Schema, Type};
use anyhow::{anyhow, Result};
use glam::{Affine3A, Mat3, Mat4, Quat};

/// One `to_world` step.
pub static TO_WORLD_STEP: Schema = Schema {
    name: "to_world_step",
    title: "`to_world` steps",
    doc: "one step of a placement: exactly one of scale, rotate, translate, matrix, look_at",
    params: &[
        Param::optional(
            "scale",
            Type::OneOf(&[Type::Number(Range::ANY), Type::Vec3]),
            "scale by one factor or per axis",
        ),
        Param::optional(
            "rotate",
            Type::Numbers(4, "{ax, ay, az, degrees}"),
            "rotate about an axis through the origin",
        ),
        Param::optional("translate", Type::Vec3, "move by a vector"),
        Param::optional(
            "matrix",
            Type::Numbers(16, "{m11, m12, …, m44}"),
            "an affine 4×4 matrix, row-major (last row 0 0 0 1)",
        ),
        Param::optional(
            "look_at",
            Type::Table(&LOOK_AT),
            "turn +z towards a target and move the origin there (Mitsuba 3's look_at)",
        ),
    ],
    example: r#"{ {scale = 0.5}, {rotate = {1, 0, 0, -90}}, {translate = {0, 1, 0}} }"#,
};

/// The `look_at` step's table.
pub static LOOK_AT: Schema = Schema {
    name: "look_at",
    title: "`look_at` step",
    doc: "+z turns towards `target`, +y towards `up`, and the origin moves to `origin`",
    params: &[
        Param::required("origin", Type::Vec3, "where the local origin goes"),
        Param::required("target", Type::Vec3, "the point local +z looks at"),
        Param::new(
            "up",
            Type::Vec3,
            crate::params::Default::Numbers(&[0.0, 1.0, 0.0]),
            "the direction local +y leans towards",
        ),
    ],
    example: r#"{ look_at = { origin = {0, 4, 2}, target = {0, 0, 0}, up = {0, 1, 0} } }"#,
};

/// The `look_at` matrix: +z → the unit direction to `target`, +x → up × z (normalized),
/// +y → z × x, origin → `origin` (Mitsuba 3's convention); `None` when the direction is zero or
/// parallel to `up`.
pub fn look_at(origin: Vec3, target: Vec3, up: Vec3) -> Option<Affine3A> {
    let z = (target - origin).try_normalize()?;
    let x = up.cross(z).try_normalize()?;
    let y = z.cross(x);
    Some(Affine3A::from_mat3_translation(
        Mat3::from_cols(x, y, z),
        origin,
    ))
}

/// An affine object-to-world transform with its normal matrix.
#[derive(Clone, Copy, Debug)]
pub struct Transform {
    /// Object → world.
    pub m: Affine3A,
    /// Inverse transpose of the linear part (maps normals).
    pub normal: Mat3,
}

impl Default for Transform {
    fn default() -> Self {
        Transform::new(Affine3A::IDENTITY)
    }
}

impl Transform {
    /// Wraps an affine matrix.
    pub fn new(m: Affine3A) -> Transform {
        let normal = Mat3::from(m.matrix3).inverse().transpose();
        Transform { m, normal }
    }

    /// Maps a point.
    #[inline]
    pub fn point(&self, p: Vec3) -> Vec3 {
        self.m.transform_point3(p)
    }

    /// Maps a direction (no translation).
    #[inline]
    pub fn vector(&self, v: Vec3) -> Vec3 {
        self.m.transform_vector3(v)
    }

    /// Maps a normal (inverse transpose); the result is normalized.
    #[inline]
    pub fn normal(&self, n: Vec3) -> Vec3 {
        (self.normal * n).normalize()
    }

    /// Whether the linear part is a rotation times a uniform scale (within rounding).
    pub fn uniform_scale(&self) -> Option<f32> {
        self.similarity_scale(1e-4)
    }

    /// The scale of the linear part if it is a rotation times a uniform scale, to within a
    /// relative tolerance `tol` on the axis lengths and their dot products.
    pub fn similarity_scale(&self, tol: f32) -> Option<f32> {
        let c = [
            self.m.matrix3.x_axis,
            self.m.matrix3.y_axis,
            self.m.matrix3.z_axis,
        ];
        let s = Vec3::from(c[0]).length();
        let ok = c
            .iter()
            .all(|a| (Vec3::from(*a).length() - s).abs() <= tol * s)
            && c[0].dot(c[1]).abs() <= tol * s * s
            && c[0].dot(c[2]).abs() <= tol * s * s
            && c[1].dot(c[2]).abs() <= tol * s * s;
        ok.then_some(s)
    }

    /// Reads the optional `to_world` list of a shape; a singular result is an error.
    pub fn from_params(p: &mut Params, key: &str) -> Result<Transform> {
        let Some(v) = p.take(key) else {
            return Ok(Transform::default());
        };
        let path = p.key_path(key);
        let file = p.file().to_string();
        let steps = match v {
            Value::List(steps) => steps,
            Value::Table(t) if t.is_empty() => vec![],
            Value::Table(t) => vec![Value::Table(t)],
            other => {
                return Err(anyhow!(
                    "{file}: {path}: expected a list of steps, got {}",
                    other.show()
                ))
            }
        };
        let mut m = Affine3A::IDENTITY;
        for (i, step) in steps.into_iter().enumerate() {
            let mut sp = Params::from_value(&file, &format!("{path}[{}]", i + 1), step)?
                .declare(TO_WORLD_STEP.params);
            m = step_matrix(&mut sp)? * m;
        }
        if !(m.matrix3.determinant().abs() > 1e-12) || !m.is_finite() {
            return Err(anyhow!(
                "{file}: {path}: the transform is singular or not finite"
            ));
        }
        Ok(Transform::new(m))
    }
}

fn step_matrix(sp: &mut Params) -> Result<Affine3A> {
    let keys = ["scale", "rotate", "translate", "matrix", "look_at"];
    let present: Vec<&str> = keys.iter().copied().filter(|k| sp.has(k)).collect();
    if present.len() != 1 {
        sp.finish()?;
        return Err(sp.error_at(
            "",
            "each step needs exactly one of scale, rotate, translate, matrix, look_at",
        ));
    }
    let m = match present[0] {
        "scale" => Affine3A::from_scale(sp.vec3_or_number("scale")?.unwrap_or(Vec3::ONE)),
        "rotate" => {
            let r = sp.numbers("rotate")?.unwrap_or_default();
            let axis = Vec3::new(r[0] as f32, r[1] as f32, r[2] as f32);
            if axis.length_squared() == 0.0 {
                return Err(sp.error_at("rotate", "the rotation axis is zero"));
            }
            Affine3A::from_quat(Quat::from_axis_angle(
                axis.normalize(),
                (r[3] as f32).to_radians(),
            ))
        }
        "translate" => Affine3A::from_translation(sp.vec3_opt("translate")?.unwrap_or_default()),
        "look_at" => {
            let mut lp = sp.child_or_empty("look_at")?;
            let origin = lp.vec3_opt("origin")?.ok_or_else(|| lp.missing("origin"))?;
            let target = lp.vec3_opt("target")?.ok_or_else(|| lp.missing("target"))?;
            let up = lp.vec3("up")?;
            lp.finish()?;
            look_at(origin, target, up).ok_or_else(|| {
                lp.error_at(
                    "",
                    "origin and target must differ, and up must not be parallel to target − origin",
                )
            })?
        }
        _ => {
            let v = sp.numbers("matrix")?.unwrap_or_default();
            let a: Vec<f32> = v.iter().map(|x| *x as f32).collect();
            // Row-major in the scene; glam is column-major.
            let m = Mat4::from_cols_slice(&a).transpose();
            if m.row(3) != glam::Vec4::new(0.0, 0.0, 0.0, 1.0) {
                return Err(sp.error_at(
                    "matrix",
                    "only affine matrices (last row 0 0 0 1) are supported",
                ));
            }
            Affine3A::from_mat4(m)
        }
    };
    sp.finish()?;
    Ok(m)
}
