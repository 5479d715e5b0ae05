//! The benches' chart writer (`benches/common/chart.rs`, included here so that it is tested):
//! a log–log SVG with the title, axis labels, decade ticks, a legend and one marker per point.

#[path = "../../benches/common/chart.rs"]
mod chart;

fn series() -> Vec<(&'static str, Vec<(f64, f64)>)> {
    let line = |a: f64, p: f64| -> Vec<(f64, f64)> {
        [96.0, 384.0, 1536.0, 6144.0]
            .iter()
            .map(|&n| (n, a * f64::powf(n, -p)))
            .collect()
    };
    vec![
        ("silk 24 × 96", line(2.0, 0.5)),
        ("steel", line(5.0, 0.7)),
        // The bad points are left out, not drawn.
        (
            "cd",
            [
                line(1.0, 0.3),
                vec![(0.0, 1.0), (10.0, -1.0), (f64::NAN, 2.0)],
            ]
            .concat(),
        ),
    ]
}

#[test]
fn log_log_writes_an_svg_with_labels_legend_and_markers() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("error.svg");
    chart::log_log(&path, "Table error", "table cells", "RMSE", &series()).unwrap();
    let svg = std::fs::read_to_string(&path).unwrap();
    assert!(svg.starts_with("<svg") && svg.trim_end().ends_with("</svg>"));
    for text in [
        "Table error",
        "table cells",
        "RMSE",
        "silk 24 × 96",
        "steel",
        "cd",
    ] {
        let escaped = text.replace('&', "&amp;");
        assert!(
            svg.contains(&format!(">\n{escaped}\n<")),
            "{text:?} is drawn"
        );
    }
    // Decade ticks: x spans 10¹..10⁴, y down to 10⁻³ (5 · 6144^-0.7 ≈ 0.01).
    for t in ["10¹", "10²", "10³", "10⁴", "10⁻²"] {
        assert!(svg.contains(&format!(">\n{t}\n<")), "tick {t}");
    }
    // One marker per good point plus one in the legend: circles, triangles, squares in turn.
    let count = |tag: &str| svg.matches(tag).count();
    assert_eq!(count("<circle"), 4 + 1, "series 0: circles");
    assert_eq!(count("<polygon"), 4 + 1, "series 1: triangles");
    let squares = count("<rect");
    let green = svg
        .lines()
        .filter(|l| l.starts_with("<rect") && l.contains("#009E73"))
        .count();
    assert_eq!(green, 4 + 1, "series 2: squares, its bad points left out");
    assert!(squares > green, "and the backgrounds");
    assert!(count("<polyline") >= 3, "a line per series");
}

#[test]
fn log_log_refuses_an_empty_chart() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("empty.svg");
    let bad = [("zero", vec![(0.0, 1.0), (1.0, 0.0)])];
    let e = chart::log_log(&path, "t", "x", "y", &bad).unwrap_err();
    assert_eq!(e.kind(), std::io::ErrorKind::InvalidInput);
    assert!(e.to_string().contains("no point"), "{e}");
}
