//! Bilinear densities on non-uniform 2D grids, sampled exactly: a family of slices (one per
//! incident direction of a table) shares one pair of [`Axis`]es; each slice's density is the
//! bilinear interpolant of its non-negative node values, normalized. [`Slices`] keeps, per slice,
//! the marginal over x-cells and the cumulative integrals of each node column over y, so a sample
//! is two short binary searches and two quadratic inversions, and [`Slices::pdf`] is exactly the
//! density [`Slices::sample`] draws from (for any node values, including the interpolation
//! between the two columns of a cell).

/// Node positions along one axis (strictly increasing), with a lookup table that finds the cell
/// of a coordinate in a step or two.
#[derive(Clone, Debug, PartialEq)]
pub struct Axis {
    nodes: Vec<f32>,
    /// `lut[b]`: the cell holding the start of bin `b` of [`LUT_BINS`] equal bins.
    lut: Vec<u16>,
    inv_bin: f32,
}

const LUT_BINS: usize = 512;

impl Axis {
    /// An axis through `nodes`; `None` unless there are 2 to 65535 finite, strictly increasing
    /// nodes.
    pub fn new(nodes: Vec<f32>) -> Option<Axis> {
        let ok = nodes.len() >= 2
            && nodes.len() < u16::MAX as usize
            && nodes.iter().all(|x| x.is_finite())
            && nodes.windows(2).all(|w| w[0] < w[1]);
        if !ok {
            return None;
        }
        let (lo, hi) = (nodes[0], nodes[nodes.len() - 1]);
        let inv_bin = LUT_BINS as f32 / (hi - lo);
        let mut lut = Vec::with_capacity(LUT_BINS);
        let mut i = 0usize;
        for b in 0..LUT_BINS {
            let x = lo + b as f32 / inv_bin;
            while i + 2 < nodes.len() && nodes[i + 1] <= x {
                i += 1;
            }
            lut.push(i as u16);
        }
        Some(Axis {
            nodes,
            lut,
            inv_bin,
        })
    }

    /// The node positions.
    pub fn nodes(&self) -> &[f32] {
        &self.nodes
    }

    /// Number of nodes.
    pub fn len(&self) -> usize {
        self.nodes.len()
    }

    /// Always false (an axis has at least two nodes).
    pub fn is_empty(&self) -> bool {
        false
    }

    /// The first and last node.
    pub fn range(&self) -> (f32, f32) {
        (self.nodes[0], self.nodes[self.nodes.len() - 1])
    }

    /// Width of cell `i` (between nodes `i` and `i + 1`).
    #[inline]
    pub fn width(&self, i: usize) -> f32 {
        self.nodes[i + 1] - self.nodes[i]
    }

    /// ∫ of node `i`'s tent (1 at the node, linear to 0 at its neighbours).
    pub fn tent(&self, i: usize) -> f32 {
        let left = if i > 0 { self.width(i - 1) } else { 0.0 };
        let right = if i + 1 < self.nodes.len() {
            self.width(i)
        } else {
            0.0
        };
        0.5 * (left + right)
    }

    /// The cell holding `x` and the fraction of the way through it, or `None` outside the axis.
    #[inline]
    pub fn locate(&self, x: f32) -> Option<(usize, f32)> {
        let (lo, hi) = self.range();
        if !(x >= lo && x <= hi) {
            return None;
        }
        let b = (((x - lo) * self.inv_bin) as usize).min(LUT_BINS - 1);
        let mut i = self.lut[b] as usize;
        let last = self.nodes.len() - 2;
        while i < last && self.nodes[i + 1] < x {
            i += 1;
        }
        let t = ((x - self.nodes[i]) / self.width(i)).clamp(0.0, 1.0);
        Some((i, t))
    }
}

/// Per-slice sampling data over shared axes. Node values are read through a closure
/// `value(node)` with `node = iy · nx + ix` within the slice, so the caller may store them in any
/// format; the data built here must come from the same values as later `pdf` and `sample` calls.
#[derive(Clone, Debug)]
pub struct Slices {
    nx: usize,
    ny: usize,
    /// Per slice, per node column ix: the cumulative ∫ over y up to the end of y-cell j
    /// (j = 0 … ny − 2), i.e. `cond[(slice · nx + ix) · (ny − 1) + j]`.
    cond: Vec<f32>,
    /// Per slice, the cumulative mass of x-cells i = 0 … nx − 2.
    marg: Vec<f32>,
}

/// Solves ∫₀ᵗ ((1 − s) a + s b) ds = r for t ∈ [0, 1] (a, b ≥ 0, r ≤ (a + b) / 2).
#[inline]
fn invert_linear(a: f32, b: f32, r: f32) -> f32 {
    // (b − a)/2 t² + a t − r = 0, in the form that is stable when b ≈ a.
    let d = a * a + 2.0 * (b - a) * r;
    let t = if a + b <= 0.0 {
        0.5
    } else {
        2.0 * r / (a + d.max(0.0).sqrt())
    };
    if t.is_finite() {
        t.clamp(0.0, 1.0)
    } else {
        0.5
    }
}

impl Slices {
    /// Builds the data of `count` slices of `x.len()` × `y.len()` nodes from `value(slice, node)`.
    pub fn new(x: &Axis, y: &Axis, count: usize, value: impl Fn(usize, usize) -> f32) -> Slices {
        let (nx, ny) = (x.len(), y.len());
        let mut cond = Vec::with_capacity(count * nx * (ny - 1));
        let mut marg = Vec::with_capacity(count * (nx - 1));
        for s in 0..count {
            let mut col_total = Vec::with_capacity(nx);
            for ix in 0..nx {
                let mut acc = 0.0f64;
                for j in 0..ny - 1 {
                    let a = value(s, j * nx + ix) as f64;
                    let b = value(s, (j + 1) * nx + ix) as f64;
                    acc += 0.5 * (a + b) * y.width(j) as f64;
                    cond.push(acc as f32);
                }
                col_total.push(acc);
            }
            let mut acc = 0.0f64;
            for i in 0..nx - 1 {
                acc += 0.5 * (col_total[i] + col_total[i + 1]) * x.width(i) as f64;
                marg.push(acc as f32);
            }
        }
        Slices { nx, ny, cond, marg }
    }

    /// Bytes held.
    pub fn bytes(&self) -> usize {
        (self.cond.len() + self.marg.len()) * 4
    }

    /// ∫∫ of slice `s`'s interpolant.
    #[inline]
    pub fn total(&self, s: usize) -> f32 {
        self.marg[s * (self.nx - 1) + self.nx - 2]
    }

    #[inline]
    fn col(&self, s: usize, ix: usize) -> &[f32] {
        let k = (s * self.nx + ix) * (self.ny - 1);
        &self.cond[k..k + self.ny - 1]
    }

    /// Density (per unit area of the axes' coordinates) of [`Slices::sample`] at cell
    /// `(ix, tx)`, `(iy, ty)` of slice `s` (as [`Axis::locate`] gives them); 0 for an empty slice.
    #[inline]
    pub fn pdf(
        &self,
        s: usize,
        (ix, tx): (usize, f32),
        (iy, ty): (usize, f32),
        value: impl Fn(usize) -> f32,
    ) -> f32 {
        let total = self.total(s);
        if !(total > 0.0) {
            return 0.0;
        }
        let nx = self.nx;
        let v = |i: usize, j: usize| value(j * nx + i);
        let lo = (1.0 - tx) * v(ix, iy) + tx * v(ix + 1, iy);
        let hi = (1.0 - tx) * v(ix, iy + 1) + tx * v(ix + 1, iy + 1);
        ((1.0 - ty) * lo + ty * hi) / total
    }

    /// Samples slice `s` from a uniform point of [0, 1)²: the coordinates (x, y) and their cells
    /// (for [`Slices::pdf`]); `None` for an empty slice.
    pub fn sample(
        &self,
        s: usize,
        x: &Axis,
        y: &Axis,
        u: (f32, f32),
        value: impl Fn(usize) -> f32,
    ) -> Option<[(usize, f32); 2]> {
        let total = self.total(s);
        if !(total > 0.0) {
            return None;
        }
        let nx = self.nx;
        // The x-cell, by the marginal.
        let marg = &self.marg[s * (nx - 1)..(s + 1) * (nx - 1)];
        let target = u.0 * total;
        let i = marg.partition_point(|&m| m <= target).min(nx - 2);
        let start = if i == 0 { 0.0 } else { marg[i - 1] };
        let (ca, cb) = (self.col(s, i), self.col(s, i + 1));
        let (a, b) = (ca[self.ny - 2], cb[self.ny - 2]);
        // Within the cell the marginal density is linear in t, from a to b.
        let r = ((target - start) / x.width(i)).clamp(0.0, 0.5 * (a + b));
        let tx = invert_linear(a, b, r);
        // The y-cell, by the column interpolated at tx (its cumulative is the same blend).
        let ctot = (1.0 - tx) * a + tx * b;
        let target = u.1 * ctot;
        let j = {
            let (mut lo, mut hi) = (0usize, self.ny - 2);
            while lo < hi {
                let mid = (lo + hi) / 2;
                if (1.0 - tx) * ca[mid] + tx * cb[mid] <= target {
                    lo = mid + 1;
                } else {
                    hi = mid;
                }
            }
            lo
        };
        let start = if j == 0 {
            0.0
        } else {
            (1.0 - tx) * ca[j - 1] + tx * cb[j - 1]
        };
        let v = |i: usize, j: usize| value(j * nx + i);
        let c0 = (1.0 - tx) * v(i, j) + tx * v(i + 1, j);
        let c1 = (1.0 - tx) * v(i, j + 1) + tx * v(i + 1, j + 1);
        let r = ((target - start) / y.width(j)).clamp(0.0, 0.5 * (c0 + c1));
        let ty = invert_linear(c0, c1, r);
        Some([(i, tx), (j, ty)])
    }
}

/// The coordinate at cell `i`, fraction `t` of `axis`.
#[inline]
pub fn at(axis: &Axis, (i, t): (usize, f32)) -> f32 {
    axis.nodes[i] + t * axis.width(i)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn axes() -> (Axis, Axis) {
        let x = Axis::new(vec![-2.0, -0.5, -0.1, 0.0, 0.05, 0.3, 1.0, 2.0]).unwrap();
        let y = Axis::new(vec![-1.0, 0.0, 0.01, 0.5, 1.5]).unwrap();
        (x, y)
    }

    #[test]
    fn locate_finds_every_cell() {
        let (x, _) = axes();
        for i in 0..x.len() - 1 {
            for t in [0.0f32, 0.25, 0.999] {
                let v = x.nodes()[i] + t * x.width(i);
                let (j, tt) = x.locate(v).unwrap();
                assert!(
                    at(&x, (j, tt)) - v < 1e-6 && (j == i || t == 0.0),
                    "{v}: {j} {tt}"
                );
            }
        }
        assert!(x.locate(-2.01).is_none() && x.locate(2.01).is_none());
        assert!(x.locate(f32::NAN).is_none());
        assert_eq!(x.locate(2.0).unwrap().0, x.len() - 2);
        assert!(Axis::new(vec![0.0, 0.0]).is_none());
        let tents: f32 = (0..x.len()).map(|i| x.tent(i)).sum();
        assert!((tents - 4.0).abs() < 1e-6);
    }

    #[test]
    fn samples_follow_the_pdf_and_the_pdf_integrates_to_one() {
        let (x, y) = axes();
        let n = x.len() * y.len();
        let vals: Vec<f32> = (0..2 * n)
            .map(|k| ((k * 7919) % 13) as f32 * if k % 5 == 0 { 0.0 } else { 1.0 })
            .collect();
        let sl = Slices::new(&x, &y, 2, |s, k| vals[s * n + k]);
        for s in 0..2 {
            let value = |k: usize| vals[s * n + k];
            // ∫ pdf = 1 by the midpoint rule on a fine grid.
            let mut integral = 0.0f64;
            let steps = 400;
            for i in 0..x.len() - 1 {
                for j in 0..y.len() - 1 {
                    for a in 0..steps {
                        for b in 0..steps / 20 {
                            let tx = (a as f32 + 0.5) / steps as f32;
                            let ty = (b as f32 + 0.5) / (steps / 20) as f32;
                            integral += sl.pdf(s, (i, tx), (j, ty), value) as f64
                                * (x.width(i) * y.width(j)) as f64
                                / (steps * steps / 20) as f64;
                        }
                    }
                }
            }
            assert!((integral - 1.0).abs() < 1e-3, "slice {s}: {integral}");
            // Histogram of samples over the cells against the pdf's cell masses.
            let cells = (x.len() - 1) * (y.len() - 1);
            let mut hist = vec![0usize; cells];
            let m = 200_000;
            let mut rng = 12345u64;
            let mut next = || {
                rng = rng
                    .wrapping_mul(6364136223846793005)
                    .wrapping_add(1442695040888963407);
                ((rng >> 40) as f32) / (1u64 << 24) as f32
            };
            for _ in 0..m {
                let [(i, tx), (j, ty)] = sl.sample(s, &x, &y, (next(), next()), value).unwrap();
                assert!((0.0..=1.0).contains(&tx) && (0.0..=1.0).contains(&ty));
                assert!(
                    sl.pdf(s, (i, tx), (j, ty), value) > 0.0,
                    "a sample at pdf 0"
                );
                hist[j * (x.len() - 1) + i] += 1;
            }
            for i in 0..x.len() - 1 {
                for j in 0..y.len() - 1 {
                    let mut mass = 0.0f64;
                    for a in 0..50 {
                        for b in 0..50 {
                            let (tx, ty) = ((a as f32 + 0.5) / 50.0, (b as f32 + 0.5) / 50.0);
                            mass += sl.pdf(s, (i, tx), (j, ty), value) as f64
                                * (x.width(i) * y.width(j)) as f64
                                / 2500.0;
                        }
                    }
                    let expected = mass * m as f64;
                    let got = hist[j * (x.len() - 1) + i] as f64;
                    assert!(
                        (got - expected).abs() <= 5.0 * expected.sqrt() + 2.0,
                        "slice {s} cell ({i}, {j}): {got} samples, expected {expected:.1}"
                    );
                }
            }
        }
    }

    #[test]
    fn an_empty_slice_has_no_samples() {
        let (x, y) = axes();
        let sl = Slices::new(&x, &y, 1, |_, _| 0.0);
        assert!(sl.sample(0, &x, &y, (0.3, 0.7), |_| 0.0).is_none());
        assert_eq!(sl.pdf(0, (1, 0.5), (1, 0.5), |_| 0.0), 0.0);
    }
}
