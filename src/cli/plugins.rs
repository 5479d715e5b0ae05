//! `lustre plugins [NAME] [--markdown | --luals]`: the plugin reference from the declarations.

use crate::docs;
use anyhow::Result;
use std::io::Write;

/// Arguments of `lustre plugins`.
#[derive(clap::Args, Debug)]
pub struct PluginsArgs {
    /// A plugin, table or batch API function (`microfacet`, `color_map.stripes`, `film`,
    /// `batch.job`): print its parameters (type, default, meaning) and an example.
    pub name: Option<String>,
    /// Print the Markdown reference (docs/lua-api.md).
    #[arg(long, conflicts_with_all = ["luals", "name"])]
    pub markdown: bool,
    /// Print the LuaLS annotations (types/lustre.lua).
    #[arg(long, conflicts_with = "name")]
    pub luals: bool,
}

/// Prints the listing, one plugin, or a generated file.
pub fn run(a: PluginsArgs) -> Result<()> {
    let text = if a.markdown {
        docs::markdown()
    } else if a.luals {
        docs::luals()
    } else if let Some(name) = &a.name {
        docs::describe(name)?
    } else {
        docs::listing()
    };
    let mut out = std::io::stdout().lock();
    match out.write_all(text.as_bytes()).and_then(|_| out.flush()) {
        Err(e) if e.kind() != std::io::ErrorKind::BrokenPipe => Err(e.into()),
        _ => Ok(()),
    }
}
