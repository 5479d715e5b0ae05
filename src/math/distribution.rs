//! Piecewise-constant distributions in one and two dimensions, sampled by inverting their CDFs
//! (for importance sampling environment maps: rows, then a column within the row).

/// A piecewise-constant density over [0, 1) with `n` equal bins.
#[derive(Clone, Debug)]
pub struct Distribution1D {
    /// Bin weights (non-negative).
    weights: Vec<f32>,
    /// cdf[i] = Σ_{k < i} weights[k] / total, cdf[n] = 1.
    cdf: Vec<f32>,
    /// Σ weights / n: the integral of the unnormalized density.
    integral: f32,
}

impl Distribution1D {
    /// The distribution of `weights` (negative and non-finite entries count as 0); all zero
    /// gives a zero integral, and sampling then falls back to uniform.
    pub fn new(weights: Vec<f32>) -> Distribution1D {
        let weights: Vec<f32> = weights
            .into_iter()
            .map(|w| if w.is_finite() && w > 0.0 { w } else { 0.0 })
            .collect();
        let n = weights.len().max(1);
        let mut cdf = Vec::with_capacity(n + 1);
        let mut acc = 0.0f64;
        cdf.push(0.0);
        for &w in &weights {
            acc += w as f64;
            cdf.push(acc as f32);
        }
        let total = acc;
        if total > 0.0 {
            let inv = 1.0 / total;
            let mut running = 0.0f64;
            for (i, &w) in weights.iter().enumerate() {
                running += w as f64;
                cdf[i + 1] = (running * inv) as f32;
            }
        } else {
            for (i, c) in cdf.iter_mut().enumerate() {
                *c = i as f32 / n as f32;
            }
        }
        if let Some(last) = cdf.last_mut() {
            *last = 1.0;
        }
        Distribution1D {
            integral: (total / n as f64) as f32,
            weights,
            cdf,
        }
    }

    /// Number of bins.
    pub fn len(&self) -> usize {
        self.weights.len()
    }

    /// Whether there are no bins.
    pub fn is_empty(&self) -> bool {
        self.weights.is_empty()
    }

    /// The integral over [0, 1) of the unnormalized density (mean weight).
    pub fn integral(&self) -> f32 {
        self.integral
    }

    /// The density at bin `i` (per unit of [0, 1)).
    #[inline]
    pub fn pdf(&self, i: usize) -> f32 {
        if self.integral > 0.0 {
            self.weights[i] / self.integral
        } else {
            1.0
        }
    }

    /// A point x ∈ [0, 1) for `u` ∈ [0, 1), its bin and the density there.
    #[inline]
    pub fn sample(&self, u: f32) -> (f32, usize, f32) {
        let n = self.weights.len();
        // The last i with cdf[i] ≤ u, skipping empty bins (cdf[i] == cdf[i + 1]).
        let i = self
            .cdf
            .partition_point(|&c| c <= u)
            .saturating_sub(1)
            .min(n - 1);
        let (lo, hi) = (self.cdf[i], self.cdf[i + 1]);
        let t = if hi > lo {
            ((u - lo) / (hi - lo)).clamp(0.0, 1.0)
        } else {
            0.5
        };
        let x = ((i as f32 + t) / n as f32).min(1.0 - f32::EPSILON);
        (x, i, self.pdf(i))
    }
}

/// A piecewise-constant density over [0, 1)² on a grid of `nx` × `ny` cells: a marginal over
/// rows (y) and a conditional over columns (x) within each row.
#[derive(Clone, Debug)]
pub struct Distribution2D {
    rows: Vec<Distribution1D>,
    marginal: Distribution1D,
}

impl Distribution2D {
    /// The distribution of `weights[y · nx + x]`.
    pub fn new(weights: &[f32], nx: usize, ny: usize) -> Distribution2D {
        assert_eq!(weights.len(), nx * ny, "one weight per cell");
        let rows: Vec<Distribution1D> = weights
            .chunks(nx)
            .map(|r| Distribution1D::new(r.to_vec()))
            .collect();
        let marginal = Distribution1D::new(rows.iter().map(|r| r.integral()).collect());
        Distribution2D { rows, marginal }
    }

    /// A point of [0, 1)² for `u`, and its density (per unit area of the square).
    #[inline]
    pub fn sample(&self, u: (f32, f32)) -> ((f32, f32), f32) {
        let (y, iy, py) = self.marginal.sample(u.1);
        let (x, _, px) = self.rows[iy].sample(u.0);
        ((x, y), px * py)
    }

    /// The density (per unit area of the square) at `p` ∈ [0, 1)².
    #[inline]
    pub fn pdf(&self, p: (f32, f32)) -> f32 {
        let ny = self.rows.len();
        let iy = ((p.1 * ny as f32) as usize).min(ny - 1);
        let row = &self.rows[iy];
        let ix = ((p.0 * row.len() as f32) as usize).min(row.len() - 1);
        if self.marginal.integral() > 0.0 {
            row.pdf(ix) * self.marginal.pdf(iy)
        } else {
            1.0
        }
    }

    /// Bytes held.
    pub fn bytes(&self) -> usize {
        (self.rows.len() + 1) * self.rows.first().map_or(0, |r| r.len() * 8 + 8)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sampling_inverts_the_cdf_and_the_pdf_integrates_to_one() {
        let w = [0.0, 1.0, 3.0, 0.0, 4.0, 0.5, 0.0, 2.0];
        let d = Distribution2D::new(&w, 4, 2);
        // ∫ pdf = 1 over the cells.
        let total: f32 = (0..8)
            .map(|k| d.pdf(((k % 4) as f32 / 4.0 + 0.1, (k / 4) as f32 / 2.0 + 0.1)) / 8.0)
            .sum();
        assert!((total - 1.0).abs() < 1e-5, "{total}");
        // Histogram of samples against the weights; empty cells are never hit.
        let n = 200_000;
        let mut counts = [0usize; 8];
        let mut x = 0x1234_5678u32;
        let mut next = || {
            x ^= x << 13;
            x ^= x >> 17;
            x ^= x << 5;
            (x >> 8) as f32 / (1u32 << 24) as f32
        };
        for _ in 0..n {
            let ((px, py), pdf) = d.sample((next(), next()));
            let k = (py * 2.0) as usize * 4 + (px * 4.0) as usize;
            assert!(w[k] > 0.0, "sampled an empty cell {k}");
            assert!((pdf - d.pdf((px, py))).abs() < 1e-4 * pdf, "{pdf}");
            counts[k] += 1;
        }
        let sum: f32 = w.iter().sum();
        for k in 0..8 {
            let expect = w[k] / sum * n as f32;
            assert!(
                (counts[k] as f32 - expect).abs() < 5.0 * expect.sqrt() + 1.0,
                "cell {k}: {} vs {expect}",
                counts[k]
            );
        }
        // All zero: uniform.
        let z = Distribution2D::new(&[0.0; 4], 2, 2);
        assert_eq!(z.pdf((0.3, 0.7)), 1.0);
        let ((a, b), p) = z.sample((0.3, 0.7));
        assert!((0.0..1.0).contains(&a) && (0.0..1.0).contains(&b) && p == 1.0);
    }
}
