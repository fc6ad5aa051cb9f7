//! Power spectra of sampled records: a radix-2 FFT and Welch's averaged periodogram.

use nalgebra::Complex;

/// In-place radix-2 decimation-in-time FFT (forward, no scaling); `x.len()` is a power of 2.
pub fn fft(x: &mut [Complex<f64>]) {
    let n = x.len();
    assert!(n.is_power_of_two(), "FFT length must be a power of two");
    let mut j = 0usize;
    for i in 1..n {
        let mut bit = n >> 1;
        while j & bit != 0 {
            j ^= bit;
            bit >>= 1;
        }
        j |= bit;
        if i < j {
            x.swap(i, j);
        }
    }
    let mut len = 2;
    while len <= n {
        let ang = -2.0 * std::f64::consts::PI / len as f64;
        for start in (0..n).step_by(len) {
            for k in 0..len / 2 {
                // Twiddles from the angle directly: no accumulated rotation error.
                let w = Complex::from_polar(1.0, ang * k as f64);
                let a = x[start + k];
                let b = x[start + k + len / 2] * w;
                x[start + k] = a + b;
                x[start + k + len / 2] = a - b;
            }
        }
        len <<= 1;
    }
}

/// A one-sided power spectrum on the bins `k = 0 ..= seg/2` of a segment of `seg`
/// samples (bin k is the angular frequency `2 pi k / seg` per sample).
#[derive(Clone, Debug, PartialEq)]
pub struct Spectrum {
    /// Segment length (a power of two).
    pub seg: usize,
    /// Mean power per bin [signal unit^2]: white noise of variance s^2 gives s^2 in every bin.
    pub power: Vec<f64>,
    /// How many (half-overlapping) segments were averaged.
    pub segments: usize,
}

impl Spectrum {
    /// Weight of bin k in a sum over the full (two-sided) circle of `seg` bins.
    pub fn weight(&self, k: usize) -> f64 {
        if k == 0 || k == self.seg / 2 {
            1.0
        } else {
            2.0
        }
    }

    /// Angular frequency of bin k [rad per sample].
    pub fn omega(&self, k: usize) -> f64 {
        2.0 * std::f64::consts::PI * k as f64 / self.seg as f64
    }
}

/// Welch's estimate: Hann-windowed, half-overlapping segments of `seg` samples (a power
/// of two, at most `x.len()`), each with its mean removed.
pub fn welch(x: &[f64], seg: usize) -> Spectrum {
    assert!(seg.is_power_of_two() && seg >= 4 && seg <= x.len());
    let window: Vec<f64> = (0..seg)
        .map(|t| 0.5 - 0.5 * (2.0 * std::f64::consts::PI * t as f64 / seg as f64).cos())
        .collect();
    let w2: f64 = window.iter().map(|w| w * w).sum();
    let mut power = vec![0.0; seg / 2 + 1];
    let mut buf = vec![Complex::new(0.0, 0.0); seg];
    let mut segments = 0;
    let mut start = 0;
    while start + seg <= x.len() {
        let part = &x[start..start + seg];
        let mean = part.iter().sum::<f64>() / seg as f64;
        for ((b, v), w) in buf.iter_mut().zip(part).zip(&window) {
            *b = Complex::new((v - mean) * w, 0.0);
        }
        fft(&mut buf);
        for (p, b) in power.iter_mut().zip(&buf) {
            *p += b.norm_sqr() / w2;
        }
        segments += 1;
        start += seg / 2;
    }
    for p in power.iter_mut() {
        *p /= segments as f64;
    }
    Spectrum {
        seg,
        power,
        segments,
    }
}

/// The segment length for a record of `n` samples: the largest power of two that gives
/// at least 8 half-overlapping segments, within 64 ..= 4096 (and at most n).
pub fn segment_length(n: usize) -> usize {
    // s-sample segments at hop s/2 give 2 (n - s) / s + 1 of them: >= 8 needs n >= 4.5 s.
    let mut seg = 64usize;
    while seg * 2 <= 4096 && 2 * n >= 9 * (seg * 2) {
        seg *= 2;
    }
    while seg > 4 && seg > n {
        seg /= 2;
    }
    seg
}
