//! The lobe plot of `lustre tabulate --plot`, for any lighting model given as a closure
//! f(wi, wo) (directions in the surface frame, unit, z up).
//!
//! One panel per incident direction θi (φi = 0, so wi lies in the +x half of the xz-plane), side
//! by side. Each panel shows f · cos θo over the outgoing hemisphere seen from above
//! (orthographic: the centre is the normal, the rim the horizon, +x to the right along the
//! tangent "t", +y up along the binormal "b"), each channel on a logarithmic scale spanning
//! [`DECADES`] decades below the panel's peak (black below). On it: the horizon circle, dashed
//! guide circles at θo = 30° and 60° (labelled at 45° on the incident side; they only lighten, so
//! they never hide the lobe), a magenta ring at the projection of wi and a green cross (open at
//! its centre, so the peak stays visible) at the mirror direction. Around it: the title
//! `θi = 30°` above, the t axis below and the b axis to the left, ticked at −1, −½, 0, ½, 1 and
//! labelled at −1, 0, 1. A colour bar labelled in decades relative to the peak (1, 0.1, 0.01,
//! 1e-3, 1e-4) and a legend of the marks close the row.
//!
//! The image is `n · (LEFT + panel + RIGHT) + BAR` pixels wide and `title + panel + BOTTOM` high
//! ([`Layout`] has the numbers), on a white background, returned as linear RGB for
//! [`crate::film::output::write`] to encode as sRGB.

use crate::film::output::srgb_decode;
use crate::film::{text, Image};
use crate::math::Rgb;
use glam::DVec3;
use rayon::prelude::*;

/// Decades below each panel's peak that the colour scale spans.
pub const DECADES: u32 = 4;
/// The background around the panels (display value).
pub const BACKGROUND: Rgb = Rgb::ONE;
/// The colour of the mirror direction's cross.
pub const MIRROR: Rgb = Rgb::new(0.0, 1.0, 0.0);
/// The colour of the ring at the incident direction's projection.
pub const INCIDENT: Rgb = Rgb::new(1.0, 0.0, 1.0);
/// Text, axes and the horizon.
const INK: Rgb = Rgb::splat(0.1);
/// The guide circles and their labels, inside the disc.
const GUIDE: Rgb = Rgb::splat(0.7);
/// Left of each disc: the b axis, its tick labels and its name.
const LEFT: u32 = 40;
/// Right of each disc, before the next panel.
const RIGHT: u32 = 14;
/// Below each disc: the t axis, its tick labels and its name.
const BOTTOM: u32 = 40;
/// The column of the colour bar and the legend, right of the last panel.
const BAR: u32 = 100;
/// Width of the colour bar's gradient.
const BAR_W: u32 = 14;

/// Where things are in a plot of `n` panels whose discs are `panel` pixels across.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Layout {
    /// Diameter of each disc in pixels.
    pub panel: u32,
    /// Number of panels.
    pub n: u32,
    /// Scale of the titles' font (2 for discs of 160 pixels and more, else 1).
    pub title_scale: u32,
    /// Height of the band of titles above the discs.
    pub title: u32,
}

impl Layout {
    /// The layout of `n` panels of `panel` pixels.
    pub fn new(panel: u32, n: u32) -> Layout {
        let title_scale = if panel >= 160 { 2 } else { 1 };
        Layout {
            panel,
            n,
            title_scale,
            title: text::GLYPH * title_scale + 14,
        }
    }

    /// Width and height of the whole image.
    pub fn size(&self) -> (u32, u32) {
        (
            self.n * (LEFT + self.panel + RIGHT) + BAR,
            self.title + self.panel + BOTTOM,
        )
    }

    /// The top-left corner of panel `k`'s disc (its bounding square).
    pub fn disc(&self, k: u32) -> (u32, u32) {
        (k * (LEFT + self.panel + RIGHT) + LEFT, self.title)
    }

    /// Where direction `d` (unit, upper hemisphere) appears in panel `k`, in pixel units (the
    /// pixel (x, y) covers [x, x + 1) × [y, y + 1)).
    pub fn at(&self, k: u32, d: DVec3) -> (f64, f64) {
        let (x0, y0) = self.disc(k);
        let s = self.panel as f64;
        (
            x0 as f64 + (d.x + 1.0) * 0.5 * s,
            y0 as f64 + (1.0 - d.y) * 0.5 * s,
        )
    }

    /// The top-left corner of the colour bar's gradient (it is as high as a disc).
    pub fn bar(&self) -> (u32, u32) {
        (self.n * (LEFT + self.panel + RIGHT) + 10, self.title)
    }
}

/// The incident direction at polar angle `theta_deg` (degrees) and φ = 0.
pub fn incident(theta_deg: f64) -> DVec3 {
    let t = theta_deg.to_radians();
    DVec3::new(t.sin(), 0.0, t.cos())
}

/// Plots f · cos θo for each incident angle in `thetas` (degrees), `panel` pixels per disc
/// (clamped to [32, 2048]).
pub fn lobe_plot(eval: &(dyn Fn(DVec3, DVec3) -> Rgb + Sync), panel: u32, thetas: &[f64]) -> Image {
    let lay = Layout::new(panel.clamp(32, 2048), thetas.len() as u32);
    let (w, h) = lay.size();
    let mut c = Canvas(Image::new(w, h));
    c.0.pixels.fill(BACKGROUND);
    for (k, &theta) in thetas.iter().enumerate() {
        let wi = incident(theta);
        draw_lobe(&mut c, &lay, k as u32, eval, wi);
        draw_frame(&mut c, &lay, k as u32, theta, wi);
    }
    draw_bar(&mut c, &lay);
    // The canvas holds display values: decode them so that writing encodes them back as they are.
    let mut img = c.0;
    img.pixels.iter_mut().for_each(|p| *p = p.map(srgb_decode));
    img
}

/// Fills panel `k`'s disc with the log-scaled lobe for incident direction `wi`.
fn draw_lobe(
    c: &mut Canvas,
    lay: &Layout,
    k: u32,
    eval: &(dyn Fn(DVec3, DVec3) -> Rgb + Sync),
    wi: DVec3,
) {
    let s = lay.panel as usize;
    let mut vals = vec![None::<Rgb>; s * s];
    vals.par_chunks_mut(s).enumerate().for_each(|(y, row)| {
        let py = 1.0 - (y as f64 + 0.5) / s as f64 * 2.0;
        for (x, v) in row.iter_mut().enumerate() {
            let px = (x as f64 + 0.5) / s as f64 * 2.0 - 1.0;
            let r2 = px * px + py * py;
            if r2 < 1.0 {
                let wo = DVec3::new(px, py, (1.0 - r2).sqrt());
                let f = eval(wi, wo) * wo.z as f32;
                *v = Some(f.map(|c| if c.is_finite() { c.max(0.0) } else { 0.0 }));
            }
        }
    });
    let peak = vals
        .iter()
        .flatten()
        .fold(0.0f32, |m, v| m.max(v.max_element()));
    let (x0, y0) = lay.disc(k);
    for (i, v) in vals.iter().enumerate() {
        let Some(v) = v else { continue };
        let color = if peak > 0.0 {
            v.map(|c| level(c / peak))
        } else {
            Rgb::ZERO
        };
        c.set(x0 + (i % s) as u32, y0 + (i / s) as u32, color);
    }
}

/// A value relative to the peak on the display scale: 1 at the peak, 0 at [`DECADES`] below.
fn level(rel: f32) -> f32 {
    let floor = 10f32.powi(-(DECADES as i32));
    (rel.max(floor).log10() / DECADES as f32 + 1.0).clamp(0.0, 1.0)
}

/// Panel `k`'s guide circles, horizon, marks, title and axes.
fn draw_frame(c: &mut Canvas, lay: &Layout, k: u32, theta: f64, wi: DVec3) {
    let s = lay.panel as f64;
    let r = s * 0.5;
    let (cx, cy) = lay.at(k, DVec3::Z);
    // Guide circles at θo = 30° and 60° (radius sin θo), dashed and labelled.
    for deg in [30.0f64, 60.0] {
        let rr = r * deg.to_radians().sin();
        c.guide(cx, cy, rr);
        if s >= 96.0 {
            let label = format!("{deg}°");
            // Just inside the circle at 45° on the incident side, where lobes seldom are.
            let d = rr * std::f64::consts::FRAC_1_SQRT_2;
            let (px, py) = (cx + d, cy - d);
            let lw = text::width(&label, 1) as f64;
            c.text_outlined(&label, (px - lw - 1.0) as u32, (py + 3.0) as u32, GUIDE);
        }
    }
    c.ring(cx, cy, r, 1.5, INK);
    // The incident direction's projection: a ring; the mirror direction: an open cross.
    let mark = (s * 0.018).clamp(3.5, 5.0);
    // Marks centred on pixel centres, so that their lines are crisp.
    let snap = |(x, y): (f64, f64)| (x.floor() + 0.5, y.floor() + 0.5);
    let (mx, my) = snap(lay.at(k, DVec3::new(-wi.x, -wi.y, wi.z)));
    mirror_mark(c, mx, my, (s * 0.05).max(8.0));
    // On top: at normal incidence the ring sits in the cross's open centre.
    let (ix, iy) = snap(lay.at(k, wi));
    incident_mark(c, ix, iy, mark);
    // The title, centred over the disc.
    let (x0, y0) = lay.disc(k);
    let title = format!("θi = {theta}°");
    let tw = text::width(&title, lay.title_scale);
    let tx = (cx - tw as f64 / 2.0).max(0.0) as u32;
    draw_text(&mut c.0, &title, tx, 6, lay.title_scale, INK);
    // The t axis below the disc, the b axis left of it.
    let ax = y0 as f64 + s + 5.0;
    let bx = x0 as f64 - 5.0;
    c.segment(x0 as f64, ax, x0 as f64 + s, ax, 1.0, INK);
    c.segment(bx, y0 as f64, bx, y0 as f64 + s, 1.0, INK);
    for (i, v) in [-1.0f64, -0.5, 0.0, 0.5, 1.0].into_iter().enumerate() {
        let major = i % 2 == 0;
        let len = if major { 4.0 } else { 2.5 };
        let tx = cx + v * r;
        let ty = cy - v * r;
        c.segment(tx, ax, tx, ax + len, 1.0, INK);
        c.segment(bx - len, ty, bx, ty, 1.0, INK);
        if major {
            let label = format!("{v}");
            let lw = text::width(&label, 1) as f64;
            c.text((tx - lw / 2.0 + 0.5) as u32, (ax + 7.0) as u32, &label);
            c.text((bx - 7.0 - lw) as u32, (ty - 3.5) as u32, &label);
        }
    }
    c.text((cx - 3.5) as u32, (ax + 19.0) as u32, "t");
    c.text(x0 - LEFT + 2, (cy - 3.5) as u32, "b");
}

/// The ring at the incident direction's projection, outlined in black.
fn incident_mark(c: &mut Canvas, x: f64, y: f64, r: f64) {
    c.ring(x, y, r, 3.5, Rgb::ZERO);
    c.ring(x, y, r, 1.6, INCIDENT);
}

/// The mirror direction's cross, open at its centre, outlined in black.
fn mirror_mark(c: &mut Canvas, x: f64, y: f64, arm: f64) {
    let gap = 5.0;
    for (w, color, ext) in [(3.5, Rgb::ZERO, 1.0), (1.6, MIRROR, 0.0)] {
        for (dx, dy) in [(1.0, 0.0), (-1.0, 0.0), (0.0, 1.0), (0.0, -1.0)] {
            let (a, b) = (gap - ext, arm + ext);
            c.segment(x + dx * a, y + dy * a, x + dx * b, y + dy * b, w, color);
        }
    }
}

/// The colour bar with its decades, and the legend of the marks below it.
fn draw_bar(c: &mut Canvas, lay: &Layout) {
    let (x0, y0) = lay.bar();
    let s = lay.panel;
    for y in 0..s {
        let v = 1.0 - (y as f32 + 0.5) / s as f32;
        for x in x0..x0 + BAR_W {
            c.set(x, y0 + y, Rgb::splat(v));
        }
    }
    let (fx0, fx1) = (x0 as f64 - 0.5, (x0 + BAR_W) as f64 + 0.5);
    let (fy0, fy1) = (y0 as f64 - 0.5, (y0 + s) as f64 + 0.5);
    for (ax, ay, bx, by) in [
        (fx0, fy0, fx1, fy0),
        (fx0, fy1, fx1, fy1),
        (fx0, fy0, fx0, fy1),
        (fx1, fy0, fx1, fy1),
    ] {
        c.segment(ax, ay, bx, by, 1.0, INK);
    }
    // One tick and label per decade; labels are skipped where they would crowd.
    let step = s as f64 / DECADES as f64;
    let every = if step >= 11.0 { 1 } else { DECADES };
    for d in 0..=DECADES {
        let y = y0 as f64 + d as f64 * step;
        c.segment(fx1, y, fx1 + 4.0, y, 1.0, INK);
        if d % every == 0 {
            let label = match d {
                0 => "1".to_string(),
                1 => "0.1".to_string(),
                2 => "0.01".to_string(),
                d => format!("1e-{d}"),
            };
            let ly = (y - 3.5).clamp(y0 as f64 - 2.0, (y0 + s) as f64 - 6.0);
            c.text(x0 + BAR_W + 7, ly as u32, &label);
        }
    }
    // The caption above, the legend below.
    let cap_y = lay.title.saturating_sub(2 * text::GLYPH + 6);
    c.text(x0, cap_y, "f·cos θo");
    c.text(x0, cap_y + text::GLYPH + 2, "/ peak");
    let ly = (y0 + s + 10) as f64;
    mirror_mark(c, x0 as f64 + 5.0, ly + 4.0, 5.0);
    c.text(x0 + 16, ly as u32, "mirror");
    incident_mark(c, x0 as f64 + 5.0, ly + 18.0, 3.5);
    c.text(x0 + 16, ly as u32 + 14, "incident");
}

/// The font's glyph, but a θ as tall as a capital (the font's small θ reads as an "e").
fn plot_glyph(c: char) -> [u8; 8] {
    match c {
        'θ' => [0x1C, 0x36, 0x36, 0x3E, 0x36, 0x36, 0x1C, 0x00],
        c => text::glyph(c),
    }
}

/// Draws `s` in `color` at `scale` with its top-left corner at (x, y).
fn draw_text(img: &mut Image, s: &str, x: u32, y: u32, scale: u32, color: Rgb) {
    for (i, c) in s.chars().enumerate() {
        let gx = x.saturating_add(i as u32 * text::GLYPH * scale);
        text::draw_glyph(img, plot_glyph(c), gx, y, scale, u32::MAX, color);
    }
}

/// An image of display values with antialiased drawing.
struct Canvas(Image);

impl Canvas {
    fn set(&mut self, x: u32, y: u32, color: Rgb) {
        if x < self.0.width && y < self.0.height {
            self.0.pixels[(y * self.0.width + x) as usize] = color;
        }
    }

    /// Mixes `color` into pixel (x, y) with weight `a` in [0, 1].
    fn blend(&mut self, x: i64, y: i64, color: Rgb, a: f64) {
        if x < 0 || y < 0 || x >= self.0.width as i64 || y >= self.0.height as i64 || a <= 0.0 {
            return;
        }
        let p = &mut self.0.pixels[(y as u32 * self.0.width + x as u32) as usize];
        let a = a.min(1.0) as f32;
        *p = if a >= 1.0 {
            color
        } else {
            color * a + *p * (1.0 - a)
        };
    }

    /// Applies `cover(px, py)` (pixel-centre coordinates → coverage) over a bounding box.
    fn shade(&mut self, bx: (f64, f64, f64, f64), color: Rgb, cover: impl Fn(f64, f64) -> f64) {
        let (x0, y0) = (bx.0.floor() as i64 - 1, bx.1.floor() as i64 - 1);
        let (x1, y1) = (bx.2.ceil() as i64 + 1, bx.3.ceil() as i64 + 1);
        for y in y0.max(0)..=y1.min(self.0.height as i64) {
            for x in x0.max(0)..=x1.min(self.0.width as i64) {
                let a = cover(x as f64 + 0.5, y as f64 + 0.5);
                self.blend(x, y, color, a);
            }
        }
    }

    /// A circle of radius `r` and line width `w` around (x, y).
    fn ring(&mut self, x: f64, y: f64, r: f64, w: f64, color: Rgb) {
        let e = r + w;
        self.shade((x - e, y - e, x + e, y + e), color, |px, py| {
            let d = (px - x).hypot(py - y);
            (w * 0.5 + 0.5 - (d - r).abs()).clamp(0.0, 1.0)
        });
    }

    /// A dashed guide circle of radius `r` around (x, y) that only lightens: it shows on the
    /// dark parts of the lobe and never hides its bright ones.
    fn guide(&mut self, x: f64, y: f64, r: f64) {
        let (x0, y0) = ((x - r).floor() as i64 - 2, (y - r).floor() as i64 - 2);
        let (x1, y1) = ((x + r).ceil() as i64 + 2, (y + r).ceil() as i64 + 2);
        for py in y0.max(0)..y1.min(self.0.height as i64) {
            for px in x0.max(0)..x1.min(self.0.width as i64) {
                let (dx, dy) = (px as f64 + 0.5 - x, py as f64 + 0.5 - y);
                let arc = dy.atan2(dx).rem_euclid(std::f64::consts::TAU) * r;
                let a = 0.6 * (1.0 - (dx.hypot(dy) - r).abs()).clamp(0.0, 1.0);
                if a > 0.0 && (arc / 6.0).floor() as i64 % 2 == 0 {
                    let p = &mut self.0.pixels[(py as u32 * self.0.width + px as u32) as usize];
                    *p = p.max(GUIDE * a as f32 + *p * (1.0 - a as f32));
                }
            }
        }
    }

    /// A line from (ax, ay) to (bx, by) of width `w`.
    fn segment(&mut self, ax: f64, ay: f64, bx: f64, by: f64, w: f64, color: Rgb) {
        let bbox = (
            ax.min(bx) - w,
            ay.min(by) - w,
            ax.max(bx) + w,
            ay.max(by) + w,
        );
        let (ux, uy) = (bx - ax, by - ay);
        let len2 = (ux * ux + uy * uy).max(1e-12);
        self.shade(bbox, color, |px, py| {
            let t = (((px - ax) * ux + (py - ay) * uy) / len2).clamp(0.0, 1.0);
            let d = (px - ax - t * ux).hypot(py - ay - t * uy);
            (w * 0.5 + 0.5 - d).clamp(0.0, 1.0)
        });
    }

    /// `s` in the ink colour at scale 1 with its top-left corner at (x, y).
    fn text(&mut self, x: u32, y: u32, s: &str) {
        draw_text(&mut self.0, s, x, y, 1, INK);
    }

    /// `s` in `color` with a black outline, readable over the lobe.
    fn text_outlined(&mut self, s: &str, x: u32, y: u32, color: Rgb) {
        for (dx, dy) in [(-1i32, 0i32), (1, 0), (0, -1), (0, 1)] {
            let (ox, oy) = (x.saturating_add_signed(dx), y.saturating_add_signed(dy));
            draw_text(&mut self.0, s, ox, oy, 1, Rgb::ZERO);
        }
        draw_text(&mut self.0, s, x, y, 1, color);
    }
}
