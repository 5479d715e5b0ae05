//! Microsurfaces (the paper's §3 and §5): periodic height fields in µm from which Kirchhoff
//! lighting models are computed.
//!
//! Every microsurface is sampled on an `n` × `n` grid over a square periodic patch of side `size`
//! µm; x runs along the surface tangent, y along the binormal, and every surface is exactly
//! periodic on the patch (h(x + size, y) = h(x, y + size) = h(x, y)).
//!
//! A microsurface parameter (read by [`read`]) is one of:
//! - a table `{ type = "flat" | "grating" | "gaussian" | "fractal" | "threads" | "image", … }`
//!   (see each plugin's parameters);
//! - a Lua function `function(x, y) return h end` (x, y and h in µm; see [`lua`]);
//! - a table `{ fn = function(x, y) … end, size = …, resolution = … }` (optionally `type = "lua"`);
//! - a plugin name alone (`"flat"`), for a plugin whose parameters all have defaults.
//!
//! Random surfaces (`gaussian`, `fractal`) report [`Microsurface::is_random`] and give further
//! independent realizations through [`Microsurface::realization`], for lighting models that
//! average over several.
//!
//! Common parameters (any type, including the `fn` table):
//! - `size` (number > 0, µm, default 32, [`DEFAULT_SIZE`]): the side of the periodic patch.
//! - `resolution` (integer in [4, 16384], default: [`default_resolution`] for the shortest
//!   wavelength): samples per side.
//! - `check_spacing` (boolean, default `true`): a grid spacing `size / resolution` coarser than
//!   λ/4 for the shortest wavelength is an error unless this is `false`.

pub mod flat;
pub mod fractal;
pub mod gaussian;
pub mod grating;
pub mod image;
pub mod lua;
pub mod spectral;
pub mod threads;

use crate::params::value::{show_number, Value};
use crate::params::Params;
use crate::params::{Default, Kind, Param, Range, Registry, Type, TYPE_KEY};
use anyhow::{anyhow, Result};
use std::collections::BTreeMap;
use std::sync::Arc;

/// Default side of the periodic patch, in µm.
pub const DEFAULT_SIZE: f64 = 32.0;

/// A periodic height field: `h[j * n + i]` is the height (µm) at
/// (x, y) = (i · size / n, j · size / n); x runs along the surface tangent, y along the binormal.
#[derive(Clone, Debug, PartialEq)]
pub struct HeightField {
    /// Samples per side.
    pub n: usize,
    /// Side of the square patch, in µm.
    pub size: f64,
    /// Heights in µm, row-major (rows along y).
    pub h: Vec<f64>,
}

impl HeightField {
    /// Samples `f(x, y)` (µm → µm) at the grid points.
    pub fn from_fn(n: usize, size: f64, f: impl Fn(f64, f64) -> f64) -> HeightField {
        let d = size / n as f64;
        let mut h = Vec::with_capacity(n * n);
        for j in 0..n {
            for i in 0..n {
                h.push(f(i as f64 * d, j as f64 * d));
            }
        }
        HeightField { n, size, h }
    }

    /// Grid spacing in µm.
    pub fn spacing(&self) -> f64 {
        self.size / self.n as f64
    }

    /// The height at grid point (i, j), wrapping around the patch.
    #[inline]
    pub fn get(&self, i: isize, j: isize) -> f64 {
        let n = self.n as isize;
        self.h[(j.rem_euclid(n) * n + i.rem_euclid(n)) as usize]
    }

    /// Mean height.
    pub fn mean(&self) -> f64 {
        self.h.iter().sum::<f64>() / self.h.len() as f64
    }

    /// Root-mean-square deviation from the mean height.
    pub fn rms(&self) -> f64 {
        let m = self.mean();
        (self.h.iter().map(|x| (x - m) * (x - m)).sum::<f64>() / self.h.len() as f64).sqrt()
    }

    /// Largest |h − mean|.
    pub fn max_deviation(&self) -> f64 {
        let m = self.mean();
        self.h.iter().fold(0.0, |a, x| a.max((x - m).abs()))
    }

    /// Whether the field is mirror-symmetric across x (h(a − x, y) = h(x, y) for some shift a)
    /// and across y, to within 10⁻⁶ of its height range. A shift does not change a lighting
    /// model, so a mirror about any line counts.
    pub fn mirrors(&self) -> [bool; 2] {
        let n = self.n as isize;
        let tol = 1e-6 * self.max_deviation() + 1e-12;
        let mirror = |axis_x: bool| {
            let at = |i: isize, j: isize| {
                if axis_x {
                    self.get(i, j)
                } else {
                    self.get(j, i)
                }
            };
            (0..n).any(|a| {
                // One line first (cheap rejection), then the whole field.
                (0..n).all(|i| (at(i, 0) - at(a - i, 0)).abs() <= tol)
                    && (0..n).all(|j| (0..n).all(|i| (at(i, j) - at(a - i, j)).abs() <= tol))
            })
        };
        [mirror(true), mirror(false)]
    }

    /// Slopes (∂h/∂x, ∂h/∂y) at grid point (i, j) by periodic central differences.
    #[inline]
    pub fn slopes(&self, i: isize, j: isize) -> (f64, f64) {
        let d2 = 2.0 * self.spacing();
        (
            (self.get(i + 1, j) - self.get(i - 1, j)) / d2,
            (self.get(i, j + 1) - self.get(i, j - 1)) / d2,
        )
    }
}

/// The grid a microsurface is sampled on.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Grid {
    /// Samples per side.
    pub n: usize,
    /// Side of the patch, µm.
    pub size: f64,
}

/// A microsurface: a height function over a periodic patch, validated at load and sampled on
/// the grid the lighting model needs.
pub trait Microsurface: Send + Sync {
    /// Samples the surface on `grid` (periodic: h(x + size, y) = h(x, y)).
    fn sample(&self, grid: Grid) -> Result<HeightField>;

    /// Whether the surface is one realization of a random process (then averaging the lighting
    /// model over [`Microsurface::realization`]s is meaningful).
    fn is_random(&self) -> bool {
        false
    }

    /// The mirror symmetries (across x, across y) of the surface's statistics, when the surface
    /// declares them (random surfaces, whose realizations are not exactly symmetric); `None`:
    /// detect them from the sampled heights ([`HeightField::mirrors`]).
    fn mirrors(&self) -> Option<[bool; 2]> {
        None
    }

    /// Realization `index` of a random surface (index 0 is [`Microsurface::sample`]); other
    /// surfaces return the same heights for every index.
    fn realization(&self, grid: Grid, index: u64) -> Result<HeightField> {
        let _ = index;
        self.sample(grid)
    }
}

/// Shared handle to a microsurface.
pub type MicrosurfaceRef = Arc<dyn Microsurface>;

/// Seeds of random surfaces: integers exactly representable in a Lua number.
pub const SEED_RANGE: Range = Range::closed(0.0, 9_007_199_254_740_992.0);

const SIZE: Param = Param::number(
    "size",
    Range::POSITIVE,
    DEFAULT_SIZE,
    "the side of the periodic patch, in µm",
);
const RESOLUTION: Param = Param::new(
    "resolution",
    Type::Integer(Range::closed(4.0, MAX_RESOLUTION as f64)),
    Default::Computed("a spacing of λ/4 for the shortest wavelength"),
    "samples per side of the patch",
);
const CHECK_SPACING: Param = Param::bool(
    "check_spacing",
    true,
    "reject a grid spacing coarser than λ/4 for the shortest wavelength",
);

/// The keys every microsurface table takes.
pub static COMMON: [Param; 3] = [SIZE, RESOLUTION, CHECK_SPACING];

/// What a `microsurface` parameter accepts.
pub static PARAM_TYPES: [Type; 4] = [
    Type::Plugin(Kind::Microsurface),
    Type::Function(&lua::HEIGHT_FN),
    Type::Table(&lua::TABLE),
    Type::Str,
];

/// Every built-in microsurface, by scene name.
pub static MICROSURFACES: Registry<MicrosurfaceRef> = Registry {
    kind: Kind::Microsurface,
    common: &COMMON,
    entries: &[
        flat::ENTRY,
        grating::ENTRY,
        gaussian::ENTRY,
        fractal::ENTRY,
        threads::ENTRY,
        image::ENTRY,
    ],
};

/// The largest `resolution` accepted.
pub const MAX_RESOLUTION: usize = 16384;

/// A microsurface read from a scene and sampled on its grid.
#[derive(Clone)]
pub struct Sampled {
    /// The surface (for resampling or further realizations).
    pub surface: MicrosurfaceRef,
    /// The grid from `size` and `resolution`.
    pub grid: Grid,
    /// The heights on `grid` (realization 0).
    pub heights: HeightField,
    /// The plugin name (`"gaussian"`, `"lua"`, …).
    pub kind: String,
    /// The key path of the microsurface (`materials.thread.microsurface`).
    pub key_path: String,
}

impl std::fmt::Debug for Sampled {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Sampled")
            .field("kind", &self.kind)
            .field("key_path", &self.key_path)
            .field("grid", &self.grid)
            .finish_non_exhaustive()
    }
}

/// `"file: key.path"` for `key` in `p`: the prefix of an error raised later (at sampling time).
pub(crate) fn location(p: &Params, key: &str) -> String {
    format!("{}: {}", p.file(), p.key_path(key))
}

/// `x` with at most 4 significant digits, for messages.
pub(crate) fn num(x: f64) -> String {
    if x == 0.0 || !x.is_finite() {
        return show_number(x);
    }
    let digits = 3 - x.abs().log10().floor() as i32;
    let scale = 10f64.powi(digits.clamp(-300, 300));
    show_number((x * scale).round() / scale)
}

/// Reads the microsurface at `key` of `p` (a table with `type`, a Lua function, or a
/// `{ fn = …, … }` table), its common parameters `size`, `resolution` and `check_spacing`, and
/// samples it; `lambda_min` (µm) is the shortest wavelength the surface will be lit with.
/// Errors name the key path.
pub fn read(p: &mut Params, key: &str, lambda_min: f64) -> Result<Sampled> {
    let path = p.key_path(key);
    if !(lambda_min > 0.0 && lambda_min.is_finite()) {
        return Err(p.error_at(
            key,
            &format!(
                "the shortest wavelength must be > 0 µm, got {}",
                show_number(lambda_min)
            ),
        ));
    }
    let v = p.take(key).ok_or_else(|| p.missing(key))?;
    let (mut bag, bare_fn) = match v {
        Value::Function(f) => {
            let mut m = BTreeMap::new();
            m.insert("fn".to_string(), Value::Function(f));
            (Params::new(p.file(), &path, m).inherit(p), true)
        }
        Value::Str(name) => {
            let mut m = BTreeMap::new();
            m.insert("type".to_string(), Value::Str(name));
            (Params::new(p.file(), &path, m).inherit(p), false)
        }
        Value::Table(t) => (Params::new(p.file(), &path, t).inherit(p), false),
        other => {
            return Err(p.error_at(
                key,
                &format!(
                    "expected a microsurface (a table with a type, or a Lua function), got {}",
                    other.show()
                ),
            ))
        }
    };
    let is_lua =
        bag.peek("fn").is_some() || matches!(bag.peek("type"), Some(Value::Str(s)) if s == "lua");
    bag.add_declarations(&COMMON);
    let size = bag.number("size")?;
    let grid = read_grid(&mut bag, size, lambda_min)?;
    let (surface, kind): (MicrosurfaceRef, String) = if is_lua {
        let fn_path = if bare_fn {
            path.clone()
        } else {
            bag.key_path("fn")
        };
        (lua::from_table(&mut bag, &fn_path)?, "lua".to_string())
    } else {
        bag.add_declarations(&TYPE_KEY);
        let name = bag.string("type")?;
        let entry = MICROSURFACES
            .get(&name)
            .map_err(|e| bag.error_at("type", &e.to_string()))?;
        bag.add_declarations(entry.params);
        ((entry.build)(&mut bag)?, name)
    };
    bag.finish()?;
    let heights = surface.sample(grid)?;
    if let Some(k) = heights.h.iter().position(|h| !h.is_finite()) {
        let (i, j) = (k % grid.n, k / grid.n);
        return Err(anyhow!(
            "{}: {path}: the height at (x, y) = ({}, {}) µm is {}",
            p.file(),
            show_number(i as f64 * heights.spacing()),
            show_number(j as f64 * heights.spacing()),
            show_number(heights.h[k])
        ));
    }
    Ok(Sampled {
        surface,
        grid,
        heights,
        kind,
        key_path: path,
    })
}

/// Reads `resolution` and `check_spacing` for a patch of side `size` and checks the spacing
/// against λ/4.
fn read_grid(p: &mut Params, size: f64, lambda_min: f64) -> Result<Grid> {
    let given = p.has("resolution");
    let default = default_resolution(size, lambda_min);
    if !given && default > MAX_RESOLUTION {
        return Err(p.error_at(
            "size",
            &format!(
                "a patch of {} µm needs {default} samples per side for a spacing of λ/4 = {} µm \
                 (at most {MAX_RESOLUTION}); use a smaller size",
                show_number(size),
                num(lambda_min / 4.0)
            ),
        ));
    }
    let n = p.integer_opt("resolution")?.unwrap_or(default as i64) as usize;
    let check = p.bool("check_spacing")?;
    let spacing = size / n as f64;
    let limit = lambda_min / 4.0;
    if check && spacing > limit * (1.0 + 1e-12) {
        let need = (size / limit).ceil() as usize;
        return Err(p.error_at(
            "resolution",
            &format!(
                "a grid spacing of {} µm (size {} µm / resolution {n}) is coarser than λ/4 = {} µm \
                 for the shortest wavelength {} µm; use resolution ≥ {need} (the default is {default}), \
                 or set check_spacing = false",
                num(spacing),
                show_number(size),
                num(limit),
                num(lambda_min)
            ),
        ));
    }
    Ok(Grid { n, size })
}

/// The default resolution for a patch of side `size` µm and shortest wavelength `lambda` µm:
/// the smallest multiple of 16 samples per side with a spacing of at most λ/4.
pub fn default_resolution(size: f64, lambda: f64) -> usize {
    let n = (4.0 * size / lambda).ceil() as usize;
    n.div_ceil(16).max(1) * 16
}
