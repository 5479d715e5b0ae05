//! Where a table puts its s nodes: along each axis, at the quantiles of a density that is a
//! quarter uniform over the lobe's support and three quarters the lobe's own energy along that
//! axis (a histogram of the model's power, smoothed), so narrow peaks, diffraction orders and
//! thread highlights get fine cells and empty regions coarse ones — but no cell is narrower than
//! 1/32 of a uniform one (a table resolves a lobe to that width and no finer).

use super::incident::IncidentGrid;
use crate::math::grid2d::Axis;

/// Bins of the energy histograms over s ∈ [−2, 2].
pub const BINS: usize = 2048;
/// The uniform share of the node density.
const UNIFORM: f64 = 0.25;
/// How many times finer than uniform the finest cell may be.
const MAX_REFINE: f64 = 32.0;
/// Margin added around the seen support (in s units).
const MARGIN: f64 = 0.02;

/// Power of a lobe along the two s axes, with the support seen.
#[derive(Clone, Debug)]
pub struct Histograms {
    /// Power per bin along s_x and s_y.
    pub bins: [Vec<f64>; 2],
    /// Smallest and largest s seen per axis.
    pub support: [(f64, f64); 2],
}

impl Default for Histograms {
    fn default() -> Self {
        Histograms {
            bins: [vec![0.0; BINS], vec![0.0; BINS]],
            support: [(f64::INFINITY, f64::NEG_INFINITY); 2],
        }
    }
}

/// The bin of `x` ∈ [−2, 2].
fn bin(x: f64) -> usize {
    (((x + 2.0) / 4.0 * BINS as f64) as usize).min(BINS - 1)
}

impl Histograms {
    /// Adds `power` at planar sum `s`.
    pub fn add(&mut self, s: (f64, f64), power: f64) {
        if !(power > 0.0 && power.is_finite() && s.0.is_finite() && s.1.is_finite()) {
            return;
        }
        for (k, x) in [s.0, s.1].into_iter().enumerate() {
            self.bins[k][bin(x)] += power;
            let (lo, hi) = &mut self.support[k];
            *lo = lo.min(x);
            *hi = hi.max(x);
        }
    }

    /// Marks `s` as part of the support without power (the reach of the incident nodes).
    pub fn reach(&mut self, s: (f64, f64)) {
        for (k, x) in [s.0, s.1].into_iter().enumerate() {
            let (lo, hi) = &mut self.support[k];
            *lo = lo.min(x);
            *hi = hi.max(x);
        }
    }

    /// Marks the s that every node of `grid` can reach (wi_xy ± 1 on each axis).
    pub fn reach_grid(&mut self, grid: &IncidentGrid) {
        for slice in 0..grid.count() {
            let wi = grid.direction(slice);
            self.reach((wi.x - 1.0, wi.y - 1.0));
            self.reach((wi.x + 1.0, wi.y + 1.0));
        }
    }

    /// Adds another histogram.
    pub fn merge(mut self, o: Histograms) -> Histograms {
        for k in 0..2 {
            self.bins[k]
                .iter_mut()
                .zip(&o.bins[k])
                .for_each(|(a, b)| *a += b);
            self.support[k].0 = self.support[k].0.min(o.support[k].0);
            self.support[k].1 = self.support[k].1.max(o.support[k].1);
        }
        self
    }

    /// The two axes of `n` nodes each; an axis whose coordinate the table folds (`mirror[k]`) is
    /// made exactly symmetric about 0, so the fold maps nodes onto nodes and a lobe and its mirror
    /// image are interpolated alike.
    pub fn axes(&self, n: usize, mirror: [bool; 2]) -> [Axis; 2] {
        [0, 1].map(|k| {
            if !mirror[k] {
                return axis(&self.bins[k], self.support[k], n);
            }
            let b = &self.bins[k];
            let sym: Vec<f64> = (0..BINS).map(|i| b[i] + b[BINS - 1 - i]).collect();
            let (lo, hi) = self.support[k];
            let m = lo.abs().max(hi.abs());
            let a = axis(&sym, (-m, m), n);
            let x = a.nodes();
            let n = x.len();
            let mut out = vec![0.0f32; n];
            for i in 0..n / 2 {
                let v = 0.5 * (x[n - 1 - i] - x[i]);
                out[i] = -v;
                out[n - 1 - i] = v;
            }
            Axis::new(out).unwrap_or(a)
        })
    }
}

/// Uniform nodes over `[lo, hi]`.
pub fn uniform(lo: f64, hi: f64, n: usize) -> Axis {
    let n = n.max(2);
    Axis::new(
        (0..n)
            .map(|i| (lo + (hi - lo) * i as f64 / (n - 1) as f64) as f32)
            .collect(),
    )
    .expect("increasing nodes")
}

fn axis(hist: &[f64], support: (f64, f64), n: usize) -> Axis {
    let n = n.max(2);
    let (lo, hi) = if support.0 <= support.1 {
        (
            (support.0 - MARGIN).max(-2.0),
            (support.1 + MARGIN).min(2.0),
        )
    } else {
        (-2.0, 2.0)
    };
    let (b0, b1) = (bin(lo), bin(hi));
    // Smooth the power by two passes of a [1 2 1] / 4 kernel (a peak spreads over ~5 bins).
    let mut h: Vec<f64> = hist.to_vec();
    for _ in 0..2 {
        let prev = h.clone();
        for i in 0..BINS {
            let l = prev[i.saturating_sub(1)];
            let r = prev[(i + 1).min(BINS - 1)];
            h[i] = 0.25 * l + 0.5 * prev[i] + 0.25 * r;
        }
    }
    let total: f64 = h[b0..=b1].iter().sum();
    let width = (b1 - b0 + 1) as f64;
    let density: Vec<f64> = (b0..=b1)
        .map(|i| {
            let e = if total > 0.0 { h[i] / total } else { 0.0 };
            let u = if total > 0.0 { UNIFORM } else { 1.0 };
            u / width + (1.0 - u) * e
        })
        .collect();
    // No cell narrower than 1/MAX_REFINE of a uniform one: clip the density and spread what is
    // clipped uniformly, until it holds.
    let mut density = density;
    let cap = MAX_REFINE / width;
    for _ in 0..32 {
        let excess: f64 = density.iter().map(|d| (d - cap).max(0.0)).sum();
        if excess <= 1e-12 {
            break;
        }
        let free = density.iter().filter(|d| **d < cap).count().max(1) as f64;
        for d in density.iter_mut() {
            *d = if *d >= cap { cap } else { *d + excess / free };
        }
    }
    let mut cdf = Vec::with_capacity(density.len() + 1);
    cdf.push(0.0);
    for d in &density {
        cdf.push(cdf.last().copied().unwrap_or(0.0) + d);
    }
    let sum = *cdf.last().expect("bins");
    let bin_w = 4.0 / BINS as f64;
    let x0 = -2.0 + b0 as f64 * bin_w;
    let mut nodes = Vec::with_capacity(n);
    let mut k = 0usize;
    for i in 0..n {
        let target = sum * i as f64 / (n - 1) as f64;
        while k + 1 < density.len() && cdf[k + 1] < target {
            k += 1;
        }
        let t = if density[k] > 0.0 {
            ((target - cdf[k]) / density[k]).clamp(0.0, 1.0)
        } else {
            0.0
        };
        nodes.push(x0 + (k as f64 + t) * bin_w);
    }
    nodes[0] = lo;
    nodes[n - 1] = hi;
    // Strictly increasing in f32.
    let min_gap = (hi - lo) * 1e-5;
    let mut out: Vec<f32> = Vec::with_capacity(n);
    for (i, x) in nodes.iter().enumerate() {
        let mut v = *x as f32;
        if i > 0 {
            v = v.max(out[i - 1] + min_gap as f32);
        }
        out.push(v);
    }
    Axis::new(out).unwrap_or_else(|| uniform(lo, hi, n))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn nodes_gather_at_the_peaks_and_span_the_support() {
        let mut h = Histograms::default();
        h.reach((-1.0, -1.0));
        h.reach((1.5, 1.0));
        h.add((0.0, 0.3), 10.0);
        h.add((0.5, 0.3), 1.0);
        let [x, y] = h.axes(32, [false, false]);
        assert!((x.range().0 + 1.02).abs() < 1e-5 && (x.range().1 - 1.52).abs() < 1e-5);
        let near = |a: &Axis, c: f32| a.nodes().iter().filter(|v| (*v - c).abs() < 0.05).count();
        assert!(near(&x, 0.0) >= 4, "{:?}", x.nodes());
        let uniform_gap = 2.54 / 31.0;
        assert!(x
            .nodes()
            .windows(2)
            .all(|w| w[1] - w[0] >= uniform_gap / 32.0 * 0.99));
        assert!(near(&x, 0.0) > near(&x, 0.5) && near(&x, 0.5) > near(&x, -0.7));
        let gap_at = |a: &Axis, c: f32| {
            let (i, _) = a.locate(c).unwrap();
            a.width(i)
        };
        assert!(gap_at(&x, 0.0) < gap_at(&x, -0.7) / 8.0);
        assert!(near(&y, 0.3) >= 4, "{:?}", y.nodes());
        // No power: uniform.
        let e = Histograms::default().axes(5, [false, false]);
        assert_eq!(e[0].nodes(), &[-2.0, -1.0, 0.0, 1.0, 2.0]);
        // A mirrored axis is symmetric node for node.
        let [xm, _] = h.axes(31, [true, false]);
        let v = xm.nodes();
        assert!((0..v.len()).all(|i| v[i] == -v[v.len() - 1 - i]), "{v:?}");
        assert!(near(&xm, 0.0) >= 4 && near(&xm, 0.5) >= 2 && near(&xm, -0.5) >= 2);
    }
}
