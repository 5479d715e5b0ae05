//! Microsurfaces: analytic properties of every built-in (grating spectrum, Gaussian ensemble
//! statistics, fractal rms and spectral slope, thread and weave geometry), image round trips, Lua
//! functions equal to the built-ins, the λ/4 spacing check, error messages with key paths, and
//! exact periodicity (sampling at n and 2n agrees on the common points).

use crate::common;
use common::write;
use lustre::film::{output, Image};
use lustre::math::Rgb;
use lustre::microsurface::{read, Grid, HeightField, Sampled};
use lustre::params::lua_fn::{LuaContext, Origin};
use lustre::params::value::Value;
use lustre::params::Params;
use lustre::script::{Sandbox, SandboxOptions, DEFAULT_TIME_LIMIT};
use num_complex::Complex64;
use std::f64::consts::TAU;
use std::path::Path;
use std::sync::Arc;

/// The material bag `materials.m` of a scene whose materials table is `{ m = { microsurface =
/// <lua> } }`, run from `dir` (so Lua functions get a real context, as in a loaded scene).
fn material_bag(dir: &Path, lua: &str) -> Params {
    let text = format!("return {{ materials = {{ m = {{ microsurface = {lua} }} }} }}");
    let path = write(dir, "scene.lua", &text);
    let sb = Sandbox::new(SandboxOptions::for_scene(&path)).unwrap();
    let ret = sb.run_file(&path).unwrap_or_else(|e| panic!("{e}"));
    let Some(Value::Table(mut root)) = Value::from_lua(ret, "").unwrap() else {
        panic!("not a table")
    };
    let Some(Value::Table(mut mats)) = root.remove("materials") else {
        panic!()
    };
    let m = mats.remove("m").unwrap();
    let origin = Origin {
        scene: path.clone(),
        overrides: vec![],
        time_limit: DEFAULT_TIME_LIMIT,
        key_path: String::new(),
        params: vec![],
    };
    let ctx = Arc::new(LuaContext::new(sb, origin, Default::default()));
    Params::from_value("scene.lua", "materials.m", m)
        .unwrap()
        .with_dir(dir)
        .with_lua(Some(ctx))
}

/// Reads `materials.m.microsurface = <lua>` for a shortest wavelength `lambda`.
fn try_surface(lua: &str, lambda: f64) -> anyhow::Result<Sampled> {
    let dir = tempfile::tempdir().unwrap();
    try_surface_in(dir.path(), lua, lambda)
}

fn try_surface_in(dir: &Path, lua: &str, lambda: f64) -> anyhow::Result<Sampled> {
    let mut p = material_bag(dir, lua);
    let s = read(&mut p, "microsurface", lambda)?;
    p.finish()?;
    Ok(s)
}

pub(crate) fn surface(lua: &str, lambda: f64) -> Sampled {
    try_surface(lua, lambda).unwrap_or_else(|e| panic!("{lua}: {e:#}"))
}

pub(crate) fn error(lua: &str, lambda: f64) -> String {
    match try_surface(lua, lambda) {
        Ok(_) => panic!("{lua}: expected an error"),
        Err(e) => format!("{e:#}"),
    }
}

/// The 2D DFT divided by the sample count: `H[q][p] = Σ h[j][i] e^{−2πi(p i + q j)/n} / n²`.
fn dft(f: &HeightField) -> Vec<Complex64> {
    let n = f.n;
    let mut data: Vec<Complex64> = f.h.iter().map(|&h| Complex64::new(h, 0.0)).collect();
    let fft = rustfft::FftPlanner::<f64>::new().plan_fft_forward(n);
    fft.process(&mut data);
    let mut t = vec![Complex64::new(0.0, 0.0); n * n];
    for j in 0..n {
        for i in 0..n {
            t[i * n + j] = data[j * n + i];
        }
    }
    fft.process(&mut t);
    let s = 1.0 / (n * n) as f64;
    (0..n * n)
        .map(|k| t[(k % n) * n + k / n] * s)
        .collect::<Vec<_>>()
}

fn bin(n: usize, m: i64, q: i64) -> usize {
    (m.rem_euclid(n as i64) + q.rem_euclid(n as i64) * n as i64) as usize
}

#[test]
fn grating_heights_and_spectrum() {
    let a = 0.1;
    // (angle, period, lattice vectors carrying a/2, crossed)
    let l = 32.0;
    let tilted = (2.0f64).atan2(4.0).to_degrees();
    let cases = [
        (0.0, 4.0, vec![(8, 0)], false),
        (90.0, 4.0, vec![(0, 8)], false),
        (tilted, l / 20f64.sqrt(), vec![(4, 2)], false),
        (0.0, 8.0, vec![(4, 0), (0, 4)], true),
        (tilted, l / 20f64.sqrt(), vec![(4, 2), (-2, 4)], true),
    ];
    for (angle, period, vectors, crossed) in cases {
        let s = surface(
            &format!(
                "{{ type = 'grating', amplitude = {a}, period = {period}, angle = {angle}, \
                 crossed = {crossed}, size = {l}, resolution = 64 }}"
            ),
            2.0,
        );
        let f = &s.heights;
        assert_eq!((f.n, f.size), (64, l));
        // Heights equal a·cos(2π x′/period) at the grid points.
        let (c, sn) = (angle.to_radians().cos(), angle.to_radians().sin());
        for j in 0..f.n {
            for i in 0..f.n {
                let (x, y) = (i as f64 * f.spacing(), j as f64 * f.spacing());
                let mut want = a * (TAU * (x * c + y * sn) / period).cos();
                if crossed {
                    want += a * (TAU * (-x * sn + y * c) / period).cos();
                }
                let got = f.h[j * f.n + i];
                assert!(
                    (got - want).abs() < 1e-12,
                    "{angle}°: ({i}, {j}): {got} vs {want}"
                );
            }
        }
        // Exactly the bins ±(m, n) are nonzero, each of magnitude a/2.
        let spec = dft(f);
        let mut expected = vec![false; f.n * f.n];
        for (m, q) in &vectors {
            expected[bin(f.n, *m, *q)] = true;
            expected[bin(f.n, -m, -q)] = true;
        }
        for (k, z) in spec.iter().enumerate() {
            if expected[k] {
                assert!((z.norm() - a / 2.0).abs() < 1e-12, "bin {k}: {z}");
            } else {
                assert!(
                    z.norm() < 1e-12,
                    "{angle}° crossed={crossed}: bin {k} = {z}"
                );
            }
        }
    }
}

#[test]
fn grating_snapping() {
    // 3.98 µm snaps to 32/8 = 4 µm (0.5%): the heights are those of period 4.
    let s = surface(
        "{ type = 'grating', amplitude = 0.1, period = 3.98, size = 32, resolution = 64 }",
        2.0,
    );
    let g = surface(
        "{ type = 'grating', amplitude = 0.1, period = 4, size = 32, resolution = 64 }",
        2.0,
    );
    assert_eq!(s.heights, g.heights);
    // 5 µm does not fit 32 µm: 6.4 periods.
    let e = error(
        "{ type = 'grating', amplitude = 0.1, period = 5, size = 32, resolution = 64 }",
        2.0,
    );
    assert!(e.contains("materials.m.microsurface.period"), "{e}");
    assert!(e.contains("multiple of the period"), "{e}");
    assert!(e.contains("a patch size of 30 µm fits"), "{e}");
    // 45° needs a size with both components near whole numbers of periods.
    let e = error(
        "{ type = 'grating', amplitude = 0.1, period = 4, angle = 45, size = 32, resolution = 64 }",
        2.0,
    );
    assert!(e.contains("a patch size of 33.94 µm fits"), "{e}");
    // Too fine for the grid.
    let e = error(
        "{ type = 'grating', amplitude = 0.1, period = 1, size = 32, resolution = 64, \
         check_spacing = false }",
        0.5,
    );
    assert!(
        e.contains("not resolved") && e.contains("resolution > 64"),
        "{e}"
    );
}

pub(crate) fn sample_variance(f: &HeightField) -> f64 {
    f.rms().powi(2)
}

/// The periodic sample autocovariance at a lag of `k` grid steps, averaged over x and y.
fn autocovariance(f: &HeightField, k: isize) -> f64 {
    let m = f.mean();
    let n = f.n as isize;
    let mut s = 0.0;
    for j in 0..n {
        for i in 0..n {
            let h = f.get(i, j) - m;
            s += h * (f.get(i + k, j) - m) + h * (f.get(i, j + k) - m);
        }
    }
    s / (2 * n * n) as f64
}

#[test]
fn gaussian_ensemble_statistics() {
    let (sigma, t, l, n) = (0.1, 1.0, 32.0, 128);
    let seeds = 32;
    let (mut var, mut cov) = (0.0, 0.0);
    let mut first: Option<HeightField> = None;
    for seed in 1..=seeds {
        let s = surface(
            &format!(
                "{{ type = 'gaussian', sigma = {sigma}, correlation = {t}, seed = {seed}, \
                 size = {l}, resolution = {n} }}"
            ),
            1.0,
        );
        let f = s.heights;
        assert!(f.mean().abs() < 1e-12, "the DC term is removed");
        var += sample_variance(&f);
        cov += autocovariance(&f, (t / f.spacing()).round() as isize);
        if seed == 1 {
            first = Some(f);
        } else {
            assert_ne!(
                first.as_ref().unwrap().h,
                f.h,
                "seeds give different surfaces"
            );
        }
    }
    var /= seeds as f64;
    cov /= seeds as f64;
    let s2 = sigma * sigma;
    // The DC share π T²/size² (0.3%) is missing from the sample variance by construction.
    assert!((var / s2 - 1.0).abs() < 0.03, "variance {var} vs σ² = {s2}");
    let want = s2 / std::f64::consts::E;
    assert!(
        (cov / want - 1.0).abs() < 0.05,
        "C(T) = {cov} vs σ²/e = {want}"
    );
    // Deterministic for a seed; realizations differ and realization 0 is the sample.
    let again = surface(
        "{ type = 'gaussian', sigma = 0.1, correlation = 1, size = 32, resolution = 128 }",
        1.0,
    );
    assert_eq!(&again.heights, first.as_ref().unwrap());
    assert!(again.surface.is_random());
    let grid = again.grid;
    assert_eq!(again.surface.realization(grid, 0).unwrap(), again.heights);
    assert_ne!(again.surface.realization(grid, 1).unwrap(), again.heights);
}

#[test]
fn gaussian_resolution_and_patch_errors() {
    let e = error(
        "{ type = 'gaussian', sigma = 0.1, correlation = 0.4, size = 32, resolution = 64, \
         check_spacing = false }",
        1.0,
    );
    assert!(
        e.contains("materials.m.microsurface.correlation") && e.contains("resolution ≥ 160"),
        "{e}"
    );
    let e = error(
        "{ type = 'gaussian', sigma = 0.1, correlation = 5, size = 32, resolution = 64 }",
        2.0,
    );
    assert!(e.contains("too small") && e.contains("8 T = 40 µm"), "{e}");
}

/// Least-squares slope of log |H|² against log |k| over the bins with `lo ≤ |k| ≤ hi`.
fn spectral_slope(f: &HeightField, lo: f64, hi: f64) -> f64 {
    let n = f.n as i64;
    let spec = dft(f);
    let (mut sx, mut sy, mut sxx, mut sxy, mut c) = (0.0, 0.0, 0.0, 0.0, 0.0);
    for q in -n / 2 + 1..n / 2 {
        for m in -n / 2 + 1..n / 2 {
            let k = ((m * m + q * q) as f64).sqrt();
            if k < lo || k > hi {
                continue;
            }
            let (x, y) = (k.ln(), spec[bin(f.n, m, q)].norm_sqr().ln());
            sx += x;
            sy += y;
            sxx += x * x;
            sxy += x * y;
            c += 1.0;
        }
    }
    (c * sxy - sx * sy) / (c * sxx - sx * sx)
}

#[test]
fn fractal_rms_and_spectral_slope() {
    for alpha in [1.0, 2.0, 3.5] {
        let s = surface(
            &format!(
                "{{ type = 'fractal', rms = 0.05, alpha = {alpha}, seed = 3, size = 32, \
                 resolution = 64 }}"
            ),
            2.0,
        );
        let f = &s.heights;
        assert!((f.rms() / 0.05 - 1.0).abs() < 1e-12, "rms {}", f.rms());
        assert!(f.mean().abs() < 1e-14);
        let slope = spectral_slope(f, 1.0, 30.0);
        assert!((slope + alpha).abs() < 1e-6, "α = {alpha}: slope {slope}");
    }
    // A cutoff removes the shorter wavelengths.
    let s = surface(
        "{ type = 'fractal', rms = 0.05, cutoff = 2, size = 32, resolution = 64 }",
        2.0,
    );
    let spec = dft(&s.heights);
    assert!(spec[bin(64, 17, 0)].norm() < 1e-15 && spec[bin(64, 16, 0)].norm() > 1e-6);
    for (bad, what) in [
        ("alpha = 6", "a number in (0, 6); got 6"),
        ("alpha = 0", "a number in (0, 6); got 0"),
        ("cutoff = 0.5, check_spacing = false", "resolution ≥ 128"),
    ] {
        let e = error(
            &format!("{{ type = 'fractal', rms = 0.05, {bad}, size = 32, resolution = 64 }}"),
            2.0,
        );
        assert!(e.contains(what), "{bad}: {e}");
    }
}

#[test]
fn parallel_threads() {
    // r = 2, spacing 5 on a 40 µm patch: 8 threads, axes at y = 5k, grid spacing 0.25.
    let s = surface(
        "{ type = 'threads', radius = 2, spacing = 5, size = 40, resolution = 160 }",
        1.0,
    );
    let f = &s.heights;
    let max = f.h.iter().cloned().fold(f64::MIN, f64::max);
    assert!((max - 2.0).abs() < 1e-12, "{max}");
    for j in 0..f.n {
        let y = j as f64 * f.spacing();
        let d = (y - 5.0 * (y / 5.0).round()).abs();
        let want = if d < 2.0 { (4.0 - d * d).sqrt() } else { 0.0 };
        for i in 0..f.n {
            assert!((f.h[j * f.n + i] - want).abs() < 1e-12, "({i}, {j})");
        }
        if j % 20 == 0 {
            assert!((f.h[j * f.n] - 2.0).abs() < 1e-12, "on an axis");
        }
        if j % 20 == 10 {
            assert_eq!(f.h[j * f.n], 0.0, "midway between threads");
        }
    }
    // Overlapping threads (r < spacing < 2r) are fine; the spacing is snapped within 1%.
    surface(
        "{ type = 'threads', radius = 2, spacing = 3.35, size = 40, resolution = 160 }",
        1.0,
    );
    let e = error(
        "{ type = 'threads', radius = 2, spacing = 6, size = 40, resolution = 160 }",
        1.0,
    );
    assert!(
        e.contains("materials.m.microsurface.spacing") && e.contains("multiple of 6 µm"),
        "{e}"
    );
    let e = error(
        "{ type = 'threads', radius = 2, spacing = 1.5, size = 40, resolution = 160 }",
        1.0,
    );
    assert!(e.contains("less than the radius"), "{e}");
    let e = error(
        "{ type = 'threads', radius = 2, spacing = 5, crimp = 1, size = 40, resolution = 160 }",
        1.0,
    );
    assert!(e.contains("woven = true"), "{e}");
}

#[test]
fn woven_threads_alternate_over_and_under() {
    let (r, d) = (2.0, 5.0);
    let s = surface(
        "{ type = 'threads', radius = 2, spacing = 5, woven = true, size = 40, resolution = 160 }",
        1.0,
    );
    let f = &s.heights;
    let step = (d / f.spacing()) as isize; // 20 grid steps per thread
                                           // Just beyond the edge of the crossing thread (1.125 r from the crossing): the thread on top
                                           // is still high there while the one below has dived.
    let off = (1.1 * r / f.spacing()).round() as isize;
    // With crimp 1 the top of a crossing is 2r + r.
    let max = f.h.iter().cloned().fold(f64::MIN, f64::max);
    assert!((max - 3.0 * r).abs() < 1e-12, "{max}");
    for k in 0..8 {
        for l in 0..8 {
            let (i, j) = (l * step, k * step);
            assert!((f.get(i, j) - 3.0 * r).abs() < 1e-12, "crossing top");
            // Along the warp (x) vs along the weft (y), on each thread's axis.
            let along_x = f.get(i + off, j);
            let along_y = f.get(i, j + off);
            if (k + l) % 2 == 0 {
                assert!(along_x > along_y + 0.5, "warp {k} over weft {l}");
            } else {
                assert!(along_y > along_x + 0.5, "weft {l} over warp {k}");
            }
            // Both directions present: midway between crossings, on each thread's axis, the
            // thread is at mid height (A + r) and nothing else covers it.
            assert!((f.get(i + step / 2, j) - 2.0 * r).abs() < 1e-12, "warp {k}");
            assert!((f.get(i, j + step / 2) - 2.0 * r).abs() < 1e-12, "weft {l}");
            // Holes between threads (spacing > 2r) are at the floor.
            assert_eq!(f.get(i + step / 2, j + step / 2), 0.0);
        }
    }
    // An odd thread count cannot alternate: 40 / 8 = 5 threads.
    let e = error(
        "{ type = 'threads', radius = 2, spacing = 8, woven = true, size = 40, resolution = 160 }",
        1.0,
    );
    assert!(e.contains("even number"), "{e}");
}

#[test]
fn image_height_maps_round_trip() {
    let dir = tempfile::tempdir().unwrap();
    let (w, h) = (16usize, 8usize);
    let value = |c: usize, r: usize| (c as f32 * 0.25 + r as f32 * 0.5).sin() + 1.5;
    let img = Image {
        width: w as u32,
        height: h as u32,
        pixels: (0..w * h)
            .map(|k| Rgb::new(value(k % w, k / w), 9.0, 9.0))
            .collect(),
    };
    output::write(&img, &dir.path().join("h.exr")).unwrap();
    // A 16 × 16 grid over a 16 × 8 image: columns taken exactly, rows interpolated halfway.
    let s = try_surface_in(
        dir.path(),
        "{ type = 'image', file = 'h.exr', height = 0.2, size = 16, resolution = 16 }",
        4.0,
    )
    .unwrap();
    let f = &s.heights;
    for j in 0..16 {
        for i in 0..16 {
            // Grid row j is image row h − 1 − j/2 (bottom row first), halfway at odd j.
            let px = |jj: usize| 0.2 * value(i, (h - 1) - (jj / 2) % h) as f64;
            let want = if j % 2 == 0 {
                px(j)
            } else {
                0.5 * (px(j - 1) + px(j + 1))
            };
            assert!(
                (f.h[j * 16 + i] - want).abs() < 1e-6,
                "({i}, {j}): {} vs {want}",
                f.h[j * 16 + i]
            );
        }
    }
    // A PNG holds raw values (no sRGB decoding), 8 or 16 bits.
    let raw: Vec<u8> = (0..4 * 4).map(|k| (k * 16) as u8).collect();
    image::save_buffer(dir.path().join("h.png"), &raw, 4, 4, image::ColorType::L8).unwrap();
    let s = try_surface_in(
        dir.path(),
        "{ type = 'image', file = 'h.png', height = 2, size = 4, resolution = 4 }",
        4.0,
    )
    .unwrap();
    for j in 0..4 {
        for i in 0..4 {
            let want = 2.0 * raw[(3 - j) * 4 + i] as f64 / 255.0;
            assert!((s.heights.h[j * 4 + i] - want).abs() < 1e-12);
        }
    }
    let e = try_surface_in(dir.path(), "{ type = 'image', file = 'nope.exr' }", 1.0)
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("materials.m.microsurface.file: file \"nope.exr\" not found"),
        "{e}"
    );
}

#[test]
fn lua_functions_equal_the_builtin() {
    let builtin = surface(
        "{ type = 'grating', amplitude = 0.1, period = 4, size = 32, resolution = 64 }",
        2.0,
    );
    let f = "function(x, y) return 0.1 * math.cos(2 * math.pi * x / 4) end";
    for lua in [
        format!("{{ fn = {f}, size = 32, resolution = 64 }}"),
        format!("{{ type = 'lua', fn = {f}, size = 32, resolution = 64 }}"),
    ] {
        let s = surface(&lua, 2.0);
        assert_eq!(s.kind, "lua");
        for (a, b) in s.heights.h.iter().zip(&builtin.heights.h) {
            assert!((a - b).abs() < 1e-12, "{a} vs {b}");
        }
    }
    // The bare function takes the default size and resolution.
    let s = surface(f, 1.0);
    assert_eq!(s.grid, Grid { n: 128, size: 32.0 });
    // Grid points, not texel centres: h(0, 0) is the first sample.
    let s = surface("{ fn = function(x, y) return math.sin(2 * math.pi * (x + 2 * y) / 8) end, size = 8, resolution = 16 }", 2.0);
    for j in 0..16 {
        for i in 0..16 {
            let want = (TAU * (i as f64 + 2.0 * j as f64) / 16.0).sin();
            assert!((s.heights.h[j * 16 + i] - want).abs() < 1e-12);
        }
    }
}

#[test]
fn lua_errors_name_the_key_path_and_point() {
    let e = error(
        "{ fn = function(x, y) if x > 3 then return 0 / 0 end return 0 end, size = 8, resolution = 16 }",
        2.0,
    );
    assert!(
        e.contains("scene.lua: materials.m.microsurface.fn: at (x, y) = (3.5, 0) µm")
            && e.contains("finite")
            && e.contains("line 1"),
        "{e}"
    );
    let e = error("function(x, y) return 'high' end", 1.0);
    assert!(
        e.contains("materials.m.microsurface: at (x, y) = (0, 0) µm") && e.contains("string"),
        "{e}"
    );
    // Not periodic: a ramp.
    let ramp = "function(x, y) return 0.01 * x end";
    let e = error(
        &format!("{{ fn = {ramp}, size = 8, resolution = 16 }}"),
        2.0,
    );
    assert!(
        e.contains("does not tile the patch") && e.contains("check_periodic"),
        "{e}"
    );
    surface(
        &format!("{{ fn = {ramp}, size = 8, resolution = 16, check_periodic = false }}"),
        2.0,
    );
}

#[test]
fn spacing_check_and_override() {
    let g = "type = 'grating', amplitude = 0.1, period = 4, size = 32";
    let e = error(&format!("{{ {g}, resolution = 64 }}"), 0.45);
    assert!(
        e.starts_with("scene.lua: materials.m.microsurface.resolution: a grid spacing of 0.5 µm")
            && e.contains("λ/4 = 0.1125 µm")
            && e.contains("resolution ≥ 285")
            && e.contains("the default is 288")
            && e.contains("check_spacing = false"),
        "{e}"
    );
    let s = surface(
        &format!("{{ {g}, resolution = 64, check_spacing = false }}"),
        0.45,
    );
    assert_eq!(s.grid.n, 64);
    let s = surface(&format!("{{ {g} }}"), 0.45);
    assert_eq!(s.grid, Grid { n: 288, size: 32.0 });
    assert!(s.heights.spacing() <= 0.45 / 4.0);
}

#[test]
fn errors_name_the_key_path_and_suggest_names() {
    let e = error("{ type = 'gaussian', sigma = -1, correlation = 1 }", 1.0);
    assert_eq!(
        e,
        "scene.lua: materials.m.microsurface.sigma: σ, the rms height in µm, a number > 0; got -1"
    );
    let e = error("{ type = 'gausian', sigma = 0.1, correlation = 1 }", 1.0);
    assert!(
        e.contains("materials.m.microsurface.type: unknown microsurface type \"gausian\"; did you mean \"gaussian\""),
        "{e}"
    );
    let e = error("{ type = 'gaussian', sigma = 0.1, corelation = 1 }", 1.0);
    assert!(
        e.contains("unknown key; did you mean \"correlation\"")
            && e.contains("a number > 0, or a list {Tx, Ty} of 2 numbers; missing"),
        "{e}"
    );
    let e = error(
        "{ type = 'gaussian', sigma = 0.1, correlation = 1, sede = 2 }",
        1.0,
    );
    assert!(
        e.contains("microsurface.sede: unknown key; did you mean \"seed\""),
        "{e}"
    );
    let e = error("42", 1.0);
    assert!(e.contains("expected a microsurface"), "{e}");
    let s = surface("'flat'", 1.0);
    assert!(s.heights.h.iter().all(|h| *h == 0.0));
}

#[test]
fn every_surface_is_periodic_across_resolutions() {
    let dir = tempfile::tempdir().unwrap();
    let img = Image {
        width: 8,
        height: 8,
        pixels: (0..64)
            .map(|k| Rgb::splat(((k * 37) % 64) as f32 / 64.0))
            .collect(),
    };
    output::write(&img, &dir.path().join("h.exr")).unwrap();
    for lua in [
        "{ type = 'flat', size = 16, resolution = 32 }",
        "{ type = 'grating', amplitude = 0.1, period = 7.155, angle = 26.565, crossed = true, size = 32, resolution = 32 }",
        "{ type = 'gaussian', sigma = 0.1, correlation = 2, size = 32, resolution = 32 }",
        "{ type = 'fractal', rms = 0.1, alpha = 3, cutoff = 4, size = 32, resolution = 32 }",
        "{ type = 'threads', radius = 2, spacing = 5, size = 40, resolution = 40 }",
        "{ type = 'threads', radius = 2, spacing = 4, woven = true, crimp = 0.5, size = 32, resolution = 32 }",
        "{ type = 'image', file = 'h.exr', height = 0.3, size = 8, resolution = 16 }",
        "{ fn = function(x, y) return math.cos(2 * math.pi * x / 16) * math.sin(2 * math.pi * y / 8) end, size = 16, resolution = 32 }",
    ] {
        let s = try_surface_in(dir.path(), lua, 4.0).unwrap_or_else(|e| panic!("{lua}: {e:#}"));
        let n = s.grid.n;
        let fine = s
            .surface
            .sample(Grid {
                n: 2 * n,
                size: s.grid.size,
            })
            .unwrap();
        let scale = 1e-12 * (1.0 + s.heights.max_deviation());
        for j in 0..n {
            for i in 0..n {
                let (a, b) = (s.heights.h[j * n + i], fine.h[2 * j * 2 * n + 2 * i]);
                assert!((a - b).abs() <= scale, "{lua}: ({i}, {j}): {a} vs {b}");
            }
        }
    }
}
