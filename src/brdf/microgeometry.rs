//! `microgeometry`: a lighting model ray-traced from a periodic tile of finer geometry (the
//! paper's hierarchy of scale): the tile's shapes and materials are lit from above, uniformly
//! over the tile, from each incident direction of a table, and every path is followed through
//! shadowing, masking and interreflection ([`crate::micro`]). The light leaving above is the
//! reflection table; light leaving below is lost and reported, or with `transmission = true`
//! kept: the tile is then lit from below too, and the material is a [`Sheet`] that reflects
//! and transmits on both sides. The tile's x axis is the macro
//! tangent and its z axis the macro normal, so frame maps turn the whole tile; any material
//! (tables and other `microgeometry` materials included) may be used inside, so levels nest.
//!
//! Parameters:
//! - `tile` (table, required): `size` ({sx, sy}, required: the period in the tile's xy plane),
//!   `materials` (named materials, as the scene's), `shapes` (a list of shapes as in a scene, each
//!   with its `material`, `tangent` and `frame_map`; required). Lights in a tile are not used.
//! - `max_depth` (integer in [1, 1024], default 16): most bounces of a path in the tile.
//! - `transmission` (boolean, default false): keep the light that passes through the tile (a
//!   sheet lit from both sides: four tables, twice the tracing) instead of losing it.
//! - `incident` ({theta, phi}, default {10, 24}): incident directions tabulated.
//! - `lobe` (integer in [8, 256], default 32): nodes per axis of each lobe.
//! - `samples` (integer in [64, 16777216], default 16384): light paths traced per incident
//!   direction of the table.
//! - `symmetry` (`"none"` | `"x"` | `"y"` | `"xy"`, default `"none"`): mirror symmetries of the
//!   tile (x → −x, y → −y) to store once.
//! - `seed` (integer ≥ 0, default 0): seed of the paths.
//!
//! The table is cached by the content of the tile and these settings; `--stats` reports where
//! the tile's light went (reflected, lost below, absorbed, cut by `max_depth`).

use super::sheet::{Sheet, Side};
use super::table::TableBrdf;
use super::tabulated::{read_layout, read_symmetry, INCIDENT, LOBE};
use super::BrdfRef;
use crate::kirchhoff::table::Table;
use crate::kirchhoff::tabulate::Layout;
use crate::params::{Default, Entry, Kind, Param, Params, Range, Schema, Type, Value};
use anyhow::{anyhow, Result};
use std::sync::{Arc, OnceLock};

static SHAPE: Type = Type::Plugin(Kind::Shape);
static MATERIAL: Type = Type::Plugin(Kind::Material);

/// The `tile` table of a `microgeometry` material.
pub static TILE: Schema = Schema {
    name: "microgeometry_tile",
    title: "The `tile` of a `microgeometry` material",
    doc: "one period of finer geometry: its size, materials and shapes (z up = the macro normal, x = the macro tangent)",
    params: &[
        Param::required(
            "size",
            Type::Numbers(2, "{sx, sy}"),
            "the period along the tile's x and y axes",
        ),
        Param::optional(
            "materials",
            Type::Dict(&MATERIAL),
            "named materials, referred to by the tile's shapes",
        ),
        Param::required("shapes", Type::List(&SHAPE), "the tile's geometry, as in a scene"),
    ],
    example: r#"{ size = {1, 1},
  shapes = { { type = "rectangle", to_world = { {scale = 0.5}, {translate = {0.5, 0.5, 0}} } } } }"#,
};

/// The registered plugin and its parameters.
pub const ENTRY: Entry<BrdfRef> = Entry {
    name: "microgeometry",
    doc: "a lighting model ray-traced from a periodic tile of finer geometry",
    params: &[
        Param::required(
            "tile",
            Type::Table(&TILE),
            "one period of finer geometry: size, materials, shapes",
        ),
        Param::integer(
            "max_depth",
            Range::closed(1.0, 1024.0),
            16,
            "most bounces of a path in the tile",
        ),
        Param::bool(
            "transmission",
            false,
            "keep the light passing through the tile (lit from both sides) instead of losing it",
        ),
        Param::new(
            "incident",
            INCIDENT.ty,
            Default::Computed("{10, 24}"),
            INCIDENT.doc,
        ),
        Param::new("lobe", LOBE.ty, Default::Computed("32"), LOBE.doc),
        Param::integer(
            "samples",
            Range::closed(64.0, 16_777_216.0),
            16384,
            "light paths traced per incident direction of the table",
        ),
        Param::choice(
            "symmetry",
            &["none", "x", "y", "xy"],
            "mirror symmetries of the tile (x → −x, y → −y), stored once",
        ),
        Param::integer(
            "seed",
            Range::closed(0.0, 4_294_967_295.0),
            0,
            "seed of the light paths",
        ),
    ],
    example: r#"{ type = "microgeometry", incident = {6, 12}, lobe = 24, samples = 4096,
  tile = { size = {2, 2},
           materials = { white = { type = "lambert", reflectance = 0.8 } },
           shapes = {
             { type = "rectangle", material = "white" },
             { type = "sphere", center = {0, 0, 0.2}, radius = 0.6, material = "white" } } } }"#,
    source: file!(),
    build,
};

/// How a tile is to be tabulated (everything but the tile).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct TileSettings {
    /// Incident and lobe nodes (`samples` = incident directions averaged per node side).
    pub layout: Layout,
    /// Light paths per incident node.
    pub paths: usize,
    /// Most bounces per path.
    pub max_depth: u32,
    /// Whether light leaving below is kept.
    pub transmission: bool,
    /// Seed of the paths.
    pub seed: u64,
}

/// The tables of a tile: its reflection from above, and with transmission both sides'.
pub enum TileTables {
    /// Lit from above only; what passes below is lost.
    Reflection(Arc<Table>),
    /// Lit from both sides, reflection and transmission each.
    Sheet {
        /// Lit from above.
        front: Side,
        /// Lit from below, in the frame turned over.
        back: Side,
    },
}

/// Builds and tabulates tiles. The scene loader provides it (building a tile means building
/// shapes and materials, which the loader does); a bag without a loader has none.
pub trait TileTabulator: Send + Sync {
    /// The tables of `tile` (the raw `tile` value found in `parent`).
    fn tabulate(&self, parent: &Params, tile: Value, settings: &TileSettings)
        -> Result<TileTables>;
}

/// The session's [`TileTabulator`], installed by the loader (a session resource).
#[derive(Default)]
pub struct TileHook(pub OnceLock<Arc<dyn TileTabulator>>);

/// Builds a `microgeometry` material.
pub fn build(p: &mut Params) -> Result<BrdfRef> {
    let tile = p.take("tile").ok_or_else(|| p.missing("tile"))?;
    if !matches!(tile, Value::Table(_)) {
        return Err(p.invalid("tile", &tile.show()));
    }
    let max_depth = p.integer("max_depth")? as u32;
    let mut layout = read_layout(p, [10, 24], 32)?;
    layout.incident.symmetry = read_symmetry(p)?;
    // Every path of a node enters along the node's own direction: the paths average over the
    // tile already, and jittered directions would each have their own horizon, which blurs a
    // diffuse lobe's edge (3% low at 30°, 15% at 80° for a flat Lambertian tile).
    layout.samples = 1;
    let settings = TileSettings {
        layout,
        paths: p.integer("samples")? as usize,
        max_depth,
        transmission: p.bool("transmission")?,
        seed: p.integer("seed")? as u64,
    };
    let hook = p
        .lua()
        .and_then(|l| l.shared.resource::<TileHook>().0.get().cloned())
        .ok_or_else(|| {
            anyhow!(
                "{}: {}: microgeometry materials need a scene loaded by Lustre (they build shapes)",
                p.file(),
                p.key_path("tile")
            )
        })?;
    Ok(match hook.tabulate(p, tile, &settings)? {
        TileTables::Reflection(table) => Arc::new(TableBrdf::new(table)),
        TileTables::Sheet { front, back } => Arc::new(Sheet::new(front, back)),
    })
}
