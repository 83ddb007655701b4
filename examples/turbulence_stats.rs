//! Statistics and cost of the frozen turbulence field (`physics::flow::turbulence`) for TI 0.10,
//! U_ref 1.6 m/s, the seed design's hubs (19.1 m either side, 10 m tips), seed 1 (or the seed
//! given as the first argument):
//!
//!     cargo run --release --example turbulence_stats [-- SEED]

use dual_rotor_oct::physics::flow::field_statistics::{coherence, spectral_slope};
use dual_rotor_oct::physics::flow::turbulence::{
    Part, TurbulenceField, TurbulenceSpec, DEFAULT_RECORD,
};
use nalgebra::{Vector2, Vector3};
use std::hint::black_box;
use std::time::Instant;

const TI: f64 = 0.10;
const U: f64 = 1.6;
const ZC: f64 = 50.0;
const HUB: f64 = 19.1;

fn std_dev(x: &[f64]) -> f64 {
    let n = x.len() as f64;
    let mean = x.iter().sum::<f64>() / n;
    (x.iter().map(|v| (v - mean) * (v - mean)).sum::<f64>() / n).sqrt()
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
        direction: 0.0,
        record: DEFAULT_RECORD,
        hub_offset: HUB,
        rotor_radius: 10.0,
    };
    let best = (0..5)
        .map(|_| {
            let start = Instant::now();
            black_box(TurbulenceField::generate(&spec).expect("valid spec"));
            start.elapsed().as_secs_f64()
        })
        .fold(f64::INFINITY, f64::min);
    let fld = TurbulenceField::generate(&spec).expect("valid spec");
    println!("{fld:?}");
    println!("generation: {:.1} ms (best of 5)", best * 1e3);
    println!(
        "samples: {} B = {:.3} MB = {:.3} MiB; largest embedding part set to zero {:.1e}",
        fld.bytes(),
        fld.bytes() as f64 / 1e6,
        fld.bytes() as f64 / (1024.0 * 1024.0),
        fld.clipped()
    );

    let centre = Vector2::new(0.0, ZC);
    let samples = (DEFAULT_RECORD / TurbulenceField::DT) as usize;
    for (label, y, z) in [
        ("hub 1", HUB, ZC),
        ("between fine nodes", HUB + 1.91, ZC + 1.91),
        ("wing, 8 m from the centre", 8.0, ZC),
    ] {
        let p = Vector3::new(0.0, y, z);
        let comps: Vec<Vec<f64>> = (0..3)
            .map(|c| {
                (0..samples)
                    .map(|n| fld.sample(&p, n as f64 * TurbulenceField::DT, &centre)[c])
                    .collect()
            })
            .collect();
        let ti = comps.iter().map(|x| std_dev(x).powi(2)).sum::<f64>().sqrt();
        println!(
            "TI at {label} ({y}, z_c + {:.2}): {ti:.5} ({:+.1} %)",
            z - ZC,
            100.0 * (ti / TI - 1.0)
        );
    }

    for (iy, iz, c) in [(13, 3, 0), (8, 3, 0), (13, 3, 2)] {
        println!(
            "spectrum slope 0.01–0.5 Hz, fine node ({iy}, {iz}) component {c}: {:.4} (−5/3 = −1.6667)",
            spectral_slope(&fld.node_series(Part::Fine, iy, iz, c), DEFAULT_RECORD)
        );
    }
    for (part, bands) in [
        (Part::Coarse, [(0.0, 0.001), (0.001, 0.002), (0.002, 0.004)]),
        (Part::Fine, [(0.004, 0.01), (0.01, 0.02), (0.02, 0.05)]),
    ] {
        let (_, _, spacing, _, _) = fld.layout(part);
        for dy in [1, 2] {
            for (lo, hi) in bands {
                let (est, veers) = coherence(&fld, part, dy, 0, lo, hi);
                println!(
                    "{part:?} coherence r = {:>5.2} m, {lo:<5}–{hi:<5} Hz: estimate {est:.3}, Veers {veers:.3}, difference {:+.3}",
                    spacing * dy as f64,
                    est - veers
                );
            }
        }
    }

    // Cost of one sample: 4096 points spread over both rotor discs (±19.1 m, radius 10 m,
    // x within ±2 m), the time advancing by one 0.02 s model step every 256 calls.
    let points: Vec<Vector3<f64>> = (0..4096)
        .map(|i| {
            let f = i as f64;
            let side = if i % 2 == 0 { HUB } else { -HUB };
            let r = 10.0 * ((f * 0.618_034).fract());
            let a = f * 2.399_963;
            Vector3::new(2.0 * (f * 0.1).sin(), side + r * a.cos(), ZC + r * a.sin())
        })
        .collect();
    let calls = 10_000_000usize;
    for (label, t0) in [("first hour", 100.0), ("after 10 h", 36_000.0)] {
        let mut acc = Vector3::zeros();
        let start = Instant::now();
        for i in 0..calls {
            let t = t0 + 0.02 * (i / 256) as f64;
            let p = black_box(&points[i % points.len()]);
            acc += fld.sample(p, black_box(t), &centre);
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
