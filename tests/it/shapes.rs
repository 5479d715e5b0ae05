//! Fibre and yarn shapes (issue 16 point 2): ray–cylinder hits against the analytic answer
//! (distance, normal, uv, the tangent along the axis, a `tangent =` override on top), open ends,
//! a straight tube against the cylinder, a closed tube's area and volume against Pappus (from
//! the mesh and from random lines, Crofton's formulas), and watertightness from inside.

use crate::common::write;
use lustre::geometry::bvh::Geometry;
use lustre::geometry::{spawn_ray, Ray};
use lustre::integrator::aov::{self, Aov};
use lustre::integrator::Counters;
use lustre::load::{load, LoadOptions, Loaded};
use lustre::math::sampling::uniform_sphere;
use lustre::math::{Frame, Rgb, Vec2, Vec3};
use std::f64::consts::PI;

/// Loads a scene whose `shapes` list is `shapes` (Lua), with a constant light.
pub fn load_shapes(shapes: &str) -> anyhow::Result<Loaded> {
    let dir = tempfile::tempdir().unwrap();
    let text = format!(
        "return {{ film = {{ width = 8, height = 8, spp = 1 }},
  lights = {{ {{ type = \"constant\", radiance = 1 }} }},
  materials = {{ silk = {{ type = \"microfacet\", alpha_u = 0.3, alpha_v = 0.05 }} }},
  shapes = {{ {shapes} }} }}"
    );
    let path = write(dir.path(), "scene.lua", &text);
    load(&path, &LoadOptions::default())
}

fn geometry(shapes: &str) -> std::sync::Arc<Geometry> {
    load_shapes(shapes)
        .unwrap_or_else(|e| panic!("{e:#}"))
        .scene
        .geometry
}

/// A small LCG in [0, 1).
pub fn rng(state: &mut u64) -> f32 {
    *state = state
        .wrapping_mul(6364136223846793005)
        .wrapping_add(1442695040888963407);
    ((*state >> 40) as f32) / (1u64 << 24) as f32
}

fn dir(s: &mut u64) -> Vec3 {
    uniform_sphere(Vec2::new(rng(s), rng(s)))
}

/// The analytic open cylinder (base c, unit axis a, length len, radius r, u = 0 along e1, u
/// increasing towards a × e1), in f64.
struct Analytic {
    c: [f64; 3],
    a: [f64; 3],
    e1: [f64; 3],
    len: f64,
    r: f64,
}

fn d3(v: Vec3) -> [f64; 3] {
    [v.x as f64, v.y as f64, v.z as f64]
}
fn dot(a: [f64; 3], b: [f64; 3]) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}
fn sub(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}
fn axpy(s: f64, x: [f64; 3], y: [f64; 3]) -> [f64; 3] {
    [s * x[0] + y[0], s * x[1] + y[1], s * x[2] + y[2]]
}
fn cross(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}

/// What the analytic cylinder says about a ray: distance, normal, uv, and a margin saying how
/// far the ray is from a tangent, axis-parallel or end-edge case (skip the ambiguous ones).
struct Expected {
    t: f64,
    n: [f64; 3],
    uv: (f64, f64),
    margin: f64,
}

impl Analytic {
    fn hit(&self, o: Vec3, d: Vec3) -> Option<Expected> {
        let (o, d) = (d3(o), d3(d));
        let w = sub(o, self.c);
        let wp = axpy(-dot(w, self.a), self.a, w);
        let dp = axpy(-dot(d, self.a), self.a, d);
        let (qa, qb, qc) = (dot(dp, dp), dot(wp, dp), dot(wp, wp) - self.r * self.r);
        let disc = qb * qb - qa * qc;
        if qa < 1e-12 || disc < 0.0 {
            return None;
        }
        let sq = disc.sqrt();
        for t in [(-qb - sq) / qa, (-qb + sq) / qa] {
            let z = dot(axpy(t, d, w), self.a);
            if t > 0.0 && (0.0..=self.len).contains(&z) {
                let q = axpy(t, d, w);
                let radial = axpy(-z, self.a, q);
                let n = [radial[0] / self.r, radial[1] / self.r, radial[2] / self.r];
                let e2 = cross(self.a, self.e1);
                let mut u = dot(n, e2).atan2(dot(n, self.e1)) / (2.0 * PI);
                if u < 0.0 {
                    u += 1.0;
                }
                let margin = (sq / qa.sqrt() / self.r)
                    .min(z.min(self.len - z) / self.len)
                    .min(t.abs());
                return Some(Expected {
                    t,
                    n,
                    uv: (u, z / self.len),
                    margin,
                });
            }
        }
        None
    }
}

fn close(a: Vec3, b: [f64; 3], tol: f64) -> bool {
    (0..3).all(|i| (a[i] as f64 - b[i]).abs() <= tol)
}

fn wrap_diff(a: f64, b: f64) -> f64 {
    let d = (a - b).rem_euclid(1.0);
    d.min(1.0 - d)
}

#[test]
fn cylinder_hits_match_the_analytic_cylinder() {
    // Radius 0.4, length 2 (the scale), turned 37° about (1, 1, 0) and moved.
    let g = geometry(
        r#"{ type = "cylinder", radius = 0.4,
             to_world = { {scale = {1, 1, 2}}, {rotate = {1, 1, 0, 37}}, {translate = {0.3, -0.2, 0.5}} } }"#,
    );
    let rot = glam::Quat::from_axis_angle(Vec3::new(1.0, 1.0, 0.0).normalize(), 37f32.to_radians());
    let cyl = Analytic {
        c: [0.3, -0.2, 0.5],
        a: d3(rot * Vec3::Z),
        e1: d3(rot * Vec3::X),
        len: 2.0,
        r: 0.4,
    };
    let centre = Vec3::new(0.3, -0.2, 0.5) + rot * Vec3::Z;
    let mut s = 3u64;
    let (mut hits, mut inside) = (0, 0);
    for i in 0..20_000 {
        // Origins around the cylinder and (every fourth) inside it.
        let o = if i % 4 == 0 {
            let a = rng(&mut s) as f64 * 2.0 * PI;
            let r = 0.35 * rng(&mut s).sqrt();
            let local = Vec3::new(r * a.cos() as f32, r * a.sin() as f32, 2.0 * rng(&mut s));
            Vec3::new(0.3, -0.2, 0.5) + rot * local
        } else {
            centre + dir(&mut s) * (1.5 + 2.0 * rng(&mut s))
        };
        let target = centre + rot * (Vec3::new(0.5, 0.5, 1.2) * (dir(&mut s)));
        let d = (target - o).normalize();
        let got = g.intersect(&Ray::new(o, d));
        let want = cyl.hit(o, d);
        match (got, want) {
            (Some(h), Some(w)) => {
                assert!(
                    (h.t as f64 - w.t).abs() <= 2e-5 * (1.0 + w.t),
                    "ray {i}: t {} vs {}",
                    h.t,
                    w.t
                );
                assert!(
                    close(h.ng, w.n, 1e-4) && close(h.ns, w.n, 1e-4),
                    "ray {i}: n {} vs {:?}",
                    h.ng,
                    w.n
                );
                assert!(
                    wrap_diff(h.uv.x as f64, w.uv.0) < 1e-4,
                    "ray {i}: u {} vs {}",
                    h.uv.x,
                    w.uv.0
                );
                assert!(
                    (h.uv.y as f64 - w.uv.1).abs() < 1e-4,
                    "ray {i}: v {} vs {}",
                    h.uv.y,
                    w.uv.1
                );
                // The shading tangent is the axis (∂p/∂v, of length 2 here).
                assert!(
                    close(h.dpdu, cyl.a.map(|x| 2.0 * x), 1e-5),
                    "ray {i}: dpdu {}",
                    h.dpdu
                );
                hits += 1;
                inside += (i % 4 == 0) as u32;
            }
            (None, None) => {}
            (_, Some(w)) if w.margin < 1e-3 => {}
            (Some(h), None) => panic!("ray {i}: hit at {} where the cylinder has none", h.t),
            (None, Some(w)) => panic!("ray {i}: missed the cylinder at t = {}", w.t),
        }
    }
    assert!(
        hits > 8000 && inside > 3000,
        "{hits} hits, {inside} from inside"
    );
}

#[test]
fn cylinder_tangent_runs_along_the_axis_and_an_override_turns_it() {
    // A cylinder along x (p0 → p1) seen from +z; the tangent AOV is the axis, and `tangent =
    // 30` turns it by 30° about the normal, towards the binormal n × t.
    let eval = |extra: &str| {
        let l = load_shapes(&format!(
            r#"{{ type = "cylinder", p0 = {{-1, 0, 0}}, p1 = {{1, 0, 0}}, radius = 0.5,
                  material = "silk" {extra} }}"#
        ))
        .unwrap();
        let mut out = [Rgb::ZERO; 2];
        let ray = Ray::new(Vec3::new(0.2, 0.1, 5.0), -Vec3::Z);
        aov::eval(
            &l.scene,
            &ray,
            &[Aov::Tangent, Aov::Normal],
            &mut out,
            &mut Counters::default(),
        );
        let v = |c: Rgb| c;
        (v(out[0]), v(out[1]))
    };
    let (t, n) = eval("");
    assert!((t - Vec3::X).length() < 1e-5, "tangent {t}");
    let expect_n = Vec3::new(0.0, 0.1, (0.25f32 - 0.01).sqrt()) / 0.5;
    assert!((n - expect_n).length() < 1e-4, "normal {n}");
    let (t30, _) = eval(", tangent = 30");
    let b = n.cross(Vec3::X);
    let want = Vec3::X * 30f32.to_radians().cos() + b * 30f32.to_radians().sin();
    assert!(
        (t30 - want).length() < 1e-4,
        "turned tangent {t30} vs {want}"
    );
}

#[test]
fn open_ends_let_rays_in_to_hit_the_inside() {
    let g = geometry(r#"{ type = "cylinder" }"#);
    let cyl = Analytic {
        c: [0.0; 3],
        a: [0.0, 0.0, 1.0],
        e1: [1.0, 0.0, 0.0],
        len: 1.0,
        r: 1.0,
    };
    // Through the top opening: the hit is on the inside of the wall (the normal faces away).
    let (o, d) = (
        Vec3::new(0.2, 0.1, 3.0),
        Vec3::new(0.3, 0.1, -1.0).normalize(),
    );
    let h = g.intersect(&Ray::new(o, d)).expect("the inside wall");
    let w = cyl.hit(o, d).unwrap();
    assert!(
        (h.t as f64 - w.t).abs() < 1e-5 && h.ng.dot(d) > 0.0,
        "{h:?}"
    );
    assert!(h.p.z > 0.0 && h.p.z < 1.0);
    // Along the axis inside: no caps, nothing to hit; out of the bottom the same.
    assert!(g
        .intersect(&Ray::new(Vec3::new(0.5, 0.0, 3.0), -Vec3::Z))
        .is_none());
    assert!(g
        .intersect(&Ray::new(Vec3::new(0.5, 0.0, 0.5), -Vec3::Z))
        .is_none());
    // Leaving the inside of the wall across the tube reaches the opposite wall, a diameter away.
    let across = Vec3::new(-h.ng.x, -h.ng.y, 0.0).normalize();
    let next = g
        .intersect(&spawn_ray(h.p, h.ng, across))
        .expect("the opposite wall");
    assert!(
        (next.t - 2.0).abs() < 1e-4 && next.ng.dot(across) > 0.99,
        "{next:?}"
    );
}

/// Hits on `a` and `b` for rays that hit both away from grazing angles and the ends agree:
/// distance, shading normal, uv (u modulo 1) and the tangent direction.
fn assert_same_surface(a: &Geometry, b: &Geometry, tol_t: f32, tol_n: f32, tol_u: f64) {
    let mut s = 17u64;
    let mut compared = 0;
    for i in 0..20_000 {
        let o = Vec3::new(0.0, 0.0, 0.5) + dir(&mut s) * 2.5;
        let target = Vec3::new(rng(&mut s) - 0.5, rng(&mut s) - 0.5, rng(&mut s));
        let d = (target - o).normalize();
        let ray = Ray::new(o, d);
        let (Some(ha), Some(hb)) = (a.intersect(&ray), b.intersect(&ray)) else {
            continue;
        };
        if ha.ng.dot(d).abs() < 0.2 || ha.p.z < 0.02 || ha.p.z > 0.98 {
            continue;
        }
        assert!(
            (ha.t - hb.t).abs() <= tol_t,
            "ray {i}: t {} vs {}",
            ha.t,
            hb.t
        );
        assert!(
            (ha.ns - hb.ns).length() <= tol_n,
            "ray {i}: n {} vs {}",
            ha.ns,
            hb.ns
        );
        assert!(
            wrap_diff(ha.uv.x as f64, hb.uv.x as f64) <= tol_u,
            "ray {i}: u {} vs {}",
            ha.uv.x,
            hb.uv.x
        );
        assert!(
            (ha.uv.y - hb.uv.y).abs() <= 1e-3,
            "ray {i}: v {} vs {}",
            ha.uv.y,
            hb.uv.y
        );
        let (ta, tb) = (ha.dpdu.normalize(), hb.dpdu.normalize());
        assert!((ta - tb).length() <= 1e-4, "ray {i}: tangent {ta} vs {tb}");
        compared += 1;
    }
    assert!(compared > 5000, "only {compared} rays compared");
}

#[test]
fn a_straight_tube_is_the_cylinder() {
    let cyl = geometry(r#"{ type = "cylinder", radius = 0.5 }"#);
    for curve in ["smooth", "polyline"] {
        // Uneven spacing along the line; u starts at +x as on the cylinder.
        let tube = geometry(&format!(
            r#"{{ type = "tube", curve = "{curve}", points = {{ {{0, 0, 0}}, {{0, 0, 0.3}}, {{0, 0, 1}} }},
                  radius = 0.5, sides = 512 }}"#
        ));
        // Chords of a 512-gon lie within r (1 − cos(π/512)) ≈ 1e-5 of the circle.
        assert_same_surface(&cyl, &tube, 1e-4, 1e-3, 2e-4);
    }
}

/// Ramanujan's second approximation of an ellipse's perimeter (relative error < 1e-9 here).
fn ellipse_perimeter(a: f64, b: f64) -> f64 {
    let h = ((a - b) / (a + b)).powi(2);
    PI * (a + b) * (1.0 + 3.0 * h / (10.0 + (4.0 - 3.0 * h).sqrt()))
}

/// A closed tube around the circle of radius 1 in the xy plane (48 points).
fn ring_tube(radius: &str, curve: &str) -> String {
    let pts: Vec<String> = (0..48)
        .map(|i| {
            let a = i as f64 / 48.0 * 2.0 * PI;
            format!("{{{}, {}, 0}}", a.cos(), a.sin())
        })
        .collect();
    format!(
        r#"{{ type = "tube", closed = true, curve = "{curve}", points = {{ {} }}, radius = {radius},
              sides = 96, steps = 8 }}"#,
        pts.join(", ")
    )
}

/// Line statistics over uniform isotropic lines through the sphere of radius `rb` at the
/// origin: (mean crossings, mean length inside, lines with an odd number of crossings).
fn crofton(g: &Geometry, rb: f32, lines: usize) -> (f64, f64, usize) {
    let mut s = 5u64;
    let (mut crossings, mut inside, mut odd) = (0u64, 0.0f64, 0);
    for _ in 0..lines {
        let d = dir(&mut s);
        let f = Frame::from_normal(d);
        let (r, a) = (
            rb * rng(&mut s).sqrt(),
            rng(&mut s) * 2.0 * std::f32::consts::PI,
        );
        let o = f.t * (r * a.cos()) + f.b * (r * a.sin()) - d * (2.0 * rb);
        let mut ray = Ray::new(o, d);
        let (mut n, mut entered) = (0, 0.0f64);
        while let Some(h) = g.intersect(&ray) {
            let along = (h.p - o).dot(d) as f64;
            if n % 2 == 0 {
                entered = along;
            } else {
                inside += along - entered;
            }
            n += 1;
            ray = spawn_ray(h.p, h.ng, d);
            assert!(n < 64, "a line crosses the tube more than 64 times");
        }
        odd += n % 2;
        crossings += n as u64;
    }
    (crossings as f64 / lines as f64, inside / lines as f64, odd)
}

#[test]
fn closed_tubes_have_the_area_and_volume_of_pappus() {
    // (radius key, semi-axis along up = z, semi-axis in the plane, curve)
    for (radius, a, b, curve) in [
        ("0.2", 0.2, 0.2, "smooth"),
        ("{0.1, 0.25}", 0.1, 0.25, "smooth"),
        ("0.2", 0.2, 0.2, "polyline"),
    ] {
        let l = load_shapes(&ring_tube(radius, curve)).unwrap();
        let g = &l.scene.geometry;
        let mesh = &g.meshes[0].mesh;
        // A mitred polyline ring is a prism ring around the inscribed 48-gon: Pappus holds
        // with the polygon's length (the section is symmetric, the mitres cancel).
        let big_r = if curve == "polyline" {
            48.0 * 2.0 * (PI / 48.0).sin() / (2.0 * PI)
        } else {
            1.0
        };
        let area = 2.0 * PI * big_r * ellipse_perimeter(a, b);
        let volume = 2.0 * PI * big_r * PI * a * b;
        let m_area = mesh.area() as f64;
        let m_vol: f64 = mesh
            .triangles
            .iter()
            .map(|t| {
                let [p, q, r] = t.map(|i| d3(mesh.positions[i as usize]));
                dot(p, cross(q, r)) / 6.0
            })
            .sum();
        let what = format!("{curve} {radius}");
        eprintln!("{what}: area {area:.5}, mesh {m_area:.5}; volume {volume:.6}, mesh {m_vol:.6}");
        assert!(
            (m_area / area - 1.0).abs() < 2e-3,
            "{what}: mesh area {m_area} vs {area}"
        );
        assert!(
            (m_vol / volume - 1.0).abs() < 2e-3,
            "{what}: mesh volume {m_vol} vs {volume}"
        );
        // Crofton: E[crossings] = 2A / (4π rb²), E[length inside] = 4V / (4π rb²).
        let rb = 1.4f32;
        let sphere = 4.0 * PI * (rb as f64).powi(2);
        let (n, len, odd) = crofton(g, rb, 60_000);
        assert_eq!(
            odd, 0,
            "{what}: lines with an odd number of crossings (a leak)"
        );
        let (a_est, v_est) = (n * sphere / 2.0, len * sphere / 4.0);
        eprintln!("{what}: from 60000 lines: area {a_est:.4}, volume {v_est:.5}");
        assert!(
            (a_est / area - 1.0).abs() < 0.03,
            "{what}: area from lines {a_est} vs {area}"
        );
        assert!(
            (v_est / volume - 1.0).abs() < 0.05,
            "{what}: volume from lines {v_est} vs {volume}"
        );
    }
}

#[test]
fn rays_from_inside_a_closed_tube_all_hit_its_wall() {
    for (radius, curve) in [
        ("0.2", "smooth"),
        ("{0.08, 0.2}", "smooth"),
        ("0.15", "polyline"),
    ] {
        let l = load_shapes(&ring_tube(radius, curve)).unwrap();
        let g = &l.scene.geometry;
        let mesh = &g.meshes[0].mesh;
        let mut s = 11u64;
        let mut escaped = 0;
        let n = 30_000;
        for i in 0..n {
            // A point near the centre curve (well inside either section).
            let a = rng(&mut s) * 2.0 * std::f32::consts::PI;
            let c = Vec3::new(a.cos(), a.sin(), 0.0) * (0.98 + 0.04 * rng(&mut s))
                + Vec3::Z * (0.06 * rng(&mut s) - 0.03);
            // Every third ray aims exactly at a vertex (the seam and the closing ring among
            // them), every third at an edge midpoint; the rest go anywhere.
            let d = match i % 3 {
                0 => (mesh.positions[(i * 7919) % mesh.positions.len()] - c).normalize(),
                1 => {
                    let t = mesh.triangles[(i * 104_729) % mesh.triangles.len()];
                    let m = (mesh.positions[t[0] as usize] + mesh.positions[t[1] as usize]) * 0.5;
                    (m - c).normalize()
                }
                _ => dir(&mut s),
            };
            match g.intersect(&Ray::new(c, d)) {
                // (A ray that grazes out through a facet and back in may report the re-entry
                // first; leaving the closed mesh without any hit is what must never happen.)
                Some(h) if h.t.is_finite() && h.p.is_finite() => {}
                h => {
                    eprintln!("{curve} {radius}: ray {i} from {c} along {d}: {h:?}");
                    escaped += 1
                }
            }
            if !g.occluded(&Ray {
                tmax: 10.0,
                ..Ray::new(c, d)
            }) {
                escaped += 1;
            }
        }
        assert_eq!(
            escaped, 0,
            "{curve} {radius}: {escaped} of {n} rays escaped"
        );
    }
}

#[test]
fn an_elliptical_section_puts_a_along_up_and_a_growing_radius_tilts_the_normal() {
    let hit = |g: &Geometry, o: Vec3, d: Vec3| g.intersect(&Ray::new(o, d)).expect("a hit");
    // Semi-axes {a, b} = {0.1, 0.3} along x: a lies along `up` projected off the curve.
    for (up, a_axis, b_axis) in [
        ("{0.5, 1, 0}", Vec3::Y, Vec3::Z),
        ("{0, 0, 1}", Vec3::Z, -Vec3::Y),
    ] {
        let g = geometry(&format!(
            r#"{{ type = "tube", points = {{ {{-1, 0, 0}}, {{1, 0, 0}} }}, radius = {{0.1, 0.3}},
                  up = {up}, sides = 256 }}"#
        ));
        let ha = hit(&g, a_axis * 2.0, -a_axis);
        let hb = hit(&g, b_axis * 2.0, -b_axis);
        assert!(
            (ha.t - 1.9).abs() < 1e-4 && (hb.t - 1.7).abs() < 1e-4,
            "up {up}: {} {}",
            ha.t,
            hb.t
        );
        // u = 0 on the a axis, ¼ on tangent × a (the b axis).
        assert!(
            wrap_diff(ha.uv.x as f64, 0.0) < 1e-3 && (hb.uv.x - 0.25).abs() < 1e-3,
            "up {up}"
        );
        assert!(
            (ha.ns - a_axis).length() < 1e-4 && (hb.ns - b_axis).length() < 1e-4,
            "up {up}"
        );
    }
    // Radii 0.1 → 0.3 over a length of 2: a cone with slope 0.1; at the middle r = 0.2 and
    // the normal leans back against the growth: (−0.1, 1) / √1.01 in the (x, radial) plane.
    let g = geometry(
        r#"{ type = "tube", points = { {-1, 0, 0}, {1, 0, 0} }, radii = {0.1, 0.3}, sides = 256 }"#,
    );
    let h = hit(&g, Vec3::new(0.0, 0.0, 2.0), -Vec3::Z);
    assert!((h.t - 1.8).abs() < 1e-4, "{}", h.t);
    let want = Vec3::new(-0.1, 0.0, 1.0) / 1.01f32.sqrt();
    assert!((h.ns - want).length() < 1e-3, "{} vs {want}", h.ns);
    assert!(
        (h.dpdu.normalize() - Vec3::X).length() < 1e-5,
        "tangent {}",
        h.dpdu
    );
}
