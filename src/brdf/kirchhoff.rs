//! `kirchhoff`: a lighting model computed from a microsurface with the Kirchhoff integral (the
//! paper's eq. 5), tabulated once over hemisphere cells of incident × outgoing directions (cached
//! on disk) and interpolated in the surface frame at render time. See [`crate::kirchhoff`] for the
//! methods and [`crate::kirchhoff::table`] for the table, its interpolation and its sampling.
//!
//! Parameters:
//! - `microsurface` (table or Lua function `h(x, y)`, required): the height field, in µm — see
//!   [`crate::microsurface`].
//! - `conductor` (boolean, default `true` unless `ior` is given): the paper's perfect conductor
//!   (η → ∞, |R| = 1).
//! - `ior` (number > 0 or `{n, k}`): relative index of refraction; `{n, k}` is a complex index
//!   (a metal).
//! - `fresnel` (`"unpolarized"` | `"kajiya"`, default `"unpolarized"`): the physical unpolarized
//!   reflectance or the paper's A1 (real `ior` only).
//! - `wavelengths` (µm: a number or a list, default `{0.65, 0.55, 0.45}`): one value → grey;
//!   three → the R, G, B channels; any other count → through the CIE 1931 functions to sRGB.
//! - `spectral` (integer in [4, 64]): that many wavelengths over 0.38–0.78 µm through the CIE 1931
//!   functions (smooth diffraction colours); overrides `wavelengths`.
//! - `incident` ({theta, phi}, default {12, 24}): incident directions tabulated, in θ from the
//!   normal to 89° and in φ over the circle (only the part the surface's symmetry needs is
//!   stored; see [`crate::kirchhoff::incident`]).
//! - `lobe` (integer in [8, 256], default 48): nodes per axis of each lobe, over s = wi_xy + wo_xy
//!   (placed where the model's power is; see [`crate::kirchhoff::table`]).
//! - `symmetry` (`"auto"` | `"none"` | `"x"` | `"y"` | `"xy"`, default `"auto"`): the mirror
//!   symmetries exploited; `auto` takes those the microsurface declares (random surfaces) or has
//!   (detected from its heights, up to a shift).
//! - `method` (`"auto"` | `"fft"` | `"geometric"` | `"quadrature"`, default `"auto"`): the FFT +
//!   Taylor series over diffraction orders (wave optics; needs 2k·max|h − mean| ≤ 22), the
//!   geometric-optics limit (rough surfaces), or the direct quadrature of eq. 5 with per-point
//!   Fresnel (the slow reference). `auto` takes the series where it converges, else geometric;
//!   a random surface takes the geometric limit where g = (2kσ)² ≥ 30 ([`ROUGH_G`]).
//! - `realizations` (integer in [1, 256], default 1; for random surfaces 4, or 32 where every
//!   wavelength takes the rough limit): surface realizations averaged (random surfaces only:
//!   removes speckle and the slope statistics' sampling noise).
//! - `samples` (integer in [1, 8], default 2): incident directions per node side averaged.
//! - `diffuse` (color or color map, default 0): a Lambertian base (dyed fibres, paint) that
//!   receives the light the microsurface does not reflect (see [`TableBrdf::with_diffuse`]).

use super::tabulated::{read_layout, TableBrdf};
use super::BrdfRef;
use crate::kirchhoff::cache::{self, Key};
use crate::kirchhoff::fresnel::{Fresnel, Unit};
use crate::kirchhoff::geometric::Facets;
use crate::kirchhoff::incident::{IncidentGrid, Symmetry};
use crate::kirchhoff::lattice::{Series, MAX_SERIES_X};
use crate::kirchhoff::quadrature;
use crate::kirchhoff::table::Table;
use crate::kirchhoff::tabulate::{tabulate_built as fill, Layout, Source};
use crate::math::spectrum;
use crate::microsurface::{self, HeightField};
use crate::params::value::{show_number, Value};
use crate::params::Params;
use crate::params::{Default, Entry, Param, Range, Type};
use crate::texture::TextureParams;
use anyhow::Result;
use glam::DVec3;
use num_complex::Complex64;
use std::f64::consts::PI;
use std::sync::Arc;

/// Default incident nodes ({theta, phi}) and lobe nodes per axis.
pub const DEFAULT_INCIDENT: [usize; 2] = [12, 24];
/// Default lobe nodes per axis.
pub const DEFAULT_LOBE: usize = 48;

/// How the integral is computed.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Method {
    /// Series where it converges, else geometric.
    Auto,
    /// FFT + Taylor series over the diffraction orders.
    Fft,
    /// Geometric optics (facets).
    Geometric,
    /// Direct quadrature of eq. 5 at every diffraction order (slow).
    Quadrature,
}

/// Everything a table depends on besides the heights.
#[derive(Clone, Debug)]
pub struct Settings {
    /// Fresnel model.
    pub fresnel: Fresnel,
    /// Wavelengths in µm.
    pub wavelengths: Vec<f64>,
    /// RGB weight of each wavelength.
    pub weights: Vec<[f64; 3]>,
    /// The table's shape.
    pub layout: Layout,
    /// Method.
    pub method: Method,
    /// The surfaces are realizations of a random surface: `auto` takes the geometric limit where
    /// g = (2kσ)² ≥ [`ROUGH_G`] (see [`method_for`]).
    pub random: bool,
}

impl Settings {
    /// The cache key of a table of `first` (the surface, or realization 0 of a random one) and,
    /// for a random surface, its next `realizations − 1` realizations: those are deterministic
    /// functions of the generator and the heights of realization 0 already pin its parameters,
    /// seed and grid, so they are counted, not hashed (and not generated on a cache hit).
    fn key(&self, first: &HeightField, realizations: u64) -> String {
        let mut k = Key::new()
            .text("fresnel", &format!("{:?}", self.fresnel))
            .numbers("wavelengths", &self.wavelengths)
            .numbers(
                "weights",
                &self.weights.iter().flatten().copied().collect::<Vec<_>>(),
            )
            .numbers(
                "layout",
                &[
                    self.layout.incident.n_theta as f64,
                    self.layout.incident.n_phi as f64,
                    self.layout.lobe as f64,
                ],
            )
            .text("symmetry", self.layout.incident.symmetry.name())
            .text("method", &format!("{:?}", self.method))
            .numbers("samples", &[self.layout.samples as f64])
            .numbers(
                "facet slope bins",
                &[crate::kirchhoff::geometric::SLOPE_BINS],
            );
        if self.random {
            // Pooled facets, and `auto` choosing the rough limit by g.
            k = k.numbers("random: pooled facets, rough limit from g", &[ROUGH_G]);
        }
        k.numbers("size", &[first.size, first.n as f64])
            .numbers("h", &first.h)
            .numbers("realizations", &[realizations as f64])
            .finish()
    }
}

/// Default realizations of a random surface that takes the geometric limit at every wavelength
/// (pooled facets: the cost barely grows with them; see docs/benchmarks.md).
pub const ROUGH_REALIZATIONS: u64 = 32;
/// Default realizations of a random surface that takes the series (each costs a series).
pub const WAVE_REALIZATIONS: u64 = 4;

/// The method `auto` picks for a surface at wavelength `lambda`.
pub fn auto_method(hf: &HeightField, lambda: f64) -> Method {
    let x = 2.0 * (2.0 * PI / lambda) * hf.max_deviation();
    if x <= MAX_SERIES_X {
        Method::Fft
    } else {
        Method::Geometric
    }
}

/// A random surface whose g = (2kσ)² (σ the realization's rms height) reaches this takes the
/// geometric limit under `auto`: its ensemble lobe is then the rough limit within a few percent
/// near the mirror direction up to θ = 60° (`benches/gaussian_error.rs --theory`), the coherent
/// part e^{−g} is gone, and the series would only add speckle at many times the cost.
pub const ROUGH_G: f64 = 30.0;

/// Whether a realization of a random surface is rough enough for the geometric limit at
/// wavelength `lambda` (g = (2kσ)² ≥ [`ROUGH_G`]).
pub fn rough_enough(hf: &HeightField, lambda: f64) -> bool {
    let k = 2.0 * PI / lambda;
    (2.0 * k * hf.rms()).powi(2) >= ROUGH_G
}

/// The method used for `hf` at wavelength `lambda`: for realizations of a random surface, `auto`
/// decides by g (the same for every realization, from the first), else by the series' reach.
fn method_for(hf: &HeightField, first: &HeightField, lambda: f64, s: &Settings) -> Method {
    match s.method {
        Method::Auto if s.random && rough_enough(first, lambda) => Method::Geometric,
        Method::Auto => auto_method(hf, lambda),
        m => m,
    }
}

/// One source of a table: a surface at one wavelength (or at all, for the geometric limit,
/// which does not depend on it).
enum Part {
    /// The series at wavelength index `l` for surface `surface`.
    Wave { surface: usize, l: usize },
    /// The geometric limit of `surfaces` (their facets pooled), for the wavelengths listed.
    Geometric {
        surfaces: Vec<usize>,
        ls: Vec<usize>,
    },
}

/// Tabulates `surfaces` (realizations, averaged) with `s`, the Fresnel term factored out.
pub fn tabulate(surfaces: &[HeightField], s: &Settings) -> Table {
    let mut parts = Vec::new();
    // Per wavelength, the surfaces that take the geometric limit; wavelengths with the same set
    // share one pooled part.
    let mut geometric: Vec<(Vec<usize>, Vec<usize>)> = Vec::new();
    for (l, &lambda) in s.wavelengths.iter().enumerate() {
        let mut set = Vec::new();
        for (si, hf) in surfaces.iter().enumerate() {
            match method_for(hf, &surfaces[0], lambda, s) {
                Method::Geometric => set.push(si),
                _ => parts.push(Part::Wave { surface: si, l }),
            }
        }
        if set.is_empty() {
            continue;
        }
        match geometric.iter_mut().find(|(g, _)| *g == set) {
            Some((_, ls)) => ls.push(l),
            None => geometric.push((set, vec![l])),
        }
    }
    parts.extend(
        geometric
            .into_iter()
            .map(|(surfaces, ls)| Part::Geometric { surfaces, ls }),
    );
    // A part averaging `count` of the surfaces carries count / len of their weight.
    let weight = |ls: &[usize], count: usize| {
        let share = count as f64 / surfaces.len() as f64;
        let mut w = [0.0; 3];
        for &l in ls {
            for (c, x) in w.iter_mut().enumerate() {
                *x += s.weights[l][c] * share;
            }
        }
        w
    };
    let geometric = |hfs: &[&'_ HeightField], rgb| {
        let facets = Facets::pooled(hfs);
        Source {
            bytes: facets.bytes(),
            scatter: Box::new(move |wi, out| facets.scatter(wi, &Unit, &mut *out)),
            rgb,
        }
    };
    let build = |i: usize| -> Source<'_> {
        match &parts[i] {
            Part::Geometric { surfaces: set, ls } => {
                let hfs: Vec<&HeightField> = set.iter().map(|&i| &surfaces[i]).collect();
                geometric(&hfs, weight(ls, set.len()))
            }
            Part::Wave { surface, l } => {
                let hf = &surfaces[*surface];
                let lambda = s.wavelengths[*l];
                let k = 2.0 * PI / lambda;
                let half = (2.0 * hf.size / lambda).ceil() as usize + 1;
                let rgb = weight(&[*l], 1);
                if method_for(hf, &surfaces[0], lambda, s) == Method::Quadrature {
                    let step = lambda / hf.size;
                    let fresnel = s.fresnel;
                    return Source {
                        scatter: Box::new(move |wi, out| {
                            quadrature_orders(hf, lambda, step, &fresnel, wi, out)
                        }),
                        rgb,
                        bytes: 0,
                    };
                }
                match Series::new(hf, 2.0 * k, half) {
                    Some(series) => Source {
                        bytes: series.bytes(),
                        scatter: Box::new(move |wi, out| {
                            series.orders(wi, lambda, &Unit, &mut *out)
                        }),
                        rgb,
                    },
                    None => geometric(&[hf], rgb),
                }
            }
        }
    };
    fill(&s.layout, Some(s.fresnel), parts.len(), &build)
}

/// Every propagating order of eq. 5 summed directly (per-point Fresnel), divided by the Fresnel
/// factor at the half vector that the table multiplies back.
fn quadrature_orders(
    hf: &HeightField,
    lambda: f64,
    step: f64,
    fresnel: &Fresnel,
    wi: DVec3,
    out: &mut dyn FnMut(DVec3, f64),
) {
    let reach = (2.0 / step).ceil() as i64;
    for n in -reach..=reach {
        for m in -reach..=reach {
            let ox = -wi.x - step * m as f64;
            let oy = -wi.y - step * n as f64;
            let s2 = ox * ox + oy * oy;
            if s2 >= 1.0 {
                continue;
            }
            let wo = DVec3::new(ox, oy, (1.0 - s2).sqrt());
            let cos_d = ((wi + wo).length() * 0.5).min(1.0);
            let f = fresnel.reflectance(cos_d);
            if f > 0.0 {
                out(
                    wo,
                    quadrature::power(hf, lambda, fresnel, wi, wo).min(1.0) / f,
                );
            }
        }
    }
}

const WAVELENGTH: Type = Type::Number(Range::closed(0.1, 20.0));

/// The registered plugin and its parameters.
pub const ENTRY: Entry<BrdfRef> = Entry {
    name: "kirchhoff",
    doc: "a lighting model computed from a microsurface (Kirchhoff integral), tabulated",
    params: &[
        Param::required(
            "microsurface",
            Type::OneOf(&microsurface::PARAM_TYPES),
            "the height field the model is computed from (µm)",
        ),
        Param::new(
            "conductor",
            Type::Bool,
            Default::Computed("true unless ior is given"),
            "a perfect conductor (η → ∞, |R| = 1), the paper's model",
        ),
        Param::optional(
            "ior",
            Type::OneOf(&[
                Type::Number(Range::left_open(0.0, 1e4)),
                Type::Numbers(2, "{n, k}"),
            ]),
            "relative index of refraction; {n, k} is a complex index (a metal)",
        ),
        Param::choice(
            "fresnel",
            &["unpolarized", "kajiya"],
            "physical unpolarized reflectance or the paper's A1 (real ior only)",
        ),
        Param::new(
            "wavelengths",
            Type::OneOf(&[WAVELENGTH, Type::List(&WAVELENGTH)]),
            Default::Numbers(&[0.65, 0.55, 0.45]),
            "1 to 64 wavelengths in µm: one → grey, three → R, G, B, others through CIE 1931",
        ),
        Param::optional(
            "spectral",
            Type::Integer(Range::closed(4.0, 64.0)),
            "this many wavelengths over 0.38–0.78 µm through CIE 1931 (instead of wavelengths)",
        ),
        super::tabulated::INCIDENT,
        super::tabulated::LOBE,
        Param::choice(
            "symmetry",
            &["auto", "none", "x", "y", "xy"],
            "mirror symmetries stored once: auto takes the microsurface's",
        ),
        Param::choice(
            "method",
            &["auto", "fft", "geometric", "quadrature"],
            "how the integral is computed: series, geometric optics or direct quadrature",
        ),
        Param::new(
            "realizations",
            Type::Integer(Range::closed(1.0, 256.0)),
            Default::Computed(
                "1; for random surfaces 4, or 32 where every wavelength takes the rough limit",
            ),
            "surface realizations averaged (random surfaces: removes speckle)",
        ),
        Param::integer(
            "samples",
            Range::closed(1.0, 8.0),
            2,
            "incident directions per node side averaged",
        ),
        Param::new(
            "diffuse",
            Type::Texture(Range::UNIT),
            Default::Number(0.0),
            "a Lambertian base under the microsurface (dyed fibres, paint)",
        ),
    ],
    example: r#"{ type = "kirchhoff", incident = {6, 16}, lobe = 32, ior = 1.55,
  microsurface = { type = "threads", radius = 5, spacing = 10, size = 40 } }"#,
    source: file!(),
    build,
};

/// Reads the Fresnel parameters.
fn read_fresnel(p: &mut Params) -> Result<Fresnel> {
    let has_ior = p.has("ior");
    let conductor = p.bool_opt("conductor")?.unwrap_or(!has_ior);
    let kajiya = p.choice("fresnel")? == "kajiya";
    if conductor {
        if has_ior {
            return Err(p.error_at(
                "conductor",
                "give either conductor = true or an ior, not both",
            ));
        }
        return Ok(Fresnel::Conductor);
    }
    if !has_ior {
        return Err(p.error_at("ior", "missing (conductor = false needs an ior)"));
    }
    let eta = match p.peek("ior") {
        Some(Value::List(_)) => {
            let v = p.numbers("ior")?.unwrap_or_default();
            Complex64::new(v[0], v[1])
        }
        _ => Complex64::new(p.number("ior")?, 0.0),
    };
    if !(eta.re > 0.0 && eta.im >= 0.0 && eta.re <= 1e4 && eta.im <= 1e4)
        || eta.re == 1.0 && eta.im == 0.0
    {
        return Err(p.error_at(
            "ior",
            &format!(
                "expected n in (0, 1e4], n ≠ 1, and k in [0, 1e4], got {} + {}i",
                eta.re, eta.im
            ),
        ));
    }
    if kajiya {
        if eta.im != 0.0 {
            return Err(p.error_at(
                "fresnel",
                "the paper's A1 is for dielectrics: give a real ior",
            ));
        }
        return Ok(Fresnel::Kajiya(eta.re));
    }
    Ok(Fresnel::Complex(eta))
}

/// Reads the wavelengths and their RGB weights.
fn read_wavelengths(p: &mut Params) -> Result<(Vec<f64>, Vec<[f64; 3]>)> {
    if p.has("spectral") {
        let n = p.integer_opt("spectral")?.unwrap_or(16) as usize;
        if p.has("wavelengths") && p.peek("wavelengths").is_some() {
            return Err(p.error_at("spectral", "give either spectral or wavelengths, not both"));
        }
        let ls = spectrum::spectral_wavelengths(n);
        let w = spectrum::rgb_weights(&ls);
        return Ok((ls, w));
    }
    let single = matches!(p.peek("wavelengths"), Some(Value::Number(_)));
    let ls = match p.take("wavelengths") {
        None => p.numbers_default("wavelengths")?,
        Some(Value::Number(x)) => vec![x],
        Some(Value::List(l)) => l
            .iter()
            .map(|v| match v {
                Value::Number(x) => Ok(*x),
                other => Err(p.invalid("wavelengths", &other.show())),
            })
            .collect::<Result<Vec<f64>>>()?,
        Some(other) => return Err(p.invalid("wavelengths", &other.show())),
    };
    if ls.is_empty() || ls.len() > 64 || ls.iter().any(|l| !(0.1..=20.0).contains(l)) {
        let shown: Vec<String> = ls.iter().map(|x| show_number(*x)).collect();
        let got = match shown.as_slice() {
            [one] if single => one.clone(),
            _ => format!("{{{}}}", shown.join(", ")),
        };
        return Err(p.invalid("wavelengths", &got));
    }
    let w = match ls.len() {
        1 => vec![[1.0; 3]],
        3 => vec![[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]],
        _ => spectrum::rgb_weights(&ls),
    };
    Ok((ls, w))
}

/// Builds a `kirchhoff` BRDF (tabulating, or reading the table from the cache).
pub fn build(p: &mut Params) -> Result<BrdfRef> {
    let fresnel = read_fresnel(p)?;
    let (wavelengths, weights) = read_wavelengths(p)?;
    let layout = read_layout(p, DEFAULT_INCIDENT, DEFAULT_LOBE)?;
    let symmetry = p.choice("symmetry")?;
    let method = match p.choice("method")?.as_str() {
        "fft" => Method::Fft,
        "geometric" => Method::Geometric,
        "quadrature" => Method::Quadrature,
        _ => Method::Auto,
    };
    let samples = p.integer("samples")? as usize;
    let diffuse = p.texture("diffuse")?;
    let lambda_min = wavelengths.iter().copied().fold(f64::INFINITY, f64::min);
    let ms = microsurface::read(p, "microsurface", lambda_min)?;
    let random = ms.surface.is_random();
    let rough = |m: Method| {
        matches!(m, Method::Auto | Method::Geometric)
            && wavelengths.iter().all(|&l| rough_enough(&ms.heights, l))
    };
    let default_real = match random {
        false => 1,
        true if rough(method) => ROUGH_REALIZATIONS,
        true => WAVE_REALIZATIONS,
    };
    let realizations = p
        .integer_opt("realizations")?
        .map_or(default_real, |r| r as u64);
    if method == Method::Fft {
        let k = 2.0 * PI / lambda_min;
        let x = 2.0 * k * ms.heights.max_deviation();
        if x > MAX_SERIES_X {
            return Err(p.error_at(
                "method",
                &format!(
                    "the series needs 2k·max|h − mean| ≤ {MAX_SERIES_X}, this surface has {x:.1} at λ = {lambda_min} µm: use \"geometric\" or \"auto\""
                ),
            ));
        }
    }
    let realizations = if random { realizations } else { 1 };
    let mirrors = match symmetry.as_str() {
        "none" => [false, false],
        "x" => [true, false],
        "y" => [false, true],
        "xy" => [true, true],
        _ => ms.surface.mirrors().unwrap_or_else(|| ms.heights.mirrors()),
    };
    let mut layout = layout;
    layout.samples = samples;
    layout.incident.symmetry = Symmetry {
        mirror_x: mirrors[0],
        mirror_y: mirrors[1],
    };
    let settings = Settings {
        fresnel,
        wavelengths,
        weights,
        layout,
        method,
        random,
    };
    let key = settings.key(&ms.heights, realizations);
    // The session's cache (a bag built without a scene gets a cache of its own).
    let cache: Arc<cache::TableCache> = p
        .lua()
        .map(|l| l.shared.resource::<cache::TableCache>())
        .unwrap_or_default();
    // A watch's first look at a table not cached yet: one realization on half the incident
    // nodes per axis, when the full table would take too long (the full load after it
    // tabulates it; one realization costs about 2/3 of eight, the incident nodes ∝ their count).
    if let Some(lua) = p.lua().filter(|_| realizations > 1 && !cache.has(&key)) {
        if let Some(limit) = lua.coarse_limit() {
            let t0 = std::time::Instant::now();
            let mut coarse = settings.clone();
            let g = settings.layout.incident;
            coarse.layout.incident =
                IncidentGrid::new((g.n_theta / 2).max(2), (g.n_phi / 2).max(4), g.symmetry);
            let one = tabulate(std::slice::from_ref(&ms.heights), &coarse);
            let seconds = t0.elapsed().as_secs_f64();
            if seconds * 3.0 > limit {
                lua.note_coarse(crate::params::lua_fn::CoarseBake {
                    path: p.key_path("microsurface"),
                    resolution: realizations as usize,
                    coarse: 1,
                    seconds,
                    table: true,
                });
                return Ok(Arc::new(
                    TableBrdf::new(Arc::new(one)).with_diffuse(diffuse),
                ));
            }
        }
    }
    let table = cache.get_or_try_build(&key, || -> Result<Table> {
        let mut surfaces = vec![ms.heights.clone()];
        for r in 1..realizations {
            surfaces.push(ms.surface.realization(ms.grid, r)?);
        }
        Ok(tabulate(&surfaces, &settings))
    })?;
    Ok(Arc::new(TableBrdf::new(table).with_diffuse(diffuse)))
}
