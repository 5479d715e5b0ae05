//! `lustre tabulate`: tabulates (or reads from the cache) a material's lighting model, reports its
//! layout, size and build time, writes the table as an EXR and a PNG plot of its lobes.
//!
//! The EXR is a mosaic of tiles, one per stored incident node: tile row t is the θ band (θ from 0
//! to 89° in equal steps), tile column p the φ node of that band (over the part of the circle the
//! symmetry keeps). Each tile is `nx` × `ny` pixels, pixel (i, j) the linear RGB value T of the
//! lobe at node (s_x[i], s_y[j]), s = wi_xy + wo_xy, without the Fresnel factor. A JSON file
//! beside it (same name, `.json`) holds the incident grid, the symmetry, the Fresnel model and the
//! node positions `s_x`, `s_y`.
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
    /// The table as a linear EXR mosaic (one tile per incident node; see the command's docs),
    /// with its layout in a `.json` beside it.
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
    let stats = loaded.tables;
    let g = table.incident;
    let (nx, ny) = (table.axes[0].len(), table.axes[1].len());
    eprintln!(
        "lustre: {:?}: {} incident nodes ({} × {} over the circle, symmetry {}) × {} × {} lobe nodes, {:.2} MB in memory; {} table(s) computed in {:.2} s, {} from the cache ({:.2} s in all)",
        a.material,
        g.count(),
        g.n_theta,
        g.n_phi,
        g.symmetry.name(),
        nx,
        ny,
        table.bytes() as f64 / 1e6,
        stats.misses,
        stats.seconds,
        stats.hits,
        t0.elapsed().as_secs_f64()
    );
    if let Some(out) = &a.output {
        let np = g.phi_nodes();
        let (w, h) = ((np * nx) as u32, (g.n_theta * ny) as u32);
        let mut img = Image::new(w, h);
        for slice in 0..g.count() {
            let (t, p) = (slice / np, slice % np);
            for j in 0..ny {
                for i in 0..nx {
                    let (x, y) = (p * nx + i, t * ny + j);
                    img.pixels[y * w as usize + x] = table.value(slice, j * nx + i);
                }
            }
        }
        output::write(&img, out).with_context(|| format!("{}: cannot write", out.display()))?;
        let meta = serde_json::json!({
            "incident": { "n_theta": g.n_theta, "n_phi": g.n_phi, "theta_max_deg": 89.0,
                          "phi_nodes": np, "symmetry": g.symmetry.name() },
            "fresnel": format!("{:?}", table.fresnel),
            "s_x": table.axes[0].nodes(),
            "s_y": table.axes[1].nodes(),
        });
        let json = out.with_extension("json");
        std::fs::write(&json, serde_json::to_string_pretty(&meta)? + "\n")
            .with_context(|| format!("{}: cannot write", json.display()))?;
    }
    if let Some(plot) = &a.plot {
        let eval = |wi: glam::DVec3, wo: glam::DVec3| table.eval(wi.as_vec3(), wo.as_vec3());
        let img = super::lobes::lobe_plot(&eval, a.plot_size, &[0.0, 30.0, 60.0, 80.0]);
        output::write(&img, plot).with_context(|| format!("{}: cannot write", plot.display()))?;
    }
    Ok(())
}
