//! `lustre draft FILE.wif -o DRAWDOWN.png [--scale K]`: writes a WIF file's drawdown and prints
//! its size (ends × picks, shafts, treadles); a malformed file is an error naming its line.

use anyhow::Result;
use std::path::PathBuf;

/// Arguments of `lustre draft`.
#[derive(clap::Args, Debug)]
pub struct DraftArgs {
    /// The draft (a WIF file).
    pub wif: PathBuf,
    /// The drawdown image (PNG): end 1 in the left column, pick 1 in the top row.
    #[arg(short, long, value_name = "DRAWDOWN.png")]
    pub output: PathBuf,
    /// Pixels per cell side (1 to 64).
    #[arg(long, default_value_t = 1, value_parser = clap::value_parser!(u32).range(1..=64))]
    pub scale: u32,
}

/// Runs `lustre draft`.
pub fn run(a: DraftArgs) -> Result<()> {
    let s = crate::app::draft::run(&a.wif, &a.output, a.scale)?;
    println!("{}", s.line);
    Ok(())
}
