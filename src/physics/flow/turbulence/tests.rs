use super::synthesis::{Phases, EMBEDDING_TOLERANCE, PHASE_BITS};
use super::*;
use rand_chacha::rand_core::Rng;
use rustfft::num_complex::Complex;
use std::f64::consts::TAU;
use std::sync::OnceLock;

const TI: f64 = 0.1;
const U: f64 = 1.6;
const ZC: f64 = 50.0;
/// The seed design's hubs: 19.1 m either side, 10 m tips.
const HUB: f64 = 19.1;

pub(crate) fn spec(seed: u64) -> TurbulenceSpec {
    TurbulenceSpec {
        intensity: TI,
        seed,
        mean_speed: U,
        x0: 0.0,
        centre_depth: ZC,
        direction: 0.0,
        record: DEFAULT_RECORD,
        hub_offset: HUB,
        rotor_radius: 10.0,
    }
}

/// The field of seed 1, generated once for all the tests that read it.
pub(crate) fn field() -> &'static TurbulenceField {
    static FIELD: OnceLock<TurbulenceField> = OnceLock::new();
    FIELD.get_or_init(|| TurbulenceField::generate(&spec(1)).unwrap())
}

/// The fine grid centred at the coarse grid's centre, as for a body at the start.
const CENTRE: Vector2<f64> = Vector2::new(0.0, ZC);

fn mean_var(x: &[f64]) -> (f64, f64) {
    let n = x.len() as f64;
    let mean = x.iter().sum::<f64>() / n;
    (mean, x.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / n)
}

/// Component c sampled at (0, y, z) every DT over the record.
fn sampled(fld: &TurbulenceField, y: f64, z: f64, c: usize, centre: &Vector2<f64>) -> Vec<f64> {
    let n = (fld.spec().record / DT) as usize;
    (0..n)
        .map(|i| fld.sample(&Vector3::new(0.0, y, z), i as f64 * DT, centre)[c])
        .collect()
}

#[test]
fn the_layout_puts_the_hubs_on_fine_nodes_and_covers_the_turbine() {
    let fld = field();
    let (ny, nz, spacing, samples, dt) = fld.layout(Part::Fine);
    assert_eq!((ny, nz, samples, dt), (17, 7, 14_400, 0.25));
    assert!((spacing - 3.82).abs() < 1e-12);
    for (iy, y) in [(3, -HUB), (13, HUB)] {
        let p = fld.node_position(Part::Fine, iy, 3, &CENTRE);
        assert!((p - Vector2::new(y, ZC)).norm() < 1e-12, "{p}");
    }
    let far = fld.node_position(Part::Fine, 16, 6, &CENTRE);
    assert!(far.x >= HUB + 10.0 && far.y >= ZC + 10.0, "{far}");
    let (cy, cz, cs, cn, cdt) = fld.layout(Part::Coarse);
    assert_eq!((cy, cz, cs, cn, cdt), (49, 21, 8.0, 360, 10.0));
    let corner = fld.node_position(Part::Coarse, 0, 0, &CENTRE);
    assert_eq!(corner, Vector2::new(-192.0, ZC - 80.0));
    // The series and one padding value per grid.
    assert_eq!(fld.bytes(), ((17 * 7 * 14_400 + 49 * 21 * 360) * 3 + 2) * 4);
    println!("{fld:?}");
}

#[test]
fn a_hub_sees_the_spec_intensity_and_each_grid_its_band() {
    let fld = field();
    let sigma2 = TI * TI / 3.0;
    let mut total = 0.0;
    for c in 0..3 {
        total += mean_var(&sampled(fld, HUB, ZC, c, &CENTRE)).1;
    }
    let ti = total.sqrt();
    println!("TI at the hub {ti:.5} (target {TI})");
    assert!((ti / TI - 1.0).abs() < 0.05, "{ti}");
    // Each stored series holds exactly its band's share, which sums to σ² at a fine node
    // that is also a coarse node (the coarse centre, held on the axis of both).
    let coarse = fld.node_series(Part::Coarse, 24, 10, 0);
    let fine = fld.node_series(Part::Fine, 8, 3, 0);
    let v = |x: &[f32]| mean_var(&x.iter().map(|&v| v as f64).collect::<Vec<_>>()).1;
    let (vc, vf) = (v(&coarse), v(&fine));
    println!(
        "coarse share {:.4}, fine share {:.4}",
        vc / sigma2,
        vf / sigma2
    );
    assert!(((vc + vf) / sigma2 - 1.0).abs() < 1e-5, "{vc} + {vf}");
    assert!(vc > 0.7 * sigma2 && vf > 0.1 * sigma2);
}

#[test]
fn same_seed_same_field_other_seed_other_field() {
    let fld = field();
    let again = TurbulenceField::generate(&spec(1)).unwrap();
    let other = TurbulenceField::generate(&spec(2)).unwrap();
    assert_eq!(*fld, again);
    assert_ne!(*fld, other);
    let mut differ = 0;
    for i in 0..100 {
        let p = Vector3::new(
            3.0 * i as f64,
            -40.0 + 0.9 * i as f64,
            30.0 + 0.4 * i as f64,
        );
        let t = 17.3 * i as f64;
        let c = Vector2::new(0.3 * i as f64, ZC + 0.1 * i as f64);
        let (a, b, o) = (
            fld.sample(&p, t, &c),
            again.sample(&p, t, &c),
            other.sample(&p, t, &c),
        );
        for d in 0..3 {
            assert_eq!(a[d].to_bits(), b[d].to_bits());
        }
        if (a - o).norm() > 1e-3 {
            differ += 1;
        }
    }
    assert!(differ > 90, "{differ} of 100 samples differ between seeds");
}

#[test]
fn the_phases_are_uniform_and_independent() {
    let mut rng = ChaCha8Rng::seed_from_u64(7);
    let mut phases = Phases::new(&mut rng);
    let n = 1 << PHASE_BITS;
    let draws = 600 * n;
    let mut count = vec![0usize; n];
    let (mut sum, mut lag) = (Complex::new(0.0, 0.0), Complex::new(0.0, 0.0));
    let mut last = phases.next();
    for _ in 0..draws {
        let z = phases.next();
        let j = ((z.arg().rem_euclid(TAU)) * n as f64 / TAU).round() as usize % n;
        count[j] += 1;
        sum += z;
        lag += z * last.conj();
        last = z;
    }
    let (lo, hi) = (count.iter().min().unwrap(), count.iter().max().unwrap());
    let scale = (draws as f64).sqrt();
    println!(
        "counts per phase {lo}–{hi} (600 expected), |mean| {:.2}/√n, |lag-1 mean| {:.2}/√n",
        sum.norm() / scale,
        lag.norm() / scale
    );
    assert!(*lo > 600 - 5 * 25 && *hi < 600 + 5 * 25);
    assert!(sum.norm() < 5.0 * scale && lag.norm() < 5.0 * scale);
}

#[test]
fn phase_stream_is_pinned() {
    // ChaCha8 from seed_from_u64(1): a change of rand_chacha's stream changes every field.
    let mut rng = ChaCha8Rng::seed_from_u64(1);
    let first: Vec<u64> = (0..3).map(|_| rng.next_u64()).collect();
    assert_eq!(
        first,
        [
            7424550030962593201,
            1482817706323250795,
            11004592982271133285
        ]
    );
    let fld = field();
    let got = [
        fld.node_series(Part::Coarse, 0, 0, 0)[0],
        fld.node_series(Part::Fine, 4, 2, 1)[1000],
        fld.node_series(Part::Fine, 16, 6, 2)[14_399],
    ];
    println!("pinned field values {got:?}");
    for (g, p) in got.iter().zip(PINNED_FIELD) {
        assert!((g - p).abs() < 1e-6, "{g} vs {p}");
    }
}

const PINNED_FIELD: [f32; 3] = [-0.009902238, -0.03585171, -0.021813696];

#[test]
fn the_embeddings_keep_the_coherence() {
    let fld = field();
    println!("largest negative part set to zero: {:.2e}", fld.clipped());
    assert!(fld.clipped() <= EMBEDDING_TOLERANCE, "{}", fld.clipped());
}

#[test]
fn sample_reads_the_nodes_and_advects() {
    let fld = field();
    let centre = Vector2::new(7.3, ZC + 2.1);
    for (iy, iz, n) in [(0, 0, 0), (3, 2, 777), (16, 6, 14_399), (13, 3, 9000)] {
        let q = fld.node_position(Part::Fine, iy, iz, &centre);
        let t = n as f64 * DT;
        let v = fld.sample(&Vector3::new(0.0, q.x, q.y), t, &centre);
        let far = Vector2::new(1e4, -1e4); // the fine grid far away: the slow part alone
        let slow = fld.sample(&Vector3::new(0.0, q.x, q.y), t, &far);
        for c in 0..3 {
            let stored = fld.node_series(Part::Fine, iy, iz, c)[n] as f64;
            assert!(
                (v[c] - slow[c] - stored).abs() < 1e-12,
                "{} vs {stored}",
                v[c]
            );
        }
    }
    for (iy, iz, n) in [(0, 0, 0), (24, 10, 100), (48, 20, 359)] {
        let q = fld.node_position(Part::Coarse, iy, iz, &CENTRE);
        let v = fld.sample(
            &Vector3::new(0.0, q.x, q.y),
            n as f64 * 10.0,
            &Vector2::new(1e4, 0.0),
        );
        for c in 0..3 {
            let stored = fld.node_series(Part::Coarse, iy, iz, c)[n] as f64;
            assert!((v[c] - stored).abs() < 1e-12, "{} vs {stored}", v[c]);
        }
    }
    // Taylor: a point 16 m downstream sees at t + 10 s what x0 sees at t.
    let p = Vector3::new(0.0, 5.3, ZC - 3.1);
    let q = Vector3::new(16.0, 5.3, ZC - 3.1);
    for t in [0.0, 123.45, 3599.0] {
        let (a, b) = (
            fld.sample(&p, t, &CENTRE),
            fld.sample(&q, t + 16.0 / U, &CENTRE),
        );
        assert!((a - b).norm() < 1e-6, "{a} vs {b}");
    }
    // The fine part follows its centre.
    let moved = Vector2::new(40.0, ZC + 5.0);
    let a = fld.sample(&Vector3::new(0.0, 3.0, ZC + 1.0), 55.0, &CENTRE);
    let b = fld.sample(&Vector3::new(0.0, 43.0, ZC + 6.0), 55.0, &moved);
    let slow = |y, z, c: &Vector2<f64>| {
        fld.sample(
            &Vector3::new(0.0, y, z),
            55.0,
            &(c + Vector2::new(1e4, 0.0)),
        )
    };
    let fast_a = a - slow(3.0, ZC + 1.0, &CENTRE);
    let fast_b = b - slow(43.0, ZC + 6.0, &moved);
    assert!((fast_a - fast_b).norm() < 1e-12, "{fast_a} vs {fast_b}");
    // Non-finite input: NaN, no panic.
    assert!(fld
        .sample(&Vector3::new(f64::NAN, 0.0, ZC), 0.0, &CENTRE)
        .x
        .is_nan());
    assert!(fld
        .sample(&Vector3::new(0.0, f64::NAN, ZC), 1.0, &CENTRE)
        .x
        .is_nan());
    assert!(!fld
        .sample(&Vector3::new(0.0, 0.0, ZC), f64::INFINITY, &CENTRE)
        .x
        .is_finite());
}

#[test]
fn the_wrap_and_the_edges_are_continuous() {
    let fld = field();
    let eps = 1e-6;
    for (y, z) in [(0.0, ZC), (HUB, ZC), (-27.0, ZC + 11.0), (150.0, ZC - 70.0)] {
        let p = Vector3::new(0.0, y, z);
        let step = (fld.sample(&p, 1000.0, &CENTRE) - fld.sample(&p, 1000.0 + DT, &CENTRE)).norm();
        let jump = (fld.sample(&p, DEFAULT_RECORD - eps, &CENTRE)
            - fld.sample(&p, DEFAULT_RECORD + eps, &CENTRE))
        .norm();
        let zero = (fld.sample(&p, -eps, &CENTRE) - fld.sample(&p, eps, &CENTRE)).norm();
        println!("at ({y}, {z}): jump at the wrap {jump:.2e}, at 0 {zero:.2e}, one DT elsewhere {step:.2e}");
        assert!(jump < 1e-4 * step.max(1e-3) && zero < 1e-4 * step.max(1e-3));
    }
    // Across every edge, of either grid, the field is continuous: the coarse one held, the
    // fine one fading out over a spacing.
    let d = 1e-7;
    let (_, _, s, _, _) = fld.layout(Part::Fine);
    let (fy, fz) = (8.0 * s, 3.0 * s);
    for (y, z) in [
        (192.0, ZC),
        (-192.0, ZC + 3.0),
        (7.0, ZC - 80.0),
        (-5.0, ZC + 80.0),
        (fy, ZC),
        (-fy, ZC + 1.0),
        (3.0, ZC + fz),
        (3.0, ZC - fz),
        (fy + s, ZC),
        (3.0, ZC + fz + s),
    ] {
        let towards = Vector2::new(y, z - ZC).map(|v| v.signum() * d);
        for t in [10.0, 2000.3] {
            let a = fld.sample(&Vector3::new(0.0, y - towards.x, z - towards.y), t, &CENTRE);
            let b = fld.sample(&Vector3::new(0.0, y + towards.x, z + towards.y), t, &CENTRE);
            assert!((a - b).norm() < 1e-6, "({y}, {z}): {a} vs {b}");
        }
    }
    // Beyond the coarse edge the edge's values hold; beyond the fine reach only the slow
    // part is left.
    let far = fld.sample(&Vector3::new(0.0, 500.0, ZC + 300.0), 55.5, &CENTRE);
    let edge = fld.sample(&Vector3::new(0.0, 192.0, ZC + 80.0), 55.5, &CENTRE);
    assert!((far - edge).norm() < 1e-12, "{far} vs {edge}");
}

#[test]
fn variance_above_two_hertz_is_below_three_per_mille() {
    let prim = |f: f64| f.powf(-2.0 / 3.0);
    let cont = (prim(F_HI) - prim(10.0)) / (prim(1.0 / DEFAULT_RECORD) - prim(10.0));
    let line = |k: usize| (k as f64).powf(-5.0 / 3.0);
    let all: f64 = (1..36_000).map(line).sum();
    let above: f64 = (7200..36_000).map(line).sum();
    println!(
        "variance above 2 Hz: {cont:.5} continuous, {:.5} lines",
        above / all
    );
    assert!(cont < 0.003 && above / all < 0.003);
}

#[test]
fn a_record_as_long_as_the_run_has_no_mean_over_it() {
    let short = TurbulenceField::generate(&TurbulenceSpec {
        record: 1200.0,
        ..spec(4)
    })
    .unwrap();
    let (_, _, _, n, _) = short.layout(Part::Fine);
    assert_eq!(n, 4800);
    for (y, z) in [(HUB, ZC), (-HUB, ZC + 2.0), (60.0, ZC - 20.0)] {
        let x = sampled(&short, y, z, 0, &CENTRE);
        let (mean, var) = mean_var(&x);
        println!(
            "1200 s record at ({y}, {z}): mean {mean:.2e}, σ {:.4}",
            var.sqrt()
        );
        assert!(mean.abs() < 1e-6, "{mean}");
    }
}

#[test]
fn rejects_bad_specs() {
    let ok = spec(1);
    let bad = [
        TurbulenceSpec {
            intensity: -0.1,
            ..ok.clone()
        },
        TurbulenceSpec {
            intensity: f64::NAN,
            ..ok.clone()
        },
        TurbulenceSpec {
            intensity: f64::INFINITY,
            ..ok.clone()
        },
        TurbulenceSpec {
            mean_speed: 0.0,
            ..ok.clone()
        },
        TurbulenceSpec {
            mean_speed: -1.0,
            ..ok.clone()
        },
        TurbulenceSpec {
            mean_speed: f64::NAN,
            ..ok.clone()
        },
        TurbulenceSpec {
            x0: f64::INFINITY,
            ..ok.clone()
        },
        TurbulenceSpec {
            centre_depth: f64::NAN,
            ..ok.clone()
        },
        TurbulenceSpec {
            direction: f64::NAN,
            ..ok.clone()
        },
        TurbulenceSpec {
            record: 30.0,
            ..ok.clone()
        },
        TurbulenceSpec {
            record: 1200.1,
            ..ok.clone()
        },
        TurbulenceSpec {
            record: 1e6,
            ..ok.clone()
        },
        TurbulenceSpec {
            hub_offset: 0.0,
            ..ok.clone()
        },
        TurbulenceSpec {
            rotor_radius: f64::NAN,
            ..ok.clone()
        },
        TurbulenceSpec {
            rotor_radius: 200.0,
            ..ok.clone()
        },
    ];
    for s in &bad {
        let e = TurbulenceField::generate(s).unwrap_err();
        assert!(e.starts_with("turbulence") || e.contains("grid"), "{e}");
    }
    let still = TurbulenceField::generate(&TurbulenceSpec {
        intensity: 0.0,
        ..ok
    })
    .unwrap();
    assert_eq!(
        still.sample(&Vector3::new(1.0, 2.0, 50.0), 3.0, &CENTRE),
        Vector3::zeros()
    );
    let dbg = format!("{still:?}");
    assert!(dbg.contains("17 × 7") && dbg.len() < 600, "{dbg}");
}
