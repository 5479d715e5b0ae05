//! Inline meshes (issue 16 point 2): the same data inline (flat lists or tuples) and in an OBJ
//! file give bit-identical hits; given tangents are the hit's tangent; bad data of every shape
//! of issue 16 is an error that names its key path.

use crate::common::write;
use crate::shapes::{load_shapes, rng};
use lustre::geometry::mesh::Mesh;
use lustre::geometry::Ray;
use lustre::load::{load, LoadOptions};
use lustre::math::sampling::uniform_sphere;
use lustre::math::{Vec2, Vec3};

/// A bumpy 9 × 9 grid with normals and uvs, every number a multiple of 1/64 (exact in decimal,
/// f32 and f64, so the Lua and OBJ paths read the same bits).
fn grid() -> Mesh {
    let mut m = Mesh::default();
    for j in 0..9 {
        for i in 0..9 {
            let h = ((i * j) % 5) as f32 / 16.0;
            m.positions
                .push(Vec3::new(i as f32 / 8.0, j as f32 / 8.0, h));
            m.normals
                .push(Vec3::new((i % 3) as f32 / 8.0, (j % 2) as f32 / 8.0, 1.0));
            m.uvs.push(Vec2::new(i as f32 / 8.0, j as f32 / 64.0));
        }
    }
    for j in 0..8u32 {
        for i in 0..8u32 {
            let (a, b, c, d) = (
                j * 9 + i,
                j * 9 + i + 1,
                (j + 1) * 9 + i,
                (j + 1) * 9 + i + 1,
            );
            m.triangles.push([a, b, d]);
            m.triangles.push([a, d, c]);
        }
    }
    m
}

fn flat(v: impl Iterator<Item = f32>) -> String {
    v.map(|x| x.to_string()).collect::<Vec<_>>().join(", ")
}

fn tuples<const N: usize>(v: impl Iterator<Item = [f32; N]>) -> String {
    v.map(|t| format!("{{{}}}", flat(t.into_iter())))
        .collect::<Vec<_>>()
        .join(", ")
}

#[test]
fn inline_meshes_hit_exactly_like_the_obj_mesh() {
    let m = grid();
    let dir = tempfile::tempdir().unwrap();
    write(dir.path(), "grid.obj", &m.to_obj());
    let place =
        r#"to_world = { {rotate = {1, 0, 0, -60}}, {translate = {0, 0.2, 0}} }, material = "silk""#;
    let scene = |shape: String| {
        let text = format!(
            "return {{ materials = {{ silk = {{ type = \"microfacet\", alpha_u = 0.3, alpha_v = 0.05 }} }},
  shapes = {{ {shape} }} }}"
        );
        let path = write(dir.path(), "scene.lua", &text);
        load(&path, &LoadOptions::default()).unwrap_or_else(|e| panic!("{e:#}"))
    };
    let obj = scene(format!(
        r#"{{ type = "mesh", file = "grid.obj", {place} }}"#
    ));
    let flat_data = scene(format!(
        r#"{{ type = "mesh", positions = {{ {} }}, normals = {{ {} }}, uvs = {{ {} }}, indices = {{ {} }}, {place} }}"#,
        flat(m.positions.iter().flat_map(|p| p.to_array())),
        flat(m.normals.iter().flat_map(|p| p.to_array())),
        flat(m.uvs.iter().flat_map(|p| p.to_array())),
        flat(m.triangles.iter().flatten().map(|&i| i as f32)),
    ));
    let tuple_data = scene(format!(
        r#"{{ type = "mesh", positions = {{ {} }}, normals = {{ {} }}, uvs = {{ {} }}, indices = {{ {} }}, {place} }}"#,
        tuples(m.positions.iter().map(|p| p.to_array())),
        tuples(m.normals.iter().map(|p| p.to_array())),
        tuples(m.uvs.iter().map(|p| p.to_array())),
        tuples(m.triangles.iter().map(|t| t.map(|i| i as f32))),
    ));
    let mut s = 23u64;
    let mut hits = 0;
    for i in 0..20_000 {
        let o = uniform_sphere(Vec2::new(rng(&mut s), rng(&mut s))) * 3.0;
        let target = Vec3::new(rng(&mut s), rng(&mut s) * 0.8, -rng(&mut s) * 0.8);
        let ray = Ray::new(o, (target - o).normalize());
        let want = obj.scene.geometry.intersect(&ray);
        for other in [&flat_data, &tuple_data] {
            let got = other.scene.geometry.intersect(&ray);
            let key = |h: Option<lustre::geometry::Hit>| {
                h.map(|h| format!("{:?} {} {} {} {} {}", h.t, h.p, h.ng, h.ns, h.uv, h.dpdu))
            };
            assert_eq!(key(got), key(want), "ray {i}");
        }
        hits += want.is_some() as u32;
    }
    assert!(hits > 3000, "{hits} hits");
}

#[test]
fn inline_tangents_are_the_hits_tangent() {
    let g = load_shapes(
        r#"{ type = "mesh", positions = { {0, 0, 0}, {1, 0, 0}, {0, 1, 0} }, indices = {0, 1, 2},
             tangents = { {1, 1, 0}, {1, 1, 0}, {1, 1, 0} }, to_world = { {scale = {2, 1, 1}} } }"#,
    )
    .unwrap()
    .scene
    .geometry;
    let h = g
        .intersect(&Ray::new(Vec3::new(0.3, 0.3, 1.0), -Vec3::Z))
        .unwrap();
    // Tangents are directions: placed by to_world (x doubled) and normalized.
    assert!(
        (h.dpdu - Vec3::new(2.0, 1.0, 0.0).normalize()).length() < 1e-6,
        "{}",
        h.dpdu
    );
}

#[test]
fn bad_shape_data_is_an_error_naming_its_key_path() {
    let tri = "positions = { {0, 0, 0}, {1, 0, 0}, {0, 1, 0} }";
    let cases = [
        (
            "{ type = \"mesh\", positions = {0, 0, 0, 1, 0, 0, 0}, indices = {0, 1, 2} }".to_string(),
            "shapes[1].positions: a flat list of positions needs a multiple of 3 numbers, got 7",
        ),
        (
            format!("{{ type = \"mesh\", {tri}, indices = {{ {{0, 1, 2}}, {{0, 2, 3}} }} }}"),
            "shapes[1].indices[2][3]: index 3 is not a vertex: indices are 0-based integers below the number of positions (3)",
        ),
        (
            format!("{{ type = \"mesh\", {tri}, indices = {{0, 1, 2, 2, 1, 9}} }}"),
            "shapes[1].indices[6]: index 9 is not a vertex",
        ),
        (
            format!("{{ type = \"mesh\", {tri}, indices = {{0, 1.5, 2}} }}"),
            "shapes[1].indices[2]: index 1.5 is not a vertex",
        ),
        (
            format!("{{ type = \"mesh\", {tri}, indices = {{0, 1, 1}} }}"),
            "shapes[1].indices[1..3]: triangle {0, 1, 1} is degenerate",
        ),
        (
            "{ type = \"mesh\", positions = { {0, 0, 0}, {1, 0, 0}, {2, 0, 0} }, indices = { {0, 1, 2} } }".to_string(),
            "shapes[1].indices[1]: triangle {0, 1, 2} is degenerate",
        ),
        (
            "{ type = \"mesh\", positions = { {0, 0, 0}, {1, 0/0, 0}, {0, 1, 0} }, indices = {0, 1, 2} }".to_string(),
            "shapes[1].positions[2][2]: expected a finite number, got nan",
        ),
        (
            format!("{{ type = \"mesh\", {tri}, indices = {{0, 1, 2}}, normals = {{0, 0, 1, 0, 0, 1}} }}"),
            "shapes[1].normals: expected one entry per position (3), got 2",
        ),
        (
            format!("{{ type = \"mesh\", {tri}, indices = {{0, 1, 2}}, normals = {{ {{0, 0, 1}}, {{0, 0, 0}}, {{0, 0, 1}} }} }}"),
            "shapes[1].normals[2]: is zero",
        ),
        (
            format!("{{ type = \"mesh\", {tri}, indices = {{0, 1, 2}}, uvs = {{ {{0, 0}}, {{1, 0}}, {{0, 1, 2}} }} }}"),
            "shapes[1].uvs[3]: expected 2 numbers",
        ),
        (
            format!("{{ type = \"mesh\", {tri}, indices = {{0, 1, 2}}, uvs = {{ {{0, 0}}, 1, 0 }} }}"),
            "shapes[1].uvs[2]: expected 2 numbers",
        ),
        (
            format!("{{ type = \"mesh\", {tri} }}"),
            "shapes[1].indices: ",
        ),
        (
            format!("{{ type = \"mesh\", file = \"x.obj\", {tri}, indices = {{0, 1, 2}} }}"),
            "shapes[1].positions: give either file (an OBJ file) or inline data",
        ),
        (
            "{ type = \"mesh\" }".to_string(),
            "shapes[1].file: a mesh needs file (an OBJ file) or inline positions and indices; missing",
        ),
        (
            "{ type = \"tube\", points = { {0, 0, 0}, {1, 0, 0}, {1, 0, 0} } }".to_string(),
            "shapes[1].points[3]: coincides with points[2]",
        ),
        (
            "{ type = \"tube\", points = { {0, 0, 0}, {1, 0} } }".to_string(),
            "shapes[1].points[2]: expected a point {x, y, z}, got {1, 0}",
        ),
        (
            "{ type = \"tube\", points = { {0, 0, 0} } }".to_string(),
            "shapes[1].points: a tube needs at least 2 points, got 1",
        ),
        (
            "{ type = \"tube\", closed = true, points = { {0, 0, 0}, {1, 0, 0} } }".to_string(),
            "shapes[1].points: a tube needs at least 3 points, got 2",
        ),
        (
            "{ type = \"tube\", points = { {0, 0, 0}, {1, 0, 0} }, radii = {0.1} }".to_string(),
            "shapes[1].radii: expected one radius per point (2), got 1",
        ),
        (
            "{ type = \"tube\", points = { {0, 0, 0}, {1, 0, 0} }, radii = {0.1, {0.2, -1}} }".to_string(),
            "shapes[1].radii[2]: expected a radius > 0 or semi-axes {a, b} > 0, got {0.2, -1}",
        ),
        (
            "{ type = \"tube\", points = { {0, 0, 0}, {1, 0, 0} }, radius = 0.1, radii = {0.1, 0.2} }".to_string(),
            "shapes[1].radii: give either radius (one for all points) or radii (one per point), not both",
        ),
        (
            "{ type = \"tube\", points = { {0, 0, 0}, {1, 0, 0} }, radius = {0.1, 0} }".to_string(),
            "shapes[1].radius: the cross-section: a radius, or semi-axes {a, b} (a along up), a number > 0, or a list {a, b} of 2 numbers; got {0.1, 0}",
        ),
        (
            "{ type = \"tube\", curve = \"polyline\", points = { {0, 0, 0}, {1, 0, 0}, {0, 0.1, 0} } }".to_string(),
            "shapes[1].points[2]: the polyline turns back on itself here",
        ),
        (
            "{ type = \"cylinder\", p0 = {0, 0, 0} }".to_string(),
            "shapes[1].p1: p0 is given: give p1 too; missing",
        ),
        (
            "{ type = \"cylinder\", p0 = {1, 2, 3}, p1 = {1, 2, 3} }".to_string(),
            "shapes[1].p1: equals p0: the axis needs a length",
        ),
        (
            "{ type = \"cylinder\", to_world = { {scale = {1, 1, 0}} } }".to_string(),
            "shapes[1].to_world:",
        ),
    ];
    let mut problems = Vec::new();
    for (shape, want) in &cases {
        match load_shapes(shape) {
            Ok(_) => problems.push(format!("{shape}: loads")),
            Err(e) => {
                let e = format!("{e:#}");
                if !e.contains(&format!("scene.lua: {want}")) {
                    problems.push(format!("{shape}:\n    {e}\n    expected …{want}…"));
                }
            }
        }
    }
    assert!(problems.is_empty(), "\n{}", problems.join("\n"));
}
