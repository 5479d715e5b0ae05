//! Integrators: `path` (unidirectional path tracing with next-event estimation and MIS) and
//! `direct` (Whitted-style direct lighting, recursing only through delta BRDFs).
//!
//! Parameters (the scene's `integrator` table):
//! - `type` (`"path"` | `"direct"`, default `"path"`).
//! - `max_depth` (integer in [-1, 1048576], not 0; default -1 for `path`, as Mitsuba 3, and 16
//!   for `direct`'s specular chains): 1 = emitters only, 2 = direct light, -1 = unbounded.
//! - `rr_depth` (integer in [1, 1048576], default 5): depth from which Russian roulette may end
//!   paths.
//! - `strategy` (`"mis"` | `"brdf"` | `"light"`, default `"mis"`): which direct-light sampling
//!   strategies are used (for benchmarks).
//! - `light_selection` (`"importance"` | `"tree"` | `"uniform"`, default `"importance"`): how
//!   next-event estimation picks a light: by its estimated irradiance at the shading point (with
//!   a uniform share) for up to 16 lights and through the light tree beyond, always through the
//!   tree, or uniformly as Mitsuba 3 does.
//! - `lod` (`"auto"` | `"off"`, default `"auto"`): level of detail by pixel footprint (ray
//!   cones, [`footprint`]): color maps filtered over the footprint and, where a footprint spans
//!   many cells of a periodic frame map, the map's aggregate lighting model; `"off"` point-samples
//!   every map.

pub mod aov;
pub mod footprint;
mod frame;
mod path;

pub use frame::shading_frame;
pub(crate) use frame::{surface_frame, surface_frame_with};

use crate::light::select::Selection;
use crate::params::Params;
use crate::params::{Entry, Param, Range, Registry};
use anyhow::Result;

/// Per-thread event counts, summed into the render statistics.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Counters {
    /// Rays traced (camera, bounce and shadow).
    pub rays: u64,
    /// Shading frames that were degenerate (bad tangent or frame-map value) and fell back.
    pub frame_fallbacks: u64,
    /// Levels of detail used.
    pub lod: LodCounts,
}

impl std::ops::AddAssign for Counters {
    fn add_assign(&mut self, o: Counters) {
        self.rays += o.rays;
        self.frame_fallbacks += o.frame_fallbacks;
        self.lod += o.lod;
    }
}

/// How often each level of detail was used, in shading vertices.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct LodCounts {
    /// Vertices whose color maps were looked up filtered over their footprint.
    pub filtered: u64,
    /// Vertices of a shape with an aggregate lighting model that point-sampled the frame map.
    pub mapped: u64,
    /// Vertices shaded with the aggregate lighting model of their frame map.
    pub aggregate: u64,
}

impl std::ops::AddAssign for LodCounts {
    fn add_assign(&mut self, o: LodCounts) {
        self.filtered += o.filtered;
        self.mapped += o.mapped;
        self.aggregate += o.aggregate;
    }
}

impl LodCounts {
    /// The counts as a JSON object (for `--stats`).
    pub fn to_json(&self) -> serde_json::Value {
        serde_json::json!({
            "filtered": self.filtered,
            "mapped": self.mapped,
            "aggregate": self.aggregate,
        })
    }
}

/// Level of detail by footprint, or point sampling of every map.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Lod {
    /// Footprint-driven filtering and aggregate lighting models.
    Auto,
    /// Point sampling of every map (the ground truth).
    Off,
}

/// Which light transport to compute.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Kind {
    /// Full global illumination.
    Path,
    /// Direct light only, plus perfect specular chains.
    Direct,
}

/// Integrator settings.
#[derive(Clone, Copy, Debug)]
pub struct Integrator {
    /// Path or direct.
    pub kind: Kind,
    /// Longest path, counted as Mitsuba 3 does: 1 = emitters only, 2 = direct light, −1 = unbounded.
    pub max_depth: i32,
    /// Depth from which Russian roulette may end paths.
    pub rr_depth: i32,
    /// Which sampling strategies next-event/BRDF sampling use (for benchmarks).
    pub strategy: Strategy,
    /// How next-event estimation picks a light.
    pub light_selection: Selection,
    /// Level of detail by footprint, or none.
    pub lod: Lod,
    /// Whether paths carry ray cones: set by the loader when `lod` is `Auto` and some shape
    /// has level-of-detail work (scenes without any pay nothing for footprints).
    pub footprints: bool,
}

/// Sampling strategy for direct light.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Strategy {
    /// Light sampling and BRDF sampling combined by the power heuristic.
    Mis,
    /// BRDF sampling only (emitters found by hitting them).
    Brdf,
    /// Light sampling only (emitters hit by BRDF rays add nothing, except from delta BRDFs).
    Light,
}

const LOD: Param = Param::choice(
    "lod",
    &["auto", "off"],
    "level of detail by pixel footprint: color maps filtered over it and aggregate lighting models where it spans many cells of a periodic frame map; off: point-sample every map",
);
const DEPTH: Range = Range::closed(-1.0, (1 << 20) as f64);
const RR_DEPTH: Param = Param::integer(
    "rr_depth",
    Range::closed(1.0, (1 << 20) as f64),
    5,
    "depth from which Russian roulette may end paths",
);
const STRATEGY: Param = Param::choice(
    "strategy",
    &["mis", "brdf", "light"],
    "direct-light sampling: both strategies by MIS, BRDF sampling only, light sampling only",
);
const LIGHT_SELECTION: Param = Param::choice(
    "light_selection",
    &["importance", "tree", "uniform"],
    "how next-event estimation picks a light: by its estimated irradiance at the point (with a uniform share) for up to 16 lights and by the light tree beyond, always by the light tree, or uniformly",
);

/// Every integrator, by scene name (the scene's `integrator` table; the default is `path`).
pub static INTEGRATORS: Registry<Integrator> = Registry {
    kind: crate::params::Kind::Integrator,
    common: &[],
    entries: &[
        Entry {
            name: "path",
            doc: "unidirectional path tracing with next-event estimation and MIS",
            params: &[
                Param::integer(
                    "max_depth",
                    DEPTH,
                    -1,
                    "longest path as in Mitsuba 3: 1 = emitters only, 2 = direct light, -1 = unbounded (not 0)",
                ),
                RR_DEPTH,
                STRATEGY,
                LIGHT_SELECTION,
                LOD,
            ],
            example: r#"{ type = "path", max_depth = 6 }"#,
            source: file!(),
            build: |p| Integrator::read(p, Kind::Path),
        },
        Entry {
            name: "direct",
            doc: "Whitted-style direct lighting, recursing only through delta BRDFs",
            params: &[
                Param::integer(
                    "max_depth",
                    DEPTH,
                    16,
                    "longest specular chain, counted as for path (-1 = unbounded, not 0)",
                ),
                RR_DEPTH,
                STRATEGY,
                LIGHT_SELECTION,
                LOD,
            ],
            example: r#"{ type = "direct" }"#,
            source: file!(),
            build: |p| Integrator::read(p, Kind::Direct),
        },
    ],
};

impl Integrator {
    /// Builds the integrator named by the bag's `type` (default `"path"`), see [`INTEGRATORS`].
    pub fn from_params(p: &mut Params) -> Result<Integrator> {
        INTEGRATORS.build(p, Some("path"))
    }

    fn read(p: &mut Params, kind: Kind) -> Result<Integrator> {
        let max_depth = p.integer("max_depth")? as i32;
        if max_depth == 0 {
            return Err(p.invalid("max_depth", "0"));
        }
        let rr_depth = p.integer("rr_depth")? as i32;
        let strategy = match p.choice("strategy")?.as_str() {
            "mis" => Strategy::Mis,
            "brdf" => Strategy::Brdf,
            _ => Strategy::Light,
        };
        let light_selection = match p.choice("light_selection")?.as_str() {
            "uniform" => Selection::Uniform,
            "tree" => Selection::Tree,
            _ => Selection::Importance,
        };
        let lod = match p.choice("lod")?.as_str() {
            "off" => Lod::Off,
            _ => Lod::Auto,
        };
        Ok(Integrator {
            kind,
            max_depth,
            rr_depth,
            strategy,
            light_selection,
            lod,
            footprints: false,
        })
    }
}
