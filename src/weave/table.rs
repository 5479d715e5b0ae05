//! The `draft` weave key (of the `weave` frame map, the `yarn` color map, the `yarns` material): a WIF file (relative to the scene's folder; a
//! dependency `lustre watch` re-renders on) or a draft written as a Lua table.
//!
//! Parameters of the table (shafts and treadles are 1-based, as in WIF):
//! - `threading` (list, required): per warp end, its shaft, a list of shafts, or 0 (on no shaft).
//! - `tieup` (list of lists): per treadle, the shafts it moves; with `treadling`.
//! - `treadling` (list): per pick, its treadle, a list of treadles, or 0 (none); with `tieup`.
//! - `liftplan` (list of lists): per pick, the shafts moved (instead of `tieup` and `treadling`).
//! - `shed` (`"rising"` | `"sinking"`, default `"rising"`): whether moved shafts rise or sink.
//! - `warp`, `weft` (tables): the yarns, `{ spacing = s, thickness = t }`, each a number or one
//!   number per thread (any unit, the same for both); spacing sets cell sizes, thickness over
//!   spacing the yarn widths.

use super::draft::{Draft, Lift, Number, Place, Yarns};
use super::wif;
use crate::params::value::Value;
use crate::params::{Default, Param, Params, Range, Schema, Type};
use anyhow::Result;

const NUMBER: Type = Type::Integer(Range::NON_NEGATIVE);
const NUMBERS: Type = Type::List(&NUMBER);
const ONE_OR_MORE: Type = Type::OneOf(&[NUMBER, NUMBERS]);
const LENGTHS: Type = Type::OneOf(&[
    Type::Number(Range::POSITIVE),
    Type::List(&Type::Number(Range::POSITIVE)),
]);

/// The `warp` and `weft` tables of a draft.
pub static YARNS: Schema = Schema {
    name: "weave_yarns",
    title: "the `warp` and `weft` tables of a weave draft",
    doc: "yarn spacing and thickness, one number for all threads or one per thread",
    params: &[
        Param::optional(
            "spacing",
            LENGTHS,
            "centre-to-centre distance of the threads (cell sizes); none: equal cells",
        ),
        Param::optional(
            "thickness",
            LENGTHS,
            "yarn width in the spacing's unit (width = thickness / spacing); none: the map's width",
        ),
    ],
    example: "{ spacing = {1, 1, 2}, thickness = 0.8 }",
};

/// The `draft` table of the `weave` frame map.
pub static DRAFT: Schema = Schema {
    name: "weave_draft",
    title: "the `draft` table of the `weave` frame map",
    doc: "a weaving draft: threading with a tie-up and treadling, or with a liftplan",
    params: &[
        Param::required(
            "threading",
            Type::List(&ONE_OR_MORE),
            "per warp end, its shaft, a list of shafts or 0 (on no shaft)",
        ),
        Param::optional(
            "tieup",
            Type::List(&NUMBERS),
            "per treadle, the shafts it moves (with treadling)",
        ),
        Param::optional(
            "treadling",
            Type::List(&ONE_OR_MORE),
            "per pick, its treadle, a list of treadles or 0 (with tieup)",
        ),
        Param::optional(
            "liftplan",
            Type::List(&NUMBERS),
            "per pick, the shafts moved (instead of tieup and treadling)",
        ),
        Param::new(
            "shed",
            Type::Choice(&["rising", "sinking"]),
            Default::Str("rising"),
            "whether the moved shafts rise or sink",
        ),
        Param::optional("warp", Type::Table(&YARNS), "the warp's yarns"),
        Param::optional("weft", Type::Table(&YARNS), "the weft's yarns"),
    ],
    example: "{ threading = {1, 2, 3, 4}, tieup = {{1, 2}, {2, 3}, {3, 4}, {4, 1}}, treadling = {1, 2, 3, 4} }",
};

/// Reads the `draft` key of `p`, if given: a WIF file or a table.
pub fn read(p: &mut Params) -> Result<Option<Draft>> {
    match p.peek("draft") {
        None => {
            p.take("draft");
            Ok(None)
        }
        Some(Value::Str(_)) => {
            let path = p.file_path("draft")?;
            let w = wif::read(&path).map_err(|e| p.error_at("draft", &format!("{e:#}")))?;
            Ok(Some(w.draft))
        }
        Some(Value::Table(_)) => {
            let mut t = p.child("draft")?.expect("the table is there");
            let d = table(&mut t)?;
            t.finish()?;
            Ok(Some(d))
        }
        Some(v) => {
            let got = v.show();
            Err(p.invalid("draft", &got))
        }
    }
}

/// Whole numbers ≥ 0 from a number or a list of them; zeros dropped (they mean none).
fn numbers(t: &Params, key: &str, k: usize, v: &Value, list_only: bool) -> Result<Vec<Number>> {
    let bad = |got: &Value| {
        t.error_at(
            &format!("{key}[{}]", k + 1),
            &format!(
                "expected {}whole numbers ≥ 0, got {}",
                if list_only {
                    "a list of "
                } else {
                    "a whole number or a list of "
                },
                got.show()
            ),
        )
    };
    let one = |x: &Value| match x {
        Value::Number(n) if *n >= 0.0 && n.fract() == 0.0 && *n <= wif::MAX_SHAFTS as f64 => {
            Ok(*n as Number)
        }
        other => Err(bad(other)),
    };
    let all = match v {
        Value::List(items) => items.iter().map(one).collect::<Result<Vec<_>>>()?,
        Value::Table(m) if m.is_empty() => Vec::new(),
        Value::Number(_) if !list_only => vec![one(v)?],
        other => return Err(bad(other)),
    };
    Ok(all.into_iter().filter(|&n| n != 0).collect())
}

/// A list of rows (`threading`, `tieup`, …), if given.
fn rows(t: &mut Params, key: &str, list_only: bool) -> Result<Option<Vec<Vec<Number>>>> {
    match t.take(key) {
        None => Ok(None),
        Some(Value::List(items)) => {
            if items.len() > wif::MAX_THREADS {
                return Err(t.error_at(key, &format!("more than {} entries", wif::MAX_THREADS)));
            }
            let rows = items
                .iter()
                .enumerate()
                .map(|(k, v)| numbers(t, key, k, v, list_only))
                .collect::<Result<Vec<_>>>()?;
            Ok(Some(rows))
        }
        Some(v) => Err(t.invalid(key, &v.show())),
    }
}

/// Per-thread lengths from a number or a list of `n`.
fn lengths(y: &mut Params, key: &str, n: usize) -> Result<Option<Vec<f64>>> {
    let ok = |x: &Value| matches!(x, Value::Number(v) if *v > 0.0 && v.is_finite());
    match y.take(key) {
        None => Ok(None),
        Some(Value::Number(x)) if ok(&Value::Number(x)) => Ok(Some(vec![x; n])),
        Some(Value::List(l)) if l.len() == n && l.iter().all(ok) => Ok(Some(
            l.iter()
                .map(|v| if let Value::Number(x) = v { *x } else { 0.0 })
                .collect(),
        )),
        Some(v) => Err(y.error_at(
            key,
            &format!(
                "expected a number > 0 or a list of {n} (one per thread), got {}",
                v.show()
            ),
        )),
    }
}

fn yarns(t: &mut Params, key: &str, n: usize) -> Result<Yarns> {
    let mut out = Yarns {
        colors: vec![None; n],
        ..Yarns::default()
    };
    if let Some(mut y) = t.child(key)? {
        out.spacing = lengths(&mut y, "spacing", n)?;
        out.thickness = lengths(&mut y, "thickness", n)?;
        y.finish()?;
    }
    Ok(out)
}

/// A draft from its Lua table: shafts and treadles are counted from what it names.
fn table(t: &mut Params) -> Result<Draft> {
    let threading = rows(t, "threading", false)?.ok_or_else(|| t.missing("threading"))?;
    let tieup = rows(t, "tieup", true)?;
    let treadling = rows(t, "treadling", false)?;
    let liftplan = rows(t, "liftplan", true)?;
    let rising = t.choice("shed")? == "rising";
    let max = |r: &[Vec<Number>]| r.iter().flatten().copied().max().unwrap_or(0) as usize;
    let lift = match (tieup, treadling, liftplan) {
        (Some(tu), Some(tr), None) => Lift::Treadles {
            tieup: tu,
            treadling: tr,
        },
        (None, None, Some(lp)) => Lift::Liftplan(lp),
        (None, None, None) => return Err(t.error_at("", "give tieup and treadling, or a liftplan")),
        (_, _, Some(_)) => {
            return Err(t.error_at(
                "liftplan",
                "give a liftplan or tieup and treadling, not both",
            ))
        }
        (None, Some(_), _) => return Err(t.missing("tieup")),
        (Some(_), None, _) => return Err(t.missing("treadling")),
    };
    let (shafts, treadles) = match &lift {
        Lift::Treadles { tieup, .. } => (max(&threading).max(max(tieup)), tieup.len()),
        Lift::Liftplan(lp) => (max(&threading).max(max(lp)), 0),
    };
    let ends = threading.len();
    let picks = match &lift {
        Lift::Treadles { treadling, .. } => treadling.len(),
        Lift::Liftplan(lp) => lp.len(),
    };
    if ends == 0 || picks == 0 {
        return Err(t.error_at("", "the draft has no ends or no picks"));
    }
    if ends * picks > wif::MAX_CELLS {
        return Err(t.error_at(
            "",
            &format!("{ends} × {picks} is more than {} cells", wif::MAX_CELLS),
        ));
    }
    let d = Draft {
        shafts,
        treadles,
        rising,
        threading,
        lift,
        warp: yarns(t, "warp", ends)?,
        weft: yarns(t, "weft", picks)?,
    };
    d.check().map_err(|p| {
        let key = match p.place {
            Place::Threading(i) => format!("threading[{}]", i + 1),
            Place::Tieup(i) => format!("tieup[{}]", i + 1),
            Place::Treadling(i) => format!("treadling[{}]", i + 1),
            Place::Liftplan(i) => format!("liftplan[{}]", i + 1),
        };
        let msg = match p.place {
            Place::Treadling(_) => p.message.replace("the loom has", "the tie-up has"),
            _ => p.message,
        };
        t.error_at(&key, &msg)
    })?;
    Ok(d)
}
