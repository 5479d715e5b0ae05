//! Charts for `docs/benchmarks.md`: SVG files drawn with `plotters`' SVG backend alone (its text
//! is left to the viewer's fonts, so building it needs nothing but Rust).

use plotters::prelude::*;
use std::path::Path;

/// Series colours: Okabe and Ito's palette, told apart with any colour vision.
const COLORS: [RGBColor; 7] = [
    RGBColor(0, 114, 178),
    RGBColor(213, 94, 0),
    RGBColor(0, 158, 115),
    RGBColor(204, 121, 167),
    RGBColor(230, 159, 0),
    RGBColor(86, 180, 233),
    RGBColor(0, 0, 0),
];

/// Marker radius in pixels.
const MARK: i32 = 4;

type Chart<'a, 'b> = ChartContext<'a, SVGBackend<'b>, Cartesian2d<LogCoord<f64>, LogCoord<f64>>>;

/// Writes a log–log chart of `series` (name, points (x, y)) to `path` as an SVG of 800 × 520
/// pixels: lines with one marker shape per series, decade axes, the labels and a legend. Points
/// with x or y not finite and > 0 are left out; an error if none is left.
///
/// ```ignore
/// let rmse = vec![(384.0, 0.08), (1536.0, 0.03), (6144.0, 0.011)];
/// chart::log_log(Path::new("error.svg"), "Table error", "cells", "RMSE", &[("silk", rmse)])?;
/// ```
pub fn log_log(
    path: &Path,
    title: &str,
    x_label: &str,
    y_label: &str,
    series: &[(&str, Vec<(f64, f64)>)],
) -> std::io::Result<()> {
    let ok = |&(x, y): &(f64, f64)| x.is_finite() && y.is_finite() && x > 0.0 && y > 0.0;
    let kept: Vec<(&str, Vec<(f64, f64)>)> = series
        .iter()
        .map(|(name, p)| (*name, p.iter().copied().filter(ok).collect()))
        .collect();
    let all = || kept.iter().flat_map(|(_, p)| p);
    let (Some(xs), Some(ys)) = (decades(all().map(|p| p.0)), decades(all().map(|p| p.1))) else {
        return Err(std::io::Error::new(
            std::io::ErrorKind::InvalidInput,
            format!("{}: no point with x > 0 and y > 0 to plot", path.display()),
        ));
    };
    draw(path, title, (x_label, y_label), &kept, (xs, ys)).map_err(std::io::Error::other)
}

/// The whole decades that hold `values`: (10^⌊log min⌋, 10^⌈log max⌉), at least one decade.
fn decades(values: impl Iterator<Item = f64>) -> Option<(f64, f64)> {
    let (lo, hi) = values.fold((f64::INFINITY, 0.0f64), |(lo, hi), v| {
        (lo.min(v), hi.max(v))
    });
    if hi <= 0.0 {
        return None;
    }
    let (a, mut b) = (lo.log10().floor(), hi.log10().ceil());
    if b <= a {
        b = a + 1.0;
    }
    // A hair wider, so that rounding in plotters' decade ticks keeps both ends.
    Some((10f64.powf(a) * (1.0 - 1e-6), 10f64.powf(b) * (1.0 + 1e-6)))
}

/// A tick label: `10ⁿ` at whole decades, else the value to 3 significant digits.
fn tick(v: f64) -> String {
    let e = v.log10();
    if (e - e.round()).abs() < 1e-9 {
        let sup = |c: char| match c {
            '-' => '⁻',
            '1' => '¹',
            '2' => '²',
            '3' => '³',
            d => char::from_u32(0x2070 + d.to_digit(10).unwrap_or(0)).unwrap_or('?'),
        };
        format!(
            "10{}",
            (e.round() as i64)
                .to_string()
                .chars()
                .map(sup)
                .collect::<String>()
        )
    } else {
        let digits = (2 - e.floor() as i32).max(0) as usize;
        format!("{v:.digits$}")
    }
}

type Fail = Box<dyn std::error::Error + Send + Sync>;

/// Draws the chart of the kept points `series` over the decades (x, y).
fn draw(
    path: &Path,
    title: &str,
    (x_label, y_label): (&str, &str),
    series: &[(&str, Vec<(f64, f64)>)],
    (xs, ys): ((f64, f64), (f64, f64)),
) -> Result<(), Fail> {
    let root = SVGBackend::new(path, (800, 520)).into_drawing_area();
    root.fill(&WHITE)?;
    let mut chart = ChartBuilder::on(&root)
        .caption(title, ("sans-serif", 22))
        .margin(18)
        .x_label_area_size(48)
        .y_label_area_size(72)
        .build_cartesian_2d((xs.0..xs.1).log_scale(), (ys.0..ys.1).log_scale())?;
    chart
        .configure_mesh()
        .x_desc(x_label)
        .y_desc(y_label)
        .x_label_formatter(&|v| tick(*v))
        .y_label_formatter(&|v| tick(*v))
        .label_style(("sans-serif", 14))
        .axis_desc_style(("sans-serif", 16))
        .light_line_style(RGBColor(235, 235, 235))
        .bold_line_style(RGBColor(200, 200, 200))
        .draw()?;
    for (i, (name, points)) in series.iter().enumerate() {
        add_series(&mut chart, i, name, points)?;
    }
    chart
        .configure_series_labels()
        .position(SeriesLabelPosition::UpperRight)
        .background_style(WHITE.mix(0.9))
        .border_style(RGBColor(120, 120, 120))
        .label_font(("sans-serif", 14))
        .draw()?;
    root.present()?;
    Ok(())
}

/// Draws series `i`: its line, its markers (circle, triangle, square, cross, in turn) and its
/// legend entry.
fn add_series<'a, 'b: 'a>(
    chart: &mut Chart<'a, 'b>,
    i: usize,
    name: &str,
    points: &[(f64, f64)],
) -> Result<(), Fail> {
    let color = COLORS[i % COLORS.len()];
    let line = color.stroke_width(2);
    let shape = i;
    chart
        .draw_series(LineSeries::new(points.iter().copied(), line))?
        .label(name)
        .legend(move |(x, y)| {
            EmptyElement::at((x, y))
                + PathElement::new(vec![(-12, 0), (12, 0)], line)
                + marker(shape, (0, 0), color)
        });
    chart.draw_series(
        points
            .iter()
            .map(|&p| EmptyElement::at(p) + marker(shape, (0, 0), color)),
    )?;
    Ok(())
}

/// Marker number `shape` (in turn: circle, triangle, square, cross) at `at`, in pixels relative
/// to its anchor.
fn marker<DB: DrawingBackend>(
    shape: usize,
    at: (i32, i32),
    color: RGBColor,
) -> DynElement<'static, DB, (i32, i32)> {
    let (x, y) = at;
    let fill = color.filled();
    match shape % 4 {
        0 => Circle::new(at, MARK, fill).into_dyn(),
        1 => Polygon::new(
            vec![
                (x, y - MARK - 1),
                (x - MARK - 1, y + MARK),
                (x + MARK + 1, y + MARK),
            ],
            fill,
        )
        .into_dyn(),
        2 => Rectangle::new([(x - MARK, y - MARK), (x + MARK, y + MARK)], fill).into_dyn(),
        _ => Cross::new(at, MARK + 1, color.stroke_width(2)).into_dyn(),
    }
}
