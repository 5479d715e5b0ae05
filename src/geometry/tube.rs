//! Swept tubes: a round or elliptical cross-section swept along a curve through given points,
//! built as a triangle mesh with per-vertex shading normals and tangents (traced like any mesh,
//! so the watertight triangle test and the shared ring vertices leave no cracks).
//!
//! - Curve: `Smooth` is the centripetal Catmull–Rom spline through the points (α = ½: no cusps
//!   or self-intersections within a span), evaluated as cubic Hermite spans with `steps` rings
//!   per span; open ends continue the first and last chord. `Polyline` joins straight segments
//!   with mitred joints: the ring at a joint lies in the plane bisecting the two segments, so
//!   each segment of a round tube is an exact clipped cylinder (its normals are the segment's).
//! - Cross-section: semi-axes (a, b) per point; a lies along `up` projected perpendicular to the
//!   curve (where `up` is parallel to the curve, the previous ring's axis is carried on).
//!   Polyline round tubes carry the first segment's axis through each joint by the minimal
//!   rotation, which is what makes the mitres exact.
//! - Parameterization: u = θ/2π around (θ from the a axis towards `tangent × a`), v the
//!   normalized arc length of the ring centres; the seam and the closing ring of a closed curve
//!   repeat vertices bit for bit. The per-vertex tangent is the curve's direction, so hits report
//!   it as `dpdu` (see [`super::Hit::dpdu`]); normals tilt with a varying radius.

use super::mesh::Mesh;
use super::transform::Transform;
use crate::math::{Frame, Vec2, Vec3, PI};

/// How the curve passes through the points.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Curve {
    /// Centripetal Catmull–Rom.
    Smooth,
    /// Straight segments with mitred joints.
    Polyline,
}

/// What to sweep, in the shape's own frame.
#[derive(Clone, Debug)]
pub struct Tube {
    /// The points the curve passes through.
    pub points: Vec<Vec3>,
    /// Semi-axes (a, b) of the cross-section at each point.
    pub radii: Vec<Vec2>,
    /// Smooth or polyline.
    pub curve: Curve,
    /// Whether the curve returns from the last point to the first.
    pub closed: bool,
    /// Reference direction of the cross-section's a axis.
    pub up: Vec3,
    /// Vertices around each ring.
    pub sides: u32,
    /// Rings per span between consecutive points (smooth curves).
    pub steps: u32,
}

/// A bad tube description: the key it is about (`points[3]`, relative to the shape) and why.
#[derive(Debug)]
pub struct SweepError {
    /// The key, relative to the shape's table.
    pub key: String,
    /// The message.
    pub msg: String,
}

fn err(key: impl Into<String>, msg: impl Into<String>) -> SweepError {
    SweepError {
        key: key.into(),
        msg: msg.into(),
    }
}

/// One ring of vertices (in the shape's frame).
struct Ring {
    pos: Vec<Vec3>,
    nrm: Vec<Vec3>,
    tangent: Vec3,
    v: f32,
}

/// The rings and the pairs of rings stitched into bands of triangles.
type Rings = (Vec<Ring>, Vec<(usize, usize)>);

/// A point on the curve: centre, unit tangent, semi-axes and their derivative along the arc.
#[derive(Clone, Copy)]
struct Sample {
    c: Vec3,
    t: Vec3,
    r: Vec2,
    dr: Vec2,
}

impl Tube {
    /// The swept mesh, placed by `to_world`.
    pub fn sweep(&self, to_world: &Transform) -> Result<Mesh, SweepError> {
        self.validate()?;
        let (rings, bands) = match self.curve {
            Curve::Smooth => self.smooth_rings(),
            Curve::Polyline => self.polyline_rings()?,
        };
        let sides = self.sides as usize;
        let mut m = Mesh::default();
        for ring in &rings {
            let tangent = to_world.vector(ring.tangent).normalize_or_zero();
            for j in 0..=sides {
                let k = j % sides;
                m.positions.push(to_world.point(ring.pos[k]));
                m.normals
                    .push((to_world.normal * ring.nrm[k]).normalize_or_zero());
                m.uvs.push(Vec2::new(j as f32 / sides as f32, ring.v));
                m.tangents.push(tangent);
            }
        }
        let w = sides as u32 + 1;
        for (a, b) in bands {
            let (a, b) = (a as u32 * w, b as u32 * w);
            for j in 0..sides as u32 {
                m.triangles.push([a + j, a + j + 1, b + j + 1]);
                m.triangles.push([a + j, b + j + 1, b + j]);
            }
        }
        if m.positions.iter().any(|p| !p.is_finite()) {
            return Err(err(
                "points",
                "the swept tube is not finite (points too far apart or too close for f32)",
            ));
        }
        Ok(m)
    }

    fn validate(&self) -> Result<(), SweepError> {
        let n = self.points.len();
        let least = if self.closed { 3 } else { 2 };
        if n < least {
            return Err(err(
                "points",
                format!("a tube needs at least {least} points, got {n}"),
            ));
        }
        if self.radii.len() != n {
            return Err(err(
                "radii",
                format!(
                    "expected one radius per point ({n}), got {}",
                    self.radii.len()
                ),
            ));
        }
        let pairs = if self.closed { n } else { n - 1 };
        for i in 0..pairs {
            let (p, q) = (self.points[i], self.points[(i + 1) % n]);
            if (q - p).length_squared() <= 1e-12 * p.abs().max(q.abs()).max_element().powi(2) {
                return Err(err(
                    format!("points[{}]", (i + 1) % n + 1),
                    format!(
                        "coincides with points[{}]: consecutive points must differ",
                        i + 1
                    ),
                ));
            }
        }
        if self.up.length_squared() == 0.0 || !self.up.is_finite() {
            return Err(err("up", "expected a non-zero direction"));
        }
        Ok(())
    }

    /// The point before `i` and after `i + 1` for span i (phantoms continue the end chords).
    fn neighbours(&self, i: usize) -> [(Vec3, Vec2); 4] {
        let n = self.points.len() as isize;
        let at = |k: isize| -> (Vec3, Vec2) {
            if self.closed {
                let k = k.rem_euclid(n) as usize;
                (self.points[k], self.radii[k])
            } else if k < 0 {
                (
                    2.0 * self.points[0] - self.points[1],
                    2.0 * self.radii[0] - self.radii[1],
                )
            } else if k >= n {
                let l = n as usize - 1;
                (
                    2.0 * self.points[l] - self.points[l - 1],
                    2.0 * self.radii[l] - self.radii[l - 1],
                )
            } else {
                (self.points[k as usize], self.radii[k as usize])
            }
        };
        let i = i as isize;
        [at(i - 1), at(i), at(i + 1), at(i + 2)]
    }

    /// Samples of the centripetal Catmull–Rom curve: `steps` per span and the end point.
    fn smooth_samples(&self) -> Vec<Sample> {
        let n = self.points.len();
        let spans = if self.closed { n } else { n - 1 };
        let (rmin, rmax) = self.radii.iter().fold(
            (Vec2::splat(f32::INFINITY), Vec2::splat(0.0)),
            |(lo, hi), r| (lo.min(*r), hi.max(*r)),
        );
        let mut out = Vec::new();
        for i in 0..spans {
            let [(p0, r0), (p1, r1), (p2, r2), (p3, r3)] = self.neighbours(i);
            // Knot intervals |ΔP|^½; the span as a cubic Hermite over s ∈ [0, 1].
            let k = |a: Vec3, b: Vec3| (b - a).length().sqrt().max(1e-12);
            let (d01, d12, d23) = (k(p0, p1), k(p1, p2), k(p2, p3));
            let m1 = |a: f32, b: f32, c: f32| {
                ((b - a) / d01 - (c - a) / (d01 + d12) + (c - b) / d12) * d12
            };
            let m2 = |b: f32, c: f32, d: f32| {
                ((c - b) / d12 - (d - b) / (d12 + d23) + (d - c) / d23) * d12
            };
            let v3 = |f: &dyn Fn(usize) -> f32| Vec3::new(f(0), f(1), f(2));
            let t1 = v3(&|a| m1(p0[a], p1[a], p2[a]));
            let t2 = v3(&|a| m2(p1[a], p2[a], p3[a]));
            let rt1 = Vec2::new(m1(r0.x, r1.x, r2.x), m1(r0.y, r1.y, r2.y));
            let rt2 = Vec2::new(m2(r1.x, r2.x, r3.x), m2(r1.y, r2.y, r3.y));
            let last = !self.closed && i == spans - 1;
            let count = self.steps + last as u32;
            for s in 0..count {
                let s = s as f32 / self.steps as f32;
                let (s2, s3) = (s * s, s * s * s);
                let h = [
                    2.0 * s3 - 3.0 * s2 + 1.0,
                    s3 - 2.0 * s2 + s,
                    -2.0 * s3 + 3.0 * s2,
                    s3 - s2,
                ];
                let dh = [
                    6.0 * s2 - 6.0 * s,
                    3.0 * s2 - 4.0 * s + 1.0,
                    -6.0 * s2 + 6.0 * s,
                    3.0 * s2 - 2.0 * s,
                ];
                let c = if s == 0.0 {
                    p1
                } else if s == 1.0 {
                    p2
                } else {
                    h[0] * p1 + h[1] * t1 + h[2] * p2 + h[3] * t2
                };
                let dc = dh[0] * p1 + dh[1] * t1 + dh[2] * p2 + dh[3] * t2;
                let r = (h[0] * r1 + h[1] * rt1 + h[2] * r2 + h[3] * rt2).clamp(rmin, rmax);
                let dr = dh[0] * r1 + dh[1] * rt1 + dh[2] * r2 + dh[3] * rt2;
                let speed = dc.length();
                let t = dc.try_normalize().unwrap_or_else(|| (p2 - p1).normalize());
                out.push(Sample {
                    c,
                    t,
                    r,
                    dr: if speed > 0.0 { dr / speed } else { Vec2::ZERO },
                });
            }
        }
        out
    }

    /// The a axis of each sample: `up` projected perpendicular to the tangent, or the previous
    /// (next, at the start) axis carried over where `up` is (nearly) parallel to the curve.
    fn axes(&self, tangents: &[Vec3]) -> Vec<Vec3> {
        let up = self.up.normalize();
        let proj = |v: Vec3, t: Vec3| {
            let p = v - t * v.dot(t);
            (p.length_squared() > 1e-6 * v.length_squared()).then(|| p.normalize())
        };
        let raw: Vec<Option<Vec3>> = tangents.iter().map(|t| proj(up, *t)).collect();
        let mut out = vec![Vec3::ZERO; tangents.len()];
        let first = raw.iter().position(Option::is_some);
        let start = first.unwrap_or(0);
        out[start] = raw[start].unwrap_or_else(|| Frame::from_normal(tangents[start]).t);
        let carry = |prev: Vec3, t: Vec3| proj(prev, t).unwrap_or_else(|| Frame::from_normal(t).t);
        for i in (0..start).rev() {
            out[i] = carry(out[i + 1], tangents[i]);
        }
        for i in start + 1..tangents.len() {
            out[i] = raw[i].unwrap_or_else(|| carry(out[i - 1], tangents[i]));
        }
        out
    }

    /// The ring offsets and normals of a cross-section in the plane of (n, b).
    fn section(&self, s: &Sample, n: Vec3) -> (Vec<Vec3>, Vec<Vec3>) {
        let b = s.t.cross(n);
        let (mut pos, mut nrm) = (Vec::new(), Vec::new());
        for j in 0..self.sides {
            let th = j as f32 / self.sides as f32 * 2.0 * PI;
            let (sn, cs) = th.sin_cos();
            pos.push(s.r.x * cs * n + s.r.y * sn * b);
            let ns = (cs / s.r.x * n + sn / s.r.y * b).normalize();
            // The radius changing along the curve tilts the normal against the tangent.
            let w = s.dr.x * cs * n + s.dr.y * sn * b;
            nrm.push((ns - w.dot(ns) * s.t).normalize());
        }
        (pos, nrm)
    }

    fn smooth_rings(&self) -> Rings {
        let samples = self.smooth_samples();
        let axes = self.axes(&samples.iter().map(|s| s.t).collect::<Vec<_>>());
        let mut rings = Vec::new();
        let mut len = 0.0;
        for (i, (s, n)) in samples.iter().zip(&axes).enumerate() {
            if i > 0 {
                len += (s.c - samples[i - 1].c).length();
            }
            let (off, nrm) = self.section(s, *n);
            rings.push(Ring {
                pos: off.iter().map(|o| s.c + *o).collect(),
                nrm,
                tangent: s.t,
                v: len,
            });
        }
        if self.closed {
            len += (samples[0].c - samples[samples.len() - 1].c).length();
            let first = &rings[0];
            rings.push(Ring {
                pos: first.pos.clone(),
                nrm: first.nrm.clone(),
                tangent: first.tangent,
                v: len,
            });
        }
        for r in &mut rings {
            r.v /= len;
        }
        let bands = (0..rings.len() - 1).map(|i| (i, i + 1)).collect();
        (rings, bands)
    }

    fn polyline_rings(&self) -> Result<Rings, SweepError> {
        let n = self.points.len();
        let segs = if self.closed { n } else { n - 1 };
        let p = |i: usize| self.points[i % n];
        let dirs: Vec<Vec3> = (0..segs).map(|k| (p(k + 1) - p(k)).normalize()).collect();
        let round = self.radii.iter().all(|r| r.x == r.y);
        // Segment frames: the a axis of each segment.
        let axes = if round {
            let mut a = vec![self.axes(&dirs[..1])[0]];
            for k in 1..segs {
                a.push(rotate_min(a[k - 1], dirs[k - 1], dirs[k]));
            }
            a
        } else {
            self.axes(&dirs)
        };
        let sample = |k: usize, i: usize| {
            let len = (p(k + 1) - p(k)).length();
            Sample {
                c: p(i),
                t: dirs[k],
                r: self.radii[i % n],
                dr: (self.radii[(k + 1) % n] - self.radii[k]) / len,
            }
        };
        // The shared ring at each point: every incident segment's section projected along the
        // segment onto the joint's bisecting plane, averaged (they agree for round tubes).
        let mut joints = Vec::with_capacity(n);
        for i in 0..n {
            let incoming = if i > 0 || self.closed {
                Some((i + segs - 1) % segs)
            } else {
                None
            };
            let outgoing = (i < segs).then_some(i);
            let ks: Vec<usize> = incoming.into_iter().chain(outgoing).collect();
            let plane = ks.iter().map(|&k| dirs[k]).sum::<Vec3>().normalize();
            if ks.len() == 2 && dirs[ks[0]].dot(dirs[ks[1]]) < -0.9 {
                return Err(err(
                    format!("points[{}]", i + 1),
                    "the polyline turns back on itself here (a joint sharper than about 25°)",
                ));
            }
            let mut ring = vec![Vec3::ZERO; self.sides as usize];
            for &k in &ks {
                let (off, _) = self.section(&sample(k, i), axes[k]);
                for (r, o) in ring.iter_mut().zip(off) {
                    let o = o - dirs[k] * (o.dot(plane) / dirs[k].dot(plane));
                    *r += o / ks.len() as f32;
                }
            }
            joints.push(ring.into_iter().map(|o| p(i) + o).collect::<Vec<_>>());
        }
        let mut rings = Vec::new();
        let mut bands = Vec::new();
        let mut v = 0.0;
        for k in 0..segs {
            let len = (p(k + 1) - p(k)).length();
            for (end, i) in [(false, k), (true, k + 1)] {
                let (_, nrm) = self.section(&sample(k, i), axes[k]);
                rings.push(Ring {
                    pos: joints[i % n].clone(),
                    nrm,
                    tangent: dirs[k],
                    v: if end { v + len } else { v },
                });
            }
            bands.push((rings.len() - 2, rings.len() - 1));
            v += len;
        }
        for r in &mut rings {
            r.v /= v;
        }
        Ok((rings, bands))
    }
}

/// `a` turned by the rotation that takes unit `from` to unit `to` about their common normal.
fn rotate_min(a: Vec3, from: Vec3, to: Vec3) -> Vec3 {
    let axis = from.cross(to);
    let s = axis.length();
    let c = from.dot(to);
    if s < 1e-7 {
        return a;
    }
    let k = axis / s;
    // Rodrigues.
    let r = a * c + k.cross(a) * s + k * k.dot(a) * (1.0 - c);
    (r - to * r.dot(to)).normalize()
}
