//! Spectral windows in scipy's `get_window(name, n)` convention: periodic ("DFT-even"), i.e. the first `n`
//! points of the symmetric window of length `n + 1`, which is what a Welch/STFT frame wants.

use crate::named::Named;
use std::f64::consts::PI;

/// A named window. All are generalized cosine windows w[i] = Σ_k a_k (−1)^k cos(2π k i / n).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Window {
    Boxcar,
    Hann,
    Hamming,
    Blackman,
    Flattop,
}

/// scipy's window names, lower case as every option; `"hanning"`, `"rectangular"`, `"rect"` and `"ones"` are
/// aliases.
impl Named for Window {
    const NAMES: &'static [(&'static str, Self)] = &[
        ("hann", Window::Hann),
        ("hamming", Window::Hamming),
        ("blackman", Window::Blackman),
        ("boxcar", Window::Boxcar),
        ("flattop", Window::Flattop),
    ];
    const ALIASES: &'static [(&'static str, Self)] = &[
        ("hanning", Window::Hann),
        ("rectangular", Window::Boxcar),
        ("rect", Window::Boxcar),
        ("ones", Window::Boxcar),
    ];
}

impl Window {
    /// Cosine-series coefficients a_k (scipy's values).
    fn coefficients(self) -> &'static [f64] {
        match self {
            Window::Boxcar => &[1.0],
            Window::Hann => &[0.5, 0.5],
            Window::Hamming => &[0.54, 0.46],
            Window::Blackman => &[0.42, 0.50, 0.08],
            Window::Flattop => &[0.21557895, 0.41663158, 0.277263158, 0.083578947, 0.006947368],
        }
    }

    /// The `n` periodic window samples.
    pub fn samples(self, n: usize) -> Vec<f64> {
        let a = self.coefficients();
        (0..n)
            .map(|i| {
                // Same phase as scipy: fac = −π + 2π i / n on the (n+1)-point symmetric grid.
                let fac = -PI + 2.0 * PI * i as f64 / n as f64;
                a.iter().enumerate().map(|(k, &ak)| ak * (k as f64 * fac).cos()).sum()
            })
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::named::parse;

    #[test]
    fn hann_is_periodic_and_peaks_at_centre() {
        let w = Window::Hann.samples(8);
        assert!(w[0].abs() < 1e-15);
        assert!((w[4] - 1.0).abs() < 1e-15);
        // Periodic: symmetric about n/2, not (n−1)/2.
        for i in 1..8 {
            assert!((w[i] - w[8 - i]).abs() < 1e-15);
        }
    }

    #[test]
    fn hamming_ends_at_008() {
        let w = Window::Hamming.samples(16);
        assert!((w[0] - 0.08).abs() < 1e-15);
    }

    #[test]
    fn window_names_are_lower_case_and_take_scipy_aliases() {
        assert_eq!(parse::<Window>("window", "hann").unwrap(), Window::Hann);
        assert!(parse::<Window>("window", "HAMMING").is_err());
        assert_eq!(parse::<Window>("window", "rectangular").unwrap(), Window::Boxcar);
        let e = parse::<Window>("window", "kaiserr").unwrap_err();
        assert!(e.to_string().starts_with("window: unknown value 'kaiserr'"), "{e}");
    }
}
