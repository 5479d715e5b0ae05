//! OBJ fuzz target: arbitrary bytes as a Wavefront OBJ file, loaded as a mesh (placed by a
//! transform), given tangents, put in a BVH and hit by a few rays. Any outcome is fine except a
//! panic or a crash; hits must be finite.
#![no_main]

use libfuzzer_sys::fuzz_target;
use lustre::geometry::bvh::GeometryBuilder;
use lustre::geometry::mesh::Mesh;
use lustre::geometry::transform::Transform;
use lustre::geometry::Ray;
use lustre::math::Vec3;
use std::path::PathBuf;
use std::sync::OnceLock;

fn file() -> &'static PathBuf {
    static F: OnceLock<PathBuf> = OnceLock::new();
    F.get_or_init(|| tempfile::tempdir().unwrap().keep().join("mesh.obj"))
}

fuzz_target!(|data: &[u8]| {
    let path = file();
    std::fs::write(path, data).unwrap();
    let to_world = Transform::new(glam::Affine3A::from_scale(Vec3::splat(2.0)));
    let Ok(mut mesh) = Mesh::load_obj(path, &to_world) else {
        return;
    };
    mesh.compute_tangents();
    let mut b = GeometryBuilder::default();
    b.add_mesh(mesh);
    let geo = b.build();
    for d in [Vec3::X, Vec3::new(-0.3, 0.5, 0.8).normalize(), -Vec3::Z] {
        let ray = Ray::new(Vec3::new(0.1, 0.2, 0.3), d);
        if let Some(mut h) = geo.intersect(&ray) {
            geo.fill_uv(&mut h);
            assert!(h.t.is_finite() && h.p.is_finite(), "{h:?}");
            assert!(h.ng.is_finite() && h.ns.is_finite(), "{h:?}");
        }
        let _ = geo.occluded(&ray);
    }
});
