//! Level of detail by footprint (`integrator.lod`): far away, where each pixel covers many
//! squares of a checker, `"auto"` at a few samples per pixel has the mean of `"off"` at many
//! and a lower error; up close the two agree within noise.

use crate::common::{render_file, write};
use lustre::film::Image;
use lustre::math::Rgb;

/// A lambert plane under a uniform sky, textured with a checker of `count` squares per unit
/// of uv, seen from `origin` towards `target`.
fn checker_scene(lod: &str, count: u32, origin: &str, target: &str) -> String {
    format!(
        r#"return {{
  film = {{ width = 64, height = 32, filter = "box" }},
  camera = {{ origin = {origin}, target = {target}, up = {{0, 1, 0}}, fov = 50 }},
  integrator = {{ type = "path", max_depth = 2, lod = "{lod}" }},
  lights = {{ {{ type = "constant", radiance = {{1, 1, 1}} }} }},
  materials = {{ floor = {{ type = "lambert",
    reflectance = {{ type = "checker", count = {count}, a = 0.9, b = 0.05 }} }} }},
  shapes = {{ {{ type = "rectangle", to_world = {{ {{scale = 50}}, {{rotate = {{1, 0, 0, -90}}}} }},
              material = "floor" }} }},
}}"#
    )
}

fn render(text: &str, spp: u32) -> Image {
    let dir = tempfile::tempdir().unwrap();
    let path = write(dir.path(), "scene.lua", text);
    render_file(&path, spp, 7, 2).0
}

/// Mean of the rows `rows` of an image.
fn mean(img: &Image, rows: std::ops::Range<u32>) -> Rgb {
    let w = img.width;
    let px: Vec<Rgb> = rows
        .flat_map(|y| (0..w).map(move |x| (y * w + x) as usize))
        .map(|i| img.pixels[i])
        .collect();
    px.iter().copied().sum::<Rgb>() / px.len() as f32
}

/// Mean squared error of rows `rows` of `a` against `b`.
fn mse(a: &Image, b: &Image, rows: std::ops::Range<u32>) -> f64 {
    let w = a.width;
    let mut s = 0.0f64;
    let mut n = 0;
    for y in rows {
        for x in 0..w {
            let i = (y * w + x) as usize;
            s += (a.pixels[i] - b.pixels[i]).length_squared() as f64;
            n += 1;
        }
    }
    s / n as f64
}

#[test]
fn far_away_auto_has_the_mean_of_off_and_a_lower_error() {
    // The plane below the horizon fills rows 16…31; rows 17…23 are the far cloth, where a
    // pixel covers dozens of squares.
    let (origin, target) = ("{0, 1, 6}", "{0, 0.6, -10}");
    let reference = render(&checker_scene("off", 400, origin, target), 1024);
    let auto = render(&checker_scene("auto", 400, origin, target), 4);
    let off = render(&checker_scene("off", 400, origin, target), 4);
    let far = 17..24;
    let (ma, mr) = (mean(&auto, far.clone()), mean(&reference, far.clone()));
    let ratio = ma / mr;
    assert!(
        (ratio - Rgb::ONE).abs().max_element() < 0.01,
        "far mean: auto {ma} vs reference {mr}"
    );
    // Per 8-pixel block of the far rows the means agree too (no drift along the horizon).
    for bx in 0..8 {
        let block = |img: &Image| {
            let mut s = Rgb::ZERO;
            for y in far.clone() {
                for x in bx * 8..bx * 8 + 8 {
                    s += img.pixels[(y * img.width + x) as usize];
                }
            }
            s
        };
        let (a, r) = (block(&auto), block(&reference));
        assert!(
            (a / r - Rgb::ONE).abs().max_element() < 0.05,
            "block {bx}: {a} vs {r}"
        );
    }
    let (ea, eo) = (
        mse(&auto, &reference, far.clone()),
        mse(&off, &reference, far),
    );
    assert!(ea * 4.0 < eo, "far error: auto {ea} vs off {eo}");
}

#[test]
fn up_close_auto_and_off_agree() {
    // Squares of 0.5 m seen from 1.5 m: each spans many pixels.
    let (origin, target) = ("{0, 1.5, 0}", "{0, 0, -0.5}");
    let auto = render(&checker_scene("auto", 1, origin, target), 64);
    let off = render(&checker_scene("off", 1, origin, target), 64);
    let all = 0..32;
    let (ma, mo) = (mean(&auto, all.clone()), mean(&off, all.clone()));
    assert!(
        (ma / mo - Rgb::ONE).abs().max_element() < 0.01,
        "{ma} vs {mo}"
    );
    // Pixel by pixel within the noise of 64 samples (the edges of squares included).
    assert!(mse(&auto, &off, all) < 1e-3);
}
