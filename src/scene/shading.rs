//! Per-shape shading-frame settings as the renderer uses them: the tangent override and the
//! frame map (read by [`crate::load::shading`]).

use crate::framemap::FrameMapRef;
use crate::math::Vec3;

/// How a hit's plain tangent is chosen before any frame map applies.
#[derive(Clone, Copy, Debug, Default)]
pub enum Tangent {
    /// ∂p/∂u (or the mesh's smooth per-vertex tangent).
    #[default]
    Plain,
    /// A fixed world-space direction.
    Fixed(Vec3),
    /// The plain tangent rotated by this angle (radians) about the normal.
    Angle(f32),
}

/// The shading-frame settings of one shape.
#[derive(Clone, Default)]
pub struct ShapeShading {
    /// Tangent override.
    pub tangent: Tangent,
    /// Frame map applied on top of the (overridden) plain frame.
    pub frame_map: Option<FrameMapRef>,
    /// Level-of-detail work its hits need under `integrator.lod = "auto"` (`None`: none).
    pub lod: Option<std::sync::Arc<ShapeLod>>,
}

/// What level of detail a shape's hits use when the footprint asks for it.
#[derive(Clone, Debug, Default)]
pub struct ShapeLod {
    /// The material reads color maps: its lookups are filtered over the hit's footprint.
    pub colors: bool,
}

impl ShapeShading {
    /// Whether hits on this shape need a full frame even for isotropic materials.
    pub fn maps_frame(&self) -> bool {
        self.frame_map.is_some()
    }
}
