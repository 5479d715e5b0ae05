//! `yarns`: one material for the warp, one for the weft and one for the gaps between them, picked
//! by the yarn seen at each point of a weave — a glossy warp over a matte weft, an indigo denim
//! warp over an undyed weft. By default it follows the shape's own `weave` frame map (its pattern
//! or draft, tiles and width are copied in at load, so they are written once); the weave keys
//! given here make its own.
//!
//! Parameters:
//! - `warp` (material name or table, required): the warp ends' material.
//! - `weft` (material name or table, required): the picks' material.
//! - `gap` (material name or table, default: the weft's): what shows between the yarns.
//! - `pattern` (default `"plain"`), `draft`, `tiles` (default 8), `width`: the weave keys, as
//!   the `weave` frame map's; given none, those of the shape's own weave map are copied in (and
//!   without one, a plain weave with 8 repeats).

use super::hit::HitBrdf;
use super::{Brdf, BrdfRef, BrdfSample, BRDFS};
use crate::math::{Rgb, Vec2, Vec3};
use crate::params::{Entry, Kind, Param, Params, Type};
use crate::weave::cloth::{Cloth, Yarn};
use crate::weave::keys;
use anyhow::Result;
use std::sync::Arc;

/// Materials picked by the yarn on top.
pub struct Yarns {
    cloth: Cloth,
    tiles: (f32, f32),
    warp: BrdfRef,
    weft: BrdfRef,
    gap: Option<BrdfRef>,
}

static MATERIAL: [Type; 2] = [Type::Str, Type::Plugin(Kind::Material)];

/// The registered plugin and its parameters.
pub const ENTRY: Entry<BrdfRef> = Entry {
    name: "yarns",
    doc: "a material for the warp, one for the weft and one for the gaps, by the yarn on top of a weave",
    params: &[
        Param::required("warp", Type::OneOf(&MATERIAL), "the warp ends' material (a name or a table)"),
        Param::required("weft", Type::OneOf(&MATERIAL), "the picks' material (a name or a table)"),
        Param::optional("gap", Type::OneOf(&MATERIAL), "what shows between the yarns; none: the weft's material"),
        keys::PATTERN,
        keys::DRAFT,
        keys::TILES,
        keys::WIDTH,
    ],
    example: r#"{ type = "yarns", pattern = "satin", tiles = 8, warp = { type = "phong_aniso", nu = 400, nv = 8, rs = 0.3, rd = {0.3, 0.05, 0.1} }, weft = { type = "lambert", reflectance = {0.2, 0.05, 0.08} } }"#,
    source: file!(),
    build,
};

fn material(p: &mut Params, key: &str) -> Result<Option<BrdfRef>> {
    match p.child(key)? {
        None => Ok(None),
        Some(mut c) => BRDFS.build(&mut c, None).map(Some),
    }
}

/// Builds [`Yarns`] from its parameters (material names were replaced by their tables at load).
pub fn build(p: &mut Params) -> Result<BrdfRef> {
    let warp = material(p, "warp")?.ok_or_else(|| p.missing("warp"))?;
    let weft = material(p, "weft")?.ok_or_else(|| p.missing("weft"))?;
    let gap = material(p, "gap")?;
    let layout = keys::read(p)?;
    Ok(Arc::new(Yarns {
        cloth: layout.cloth,
        tiles: layout.tiles,
        warp,
        weft,
        gap,
    }))
}

impl Yarns {
    /// The material at `uv`.
    #[inline]
    fn at(&self, uv: Vec2) -> &dyn Brdf {
        match self.cloth.spot(uv.x, uv.y, self.tiles).yarn() {
            Yarn::Warp(_) => &*self.warp,
            Yarn::Weft(_) => &*self.weft,
            Yarn::Gap { .. } => self.gap.as_deref().unwrap_or(&*self.weft),
        }
    }

    fn all(&self) -> impl Iterator<Item = &BrdfRef> {
        [&self.warp, &self.weft].into_iter().chain(self.gap.iter())
    }
}

impl Brdf for Yarns {
    fn eval(&self, wi: Vec3, wo: Vec3, uv: Vec2) -> Rgb {
        self.at(uv).eval(wi, wo, uv)
    }

    fn pdf(&self, wi: Vec3, wo: Vec3, uv: Vec2) -> f32 {
        self.at(uv).pdf(wi, wo, uv)
    }

    fn sample(&self, wi: Vec3, u: Vec2, uv: Vec2) -> Option<BrdfSample> {
        self.at(uv).sample(wi, u, uv)
    }

    fn needs_frame(&self) -> bool {
        self.all().any(|b| b.needs_frame())
    }

    fn needs_uv(&self) -> bool {
        true
    }

    fn is_delta(&self) -> bool {
        self.all().all(|b| b.is_delta())
    }

    fn albedo(&self, uv: Vec2) -> Rgb {
        self.at(uv).albedo(uv)
    }

    fn bind(&self, wi: Vec3, uv: Vec2) -> Option<HitBrdf<'_>> {
        Some(HitBrdf::new(self.at(uv), wi, uv))
    }
}
