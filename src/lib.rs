//! Lustre: a ray tracer for anisotropic materials after Kajiya's *Anisotropic Reflection Models* (1985).
//!
//! The modules form layers that import only from below (a test checks the graph has no cycle;
//! `docs/architecture.md` has the table): [`math`] and [`script`] (the sandboxed Lua VM) at the
//! bottom; [`params`] (values, bags, declarations, registries, Lua function handles); the plugins
//! ([`film`], [`geometry`], [`texture`], [`microsurface`], [`kirchhoff`], [`framemap`], [`brdf`],
//! [`light`], [`camera`]); the runtime [`scene`]; [`integrator`] and [`render`]; the loader
//! [`load`] (Lua → values → built scene, with reuse); the application layer ([`app`]: one
//! load → render → write pipeline and the worker process, with [`watch`] and [`batch`] on it);
//! [`docs`], generated from the declarations of all of them; and [`cli`] on top.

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
pub mod micro;
pub mod microsurface;
pub mod params;
pub mod render;
pub mod scene;
pub mod script;
pub mod texture;
pub mod watch;
pub mod weave;
