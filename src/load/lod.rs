//! The level-of-detail step of a build: which shapes' hits need a footprint under
//! `integrator.lod = "auto"` (materials that read color maps filter them over it).

use crate::integrator::Lod;
use crate::scene::shading::ShapeLod;
use crate::scene::{Scene, NONE};
use std::sync::Arc;

/// Attaches to every shape the level-of-detail work its hits need (nothing with `lod = "off"`);
/// returns whether any shape has some (then paths carry ray cones).
pub(super) fn attach(scene: &mut Scene, lod: Lod) -> bool {
    let mut any = false;
    for (i, shading) in scene.shape_shading.iter_mut().enumerate() {
        shading.lod = None;
        let mat = scene.shape_material[i];
        if lod == Lod::Off || mat == NONE {
            continue;
        }
        let colors = scene.materials[mat as usize].needs_uv();
        if colors {
            shading.lod = Some(Arc::new(ShapeLod { colors }));
            any = true;
        }
    }
    any
}
