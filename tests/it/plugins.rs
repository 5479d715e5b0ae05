//! Every registered plugin declares its parameters, the declarations are consistent and agree with
//! the source files' header comments, bad values quote the declared meaning and range, and
//! `lustre plugins` shows them.

use crate::common;
use common::write;
use lustre::docs as doc;
use lustre::docs::catalog::{self, Section};
use lustre::load::{load, LoadOptions};
use lustre::params::{Bound, Default, Info, Kind, Param, Range, Type};
use std::collections::BTreeSet;
use std::process::Command;

fn all_params(p: &Info) -> Vec<&'static Param> {
    p.common.iter().chain(p.params.iter()).collect()
}

/// Checks one declaration: a meaning, a default that is a valid value of its type.
fn check_param(owner: &str, p: &Param, problems: &mut Vec<String>) {
    let at = format!("{owner}.{}", p.name);
    if p.doc.trim().is_empty() {
        problems.push(format!("{at}: no meaning"));
    }
    // Lowercase words with underscores, digits after the first letter (`p0`, `p1`).
    let plain = p.name.starts_with(|c: char| c.is_ascii_lowercase())
        && p.name
            .chars()
            .all(|c| c.is_ascii_lowercase() || c.is_ascii_digit() || c == '_');
    if !plain {
        problems.push(format!("{at}: not a plain key"));
    }
    let alts = p.ty.alternatives();
    let ok = match &p.default {
        Default::Required | Default::Absent => true,
        Default::Computed(text) => !text.trim().is_empty(),
        Default::Number(x) => alts.iter().any(|t| match t {
            Type::Number(r) | Type::Integer(r) | Type::Color(r) | Type::Texture(r) => {
                r.contains(*x)
            }
            _ => false,
        }),
        Default::Integer(i) => alts
            .iter()
            .any(|t| matches!(t, Type::Integer(r) if r.contains(*i as f64))),
        Default::Bool(_) => alts.iter().any(|t| matches!(t, Type::Bool)),
        Default::Str(s) => alts.iter().any(|t| match t {
            Type::Choice(c) => c.contains(s),
            Type::Str | Type::File => true,
            _ => false,
        }),
        Default::Numbers(v) => alts.iter().any(|t| match t {
            Type::Vec3 => v.len() == 3,
            Type::Numbers(n, _) => v.len() == *n,
            Type::Color(r) | Type::Texture(r) => v.len() == 3 && v.iter().all(|x| r.contains(*x)),
            Type::List(_) => true,
            _ => false,
        }),
    };
    if !ok {
        problems.push(format!(
            "{at}: the default {} is not a {}",
            p.default.show(),
            p.ty.short()
        ));
    }
}

#[test]
fn every_plugin_and_table_declares_its_parameters_with_meanings() {
    let mut problems = Vec::new();
    let sections = catalog::sections();
    assert_eq!(sections.len(), Kind::ALL.len());
    for s in &sections {
        assert!(!s.plugins.is_empty(), "no {} plugins", s.kind.word());
        let mut names = BTreeSet::new();
        for p in &s.plugins {
            let owner = format!("{} {}", p.kind.word(), p.name);
            if !names.insert(p.name) {
                problems.push(format!("{owner}: registered twice"));
            }
            if p.doc.trim().is_empty() || p.example.trim().is_empty() {
                problems.push(format!("{owner}: no doc or no example"));
            }
            if !p.example.contains(&format!("type = \"{}\"", p.name)) {
                problems.push(format!("{owner}: the example does not use it"));
            }
            let mut keys = BTreeSet::from(["type"]);
            for param in all_params(p) {
                if !keys.insert(param.name) {
                    problems.push(format!("{owner}: {} declared twice", param.name));
                }
                check_param(&owner, param, &mut problems);
            }
        }
    }
    for t in catalog::tables() {
        let mut keys = BTreeSet::new();
        for p in t.params {
            if !keys.insert(p.name) {
                problems.push(format!("{}: {} declared twice", t.name, p.name));
            }
            check_param(t.name, p, &mut problems);
        }
        assert!(!t.example.is_empty() && !t.doc.is_empty(), "{}", t.name);
    }
    assert!(problems.is_empty(), "\n{}", problems.join("\n"));
}

/// The `//!` header of a source file, with backticks dropped and whitespace collapsed per bullet.
fn header_bullets(source: &str) -> Vec<String> {
    let text = std::fs::read_to_string(source).unwrap_or_else(|e| panic!("{source}: {e}"));
    let mut bullets: Vec<String> = Vec::new();
    let mut in_bullet = false;
    for line in text.lines().take_while(|l| l.starts_with("//!")) {
        let l = line.trim_start_matches("//!").trim();
        if let Some(b) = l.strip_prefix("- ") {
            bullets.push(b.to_string());
            in_bullet = true;
        } else if l.is_empty() {
            in_bullet = false;
        } else if in_bullet {
            if let Some(last) = bullets.last_mut() {
                last.push(' ');
                last.push_str(l);
            }
        }
    }
    bullets
}

fn plain(s: &str) -> String {
    s.replace('`', "")
        .split_whitespace()
        .collect::<Vec<_>>()
        .join(" ")
}

/// The file whose header documents a kind's common keys.
fn common_source(kind: Kind) -> &'static str {
    match kind {
        Kind::Shape => "src/load/shapes.rs",
        Kind::FrameMap => "src/framemap/mod.rs",
        Kind::Microsurface => "src/microsurface/mod.rs",
        _ => "",
    }
}

/// Checks that a header documents `params`: each is named in a bullet, and a bullet naming it
/// states its default (or says "required").
fn check_header(source: &str, params: &[&Param], problems: &mut Vec<String>) {
    let bullets = header_bullets(source);
    for p in params {
        let tick = format!("`{}`", p.name);
        let text = std::fs::read_to_string(source).unwrap();
        let header: String = text
            .lines()
            .take_while(|l| l.starts_with("//!"))
            .collect::<Vec<_>>()
            .join("\n");
        if !header.contains(&tick) {
            problems.push(format!("{source}: the header does not list {tick}"));
            continue;
        }
        let expected = match &p.default {
            Default::Required => Some("required".to_string()),
            Default::Absent | Default::Computed(_) => None,
            d => Some(plain(&d.show())),
        };
        if let Some(expected) = expected {
            let documented = bullets
                .iter()
                .filter(|b| b.contains(&tick))
                .any(|b| plain(b).contains(&expected));
            if !documented {
                problems.push(format!(
                    "{source}: the bullet for {tick} does not state {expected:?}"
                ));
            }
        }
    }
}

#[test]
fn source_headers_list_every_declared_parameter_with_its_default() {
    let mut problems = Vec::new();
    let sections: Vec<Section> = catalog::sections();
    for s in &sections {
        let mut declared_in_file: std::collections::BTreeMap<&str, BTreeSet<&str>> =
            std::collections::BTreeMap::new();
        for p in &s.plugins {
            check_header(
                p.source,
                &p.params.iter().collect::<Vec<_>>(),
                &mut problems,
            );
            declared_in_file
                .entry(p.source)
                .or_default()
                .extend(all_params(p).iter().map(|q| q.name));
        }
        if s.kind == Kind::Shape {
            // The keys the scene loader reads on every entry of `shapes`.
            declared_in_file
                .entry(common_source(s.kind))
                .or_default()
                .extend(lustre::load::shapes::ENTRY_KEYS.iter().map(|q| q.name));
        }
        let common = common_source(s.kind);
        if !common.is_empty() {
            check_header(common, &s.common.iter().collect::<Vec<_>>(), &mut problems);
        }
        // Conversely, every parameter bullet of a plugin's header is declared.
        for (source, declared) in declared_in_file {
            for b in header_bullets(source) {
                let named: Vec<&str> = b
                    .split(['(', ':'])
                    .next()
                    .unwrap_or_default()
                    .split(", ")
                    .filter_map(|w| w.trim().strip_prefix('`')?.strip_suffix('`'))
                    .collect();
                for n in named {
                    let is_plugin = s.plugins.iter().any(|p| p.name == n);
                    if !is_plugin && !declared.contains(n) && n != "type" {
                        problems.push(format!("{source}: the header lists `{n}`, not declared"));
                    }
                }
            }
        }
    }
    // The plain tables read in files of their own.
    for (source, table) in [
        ("src/film/mod.rs", &lustre::film::FILM),
        ("src/camera.rs", &lustre::camera::CAMERA),
    ] {
        check_header(
            source,
            &table.params.iter().collect::<Vec<_>>(),
            &mut problems,
        );
    }
    assert!(problems.is_empty(), "\n{}", problems.join("\n"));
}

/// The key path of a plugin's parameters in its example scene (see `doc::example_scene`).
fn path_in_example(kind: Kind) -> &'static str {
    match kind {
        Kind::Material => "materials.m",
        Kind::Shape => "shapes[1]",
        Kind::Light => "lights[1]",
        Kind::Integrator => "integrator",
        Kind::FrameMap => "shapes[1].frame_map",
        Kind::ColorMap => "materials.m.reflectance",
        Kind::Microsurface => "materials.m.microsurface",
    }
}

/// A value outside a range, if the range has a finite end.
fn outside(r: &Range, integer: bool) -> Option<f64> {
    match (r.lo, r.hi) {
        (Bound::Closed(a), _) => Some(a - 1.0),
        (Bound::Open(a), _) => Some(a),
        (_, Bound::Closed(b)) => Some(b + 1.0),
        (_, Bound::Open(b)) => Some(b),
        _ if integer => Some(0.5),
        _ => None,
    }
}

#[test]
fn out_of_range_values_are_errors_that_quote_the_meaning_and_range() {
    crate::common::private_cache();
    let dir = tempfile::tempdir().unwrap();
    std::fs::create_dir_all(dir.path().join("meshes")).unwrap();
    std::fs::copy(
        "scenes/meshes/torus.obj",
        dir.path().join("meshes/torus.obj"),
    )
    .unwrap();
    let img = lustre::film::Image::new(8, 8);
    for name in ["texture.png", "heights.png"] {
        lustre::film::output::write(&img, &dir.path().join(name)).unwrap();
    }
    lustre::brdf::measured::synth::write_example(&dir.path().join("measured.bsdf")).unwrap();
    std::fs::copy("scenes/envmaps/sky.exr", dir.path().join("sky.exr")).unwrap();
    // Parameters whose factory checks a combination first, with the message it gives instead.
    let combined = [
        (
            "microfacet",
            "alpha",
            "give either alpha or alpha_u and alpha_v",
        ),
        (
            "rough_dielectric",
            "alpha",
            "give either alpha or alpha_u and alpha_v",
        ),
        (
            "kirchhoff",
            "spectral",
            "give either spectral or wavelengths",
        ),
        ("threads", "crimp", "only woven threads have a crimp"),
    ];
    let mut checked = 0;
    let mut problems = Vec::new();
    for p in catalog::plugins() {
        let base = doc::example_scene(p.kind.slug(), p.example).unwrap();
        for param in all_params(&p) {
            let (range, integer) = match param.ty.alternatives().first() {
                Some(Type::Number(r)) => (*r, false),
                Some(Type::Integer(r)) => (*r, true),
                _ => continue,
            };
            let Some(bad) = outside(&range, integer) else {
                continue;
            };
            let key = format!("{}.{}", path_in_example(p.kind), param.name);
            let scene = write(dir.path(), "scene.lua", &base);
            let opts = LoadOptions {
                overrides: vec![format!("{key}={bad}")],
                ..LoadOptions::default()
            };
            let e = match load(&scene, &opts) {
                Ok(_) => {
                    problems.push(format!("{} {key}={bad} loads", p.name));
                    continue;
                }
                Err(e) => format!("{e:#}"),
            };
            let shown = lustre::params::value::show_number(bad);
            let expected = format!("scene.lua: {key}: {}; got {shown}", param.expects());
            let alternative = combined
                .iter()
                .find(|(plugin, name, _)| *plugin == p.name && *name == param.name);
            let ok = e.ends_with(&expected)
                || alternative.is_some_and(|(_, _, msg)| e.contains(msg))
                // Integer options with a range message of their own (cells are checked as a pair).
                || (param.name == "max_depth" && bad == 0.5 && e.contains(&expected));
            if !ok {
                problems.push(format!(
                    "{} {key}={bad}:\n    {e}\n    expected {expected}",
                    p.name
                ));
            }
            checked += 1;
        }
    }
    assert!(checked >= 40, "only {checked} parameters checked");
    assert!(problems.is_empty(), "\n{}", problems.join("\n"));
}

#[test]
fn the_issue_example_reads_as_promised() {
    let dir = tempfile::tempdir().unwrap();
    let scene = write(
        dir.path(),
        "scene.lua",
        r#"return { materials = { steel = { type = "microfacet", alpha_u = -1, alpha_v = 0.3 } } }"#,
    );
    let e = format!("{:#}", load(&scene, &LoadOptions::default()).err().unwrap());
    assert!(
        e.ends_with(
            "scene.lua: materials.steel.alpha_u: roughness along the tangent (give alpha_u and \
             alpha_v together, instead of alpha), a number in [0.0001, 1]; got -1"
        ),
        "{e}"
    );
    // A key the plugin does not declare lists the declared ones; a declared key of another
    // plugin is not accepted either.
    let scene = write(
        dir.path(),
        "scene.lua",
        r#"return { shapes = { { type = "sphere", file = "x.obj" } } }"#,
    );
    let e = format!("{:#}", load(&scene, &LoadOptions::default()).err().unwrap());
    assert!(e.contains("shapes[1].file: unknown key"), "{e}");
    assert!(
        e.contains("known: material, tangent, frame_map, type, to_world, center, radius"),
        "{e}"
    );
}

fn lustre(args: &[&str]) -> (Option<i32>, String, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_lustre"))
        .args(args)
        .output()
        .unwrap();
    (
        out.status.code(),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

#[test]
fn lustre_plugins_lists_every_plugin_and_shows_one() {
    let (code, listing, _) = lustre(&["plugins"]);
    assert_eq!(code, Some(0));
    for s in catalog::sections() {
        let heading = format!("\n{} (", s.kind.plural().to_lowercase());
        let start = listing
            .find(&heading)
            .unwrap_or_else(|| panic!("no {heading:?}"));
        let block = &listing[start + 1..];
        let block = &block[..block.find("\n\n").unwrap_or(block.len())];
        for p in &s.plugins {
            assert!(
                block
                    .lines()
                    .any(|l| l.trim_start().starts_with(p.name) && l.contains(p.doc)),
                "{} missing under {}",
                p.name,
                s.kind.plural()
            );
        }
    }
    for t in catalog::tables() {
        assert!(listing.contains(t.name), "{}", t.name);
    }

    let (code, shown, _) = lustre(&["plugins", "microfacet"]);
    assert_eq!(code, Some(0));
    for p in lustre::brdf::BRDFS.get("microfacet").unwrap().params {
        assert!(
            shown.contains(p.name) && shown.contains(p.doc),
            "{}",
            p.name
        );
        assert!(shown.contains(&p.ty.short()), "{}", p.ty.short());
        if let Default::Number(_) | Default::Str(_) | Default::Numbers(_) = p.default {
            assert!(
                shown.contains(&format!("default {}", p.default.show())),
                "{}",
                p.name
            );
        }
    }
    assert!(shown.contains("example:") && shown.contains("alpha_u = 0.05"));

    // A name two kinds share shows both; KIND.NAME picks one.
    let (_, both, _) = lustre(&["plugins", "stripes"]);
    assert!(both.contains("frame map stripes") && both.contains("color map stripes"));
    let (_, one, _) = lustre(&["plugins", "color_map.stripes"]);
    assert!(!one.contains("frame map stripes") && one.contains("color map stripes"));
    let (_, film, _) = lustre(&["plugins", "film"]);
    assert!(film.contains("spp") && film.contains("samples per pixel"));

    let (code, _, err) = lustre(&["plugins", "microfacte"]);
    assert_eq!(code, Some(1));
    assert!(err.contains("did you mean \"microfacet\""), "{err}");
    assert!(!err.contains("panicked"));

    let (_, md, _) = lustre(&["plugins", "--markdown"]);
    assert_eq!(md, doc::markdown());
    let (_, types, _) = lustre(&["plugins", "--luals"]);
    assert_eq!(types, doc::luals());
}
