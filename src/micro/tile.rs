//! A periodic tile of finer geometry: a built [`Scene`] (shapes and materials, no lights) that
//! repeats with period `size` in x and y. Rays are traced through the infinite lattice of
//! copies by walking the cells their path crosses; in each cell only the copies whose bounds
//! reach into it are tested, and only over the stretch of the ray inside that cell, so the
//! first accepted hit is the nearest one.

use crate::geometry::{Hit, Ray};
use crate::math::{Vec2, Vec3};
use crate::scene::Scene;

/// The most cells one ray may cross inside the tile's slab (a ray almost parallel to the
/// surface crosses many); beyond it the ray is given up and counted.
pub const MAX_CELLS: usize = 4096;

/// A tile of geometry repeated over the plane.
pub struct Tile {
    /// The geometry and materials of one period.
    pub scene: Scene,
    /// The period along x and y.
    pub size: Vec2,
    /// The lowest and highest z of the geometry.
    pub z: (f32, f32),
    /// The copies (in periods) whose bounds reach into the base cell [0, sx) × [0, sy).
    copies: Vec<(i32, i32)>,
}

/// Where a periodic ray ended.
pub enum Trace {
    /// It hit a copy: the hit in the base copy's coordinates, and the copy's offset.
    Hit(Hit, Vec3),
    /// It left the slab of the geometry without hitting anything.
    Left,
    /// It crossed more than [`MAX_CELLS`] cells inside the slab.
    GaveUp,
}

impl Tile {
    /// The tile over `scene` with period `size`; an error when it has no bounded geometry.
    pub fn new(scene: Scene, size: Vec2) -> Result<Tile, String> {
        if !(size.x > 0.0 && size.y > 0.0 && size.is_finite()) {
            return Err(format!(
                "the period must be two positive numbers, got {{{}, {}}}",
                size.x, size.y
            ));
        }
        let (mut lo, mut hi) = (Vec3::splat(f32::INFINITY), Vec3::splat(f32::NEG_INFINITY));
        for s in 0..scene.shape_material.len() {
            if let Some((a, b)) = scene.geometry.shape_bounds(s) {
                lo = lo.min(a);
                hi = hi.max(b);
            }
        }
        if !(lo.is_finite() && hi.is_finite()) {
            return Err("the tile has no bounded shapes".into());
        }
        // A small margin so copies that only touch the cell are tested too (no seam leaks).
        let m = 1e-4 * size.max_element();
        let range = |lo: f32, hi: f32, s: f32| -> (i32, i32) {
            // Copy k covers [lo + k s, hi + k s]; it reaches [0, s] when lo + k s < s + m and
            // hi + k s > −m.
            let a = ((-m - hi) / s).floor() as i32;
            let b = ((s + m - lo) / s).ceil() as i32;
            (a, b)
        };
        let (x0, x1) = range(lo.x, hi.x, size.x);
        let (y0, y1) = range(lo.y, hi.y, size.y);
        let mut copies = Vec::new();
        for i in x0..=x1 {
            for j in y0..=y1 {
                let (cx0, cx1) = (lo.x + i as f32 * size.x, hi.x + i as f32 * size.x);
                let (cy0, cy1) = (lo.y + j as f32 * size.y, hi.y + j as f32 * size.y);
                if cx1 > -m && cx0 < size.x + m && cy1 > -m && cy0 < size.y + m {
                    copies.push((i, j));
                }
            }
        }
        if copies.len() > 49 {
            return Err(format!(
                "the tile's shapes reach {} periods around the tile (bounds {:?} to {:?} against a period of {{{}, {}}}): keep them within about one period",
                copies.len(),
                lo.to_array(),
                hi.to_array(),
                size.x,
                size.y
            ));
        }
        Ok(Tile {
            scene,
            size,
            z: (lo.z, hi.z),
            copies,
        })
    }

    /// How many copies a cell tests.
    pub fn copies(&self) -> usize {
        self.copies.len()
    }

    /// `p` moved by whole periods into the base cell (the lattice looks the same from there).
    pub fn wrap(&self, p: Vec3) -> Vec3 {
        Vec3::new(
            p.x - (p.x / self.size.x).floor() * self.size.x,
            p.y - (p.y / self.size.y).floor() * self.size.y,
            p.z,
        )
    }

    /// The nearest hit of the ray from `o` along unit `d` on the lattice of copies.
    pub fn trace(&self, o: Vec3, d: Vec3) -> Trace {
        let (zlo, zhi) = self.z;
        let (t0, t1) = if d.z != 0.0 {
            let (a, b) = ((zlo - o.z) / d.z, (zhi - o.z) / d.z);
            (a.min(b).max(0.0), a.max(b))
        } else if o.z >= zlo && o.z <= zhi {
            (0.0, f32::INFINITY)
        } else {
            return Trace::Left;
        };
        if !(t1 >= t0) {
            return Trace::Left;
        }
        let s = self.size;
        let q = o + d * t0;
        let mut cell = [(q.x / s.x).floor() as i64, (q.y / s.y).floor() as i64];
        // Per axis: the ray's distance to the next cell boundary and between boundaries.
        let mut next = [f32::INFINITY; 2];
        let mut delta = [f32::INFINITY; 2];
        let mut step = [0i64; 2];
        for k in 0..2 {
            let (dk, qk, sk) = (d[k], q[k], s[k]);
            if dk > 0.0 {
                step[k] = 1;
                next[k] = t0 + ((cell[k] + 1) as f32 * sk - qk) / dk;
                delta[k] = sk / dk;
            } else if dk < 0.0 {
                step[k] = -1;
                next[k] = t0 + (cell[k] as f32 * sk - qk) / dk;
                delta[k] = -sk / dk;
            }
        }
        let eps = 1e-4 * s.max_element();
        let mut ta = t0;
        for _ in 0..MAX_CELLS {
            let tb = next[0].min(next[1]).min(t1);
            if let Some(h) = self.hit_in_cell(o, d, cell, (ta - eps).max(0.0), tb + eps) {
                return Trace::Hit(h.0, h.1);
            }
            if tb >= t1 {
                return Trace::Left;
            }
            let k = if next[0] <= next[1] { 0 } else { 1 };
            cell[k] += step[k];
            next[k] += delta[k];
            ta = tb;
        }
        Trace::GaveUp
    }

    /// The nearest hit with t in [ta, tb] among the copies that reach into `cell`.
    fn hit_in_cell(
        &self,
        o: Vec3,
        d: Vec3,
        cell: [i64; 2],
        ta: f32,
        tb: f32,
    ) -> Option<(Hit, Vec3)> {
        let mut best: Option<(Hit, Vec3)> = None;
        let mut tmax = tb - ta;
        for &(a, b) in &self.copies {
            let off = Vec3::new(
                (cell[0] + a as i64) as f32 * self.size.x,
                (cell[1] + b as i64) as f32 * self.size.y,
                0.0,
            );
            let ray = Ray {
                o: o - off + d * ta,
                d,
                tmax,
            };
            if let Some(mut h) = self.scene.geometry.intersect(&ray) {
                tmax = h.t;
                h.t += ta;
                best = Some((h, off));
            }
        }
        best
    }
}
