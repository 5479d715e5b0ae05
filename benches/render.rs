//! Criterion benchmarks: samples/s and rays/s on `scenes/spheres.lua`, and BVH build time and
//! closest-hit rays/s on a generated 1M-triangle mesh, for both obvhs BVH kinds.
//!
//! Run: `cargo bench --bench render` (add `-- spheres` or `-- mesh_1m` to pick a group).

use criterion::{criterion_group, criterion_main, BatchSize, Criterion, Throughput};
use lustre::geometry::bvh::{AccelKind, Geometry, GeometryBuilder};
use lustre::geometry::mesh::Mesh;
use lustre::geometry::Ray;
use lustre::load::{load, LoadOptions};
use lustre::math::sampling::uniform_sphere;
use lustre::math::{Vec2, Vec3};
use lustre::render::{render, RenderOptions};
use std::hint::black_box;
use std::path::Path;

fn spheres(c: &mut Criterion) {
    let opts = LoadOptions {
        overrides: vec!["film.width=128".into(), "film.height=96".into()],
        ..Default::default()
    };
    let loaded = load(Path::new("scenes/spheres.lua"), &opts).expect("scenes/spheres.lua loads");
    let ropts = RenderOptions {
        spp: 4,
        seed: 0,
        filter: loaded.film.filter,
        progress: false,
    };
    let run = || {
        render(
            &loaded.scene,
            &loaded.camera,
            &loaded.integrator,
            128,
            96,
            &ropts,
        )
    };
    let (_, stats) = run();
    let mut g = c.benchmark_group("spheres");
    g.sample_size(20);
    g.throughput(Throughput::Elements(stats.samples));
    g.bench_function("samples", |b| b.iter(|| black_box(run())));
    g.throughput(Throughput::Elements(stats.rays));
    g.bench_function("rays", |b| b.iter(|| black_box(run())));
    g.finish();
}

fn million_triangles() -> Mesh {
    // 500 rings × 1000 segments ≈ 1M triangles.
    Mesh::uv_sphere(Vec3::ZERO, 1.0, 500, 1000)
}

fn rays(n: usize) -> Vec<Ray> {
    let mut s = 1u64;
    let mut u = || {
        s = s
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        ((s >> 40) as f32) / (1u64 << 24) as f32
    };
    (0..n)
        .map(|_| {
            let o = uniform_sphere(Vec2::new(u(), u())) * 3.0;
            let t = uniform_sphere(Vec2::new(u(), u())) * 0.9;
            Ray::new(o, (t - o).normalize())
        })
        .collect()
}

fn trace_all(g: &Geometry, rays: &[Ray]) -> usize {
    rays.iter().filter(|r| g.intersect(r).is_some()).count()
}

fn mesh_1m(c: &mut Criterion) {
    let mesh = million_triangles();
    let tris = mesh.triangles.len() as u64;
    let mut g = c.benchmark_group("mesh_1m");
    g.sample_size(10);
    for kind in [AccelKind::CwBvh, AccelKind::Bvh2] {
        g.throughput(Throughput::Elements(tris));
        g.bench_function(format!("build_{kind:?}"), |b| {
            b.iter_batched(
                || {
                    let mut gb = GeometryBuilder::default();
                    gb.add_mesh(mesh.clone());
                    gb
                },
                |gb| black_box(gb.build_with(kind)),
                BatchSize::LargeInput,
            )
        });
        let mut gb = GeometryBuilder::default();
        gb.add_mesh(mesh.clone());
        let geo = gb.build_with(kind);
        let rs = rays(100_000);
        g.throughput(Throughput::Elements(rs.len() as u64));
        g.bench_function(format!("trace_{kind:?}"), |b| {
            b.iter(|| black_box(trace_all(&geo, &rs)))
        });
    }
    g.finish();
}

criterion_group!(benches, spheres, mesh_1m);
criterion_main!(benches);
