//! Gaussian random surfaces against scattering theory (design §3): the ensemble-mean diffuse lobe
//! of the wave method follows Beckmann's series, and in the rough limit the geometric method gives
//! the Beckmann microfacet lobe with slope parameter m = 2σ/T.

use glam::DVec3;
use lustre::kirchhoff::cells::Cells;
use lustre::kirchhoff::fresnel::Fresnel;
use lustre::kirchhoff::geometric::Facets;
use lustre::kirchhoff::lattice::Series;
use lustre::kirchhoff::uniform::transfer;
use lustre::microsurface::{Grid, HeightField, MicrosurfaceRef, MICROSURFACES};
use lustre::params::value::Value;
use lustre::params::Params;
use std::collections::BTreeMap;
use std::f64::consts::PI;

fn gaussian(sigma: f64, t: f64) -> MicrosurfaceRef {
    let map = BTreeMap::from([
        ("type".to_string(), Value::Str("gaussian".into())),
        ("sigma".to_string(), Value::Number(sigma)),
        ("correlation".to_string(), Value::Number(t)),
        ("seed".to_string(), Value::Number(7.0)),
    ]);
    MICROSURFACES
        .build(&mut Params::new("test", "microsurface", map), None)
        .unwrap()
}

fn realizations(s: &MicrosurfaceRef, grid: Grid, n: u64) -> Vec<HeightField> {
    (0..n).map(|r| s.realization(grid, r).unwrap()).collect()
}

/// ln(n!) by summation.
fn ln_fact(n: usize) -> f64 {
    (1..=n).map(|k| (k as f64).ln()).sum()
}

/// Beckmann's ⟨|ρ|²⟩ without the coherent term, for a conductor (R = 1).
fn beckmann_series(g: f64, vxy2: f64, t: f64, f3: f64, area: f64) -> f64 {
    let terms = (g + 6.0 * g.sqrt() + 10.0) as usize;
    let mut sum = 0.0;
    for m in 1..=terms {
        let mf = m as f64;
        let ln = mf * g.ln() - ln_fact(m) - mf.ln() - vxy2 * t * t / (4.0 * mf) - g;
        sum += ln.exp();
    }
    PI * t * t * f3 * f3 / area * sum
}

#[test]
fn the_ensemble_mean_follows_beckmanns_series() {
    // σ = 0.06 µm, T = 1 µm at λ = 0.5 µm: g = v_z² σ² ≈ 2.3 at normal incidence, a lobe with
    // a strong coherent spike and a diffuse halo a few degrees wide.
    let (sigma, t, lambda) = (0.06, 1.0, 0.5);
    let grid = Grid { n: 128, size: 16.0 };
    let surf = gaussian(sigma, t);
    let hs = realizations(&surf, grid, 96);
    let k = 2.0 * PI / lambda;
    let area = grid.size * grid.size;
    let wi = DVec3::new(0.0, 0.0, 1.0);
    // Ensemble mean power per order, and the theory, ring-binned by |sin θ2|.
    let bins = 8;
    let max_s = 0.6;
    let (mut got, mut want, mut count) = (vec![0.0; bins], vec![0.0; bins], vec![0usize; bins]);
    let mut specular = 0.0;
    for h in &hs {
        let s = Series::new(h, 2.0 * k, 80).unwrap();
        s.orders(wi, lambda, &Fresnel::Conductor, |wo, p| {
            let r = (wo.x * wo.x + wo.y * wo.y).sqrt();
            if r < 1e-9 {
                specular += p / hs.len() as f64;
                return;
            }
            let b = (r / max_s * bins as f64) as usize;
            if b < bins {
                got[b] += p;
            }
        });
    }
    // The theory at the same lattice points (counted once).
    let step = lambda / grid.size;
    let reach = (max_s / step).ceil() as i64;
    for n in -reach..=reach {
        for m in -reach..=reach {
            if m == 0 && n == 0 {
                continue;
            }
            let (ox, oy) = (-step * m as f64, -step * n as f64);
            let r = (ox * ox + oy * oy).sqrt();
            let b = (r / max_s * bins as f64) as usize;
            if b >= bins {
                continue;
            }
            let wo = DVec3::new(ox, oy, (1.0 - r * r).sqrt());
            let vz = k * (wi.z + wo.z);
            let vxy2 = k * k * r * r;
            let f3 = (1.0 + wi.dot(wo)) / (wi.z * (wi.z + wo.z));
            want[b] += beckmann_series(vz * vz * sigma * sigma, vxy2, t, f3, area) * wi.z / wo.z;
            count[b] += 1;
        }
    }
    let mut compared = 0;
    for b in 0..bins {
        let g = got[b] / hs.len() as f64;
        let w = want[b];
        if w < 1e-4 * want[0] {
            continue;
        }
        assert!(
            (g - w).abs() <= 0.05 * w,
            "ring {b} ({} orders): {g:.4e} vs Beckmann {w:.4e}",
            count[b]
        );
        compared += 1;
    }
    assert!(compared >= 6, "only {compared} rings compared");
    // The coherent spike: ⟨P_00⟩ = e^{-g} (plus the halo's share at v_xy = 0).
    let g0 = (2.0 * k * sigma).powi(2);
    let halo0 = beckmann_series(g0, 0.0, t, 1.0, area);
    let want0 = (-g0).exp() + halo0;
    assert!(
        (specular - want0).abs() <= 0.05 * want0,
        "specular {specular} vs {want0}"
    );
}

/// The Beckmann distribution of normals with slope parameter m (per unit projected area).
fn beckmann_d(h: DVec3, m: f64) -> f64 {
    let c2 = h.z * h.z;
    let t2 = (1.0 - c2) / c2;
    (-t2 / (m * m)).exp() / (PI * m * m * c2 * c2)
}

#[test]
fn the_rough_limit_is_the_beckmann_microfacet_lobe() {
    // σ = 0.5 µm, T = 2 µm: m = 2σ/T = 0.5, far rougher than the wavelength (geometric optics).
    let (sigma, t) = (0.5, 2.0);
    let m = 2.0 * sigma / t;
    let grid = Grid { n: 384, size: 48.0 };
    let surf = gaussian(sigma, t);
    let cells = Cells {
        n_theta: 18,
        n_phi: 24,
    };
    let hs = realizations(&surf, grid, 12);
    let n = cells.count();
    let mut e = vec![0.0; n * n];
    for h in &hs {
        let facets = Facets::new(h);
        let t = transfer(cells, 2, |wi, out| {
            facets.scatter(wi, &Fresnel::Conductor, &mut *out)
        });
        e.iter_mut()
            .zip(&t)
            .for_each(|(a, b)| *a += b / hs.len() as f64);
    }
    // Incident cells near normal and at 30°; outgoing cells within 35° of the mirror direction,
    // where masking is negligible: E_ij = ∫_j f cos dω with f = D(h) / (4 cos θ1 cos θ2).
    for theta_i in [2.5f64, 32.5] {
        let wi_c = cells.index_of(DVec3::new(
            theta_i.to_radians().sin(),
            0.0,
            theta_i.to_radians().cos(),
        ));
        // Summed over each band of θo (the cells of a band see the same lobe statistics), so
        // the comparison is not dominated by the speckle of single cells.
        let mut band_got = vec![0.0; cells.n_theta];
        let mut band_want = vec![0.0; cells.n_theta];
        let mut checked = 0;
        for j in 0..n {
            let wo = cells.center(j);
            let wi = cells.center(wi_c);
            let mirror = DVec3::new(-wi.x, -wi.y, wi.z);
            if wo.dot(mirror) < 35f64.to_radians().cos() {
                continue;
            }
            // Average the Beckmann lobe over both cells (2 × 2 incident samples as in `transfer`,
            // 8 × 8 outgoing points).
            let mut want = 0.0;
            for a in 0..4 {
                let wi = cells.sample(
                    wi_c,
                    ((a / 2) as f64 + 0.5) / 2.0,
                    ((a % 2) as f64 + 0.5) / 2.0,
                );
                for b in 0..64 {
                    let wo = cells.sample(
                        j,
                        ((b / 8) as f64 + 0.5) / 8.0,
                        ((b % 8) as f64 + 0.5) / 8.0,
                    );
                    let h = (wi + wo).normalize();
                    want += beckmann_d(h, m) / (4.0 * wi.z * wo.z) * wo.z / 256.0;
                }
            }
            want *= cells.solid_angle(j);
            let got = e[wi_c * n + j];
            if want < 1e-3 {
                continue;
            }
            band_got[j / cells.n_phi] += got;
            band_want[j / cells.n_phi] += want;
            checked += 1;
        }
        assert!(checked >= 10, "θi {theta_i}: {checked} cells");
        for (b, (g, w)) in band_got.iter().zip(&band_want).enumerate() {
            if *w > 0.0 {
                assert!(
                    (g - w).abs() <= 0.05 * w,
                    "θi {theta_i}, band {b}: {g:.4e} vs Beckmann {w:.4e}"
                );
            }
        }
    }
}

#[test]
fn a_rough_gaussian_material_is_within_5_percent_of_the_rough_limit_at_the_defaults() {
    // σ = 0.3 µm, T = 3 µm on a 48 µm patch, a conductor, every table default: g = (2kσ)² is
    // 34 to 70 at the three wavelengths, so `auto` takes the geometric limit with 32 pooled
    // realizations. Through `lustre brdf` (the renderer's eval) at 3000 pairs near the mirror
    // direction (θi ≤ 60°, h drawn from D(h) cos θh, θo ≤ 70°, where masking is negligible),
    // the power-weighted error against D(h) / (4 cos θi cos θo), m = 2σ/T, is within 5%.
    let (sigma, t) = (0.3, 3.0);
    let m = 2.0 * sigma / t;
    let dir = tempfile::tempdir().unwrap();
    let scene = crate::common::write(
        dir.path(),
        "g.lua",
        r#"return {
  film = { width = 8, height = 8, spp = 1 },
  camera = { origin = {0, 0, 4}, target = {0, 0, 0}, fov = 40 },
  lights = { { type = "constant", radiance = 1 } },
  materials = { g = { type = "kirchhoff", conductor = true,
    microsurface = { type = "gaussian", sigma = 0.3, correlation = 3, size = 48 } } },
  shapes = { { type = "sphere", material = "g" } },
}"#,
    );
    let pairs = lustre::brdf::check::beckmann_mirror_pairs(m, 3000);
    let input: String = pairs
        .iter()
        .map(|(a, b)| {
            format!(
                "{{\"wi\": [{}, {}, {}], \"wo\": [{}, {}, {}]}}\n",
                a.x, a.y, a.z, b.x, b.y, b.z
            )
        })
        .collect();
    let mut child = std::process::Command::new(env!("CARGO_BIN_EXE_lustre"))
        .args(["brdf", scene.to_str().unwrap(), "--material", "g"])
        .env("LUSTRE_CACHE", "off")
        .stdin(std::process::Stdio::piped())
        .stdout(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    // Written from a thread: the output fills its pipe while the input is still being read.
    let mut stdin = child.stdin.take().unwrap();
    let writer = std::thread::spawn(move || {
        use std::io::Write;
        stdin.write_all(input.as_bytes()).unwrap();
    });
    let out = child.wait_with_output().unwrap();
    writer.join().unwrap();
    assert!(out.status.success());
    let lines: Vec<serde_json::Value> = String::from_utf8(out.stdout)
        .unwrap()
        .lines()
        .map(|l| serde_json::from_str(l).unwrap())
        .collect();
    assert_eq!(lines.len(), pairs.len());
    let (mut diff, mut bias, mut sum) = (0.0, 0.0, 0.0);
    for ((wi, wo), l) in pairs.iter().zip(&lines) {
        let f: Vec<f64> = l["f"]
            .as_array()
            .unwrap()
            .iter()
            .map(|x| x.as_f64().unwrap())
            .collect();
        let got = (f[0] + f[1] + f[2]) / 3.0;
        let want = beckmann_d((*wi + *wo).normalize(), m) / (4.0 * wi.z * wo.z);
        diff += (got - want).abs();
        bias += got - want;
        sum += want;
    }
    assert!(diff / sum <= 0.05, "error {:.4}", diff / sum);
    assert!(bias.abs() / sum <= 0.04, "bias {:.4}", bias / sum);
}
