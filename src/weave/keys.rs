//! The weave keys: what the `weave` frame map, the `yarn` color map and the `yarns` material read
//! to lay a pattern out in cells — `pattern`, `draft`, `tiles` and `width` — declared once.
//!
//! - `pattern` (string or matrix, default `"plain"`): `"plain"`, `"twill"` (2/2 twill),
//!   `"satin"` (5-harness satin), or a list of rows of 0/1 (1 = warp on top); row j is pick j
//!   (rows follow each other along v), column i is end i (columns follow each other along u).
//! - `draft` (file name or table, instead of `pattern`): a WIF file relative to the scene's
//!   folder, or a draft table ([`super::table`]); its yarn spacing sets the cell sizes and its
//!   thickness the yarn widths.
//! - `tiles` (number or {u, v}, default 8): pattern repeats per unit of u; a number lets v follow
//!   so that cells keep their shape (square without a draft's spacing), a pair sets both.
//! - `width` (number in [0.001, 1], default 0.85 or the draft's thickness / spacing): yarn width
//!   as a fraction of its cell.

use super::cloth::{Cloth, DEFAULT_WIDTH};
use super::draft::Draft;
use crate::params::value::Value;
use crate::params::{Default, Param, Params, Range, Type};
use anyhow::{anyhow, Result};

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
static DRAFT_TYPES: [Type; 2] = [Type::File, Type::Table(&super::table::DRAFT)];

/// `pattern`.
pub const PATTERN: Param = Param::new(
    "pattern",
    Type::OneOf(&[Type::Choice(&["plain", "twill", "satin"]), Type::List(&ROW)]),
    Default::Str("plain"),
    "which thread lies on top, cell by cell: a named pattern or rows of 0/1 (1 = warp)",
);
/// `draft`.
pub const DRAFT: Param = Param::optional(
    "draft",
    Type::OneOf(&DRAFT_TYPES),
    "a weaving draft instead of a pattern: a WIF file or a draft table",
);
/// `tiles`.
pub const TILES: Param = Param::new(
    "tiles",
    Type::OneOf(&[Type::Number(Range::POSITIVE), Type::Numbers(2, "{u, v}")]),
    Default::Number(8.0),
    "pattern repeats per unit of u (a number: v follows, keeping the cells' shape) or {u, v}",
);
/// `width`.
pub const WIDTH: Param = Param::new(
    "width",
    Type::Number(Range::closed(1e-3, 1.0)),
    Default::Computed("0.85, or the draft's thickness / spacing"),
    "thread width as a fraction of its cell",
);

/// The names of the weave keys.
pub const NAMES: [&str; 4] = ["pattern", "draft", "tiles", "width"];

/// A pattern laid out: the cells, repeats per unit of (u, v) and the draft it came from.
pub struct Layout {
    /// The cells.
    pub cloth: Cloth,
    /// Repeats per unit of u and v.
    pub tiles: (f32, f32),
    /// The draft, when one was given (its yarn colours, for instance).
    pub draft: Option<Draft>,
}

/// Reads the weave keys of `p`.
pub fn read(p: &mut Params) -> Result<Layout> {
    let draft = super::table::read(p)?;
    if draft.is_some() && p.peek("pattern").is_some() {
        return Err(p.error_at("pattern", "give a pattern or a draft, not both"));
    }
    let width = p.number_opt("width")?.map(|w| w as f32);
    let cloth = match &draft {
        Some(d) => Cloth::from_draft(d, width),
        None => Cloth::from_rows(&pattern(p)?, width.unwrap_or(DEFAULT_WIDTH)),
    };
    let tiles = match p.peek("tiles") {
        Some(Value::List(_)) => {
            let t = p.pair("tiles")?;
            (t.x, t.y)
        }
        _ => cloth.tiles(p.number("tiles")? as f32),
    };
    Ok(Layout {
        cloth,
        tiles,
        draft,
    })
}
