//! Everything a scene table can hold, for the docs: the scene root, the plain tables and every
//! plugin registry, in documentation order.

use crate::brdf::BRDFS;
use crate::framemap::FRAME_MAPS;
use crate::integrator::INTEGRATORS;
use crate::load::lights::LIGHTS;
use crate::load::shapes::SHAPES;
use crate::microsurface::MICROSURFACES;
use crate::params::{Api, Info, Kind, Param, Schema};
use crate::texture::COLOR_MAPS;

/// The plain (non-plugin) tables, in documentation order.
pub fn tables() -> Vec<&'static Schema> {
    vec![
        &crate::load::SCENE,
        &crate::film::FILM,
        &crate::camera::CAMERA,
        &crate::load::shapes::SHAPE_KEYS,
        &crate::geometry::transform::TO_WORLD_STEP,
        &crate::geometry::transform::LOOK_AT,
        &crate::framemap::lua::TABLE,
        &crate::framemap::rotate::ANGLE_TABLE,
        &crate::weave::table::DRAFT,
        &crate::weave::table::YARNS,
        &crate::texture::lua::TABLE,
        &crate::microsurface::lua::TABLE,
        &crate::brdf::microgeometry::TILE,
    ]
}

/// One registry's declarations.
pub struct Section {
    /// The kind.
    pub kind: Kind,
    /// Keys every plugin of the kind takes.
    pub common: &'static [Param],
    /// The plugins.
    pub plugins: Vec<Info>,
}

/// Every registry, in documentation order.
pub fn sections() -> Vec<Section> {
    let s = |kind, common: &'static [Param], plugins: Vec<Info>| Section {
        kind,
        common,
        plugins,
    };
    vec![
        s(Kind::Material, BRDFS.common, BRDFS.infos()),
        s(Kind::Shape, SHAPES.common, SHAPES.infos()),
        s(Kind::Light, LIGHTS.common, LIGHTS.infos()),
        s(Kind::Integrator, INTEGRATORS.common, INTEGRATORS.infos()),
        s(Kind::FrameMap, FRAME_MAPS.common, FRAME_MAPS.infos()),
        s(Kind::ColorMap, COLOR_MAPS.common, COLOR_MAPS.infos()),
        s(
            Kind::Microsurface,
            MICROSURFACES.common,
            MICROSURFACES.infos(),
        ),
    ]
}

/// Every registered plugin.
pub fn plugins() -> Vec<Info> {
    sections().into_iter().flat_map(|s| s.plugins).collect()
}

/// The global Lua API tables besides the scene language (the batch API), in documentation order.
pub fn apis() -> Vec<&'static Api> {
    vec![&crate::load::scene_api::LUSTRE, &crate::batch::api::BATCH]
}
