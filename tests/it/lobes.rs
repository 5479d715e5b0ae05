//! The lobe plot of `lustre tabulate --plot` (`lustre::cli::lobes`), driven by analytic lobes:
//! where its peak, its marks and its labels land, and its size.

use glam::DVec3;
use lustre::cli::lobes::{incident, lobe_plot, Layout, BACKGROUND, INCIDENT, MIRROR};
use lustre::film::Image;
use lustre::math::Rgb;

const THETAS: [f64; 4] = [0.0, 30.0, 60.0, 80.0];
const PANEL: u32 = 128;

/// A narrow grey Gaussian lobe of f · cos θo around the mirror direction.
fn mirror_lobe(wi: DVec3, wo: DVec3) -> Rgb {
    let m = DVec3::new(-wi.x, -wi.y, wi.z);
    let g = (-(wo - m).length_squared() / (2.0 * 0.03f64.powi(2))).exp();
    Rgb::splat((g / wo.z.max(1e-3)) as f32)
}

fn plot() -> (Image, Layout) {
    let img = lobe_plot(&mirror_lobe, PANEL, &THETAS);
    (img, Layout::new(PANEL, THETAS.len() as u32))
}

/// The pixels of panel `k`'s disc square within `radius` pixels of `at`.
fn near(img: &Image, at: (f64, f64), radius: f64) -> Vec<(u32, u32, Rgb)> {
    let mut out = Vec::new();
    for y in 0..img.height {
        for x in 0..img.width {
            let (dx, dy) = (x as f64 + 0.5 - at.0, y as f64 + 0.5 - at.1);
            if dx.hypot(dy) <= radius {
                out.push((x, y, img.get(x, y)));
            }
        }
    }
    out
}

#[test]
fn lobe_plot_has_the_documented_size() {
    let (img, lay) = plot();
    // n · (LEFT 40 + panel + RIGHT 14) + BAR 100 wide; title (8 + 14) + panel + BOTTOM 40 high.
    assert_eq!(
        (img.width, img.height),
        (4 * (40 + 128 + 14) + 100, 22 + 128 + 40)
    );
    assert_eq!(lay.size(), (img.width, img.height));
    let big = Layout::new(256, 4);
    assert_eq!(
        (big.title_scale, big.size()),
        (2, (4 * 310 + 100, 30 + 256 + 40))
    );
    // Out-of-range sizes are clamped as `--plot-size` documents.
    let tiny = lobe_plot(&mirror_lobe, 4, &[45.0]);
    assert_eq!((tiny.width, tiny.height), Layout::new(32, 1).size());
}

#[test]
fn the_brightest_pixel_of_each_panel_is_at_the_mirror_direction() {
    let (img, lay) = plot();
    for (k, &theta) in THETAS.iter().enumerate() {
        let k = k as u32;
        let centre = lay.at(k, DVec3::Z);
        let r = PANEL as f64 / 2.0;
        // The lobe's pixels are grey (marks are coloured); the brightest of those in the disc.
        let (bx, by, bv) = near(&img, centre, r)
            .into_iter()
            .filter(|(_, _, c)| c.x == c.y && c.y == c.z)
            .max_by(|a, b| a.2.x.total_cmp(&b.2.x))
            .unwrap();
        let wi = incident(theta);
        let (mx, my) = lay.at(k, DVec3::new(-wi.x, -wi.y, wi.z));
        let d = (bx as f64 + 0.5 - mx).hypot(by as f64 + 0.5 - my);
        assert!(
            d <= 2.0,
            "θi = {theta}°: brightest {bv} at ({bx}, {by}), mirror at ({mx:.1}, {my:.1})"
        );
        assert!(
            bv.x > 0.9,
            "θi = {theta}°: the peak is near white, got {bv}"
        );
        // Far from the lobe the disc is black (below the 4 decades).
        let (ox, oy) = lay.at(k, DVec3::new(0.0, -0.7, 0.71));
        assert_eq!(img.get(ox as u32, oy as u32), Rgb::ZERO, "θi = {theta}°");
    }
}

#[test]
fn the_incident_and_mirror_directions_are_marked() {
    let (img, lay) = plot();
    for (k, &theta) in THETAS.iter().enumerate() {
        let k = k as u32;
        let wi = incident(theta);
        let count = |at, color: Rgb| {
            near(&img, at, 10.0)
                .iter()
                .filter(|(_, _, c)| *c == color)
                .count()
        };
        let at_wi = lay.at(k, wi);
        let at_mirror = lay.at(k, DVec3::new(-wi.x, -wi.y, wi.z));
        assert!(count(at_wi, INCIDENT) >= 8, "θi = {theta}°: ring");
        assert!(count(at_mirror, MIRROR) >= 8, "θi = {theta}°: cross");
        if theta > 0.0 {
            assert_eq!(count(at_wi, MIRROR), 0, "θi = {theta}°: no cross at wi");
            assert_eq!(
                count(at_mirror, INCIDENT),
                0,
                "θi = {theta}°: no ring at the mirror"
            );
        }
    }
    // The ring sits at wi's projection: the ring colour is nowhere else in the discs.
    let far = img
        .pixels
        .iter()
        .enumerate()
        .filter(|(_, c)| **c == INCIDENT)
        .filter(|(i, _)| {
            let (x, y) = (
                (*i as u32 % img.width) as f64,
                (*i as u32 / img.width) as f64,
            );
            (0..4).all(|k| {
                let (ix, iy) = lay.at(k, incident(THETAS[k as usize]));
                (x + 0.5 - ix).hypot(y + 0.5 - iy) > 10.0
            })
        })
        .count();
    // Only the legend's ring, right of the panels, may be elsewhere.
    let (bar_x, _) = lay.bar();
    let legend = img
        .pixels
        .iter()
        .enumerate()
        .filter(|(i, c)| **c == INCIDENT && *i as u32 % img.width >= bar_x)
        .count();
    assert!(legend > 0, "the legend shows the ring");
    assert_eq!(far, legend, "ring pixels away from wi and the legend");
}

#[test]
fn titles_axes_and_the_colour_bar_are_drawn() {
    let (img, lay) = plot();
    let ink = |x0: u32, x1: u32, y0: u32, y1: u32| {
        (y0..y1)
            .flat_map(|y| (x0..x1).map(move |x| (x, y)))
            .filter(|&(x, y)| img.get(x, y).max_element() < 0.2)
            .count()
    };
    for k in 0..4 {
        let (x0, y0) = lay.disc(k);
        // The title band above each disc, the t axis and its labels below, the b axis left.
        assert!(ink(x0, x0 + PANEL, 0, y0) > 40, "panel {k}: title");
        assert!(
            ink(x0, x0 + PANEL, y0 + PANEL + 2, img.height) > 40,
            "panel {k}: t axis"
        );
        assert!(
            ink(x0 - 40, x0 - 2, y0, y0 + PANEL) > 40,
            "panel {k}: b axis"
        );
        // Between the title and the disc, and at the panel's corners: background.
        assert_eq!(img.get(x0 + 2, y0 + 2), BACKGROUND, "panel {k}: corner");
    }
    // Titles differ: "θi = 0°" is narrower than "θi = 30°".
    let (x0, y0) = lay.disc(0);
    let (x1, _) = lay.disc(1);
    assert!(ink(x0, x0 + PANEL, 0, y0) < ink(x1, x1 + PANEL, 0, y0));
    // The colour bar runs from white at the top to black at the bottom, labelled on its right.
    let (bx, by) = lay.bar();
    let top = img.get(bx + 5, by + 1).x;
    let mid = img.get(bx + 5, by + PANEL / 2).x;
    let bottom = img.get(bx + 5, by + PANEL - 2).x;
    assert!(top > 0.9 && bottom < 0.01 && top > mid && mid > bottom);
    assert!(
        ink(bx + 16, img.width, by, by + PANEL) > 60,
        "decade labels"
    );
}

#[test]
fn a_dark_or_broken_lobe_still_plots() {
    // f = 0 everywhere, and f = NaN: discs black, no panic, same layout.
    for f in [0.0f32, f32::NAN] {
        let img = lobe_plot(&move |_, _| Rgb::splat(f), 64, &[10.0, 70.0]);
        let lay = Layout::new(64, 2);
        assert_eq!((img.width, img.height), lay.size());
        let (ox, oy) = lay.at(1, DVec3::new(0.3, 0.5, 0.81));
        assert_eq!(img.get(ox as u32, oy as u32), Rgb::ZERO);
        assert!(img.pixels.iter().all(|p| p.is_finite()));
    }
}
