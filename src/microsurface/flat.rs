//! `flat`: a perfectly flat patch (h = 0): the specular reflection of a smooth interface.
//!
//! Parameters: only the common `size` and `resolution` (see [`super`]).

use super::{Grid, HeightField, Microsurface, MicrosurfaceRef};
use crate::params::Entry;
use crate::params::Params;
use anyhow::Result;
use std::sync::Arc;

/// The flat patch.
pub struct Flat;

/// The registered plugin (no parameters of its own).
pub const ENTRY: Entry<MicrosurfaceRef> = Entry {
    name: "flat",
    doc: "a perfectly flat patch",
    params: &[],
    example: r#"{ type = "flat", size = 8 }"#,
    source: file!(),
    build,
};

/// Builds a [`Flat`] patch.
pub fn build(_p: &mut Params) -> Result<MicrosurfaceRef> {
    Ok(Arc::new(Flat))
}

impl Microsurface for Flat {
    fn sample(&self, grid: Grid) -> Result<HeightField> {
        Ok(HeightField::from_fn(grid.n, grid.size, |_, _| 0.0))
    }
}
