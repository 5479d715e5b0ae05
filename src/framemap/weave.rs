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
//! - `twist` (degrees in [−60, 60], default 0): angle of the surface fibres to the yarn's axis
//!   (a twisted yarn's fibres run along a helix; positive is a Z twist): the tangent turns by it.
//! - `plies` (integer in [1, 8], default 1): strands twisted together in each yarn. With 2 or
//!   more, each yarn shows that many round strands side by side, inclined at the twist angle,
//!   each bulging like a yarn (by `bulge`): the ridges of a plied yarn, whose highlights break
//!   into the diagonal dashes of real cloth.
//!
//! A yarn's geometry, at across-coordinate x ∈ [−1, 1] (its edges at ±1) and along-coordinate s
//! ∈ [0, 1] in its cell: the normal tilts across it by asin(x · sin bulge), and along it by
//! ±crossing · cos(π s) (rising over the crossing yarn, diving under it) in each half of the cell
//! whose neighbouring cell along the yarn has it on the other side; along a float (the neighbour
//! has it on the same side) it runs flat, so a satin's long floats are smooth. The fibre direction
//! turns by `twist` in the yarn's tangent plane. With P plies the strand coordinate is
//! c = P (x/2 − a tan twist), a the distance along the yarn in yarn widths, so strands are
//! bands of width 1/P of the yarn inclined at the twist angle; across each strand the normal
//! tilts again by asin(y · sin bulge), y = 2 fract(c) − 1.

use super::{FrameMap, FrameMapRef};
use crate::math::{Vec2, Vec3, PI};
use crate::params::Params;
use crate::params::{Entry, Param, Range};
use crate::weave::cloth::{Cloth, Seen, Yarn};
use crate::weave::keys;
use anyhow::Result;
use std::sync::Arc;

/// A weave pattern laid out in cells, with thread shape parameters.
pub struct Weave {
    cloth: Cloth,
    tiles: (f32, f32),
    sin_bulge: f32,
    crossing: f32,
    /// cos and sin of the twist angle.
    twist: (f32, f32),
    plies: u32,
}

/// The registered plugin and its parameters.
pub const ENTRY: Entry<FrameMapRef> = Entry {
    name: "weave",
    doc: "woven threads: a warp/weft pattern or weaving draft (WIF or Lua), threads that bulge and cross over and under",
    params: &[
        keys::PATTERN,
        keys::DRAFT,
        keys::TILES,
        keys::WIDTH,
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
        Param::number(
            "twist",
            Range::closed(-60.0, 60.0),
            0.0,
            "angle in degrees of the surface fibres to the yarn's axis (positive: a Z twist)",
        ),
        Param::integer(
            "plies",
            Range::closed(1.0, 8.0),
            1,
            "strands per yarn: 2 or more show as round ridges inclined at the twist angle",
        ),
    ],
    example: r#"{ type = "weave", draft = { threading = {1, 2, 3, 4}, liftplan = {{1, 2, 3}, {2, 3, 4}, {3, 4, 1}, {4, 1, 2}} }, tiles = 20 }"#,
    source: file!(),
    build,
};

/// Builds a [`Weave`] from its parameters.
pub fn build(p: &mut Params) -> Result<FrameMapRef> {
    let layout = keys::read(p)?;
    let bulge = p.number("bulge")? as f32;
    let crossing = p.number("crossing")? as f32;
    let twist = p.number("twist")? as f32;
    let plies = p.integer("plies")? as u32;
    Ok(Arc::new(
        Weave::new(layout.cloth, layout.tiles, bulge, crossing).twisted(twist, plies),
    ))
}

impl Weave {
    /// A weave of `cloth` with `tiles` repeats per unit of (u, v) and angles in degrees.
    pub fn new(cloth: Cloth, tiles: (f32, f32), bulge_deg: f32, crossing_deg: f32) -> Weave {
        Weave {
            cloth,
            tiles,
            sin_bulge: bulge_deg.to_radians().sin(),
            crossing: crossing_deg.to_radians(),
            twist: (1.0, 0.0),
            plies: 1,
        }
    }

    /// The same weave with yarns of `plies` strands whose fibres turn by `twist_deg` degrees.
    pub fn twisted(self, twist_deg: f32, plies: u32) -> Weave {
        let (s, c) = twist_deg.to_radians().sin_cos();
        Weave {
            twist: (c, s),
            plies: plies.max(1),
            ..self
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

    /// The yarn seen at `uv`.
    pub fn yarn(&self, uv: Vec2) -> Yarn {
        self.cloth.spot(uv.x, uv.y, self.tiles).yarn()
    }

    /// Tangent and normal of a yarn running along `along` (unit, in the tangent plane; `across`
    /// is the in-plane direction across it) at across-coordinate `x` ∈ [−1, 1], along-coordinate
    /// `s` ∈ [0, 1] within its cell and `a` yarn widths along it from the origin; `lie` says
    /// whether it lies on top here (it rises) or underneath (it dips), and whether it does so in
    /// the cells before and after along its length.
    fn thread(&self, along: Vec3, across: Vec3, x: f32, s: f32, a: f32, lie: Lie) -> (Vec3, Vec3) {
        let alpha = (x * self.sin_bulge).clamp(-1.0, 1.0).asin();
        // Flat along a float (the neighbouring cell on this side has the yarn in the same
        // place), bending over (or under) the crossing yarn where it changes sides.
        let bends = if s < 0.5 {
            !lie.same_before
        } else {
            !lie.same_after
        };
        let slope = if bends {
            (PI * s).cos() * self.crossing
        } else {
            0.0
        };
        let beta = if lie.over { slope } else { -slope };
        let (sb, cb) = beta.sin_cos();
        let t = along * cb + Vec3::Z * sb;
        let up = across.cross(t);
        let up = if up.z < 0.0 { -up } else { up };
        let (sa, ca) = alpha.sin_cos();
        let n = across * sa + up * ca;
        let (ct, st) = self.twist;
        if st == 0.0 && self.plies < 2 {
            return (t, n);
        }
        // The yarn's own across direction, in its tangent plane, on the side of `across`.
        let b = n.cross(t);
        let b = if b.dot(across) < 0.0 { -b } else { b };
        let fibre = t * ct + b * st;
        if self.plies < 2 {
            return (fibre, n);
        }
        let e = b * ct - t * st;
        let c = self.plies as f32 * (0.5 * x - a * st / ct);
        let y = 2.0 * (c - c.floor()) - 1.0;
        let (sg, cg) = (y * self.sin_bulge).clamp(-1.0, 1.0).asin().sin_cos();
        (fibre, n * cg + e * sg)
    }
}

/// How a yarn lies in a cell: over or under the crossing yarn, and whether the same holds in the
/// previous and next cells along it (then it runs flat across that cell boundary: a float).
#[derive(Clone, Copy, Debug)]
struct Lie {
    over: bool,
    same_before: bool,
    same_after: bool,
}

impl Weave {
    /// How warp end `i` lies at pick `j` (`over`: on top of the pick here).
    fn warp_lie(&self, i: usize, j: usize, over: bool) -> Lie {
        let d = &self.cloth.drawdown;
        let here = d.up(i, j);
        Lie {
            over,
            same_before: d.up(i, (j + d.picks - 1) % d.picks) == here,
            same_after: d.up(i, (j + 1) % d.picks) == here,
        }
    }

    /// How pick `j` lies at warp end `i` (`over`: on top of the end here).
    fn weft_lie(&self, i: usize, j: usize, over: bool) -> Lie {
        let d = &self.cloth.drawdown;
        let here = d.up(i, j);
        Lie {
            over,
            same_before: d.up((i + d.ends - 1) % d.ends, j) == here,
            same_after: d.up((i + 1) % d.ends, j) == here,
        }
    }
}

impl FrameMap for Weave {
    fn eval(&self, uv: Vec2, _p: Vec3) -> (Vec3, Vec3) {
        let h = self.cloth.spot(uv.x, uv.y, self.tiles);
        let cloth = &self.cloth;
        match h.seen {
            Seen::Warp { over } => {
                let a = uv.y / cloth.warp.yarn_width(h.end, self.tiles.0);
                let lie = self.warp_lie(h.end, h.pick, over);
                self.thread(Vec3::Y, Vec3::X, h.xw, h.sv, a, lie)
            }
            Seen::Weft { over } => {
                let a = uv.x / cloth.weft.yarn_width(h.pick, self.tiles.1);
                let lie = self.weft_lie(h.end, h.pick, over);
                self.thread(Vec3::X, Vec3::Y, h.xf, h.su, a, lie)
            }
            Seen::Gap { warp_cell } => (if warp_cell { Vec3::Y } else { Vec3::X }, Vec3::Z),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn threads_follow_the_pattern_and_frames_stay_valid() {
        let cloth = Cloth::from_rows(&keys::named_pattern("plain").unwrap(), 0.9);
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
    fn twisted_plied_yarns_turn_the_fibres_and_ridge_the_normal() {
        let cloth = Cloth::from_rows(&keys::named_pattern("plain").unwrap(), 1.0);
        let w = Weave::new(cloth, (1.0, 1.0), 40.0, 12.0).twisted(30.0, 2);
        // Cell (0, 0): the warp on top, along v. Mid-cell the yarn is flat along its length, so
        // the fibres make exactly the twist angle with its axis (+y), in the tangent plane.
        let (t, _) = w.eval(Vec2::new(0.25, 0.25), Vec3::ZERO);
        assert!((t.y - 30f32.to_radians().cos()).abs() < 1e-5, "{t}");
        assert!(t.z.abs() < 1e-6 && t.x > 0.0, "{t}");
        // Two plies: strand edges at c = 2 (x/2 − a tan 30°) ∈ ℤ; the normal of the yarn (vertical
        // mid-yarn) tilts by the bulge at a strand's edges and not at its centre.
        let tan = 30f32.to_radians().tan();
        // The yarn is 0.5 wide (width 1, two ends per unit of u), so a = v / 0.5 and on its
        // centre line (x = 0) c = −4 v tan 30°: a strand's centre, c = −0.5, is at this v.
        let v_centre = 0.5 / (4.0 * tan);
        let c = -4.0 * v_centre * tan;
        assert!((c - c.round()).abs() > 0.49, "c = {c}");
        let (_, n) = w.eval(Vec2::new(0.25, v_centre), Vec3::ZERO);
        let tilt = n.z.acos().to_degrees();
        assert!(
            tilt < 13.0,
            "strand centre: tilt {tilt}° (only the crossing's)"
        );
        for k in 0..2000 {
            let uv = Vec2::new((k as f32 * 0.618).fract(), (k as f32 * 0.377).fract());
            let (t, n) = w.eval(uv, Vec3::ZERO);
            assert!((t.length() - 1.0).abs() < 1e-4 && (n.length() - 1.0).abs() < 1e-4);
            assert!(t.dot(n).abs() < 1e-4 && n.z > 0.0, "{uv}: {t} {n}");
        }
        // Somewhere the ridges tilt the normal well beyond the crossing's 12°.
        let most = (0..2000)
            .map(|k| {
                let uv = Vec2::new(0.25 + 0.01 * ((k % 7) as f32 - 3.0), k as f32 / 4000.0);
                w.eval(uv, Vec3::ZERO).1.z.acos().to_degrees()
            })
            .fold(0.0f32, f32::max);
        assert!(most > 35.0, "largest tilt {most}°");
    }

    #[test]
    fn floats_run_flat_and_bend_only_where_the_yarn_changes_sides() {
        // The 5-harness satin: each end is under one pick in five, floating over the other four.
        let rows = keys::named_pattern("satin").unwrap();
        let cloth = Cloth::from_rows(&rows, 0.9);
        let w = Weave::new(cloth, (1.0, 1.0), 35.0, 12.0);
        let cell = 0.2; // five cells per unit each way
        let tilt = |i: usize, v: f32| {
            let (t, _) = w.eval(Vec2::new((i as f32 + 0.5) * cell, v), Vec3::ZERO);
            t.z.asin().to_degrees()
        };
        for i in 0..5 {
            let under = rows.iter().position(|r| r[i] == 0).unwrap();
            for j in 0..5 {
                // Just inside the cell's start and end: flat where the neighbour along the warp
                // has it on the same side, 12° where it changes sides.
                for (v, neighbour) in [(0.01, (j + 4) % 5), (0.99, (j + 1) % 5)] {
                    let at = (j as f32 + v) * cell;
                    let changes = (j == under) != (neighbour == under);
                    let got = tilt(i, at).abs();
                    if changes {
                        assert!((got - 12.0).abs() < 0.1, "end {i} pick {j} at {v}: {got}°");
                    } else {
                        assert!(got < 1e-4, "end {i} pick {j} at {v}: {got}° along a float");
                    }
                }
            }
        }
    }

    #[test]
    fn named_patterns_have_their_structure() {
        let twill = keys::named_pattern("twill").unwrap();
        assert_eq!(
            twill,
            vec![
                vec![1, 1, 0, 0],
                vec![0, 1, 1, 0],
                vec![0, 0, 1, 1],
                vec![1, 0, 0, 1]
            ]
        );
        let satin = keys::named_pattern("satin").unwrap();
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
