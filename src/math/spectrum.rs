//! Wavelengths to linear sRGB: the CIE 1931 2° colour-matching functions (the analytic
//! multi-lobe Gaussian fit of Wyman, Sloan and Shirley 2013) and the weights that turn a set of
//! per-wavelength values into RGB.

/// One piecewise Gaussian lobe of the fit: exp(−½ ((λ − μ)/σ)²), σ = σ1 below μ, σ2 above.
fn lobe(l: f64, mu: f64, s1: f64, s2: f64) -> f64 {
    let s = if l < mu { s1 } else { s2 };
    let t = (l - mu) / s;
    (-0.5 * t * t).exp()
}

/// x̄, ȳ, z̄ at wavelength `nm` (nanometres).
pub fn cie_xyz(nm: f64) -> [f64; 3] {
    let x = 1.056 * lobe(nm, 599.8, 37.9, 31.0) + 0.362 * lobe(nm, 442.0, 16.0, 26.7)
        - 0.065 * lobe(nm, 501.1, 20.4, 26.2);
    let y = 0.821 * lobe(nm, 568.8, 46.9, 40.5) + 0.286 * lobe(nm, 530.9, 16.3, 31.1);
    let z = 1.217 * lobe(nm, 437.0, 11.8, 36.0) + 0.681 * lobe(nm, 459.0, 26.0, 13.8);
    [x, y, z]
}

/// XYZ → linear sRGB (D65).
pub fn xyz_to_srgb(c: [f64; 3]) -> [f64; 3] {
    [
        3.2406 * c[0] - 1.5372 * c[1] - 0.4986 * c[2],
        -0.9689 * c[0] + 1.8758 * c[1] + 0.0415 * c[2],
        0.0557 * c[0] - 0.2040 * c[1] + 1.0570 * c[2],
    ]
}

/// `n` wavelengths in µm at the centres of equal bands over 0.38–0.78 µm.
pub fn spectral_wavelengths(n: usize) -> Vec<f64> {
    (0..n)
        .map(|i| 0.38 + 0.40 * (i as f64 + 0.5) / n as f64)
        .collect()
}

/// RGB weights of each wavelength (µm): rgb = Σ_k w_k · value_k. Each channel's weights sum to 1,
/// so a wavelength-independent value v gives (v, v, v) (a flat reflectance spectrum is white);
/// individual weights may be negative (spectral colours lie outside the sRGB gamut).
pub fn rgb_weights(wavelengths: &[f64]) -> Vec<[f64; 3]> {
    let raw: Vec<[f64; 3]> = wavelengths
        .iter()
        .map(|l| xyz_to_srgb(cie_xyz(l * 1000.0)))
        .collect();
    let mut sum = [0.0; 3];
    for w in &raw {
        for c in 0..3 {
            sum[c] += w[c];
        }
    }
    raw.iter()
        .map(|w| [w[0] / sum[0], w[1] / sum[1], w[2] / sum[2]])
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn matching_functions_have_their_known_shape() {
        // ȳ peaks at 1.0 near 555 nm; x̄ has its blue bump; z̄ peaks near 445 nm at ≈ 1.78.
        let y555 = cie_xyz(555.0)[1];
        assert!((y555 - 1.0).abs() < 0.02, "{y555}");
        assert!(cie_xyz(445.0)[0] > 0.3);
        assert!((cie_xyz(445.0)[2] - 1.78).abs() < 0.1);
        // Integrals over the visible range are close to equal (≈ 106.9 nm each for the CIE data).
        let integ = |c: usize| (380..=780).map(|l| cie_xyz(l as f64)[c]).sum::<f64>();
        for c in 0..3 {
            assert!((integ(c) - 106.9).abs() < 3.0, "channel {c}: {}", integ(c));
        }
    }

    #[test]
    fn weights_keep_white_white_and_colour_the_spectrum() {
        let ls = spectral_wavelengths(16);
        let w = rgb_weights(&ls);
        for c in 0..3 {
            assert!((w.iter().map(|x| x[c]).sum::<f64>() - 1.0).abs() < 1e-12);
        }
        // Red wavelengths weigh most in R, blue ones in B.
        let red = w.iter().zip(&ls).find(|(_, l)| **l > 0.62).unwrap().0;
        let blue = w.iter().zip(&ls).find(|(_, l)| **l > 0.44).unwrap().0;
        assert!(red[0] > red[1] && red[0] > red[2]);
        assert!(blue[2] > blue[0] && blue[2] > blue[1]);
    }
}
