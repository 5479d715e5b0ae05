//! The scene's slidable values, for the live preview's sliders: every number and colour the
//! scene gives whose declaration has a range — a material's roughness, a light's intensity, the
//! camera's fov, a frame map's or a microsurface's parameters (found by walking the returned
//! table along the declared types: plain tables by their schema, plugins by their registry's
//! declarations) — and the scene's own parameters (`lustre.params`) with a `min` or `max`.
//!
//! Only values the scene gives are listed (a left-out key may clash with the keys given, as
//! `alpha` with `alpha_u`). Each slider says how to set it: `--set key.path=value` for a value of
//! the table, `--param name=value` for a scene parameter. A range open on one side gets a soft
//! upper end for the slider (four times the value, at least one above the lower end); the value
//! itself may go beyond it.

use crate::params::decl::{Bound, Range};
use crate::params::{Kind, Param, Type, Value};
use crate::script::scene_params::Declared;
use std::collections::BTreeMap;

/// How a slider's value reaches the scene.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Via {
    /// `--set key.path=value` on the returned table.
    Set,
    /// `--param name=value` for a scene parameter.
    Param,
}

/// One slidable value.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Slider {
    /// The key path (`materials.steel.alpha_u`) or the scene parameter's name.
    pub path: String,
    /// How it is set.
    pub via: Via,
    /// `number`, `integer` or `color` (three components).
    pub kind: String,
    /// The current value (one number, or three for a colour).
    pub value: Vec<f64>,
    /// The slider's lower end.
    pub min: f64,
    /// The slider's upper end.
    pub max: f64,
    /// Whether the lower end itself is excluded.
    pub min_open: bool,
    /// Whether the upper end itself is excluded.
    pub max_open: bool,
    /// Whether the upper end is only the slider's: the declared range has none, or one far
    /// beyond the value (`film.spp` ≤ 16777216), and the slider ends at four times the value.
    pub soft_max: bool,
    /// The declared upper end, if any (a soft slider's number field may go up to it).
    pub limit: Option<f64>,
    /// The declared meaning, and the declared range.
    pub doc: String,
}

impl Slider {
    /// The group it is listed under: the key path without its last key, or `params`.
    pub fn group(&self) -> String {
        match self.via {
            Via::Param => "scene parameters".into(),
            Via::Set => match self.path.rfind('.') {
                Some(i) => self.path[..i].to_string(),
                None => "scene".into(),
            },
        }
    }

    /// Checks `value` against the slider's kind and declared range; the value as Lua text.
    pub fn accept(&self, value: &[f64]) -> Result<String, String> {
        let n = if self.kind == "color" { 3 } else { 1 };
        if value.len() != n {
            return Err(format!(
                "{}: expected {n} number{}, got {}",
                self.path,
                if n == 1 { "" } else { "s" },
                value.len()
            ));
        }
        for &x in value {
            let lo_ok = if self.min_open {
                x > self.min
            } else {
                x >= self.min
            };
            let hi_ok = match self.limit {
                None => true,
                Some(h) if self.max_open => x < h,
                Some(h) => x <= h,
            };
            if !x.is_finite() || !lo_ok || !hi_ok || (self.kind == "integer" && x.fract() != 0.0) {
                return Err(format!("{}: {}; got {}", self.path, self.doc, show(x)));
            }
        }
        Ok(match value {
            [x] => show(*x),
            v => format!(
                "{{{}}}",
                v.iter().map(|x| show(*x)).collect::<Vec<_>>().join(", ")
            ),
        })
    }

    /// The command-line form of `text` for this slider: `--set path=text` or `--param …`.
    pub fn flag(&self, text: &str) -> String {
        match self.via {
            Via::Set => format!("--set {}={text}", self.path),
            Via::Param => format!("--param {}={text}", self.path),
        }
    }
}

fn show(x: f64) -> String {
    crate::params::value::show_number(x)
}

/// The sliders of a scene: its returned table `root` (after overrides) and its declared
/// parameters, sorted by group, then path.
pub fn find(root: &BTreeMap<String, Value>, params: &[Declared]) -> Vec<Slider> {
    let mut out = Vec::new();
    fields(root, &[crate::load::SCENE.params], "", &mut out);
    for d in params {
        let Some(value) = numbers(&d.value) else {
            continue;
        };
        if d.min.is_none() && d.max.is_none() {
            continue;
        }
        let kind = match value.len() {
            1 => "number",
            3 => "color",
            _ => continue,
        };
        let range = Range {
            lo: d.min.map_or(Bound::Unbounded, Bound::Closed),
            hi: d.max.map_or(Bound::Unbounded, Bound::Closed),
        };
        if let Some(s) = slider(&d.name, Via::Param, kind, value, &range, &d.doc) {
            out.push(s);
        }
    }
    out.sort_by(|a, b| {
        (a.via == Via::Param, a.group(), &a.path).cmp(&(b.via == Via::Param, b.group(), &b.path))
    });
    out.dedup_by(|a, b| a.path == b.path && a.via == b.via);
    out
}

/// The numbers of a Lua value's text (`0.3`, `{0.1, 0.2, 0.3}`).
fn numbers(text: &str) -> Option<Vec<f64>> {
    let t = text.trim();
    let inner = t
        .strip_prefix('{')
        .and_then(|t| t.strip_suffix('}'))
        .unwrap_or(t);
    inner
        .split(',')
        .map(|s| s.trim().parse::<f64>().ok())
        .collect()
}

/// The entries of `map` declared in `decls`.
fn fields(map: &BTreeMap<String, Value>, decls: &[&[Param]], path: &str, out: &mut Vec<Slider>) {
    let join = |k: &str| {
        if path.is_empty() {
            k.to_string()
        } else {
            format!("{path}.{k}")
        }
    };
    for (key, v) in map {
        if let Some(p) = decls.iter().find_map(|d| d.iter().find(|p| p.name == key)) {
            walk(v, &p.ty, &join(key), p.doc, out);
        }
    }
}

/// The slidable values of `v`, declared as `ty`, at `path`.
fn walk(v: &Value, ty: &Type, path: &str, doc: &str, out: &mut Vec<Slider>) {
    match (ty, v) {
        (Type::Number(r), Value::Number(x)) => {
            out.extend(slider(path, Via::Set, "number", vec![*x], r, doc))
        }
        (Type::Integer(r), Value::Number(x)) => {
            out.extend(slider(path, Via::Set, "integer", vec![*x], r, doc))
        }
        (Type::Color(r) | Type::Texture(r), Value::Number(x)) => {
            out.extend(slider(path, Via::Set, "number", vec![*x], r, doc))
        }
        (Type::Color(r) | Type::Texture(r), Value::List(l)) if l.len() == 3 => {
            let c: Option<Vec<f64>> = l
                .iter()
                .map(|x| match x {
                    Value::Number(x) => Some(*x),
                    _ => None,
                })
                .collect();
            if let Some(c) = c {
                out.extend(slider(path, Via::Set, "color", c, r, doc));
            }
        }
        (Type::Texture(_), Value::Table(_)) => {
            walk(v, &Type::Plugin(Kind::ColorMap), path, doc, out)
        }
        (Type::Table(s), Value::Table(t)) => fields(t, &[s.params], path, out),
        (Type::Plugin(kind), Value::Table(t)) => {
            let Some(Value::Str(name)) = t.get("type") else {
                return;
            };
            if let Some((common, own)) = plugin(*kind, name) {
                // A shape in `shapes` also takes the keys the loader reads (its frame map).
                let entry: &[Param] = if *kind == Kind::Shape {
                    &crate::load::shapes::ENTRY_KEYS
                } else {
                    &[]
                };
                fields(t, &[own, common, entry], path, out);
            }
        }
        (Type::List(t), Value::List(l)) => {
            for (i, item) in l.iter().enumerate() {
                walk(item, t, &format!("{path}[{}]", i + 1), doc, out);
            }
        }
        (Type::Dict(t), Value::Table(m)) => {
            for (k, item) in m {
                walk(item, t, &format!("{path}.{k}"), doc, out);
            }
        }
        (Type::OneOf(ts), _) => {
            for t in ts.iter() {
                let before = out.len();
                walk(v, t, path, doc, out);
                if out.len() > before {
                    return;
                }
            }
        }
        _ => {}
    }
}

/// The common and own declarations of plugin `name` of `kind`.
fn plugin(kind: Kind, name: &str) -> Option<(&'static [Param], &'static [Param])> {
    macro_rules! look {
        ($r:expr) => {
            $r.entries
                .iter()
                .find(|e| e.name == name)
                .map(|e| ($r.common, e.params))
        };
    }
    match kind {
        Kind::Material => look!(crate::brdf::BRDFS),
        Kind::Shape => look!(crate::load::shapes::SHAPES),
        Kind::Light => look!(crate::load::lights::LIGHTS),
        Kind::Integrator => look!(crate::integrator::INTEGRATORS),
        Kind::FrameMap => look!(crate::framemap::FRAME_MAPS),
        Kind::ColorMap => look!(crate::texture::COLOR_MAPS),
        Kind::Microsurface => look!(crate::microsurface::MICROSURFACES),
    }
}

/// A slider over `r` for `value`, if `r` has at least one end.
fn slider(
    path: &str,
    via: Via,
    kind: &str,
    value: Vec<f64>,
    r: &Range,
    doc: &str,
) -> Option<Slider> {
    let end = |b: Bound| match b {
        Bound::Unbounded => None,
        Bound::Closed(x) => Some((x, false)),
        Bound::Open(x) => Some((x, true)),
    };
    let (lo, hi) = (end(r.lo), end(r.hi));
    if lo.is_none() && hi.is_none() {
        return None;
    }
    let big = value.iter().fold(0.0f64, |m, x| m.max(x.abs()));
    let (min, min_open) = lo.unwrap_or((hi.map_or(0.0, |h| h.0) - (4.0 * big).max(1.0), false));
    let soft = (4.0 * big).max(min + 1.0);
    let (max, max_open, soft_max) = match hi {
        // A declared end a thousand times the value away: the slider would be all one end.
        Some((h, open)) if h - min > 1000.0 * big.max(1.0) && soft < h => (soft, open, true),
        Some((h, open)) => (h, open, false),
        None => (soft, false, true),
    };
    Some(Slider {
        path: path.to_string(),
        via,
        kind: kind.to_string(),
        value,
        min,
        max,
        min_open,
        max_open,
        soft_max,
        limit: hi.map(|h| h.0),
        doc: format!("{doc}; {}", Type::Number(*r).describe()),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn num(x: f64) -> Value {
        Value::Number(x)
    }

    fn table(kv: &[(&str, Value)]) -> Value {
        Value::Table(kv.iter().map(|(k, v)| (k.to_string(), v.clone())).collect())
    }

    #[test]
    fn a_scene_lists_its_ranged_values_by_key_path() {
        let Value::Table(root) = table(&[
            ("camera", table(&[("fov", num(35.0))])),
            (
                "materials",
                table(&[(
                    "steel",
                    table(&[
                        ("type", Value::Str("microfacet".into())),
                        ("alpha_u", num(0.1)),
                        (
                            "reflectance",
                            Value::List(vec![num(0.9), num(0.8), num(0.7)]),
                        ),
                    ]),
                )]),
            ),
        ]) else {
            unreachable!()
        };
        let s = find(&root, &[]);
        let paths: Vec<&str> = s.iter().map(|s| s.path.as_str()).collect();
        assert!(paths.contains(&"camera.fov"), "{paths:?}");
        assert!(paths.contains(&"materials.steel.alpha_u"), "{paths:?}");
        let a = s
            .iter()
            .find(|s| s.path == "materials.steel.alpha_u")
            .unwrap();
        assert_eq!((a.min, a.max, a.value.clone()), (1e-4, 1.0, vec![0.1]));
        assert_eq!(a.group(), "materials.steel");
        assert_eq!(a.accept(&[0.3]).unwrap(), "0.3");
        assert_eq!(a.flag("0.3"), "--set materials.steel.alpha_u=0.3");
        assert!(a.accept(&[2.0]).is_err() && a.accept(&[f64::NAN]).is_err());
        let fov = s.iter().find(|s| s.path == "camera.fov").unwrap();
        assert!(fov.min_open && fov.max_open && fov.accept(&[0.0]).is_err());
    }
}
