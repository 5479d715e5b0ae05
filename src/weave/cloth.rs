//! The cloth's layout: a repeat of the pattern cut into cells, one column per warp end and one
//! row per pick, each as wide as its yarn's spacing, with the yarn's width a fraction of its cell
//! (its thickness over its spacing). Without spacings every cell is the same size; the `tiles`
//! count says how many repeats fit in a unit of u (and of v when given as a pair; otherwise v
//! follows so that a unit of v is as long as a unit of u and cells keep their shape).

use super::draft::{Draft, Drawdown, Yarns};

/// The default yarn width, as a fraction of its cell.
pub const DEFAULT_WIDTH: f32 = 0.85;

/// One direction of the cloth: the cells of its threads across one repeat.
#[derive(Clone, Debug, PartialEq)]
pub struct Axis {
    /// Cell starts as fractions of the repeat: `n + 1` values from 0 to 1 (empty when uniform).
    starts: Vec<f64>,
    /// Yarn width of each thread as a fraction of its cell, in [0.001, 1].
    pub widths: Vec<f32>,
    /// Length of one repeat, in the spacings' unit (the thread count when uniform).
    pub length: f64,
}

impl Axis {
    /// `n` equal cells with yarns of width `width`.
    pub fn uniform(n: usize, width: f32) -> Axis {
        Axis {
            starts: Vec::new(),
            widths: vec![width.clamp(1e-3, 1.0); n],
            length: n as f64,
        }
    }

    /// Cells as wide as `spacing` with yarns `widths` of their cells.
    pub fn new(spacing: &[f64], widths: Vec<f32>) -> Axis {
        let length: f64 = spacing.iter().sum();
        let mut starts = Vec::with_capacity(spacing.len() + 1);
        let mut at = 0.0;
        starts.push(0.0);
        for s in spacing {
            at += s;
            starts.push(at / length);
        }
        Axis {
            starts,
            widths: widths.into_iter().map(|w| w.clamp(1e-3, 1.0)).collect(),
            length,
        }
    }

    /// Number of threads.
    pub fn len(&self) -> usize {
        self.widths.len()
    }

    /// Whether the axis has no thread.
    pub fn is_empty(&self) -> bool {
        self.widths.is_empty()
    }

    /// The width of thread `i`'s cell in the spacings' unit (1 when uniform).
    #[inline]
    pub fn cell_size(&self, i: usize) -> f64 {
        if self.starts.is_empty() {
            1.0
        } else {
            (self.starts[i + 1] - self.starts[i]) * self.length
        }
    }

    /// The yarn width of thread `i` in units of the surface's parameter, for `tiles` repeats per
    /// unit.
    #[inline]
    pub fn yarn_width(&self, i: usize, tiles: f32) -> f32 {
        (self.widths[i] as f64 * self.cell_size(i) / (tiles as f64 * self.length)) as f32
    }

    /// The thread at `x` (measured in repeats) and where in its cell `x` lies, in [0, 1].
    #[inline]
    pub fn locate(&self, x: f32) -> (usize, f32) {
        let n = self.widths.len();
        if self.starts.is_empty() {
            let g = x * n as f32;
            let c = g.floor();
            let i = (c as i64).rem_euclid(n as i64) as usize;
            return (i, g - c);
        }
        let x = x as f64;
        let f = x - x.floor();
        let i = self.starts[1..n].partition_point(|&s| s <= f);
        let (a, b) = (self.starts[i], self.starts[i + 1]);
        (i, (((f - a) / (b - a)) as f32).clamp(0.0, 1.0))
    }
}

/// A pattern laid out in cells.
#[derive(Clone, Debug, PartialEq)]
pub struct Cloth {
    /// Which yarn is on top in each cell.
    pub drawdown: Drawdown,
    /// The warp ends' cells, across u.
    pub warp: Axis,
    /// The picks' cells, across v.
    pub weft: Axis,
}

/// Spacing of one direction: the given spacing, else the thickness (yarns side by side).
fn spacing_of(y: &Yarns) -> Option<Vec<f64>> {
    y.spacing.clone().or_else(|| y.thickness.clone())
}

fn mean(v: &[f64]) -> f64 {
    v.iter().sum::<f64>() / v.len().max(1) as f64
}

impl Cloth {
    /// Equal square cells for a 0/1 pattern (rows = picks along v, columns = ends along u).
    pub fn from_rows(rows: &[Vec<u8>], width: f32) -> Cloth {
        let (picks, ends) = (rows.len(), rows.first().map_or(0, Vec::len));
        Cloth {
            drawdown: Drawdown {
                ends,
                picks,
                warp_up: rows.iter().flatten().map(|&c| c == 1).collect(),
            },
            warp: Axis::uniform(ends, width),
            weft: Axis::uniform(picks, width),
        }
    }

    /// A draft's cells: spacing sets the cell sizes (a direction without spacing takes the other's
    /// mean, or both are equal), thickness over spacing the yarn widths unless `width` is given
    /// (then every yarn is that fraction of its cell; without either, [`DEFAULT_WIDTH`]).
    pub fn from_draft(d: &Draft, width: Option<f32>) -> Cloth {
        let drawdown = d.drawdown();
        let (sw, sf) = (spacing_of(&d.warp), spacing_of(&d.weft));
        let axis = |y: &Yarns, own: &Option<Vec<f64>>, other: &Option<Vec<f64>>, n: usize| {
            let fixed = width.unwrap_or(DEFAULT_WIDTH);
            match (own, other) {
                (None, None) => Axis::uniform(n, fixed),
                (None, Some(o)) => Axis::new(&vec![mean(o); n], vec![fixed; n]),
                (Some(s), _) => {
                    let widths = match (&y.thickness, width) {
                        (Some(t), None) => t.iter().zip(s).map(|(t, s)| (t / s) as f32).collect(),
                        _ => vec![fixed; n],
                    };
                    Axis::new(s, widths)
                }
            }
        };
        Cloth {
            warp: axis(&d.warp, &sw, &sf, drawdown.ends),
            weft: axis(&d.weft, &sf, &sw, drawdown.picks),
            drawdown,
        }
    }

    /// Repeats per unit of (u, v) for `tiles` repeats per unit of u, with v following so that
    /// cells keep their shape on a surface whose units of u and v are equally long.
    pub fn tiles(&self, tiles: f32) -> (f32, f32) {
        (
            tiles,
            (tiles as f64 * self.warp.length / self.weft.length) as f32,
        )
    }

    /// What is seen at (u, v) for `tiles` repeats per unit: the warp where the cell has it on
    /// top and the point is on its yarn, or the weft, or the other yarn through a gap, or a gap.
    #[inline]
    pub fn spot(&self, u: f32, v: f32, tiles: (f32, f32)) -> Spot {
        let (end, pick, su, sv) = self.cell(u, v, tiles);
        let warp_on_top = self.drawdown.up(end, pick);
        let xw = (su - 0.5) * 2.0 / self.warp.widths[end];
        let xf = (sv - 0.5) * 2.0 / self.weft.widths[pick];
        let seen = match (warp_on_top, xw.abs() <= 1.0, xf.abs() <= 1.0) {
            (true, true, _) => Seen::Warp { over: true },
            (false, _, true) => Seen::Weft { over: true },
            (true, false, true) => Seen::Weft { over: false },
            (false, true, false) => Seen::Warp { over: false },
            _ => Seen::Gap {
                warp_cell: warp_on_top,
            },
        };
        Spot {
            end,
            pick,
            seen,
            xw,
            xf,
            su,
            sv,
        }
    }

    /// The cell at (u, v) for `tiles` repeats per unit: (end, pick, where in the cell across u,
    /// where across v), each position in [0, 1].
    #[inline]
    pub fn cell(&self, u: f32, v: f32, tiles: (f32, f32)) -> (usize, usize, f32, f32) {
        let (i, su) = self.warp.locate(u * tiles.0);
        let (j, sv) = self.weft.locate(v * tiles.1);
        (i, j, su, sv)
    }
}

/// The yarn seen at a point of the cloth.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Yarn {
    /// Warp end i (0-based).
    Warp(usize),
    /// Pick j (0-based).
    Weft(usize),
    /// Neither, in the cell of end `end` and pick `pick`: a gap between the yarns.
    Gap {
        /// The cell's end.
        end: usize,
        /// The cell's pick.
        pick: usize,
    },
}

/// Which thread is seen at a point and how it lies there.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Seen {
    /// The warp, over the weft (rising) or in a gap of the weft (dipping).
    Warp {
        /// Whether it lies over the crossing weft.
        over: bool,
    },
    /// The weft, over the warp or in a gap of the warp.
    Weft {
        /// Whether it lies over the crossing warp.
        over: bool,
    },
    /// A gap between both yarns.
    Gap {
        /// Whether the cell has the warp on top.
        warp_cell: bool,
    },
}

/// What lies at a point: the cell, the thread seen and the thread coordinates.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Spot {
    /// The cell's warp end.
    pub end: usize,
    /// The cell's pick.
    pub pick: usize,
    /// What is seen.
    pub seen: Seen,
    /// Across-coordinate of the warp yarn (across u): [-1, 1] on the yarn.
    pub xw: f32,
    /// Across-coordinate of the weft yarn (across v): [-1, 1] on the yarn.
    pub xf: f32,
    /// Where in the cell across u, in [0, 1].
    pub su: f32,
    /// Where in the cell across v, in [0, 1].
    pub sv: f32,
}

impl Spot {
    /// The yarn seen.
    pub fn yarn(&self) -> Yarn {
        match self.seen {
            Seen::Warp { .. } => Yarn::Warp(self.end),
            Seen::Weft { .. } => Yarn::Weft(self.pick),
            Seen::Gap { .. } => Yarn::Gap {
                end: self.end,
                pick: self.pick,
            },
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn uneven_spacing_locates_threads_and_keeps_cells_square() {
        let a = Axis::new(&[1.0, 3.0], vec![0.5, 0.5]);
        assert_eq!(a.locate(0.1), (0, 0.4));
        assert_eq!(a.locate(0.625), (1, 0.5));
        assert_eq!(a.locate(-0.375), (1, 0.5)); // wraps
        let c = Cloth::from_rows(&[vec![1, 0, 1, 0], vec![0, 1, 0, 1]], 0.8);
        // 4 ends by 2 picks: v holds twice the repeats of u, so cells stay square.
        assert_eq!(c.tiles(3.0), (3.0, 6.0));
    }
}
