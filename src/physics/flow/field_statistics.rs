//! Statistics of a generated turbulence field's stored series, by which its tests and
//! `examples/turbulence_stats.rs` check it against the spectrum and the Veers coherence it was
//! built for.

use super::turbulence::{Part, TurbulenceField, COHERENCE_DECAY};
use rustfft::num_complex::Complex;
use rustfft::{FftDirection, FftPlannerScalar};

/// Forward DFT of a stored series: bins k = 0 … N − 1 (the series is periodic, so the record's
/// lines are exactly the generated ones).
pub fn spectrum(x: &[f32]) -> Vec<Complex<f64>> {
    let fft = FftPlannerScalar::<f64>::new().plan_fft(x.len(), FftDirection::Forward);
    let mut buf: Vec<Complex<f64>> = x.iter().map(|&v| Complex::new(v as f64, 0.0)).collect();
    fft.process(&mut buf);
    buf
}

/// Least-squares slope of log(band-mean periodogram) against log f over 0.01–0.5 Hz, in bands
/// of a tenth of a decade, of a series over the record `period` [s].
pub fn spectral_slope(x: &[f32], period: f64) -> f64 {
    let spec = spectrum(x);
    let lines = x.len() / 2;
    let mut pts = Vec::new();
    let mut lo = 0.01f64;
    while lo < 0.5 - 1e-9 {
        let hi = (lo * 10f64.powf(0.1)).min(0.5);
        let (mut p, mut lf, mut n) = (0.0, 0.0, 0.0);
        for (k, z) in spec.iter().enumerate().take(lines).skip(1) {
            let f = k as f64 / period;
            if f >= lo && f < hi {
                p += z.norm_sqr();
                lf += f.ln();
                n += 1.0;
            }
        }
        pts.push((lf / n, (p / n).ln()));
        lo = hi;
    }
    let n = pts.len() as f64;
    let mx = pts.iter().map(|p| p.0).sum::<f64>() / n;
    let my = pts.iter().map(|p| p.1).sum::<f64>() / n;
    let sxy: f64 = pts.iter().map(|p| (p.0 - mx) * (p.1 - my)).sum();
    let sxx: f64 = pts.iter().map(|p| (p.0 - mx) * (p.0 - mx)).sum();
    sxy / sxx
}

/// Pooled band coherence Re(ΣXjXk*)/√(Σ|Xj|²Σ|Xk|²) of all node pairs (iy, iz)–(iy + dy,
/// iz + dz) of one grid and all components over lo ≤ f < hi, and the spectrum-weighted Veers
/// value exp(−27 r f/U_ref) over the same band.
pub fn coherence(
    fld: &TurbulenceField,
    part: Part,
    dy: usize,
    dz: usize,
    lo: f64,
    hi: f64,
) -> (f64, f64) {
    let (ny, nz, spacing, samples, _) = fld.layout(part);
    let period = fld.spec().record;
    let lines = samples / 2;
    let band = |k: usize| {
        let f = k as f64 / period;
        f >= lo && f < hi
    };
    let (mut cross, mut pj, mut pk) = (0.0, 0.0, 0.0);
    for iz in 0..nz - dz {
        for iy in 0..ny - dy {
            for c in 0..3 {
                let a = spectrum(&fld.node_series(part, iy, iz, c));
                let b = spectrum(&fld.node_series(part, iy + dy, iz + dz, c));
                for k in (1..lines).filter(|&k| band(k)) {
                    cross += (a[k] * b[k].conj()).re;
                    pj += a[k].norm_sqr();
                    pk += b[k].norm_sqr();
                }
            }
        }
    }
    let r = spacing * ((dy * dy + dz * dz) as f64).sqrt();
    let u = fld.spec().mean_speed;
    let (mut num, mut den) = (0.0, 0.0);
    for k in (1..lines).filter(|&k| band(k)) {
        let f = k as f64 / period;
        let s = f.powf(-5.0 / 3.0);
        num += s * (-COHERENCE_DECAY * r * f / u).exp();
        den += s;
    }
    (cross / (pj * pk).sqrt(), num / den)
}

/// The field's spectrum, coherence and independence of its components, which the statistics
/// above measure; its other properties are tested in `turbulence/tests.rs`.
#[cfg(test)]
mod tests {
    use super::*;
    use crate::physics::flow::turbulence::tests::field;

    #[test]
    fn spectrum_slope() {
        let fld = field();
        for (iy, iz, c) in [(8, 3, 0), (13, 3, 0), (2, 1, 2)] {
            let s = spectral_slope(&fld.node_series(Part::Fine, iy, iz, c), 3600.0);
            println!("slope at fine ({iy},{iz}) component {c}: {s:.4}");
            assert!((s + 5.0 / 3.0).abs() < 0.1, "slope {s}");
        }
    }

    #[test]
    fn coherence_matches_veers_on_both_grids() {
        let fld = field();
        for (part, bands) in [
            (Part::Coarse, [(0.0, 0.001), (0.001, 0.002), (0.002, 0.004)]),
            (Part::Fine, [(0.004, 0.01), (0.01, 0.02), (0.02, 0.05)]),
        ] {
            let (_, _, spacing, _, _) = fld.layout(part);
            for (dy, dz) in [(1, 0), (2, 0), (0, 1), (1, 1)] {
                for (lo, hi) in bands {
                    let (est, veers) = coherence(fld, part, dy, dz, lo, hi);
                    println!(
                        "{part:?}, r = {:.2} m, {lo}–{hi} Hz: estimate {est:.3}, Veers {veers:.3}",
                        spacing * ((dy * dy + dz * dz) as f64).sqrt()
                    );
                    assert!((est - veers).abs() < 0.08, "{est} vs {veers}");
                }
            }
        }
    }

    #[test]
    fn components_are_independent() {
        // Same node, u against w: the line-by-line cosine of the phase difference, averaged
        // over the lines of 0.02–0.5 Hz and all fine nodes, ≈ 0 (±0.003 for independent phases).
        let fld = field();
        let (ny, nz, _, _, _) = fld.layout(Part::Fine);
        let (mut sum, mut n) = (0.0, 0.0);
        for iz in 0..nz {
            for iy in 0..ny {
                let a = spectrum(&fld.node_series(Part::Fine, iy, iz, 0));
                let b = spectrum(&fld.node_series(Part::Fine, iy, iz, 2));
                for k in 72..1800 {
                    sum += (a[k] * b[k].conj()).re / (a[k].norm() * b[k].norm());
                    n += 1.0;
                }
            }
        }
        let est = sum / n;
        println!("u–w phase agreement at the same node, 0.02–0.5 Hz: {est:.4}");
        assert!(est.abs() < 0.02, "{est}");
    }
}
