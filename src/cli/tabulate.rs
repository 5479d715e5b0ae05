//! `lustre tabulate`: tabulates (or reads from the cache) a material's lighting model, writes the
//! table as an EXR — one row per incident cell, one column per outgoing cell, linear RGB f values,
//! cells numbered θ-band-major (cell = band · n_phi + sector) — and a PNG plot of its lobes.
//!
//! The plot (`super::lobes`) has one panel for each incident direction θi = 0°, 30°, 60° and 80°
//! (φi = 0): f · cos θo over the outgoing hemisphere seen from above (orthographic: the centre is
//! the normal, the rim the horizon, +x to the right along the tangent t, +y up along the binormal
//! b), on a logarithmic scale spanning 4 decades below each panel's peak, with guide circles at
//! θo = 30° and 60°, a ring at the incident direction's projection and a cross at the mirror
//! direction; each panel is titled and has t and b axes, and a colour bar labels the decades.
//! `--plot-size` is the diameter of each panel's disc.

use super::SceneArgs;
use crate::film::{output, Image};
use crate::math::Rgb;
use anyhow::{anyhow, Context, Result};
use std::path::PathBuf;

/// Arguments of `lustre tabulate`.
#[derive(clap::Args, Debug)]
pub struct TabulateArgs {
    #[command(flatten)]
    scene: SceneArgs,
    /// The material's name in the scene's `materials` table.
    #[arg(long)]
    material: String,
    /// The table as a linear EXR (rows: incident cells, columns: outgoing cells).
    #[arg(short, long, value_name = "TABLE.exr")]
    output: Option<PathBuf>,
    /// A PNG plot of the lobes for a few incident directions.
    #[arg(long, value_name = "LOBES.png")]
    plot: Option<PathBuf>,
    /// Diameter of each plot panel's disc in pixels (32 to 2048).
    #[arg(long, default_value_t = 256)]
    plot_size: u32,
}

/// Runs `lustre tabulate`.
pub fn run(a: TabulateArgs) -> Result<()> {
    for (p, ext) in [(&a.output, "exr"), (&a.plot, "png")] {
        if let Some(p) = p {
            if !p.extension().is_some_and(|e| e.eq_ignore_ascii_case(ext)) {
                return Err(anyhow!("{}: expected a .{ext} file", p.display()));
            }
        }
    }
    let t0 = std::time::Instant::now();
    let loaded = crate::load::load(&a.scene.scene, &a.scene.load_options(vec![])?)?;
    let brdf = super::brdf::find_material(&loaded.scene, &a.scene.scene, &a.material)?;
    let table = brdf.table().ok_or_else(|| {
        anyhow!(
            "{}: material {:?} is not a tabulated model (kirchhoff or tabulated)",
            a.scene.scene.display(),
            a.material
        )
    })?;
    let cells = table.cells;
    let n = cells.count();
    let stats = loaded.tables;
    eprintln!(
        "lustre: {:?}: {} × {} cells, {} table(s) computed in {:.2} s, {} from the cache ({:.2} s in all)",
        a.material,
        cells.n_theta,
        cells.n_phi,
        stats.misses,
        stats.seconds,
        stats.hits,
        t0.elapsed().as_secs_f64()
    );
    if let Some(out) = &a.output {
        let mut img = Image::new(n as u32, n as u32);
        for i in 0..n {
            for j in 0..n {
                img.pixels[i * n + j] = Rgb::new(
                    table.value(i, j, 0),
                    table.value(i, j, 1),
                    table.value(i, j, 2),
                );
            }
        }
        output::write(&img, out).with_context(|| format!("{}: cannot write", out.display()))?;
    }
    if let Some(plot) = &a.plot {
        let eval = |wi, wo| table.eval(wi, wo);
        let img = super::lobes::lobe_plot(&eval, a.plot_size, &[0.0, 30.0, 60.0, 80.0]);
        output::write(&img, plot).with_context(|| format!("{}: cannot write", plot.display()))?;
    }
    Ok(())
}
