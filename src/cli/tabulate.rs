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
//! The plot shows, for incident directions at θ = 0°, 30°, 60° and 80° (φ = 0), f · cos θo over the
//! outgoing hemisphere seen from above (orthographic: the centre is the normal, the rim the
//! horizon, +x to the right along the tangent, +y up along the binormal), on a logarithmic scale
//! spanning 4 decades below each panel's peak; the mirror direction is marked with a small cross.

use super::SceneArgs;
use crate::film::{output, Image};
use crate::math::Rgb;
use anyhow::{anyhow, Context, Result};
use glam::DVec3;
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
    /// Side of each plot panel in pixels.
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
        let s = a.plot_size.clamp(32, 2048);
        let thetas = [0.0f64, 30.0, 60.0, 80.0];
        let mut img = Image::new(s * thetas.len() as u32, s);
        for (k, theta) in thetas.iter().enumerate() {
            let t = theta.to_radians();
            let wi = DVec3::new(t.sin(), 0.0, t.cos());
            let mut vals = vec![Rgb::ZERO; (s * s) as usize];
            let mut peak = 0.0f32;
            for y in 0..s {
                for x in 0..s {
                    let px = (x as f64 + 0.5) / s as f64 * 2.0 - 1.0;
                    let py = 1.0 - (y as f64 + 0.5) / s as f64 * 2.0;
                    let r2 = px * px + py * py;
                    if r2 >= 1.0 {
                        continue;
                    }
                    let wo = DVec3::new(px, py, (1.0 - r2).sqrt());
                    let v = table.eval(wi.as_vec3(), wo.as_vec3()) * wo.z as f32;
                    peak = peak.max(v.max_element());
                    vals[(y * s + x) as usize] = v;
                }
            }
            let mirror = (-wi.x, -wi.y);
            for y in 0..s {
                for x in 0..s {
                    let px = (x as f64 + 0.5) / s as f64 * 2.0 - 1.0;
                    let py = 1.0 - (y as f64 + 0.5) / s as f64 * 2.0;
                    let v = vals[(y * s + x) as usize];
                    let mut c = if px * px + py * py >= 1.0 {
                        Rgb::splat(0.02)
                    } else if peak > 0.0 {
                        // 4 decades below the peak map to [0, 1], per channel.
                        v.map(|c| ((c / peak).max(1e-4).log10() / 4.0 + 1.0).clamp(0.0, 1.0))
                    } else {
                        Rgb::ZERO
                    };
                    let (dx, dy) = ((px - mirror.0).abs(), (py - mirror.1).abs());
                    let arm = 0.04;
                    let w = 1.5 / s as f64;
                    if (dx < w && dy < arm) || (dy < w && dx < arm) {
                        c = Rgb::new(0.0, 1.0, 0.0);
                    }
                    img.pixels[(y * s * thetas.len() as u32 + k as u32 * s + x) as usize] = c;
                }
            }
        }
        // The panels hold display values: write them through the sRGB encoder as they are.
        let img = Image {
            pixels: img
                .pixels
                .iter()
                .map(|c| c.map(crate::film::output::srgb_decode))
                .collect(),
            ..img
        };
        output::write(&img, plot).with_context(|| format!("{}: cannot write", plot.display()))?;
    }
    Ok(())
}
