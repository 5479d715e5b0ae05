//! Lustre: a ray tracer for anisotropic materials after Kajiya's *Anisotropic Reflection Models* (1985).
//!
//! The crate is organised in two phases: Lua scene scripts are *described* into plain, validated
//! values ([`scene`]), then *built* into render-ready objects (BVH, BRDFs, lights) and rendered
//! ([`render`]). See `docs/` and the README for the scene language and the command line.

// `!(x > 0.0)` is the idiom that also rejects NaN; clippy's suggested rewrite would hide that.
#![allow(clippy::neg_cmp_op_on_partial_ord)]

pub mod app;
pub mod batch;
pub mod brdf;
pub mod camera;
pub mod cli;
pub mod docs;
pub mod film;
pub mod framemap;
pub mod geometry;
pub mod integrator;
pub mod kirchhoff;
pub mod light;
pub mod load;
pub mod math;
pub mod microsurface;
pub mod params;
pub mod render;
pub mod scene;
pub mod script;
pub mod texture;
pub mod watch;
