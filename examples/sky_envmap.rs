//! Writes a procedural latitude–longitude sky (`scenes/envmaps/sky.exr`): a blue sky brightening
//! to the horizon, a small bright sun with a glow, and a brown ground, in Mitsuba 3's envmap
//! orientation (+y up, column i at φ = 2π (i + ½) / W, row j at θ = π j / (H − 1), direction
//! (sin φ sin θ, cos θ, −cos φ sin θ)), so Lustre and a Mitsuba twin read it alike.
//!
//! ```sh
//! cargo run --release --example sky_envmap -- scenes/envmaps/sky.exr [WIDTH HEIGHT]
//! ```

use lustre::film::output;
use lustre::film::Image;
use lustre::math::{Rgb, Vec3};
use std::f32::consts::PI;

fn main() -> anyhow::Result<()> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let Some(out) = args.first() else {
        anyhow::bail!("usage: sky_envmap OUT.exr [WIDTH HEIGHT]");
    };
    let w: u32 = args.get(1).map_or(Ok(256), |s| s.parse())?;
    let h: u32 = args.get(2).map_or(Ok(128), |s| s.parse())?;
    // The sun: 35° above the horizon, towards local −z rotated 60° about y; angular radius 4°.
    let (elev, azim) = (35f32.to_radians(), 60f32.to_radians());
    let sun = Vec3::new(
        azim.sin() * elev.cos(),
        elev.sin(),
        -azim.cos() * elev.cos(),
    );
    let cos_sun = 4f32.to_radians().cos();
    let mut pixels = Vec::with_capacity((w * h) as usize);
    for j in 0..h {
        let theta = PI * j as f32 / (h - 1) as f32;
        for i in 0..w {
            let phi = 2.0 * PI * (i as f32 + 0.5) / w as f32;
            let d = Vec3::new(
                phi.sin() * theta.sin(),
                theta.cos(),
                -phi.cos() * theta.sin(),
            );
            let c = if d.y >= 0.0 {
                let t = (1.0 - d.y).powi(4);
                let zenith = Rgb::new(0.18, 0.32, 0.85);
                let horizon = Rgb::new(0.95, 0.92, 0.88);
                let cos = d.dot(sun);
                let glow = Rgb::new(4.0, 3.2, 2.2) * ((cos - 1.0) * 40.0).exp();
                let disk = if cos >= cos_sun {
                    Rgb::new(350.0, 320.0, 275.0)
                } else {
                    Rgb::ZERO
                };
                zenith * (1.0 - t) + horizon * t + glow + disk
            } else {
                // Ground: darker away from the horizon.
                Rgb::new(0.22, 0.17, 0.12) * (0.6 + 0.4 * (1.0 + d.y))
            };
            pixels.push(c);
        }
    }
    output::write(
        &Image {
            width: w,
            height: h,
            pixels,
        },
        std::path::Path::new(out),
    )?;
    println!("wrote {out} ({w} × {h})");
    Ok(())
}
