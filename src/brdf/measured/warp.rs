//! Piecewise-bilinear functions on a uniform grid over the unit square, in families indexed by
//! extra parameters (the incident angles of a measured material), interpolated linearly between
//! the parameters' nodes:
//! - [`Table`]: plain evaluation (the NDF, the projected area, the colour values);
//! - [`Warp`]: a density, each slice normalized, with an exact, invertible sample warp: the
//!   marginal over y is sampled first, then x conditioned on y, each by inverting the cumulative
//!   integral of the bilinear interpolant (piecewise quadratic). Between parameter nodes the
//!   density is the weighted mixture of the neighbouring slices, and so are its cumulative
//!   integrals, so sampling, inversion and the density agree exactly for in-between parameters.
//!
//! Grids: `nx` columns (x, contiguous in memory) by `ny` rows; node (i, j) sits at
//! (i / (nx − 1), j / (ny − 1)). Slices are stored outermost parameter first, like the arrays of
//! an RGL file (`[φi][θi][row][column]`).

/// The nodes of the parameters a family of slices depends on, and the weights between them.
#[derive(Clone, Debug)]
pub struct Params {
    axes: Vec<Vec<f32>>,
    /// Slice stride of each parameter (0 for a parameter with one node).
    strides: Vec<usize>,
    count: usize,
}

/// Up to 8 (slice, weight) pairs: the slices that a parameter point interpolates.
#[derive(Clone, Copy, Debug)]
pub struct Weights {
    items: [(usize, f64); 8],
    len: usize,
}

impl Weights {
    /// The (slice, weight) pairs with a non-zero weight.
    pub fn iter(&self) -> impl Iterator<Item = &(usize, f64)> {
        self.items[..self.len].iter()
    }

    /// Σ weight · `f(slice)`.
    #[inline]
    pub fn mix(&self, f: impl Fn(usize) -> f64) -> f64 {
        self.iter().map(|&(s, w)| w * f(s)).sum()
    }
}

impl Params {
    /// Parameters with these node values (each non-empty and increasing); at most 3 of them.
    pub fn new(axes: Vec<Vec<f32>>) -> Params {
        assert!(axes.len() <= 3 && axes.iter().all(|a| !a.is_empty()));
        let mut strides = vec![0; axes.len()];
        let mut count = 1;
        for (d, a) in axes.iter().enumerate().rev() {
            strides[d] = if a.len() > 1 { count } else { 0 };
            count *= a.len();
        }
        Params {
            axes,
            strides,
            count,
        }
    }

    /// No parameters: a single slice.
    pub fn none() -> Params {
        Params::new(Vec::new())
    }

    /// Number of slices.
    pub fn count(&self) -> usize {
        self.count
    }

    /// The slices around `point` (one value per parameter) and their weights: per parameter the
    /// two nodes around the value (clamped to the end nodes), with linear weights.
    pub fn weights(&self, point: &[f64]) -> Weights {
        let mut w = Weights {
            items: [(0, 0.0); 8],
            len: 1,
        };
        w.items[0] = (0, 1.0);
        for (d, axis) in self.axes.iter().enumerate() {
            if axis.len() == 1 {
                continue;
            }
            let x = point.get(d).copied().unwrap_or(0.0);
            let k = axis
                .partition_point(|&v| (v as f64) <= x)
                .saturating_sub(1)
                .min(axis.len() - 2);
            let (p0, p1) = (axis[k] as f64, axis[k + 1] as f64);
            let t = ((x - p0) / (p1 - p0)).clamp(0.0, 1.0);
            let t = if t.is_finite() { t } else { 0.0 };
            let n = w.len;
            let mut out = Weights {
                items: [(0, 0.0); 8],
                len: 0,
            };
            for &(s, ws) in &w.items[..n] {
                for (step, wt) in [(k, 1.0 - t), (k + 1, t)] {
                    if wt > 0.0 {
                        out.items[out.len] = (s + step * self.strides[d], ws * wt);
                        out.len += 1;
                    }
                }
            }
            w = out;
        }
        w
    }
}

/// Cell and fraction of a coordinate in [0, 1] on `n` uniform nodes.
#[inline]
fn cell(x: f64, n: usize) -> (usize, f64) {
    let s = x.clamp(0.0, 1.0) * (n - 1) as f64;
    let i = (s as usize).min(n - 2);
    (i, (s - i as f64).clamp(0.0, 1.0))
}

/// A family of piecewise-bilinear functions with `channels` values per node, evaluated as they are.
#[derive(Clone, Debug)]
pub struct Table {
    nx: usize,
    ny: usize,
    channels: usize,
    params: Params,
    data: Vec<f32>,
}

impl Table {
    /// A table of `params.count()` slices of `channels` × `ny` × `nx` values (nx, ny ≥ 2).
    pub fn new(nx: usize, ny: usize, channels: usize, params: Params, data: Vec<f32>) -> Table {
        assert!(nx >= 2 && ny >= 2 && data.len() == params.count() * channels * nx * ny);
        Table {
            nx,
            ny,
            channels,
            params,
            data,
        }
    }

    /// The interpolated value of `channel` at `pos` ∈ [0, 1]² for the parameter weights `w`.
    pub fn eval(&self, pos: [f64; 2], w: &Weights, channel: usize) -> f64 {
        let (i, tx) = cell(pos[0], self.nx);
        let (j, ty) = cell(pos[1], self.ny);
        let plane = self.nx * self.ny;
        w.mix(|s| {
            let base = (s * self.channels + channel) * plane + j * self.nx + i;
            let v = |k: usize| self.data[base + k] as f64;
            let lo = (1.0 - tx) * v(0) + tx * v(1);
            let hi = (1.0 - tx) * v(self.nx) + tx * v(self.nx + 1);
            (1.0 - ty) * lo + ty * hi
        })
    }

    /// The parameter weights at `point`.
    pub fn weights(&self, point: &[f64]) -> Weights {
        self.params.weights(point)
    }

    /// Bytes held.
    pub fn bytes(&self) -> usize {
        self.data.len() * 4
    }
}

/// Solves ∫₀ᵗ ((1 − s) a + s b) ds = r for t ∈ [0, 1], given a, b ≥ 0 and 0 ≤ r ≤ (a + b)/2.
#[inline]
fn solve_segment(a: f64, b: f64, r: f64) -> f64 {
    // (b − a)/2 t² + a t − r = 0; the root written as 2r / (a + √(a² + 2(b − a) r)) has no
    // cancellation, and is r/a when a = b.
    if !(a + b > 0.0) {
        return 0.5;
    }
    let d = (a * a + 2.0 * (b - a) * r).max(0.0);
    let t = 2.0 * r / (a + d.sqrt());
    if t.is_finite() {
        t.clamp(0.0, 1.0)
    } else {
        0.5
    }
}

/// A family of normalized piecewise-bilinear densities with an exact, invertible sample warp.
#[derive(Clone, Debug)]
pub struct Warp {
    nx: usize,
    ny: usize,
    params: Params,
    /// Node values, each slice divided by its integral (empty slices stay zero).
    data: Vec<f32>,
    /// Per slice and row j: ∫₀^{x_{i+1}} of the row's interpolant, i = 0 … nx − 2.
    cond: Vec<f32>,
    /// Per slice: ∫₀^{y_{j+1}} ∫₀¹ of the interpolant, j = 0 … ny − 2.
    marg: Vec<f32>,
}

impl Warp {
    /// The warp of `params.count()` slices of `ny` × `nx` non-negative node values (nx, ny ≥ 2).
    pub fn new(nx: usize, ny: usize, params: Params, values: &[f32]) -> Warp {
        let slices = params.count();
        assert!(nx >= 2 && ny >= 2 && values.len() == slices * nx * ny);
        let (hx, hy) = (1.0 / (nx - 1) as f64, 1.0 / (ny - 1) as f64);
        let mut data = Vec::with_capacity(values.len());
        let mut cond = Vec::with_capacity(slices * ny * (nx - 1));
        let mut marg = Vec::with_capacity(slices * (ny - 1));
        let mut row_cum = vec![0.0f64; ny * (nx - 1)];
        let mut rows = vec![0.0f64; ny];
        for s in 0..slices {
            let v = &values[s * nx * ny..(s + 1) * nx * ny];
            for j in 0..ny {
                let mut acc = 0.0;
                for i in 0..nx - 1 {
                    acc += 0.5 * hx * (v[j * nx + i] as f64 + v[j * nx + i + 1] as f64);
                    row_cum[j * (nx - 1) + i] = acc;
                }
                rows[j] = acc;
            }
            let total: f64 = (0..ny - 1)
                .map(|j| 0.5 * hy * (rows[j] + rows[j + 1]))
                .sum();
            let norm = if total > 0.0 && total.is_finite() {
                1.0 / total
            } else {
                0.0
            };
            data.extend(v.iter().map(|x| (*x as f64 * norm) as f32));
            cond.extend(row_cum.iter().map(|x| (x * norm) as f32));
            let mut acc = 0.0;
            for j in 0..ny - 1 {
                acc += 0.5 * hy * (rows[j] + rows[j + 1]);
                marg.push((acc * norm) as f32);
            }
        }
        Warp {
            nx,
            ny,
            params,
            data,
            cond,
            marg,
        }
    }

    /// The parameter weights at `point`.
    pub fn weights(&self, point: &[f64]) -> Weights {
        self.params.weights(point)
    }

    /// Bytes held.
    pub fn bytes(&self) -> usize {
        (self.data.len() + self.cond.len() + self.marg.len()) * 4
    }

    #[inline]
    fn value(&self, w: &Weights, i: usize, j: usize) -> f64 {
        let plane = self.nx * self.ny;
        w.mix(|s| self.data[s * plane + j * self.nx + i] as f64)
    }

    /// ∫₀^{x_{i+1}} of row j (mixed); i = nx − 2 gives the row's total.
    #[inline]
    fn cond_at(&self, w: &Weights, j: usize, i: usize) -> f64 {
        let per = self.ny * (self.nx - 1);
        w.mix(|s| self.cond[s * per + j * (self.nx - 1) + i] as f64)
    }

    /// Cumulative marginal up to the end of row cell j (mixed).
    #[inline]
    fn marg_at(&self, w: &Weights, j: usize) -> f64 {
        w.mix(|s| self.marg[s * (self.ny - 1) + j] as f64)
    }

    /// The mixture's integral: 1 unless some mixed slices are empty.
    #[inline]
    fn total(&self, w: &Weights) -> f64 {
        self.marg_at(w, self.ny - 2)
    }

    /// The density at `pos` ∈ [0, 1]² for the parameter weights `w` (0 for an empty mixture).
    pub fn pdf(&self, pos: [f64; 2], w: &Weights) -> f64 {
        let total = self.total(w);
        if !(total > 0.0) {
            return 0.0;
        }
        let (i, tx) = cell(pos[0], self.nx);
        let (j, ty) = cell(pos[1], self.ny);
        let lo = (1.0 - tx) * self.value(w, i, j) + tx * self.value(w, i + 1, j);
        let hi = (1.0 - tx) * self.value(w, i, j + 1) + tx * self.value(w, i + 1, j + 1);
        ((1.0 - ty) * lo + ty * hi) / total
    }

    /// Maps a uniform point `u` of [0, 1]² to a point distributed by the density, and the density
    /// there; `None` for an empty mixture.
    pub fn sample(&self, u: [f64; 2], w: &Weights) -> Option<([f64; 2], f64)> {
        let total = self.total(w);
        if !(total > 0.0) {
            return None;
        }
        let (nx, ny) = (self.nx, self.ny);
        let (hx, hy) = (1.0 / (nx - 1) as f64, 1.0 / (ny - 1) as f64);
        // The row cell by the marginal, then the fraction within it (the marginal density is
        // linear there, between the two rows' totals).
        let target = u[1].clamp(0.0, 1.0) * total;
        let j = first_above(ny - 1, |j| self.marg_at(w, j), target);
        let start = if j == 0 { 0.0 } else { self.marg_at(w, j - 1) };
        let (a, b) = (self.cond_at(w, j, nx - 2), self.cond_at(w, j + 1, nx - 2));
        let ty = solve_segment(a, b, ((target - start) / hy).clamp(0.0, 0.5 * (a + b)));
        // The column cell along the row interpolated at ty, whose cumulative is the same blend.
        let row = (1.0 - ty) * a + ty * b;
        let target = u[0].clamp(0.0, 1.0) * row;
        let blend = |i: usize| (1.0 - ty) * self.cond_at(w, j, i) + ty * self.cond_at(w, j + 1, i);
        let i = first_above(nx - 1, blend, target);
        let start = if i == 0 { 0.0 } else { blend(i - 1) };
        let c0 = (1.0 - ty) * self.value(w, i, j) + ty * self.value(w, i, j + 1);
        let c1 = (1.0 - ty) * self.value(w, i + 1, j) + ty * self.value(w, i + 1, j + 1);
        let tx = solve_segment(c0, c1, ((target - start) / hx).clamp(0.0, 0.5 * (c0 + c1)));
        let pos = [
            ((i as f64 + tx) * hx).clamp(0.0, 1.0),
            ((j as f64 + ty) * hy).clamp(0.0, 1.0),
        ];
        Some((pos, ((1.0 - tx) * c0 + tx * c1) / total))
    }

    /// The inverse of [`Warp::sample`]: the uniform point that maps to `pos`, and the density at
    /// `pos`; `None` for an empty mixture.
    pub fn invert(&self, pos: [f64; 2], w: &Weights) -> Option<([f64; 2], f64)> {
        let total = self.total(w);
        if !(total > 0.0) {
            return None;
        }
        let (nx, ny) = (self.nx, self.ny);
        let (hx, hy) = (1.0 / (nx - 1) as f64, 1.0 / (ny - 1) as f64);
        let (i, tx) = cell(pos[0], nx);
        let (j, ty) = cell(pos[1], ny);
        let c0 = (1.0 - ty) * self.value(w, i, j) + ty * self.value(w, i, j + 1);
        let c1 = (1.0 - ty) * self.value(w, i + 1, j) + ty * self.value(w, i + 1, j + 1);
        let pdf = ((1.0 - tx) * c0 + tx * c1) / total;
        let (a, b) = (self.cond_at(w, j, nx - 2), self.cond_at(w, j + 1, nx - 2));
        let row = (1.0 - ty) * a + ty * b;
        let before = if i == 0 {
            0.0
        } else {
            (1.0 - ty) * self.cond_at(w, j, i - 1) + ty * self.cond_at(w, j + 1, i - 1)
        };
        let along = before + hx * tx * (c0 + 0.5 * tx * (c1 - c0));
        let ux = if row > 0.0 { along / row } else { 0.5 };
        let below = if j == 0 { 0.0 } else { self.marg_at(w, j - 1) };
        let uy = (below + hy * ty * (a + 0.5 * ty * (b - a))) / total;
        Some(([ux.clamp(0.0, 1.0), uy.clamp(0.0, 1.0)], pdf))
    }
}

/// The first k < n with `cum(k)` > `target` (cum non-decreasing), or n − 1 if none.
#[inline]
fn first_above(n: usize, cum: impl Fn(usize) -> f64, target: f64) -> usize {
    let (mut lo, mut hi) = (0usize, n - 1);
    while lo < hi {
        let mid = (lo + hi) / 2;
        if cum(mid) <= target {
            lo = mid + 1;
        } else {
            hi = mid;
        }
    }
    lo
}

#[cfg(test)]
mod tests {
    use super::*;

    fn lcg(state: &mut u64) -> f64 {
        *state = state
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        ((*state >> 11) as f64) / (1u64 << 53) as f64
    }

    /// Two parameters (3 × 2 nodes), 5 × 4 grids with a zero region and one empty slice.
    fn family() -> Warp {
        let params = Params::new(vec![vec![0.0, 1.0, 3.0], vec![-1.0, 1.0]]);
        let (nx, ny) = (5, 4);
        let values: Vec<f32> = (0..6 * nx * ny)
            .map(|k| {
                if k / (nx * ny) == 4 || k % 7 == 0 {
                    0.0
                } else {
                    ((k * 37) % 11) as f32 + 0.5
                }
            })
            .collect();
        Warp::new(nx, ny, params, &values)
    }

    #[test]
    fn weights_pick_the_neighbouring_nodes() {
        let p = Params::new(vec![vec![0.0, 1.0, 3.0], vec![5.0]]);
        let w = p.weights(&[2.0, 123.0]);
        let items: Vec<_> = w.iter().copied().collect();
        assert_eq!(items, vec![(1, 0.5), (2, 0.5)]);
        let w = p.weights(&[-4.0, 0.0]);
        assert_eq!(w.iter().copied().collect::<Vec<_>>(), vec![(0, 1.0)]);
        let w = p.weights(&[3.0, 0.0]);
        assert_eq!(w.iter().copied().collect::<Vec<_>>(), vec![(2, 1.0)]);
    }

    #[test]
    fn sample_and_invert_are_inverse_and_the_pdf_integrates_to_one() {
        let warp = family();
        let mut rng = 7u64;
        for point in [[0.0, -1.0], [0.4, 0.3], [2.0, 1.0], [2.5, -0.2]] {
            let w = warp.weights(&point);
            for _ in 0..2000 {
                let u = [lcg(&mut rng), lcg(&mut rng)];
                let (x, pdf) = warp.sample(u, &w).unwrap();
                let (back, pdf2) = warp.invert(x, &w).unwrap();
                assert!(pdf > 0.0, "a sample at density 0");
                assert!((pdf - pdf2).abs() <= 1e-9 * pdf.max(1.0));
                assert!((pdf - warp.pdf(x, &w)).abs() <= 1e-9 * pdf.max(1.0));
                assert!(
                    (back[0] - u[0]).abs() < 1e-6 && (back[1] - u[1]).abs() < 1e-6,
                    "{point:?}: {u:?} → {x:?} → {back:?}"
                );
            }
            let steps = 400;
            let mut integral = 0.0;
            for a in 0..steps {
                for b in 0..steps {
                    let x = [
                        (a as f64 + 0.5) / steps as f64,
                        (b as f64 + 0.5) / steps as f64,
                    ];
                    integral += warp.pdf(x, &w) / (steps * steps) as f64;
                }
            }
            assert!((integral - 1.0).abs() < 1e-3, "{point:?}: {integral}");
        }
    }

    #[test]
    fn samples_follow_the_density() {
        // Histogram over 10 × 10 bins against the integrated density.
        let warp = family();
        let w = warp.weights(&[1.7, 0.2]);
        let n = 200_000;
        let mut hist = vec![0usize; 100];
        let mut rng = 99u64;
        for _ in 0..n {
            let (x, _) = warp.sample([lcg(&mut rng), lcg(&mut rng)], &w).unwrap();
            let (bx, by) = ((x[0] * 10.0) as usize, (x[1] * 10.0) as usize);
            hist[by.min(9) * 10 + bx.min(9)] += 1;
        }
        for (b, &count) in hist.iter().enumerate() {
            let mut mass = 0.0;
            for a in 0..20 {
                for c in 0..20 {
                    let x = [
                        ((b % 10) as f64 + (a as f64 + 0.5) / 20.0) / 10.0,
                        ((b / 10) as f64 + (c as f64 + 0.5) / 20.0) / 10.0,
                    ];
                    mass += warp.pdf(x, &w) / 40_000.0;
                }
            }
            let e = mass * n as f64;
            let o = count as f64;
            assert!(
                (o - e).abs() <= 5.0 * e.sqrt() + 3.0,
                "bin {b}: {o} vs {e:.1}"
            );
        }
    }

    #[test]
    fn an_empty_mixture_has_no_samples() {
        let warp = family();
        // Slice 4 is (φ node 2, θ node 0): all zero.
        let w = warp.weights(&[3.0, -1.0]);
        assert!(warp.sample([0.5, 0.5], &w).is_none());
        assert!(warp.invert([0.5, 0.5], &w).is_none());
        assert_eq!(warp.pdf([0.5, 0.5], &w), 0.0);
        // Half empty: still normalized.
        let w = warp.weights(&[3.0, 0.0]);
        let (x, p) = warp.sample([0.3, 0.6], &w).unwrap();
        assert!((warp.pdf(x, &w) - p).abs() < 1e-12);
    }

    #[test]
    fn tables_interpolate_bilinearly_and_across_parameters() {
        let params = Params::new(vec![vec![0.0, 2.0]]);
        // Slice 0: f = x + 2y; slice 1: 10 more; 2 channels (the second doubled).
        let mut data = Vec::new();
        for s in 0..2 {
            for c in 0..2 {
                for j in 0..3 {
                    for i in 0..2 {
                        let v = i as f32 + 2.0 * (j as f32 / 2.0) + 10.0 * s as f32;
                        data.push(v * (1 + c) as f32);
                    }
                }
            }
        }
        let t = Table::new(2, 3, 2, params, data);
        let w = t.weights(&[0.5]);
        let v = t.eval([0.25, 0.75], &w, 0);
        assert!((v - (0.25 + 1.5 + 2.5)).abs() < 1e-6, "{v}");
        assert!((t.eval([0.25, 0.75], &w, 1) - 2.0 * v).abs() < 1e-6);
    }
}
