//! Triangle meshes: OBJ loading (tobj), per-vertex normals and uvs, ray–triangle intersection.

use super::transform::Transform;
use super::{Hit, Ray};
use crate::math::{Frame, Vec2, Vec3};
use anyhow::{anyhow, Result};
use std::path::Path;

/// An indexed triangle mesh in world space.
#[derive(Clone, Debug, Default)]
pub struct Mesh {
    /// Vertex positions.
    pub positions: Vec<Vec3>,
    /// Per-vertex shading normals (empty when the file has none).
    pub normals: Vec<Vec3>,
    /// Per-vertex uvs (empty when the file has none).
    pub uvs: Vec<Vec2>,
    /// Triangles as vertex indices.
    pub triangles: Vec<[u32; 3]>,
    /// Smooth per-vertex tangents (∂p/∂u directions), computed only for shapes whose material
    /// or frame map needs a frame ([`Mesh::compute_tangents`]); empty otherwise.
    pub tangents: Vec<Vec3>,
}

impl Mesh {
    /// A SHA-256 digest of the mesh's content (positions, normals, uvs, triangles, tangents), so
    /// two meshes with the same data get the same key whatever file or address they came from.
    pub fn content_digest(&self) -> [u8; 32] {
        use sha2::{Digest as _, Sha256};
        let mut h = Sha256::new();
        let mut part = |tag: &[u8], words: &mut dyn Iterator<Item = u32>| {
            let bytes: Vec<u8> = words.flat_map(u32::to_le_bytes).collect();
            h.update(tag);
            h.update((bytes.len() as u64).to_le_bytes());
            h.update(&bytes);
        };
        let v3 = |v: &[Vec3]| {
            v.iter()
                .flat_map(|p| p.to_array())
                .map(f32::to_bits)
                .collect::<Vec<_>>()
        };
        part(b"positions", &mut v3(&self.positions).into_iter());
        part(b"normals", &mut v3(&self.normals).into_iter());
        part(b"tangents", &mut v3(&self.tangents).into_iter());
        part(
            b"uvs",
            &mut self.uvs.iter().flat_map(|p| p.to_array()).map(f32::to_bits),
        );
        part(b"triangles", &mut self.triangles.iter().flatten().copied());
        h.finalize().into()
    }

    /// Loads every object of an OBJ file (triangulated, one index per vertex) and places it.
    pub fn load_obj(path: &Path, to_world: &Transform) -> Result<Mesh> {
        let opts = tobj::LoadOptions {
            triangulate: true,
            single_index: true,
            ..Default::default()
        };
        let (models, _materials) = tobj::load_obj(path, &opts)
            .map_err(|e| anyhow!("{}: cannot load OBJ: {e}", path.display()))?;
        let mut mesh = Mesh::default();
        for m in &models {
            let base = mesh.positions.len() as u32;
            let g = &m.mesh;
            let nv = g.positions.len() / 3;
            let has_n = g.normals.len() == g.positions.len();
            let has_uv = g.texcoords.len() / 2 == nv;
            if (has_n && mesh.normals.len() != mesh.positions.len())
                || (!has_n && !mesh.normals.is_empty())
                || (has_uv && mesh.uvs.len() != mesh.positions.len())
                || (!has_uv && !mesh.uvs.is_empty())
            {
                return Err(anyhow!(
                    "{}: objects disagree on whether they have normals or uvs",
                    path.display()
                ));
            }
            for i in 0..nv {
                let p = Vec3::from_slice(&g.positions[3 * i..3 * i + 3]);
                if !p.is_finite() {
                    return Err(anyhow!(
                        "{}: object {:?}: vertex {} is not finite",
                        path.display(),
                        m.name,
                        i + 1
                    ));
                }
                mesh.positions.push(to_world.point(p));
                if has_n {
                    let n = Vec3::from_slice(&g.normals[3 * i..3 * i + 3]);
                    let n = (to_world.normal * n).normalize_or_zero();
                    mesh.normals.push(n);
                }
                if has_uv {
                    mesh.uvs
                        .push(Vec2::new(g.texcoords[2 * i], g.texcoords[2 * i + 1]));
                }
            }
            for t in g.indices.chunks_exact(3) {
                if t.iter().any(|&i| i as usize >= nv) {
                    return Err(anyhow!(
                        "{}: object {:?}: face index out of range",
                        path.display(),
                        m.name
                    ));
                }
                mesh.triangles.push([base + t[0], base + t[1], base + t[2]]);
            }
        }
        if mesh.triangles.is_empty() {
            return Err(anyhow!("{}: the OBJ file has no faces", path.display()));
        }
        Ok(mesh)
    }

    /// The three corners of triangle `i`.
    #[inline]
    pub fn corners(&self, i: u32) -> [Vec3; 3] {
        let t = self.triangles[i as usize];
        [
            self.positions[t[0] as usize],
            self.positions[t[1] as usize],
            self.positions[t[2] as usize],
        ]
    }

    /// Hit record for triangle `tri` at barycentrics (b1, b2).
    pub fn hit(&self, tri: u32, t: f32, b1: f32, b2: f32, shape: u32) -> Hit {
        let idx = self.triangles[tri as usize].map(|i| i as usize);
        let [p0, p1, p2] = idx.map(|i| self.positions[i]);
        let b0 = 1.0 - b1 - b2;
        let p = b0 * p0 + b1 * p1 + b2 * p2;
        let (e1, e2) = (p1 - p0, p2 - p0);
        let mut ng = e1.cross(e2).normalize_or_zero();
        let mut ns = ng;
        if !self.normals.is_empty() {
            let n =
                b0 * self.normals[idx[0]] + b1 * self.normals[idx[1]] + b2 * self.normals[idx[2]];
            if let Some(n) = n.try_normalize() {
                ns = n;
            }
        }
        if ng == Vec3::ZERO {
            ng = ns;
        }
        if ng == Vec3::ZERO {
            ng = Vec3::Z;
            ns = Vec3::Z;
        }
        if ns.dot(ng) < 0.0 {
            ng = -ng;
        }
        let (uv, dpdu, dpdv) = if self.uvs.is_empty() {
            (Vec2::new(b1, b2), e1, e2)
        } else {
            let [t0, t1, t2] = idx.map(|i| self.uvs[i]);
            let uv = b0 * t0 + b1 * t1 + b2 * t2;
            let (d1, d2) = (t1 - t0, t2 - t0);
            let det = d1.x * d2.y - d1.y * d2.x;
            if det.abs() > 1e-12 {
                let inv = 1.0 / det;
                (
                    uv,
                    (d2.y * e1 - d1.y * e2) * inv,
                    (d1.x * e2 - d2.x * e1) * inv,
                )
            } else {
                // Degenerate uvs: any frame around the normal.
                let f = Frame::from_normal(ng);
                (uv, f.t, f.b)
            }
        };
        let dpdu = if self.tangents.is_empty() {
            dpdu
        } else {
            b0 * self.tangents[idx[0]] + b1 * self.tangents[idx[1]] + b2 * self.tangents[idx[2]]
        };
        Hit {
            t,
            p,
            ng,
            ns,
            uv,
            dpdu,
            dpdv,
            shape,
            uv_pending: None,
        }
    }

    /// Computes smooth per-vertex tangents from the uvs: each face's ∂p/∂u, weighted by the
    /// corner angle at the vertex (as MikkTSpace weights), summed, made orthogonal to the vertex
    /// normal and normalized. Faces with degenerate uvs contribute nothing; a vertex left without
    /// a tangent gets an arbitrary one around its normal. Without uvs, nothing is computed (hits
    /// then use the per-face edge directions).
    pub fn compute_tangents(&mut self) {
        if self.uvs.is_empty() || !self.tangents.is_empty() {
            return;
        }
        let mut acc = vec![Vec3::ZERO; self.positions.len()];
        let mut face_n = vec![Vec3::ZERO; self.positions.len()];
        for tri in &self.triangles {
            let idx = tri.map(|i| i as usize);
            let [p0, p1, p2] = idx.map(|i| self.positions[i]);
            let [t0, t1, t2] = idx.map(|i| self.uvs[i]);
            let (e1, e2) = (p1 - p0, p2 - p0);
            let (d1, d2) = (t1 - t0, t2 - t0);
            let det = d1.x * d2.y - d1.y * d2.x;
            let n = e1.cross(e2);
            let Some(t) = ((d2.y * e1 - d1.y * e2) * det.signum()).try_normalize() else {
                continue;
            };
            if det.abs() <= 1e-20 {
                continue;
            }
            let corners = [(p0, p1, p2), (p1, p2, p0), (p2, p0, p1)];
            for (k, (a, b, c)) in corners.into_iter().enumerate() {
                let angle = (b - a)
                    .normalize_or_zero()
                    .dot((c - a).normalize_or_zero())
                    .clamp(-1.0, 1.0)
                    .acos();
                acc[idx[k]] += t * angle;
                face_n[idx[k]] += n;
            }
        }
        self.tangents = acc
            .into_iter()
            .enumerate()
            .map(|(i, t)| {
                let n = if self.normals.is_empty() {
                    face_n[i].normalize_or_zero()
                } else {
                    self.normals[i]
                };
                Frame::from_tangent_normal(t, n)
                    .map(|f| f.t)
                    .unwrap_or_else(|| {
                        if n == Vec3::ZERO {
                            Vec3::X
                        } else {
                            Frame::from_normal(n).t
                        }
                    })
            })
            .collect();
    }

    /// Writes the mesh as Wavefront OBJ text (positions, normals and uvs when present).
    pub fn to_obj(&self) -> String {
        use std::fmt::Write;
        let mut s = String::new();
        for p in &self.positions {
            let _ = writeln!(s, "v {} {} {}", p.x, p.y, p.z);
        }
        for n in &self.normals {
            let _ = writeln!(s, "vn {} {} {}", n.x, n.y, n.z);
        }
        for t in &self.uvs {
            let _ = writeln!(s, "vt {} {}", t.x, t.y);
        }
        let (hn, ht) = (!self.normals.is_empty(), !self.uvs.is_empty());
        for tri in &self.triangles {
            s.push('f');
            for &i in tri {
                let i = i + 1;
                let _ = match (ht, hn) {
                    (true, true) => write!(s, " {i}/{i}/{i}"),
                    (true, false) => write!(s, " {i}/{i}"),
                    (false, true) => write!(s, " {i}//{i}"),
                    (false, false) => write!(s, " {i}"),
                };
            }
            s.push('\n');
        }
        s
    }

    /// Total surface area.
    pub fn area(&self) -> f32 {
        (0..self.triangles.len() as u32)
            .map(|i| {
                let [a, b, c] = self.corners(i);
                0.5 * (b - a).cross(c - a).length()
            })
            .sum()
    }

    /// A UV sphere of `radius` at `center`, with `rings` × `segments` quads, normals and uvs
    /// following the analytic sphere's parameterization (pole +z).
    pub fn uv_sphere(center: Vec3, radius: f32, rings: u32, segments: u32) -> Mesh {
        let mut m = Mesh::default();
        for i in 0..=rings {
            let v = i as f32 / rings as f32;
            let theta = v * std::f32::consts::PI;
            for j in 0..=segments {
                let u = j as f32 / segments as f32;
                let phi = u * 2.0 * std::f32::consts::PI;
                let n = Vec3::new(
                    theta.sin() * phi.cos(),
                    theta.sin() * phi.sin(),
                    theta.cos(),
                );
                m.positions.push(center + radius * n);
                m.normals.push(n);
                m.uvs.push(Vec2::new(u, v));
            }
        }
        let w = segments + 1;
        for i in 0..rings {
            for j in 0..segments {
                let (a, b, c, d) = (
                    i * w + j,
                    i * w + j + 1,
                    (i + 1) * w + j,
                    (i + 1) * w + j + 1,
                );
                if i != 0 {
                    m.triangles.push([a, d, b]);
                }
                if i != rings - 1 {
                    m.triangles.push([a, c, d]);
                }
            }
        }
        m
    }
}

/// Watertight ray–triangle intersection (Woop, Benthin & Wald 2013): (t, b1, b2) for a hit in
/// (0, tmax), with b1, b2 the barycentric weights of `p1` and `p2`.
///
/// The triangle is moved into a frame where the ray runs along +z from the origin and the edge
/// functions are evaluated in 2D; an edge shared by two triangles gives exactly opposite values in
/// both (the same vertices, the same arithmetic), so a ray through an edge or a vertex hits at
/// least one of them: no cracks between triangles at any scale (Möller–Trumbore leaks there).
/// Edge values that round to zero are recomputed in f64.
#[inline]
pub fn intersect_triangle(ray: &Ray, p0: Vec3, p1: Vec3, p2: Vec3) -> Option<(f32, f32, f32)> {
    let d = ray.d;
    let ad = d.abs();
    // The dominant axis becomes z; x and y are swapped when it points down (keeps the winding).
    let kz = if ad.x > ad.y {
        if ad.x > ad.z {
            0
        } else {
            2
        }
    } else if ad.y > ad.z {
        1
    } else {
        2
    };
    let (mut kx, mut ky) = ((kz + 1) % 3, (kz + 2) % 3);
    if d[kz] < 0.0 {
        std::mem::swap(&mut kx, &mut ky);
    }
    let sz = 1.0 / d[kz];
    let (sx, sy) = (d[kx] * sz, d[ky] * sz);
    let (a, b, c) = (p0 - ray.o, p1 - ray.o, p2 - ray.o);
    let (ax, ay) = (a[kx] - sx * a[kz], a[ky] - sy * a[kz]);
    let (bx, by) = (b[kx] - sx * b[kz], b[ky] - sy * b[kz]);
    let (cx, cy) = (c[kx] - sx * c[kz], c[ky] - sy * c[kz]);
    let mut u = cx * by - cy * bx;
    let mut v = ax * cy - ay * cx;
    let mut w = bx * ay - by * ax;
    if u == 0.0 || v == 0.0 || w == 0.0 {
        let e = |px: f32, py: f32, qx: f32, qy: f32| {
            (px as f64 * qy as f64 - py as f64 * qx as f64) as f32
        };
        u = e(cx, cy, bx, by);
        v = e(ax, ay, cx, cy);
        w = e(bx, by, ax, ay);
    }
    if (u < 0.0 || v < 0.0 || w < 0.0) && (u > 0.0 || v > 0.0 || w > 0.0) {
        return None;
    }
    let det = u + v + w;
    if det == 0.0 || !det.is_finite() {
        return None;
    }
    let t_scaled = (u * a[kz] + v * b[kz] + w * c[kz]) * sz;
    let t = t_scaled / det;
    if !(t > 0.0 && t < ray.tmax) {
        return None;
    }
    let inv = 1.0 / det;
    Some((t, v * inv, w * inv))
}
