//! Statistics and cost of the frozen turbulence field (`physics::turbulence`) for TI 0.10,
//! U_ref 1.6 m/s, seed 1 (or the seed given as the first argument):
//!
//!     cargo run --release --example turbulence_stats [-- SEED]

use dual_rotor_oct::physics::turbulence::{
    TurbulenceField, TurbulenceSpec, COHERENCE_DECAY, NY, NZ, PERIOD, SAMPLES, SAMPLE_BYTES,
    SPACING,
};
use nalgebra::Vector3;
use rustfft::num_complex::Complex;
use rustfft::{FftDirection, FftPlannerScalar};
use std::hint::black_box;
use std::time::Instant;

const TI: f64 = 0.10;
const U: f64 = 1.6;
const ZC: f64 = 50.0;

fn spectrum(x: &[f32]) -> Vec<Complex<f64>> {
    let fft = FftPlannerScalar::<f64>::new().plan_fft(x.len(), FftDirection::Forward);
    let mut buf: Vec<Complex<f64>> = x.iter().map(|&v| Complex::new(v as f64, 0.0)).collect();
    fft.process(&mut buf);
    buf
}

fn std_dev(x: &[f64]) -> f64 {
    let n = x.len() as f64;
    let mean = x.iter().sum::<f64>() / n;
    (x.iter().map(|v| (v - mean) * (v - mean)).sum::<f64>() / n).sqrt()
}

/// Least-squares slope of log(band-mean periodogram) against log f, 0.01–0.5 Hz, ten bands
/// per decade.
fn slope(x: &[f32]) -> f64 {
    let spec = spectrum(x);
    let mut pts = Vec::new();
    let mut lo = 0.01f64;
    while lo < 0.5 - 1e-9 {
        let hi = (lo * 10f64.powf(0.1)).min(0.5);
        let (mut p, mut lf, mut n) = (0.0, 0.0, 0.0);
        for (k, z) in spec.iter().enumerate().take(SAMPLES / 2).skip(1) {
            let f = k as f64 / PERIOD;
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

/// Pooled band coherence Re(ΣXjXk*)/√(Σ|Xj|²Σ|Xk|²) over all node pairs `dy` nodes apart
/// along y and all components, and the spectrum-weighted Veers value over the band.
fn coherence(fld: &TurbulenceField, dy: usize, lo: f64, hi: f64) -> (f64, f64) {
    let spectra: Vec<Vec<Vec<Complex<f64>>>> = (0..NZ * NY)
        .map(|m| {
            (0..3)
                .map(|c| spectrum(fld.node_series(m % NY, m / NY, c)))
                .collect()
        })
        .collect();
    let lines: Vec<usize> = (1..SAMPLES / 2)
        .filter(|&k| {
            let f = k as f64 / PERIOD;
            f >= lo && f < hi
        })
        .collect();
    let (mut cross, mut pj, mut pk) = (0.0, 0.0, 0.0);
    for iz in 0..NZ {
        for iy in 0..NY - dy {
            for (a, b) in spectra[iz * NY + iy]
                .iter()
                .zip(&spectra[iz * NY + iy + dy])
            {
                for &k in &lines {
                    cross += (a[k] * b[k].conj()).re;
                    pj += a[k].norm_sqr();
                    pk += b[k].norm_sqr();
                }
            }
        }
    }
    let r = SPACING * dy as f64;
    let (mut num, mut den) = (0.0, 0.0);
    for &k in &lines {
        let f = k as f64 / PERIOD;
        let s = f.powf(-5.0 / 3.0);
        num += s * (-COHERENCE_DECAY * r * f / U).exp();
        den += s;
    }
    (cross / (pj * pk).sqrt(), num / den)
}

fn main() {
    let seed = std::env::args()
        .nth(1)
        .map(|s| s.parse().expect("seed: an unsigned integer"))
        .unwrap_or(1);
    let spec = TurbulenceSpec {
        intensity: TI,
        seed,
        mean_speed: U,
        x0: 0.0,
        centre_depth: ZC,
    };
    let start = Instant::now();
    let fld = TurbulenceField::generate(&spec).expect("valid spec");
    let gen = start.elapsed();
    println!("{fld:?}");
    println!("generation: {:.1} ms", gen.as_secs_f64() * 1e3);
    println!(
        "samples: {SAMPLE_BYTES} B = {:.3} MB = {:.3} MiB",
        SAMPLE_BYTES as f64 / 1e6,
        SAMPLE_BYTES as f64 / (1024.0 * 1024.0)
    );

    // TI: centre node from the stored series, the hub by sampling every DT over the hour.
    let node_ti = |iy, iz| {
        (0..3)
            .map(|c| {
                let x: Vec<f64> = fld
                    .node_series(iy, iz, c)
                    .iter()
                    .map(|&v| v as f64)
                    .collect();
                std_dev(&x).powi(2)
            })
            .sum::<f64>()
            .sqrt()
    };
    println!(
        "TI target {TI}: centre node (4, 2) {:.5}, node (6, 2) {:.5}",
        node_ti(4, 2),
        node_ti(6, 2)
    );
    let hub = Vector3::new(0.0, 19.1, ZC + 1.28);
    let comps: Vec<Vec<f64>> = (0..3)
        .map(|c| {
            (0..SAMPLES)
                .map(|n| fld.sample(&hub, n as f64 * TurbulenceField::DT)[c])
                .collect()
        })
        .collect();
    let hub_ti = comps.iter().map(|x| std_dev(x).powi(2)).sum::<f64>().sqrt();
    println!(
        "TI at the hub (x0, 19.1, z_c + 1.28): {hub_ti:.5} ({:+.1} %); σ u, v, w {:.5} {:.5} {:.5}",
        100.0 * (hub_ti / TI - 1.0),
        std_dev(&comps[0]),
        std_dev(&comps[1]),
        std_dev(&comps[2])
    );

    for (iy, iz, c) in [(4, 2, 0), (6, 2, 0), (4, 2, 2)] {
        println!(
            "spectrum slope 0.01–0.5 Hz, node ({iy}, {iz}) component {c}: {:.4} (−5/3 = −1.6667)",
            slope(fld.node_series(iy, iz, c))
        );
    }

    for dy in [1, 2] {
        for (lo, hi) in [(0.002, 0.004), (0.005, 0.01), (0.01, 0.02)] {
            let (est, veers) = coherence(&fld, dy, lo, hi);
            println!(
                "coherence r = {:>2} m, {lo:<5}–{hi:<5} Hz: estimate {est:.3}, Veers {veers:.3}, \
                 difference {:+.3}",
                SPACING * dy as f64,
                est - veers
            );
        }
    }

    // Cost of one sample: 4096 points spread over both rotor discs (±19.1 m, radius 10 m,
    // x within ±2 m), the time advancing by one 0.02 s model step every 256 calls.
    let points: Vec<Vector3<f64>> = (0..4096)
        .map(|i| {
            let f = i as f64;
            let side = if i % 2 == 0 { 19.1 } else { -19.1 };
            let r = 10.0 * ((f * 0.618_034).fract());
            let a = f * 2.399_963;
            Vector3::new(
                2.0 * (f * 0.1).sin(),
                side + r * a.cos(),
                ZC + 1.28 + r * a.sin(),
            )
        })
        .collect();
    let calls = 10_000_000usize;
    for (label, t0) in [("first hour", 100.0), ("after 10 h (rem_euclid)", 36_000.0)] {
        let mut acc = Vector3::zeros();
        let start = Instant::now();
        for i in 0..calls {
            let t = t0 + 0.02 * (i / 256) as f64;
            let p = black_box(&points[i % points.len()]);
            acc += fld.sample(p, black_box(t));
        }
        let dt = start.elapsed();
        black_box(acc);
        println!(
            "sample, {label}: {:.1} ns per call ({calls} calls in {:.3} s)",
            dt.as_secs_f64() * 1e9 / calls as f64,
            dt.as_secs_f64()
        );
    }
}
