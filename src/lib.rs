//! Lustre: a ray tracer for anisotropic materials after Kajiya's *Anisotropic Reflection Models* (1985).
//!
//! The crate is organised in two phases: Lua scene scripts are *described* into plain, validated
//! structures ([`scene`]), then *built* into render-ready objects (BVH, BRDFs, lights) and rendered
//! ([`render`]). See `docs/` and the README for the scene language and the command line.

pub mod brdf;





pub mod math;

pub mod scene;

pub mod script;

pub mod plugin;
