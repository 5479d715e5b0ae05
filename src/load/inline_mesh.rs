//! Inline mesh data for the `mesh` shape: `positions`, `indices` and the optional `normals`,
//! `uvs` and `tangents`, each either a flat list of numbers (`{x1, y1, z1, x2, …}`) or a list
//! of tuples (`{{x1, y1, z1}, …}`); indices are 0-based and come in triples. Errors name the
//! key path of the offending entry (`shapes[2].indices[7]`), so Lua scripts that generate
//! geometry get told where they went wrong: wrong lengths, out-of-range or non-integer indices,
//! NaN or infinite numbers, zero-length normals or tangents, and degenerate triangles.

use crate::geometry::mesh::Mesh;
use crate::geometry::transform::Transform;
use crate::math::{Vec2, Vec3};
use crate::params::value::{show_number, Value};
use crate::params::Params;
use anyhow::Result;

/// The keys that hold inline mesh data.
pub const KEYS: [&str; 5] = ["positions", "indices", "normals", "uvs", "tangents"];

/// Reads `key` as tuples of `n` numbers: a flat list (length a multiple of `n`) or a list of
/// `n`-lists. Each tuple is returned with the key path of where it was written.
fn tuples(p: &mut Params, key: &str, n: usize, what: &str) -> Result<Option<Data>> {
    let Some(v) = p.take(key) else {
        return Ok(None);
    };
    let Value::List(items) = v else {
        return Err(p.error_at(
            key,
            &format!(
                "expected a list of {what} (flat numbers or {n}-tuples), got {}",
                v.show()
            ),
        ));
    };
    let number = |x: &Value, path: String| -> Result<f64> {
        match x {
            Value::Number(x) if x.is_finite() => Ok(*x),
            Value::Number(x) => Err(p.error_at(
                &path,
                &format!("expected a finite number, got {}", show_number(*x)),
            )),
            other => Err(p.error_at(&path, &format!("expected a number, got {}", other.show()))),
        }
    };
    let flat = !matches!(items.first(), Some(Value::List(_)));
    let out = match items.first() {
        Some(Value::List(_)) => items
            .iter()
            .enumerate()
            .map(|(i, it)| {
                let path = format!("{key}[{}]", i + 1);
                match it {
                    Value::List(t) if t.len() == n => t
                        .iter()
                        .enumerate()
                        .map(|(j, x)| number(x, format!("{path}[{}]", j + 1)))
                        .collect(),
                    other => Err(p.error_at(
                        &path,
                        &format!(
                            "expected {n} numbers (every entry a tuple, as the first), got {}",
                            other.show()
                        ),
                    )),
                }
            })
            .collect::<Result<Vec<_>>>()?,
        _ => {
            if items.len() % n != 0 {
                return Err(p.error_at(
                    key,
                    &format!(
                        "a flat list of {what} needs a multiple of {n} numbers, got {}",
                        items.len()
                    ),
                ));
            }
            let flat = items
                .iter()
                .enumerate()
                .map(|(i, x)| number(x, format!("{key}[{}]", i + 1)))
                .collect::<Result<Vec<_>>>()?;
            flat.chunks_exact(n).map(<[f64]>::to_vec).collect()
        }
    };
    Ok(Some(Data {
        key: key.to_string(),
        n,
        flat,
        items: out,
    }))
}

/// Tuples read from one key, with how they were written (for key paths in messages).
struct Data {
    key: String,
    n: usize,
    flat: bool,
    items: Vec<Vec<f64>>,
}

impl Data {
    /// Where tuple `i` was written: `key[i]` (1-based), or `key[a..b]` in a flat list.
    fn at(&self, i: usize) -> String {
        if self.flat {
            format!("{}[{}..{}]", self.key, i * self.n + 1, i * self.n + self.n)
        } else {
            format!("{}[{}]", self.key, i + 1)
        }
    }

    /// Where number `k` of tuple `i` was written.
    fn at_number(&self, i: usize, k: usize) -> String {
        if self.flat {
            format!("{}[{}]", self.key, i * self.n + k + 1)
        } else {
            format!("{}[{}][{}]", self.key, i + 1, k + 1)
        }
    }
}

/// Reads the inline data of a `mesh` shape and places it by `to_world`.
pub fn read(p: &mut Params, to_world: &Transform) -> Result<Mesh> {
    let positions =
        tuples(p, "positions", 3, "positions")?.ok_or_else(|| p.missing("positions"))?;
    let indices = tuples(p, "indices", 3, "vertex indices")?.ok_or_else(|| p.missing("indices"))?;
    let normals = tuples(p, "normals", 3, "normals")?;
    let uvs = tuples(p, "uvs", 2, "uvs")?;
    let tangents = tuples(p, "tangents", 3, "tangents")?;
    let nv = positions.items.len();
    if nv == 0 {
        return Err(p.error_at("positions", "expected at least 3 positions, got none"));
    }
    if indices.items.is_empty() {
        return Err(p.error_at("indices", "expected at least one triangle, got none"));
    }
    for (key, data) in [
        ("normals", &normals),
        ("uvs", &uvs),
        ("tangents", &tangents),
    ] {
        if let Some(d) = data {
            if d.items.len() != nv {
                return Err(p.error_at(
                    key,
                    &format!(
                        "expected one entry per position ({nv}), got {}",
                        d.items.len()
                    ),
                ));
            }
        }
    }
    let v3 = |t: &[f64]| Vec3::new(t[0] as f32, t[1] as f32, t[2] as f32);
    let mut mesh = Mesh::default();
    for (i, t) in positions.items.iter().enumerate() {
        let q = to_world.point(v3(t));
        if !q.is_finite() {
            return Err(p.error_at(
                &positions.at(i),
                "is too large for f32 once placed by to_world",
            ));
        }
        mesh.positions.push(q);
    }
    for (key, data, out) in [
        ("normals", &normals, &mut mesh.normals),
        ("tangents", &tangents, &mut mesh.tangents),
    ] {
        let Some(data) = data else { continue };
        for (i, t) in data.items.iter().enumerate() {
            let local = v3(t);
            let w = if key == "normals" {
                to_world.normal * local
            } else {
                to_world.vector(local)
            };
            match w.try_normalize() {
                Some(w) if local != Vec3::ZERO => out.push(w),
                _ => {
                    return Err(p.error_at(
                        &data.at(i),
                        "is zero (or too small to normalize); expected a direction",
                    ))
                }
            }
        }
    }
    mesh.uvs = uvs
        .iter()
        .flat_map(|d| &d.items)
        .map(|t| Vec2::new(t[0] as f32, t[1] as f32))
        .collect();
    for (i, t) in indices.items.iter().enumerate() {
        let mut tri = [0u32; 3];
        for (k, &x) in t.iter().enumerate() {
            if x != x.trunc() || x < 0.0 || x >= nv as f64 {
                return Err(p.error_at(
                    &indices.at_number(i, k),
                    &format!(
                        "index {} is not a vertex: indices are 0-based integers below the number of positions ({nv})",
                        show_number(x)
                    ),
                ));
            }
            tri[k] = x as u32;
        }
        let [a, b, c] = tri.map(|k| positions.items[k as usize].clone());
        let (e1, e2) = (
            [b[0] - a[0], b[1] - a[1], b[2] - a[2]],
            [c[0] - a[0], c[1] - a[1], c[2] - a[2]],
        );
        let cross = [
            e1[1] * e2[2] - e1[2] * e2[1],
            e1[2] * e2[0] - e1[0] * e2[2],
            e1[0] * e2[1] - e1[1] * e2[0],
        ];
        if cross.iter().all(|x| *x == 0.0) {
            return Err(p.error_at(
                &indices.at(i),
                &format!(
                    "triangle {{{}, {}, {}}} is degenerate (its corners coincide or are collinear)",
                    tri[0], tri[1], tri[2]
                ),
            ));
        }
        mesh.triangles.push(tri);
    }
    Ok(mesh)
}
