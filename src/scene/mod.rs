//! Scene descriptions: Lua values, the params bag, and the built, render-ready scene.

pub mod params;
pub mod value;
