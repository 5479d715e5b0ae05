//! The `measured` plugin (RGL `.bsdf` files): files written by our own writer from analytic GGX
//! models (tables computed from the analytic NDF the way the RGL pipeline computes them) read
//! back field for field, evaluate like the model they came from, conserve the same energy, sample
//! their own density (χ²), stay anisotropic under a frame map, and broken files are load errors
//! that name the file.

use crate::common;
use common::write;
use lustre::brdf::check::{
    chi2_test_with, direction, sanity_check, weight_matches_eval, white_furnace, Chi2Config, Pcg32,
};
use lustre::brdf::measured::data::{Colors, Rgl};
use lustre::brdf::measured::synth::{self, Layout};
use lustre::brdf::measured::tensor::{Field, TensorFile};
use lustre::brdf::measured::Measured;
use lustre::brdf::microfacet::{Distribution, Microfacet, Shadowing};
use lustre::brdf::{Brdf, BrdfRef, BRDFS};
use lustre::load::{load, LoadOptions};
use lustre::math::{Rgb, Vec2, Vec3};
use lustre::params::value::Value;
use lustre::params::Params;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::sync::OnceLock;

/// χ² tests run by this file, for the Šidák correction.
const CHI2_TESTS: usize = 7;

/// The reflectance of every test model: coloured, so the channels are checked apart.
const COLOR: [f32; 3] = [0.9, 0.6, 0.3];

fn ggx(au: f64, av: f64) -> Microfacet {
    Microfacet::new(
        Distribution::Ggx,
        Shadowing::Separable,
        au,
        av,
        Rgb::from_array(COLOR),
    )
}

/// The folder the synthesized files live in for the whole test process.
fn dir() -> &'static Path {
    static DIR: OnceLock<tempfile::TempDir> = OnceLock::new();
    DIR.get_or_init(|| tempfile::tempdir().unwrap()).path()
}

fn iso_layout() -> Layout {
    Layout {
        isotropic: true,
        theta_i: 24,
        ..Layout::default()
    }
}

fn aniso_layout() -> Layout {
    Layout {
        theta_i: 12,
        phi_i: 25,
        ..Layout::default()
    }
}

/// Writes (once) a file synthesized from `mf` and returns its path.
fn file(name: &str, mf: &Microfacet, layout: &Layout) -> PathBuf {
    static LOCK: std::sync::Mutex<()> = std::sync::Mutex::new(());
    let _g = LOCK.lock().unwrap_or_else(|e| e.into_inner());
    let path = dir().join(name);
    if !path.exists() {
        synth::from_microfacet(mf, layout)
            .to_tensor()
            .write(&path)
            .unwrap();
    }
    path
}

fn iso_file() -> PathBuf {
    file("iso.bsdf", &ggx(0.3, 0.3), &iso_layout())
}

fn aniso_file() -> PathBuf {
    file("aniso.bsdf", &ggx(0.15, 0.4), &aniso_layout())
}

/// The material of `filename` in `dir()`, built through the registry like a scene would.
fn measured(filename: &Path) -> anyhow::Result<BrdfRef> {
    let map: BTreeMap<String, Value> = [
        ("type".to_string(), Value::Str("measured".into())),
        (
            "filename".to_string(),
            Value::Str(filename.file_name().unwrap().to_string_lossy().into_owned()),
        ),
    ]
    .into_iter()
    .collect();
    let mut p = Params::new("scene.lua", "materials.x", map).with_dir(dir());
    BRDFS.build(&mut p, None)
}

/// Relative errors of the measured eval against the model at random pairs with both directions
/// at most `max_deg` from the normal, over the pairs where the model's value is at least 2 % of
/// its peak for that wi: (median, 95th percentile, max) over the channels.
fn eval_errors(brdf: &dyn Brdf, model: &dyn Brdf, max_deg: f32, seed: u64) -> (f32, f32, f32) {
    let mut rng = Pcg32::new(seed, 3);
    let cos_max = max_deg.to_radians().cos();
    let mut errs = Vec::new();
    while errs.len() < 3000 {
        let wi = rng.hemisphere();
        if wi.z < cos_max {
            continue;
        }
        let peak = model
            .eval(wi, Vec3::new(-wi.x, -wi.y, wi.z), Vec2::ZERO)
            .max_element();
        for _ in 0..20 {
            let wo = rng.hemisphere();
            if wo.z < cos_max {
                continue;
            }
            let want = model.eval(wi, wo, Vec2::ZERO);
            if want.max_element() < 0.02 * peak {
                continue;
            }
            let got = brdf.eval(wi, wo, Vec2::ZERO);
            for c in 0..3 {
                errs.push((got[c] - want[c]).abs() / want[c]);
            }
        }
    }
    errs.sort_by(f32::total_cmp);
    let q = |p: f64| errs[((errs.len() - 1) as f64 * p) as usize];
    (q(0.5), q(0.95), q(1.0))
}

/// The largest relative difference |f(a, b) − f(b, a)| / max over pairs within `max_deg` of
/// the normal whose values are at least 2 % of the model's peak for a.
fn reciprocity_error(brdf: &dyn Brdf, model: &dyn Brdf, max_deg: f32, seed: u64) -> f32 {
    let mut rng = Pcg32::new(seed, 5);
    let cos_max = max_deg.to_radians().cos();
    let mut worst = 0.0f32;
    for _ in 0..20_000 {
        let (a, b) = (rng.hemisphere(), rng.hemisphere());
        if a.z < cos_max || b.z < cos_max {
            continue;
        }
        let peak = model
            .eval(a, Vec3::new(-a.x, -a.y, a.z), Vec2::ZERO)
            .max_element();
        if model.eval(a, b, Vec2::ZERO).max_element() < 0.02 * peak {
            continue;
        }
        let (fab, fba) = (brdf.eval(a, b, Vec2::ZERO), brdf.eval(b, a, Vec2::ZERO));
        for c in 0..3 {
            worst = worst.max((fab[c] - fba[c]).abs() / fab[c].max(fba[c]));
        }
    }
    worst
}

#[test]
fn files_round_trip_field_for_field() {
    let small = Layout {
        theta_i: 3,
        phi_i: 4,
        vndf: 6,
        n: 5,
        ndf: 7,
        quadrature: 32,
        ..Layout::default()
    };
    let rgl = synth::from_microfacet(&ggx(0.2, 0.5), &small);
    let t = rgl.to_tensor();
    let names: Vec<&str> = t.fields.iter().map(|(n, _)| n.as_str()).collect();
    assert_eq!(
        names,
        [
            "description",
            "jacobian",
            "theta_i",
            "phi_i",
            "ndf",
            "sigma",
            "vndf",
            "luminance",
            "rgb"
        ]
    );
    assert_eq!(t.get("vndf").unwrap().shape, [4, 3, 6, 6]);
    assert_eq!(t.get("rgb").unwrap().shape, [4, 3, 3, 5, 5]);
    let path = dir().join("roundtrip.bsdf");
    t.write(&path).unwrap();
    let back = TensorFile::read(&path).unwrap();
    assert_eq!(back, t);
    assert_eq!(Rgl::from_tensor(&back, "roundtrip.bsdf").unwrap(), rgl);
    // A spectral file too.
    let mut spectral = rgl.clone();
    let plane = 25;
    let Colors::Rgb(rgb) = &rgl.colors else {
        unreachable!()
    };
    let values: Vec<f32> = (0..12)
        .flat_map(|s| {
            let g = &rgb[(s * 3 + 1) * plane..(s * 3 + 2) * plane];
            (0..4).flat_map(move |_| g.iter().copied())
        })
        .collect();
    spectral.colors = Colors::Spectral {
        wavelengths: vec![420.0, 500.0, 580.0, 660.0],
        values,
    };
    let t = spectral.to_tensor();
    assert_eq!(t.get("spectra").unwrap().shape, [4, 3, 4, 5, 5]);
    let back = TensorFile::parse(&t.to_bytes(), "s.bsdf").unwrap();
    assert_eq!(Rgl::from_tensor(&back, "s.bsdf").unwrap(), spectral);
    // Flat spectra come out grey, at the spectra's value.
    let grey = spectral.rgb();
    for s in 0..12 {
        for c in 0..3 {
            for k in 0..plane {
                let (got, want) = (grey[(s * 3 + c) * plane + k], rgb[(s * 3 + 1) * plane + k]);
                assert!(
                    (got - want).abs() <= 1e-5 * want.max(1.0),
                    "{got} vs {want}"
                );
            }
        }
    }
}

#[test]
fn isotropic_ggx_evaluates_like_the_model() {
    let b = measured(&iso_file()).unwrap();
    let (median, p95, max) = eval_errors(b.as_ref(), &ggx(0.3, 0.3), 70.0, 1);
    // Measured: 0.13 %, 0.7 %, 2.9 %.
    assert!(
        median < 0.005 && p95 < 0.015 && max < 0.05,
        "relative errors: median {median}, 95 % {p95}, max {max}"
    );
    assert!(!b.needs_frame());
}

#[test]
fn anisotropic_ggx_evaluates_like_the_model() {
    let b = measured(&aniso_file()).unwrap();
    let (median, p95, max) = eval_errors(b.as_ref(), &ggx(0.15, 0.4), 70.0, 2);
    // Measured: 0.6 %, 2.0 %, 5.0 %.
    assert!(
        median < 0.015 && p95 < 0.04 && max < 0.08,
        "relative errors: median {median}, 95 % {p95}, max {max}"
    );
    assert!(b.needs_frame());
}

#[test]
fn white_furnace_energy_matches_the_model() {
    for (b, model) in [
        (measured(&iso_file()).unwrap(), ggx(0.3, 0.3)),
        (measured(&aniso_file()).unwrap(), ggx(0.15, 0.4)),
    ] {
        for (theta, phi) in [(0.0, 0.0), (30.0, 30.0), (60.0, 100.0), (75.0, 200.0)] {
            let wi = direction(theta, phi);
            let got = white_furnace(b.as_ref(), wi, 200_000, 1);
            let want = white_furnace(&model, wi, 200_000, 2);
            // Measured: within 0.002.
            assert!((got - want).abs() < 0.01, "θ = {theta}: {got} vs {want}");
        }
        let a = b.albedo(Vec2::ZERO).max_element() as f64;
        let want = white_furnace(&model, Vec3::Z, 200_000, 3);
        assert!((a - want).abs() < 0.01, "albedo {a} vs {want}");
    }
}

fn chi2(name: &str, b: &dyn Brdf, wi: Vec3, seed: u64) {
    let cfg = Chi2Config {
        samples: 300_000,
        seed,
        ..Chi2Config::default()
    };
    let r = chi2_test_with(b, wi, &cfg);
    assert!(r.passed(CHI2_TESTS), "{name}, wi = {wi}: {}", r.summary());
    let w = weight_matches_eval(b, wi, 20_000, seed);
    assert!(w.is_ok(), "{name}: {w:?}");
}

#[test]
fn sampling_follows_the_pdf() {
    let iso = measured(&iso_file()).unwrap();
    for (k, theta) in [0.0, 45.0, 75.0].into_iter().enumerate() {
        chi2(
            "isotropic",
            iso.as_ref(),
            direction(theta, 30.0),
            10 + k as u64,
        );
    }
    let aniso = measured(&aniso_file()).unwrap();
    for (k, (theta, phi)) in [(0.0, 0.0), (40.0, 30.0), (70.0, 130.0)]
        .into_iter()
        .enumerate()
    {
        chi2(
            "anisotropic",
            aniso.as_ref(),
            direction(theta, phi),
            20 + k as u64,
        );
    }
    let folded = measured(&quarter_file()).unwrap();
    chi2("quarter", folded.as_ref(), direction(50.0, 60.0), 30);
}

#[test]
fn values_are_reciprocal_positive_and_finite() {
    for (b, model) in [
        (measured(&iso_file()).unwrap(), ggx(0.3, 0.3)),
        (measured(&aniso_file()).unwrap(), ggx(0.15, 0.4)),
    ] {
        let r = reciprocity_error(b.as_ref(), &model, 70.0, 4);
        // Measured: 3.1 % (isotropic), 7.2 % (anisotropic): the tables are per incident direction.
        assert!(r < 0.15, "reciprocity error {r}");
        let mut rng = Pcg32::new(9, 9);
        for wi in [
            Vec3::Z,
            direction(89.9, 10.0),
            direction(120.0, 10.0),
            Vec3::new(0.0, 0.0, -1.0),
            Vec3::new(1.0, 0.0, 0.0),
            rng.hemisphere(),
            rng.sphere(),
        ] {
            sanity_check(b.as_ref(), wi, 2000, 5).unwrap();
        }
    }
}

#[test]
fn an_anisotropic_file_stays_anisotropic() {
    let rot = |w: Vec3| Vec3::new(-w.y, w.x, w.z);
    let aniso = measured(&aniso_file()).unwrap();
    let iso = measured(&iso_file()).unwrap();
    // Seen from above, a highlight 30° off the normal along the tangent (αu = 0.15) is far
    // dimmer than along the binormal (αv = 0.4): D differs 8.4 times.
    let (a, b) = (
        aniso.eval(Vec3::Z, direction(30.0, 0.0), Vec2::ZERO).y,
        aniso.eval(Vec3::Z, direction(30.0, 90.0), Vec2::ZERO).y,
    );
    let model = ggx(0.15, 0.4);
    let want = model.eval(Vec3::Z, direction(30.0, 90.0), Vec2::ZERO).y
        / model.eval(Vec3::Z, direction(30.0, 0.0), Vec2::ZERO).y;
    assert!((b / a - want).abs() < 0.05 * want, "{b} / {a} vs {want}");
    // Turning both directions a quarter turn changes the anisotropic file, not the isotropic one.
    let mut rng = Pcg32::new(2, 2);
    let (mut most, mut iso_worst) = (0.0f32, 0.0f32);
    for _ in 0..2000 {
        let (wi, wo) = (rng.hemisphere(), rng.hemisphere());
        if wi.z < 0.3 || wo.z < 0.3 {
            continue;
        }
        let (a, b) = (
            aniso.eval(wi, wo, Vec2::ZERO).y,
            aniso.eval(rot(wi), rot(wo), Vec2::ZERO).y,
        );
        if a.max(b) > 0.05 {
            most = most.max((a - b).abs() / a.max(b));
        }
        let (a, b) = (
            iso.eval(wi, wo, Vec2::ZERO).y,
            iso.eval(rot(wi), rot(wo), Vec2::ZERO).y,
        );
        if a.max(b) > 1e-3 {
            iso_worst = iso_worst.max((a - b).abs() / a.max(b));
        }
    }
    assert!(
        most > 0.5,
        "a quarter turn changes the anisotropic file by only {most}"
    );
    assert!(
        iso_worst < 1e-3,
        "a quarter turn changes the isotropic file by {iso_worst}"
    );
}

fn quarter_file() -> PathBuf {
    let layout = Layout {
        reduction: 4,
        phi_i: 7,
        ..aniso_layout()
    };
    file("quarter.bsdf", &ggx(0.15, 0.4), &layout)
}

#[test]
fn symmetric_files_fold_directions_into_their_range() {
    let half = Layout {
        reduction: 2,
        phi_i: 13,
        ..aniso_layout()
    };
    for (name, path) in [
        ("quarter", quarter_file()),
        ("half", file("half.bsdf", &ggx(0.15, 0.4), &half)),
    ] {
        let b = measured(&path).unwrap();
        let (median, p95, max) = eval_errors(b.as_ref(), &ggx(0.15, 0.4), 70.0, 6);
        // Measured: 0.6 %, 2.0 %, 6.5 % (quarter) and 5.6 % (half).
        assert!(
            median < 0.015 && p95 < 0.04 && max < 0.08,
            "{name}: relative errors: median {median}, 95 % {p95}, max {max}"
        );
    }
}

#[test]
fn files_without_the_jacobian_flag_evaluate_alike() {
    let layout = Layout {
        jacobian: false,
        ..iso_layout()
    };
    let b = measured(&file("plain.bsdf", &ggx(0.3, 0.3), &layout)).unwrap();
    let (median, p95, max) = eval_errors(b.as_ref(), &ggx(0.3, 0.3), 70.0, 7);
    // Measured: 0.3 %, 0.8 %, 1.8 %.
    assert!(
        median < 0.01 && p95 < 0.03 && max < 0.1,
        "relative errors: median {median}, 95 % {p95}, max {max}"
    );
}

#[test]
fn a_spectral_file_evaluates_like_its_rgb() {
    let t = TensorFile::read(&iso_file()).unwrap();
    let rgl = Rgl::from_tensor(&t, "iso.bsdf").unwrap();
    let Colors::Rgb(rgb) = &rgl.colors else {
        unreachable!()
    };
    // Each node's spectrum is flat at its red value, over 360–1000 nm like the RGL files.
    let plane = rgl.n * rgl.n;
    let wavelengths: Vec<f32> = (0..33).map(|k| 360.0 + 20.0 * k as f32).collect();
    let slices = rgl.theta_i.len() * rgl.phi_i.len();
    let values: Vec<f32> = (0..slices)
        .flat_map(|s| {
            let r = &rgb[s * 3 * plane..(s * 3 + 1) * plane];
            (0..33).flat_map(move |_| r.iter().copied())
        })
        .collect();
    let mut spectral = rgl.clone();
    spectral.colors = Colors::Spectral {
        wavelengths,
        values,
    };
    let path = dir().join("spectral.bsdf");
    spectral.to_tensor().write(&path).unwrap();
    let (s, r) = (measured(&path).unwrap(), Measured::new(&rgl));
    let mut rng = Pcg32::new(4, 4);
    for _ in 0..200 {
        let (wi, wo) = (rng.hemisphere(), rng.hemisphere());
        let (a, b) = (s.eval(wi, wo, Vec2::ZERO), r.eval(wi, wo, Vec2::ZERO).x);
        for c in 0..3 {
            assert!((a[c] - b).abs() <= 1e-4 * b.max(1e-3), "{a} vs {b}");
        }
    }
}

/// A scene of one sphere with `material` and a rotating frame map, lit by a point light.
fn sphere_scene(name: &str, material: &str, angle: f64) -> PathBuf {
    write(
        dir(),
        name,
        &format!(
            "return {{
  film = {{ width = 40, height = 30, spp = 32 }},
  camera = {{ origin = {{0, 1.5, 5}}, target = {{0, 0.5, 0}}, fov = 20 }},
  lights = {{ {{ type = \"point\", position = {{2, 4, 3}}, intensity = {{20, 20, 20}} }},
             {{ type = \"constant\", radiance = 0.1 }} }},
  materials = {{ m = {material} }},
  shapes = {{ {{ type = \"sphere\", center = {{0, 0.5, 0}}, radius = 0.5, material = \"m\",
               frame_map = {{ type = \"rotate\", angle = {angle} }} }} }},
}}
"
        ),
    )
}

fn mean(img: &lustre::film::Image) -> Rgb {
    img.pixels.iter().copied().sum::<Rgb>() / img.pixels.len() as f32
}

#[test]
fn a_measured_scene_renders_with_a_frame_map() {
    aniso_file();
    let m = r#"{ type = "measured", filename = "aniso.bsdf" }"#;
    let g =
        r#"{ type = "microfacet", alpha_u = 0.15, alpha_v = 0.4, reflectance = {0.9, 0.6, 0.3} }"#;
    let (a, sa) = common::render_file(&sphere_scene("m90.lua", m, 90.0), 32, 1, 2);
    let (b, _) = common::render_file(&sphere_scene("g90.lua", g, 90.0), 32, 1, 2);
    let (c, _) = common::render_file(&sphere_scene("m0.lua", m, 0.0), 32, 1, 2);
    assert_eq!(sa.nan_samples, 0);
    assert!(a.pixels.iter().all(|p| p.is_finite()));
    let (ma, mb) = (mean(&a), mean(&b));
    for k in 0..3 {
        assert!(
            (ma[k] - mb[k]).abs() < 0.05 * mb[k],
            "measured {ma} vs model {mb}"
        );
    }
    // The frame map turns the highlight: the images differ pixel by pixel.
    let diff: f32 = a
        .pixels
        .iter()
        .zip(&c.pixels)
        .map(|(p, q)| (*p - *q).abs().max_element())
        .sum::<f32>()
        / a.pixels.len() as f32;
    assert!(
        diff > 0.01 * ma.max_element(),
        "rotating the frame changed little: {diff}"
    );
}

/// The load error of a scene whose material reads `filename`.
fn load_error(name: &str, filename: &str) -> String {
    let scene = write(
        dir(),
        name,
        &format!(
            "return {{ materials = {{ m = {{ type = \"measured\", filename = \"{filename}\" }} }},
  shapes = {{ {{ type = \"sphere\", material = \"m\" }} }} }}"
        ),
    );
    match load(&scene, &LoadOptions::default()) {
        Ok(_) => panic!("{filename} loads"),
        Err(e) => format!("{e:#}"),
    }
}

#[test]
fn broken_files_are_load_errors_naming_the_file() {
    let good = std::fs::read(iso_file()).unwrap();
    let t = TensorFile::parse(&good, "iso.bsdf").unwrap();
    let mut cases: Vec<(&str, Vec<u8>, &str)> = vec![
        (
            "magic.bsdf",
            b"<?xml version=\"1.0\"?>".to_vec(),
            "not a tensor file",
        ),
        (
            "truncated.bsdf",
            good[..good.len() / 2].to_vec(),
            "truncated: field \"",
        ),
        (
            "table.bsdf",
            good[..40].to_vec(),
            "truncated: the file ends",
        ),
    ];
    let mut missing = t.clone();
    missing.fields.retain(|(n, _)| n != "vndf");
    cases.push(("missing.bsdf", missing.to_bytes(), "missing field \"vndf\""));
    let mut shape = t.clone();
    shape.insert("luminance", Field::f32s(&[1, 24, 3, 4], &[1.0; 288]));
    cases.push((
        "shape.bsdf",
        shape.to_bytes(),
        "field \"luminance\" has shape [1, 24, 3, 4]; expected [1, 24, 3, 3]",
    ));
    let mut dtype = t.clone();
    dtype.insert("ndf", Field::u8s(&[1, 2, 3, 4]));
    cases.push((
        "dtype.bsdf",
        dtype.to_bytes(),
        "field \"ndf\" has shape [4]",
    ));
    let mut nan = t.clone();
    nan.insert("sigma", Field::f32s(&[2, 2], &[1.0, f32::NAN, 1.0, 1.0]));
    cases.push((
        "nan.bsdf",
        nan.to_bytes(),
        "field \"sigma\" has the value NaN at element 1",
    ));
    for (k, (name, bytes, expected)) in cases.into_iter().enumerate() {
        std::fs::write(dir().join(name), bytes).unwrap();
        let e = load_error(&format!("broken{k}.lua"), name);
        let prefix = format!("materials.m.filename: {name}: ");
        assert!(e.contains(&prefix) && e.contains(expected), "{name}: {e}");
        assert!(!e.contains("panicked"), "{e}");
    }
    let e = load_error("absent.lua", "nowhere.bsdf");
    assert!(
        e.contains("materials.m.filename: file \"nowhere.bsdf\" not found"),
        "{e}"
    );
}
