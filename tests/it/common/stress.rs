//! Property code shared by the numerical stress tests (`tests/it/stress_*.rs`) and the long release
//! run (`examples/stress.rs`): proptest strategies for extreme inputs and plain property functions
//! that return `Err(description)` on the first violated property.
//!
//! Three property families:
//! - **brdf**: every BRDF plugin, built through the registry from parameters at the edges of the
//!   accepted ranges (and a few small Kirchhoff / tabulated tables), with grazing, below-horizon,
//!   polar and not-quite-unit directions: eval, pdf and sample are finite and non-negative, zero
//!   below the horizon, reciprocal, and samples are consistent with eval and pdf.
//! - **frame**: the shading-frame composition ([`lustre::integrator::shading_frame`]) over every
//!   built-in frame map (and its baked form), tangent overrides and adversarial map values
//!   (NaN, ∞, zero, parallel, huge, tiny) on degenerate hit frames: the result is always a finite,
//!   orthonormal, right-handed frame, and every fallback is counted.
//! - **triangle**: rays against meshes with zero-area triangles, duplicate vertices and rays aimed
//!   exactly at edges and vertices: hits are finite and consistent, the BVH agrees with the flat
//!   loop, and a ray from inside a closed mesh never escapes through an edge.
#![allow(dead_code)]

use lustre::brdf::hit::HitBrdf;
use lustre::brdf::{Brdf, BrdfRef, BRDFS};
use lustre::framemap::baked::Baked;
use lustre::framemap::{FrameMap, FrameMapRef, FRAME_MAPS};
use lustre::geometry::bvh::{Geometry, GeometryBuilder};
use lustre::geometry::mesh::Mesh;
use lustre::geometry::{Hit, Ray};
use lustre::integrator::{shading_frame, Counters};
use lustre::math::{Frame, Vec2, Vec3};
use lustre::params::value::Value;
use lustre::params::Params;
use lustre::scene::shading::{ShapeShading, Tangent};
use proptest::prelude::*;
use proptest::strategy::ValueTree;
use proptest::test_runner::{Config, RngAlgorithm, TestRng, TestRunner};
use std::collections::BTreeMap;
use std::sync::{Arc, OnceLock};

/// Cases per property family in the test suite (the issue asks for 10⁵).
pub const SUITE_CASES: u64 = 100_000;

/// Cases per family: `$LUSTRE_STRESS_CASES` if set, else `default`.
pub fn cases(default: u64) -> u64 {
    std::env::var("LUSTRE_STRESS_CASES")
        .ok()
        .and_then(|s| s.replace('_', "").parse::<f64>().ok())
        .map(|x| x as u64)
        .unwrap_or(default)
}

/// Runs `check` on `n` values of `strategy` with proptest (shrinking on failure); panics with the
/// minimal failing input and its description.
pub fn run_proptest<S: Strategy>(
    name: &str,
    n: u64,
    strategy: S,
    check: impl Fn(&S::Value) -> Result<(), String>,
) where
    S::Value: std::fmt::Debug,
{
    let config = Config {
        cases: n.min(u32::MAX as u64) as u32,
        failure_persistence: None,
        max_shrink_iters: 4096,
        ..Config::default()
    };
    // A fixed seed: the suite is deterministic; the release run draws fresh values per chunk.
    let rng = TestRng::from_seed(
        RngAlgorithm::ChaCha,
        &seed_bytes(0x5eed_0000 + name.len() as u64),
    );
    let mut runner = TestRunner::new_with_rng(config, rng);
    let result = runner.run(&strategy, |v| {
        check(&v).map_err(|e| TestCaseError::fail(format!("{name}: {e}")))
    });
    if let Err(e) = result {
        panic!("{e}");
    }
}

/// Draws `n` values of `strategy` from a deterministic stream `stream` and checks each (no
/// shrinking): the building block of the parallel release run. Returns the failures found (at
/// most `max_failures`, with their inputs).
pub fn run_chunk<S: Strategy>(
    stream: u64,
    n: u64,
    strategy: &S,
    check: &(dyn Fn(&S::Value) -> Result<(), String> + Sync),
    max_failures: usize,
) -> Vec<String>
where
    S::Value: std::fmt::Debug,
{
    let rng = TestRng::from_seed(RngAlgorithm::ChaCha, &seed_bytes(stream));
    let mut runner = TestRunner::new_with_rng(Config::default(), rng);
    let mut failures = Vec::new();
    for _ in 0..n {
        let Ok(tree) = strategy.new_tree(&mut runner) else {
            continue;
        };
        let v = tree.current();
        if let Err(e) = check(&v) {
            failures.push(format!("{e}\n  input: {v:?}"));
            if failures.len() >= max_failures {
                break;
            }
        }
    }
    failures
}

fn seed_bytes(x: u64) -> [u8; 32] {
    let mut s = [0u8; 32];
    for (i, chunk) in s.chunks_mut(8).enumerate() {
        let v = x
            .wrapping_add(i as u64)
            .wrapping_mul(0x9e37_79b9_7f4a_7c15)
            .rotate_left(17);
        chunk.copy_from_slice(&v.to_le_bytes());
    }
    s
}

// ----------------------------------------------------------------------------------------------
// Inputs
// ----------------------------------------------------------------------------------------------

/// A unit-ish direction: uniform, grazing (|z| from 1e-3 down to 0 and −0), nearly polar (x, y
/// down to subnormal), exactly on an axis, or uniform with a length off by up to 1e-5 (what
/// world-to-local transforms in f32 produce).
pub fn direction() -> impl Strategy<Value = Vec3> {
    let uniform = (0.0f64..1.0, 0.0f64..1.0).prop_map(|(a, b)| sphere(a, b));
    let grazing = (0.0f64..1.0, -12i32..=-3, any::<bool>(), 0u8..4).prop_map(|(b, e, up, k)| {
        let z = match k {
            0 => 0.0,
            1 => -0.0,
            _ => 10f64.powi(e) * if up { 1.0 } else { -1.0 },
        };
        let r = (1.0 - z * z).sqrt();
        let phi = std::f64::consts::TAU * b;
        Vec3::new((r * phi.cos()) as f32, (r * phi.sin()) as f32, z as f32)
    });
    let polar = (-44i32..=-2, 0.0f64..1.0, any::<bool>()).prop_map(|(e, b, up)| {
        let s = 10f64.powi(e);
        let phi = std::f64::consts::TAU * b;
        let z = (1.0 - s * s).sqrt() * if up { 1.0 } else { -1.0 };
        Vec3::new((s * phi.cos()) as f32, (s * phi.sin()) as f32, z as f32)
    });
    let axis = prop_oneof![
        Just(Vec3::Z),
        Just(-Vec3::Z),
        Just(Vec3::X),
        Just(-Vec3::X),
        Just(Vec3::Y),
        Just(-Vec3::Y),
        Just(Vec3::new(
            std::f32::consts::FRAC_1_SQRT_2,
            0.0,
            std::f32::consts::FRAC_1_SQRT_2
        )),
    ];
    let off_unit =
        (0.0f64..1.0, 0.0f64..1.0, -1e-5f32..1e-5).prop_map(|(a, b, e)| sphere(a, b) * (1.0 + e));
    prop_oneof![4 => uniform, 2 => grazing, 1 => polar, 1 => axis, 1 => off_unit]
}

fn sphere(a: f64, b: f64) -> Vec3 {
    let z = 1.0 - 2.0 * a;
    let r = (1.0 - z * z).max(0.0).sqrt();
    let phi = std::f64::consts::TAU * b;
    Vec3::new((r * phi.cos()) as f32, (r * phi.sin()) as f32, z as f32)
}

/// A sample coordinate in [0, 1): uniform, or one of the edges 0, ½ and the largest f32 below 1.
pub fn unit_sample() -> impl Strategy<Value = f32> {
    prop_oneof![
        6 => 0.0f32..1.0,
        1 => Just(0.0f32),
        1 => Just(0.5f32),
        1 => Just(1.0 - f32::EPSILON / 2.0),
        1 => (1u32..1000).prop_map(|k| k as f32 * f32::EPSILON),
    ]
}

/// A sample point of [0, 1)².
pub fn sample_point() -> impl Strategy<Value = Vec2> {
    (unit_sample(), unit_sample()).prop_map(|(a, b)| Vec2::new(a, b))
}

// ----------------------------------------------------------------------------------------------
// BRDFs
// ----------------------------------------------------------------------------------------------

/// A material to stress: parameters for a registry factory, or one of the prebuilt tables.
#[derive(Clone, Debug)]
pub enum MaterialSpec {
    /// `type` and parameters, built through [`BRDFS`] for each case.
    Params(Vec<(&'static str, Value)>),
    /// Index into [`tables`].
    Table(usize),
}

fn num(x: f64) -> Value {
    Value::Number(x)
}

fn text(s: &str) -> Value {
    Value::Str(s.to_string())
}

/// A channel value at the edges of [0, 1] or inside it.
fn channel() -> impl Strategy<Value = f64> {
    prop_oneof![Just(0.0), Just(1.0), 0.0f64..=1.0, Just(1e-30)]
}

/// A color: a grey number or {r, g, b}.
fn color() -> impl Strategy<Value = Value> {
    prop_oneof![
        channel().prop_map(num),
        (channel(), channel(), channel()).prop_map(|(r, g, b)| Value::List(vec![
            num(r),
            num(g),
            num(b)
        ])),
    ]
}

/// A microfacet roughness: the range ends 1e-4 and 1, or log-uniform between.
fn alpha() -> impl Strategy<Value = f64> {
    prop_oneof![
        Just(1e-4),
        Just(1.0),
        (-4.0f64..=0.0).prop_map(|e| 10f64.powf(e))
    ]
}

/// A Phong exponent: 0, the issue's 1e-2 … 1e5, the accepted maximum 1e7, or log-uniform.
fn exponent() -> impl Strategy<Value = f64> {
    prop_oneof![
        Just(0.0),
        Just(1e-2),
        Just(1e5),
        Just(1e7),
        (-2.0f64..=7.0).prop_map(|e| 10f64.powf(e))
    ]
}

/// Every BRDF plugin with extreme parameters.
pub fn material() -> impl Strategy<Value = MaterialSpec> {
    let lambert = color()
        .prop_map(|c| MaterialSpec::Params(vec![("type", text("lambert")), ("reflectance", c)]));
    let mirror = color()
        .prop_map(|c| MaterialSpec::Params(vec![("type", text("mirror")), ("reflectance", c)]));
    let microfacet = (
        prop_oneof![Just("ggx"), Just("beckmann")],
        prop_oneof![Just("separable"), Just("correlated")],
        alpha(),
        alpha(),
        any::<bool>(),
        color(),
    )
        .prop_map(|(d, s, au, av, iso, c)| {
            let mut p = vec![
                ("type", text("microfacet")),
                ("distribution", text(d)),
                ("shadowing", text(s)),
                ("reflectance", c),
            ];
            if iso {
                p.push(("alpha", num(au)));
            } else {
                p.push(("alpha_u", num(au)));
                p.push(("alpha_v", num(av)));
            }
            MaterialSpec::Params(p)
        });
    let phong = (exponent(), exponent(), color(), color()).prop_map(|(nu, nv, rs, rd)| {
        MaterialSpec::Params(vec![
            ("type", text("phong_aniso")),
            ("nu", num(nu)),
            ("nv", num(nv)),
            ("rs", rs),
            ("rd", rd),
        ])
    });
    let table = (0..TABLES.len()).prop_map(MaterialSpec::Table);
    prop_oneof![1 => lambert, 1 => mirror, 3 => microfacet, 3 => phong, 2 => table, 2 => dielectrics()]
}

/// An index of refraction at the ends of the accepted range [0.2, 10], near 1, or between.
fn ior() -> impl Strategy<Value = f64> {
    prop_oneof![
        Just(0.2),
        Just(10.0),
        Just(1.0),
        Just(1.0011),
        0.2f64..=10.0
    ]
}

/// `dielectric` and `rough_dielectric` with extreme indices, roughnesses and scales.
fn dielectrics() -> impl Strategy<Value = MaterialSpec> {
    let smooth = (ior(), ior(), color(), color()).prop_map(|(i, e, r, t)| {
        MaterialSpec::Params(vec![
            ("type", text("dielectric")),
            ("int_ior", num(i)),
            ("ext_ior", num(e)),
            ("specular_reflectance", r),
            ("specular_transmittance", t),
        ])
    });
    let rough = (
        prop_oneof![Just("ggx"), Just("beckmann")],
        alpha(),
        alpha(),
        ior(),
        prop_oneof![Just(1.0), ior()],
        color(),
        color(),
    )
        .prop_map(|(d, au, av, i, e, r, t)| {
            // An index-matched rough interface is refused: keep the two 0.1 % apart.
            let e = match (i / e - 1.0).abs() < 1.1e-3 {
                true if i > 5.0 => i / 1.01,
                true => i * 1.01,
                false => e,
            };
            MaterialSpec::Params(vec![
                ("type", text("rough_dielectric")),
                ("distribution", text(d)),
                ("alpha_u", num(au)),
                ("alpha_v", num(av)),
                ("int_ior", num(i)),
                ("ext_ior", num(e)),
                ("specular_reflectance", r),
                ("specular_transmittance", t),
            ])
        });
    prop_oneof![smooth, rough]
}

/// The small tables (Kirchhoff and tabulated), as scene material entries: coarse cells so they
/// build in about a second altogether, but covering every method and Fresnel form.
pub const TABLES: [(&str, &str); 7] = [
    (
        "grating_fft",
        r#"{ type = "kirchhoff", incident = {4, 12}, lobe = 16, method = "fft",
             microsurface = { type = "grating", amplitude = 0.08, period = 2, size = 8 } }"#,
    ),
    (
        "threads_geometric_dielectric",
        r#"{ type = "kirchhoff", incident = {4, 12}, lobe = 16, ior = 1.5, fresnel = "kajiya", diffuse = {0.6, 0.2, 0.1},
             microsurface = { type = "threads", radius = 5, spacing = 10, size = 40 } }"#,
    ),
    (
        "gaussian_metal_spectral",
        r#"{ type = "kirchhoff", incident = {3, 8}, lobe = 16, ior = {0.2, 3.9}, spectral = 4, realizations = 1,
             microsurface = { type = "gaussian", sigma = 0.05, correlation = 1, size = 8, seed = 3 } }"#,
    ),
    (
        "flat_near_one_ior",
        r#"{ type = "kirchhoff", incident = {4, 8}, lobe = 16, ior = 1.0001, wavelengths = 0.55,
             microsurface = { type = "flat", size = 8 } }"#,
    ),
    (
        "lua_heights_quadrature",
        r#"{ type = "kirchhoff", incident = {2, 4}, lobe = 16, method = "quadrature", wavelengths = 0.6, samples = 1,
             microsurface = { fn = function(x, y) return 0.05 * math.sin(math.pi * x / 2) * math.cos(math.pi * y / 2) end, size = 4, resolution = 32 } }"#,
    ),
    (
        "tabulated_spiky",
        r#"{ type = "tabulated", incident = {4, 12}, lobe = 16,
             fn = function(ax, ay, az, bx, by, bz)
               local d = (ax + bx)^2 + (ay + by)^2
               return 50 * math.exp(-200 * d), 1e-30, 0
             end }"#,
    ),
    (
        "tabulated_zero",
        r#"{ type = "tabulated", incident = {2, 4}, lobe = 16, fn = function() return 0 end }"#,
    ),
];

/// The tables of [`TABLES`], built once per process through `lustre::load::load` (so the real
/// factories run), with the on-disk cache off.
pub fn tables() -> &'static [BrdfRef] {
    static T: OnceLock<Vec<BrdfRef>> = OnceLock::new();
    T.get_or_init(|| {
        // SAFETY-free: set before any table is built; other tests do not read it.
        std::env::set_var("LUSTRE_CACHE", "off");
        let dir = tempfile::tempdir().unwrap();
        let mats: Vec<String> = TABLES.iter().map(|(n, t)| format!("{n} = {t}")).collect();
        let src = format!(
            "return {{ materials = {{ {} }}, shapes = {{ {{ type = \"sphere\", material = \"{}\" }} }} }}",
            mats.join(",\n"),
            TABLES[0].0
        );
        let path = dir.path().join("tables.lua");
        std::fs::write(&path, src).unwrap();
        let loaded = lustre::load::load(&path, &lustre::load::LoadOptions::default())
            .unwrap_or_else(|e| panic!("building the stress tables: {e:#}"));
        TABLES
            .iter()
            .map(|(name, _)| {
                let i = loaded
                    .scene
                    .material_names
                    .iter()
                    .position(|n| n == name)
                    .unwrap();
                loaded.scene.materials[i].clone()
            })
            .collect()
    })
}

/// Builds the material of a spec (through the registry, so parameter validation runs too).
pub fn build_material(spec: &MaterialSpec) -> Result<BrdfRef, String> {
    match spec {
        MaterialSpec::Table(i) => Ok(tables()[*i].clone()),
        MaterialSpec::Params(pairs) => {
            let map: BTreeMap<String, Value> = pairs
                .iter()
                .map(|(k, v)| (k.to_string(), v.clone()))
                .collect();
            BRDFS
                .build(&mut Params::new("stress.lua", "materials.m", map), None)
                .map_err(|e| format!("the factory refused accepted parameters: {e:#}"))
        }
    }
}

/// Whether a spec's sample weights are bounded by its reflectance (≤ 1): lambert, mirror and
/// microfacet (whose weight is reflectance · G2/G1 ≤ reflectance).
fn weight_bounded(spec: &MaterialSpec) -> bool {
    match spec {
        MaterialSpec::Params(p) => matches!(
            p.first(),
            Some((_, Value::Str(t))) if t == "lambert" || t == "mirror" || t == "microfacet"
        ),
        MaterialSpec::Table(_) => false,
    }
}

/// One BRDF stress case.
#[derive(Clone, Debug)]
pub struct BrdfCase {
    /// The material.
    pub spec: MaterialSpec,
    /// Incident direction (local frame).
    pub wi: Vec3,
    /// Outgoing direction (local frame).
    pub wo: Vec3,
    /// Sample point.
    pub u: Vec2,
}

/// Strategy for [`BrdfCase`].
pub fn brdf_case() -> impl Strategy<Value = BrdfCase> {
    (material(), direction(), direction(), sample_point()).prop_map(|(spec, wi, wo, u)| BrdfCase {
        spec,
        wi,
        wo,
        u,
    })
}

fn finite_nonneg(c: Vec3) -> bool {
    c.is_finite() && c.min_element() >= 0.0
}

fn rel_close(a: f64, b: f64, rel: f64, abs: f64) -> bool {
    (a - b).abs() <= rel * a.abs().max(b.abs()) + abs
}

/// The BRDF properties for one case (see the module docs).
pub fn check_brdf(case: &BrdfCase) -> Result<(), String> {
    let brdf = build_material(&case.spec)?;
    check_brdf_with(&*brdf, weight_bounded(&case.spec), case.wi, case.wo, case.u)
}

/// Inputs per batch: one material (map, mesh) is built per batch and checked on this many
/// inputs, so a case count means (material, inputs) tuples checked.
pub const BATCH: usize = 100;

/// One material with [`BATCH`] (wi, wo, u) inputs.
#[derive(Clone, Debug)]
pub struct BrdfBatch {
    /// The material.
    pub spec: MaterialSpec,
    /// Incident direction, outgoing direction and sample point of each case.
    pub inputs: Vec<(Vec3, Vec3, Vec2)>,
}

/// Strategy for [`BrdfBatch`].
pub fn brdf_batch() -> impl Strategy<Value = BrdfBatch> {
    (
        material(),
        proptest::collection::vec((direction(), direction(), sample_point()), BATCH),
    )
        .prop_map(|(spec, inputs)| BrdfBatch { spec, inputs })
}

/// [`check_brdf`] on every input of a batch (the material is built once).
pub fn check_brdf_batch(b: &BrdfBatch) -> Result<(), String> {
    let brdf = build_material(&b.spec)?;
    let bounded = weight_bounded(&b.spec);
    for &(wi, wo, u) in &b.inputs {
        check_brdf_with(&*brdf, bounded, wi, wo, u)
            .map_err(|e| format!("{e} (wi = {wi:?}, wo = {wo:?}, u = {u:?})"))?;
    }
    Ok(())
}

/// The BRDF properties for one BRDF and inputs; `bounded` asks for sample weights ≤ 1.
pub fn check_brdf_with(
    brdf: &dyn Brdf,
    bounded: bool,
    wi: Vec3,
    wo: Vec3,
    u: Vec2,
) -> Result<(), String> {
    if brdf.transmits() {
        return lustre::brdf::check::transmitting_case(brdf, wi, wo, u);
    }
    let uv = Vec2::splat(0.5);
    let up = |w: Vec3| w.z > 0.0;

    let f = brdf.eval(wi, wo, uv);
    if !finite_nonneg(f) {
        return Err(format!("eval(wi, wo) = {f}"));
    }
    let p = brdf.pdf(wi, wo, uv);
    if !(p.is_finite() && p >= 0.0) {
        return Err(format!("pdf(wi, wo) = {p}"));
    }
    if !(up(wi) && up(wo)) && (f != Vec3::ZERO || p != 0.0) {
        return Err(format!(
            "a direction at or below the horizon but eval = {f}, pdf = {p}"
        ));
    }
    if up(wi) && up(wo) {
        let g = brdf.eval(wo, wi, uv);
        for c in 0..3 {
            if !rel_close(f[c] as f64, g[c] as f64, 1e-4, 1e-30) {
                return Err(format!("not reciprocal: f(wi, wo) = {f}, f(wo, wi) = {g}"));
            }
        }
    }

    if !brdf.is_delta() {
        check_bound(brdf, bounded, wi, wo, u, uv)?;
    }
    let Some(s) = brdf.sample(wi, u, uv) else {
        return Ok(());
    };
    let delta = brdf.is_delta();
    if !up(wi) {
        return Err(format!(
            "sampled wo = {} for wi at or below the horizon",
            s.wo
        ));
    }
    if !(s.wo.is_finite() && (s.wo.length() - 1.0).abs() < 1e-4 && s.wo.z > 0.0) {
        return Err(format!("sampled wo = {} (|wo| = {})", s.wo, s.wo.length()));
    }
    if !(s.pdf > 0.0 && (s.pdf.is_finite() || delta)) {
        return Err(format!("sampled pdf = {}", s.pdf));
    }
    if !finite_nonneg(s.weight) {
        return Err(format!("sample weight = {}", s.weight));
    }
    if bounded && s.weight.max_element() > 1.0 + 1e-5 {
        return Err(format!(
            "sample weight {} exceeds the reflectance",
            s.weight
        ));
    }
    if delta {
        let mirror = Vec3::new(-wi.x, -wi.y, wi.z);
        if (s.wo - mirror).length() > 1e-5 {
            return Err(format!("delta sample {} is not the mirror direction", s.wo));
        }
        return Ok(());
    }
    let fs = brdf.eval(wi, s.wo, uv);
    let ps = brdf.pdf(wi, s.wo, uv);
    if !(finite_nonneg(fs) && ps.is_finite() && ps > 0.0) {
        return Err(format!("at the sampled wo = {}: eval {fs}, pdf {ps}", s.wo));
    }
    if !rel_close(ps as f64, s.pdf as f64, 1e-3, 0.0) {
        return Err(format!(
            "sampled pdf {} but pdf(wi, wo) = {ps} at wo = {}",
            s.pdf, s.wo
        ));
    }
    if s.pdf < f32::MIN_POSITIVE {
        // A subnormal f32 density keeps only a few bits: the weight (computed in f64) cannot
        // be checked against it.
        return Ok(());
    }
    let expect = fs.as_dvec3() * (s.wo.z as f64 / s.pdf as f64);
    for c in 0..3 {
        if !rel_close(s.weight[c] as f64, expect[c], 1e-3, 1e-6) {
            return Err(format!(
                "sample weight {} but eval·cos/pdf = {expect} at wo = {}",
                s.weight, s.wo
            ));
        }
    }
    Ok(())
}

/// The BRDF bound to the vertex (`HitBrdf`, what the path tracer evaluates, in f32 where the
/// model is f64) agrees with the model's own eval and pdf, and its sample is consistent with
/// its own eval and pdf.
fn check_bound(
    brdf: &dyn Brdf,
    bounded: bool,
    wi: Vec3,
    wo: Vec3,
    u: Vec2,
    uv: Vec2,
) -> Result<(), String> {
    let hit = HitBrdf::new(brdf, wi, uv);
    let (fh, ph) = hit.eval_with_pdf(wo);
    let ph = ph.unwrap_or_else(|| hit.pdf(wo));
    if !(finite_nonneg(fh) && ph.is_finite() && ph >= 0.0) {
        return Err(format!("bound: eval {fh}, pdf {ph}"));
    }
    let (f, p) = (brdf.eval(wi, wo, uv), brdf.pdf(wi, wo, uv));
    let close = |a: f32, b: f32| rel_close(a as f64, b as f64, 1e-2, 1e-6);
    if !(close(ph, p) && (0..3).all(|c| close(fh[c], f[c]))) {
        return Err(format!(
            "bound: eval {fh}, pdf {ph}; the model: eval {f}, pdf {p}"
        ));
    }
    let Some(s) = hit.sample(u) else {
        return Ok(());
    };
    if !(s.wo.is_finite() && (s.wo.length() - 1.0).abs() < 1e-4 && s.wo.z > 0.0) {
        return Err(format!("bound: sampled wo = {}", s.wo));
    }
    if !(s.pdf > 0.0 && s.pdf.is_finite() && finite_nonneg(s.weight)) {
        return Err(format!("bound: sampled pdf {}, weight {}", s.pdf, s.weight));
    }
    if bounded && s.weight.max_element() > 1.0 + 1e-5 {
        return Err(format!("bound: sample weight {} exceeds 1", s.weight));
    }
    let fs = hit.eval(s.wo);
    let ps = hit.pdf(s.wo);
    if !rel_close(ps as f64, s.pdf as f64, 1e-3, 0.0) {
        return Err(format!("bound: sampled pdf {} but pdf = {ps}", s.pdf));
    }
    if s.pdf < f32::MIN_POSITIVE {
        return Ok(());
    }
    let expect = fs.as_dvec3() * (s.wo.z as f64 / s.pdf as f64);
    for c in 0..3 {
        if !rel_close(s.weight[c] as f64, expect[c], 1e-3, 1e-6) {
            return Err(format!(
                "bound: sample weight {} but eval·cos/pdf = {expect}",
                s.weight
            ));
        }
    }
    Ok(())
}

// ----------------------------------------------------------------------------------------------
// Frames
// ----------------------------------------------------------------------------------------------

/// A frame map that returns fixed, possibly degenerate, values.
#[derive(Clone, Copy, Debug)]
pub struct FixedMap(pub Vec3, pub Vec3);

impl FrameMap for FixedMap {
    fn eval(&self, _uv: Vec2, _p: Vec3) -> (Vec3, Vec3) {
        (self.0, self.1)
    }
}

/// Which map a frame case uses.
#[derive(Clone, Debug)]
pub enum MapSpec {
    /// No frame map.
    None,
    /// A built-in map from parameters (`bake` = through a 16² baked texture).
    Builtin(Vec<(&'static str, Value)>, bool),
    /// A map returning these values.
    Fixed(Vec3, Vec3),
}

/// A vector component from the nasty set: 0, ±tiny, ±huge, NaN, ±∞, or ordinary.
fn nasty() -> impl Strategy<Value = f32> {
    prop_oneof![
        6 => -2.0f32..2.0,
        1 => Just(0.0f32),
        1 => Just(-0.0f32),
        1 => Just(f32::MIN_POSITIVE),
        1 => Just(1e-40f32),
        1 => Just(3e38f32),
        1 => Just(-3e38f32),
        1 => Just(f32::NAN),
        1 => Just(f32::INFINITY),
        1 => Just(f32::NEG_INFINITY),
    ]
}

/// A vector from [`nasty`] components, or a scaled ordinary direction, or a copy of an axis.
fn nasty_vec() -> impl Strategy<Value = Vec3> {
    prop_oneof![
        3 => (nasty(), nasty(), nasty()).prop_map(|(x, y, z)| Vec3::new(x, y, z)),
        2 => (direction(), prop_oneof![Just(1.0f32), Just(1e-30), Just(1e30), Just(1e-19)]).prop_map(|(d, s)| d * s),
        1 => Just(Vec3::Z),
        1 => Just(Vec3::ZERO),
    ]
}

/// A built-in frame map's parameters, at the edges of what the factories accept.
fn builtin_map() -> impl Strategy<Value = Vec<(&'static str, Value)>> {
    let big = || {
        prop_oneof![
            Just(1e-30f64),
            Just(1e30),
            Just(1e300),
            (-3.0f64..6.0).prop_map(|e| 10f64.powf(e))
        ]
    };
    let stripes = (
        big(),
        any::<bool>(),
        -1e6f64..1e6,
        prop_oneof![Just(1e300), -720.0f64..720.0],
    )
        .prop_map(|(count, v, a, b)| {
            vec![
                ("type", text("stripes")),
                ("count", num(count)),
                ("direction", text(if v { "v" } else { "u" })),
                ("angles", Value::List(vec![num(a), num(b)])),
            ]
        });
    let rotate = prop_oneof![Just(1e300f64), Just(-1e30), -1e6f64..1e6]
        .prop_map(|a| vec![("type", text("rotate")), ("angle", num(a))]);
    let weave = (
        prop_oneof![Just("plain"), Just("twill"), Just("satin")],
        big(),
        big(),
        prop_oneof![Just(1e-3f64), Just(1.0), 1e-3f64..=1.0],
        prop_oneof![Just(0.0f64), Just(89.0), 0.0f64..=89.0],
        prop_oneof![Just(0.0f64), Just(60.0), 0.0f64..=60.0],
    )
        .prop_map(|(pat, tu, tv, w, b, c)| {
            vec![
                ("type", text("weave")),
                ("pattern", text(pat)),
                ("tiles", Value::List(vec![num(tu), num(tv)])),
                ("width", num(w)),
                ("bulge", num(b)),
                ("crossing", num(c)),
            ]
        });
    prop_oneof![stripes, rotate, weave]
}

/// One frame-composition case: a (possibly degenerate) hit, a tangent override and a map.
#[derive(Clone, Debug)]
pub struct FrameCase {
    /// ∂p/∂u of the hit.
    pub dpdu: Vec3,
    /// The unit shading normal.
    pub ns: Vec3,
    /// The hit's uv.
    pub uv: Vec2,
    /// The tangent override.
    pub tangent: Tangent,
    /// The frame map.
    pub map: MapSpec,
}

/// A uv coordinate: ordinary, at a period boundary, far away, or not finite (mesh files can hold
/// any uv).
fn uv_coord() -> impl Strategy<Value = f32> {
    prop_oneof![
        6 => 0.0f32..1.0,
        1 => Just(0.0f32),
        1 => Just(1.0f32),
        1 => -1e7f32..1e7,
        1 => Just(3e38f32),
        1 => Just(f32::NAN),
        1 => Just(f32::NEG_INFINITY),
    ]
}

/// Strategy for [`FrameCase`].
pub fn frame_case() -> impl Strategy<Value = FrameCase> {
    let tangent = prop_oneof![
        3 => Just(Tangent::Plain),
        1 => prop_oneof![Just(1e30f32), Just(f32::NAN), -1e4f32..1e4].prop_map(Tangent::Angle),
        1 => nasty_vec().prop_map(Tangent::Fixed),
    ];
    let map = prop_oneof![
        1 => Just(MapSpec::None),
        3 => (builtin_map(), any::<bool>()).prop_map(|(p, b)| MapSpec::Builtin(p, b)),
        3 => (nasty_vec(), nasty_vec()).prop_map(|(t, n)| MapSpec::Fixed(t, n)),
    ];
    (
        nasty_vec(),
        unit_normal(),
        uv_coord(),
        uv_coord(),
        tangent,
        map,
    )
        .prop_map(|(dpdu, ns, u, v, tangent, map)| FrameCase {
            dpdu,
            ns,
            uv: Vec2::new(u, v),
            tangent,
            map,
        })
}

fn build_map(spec: &MapSpec) -> Result<Option<FrameMapRef>, String> {
    Ok(match spec {
        MapSpec::None => None,
        MapSpec::Fixed(t, n) => Some(Arc::new(FixedMap(*t, *n))),
        MapSpec::Builtin(pairs, bake) => {
            let map: BTreeMap<String, Value> = pairs
                .iter()
                .map(|(k, v)| (k.to_string(), v.clone()))
                .collect();
            let m = FRAME_MAPS
                .build(
                    &mut Params::new("stress.lua", "shapes[1].frame_map", map),
                    None,
                )
                .map_err(|e| format!("the factory refused accepted parameters: {e:#}"))?;
            Some(if *bake {
                Baked::from_map(&*m, 16, 16).into_ref()
            } else {
                m
            })
        }
    })
}

fn orthonormal(f: &Frame) -> Result<(), String> {
    let ok = [f.t, f.b, f.n]
        .iter()
        .all(|v| v.is_finite() && (v.length() - 1.0).abs() < 1e-4)
        && f.t.dot(f.b).abs() < 1e-4
        && f.t.dot(f.n).abs() < 1e-4
        && f.b.dot(f.n).abs() < 1e-4
        && (f.t.cross(f.b) - f.n).length() < 1e-4;
    if ok {
        Ok(())
    } else {
        Err(format!(
            "not a finite right-handed orthonormal frame: {f:?}"
        ))
    }
}

/// The frame properties for one case: a valid frame always; no fallback counted unless an input
/// was degenerate; the shading normal kept when no map perturbs it.
pub fn check_frame(case: &FrameCase) -> Result<(), String> {
    let map = build_map(&case.map)?;
    check_frame_with(case, map)
}

/// One map and tangent override with [`BATCH`] hits (∂p/∂u, shading normal, uv).
#[derive(Clone, Debug)]
pub struct FrameBatch {
    /// The tangent override.
    pub tangent: Tangent,
    /// The frame map.
    pub map: MapSpec,
    /// The hits.
    pub hits: Vec<(Vec3, Vec3, Vec2)>,
}

/// Strategy for [`FrameBatch`].
pub fn frame_batch() -> impl Strategy<Value = FrameBatch> {
    (
        frame_case(),
        proptest::collection::vec(
            (nasty_vec(), unit_normal(), uv_coord(), uv_coord()),
            BATCH - 1,
        ),
    )
        .prop_map(|(c, rest)| FrameBatch {
            tangent: c.tangent,
            map: c.map,
            hits: std::iter::once((c.dpdu, c.ns, c.uv))
                .chain(rest.into_iter().map(|(t, n, u, v)| (t, n, Vec2::new(u, v))))
                .collect(),
        })
}

/// [`check_frame`] on every hit of a batch (the map is built once).
pub fn check_frame_batch(b: &FrameBatch) -> Result<(), String> {
    let map = build_map(&b.map)?;
    for &(dpdu, ns, uv) in &b.hits {
        let case = FrameCase {
            dpdu,
            ns,
            uv,
            tangent: b.tangent,
            map: b.map.clone(),
        };
        check_frame_with(&case, map.clone())
            .map_err(|e| format!("{e} (dpdu = {dpdu:?}, ns = {ns:?}, uv = {uv:?})"))?;
    }
    Ok(())
}

fn unit_normal() -> impl Strategy<Value = Vec3> {
    direction().prop_map(|d| d.try_normalize().unwrap_or(Vec3::Z))
}

fn check_frame_with(case: &FrameCase, map: Option<FrameMapRef>) -> Result<(), String> {
    let shading = ShapeShading {
        tangent: case.tangent,
        frame_map: map.clone(),
        lod: None,
    };
    let hit = Hit {
        t: 1.0,
        p: Vec3::new(0.3, -0.2, 0.5),
        ng: case.ns,
        ns: case.ns,
        uv: case.uv,
        dpdu: case.dpdu,
        dpdv: case.ns.cross(case.dpdu),
        shape: 0,
        uv_pending: None,
    };
    let mut counters = Counters::default();
    let frame = shading_frame(&shading, &hit, case.ns, &mut counters);
    orthonormal(&frame)?;
    if counters.frame_fallbacks > 3 {
        return Err(format!(
            "{} fallbacks for one frame",
            counters.frame_fallbacks
        ));
    }
    if map.is_none() && (frame.n - case.ns).length() > 1e-6 {
        return Err(format!(
            "without a map the normal moved: {} → {}",
            case.ns, frame.n
        ));
    }
    // Inputs that are fine must not be counted as fallbacks.
    let tangent_ok = match case.tangent {
        Tangent::Plain => Frame::from_tangent_normal(case.dpdu, case.ns).is_some(),
        Tangent::Fixed(t) => Frame::from_tangent_normal(t, case.ns).is_some(),
        Tangent::Angle(a) => {
            a.is_finite() && Frame::from_tangent_normal(case.dpdu, case.ns).is_some()
        }
    };
    let map_ok = match &case.map {
        MapSpec::None => true,
        MapSpec::Fixed(t, n) => {
            let fine = |v: Vec3| v.is_finite() && v.length() > 1e-3 && v.length() < 1e3;
            fine(*t) && fine(*n) && t.normalize().cross(n.normalize()).length() > 1e-2
        }
        // Built-in maps at ordinary uvs return valid frames.
        MapSpec::Builtin(..) => case.uv.is_finite() && case.uv.abs().max_element() <= 1.0,
    };
    let angle_ok = !matches!(case.tangent, Tangent::Angle(a) if !a.is_finite() || a.abs() > 1e4);
    if tangent_ok
        && map_ok
        && angle_ok
        && builtin_params_ordinary(&case.map)
        && counters.frame_fallbacks != 0
    {
        return Err(format!(
            "{} fallbacks counted for valid inputs (frame {frame:?})",
            counters.frame_fallbacks
        ));
    }
    Ok(())
}

/// Whether a built-in map's parameters are moderate (huge counts or angles lose f32 precision,
/// where a fallback is the right outcome).
fn builtin_params_ordinary(spec: &MapSpec) -> bool {
    let MapSpec::Builtin(pairs, _) = spec else {
        return true;
    };
    pairs.iter().all(|(_, v)| match v {
        Value::Number(x) => x.abs() < 1e6 && (*x == 0.0 || x.abs() > 1e-6),
        Value::List(l) => l.iter().all(|v| match v {
            Value::Number(x) => x.abs() < 1e6 && (*x == 0.0 || x.abs() > 1e-6),
            _ => true,
        }),
        _ => true,
    })
}

// ----------------------------------------------------------------------------------------------
// Triangles
// ----------------------------------------------------------------------------------------------

/// A closed mesh (an octahedron or a tetrahedron, each with one zero-area sliver and a duplicate
/// vertex), placed with a scale and offset, and a ray from a point inside towards a point on an
/// edge, a vertex or a face.
#[derive(Clone, Debug)]
pub struct TriangleCase {
    /// Octahedron (true) or tetrahedron.
    pub octahedron: bool,
    /// Uniform scale of the mesh.
    pub scale: f32,
    /// Translation of the mesh (in units of the scale).
    pub offset: Vec3,
    /// The inside point, as barycentric-like weights of the vertices.
    pub inside: [f32; 4],
    /// Which edge or vertex (index into the mesh's edge list) the ray aims at.
    pub target: usize,
    /// Where on that edge (0 and 1 are its vertices).
    pub along: f32,
    /// Whether to aim at the edge exactly or at a face point next to it.
    pub exact_edge: bool,
}

/// Strategy for [`TriangleCase`].
pub fn triangle_case() -> impl Strategy<Value = TriangleCase> {
    (
        any::<bool>(),
        prop_oneof![
            Just(1e-3f32),
            Just(1.0),
            Just(1e4),
            (-3.0f32..4.0).prop_map(|e| 10f32.powf(e))
        ],
        (-3.0f32..3.0, -3.0f32..3.0, -3.0f32..3.0),
        (0.01f32..1.0, 0.01f32..1.0, 0.01f32..1.0, 0.01f32..1.0),
        0usize..64,
        prop_oneof![Just(0.0f32), Just(1.0), Just(0.5), 0.0f32..=1.0],
        any::<bool>(),
    )
        .prop_map(
            |(octahedron, scale, o, w, target, along, exact_edge)| TriangleCase {
                octahedron,
                scale,
                offset: Vec3::new(o.0, o.1, o.2),
                inside: [w.0, w.1, w.2, w.3],
                target,
                along,
                exact_edge,
            },
        )
}

/// The closed test mesh of a case, with its edges (vertex index pairs, and the third vertex of
/// a face that has the edge).
pub fn closed_mesh(case: &TriangleCase) -> (Mesh, Vec<[u32; 3]>) {
    let mut m = Mesh::default();
    let (verts, faces): (Vec<Vec3>, Vec<[u32; 3]>) = if case.octahedron {
        (
            vec![
                Vec3::X,
                -Vec3::X,
                Vec3::Y,
                -Vec3::Y,
                Vec3::Z,
                -Vec3::Z,
                Vec3::X, // a duplicate of vertex 0
            ],
            vec![
                [6, 2, 4],
                [2, 1, 4],
                [1, 3, 4],
                [3, 0, 4],
                [2, 0, 5],
                [1, 2, 5],
                [3, 1, 5],
                [0, 3, 5],
                [0, 6, 4], // zero area: duplicate vertices
            ],
        )
    } else {
        let s = 1.0 / 3f32.sqrt();
        (
            vec![
                Vec3::new(1.0, 1.0, 1.0) * s,
                Vec3::new(1.0, -1.0, -1.0) * s,
                Vec3::new(-1.0, 1.0, -1.0) * s,
                Vec3::new(-1.0, -1.0, 1.0) * s,
            ],
            vec![
                [0, 1, 2],
                [0, 3, 1],
                [0, 2, 3],
                [1, 3, 2],
                [0, 0, 1], // zero area: a repeated index
                [0, 1, 1],
            ],
        )
    };
    let place = |p: Vec3| (p + case.offset) * case.scale;
    m.positions = verts.into_iter().map(place).collect();
    // A collinear sliver along the first edge of the first face.
    let a = m.positions[faces[0][0] as usize];
    let b = m.positions[faces[0][1] as usize];
    m.positions.push(a.lerp(b, 0.5));
    let mid = m.positions.len() as u32 - 1;
    m.triangles = faces.clone();
    m.triangles.push([faces[0][0], mid, faces[0][1]]);
    let mut edges = Vec::new();
    for f in &faces {
        for k in 0..3 {
            let (i, j, o) = (f[k], f[(k + 1) % 3], f[(k + 2) % 3]);
            let p = |i: u32| m.positions[i as usize];
            if p(i) != p(j) && p(o) != p(i) && p(o) != p(j) {
                edges.push([i, j, o]);
            }
        }
    }
    (m, edges)
}

/// The triangle properties for one case: the ray from inside hits the closed mesh (no leak through
/// an edge or a vertex), at a finite point on the aimed-at location, with unit normals and finite
/// uvs; the BVH and the flat loop agree.
pub fn check_triangle(case: &TriangleCase) -> Result<(), String> {
    let (mesh, edges, geo) = triangle_scene(case);
    check_triangle_in(case, &mesh, &edges, &geo)
}

/// The closed mesh of a case, its edges, and the geometry: the mesh plus far copies, enough
/// to go past the flat-loop threshold and through both BVH levels.
fn triangle_scene(case: &TriangleCase) -> (Mesh, Vec<[u32; 3]>, Geometry) {
    let (mesh, edges) = closed_mesh(case);
    let mut builder = GeometryBuilder::default();
    builder.add_mesh(mesh.clone());
    let mut far = mesh.clone();
    for p in &mut far.positions {
        *p += Vec3::splat(100.0 * case.scale);
    }
    for _ in 0..8 {
        builder.add_mesh(far.clone());
    }
    (mesh, edges, builder.build())
}

/// One closed mesh with [`BATCH`] rays (inside point, target edge, position along it, exact).
#[derive(Clone, Debug)]
pub struct TriangleBatch {
    /// The mesh placement and the first ray.
    pub first: TriangleCase,
    /// The other rays.
    pub rays: Vec<([f32; 4], usize, f32, bool)>,
}

/// Strategy for [`TriangleBatch`].
pub fn triangle_batch() -> impl Strategy<Value = TriangleBatch> {
    let weights =
        (0.01f32..1.0, 0.01f32..1.0, 0.01f32..1.0, 0.01f32..1.0).prop_map(|w| [w.0, w.1, w.2, w.3]);
    (
        triangle_case(),
        proptest::collection::vec((weights, 0usize..64, along(), any::<bool>()), BATCH - 1),
    )
        .prop_map(|(first, rays)| TriangleBatch { first, rays })
}

/// [`check_triangle`] on every ray of a batch (the geometry is built once).
pub fn check_triangle_batch(b: &TriangleBatch) -> Result<(), String> {
    let (mesh, edges, geo) = triangle_scene(&b.first);
    check_triangle_in(&b.first, &mesh, &edges, &geo)?;
    for &(inside, target, along, exact_edge) in &b.rays {
        let case = TriangleCase {
            inside,
            target,
            along,
            exact_edge,
            ..b.first.clone()
        };
        check_triangle_in(&case, &mesh, &edges, &geo)
            .map_err(|e| format!("{e} (ray {:?})", (inside, target, along, exact_edge)))?;
    }
    Ok(())
}

fn along() -> impl Strategy<Value = f32> {
    prop_oneof![Just(0.0f32), Just(1.0), Just(0.5), 0.0f32..=1.0]
}

fn check_triangle_in(
    case: &TriangleCase,
    mesh: &Mesh,
    edges: &[[u32; 3]],
    geo: &Geometry,
) -> Result<(), String> {
    let corners: Vec<Vec3> = mesh.positions[..4].to_vec();
    let wsum: f32 = case.inside.iter().sum();
    let inside = if case.octahedron {
        // Inside the octahedron: a point well within |x| + |y| + |z| < 1.
        let w = Vec3::new(case.inside[0], case.inside[1], case.inside[2]) / wsum
            - Vec3::splat(1.0 / 3.0);
        (w * 0.5 + case.offset) * case.scale
    } else {
        corners
            .iter()
            .zip(case.inside)
            .map(|(c, w)| *c * (w / wsum))
            .sum::<Vec3>()
    };
    let [i, j, k] = edges[case.target % edges.len()];
    let p = |i: u32| mesh.positions[i as usize];
    let mut target = p(i).lerp(p(j), case.along);
    if !case.exact_edge {
        // A point of the face next to the edge (or the vertex).
        target = target.lerp(p(k), 1e-3);
    }
    let Some(d) = (target - inside).try_normalize() else {
        return Ok(());
    };
    let ray = Ray::new(inside, d);
    let flat = geo.intersect_flat(&ray);
    let bvh = geo.intersect(&ray);
    let Some(hit) = flat else {
        return Err(format!(
            "the ray from inside {inside} towards {target} escaped the closed mesh"
        ));
    };
    match bvh {
        None => return Err("the BVH missed a hit the flat loop found".into()),
        Some(h) if (h.t - hit.t).abs() > 1e-5 * hit.t.abs().max(1e-30) => {
            return Err(format!("BVH t = {} but flat t = {}", h.t, hit.t))
        }
        _ => {}
    }
    if hit.shape != 0 {
        return Err(format!(
            "hit shape {} instead of the closed mesh",
            hit.shape
        ));
    }
    let dist = (target - inside).length();
    if !(hit.t.is_finite() && hit.t > 0.0) || (hit.t - dist).abs() > 1e-3 * dist {
        return Err(format!("t = {} but the target is {dist} away", hit.t));
    }
    let unit = |v: Vec3| v.is_finite() && (v.length() - 1.0).abs() < 1e-4;
    if !(unit(hit.ng) && unit(hit.ns) && hit.p.is_finite() && hit.uv.is_finite()) {
        return Err(format!("bad hit record {hit:?}"));
    }
    if hit.dpdu.is_nan() || hit.dpdv.is_nan() {
        return Err(format!("NaN derivatives in {hit:?}"));
    }
    if (hit.p - target).length() > 1e-3 * dist.max(case.scale) {
        return Err(format!("hit point {} but the target is {target}", hit.p));
    }
    Ok(())
}
