//! The integration tests, in one binary so a change links once: each module is one concern
//! (the CLI, the scenes, the stress suites, …); `common` holds the shared helpers. The
//! sandbox's attacks are the one other binary (`tests/sandbox/`): a runaway library call ends its
//! process by design.

mod aov;
mod bad_scenes;
mod batch;
mod batch_scripts;
mod bench_chart;
mod bench_cli;
mod brdf;
mod cli;
mod common;
mod dielectric;
mod dielectric_render;
mod digest;
mod docs;
mod draft;
mod envmap;
mod faults;
mod framemap;
mod geometry;
mod kirchhoff;
mod kirchhoff_cli;
mod kirchhoff_gaussian;
mod kirchhoff_table;
mod layers;
mod light_tree;
mod lights;
mod lobes;
mod lod;
mod measured;
mod microgeometry;
mod microgeometry_sheet;
mod microsurface;
mod microsurface_grooves;
mod phong_aniso;
mod plugins;
mod preview;
mod preview_coarse;
mod preview_sliders;
mod readme;
mod render;
mod reuse;
mod scene_params;
mod scenes;
mod shapes;
mod shapes_inline;
mod slurm;
mod soak;
mod stress_brdf;
mod stress_frame;
mod stress_geometry;
mod stress_scale;
mod tabulated;
mod texture;
mod watch;
