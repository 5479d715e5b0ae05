//! `weave`: a woven cloth. A pattern says, cell by cell, whether the warp thread (running along v)
//! or the weft thread (along u) lies on top: a named pattern, a 0/1 matrix or a weaving draft
//! (a WIF file or a Lua table, see [`super::draft`]). Threads are round in cross-section (the
//! normal tilts across them) and rise over and dive under their crossings (the tangent and the
//! normal tilt along them), so both the tangent *and* the normal are mapped (the paper's Fig. 6).
//! Warp end i is column i of the pattern, across u; pick j is row j, across v.
//!
//! Parameters:
//! - `pattern` (string or matrix, default `"plain"`): `"plain"`, `"twill"` (2/2 twill),
//!   `"satin"` (5-harness satin), or a list of rows of 0/1 (1 = warp on top); row j is pick j
//!   (rows follow each other along v), column i is end i (columns follow each other along u).
//! - `draft` (file name or table, instead of `pattern`): a WIF file relative to the scene's
//!   folder, or `{ threading = …, tieup = …, treadling = … }` / `{ threading = …, liftplan = … }`;
//!   its yarn spacing sets the cell sizes and its thickness the yarn widths.
//! - `tiles` (number or {u, v}, default 8): pattern repeats per unit of u; a number lets v follow
//!   so that cells keep their shape (square without a draft's spacing), a pair sets both.
//! - `width` (number in [0.001, 1], default 0.85 or the draft's thickness / spacing): thread
//!   width as a fraction of its cell.
//! - `bulge` (degrees in [0, 89], default 35): normal tilt at a thread's edge (its roundness).
//! - `crossing` (degrees in [0, 60], default 12): tilt of a thread where it dives under.

use super::{FrameMap, FrameMapRef};
use crate::math::{Vec2, Vec3, PI};
use crate::params::value::Value;
use crate::params::Params;
use crate::params::{Default, Entry, Param, Range, Type};
use crate::weave::cloth::{Cloth, DEFAULT_WIDTH};
use anyhow::{anyhow, Result};
use std::sync::Arc;

/// A weave pattern laid out in cells, with thread shape parameters.
pub struct Weave {
    cloth: Cloth,
    tiles: (f32, f32),
    sin_bulge: f32,
    crossing: f32,
}

/// Which yarn is seen at a point of the cloth.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Yarn {
    /// Warp end i (0-based).
    Warp(usize),
    /// Pick j (0-based).
    Weft(usize),
    /// Neither: a gap between the yarns.
    Gap,
}

/// What lies at a point: the cell, the yarn seen and the thread coordinates.
struct Hit {
    end: usize,
    pick: usize,
    /// Which thread is seen and whether it lies over (rises) or under (dips).
    seen: Seen,
    /// Across-coordinates of the warp (across u) and weft (across v), [-1, 1] on the yarn.
    xw: f32,
    xf: f32,
    /// Where in the cell, across u and across v.
    su: f32,
    sv: f32,
}

#[derive(Clone, Copy, PartialEq)]
enum Seen {
    Warp { over: bool },
    Weft { over: bool },
    Gap { warp_cell: bool },
}

/// The named patterns, as rows of 0/1 (1 = warp on top).
pub fn named_pattern(name: &str) -> Option<Vec<Vec<u8>>> {
    match name {
        "plain" => Some(vec![vec![1, 0], vec![0, 1]]),
        "twill" => Some(
            (0..4)
                .map(|r| (0..4).map(|c| u8::from((c + 4 - r) % 4 < 2)).collect())
                .collect(),
        ),
        "satin" => Some(
            (0..5)
                .map(|r| (0..5).map(|c| u8::from(c != (2 * r) % 5)).collect())
                .collect(),
        ),
        _ => None,
    }
}

fn pattern(p: &mut Params) -> Result<Vec<Vec<u8>>> {
    let bad = |p: &Params, msg: &str| p.error_at("pattern", msg);
    match p.take("pattern") {
        None => Ok(named_pattern("plain").unwrap_or_default()),
        Some(Value::Str(s)) => named_pattern(&s).ok_or_else(|| {
            bad(
                p,
                &format!(
                    "unknown pattern {s:?}{}",
                    crate::params::suggest(&s, &["plain", "twill", "satin"])
                ),
            )
        }),
        Some(Value::List(rows)) => {
            let mut out = Vec::new();
            for row in &rows {
                let Value::List(cells) = row else {
                    return Err(bad(p, "expected a list of rows of 0/1"));
                };
                let mut r = Vec::new();
                for c in cells {
                    match c {
                        Value::Number(x) if *x == 0.0 || *x == 1.0 => r.push(*x as u8),
                        other => {
                            return Err(bad(
                                p,
                                &format!("cells must be 0 or 1, got {}", other.show()),
                            ))
                        }
                    }
                }
                out.push(r);
            }
            let cols = out.first().map_or(0, Vec::len);
            if cols == 0 || out.iter().any(|r| r.len() != cols) {
                return Err(bad(p, "rows must be non-empty and of equal length"));
            }
            Ok(out)
        }
        Some(v) => Err(anyhow!(bad(
            p,
            &format!("expected a pattern name or matrix, got {}", v.show())
        ))),
    }
}

const CELL: Type = Type::Integer(Range::closed(0.0, 1.0));
const ROW: Type = Type::List(&CELL);

static DRAFT_TYPES: [Type; 2] = [Type::File, Type::Table(&super::draft::DRAFT)];

/// The registered plugin and its parameters.
pub const ENTRY: Entry<FrameMapRef> = Entry {
    name: "weave",
    doc: "woven threads: a warp/weft pattern or weaving draft (WIF or Lua), threads that bulge and cross over and under",
    params: &[
        Param::new(
            "pattern",
            Type::OneOf(&[Type::Choice(&["plain", "twill", "satin"]), Type::List(&ROW)]),
            Default::Str("plain"),
            "which thread lies on top, cell by cell: a named pattern or rows of 0/1 (1 = warp)",
        ),
        Param::optional(
            "draft",
            Type::OneOf(&DRAFT_TYPES),
            "a weaving draft instead of a pattern: a WIF file or a draft table",
        ),
        Param::new(
            "tiles",
            Type::OneOf(&[Type::Number(Range::POSITIVE), Type::Numbers(2, "{u, v}")]),
            Default::Number(8.0),
            "pattern repeats per unit of u (a number: v follows, keeping the cells' shape) or {u, v}",
        ),
        Param::new(
            "width",
            Type::Number(Range::closed(1e-3, 1.0)),
            Default::Computed("0.85, or the draft's thickness / spacing"),
            "thread width as a fraction of its cell",
        ),
        Param::number(
            "bulge",
            Range::closed(0.0, 89.0),
            35.0,
            "normal tilt in degrees at a thread's edge (its roundness)",
        ),
        Param::number(
            "crossing",
            Range::closed(0.0, 60.0),
            12.0,
            "tilt in degrees of a thread where it dives under",
        ),
    ],
    example: r#"{ type = "weave", draft = { threading = {1, 2, 3, 4}, liftplan = {{1, 2, 3}, {2, 3, 4}, {3, 4, 1}, {4, 1, 2}} }, tiles = 20 }"#,
    source: file!(),
    build,
};

/// Builds a [`Weave`] from its parameters.
pub fn build(p: &mut Params) -> Result<FrameMapRef> {
    let draft = super::draft::read(p)?;
    if draft.is_some() && p.peek("pattern").is_some() {
        return Err(p.error_at("pattern", "give a pattern or a draft, not both"));
    }
    let width = p.number_opt("width")?.map(|w| w as f32);
    let cloth = match draft {
        Some(d) => Cloth::from_draft(&d, width),
        None => Cloth::from_rows(&pattern(p)?, width.unwrap_or(DEFAULT_WIDTH)),
    };
    let tiles = match p.peek("tiles") {
        Some(Value::List(_)) => {
            let t = p.pair("tiles")?;
            (t.x, t.y)
        }
        _ => cloth.tiles(p.number("tiles")? as f32),
    };
    let bulge = p.number("bulge")? as f32;
    let crossing = p.number("crossing")? as f32;
    Ok(Arc::new(Weave::new(cloth, tiles, bulge, crossing)))
}

impl Weave {
    /// A weave of `cloth` with `tiles` repeats per unit of (u, v) and angles in degrees.
    pub fn new(cloth: Cloth, tiles: (f32, f32), bulge_deg: f32, crossing_deg: f32) -> Weave {
        Weave {
            cloth,
            tiles,
            sin_bulge: bulge_deg.to_radians().sin(),
            crossing: crossing_deg.to_radians(),
        }
    }

    /// The cloth's cells and drawdown.
    pub fn cloth(&self) -> &Cloth {
        &self.cloth
    }

    /// Repeats per unit of u and v.
    pub fn tiles(&self) -> (f32, f32) {
        self.tiles
    }

    fn hit(&self, uv: Vec2) -> Hit {
        let c = &self.cloth;
        let (end, pick, su, sv) = c.cell(uv.x, uv.y, self.tiles);
        let warp_on_top = c.drawdown.up(end, pick);
        let xw = (su - 0.5) * 2.0 / c.warp.widths[end];
        let xf = (sv - 0.5) * 2.0 / c.weft.widths[pick];
        let seen = match (warp_on_top, xw.abs() <= 1.0, xf.abs() <= 1.0) {
            (true, true, _) => Seen::Warp { over: true },
            (false, _, true) => Seen::Weft { over: true },
            (true, false, true) => Seen::Weft { over: false },
            (false, true, false) => Seen::Warp { over: false },
            _ => Seen::Gap {
                warp_cell: warp_on_top,
            },
        };
        Hit {
            end,
            pick,
            seen,
            xw,
            xf,
            su,
            sv,
        }
    }

    /// The yarn seen at `uv`.
    pub fn yarn(&self, uv: Vec2) -> Yarn {
        let h = self.hit(uv);
        match h.seen {
            Seen::Warp { .. } => Yarn::Warp(h.end),
            Seen::Weft { .. } => Yarn::Weft(h.pick),
            Seen::Gap { .. } => Yarn::Gap,
        }
    }

    /// Tangent and normal of a thread running along `along` (unit, in the tangent plane; `across`
    /// is the in-plane direction across it) at across-coordinate `x` ∈ [−1, 1] and along-coordinate `s` ∈ [0, 1] within its cell;
    /// `over` says whether it lies on top here (it rises) or underneath (it dips).
    fn thread(&self, along: Vec3, across: Vec3, x: f32, s: f32, over: bool) -> (Vec3, Vec3) {
        let alpha = (x * self.sin_bulge).clamp(-1.0, 1.0).asin();
        let slope = (PI * s).cos() * self.crossing;
        let beta = if over { slope } else { -slope };
        let (sb, cb) = beta.sin_cos();
        let t = along * cb + Vec3::Z * sb;
        let up = across.cross(t);
        let up = if up.z < 0.0 { -up } else { up };
        let (sa, ca) = alpha.sin_cos();
        (t, across * sa + up * ca)
    }
}

impl FrameMap for Weave {
    fn eval(&self, uv: Vec2, _p: Vec3) -> (Vec3, Vec3) {
        let h = self.hit(uv);
        match h.seen {
            Seen::Warp { over } => self.thread(Vec3::Y, Vec3::X, h.xw, h.sv, over),
            Seen::Weft { over } => self.thread(Vec3::X, Vec3::Y, h.xf, h.su, over),
            Seen::Gap { warp_cell } => (if warp_cell { Vec3::Y } else { Vec3::X }, Vec3::Z),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn threads_follow_the_pattern_and_frames_stay_valid() {
        let cloth = Cloth::from_rows(&named_pattern("plain").unwrap(), 0.9);
        let w = Weave::new(cloth, (1.0, 1.0), 35.0, 12.0);
        // Cell (0, 0) has the warp on top: tangent along v (local y) at the thread's middle.
        let (t, n) = w.eval(Vec2::new(0.25, 0.25), Vec3::ZERO);
        assert!(t.y > 0.99 && (n - Vec3::Z).length() < 1e-5, "{t} {n}");
        // Cell (1, 0) has the weft on top: tangent along u.
        let (t, _) = w.eval(Vec2::new(0.75, 0.25), Vec3::ZERO);
        assert!(t.x > 0.99, "{t}");
        // Near a thread's edge the normal tilts across it; along it, the tangent tilts.
        let (_, n) = w.eval(Vec2::new(0.25 + 0.2, 0.25), Vec3::ZERO);
        assert!(n.x > 0.3, "{n}");
        let (t, _) = w.eval(Vec2::new(0.25, 0.05), Vec3::ZERO);
        assert!(t.z > 0.1, "{t}");
        for k in 0..1000 {
            let uv = Vec2::new((k as f32 * 0.618).fract(), (k as f32 * 0.377).fract());
            let (t, n) = w.eval(uv, Vec3::ZERO);
            assert!((t.length() - 1.0).abs() < 1e-4 && (n.length() - 1.0).abs() < 1e-4);
            assert!(t.dot(n).abs() < 1e-4 && n.z > 0.0, "{uv}: {t} {n}");
        }
    }

    #[test]
    fn named_patterns_have_their_structure() {
        let twill = named_pattern("twill").unwrap();
        assert_eq!(
            twill,
            vec![
                vec![1, 1, 0, 0],
                vec![0, 1, 1, 0],
                vec![0, 0, 1, 1],
                vec![1, 0, 0, 1]
            ]
        );
        let satin = named_pattern("satin").unwrap();
        assert!(satin
            .iter()
            .all(|r| r.iter().filter(|&&c| c == 0).count() == 1));
        let cols: Vec<usize> = satin
            .iter()
            .map(|r| r.iter().position(|&c| c == 0).unwrap())
            .collect();
        assert_eq!(cols, vec![0, 2, 4, 1, 3]);
    }
}
