//! Contact sheets: a labelled grid of thumbnails of job outputs, written as an 8-bit sRGB PNG.
//! Cells are filled row by row in the order the jobs are listed; each thumbnail is the output
//! box-filtered (area-averaged, in linear light) to the cell, aspect kept, with the job's label
//! beneath it in an 8 × 8 bitmap font. A job that failed in this run gets a dark red cell
//! saying so (and the sheet is composed again once it renders).

use super::font;
use crate::film::Image;
use crate::math::Rgb;
use std::path::PathBuf;

/// Outer margin and gap between cells, pixels.
const MARGIN: u32 = 6;
/// Default thumbnail width: the widest output, clamped to these (small renders are enlarged so
/// their labels fit), pixels.
pub const DEFAULT_CELL: (u32, u32) = (96, 192);
/// Most label lines under a cell.
const LABEL_LINES: usize = 2;
/// Background, text and failed-cell colours (linear).
const BACKGROUND: Rgb = Rgb::new(0.012, 0.012, 0.014);
const INK: Rgb = Rgb::new(0.85, 0.85, 0.85);
const FAILED: Rgb = Rgb::new(0.2, 0.01, 0.01);

/// A declared contact sheet.
#[derive(Clone, Debug)]
pub struct Sheet {
    /// The PNG to write.
    pub output: PathBuf,
    /// Job ids, in cell order.
    pub jobs: Vec<usize>,
    /// Cells per row.
    pub columns: usize,
    /// Thumbnail width (`None`: the widest output, clamped to [`DEFAULT_CELL`]).
    pub cell_width: Option<u32>,
    /// A title line above the grid.
    pub title: Option<String>,
    /// The caption of each cell (same order as `jobs`).
    pub labels: Vec<String>,
    /// Where the script declared it.
    pub declared_at: String,
}

/// Where a cell landed on the sheet (the thumbnail's rectangle).
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Cell {
    /// The job shown.
    pub job: usize,
    /// Left edge of the thumbnail.
    pub x: u32,
    /// Top edge of the thumbnail.
    pub y: u32,
    /// Thumbnail width.
    pub w: u32,
    /// Thumbnail height.
    pub h: u32,
    /// Top of the label strip under the cell.
    pub label_y: u32,
}

/// Lays out and draws the sheet from the cells' images (`None`: that job failed).
pub fn compose(sheet: &Sheet, images: &[Option<Image>]) -> (Image, Vec<Cell>) {
    let columns = sheet.columns.max(1).min(images.len().max(1)) as u32;
    let rows = (images.len() as u32).div_ceil(columns).max(1);
    let widest = images.iter().flatten().map(|i| i.width).max().unwrap_or(64);
    let cell_w = sheet
        .cell_width
        .unwrap_or(widest.clamp(DEFAULT_CELL.0, DEFAULT_CELL.1))
        .max(8);
    let cell_h = images
        .iter()
        .flatten()
        .next()
        .map(|i| ((cell_w as f64 * i.height as f64 / i.width as f64).round() as u32).max(1))
        .unwrap_or(cell_w * 3 / 4);
    let chars = (cell_w / font::GLYPH) as usize;
    let wrapped: Vec<Vec<String>> = sheet
        .labels
        .iter()
        .map(|l| font::wrap(l, chars, LABEL_LINES))
        .collect();
    let lines = wrapped.iter().map(Vec::len).max().unwrap_or(0) as u32;
    let line_h = font::GLYPH + 2;
    let label_h = if lines > 0 { lines * line_h + 4 } else { 0 };
    let title_scale = match &sheet.title {
        Some(t) if font::width(t, 2) <= columns * (cell_w + MARGIN) => 2,
        _ => 1,
    };
    let title_h = if sheet.title.is_some() {
        font::GLYPH * title_scale + MARGIN
    } else {
        0
    };
    let width = 2 * MARGIN + columns * cell_w + (columns - 1) * MARGIN;
    let height = 2 * MARGIN + title_h + rows * (cell_h + label_h) + (rows - 1) * MARGIN;
    let mut img = Image::new(width, height);
    img.pixels.iter_mut().for_each(|p| *p = BACKGROUND);
    if let Some(t) = &sheet.title {
        font::draw(
            &mut img,
            t,
            MARGIN,
            MARGIN,
            title_scale,
            width - MARGIN,
            INK,
        );
    }
    let mut cells = Vec::with_capacity(images.len());
    for (i, image) in images.iter().enumerate() {
        let (col, row) = (i as u32 % columns, i as u32 / columns);
        let x0 = MARGIN + col * (cell_w + MARGIN);
        let y0 = MARGIN + title_h + row * (cell_h + label_h + MARGIN);
        let (x, y, w, h) = match image {
            Some(src) => {
                let s = (cell_w as f64 / src.width as f64).min(cell_h as f64 / src.height as f64);
                let w = ((src.width as f64 * s).round() as u32).clamp(1, cell_w);
                let h = ((src.height as f64 * s).round() as u32).clamp(1, cell_h);
                let (x, y) = (x0 + (cell_w - w) / 2, y0 + (cell_h - h) / 2);
                blit(&mut img, &resample(src, w, h), x, y);
                (x, y, w, h)
            }
            None => {
                fill(&mut img, x0, y0, cell_w, cell_h, FAILED);
                let text = "failed";
                let tx = x0 + cell_w.saturating_sub(font::width(text, 1)) / 2;
                let ty = y0 + cell_h.saturating_sub(font::GLYPH) / 2;
                font::draw(&mut img, text, tx, ty, 1, x0 + cell_w, INK);
                (x0, y0, cell_w, cell_h)
            }
        };
        let label_y = y0 + cell_h;
        for (k, line) in wrapped.get(i).into_iter().flatten().enumerate() {
            let ly = label_y + 3 + k as u32 * line_h;
            font::draw(&mut img, line, x0, ly, 1, x0 + cell_w, INK);
        }
        cells.push(Cell {
            job: sheet.jobs.get(i).copied().unwrap_or(i),
            x,
            y,
            w,
            h,
            label_y,
        });
    }
    (img, cells)
}

fn fill(img: &mut Image, x0: u32, y0: u32, w: u32, h: u32, c: Rgb) {
    for y in y0..(y0 + h).min(img.height) {
        for x in x0..(x0 + w).min(img.width) {
            img.pixels[(y * img.width + x) as usize] = c;
        }
    }
}

fn blit(dst: &mut Image, src: &Image, x0: u32, y0: u32) {
    for y in 0..src.height.min(dst.height.saturating_sub(y0)) {
        for x in 0..src.width.min(dst.width.saturating_sub(x0)) {
            dst.pixels[((y0 + y) * dst.width + x0 + x) as usize] = src.get(x, y);
        }
    }
}

/// Resamples with a box filter: each output pixel averages the source area it covers
/// (partial pixels weighted by overlap), separably; upsampling repeats pixels.
pub fn resample(src: &Image, w: u32, h: u32) -> Image {
    let weights = |n_src: u32, n_dst: u32| -> Vec<Vec<(usize, f32)>> {
        let s = n_src as f64 / n_dst as f64;
        (0..n_dst)
            .map(|i| {
                let (a, b) = (i as f64 * s, (i + 1) as f64 * s);
                let mut ws = Vec::new();
                let mut j = a.floor() as u32;
                while (j as f64) < b && j < n_src {
                    let overlap = (b.min(j as f64 + 1.0) - a.max(j as f64)).max(0.0);
                    if overlap > 0.0 {
                        ws.push((j as usize, (overlap / (b - a)) as f32));
                    }
                    j += 1;
                }
                ws
            })
            .collect()
    };
    let (wx, wy) = (weights(src.width, w), weights(src.height, h));
    let mut tmp = vec![Rgb::ZERO; (w * src.height) as usize];
    for y in 0..src.height as usize {
        let row = &src.pixels[y * src.width as usize..(y + 1) * src.width as usize];
        for (x, ws) in wx.iter().enumerate() {
            tmp[y * w as usize + x] = ws.iter().map(|&(j, k)| row[j] * k).sum();
        }
    }
    let mut out = Image::new(w, h);
    for (y, ws) in wy.iter().enumerate() {
        for x in 0..w as usize {
            out.pixels[y * w as usize + x] =
                ws.iter().map(|&(j, k)| tmp[j * w as usize + x] * k).sum();
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    fn solid(w: u32, h: u32, v: f32) -> Image {
        let mut i = Image::new(w, h);
        i.pixels.iter_mut().for_each(|p| *p = Rgb::splat(v));
        i
    }

    #[test]
    fn resampling_keeps_the_mean() {
        let mut img = Image::new(7, 5);
        for (i, p) in img.pixels.iter_mut().enumerate() {
            *p = Rgb::splat((i * 37 % 11) as f32);
        }
        for (w, h) in [(3, 2), (7, 5), (14, 10), (5, 4)] {
            let r = resample(&img, w, h);
            assert!(
                (r.mean() - img.mean()).abs().max_element() < 1e-4,
                "{w}x{h}"
            );
        }
        let up = resample(&img, 14, 10);
        assert_eq!(up.get(2, 2), img.get(1, 1));
    }

    #[test]
    fn cells_are_laid_out_row_by_row_with_their_images() {
        let sheet = Sheet {
            output: "s.png".into(),
            jobs: vec![4, 5, 6],
            columns: 2,
            cell_width: None,
            title: Some("t".into()),
            labels: vec!["a".into(), "b".into(), "c".into()],
            declared_at: "x.lua:1".into(),
        };
        let imgs = vec![Some(solid(32, 24, 0.25)), None, Some(solid(32, 24, 0.75))];
        let (img, cells) = compose(&sheet, &imgs);
        assert_eq!(cells.iter().map(|c| c.job).collect::<Vec<_>>(), [4, 5, 6]);
        assert_eq!(
            (cells[0].w, cells[0].h),
            (96, 72),
            "enlarged to the smallest cell"
        );
        assert_eq!(cells[0].y, cells[1].y);
        assert!(cells[2].y > cells[0].y && cells[2].x == cells[0].x);
        let centre = |c: &Cell| img.get(c.x + c.w / 2, c.y + c.h / 2);
        assert!((centre(&cells[0]) - Rgb::splat(0.25)).abs().max_element() < 1e-6);
        assert_eq!(centre(&cells[1]).x, FAILED.x);
        assert!((centre(&cells[2]) - Rgb::splat(0.75)).abs().max_element() < 1e-6);
        let ink_below = (cells[0].label_y..cells[0].label_y + 12)
            .any(|y| (cells[0].x..cells[0].x + 8).any(|x| img.get(x, y) == INK));
        assert!(ink_below, "a label under the first cell");
        assert_eq!(img.width, 2 * MARGIN + 2 * 96 + MARGIN);
    }
}
