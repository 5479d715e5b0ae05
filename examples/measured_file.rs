//! Writes a synthetic measured material in the RGL `.bsdf` format, made from an anisotropic GGX
//! model (`lustre::brdf::measured::synth`), to try the `measured` material without a file from
//! the RGL database:
//!
//! ```sh
//! cargo run --release --example measured_file -- brushed.bsdf                # αu 0.1, αv 0.3
//! cargo run --release --example measured_file -- satin.bsdf 0.3 0.05 0.9 0.7 0.4
//! ```
//!
//! Arguments: the output file, then optionally αu and αv (roughness along the tangent and the
//! binormal) and the reflectance r g b.

use lustre::brdf::measured::synth::{self, Layout};
use lustre::brdf::microfacet::{Distribution, Microfacet, Shadowing};
use lustre::math::Rgb;

fn main() -> anyhow::Result<()> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let Some(out) = args.first() else {
        anyhow::bail!("usage: measured_file OUT.bsdf [alpha_u alpha_v [r g b]]");
    };
    let num = |k: usize, default: f64| -> anyhow::Result<f64> {
        match args.get(k) {
            Some(s) => s
                .parse()
                .map_err(|_| anyhow::anyhow!("argument {k}: {s:?} is not a number")),
            None => Ok(default),
        }
    };
    let (au, av) = (num(1, 0.1)?, num(2, 0.3)?);
    let color = Rgb::new(
        num(3, 0.9)? as f32,
        num(4, 0.8)? as f32,
        num(5, 0.7)? as f32,
    );
    let mf = Microfacet::new(Distribution::Ggx, Shadowing::Separable, au, av, color);
    let layout = Layout {
        isotropic: au == av,
        theta_i: if au == av { 24 } else { 12 },
        ..Layout::default()
    };
    let rgl = synth::from_microfacet(&mf, &layout);
    rgl.to_tensor().write(std::path::Path::new(out))?;
    println!("wrote {out}: {}", rgl.description);
    Ok(())
}
