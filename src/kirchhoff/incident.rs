//! The incident directions a table stores a lobe for: a grid of nodes in (θ, φ), uniform in θ
//! from the normal to [`THETA_MAX`] and in φ over the part of the circle the surface's symmetry
//! leaves. A lookup between nodes blends the four around the direction (bilinear in θ and φ).
//!
//! Symmetry: a surface that is mirror-symmetric across the tangent (x → −x) or the binormal
//! (y → −y) — up to a shift, which does not change its lighting model — has a lobe with the same
//! symmetry, so only directions with x ≥ 0 (or y ≥ 0, or both) are stored: a direction outside is
//! folded in, and the lobe coordinates are folded with it ([`Fold`]).

use crate::math::approx;
use glam::{DVec3, Vec3};
use std::f64::consts::{FRAC_PI_2, PI};

/// The largest polar angle of a node (89°): directions beyond use the last band.
pub const THETA_MAX: f64 = 89.0 * PI / 180.0;

/// The mirror symmetries of a lighting model in the surface frame.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub struct Symmetry {
    /// f is unchanged when x → −x in both directions.
    pub mirror_x: bool,
    /// f is unchanged when y → −y in both directions.
    pub mirror_y: bool,
}

impl Symmetry {
    /// No symmetry.
    pub const NONE: Symmetry = Symmetry {
        mirror_x: false,
        mirror_y: false,
    };
    /// Both mirrors (gratings at 0°, threads, Gaussian surfaces).
    pub const BOTH: Symmetry = Symmetry {
        mirror_x: true,
        mirror_y: true,
    };

    /// The fraction of the circle of azimuths that is stored.
    pub fn share(&self) -> f64 {
        match (self.mirror_x, self.mirror_y) {
            (false, false) => 1.0,
            (true, true) => 0.25,
            _ => 0.5,
        }
    }

    /// A short name (`none`, `x`, `y`, `xy`).
    pub fn name(&self) -> &'static str {
        match (self.mirror_x, self.mirror_y) {
            (false, false) => "none",
            (true, false) => "x",
            (false, true) => "y",
            (true, true) => "xy",
        }
    }
}

/// Which axes a direction was mirrored across to bring it into the stored domain.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Fold {
    /// x was negated.
    pub x: bool,
    /// y was negated.
    pub y: bool,
}

impl Fold {
    /// Applies the fold to planar coordinates.
    #[inline]
    pub fn apply(&self, (x, y): (f32, f32)) -> (f32, f32) {
        (if self.x { -x } else { x }, if self.y { -y } else { y })
    }
}

/// The incident nodes of a table.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct IncidentGrid {
    /// Nodes in θ, from 0 to [`THETA_MAX`].
    pub n_theta: usize,
    /// Nodes in φ over the whole circle (a multiple of 4); fewer are stored under symmetry.
    pub n_phi: usize,
    /// The symmetry exploited.
    pub symmetry: Symmetry,
}

impl IncidentGrid {
    /// A grid of `n_theta` (≥ 2) × `n_phi` nodes (rounded up to a multiple of 4, at least 4).
    pub fn new(n_theta: usize, n_phi: usize, symmetry: Symmetry) -> IncidentGrid {
        IncidentGrid {
            n_theta: n_theta.max(2),
            n_phi: n_phi.max(4).div_ceil(4) * 4,
            symmetry,
        }
    }

    fn d_theta(&self) -> f64 {
        THETA_MAX / (self.n_theta - 1) as f64
    }

    fn d_phi(&self) -> f64 {
        2.0 * PI / self.n_phi as f64
    }

    /// Whether φ wraps around (no symmetry) or the stored range has two end nodes.
    fn wraps(&self) -> bool {
        self.symmetry == Symmetry::NONE
    }

    /// The first stored azimuth.
    fn phi0(&self) -> f64 {
        if self.symmetry.mirror_x && !self.symmetry.mirror_y {
            -FRAC_PI_2
        } else {
            0.0
        }
    }

    /// Stored φ nodes per θ band.
    pub fn phi_nodes(&self) -> usize {
        if self.wraps() {
            self.n_phi
        } else {
            (self.n_phi as f64 * self.symmetry.share()).round() as usize + 1
        }
    }

    /// Number of stored slices.
    pub fn count(&self) -> usize {
        self.n_theta * self.phi_nodes()
    }

    /// The direction of node `slice` (θ-band-major).
    pub fn direction(&self, slice: usize) -> DVec3 {
        let (t, p) = (slice / self.phi_nodes(), slice % self.phi_nodes());
        self.at(t as f64, p as f64)
    }

    /// The direction at fractional node coordinates (band `t`, sector `p`); negative `t` goes
    /// through the pole.
    pub fn at(&self, t: f64, p: f64) -> DVec3 {
        let theta = t * self.d_theta();
        let phi = self.phi0() + p * self.d_phi();
        DVec3::new(
            theta.sin() * phi.cos(),
            theta.sin() * phi.sin(),
            theta.cos(),
        )
    }

    /// The fold that brings a direction with planar part (x, y) into the stored domain.
    #[inline]
    fn fold_for(&self, x: f64, y: f64) -> Fold {
        Fold {
            x: self.symmetry.mirror_x && x < 0.0,
            y: self.symmetry.mirror_y && y < 0.0,
        }
    }

    /// Folds `w` into the stored domain.
    #[inline]
    pub fn fold(&self, w: DVec3) -> (DVec3, Fold) {
        let f = self.fold_for(w.x, w.y);
        let w = DVec3::new(
            if f.x { -w.x } else { w.x },
            if f.y { -w.y } else { w.y },
            w.z,
        );
        (w, f)
    }

    /// The fold of `w` and the four stored slices around it with bilinear weights (summing to 1).
    /// For repeated lookups, [`Locator`] keeps the grid's constants.
    pub fn neighbours(&self, w: Vec3) -> (Fold, [(usize, f32); 4]) {
        Locator::new(self).neighbours(w)
    }
}

/// An [`IncidentGrid`]'s constants in f32, for the lookups of a table (no divisions or symmetry
/// tests of the grid's integers per call).
#[derive(Clone, Copy, Debug)]
pub struct Locator {
    mirror_x: bool,
    mirror_y: bool,
    wraps: bool,
    n_theta: usize,
    phi_nodes: usize,
    inv_d_theta: f32,
    inv_d_phi: f32,
    phi0: f32,
}

impl Locator {
    /// The constants of `grid`.
    pub fn new(grid: &IncidentGrid) -> Locator {
        Locator {
            mirror_x: grid.symmetry.mirror_x,
            mirror_y: grid.symmetry.mirror_y,
            wraps: grid.wraps(),
            n_theta: grid.n_theta,
            phi_nodes: grid.phi_nodes(),
            inv_d_theta: (1.0 / grid.d_theta()) as f32,
            inv_d_phi: (1.0 / grid.d_phi()) as f32,
            phi0: grid.phi0() as f32,
        }
    }

    /// The fold of `w` and the four stored slices around it with bilinear weights (summing to 1).
    /// Angles come from a fast atan2 (error below 2 · 10⁻⁵ rad, far below a node spacing).
    #[inline]
    pub fn neighbours(&self, w: Vec3) -> (Fold, [(usize, f32); 4]) {
        let fold = Fold {
            x: self.mirror_x && w.x < 0.0,
            y: self.mirror_y && w.y < 0.0,
        };
        let (x, y) = fold.apply((w.x, w.y));
        let theta = approx::atan2((x * x + y * y).sqrt(), w.z);
        let ft = (theta * self.inv_d_theta).clamp(0.0, (self.n_theta - 1) as f32);
        let t0 = (ft as usize).min(self.n_theta - 2);
        let at = ft - t0 as f32;
        let np = self.phi_nodes;
        let mut phi = approx::atan2(y, x) - self.phi0;
        if self.wraps && phi < 0.0 {
            phi += std::f32::consts::TAU;
        }
        let fp = phi * self.inv_d_phi;
        let (p0, p1, ap) = if self.wraps {
            let p0 = (fp.max(0.0) as usize).min(np - 1);
            (
                p0,
                if p0 + 1 == np { 0 } else { p0 + 1 },
                (fp - p0 as f32).clamp(0.0, 1.0),
            )
        } else {
            let fp = fp.clamp(0.0, (np - 1) as f32);
            let p0 = (fp as usize).min(np - 2);
            (p0, p0 + 1, fp - p0 as f32)
        };
        let (b0, b1) = (t0 * np, (t0 + 1) * np);
        (
            fold,
            [
                (b0 + p0, (1.0 - at) * (1.0 - ap)),
                (b0 + p1, (1.0 - at) * ap),
                (b1 + p0, at * (1.0 - ap)),
                (b1 + p1, at * ap),
            ],
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn nodes_are_their_own_neighbours_and_folds_land_inside() {
        for sym in [
            Symmetry::NONE,
            Symmetry::BOTH,
            Symmetry {
                mirror_x: true,
                mirror_y: false,
            },
            Symmetry {
                mirror_x: false,
                mirror_y: true,
            },
        ] {
            let g = IncidentGrid::new(6, 16, sym);
            assert_eq!(g.phi_nodes() as f64, {
                let s = 16.0 * sym.share();
                if sym == Symmetry::NONE {
                    s
                } else {
                    s + 1.0
                }
            });
            for s in g.phi_nodes()..g.count() {
                let (fold, nb) = g.neighbours(g.direction(s).as_vec3());
                assert_eq!(fold, Fold::default(), "{sym:?} slice {s}");
                let best = nb.iter().max_by(|a, b| a.1.total_cmp(&b.1)).expect("four");
                assert_eq!(best.0, s, "{sym:?}: {nb:?}");
                assert!((best.1 - 1.0).abs() < 1e-3);
            }
            // Any direction folds into the domain, with weights summing to 1.
            for k in 0..200 {
                let phi = k as f64 * 0.0731;
                let th = (k % 17) as f64 * 0.09;
                let w = DVec3::new(th.sin() * phi.cos(), th.sin() * phi.sin(), th.cos());
                let (fw, _) = g.fold(w);
                assert!(!(sym.mirror_x && fw.x < 0.0 || sym.mirror_y && fw.y < 0.0));
                let (_, nb) = g.neighbours(w.as_vec3());
                let sum: f32 = nb.iter().map(|x| x.1).sum();
                assert!((sum - 1.0).abs() < 1e-5 && nb.iter().all(|x| x.0 < g.count()));
            }
        }
    }
}
