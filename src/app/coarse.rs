//! A watch's coarse first look ([`run`]): when an edit re-bakes a big Lua map (a 1024² colour
//! map is a million Lua calls), the scene is loaded with that map baked at a coarse resolution
//! ([`crate::params::lua_fn::LuaContext::bake_grid`]: 1/8 per axis, at least 128², and only
//! when the full bake would take longer than the request's `coarse_first` seconds, 0.15 s in a
//! watch by default), so the first pass comes in a fraction of the
//! bake's time. The full load starts at once in the background (its bake on every core, in
//! rayon's global pool), while the coarse scene renders its preview and first pass on the
//! render pool; the rest of the cores' time goes to the full bake. When it is done, the full
//! scene is reported ([`Sink::loaded`] again, with no coarse bakes) and renders from the start,
//! so the render's final image is the one `lustre render` makes. Parts built over a coarse
//! bake are never kept for later loads ([`crate::load::reuse`]). A cancel (a newer change)
//! stops the full bake between rows.

use super::pipeline::{self, Request, Sink};
use super::session::{LoadInfo, Session};
use crate::load::BakeMode;
use anyhow::{anyhow, Result};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;
use std::time::Duration;

/// Loads `req` coarsely first, renders the coarse scene's first pass while the full load runs,
/// then renders the full scene; `None` if cancelled. A scene without a slow bake loads once.
pub fn run(
    session: &Session,
    req: &Request,
    sink: &mut dyn Sink,
    cancel: &AtomicBool,
) -> Result<Option<(LoadInfo, pipeline::Rendered)>> {
    let opts = req.load_options()?;
    let stop = Arc::new(AtomicBool::new(cancel.load(Ordering::Relaxed)));
    let mode = |coarse: Option<f64>| BakeMode {
        coarse,
        cancel: Some(stop.clone()),
    };
    let cancelled = |r: Result<_>| match r {
        Err(_) if cancel.load(Ordering::Relaxed) => Ok(None),
        r => r.map(Some),
    };
    let Some((coarse, info)) =
        cancelled(session.load_mode(&req.scene, &opts, &mode(req.coarse_first)))?
    else {
        return Ok(None);
    };
    sink.loaded(&info)?;
    if coarse.coarse.is_empty() {
        return pipeline::finish(&coarse, info, req, sink, cancel);
    }
    let full_mode = mode(None);
    let (first, full) = std::thread::scope(|s| {
        let full = s.spawn(|| session.load_mode(&req.scene, &opts, &full_mode));
        let first = pipeline::render_first(&coarse, req, sink, cancel);
        if first.is_err() {
            stop.store(true, Ordering::Relaxed);
        }
        while !full.is_finished() {
            if cancel.load(Ordering::Relaxed) {
                stop.store(true, Ordering::Relaxed);
            }
            std::thread::sleep(Duration::from_millis(5));
        }
        let full = full
            .join()
            .unwrap_or_else(|_| Err(anyhow!("internal error: the full load panicked")));
        (first, full)
    });
    drop(coarse);
    first?;
    let Some((full, info)) = cancelled(full)? else {
        return Ok(None);
    };
    sink.loaded(&info)?;
    pipeline::finish(&full, info, req, sink, cancel)
}
