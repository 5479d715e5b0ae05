//! The built, render-ready scene: shapes in a BVH, materials and lights resolved to indices, and
//! per-shape shading frames. The loader ([`crate::load`]) makes it; the integrator reads it.

pub mod shading;

use crate::brdf::{BrdfRef, Caps};
use crate::geometry::bvh::Geometry;
use crate::light::Light;
use std::sync::Arc;

/// Marks "no material" / "no light" in the per-shape tables.
pub const NONE: u32 = u32::MAX;

/// A render-ready scene: geometry in a BVH, materials and lights resolved to indices.
pub struct Scene {
    /// All shapes (shared with later loads when they did not change).
    pub geometry: Arc<Geometry>,
    /// Material index per shape ([`NONE`] = black, for emitters).
    pub shape_material: Vec<u32>,
    /// Light index per shape ([`NONE`] = not an emitter).
    pub shape_light: Vec<u32>,
    /// Materials.
    pub materials: Vec<BrdfRef>,
    /// What each material declares ([`Caps::of`] of `materials[i]`), so hits need no indirect
    /// calls to ask.
    pub material_caps: Vec<Caps>,
    /// Material names, by index (inline materials get their key path).
    pub material_names: Vec<String>,
    /// Tangent override and frame map per shape.
    pub shape_shading: Vec<shading::ShapeShading>,
    /// Lights.
    pub lights: Vec<Light>,
    /// Index of the constant environment light, if any.
    pub environment: Option<u32>,
    /// Per light, what choosing lights by estimated irradiance needs (precomputed).
    pub light_estimators: Vec<crate::light::select::Estimator>,
    /// The light BVH over the same lights, for choosing among many.
    pub light_tree: crate::light::tree::LightTree,
}
