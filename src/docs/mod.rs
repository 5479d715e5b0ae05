//! Documentation generated from the declarations: `docs/lua-api.md` ([`markdown`]), the LuaLS
//! annotations `types/lustre.lua` ([`luals`]), the `lustre plugins` listing ([`listing`],
//! [`describe`]), and the scenes that run each documented example ([`example_scene`]).

mod api;
pub mod catalog;
mod examples;
mod listing;
mod luals;
mod markdown;

pub use examples::{example_scene, examples, Example};
pub use listing::{describe, listing};
pub use luals::{class_of, luals};
pub use markdown::{anchor, markdown, placement};

use listing::{indent, text_params};
use luals::luals_class;
use markdown::{capitalize, md_example, md_table, md_type};

/// The command that regenerates `docs/lua-api.md`.
pub const MARKDOWN_COMMAND: &str = "cargo run --release -- plugins --markdown > docs/lua-api.md";
/// The command that regenerates `types/lustre.lua`.
pub const LUALS_COMMAND: &str = "cargo run --release -- plugins --luals > types/lustre.lua";

pub(crate) const INTRO: &str = include_str!("intro.md");
pub(crate) const LUA_SIDE: &str = include_str!("lua.md");
