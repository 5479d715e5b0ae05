//! Everything a scene table can hold, for the docs: the scene root, the plain tables and every
//! plugin registry, in documentation order.

use super::{Api, Info, Kind, Param, Schema, Type};
use crate::brdf::BRDFS;
use crate::framemap::FRAME_MAPS;
use crate::integrator::INTEGRATORS;
use crate::microsurface::MICROSURFACES;
use crate::scene::lights::LIGHTS;
use crate::scene::shapes::SHAPES;
use crate::texture::COLOR_MAPS;

/// The table a scene file returns.
pub static SCENE: Schema = Schema {
    name: "scene",
    title: "The scene table",
    doc: "what a scene file returns",
    params: &[
        Param::new(
            "film",
            Type::Table(&crate::film::FILM),
            super::Default::Computed("{} (512 × 384, 16 spp)"),
            "the image: size, samples per pixel, filter, output",
        ),
        Param::new(
            "camera",
            Type::Table(&crate::camera::CAMERA),
            super::Default::Computed("{} (at the origin, looking down −z)"),
            "the camera",
        ),
        Param::new(
            "integrator",
            Type::Plugin(Kind::Integrator),
            super::Default::Computed("{ type = \"path\" }"),
            "how light is transported",
        ),
        Param::optional(
            "lights",
            Type::List(&Type::Plugin(Kind::Light)),
            "the emitters (none: only area lights' shapes would glow, and there are none)",
        ),
        Param::optional(
            "materials",
            Type::Dict(&Type::Plugin(Kind::Material)),
            "named materials, referred to by the shapes' material keys",
        ),
        Param::optional(
            "shapes",
            Type::List(&Type::Plugin(Kind::Shape)),
            "the geometry",
        ),
    ],
    example: r#"{
  film = { width = 320, height = 240, spp = 4 },
  camera = { origin = {0, 1, 4}, target = {0, 0.5, 0} },
  lights = { { type = "point", position = {2, 4, 3}, intensity = {20, 20, 20} } },
  materials = { steel = { type = "microfacet", alpha_u = 0.05, alpha_v = 0.3 } },
  shapes = { { type = "sphere", center = {0, 0.5, 0}, radius = 0.5, material = "steel" } },
}"#,
};

/// The plain (non-plugin) tables, in documentation order.
pub fn tables() -> Vec<&'static Schema> {
    vec![
        &SCENE,
        &crate::film::FILM,
        &crate::camera::CAMERA,
        &crate::scene::shapes::SHAPE_KEYS,
        &crate::scene::shapes::TO_WORLD_STEP,
        &crate::framemap::lua::TABLE,
        &crate::framemap::rotate::ANGLE_TABLE,
        &crate::texture::lua::TABLE,
        &crate::microsurface::lua::TABLE,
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
    vec![&crate::batch::api::BATCH]
}
