//! DeSerializeFMUstate's reader against 100 000 damaged blobs: random bytes, truncations, bit
//! flips, version skew and trailing bytes of a real turbulent state. None may panic; only the
//! undamaged blob may be accepted. A fixed seed makes the corpus the same on every run.

use dual_rotor_oct::fmi::snapshot::Core;
use dual_rotor_oct::model::Simulation;
use rand_chacha::rand_core::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

fn valid_blob() -> Vec<u8> {
    let mut core = Core::new();
    let mut p = core.values.parameters();
    p.turbulence_intensity = 0.1;
    let (mut sim, _) = Simulation::new(p, core.values.inputs(), 0.0).unwrap();
    sim.advance(5.0).unwrap();
    core.simulation = Some(sim);
    core.serialize().unwrap()
}

#[test]
fn damaged_blobs_are_refused_without_a_panic() {
    let blob = valid_blob();
    assert!(Core::deserialize(&blob).is_ok());
    let mut rng = ChaCha8Rng::seed_from_u64(2026);
    let below = |n: usize, rng: &mut ChaCha8Rng| (rng.next_u64() % n as u64) as usize;
    let mut counts = [0usize; 5];
    for case in 0..100_000 {
        let kind = case % 5;
        let damaged: Vec<u8> = match kind {
            // Random bytes of random length.
            0 => {
                let n = below(4096, &mut rng);
                (0..n).map(|_| rng.next_u64() as u8).collect()
            }
            // The real blob cut short.
            1 => blob[..below(blob.len(), &mut rng)].to_vec(),
            // One to eight bits flipped anywhere.
            2 => {
                let mut b = blob.clone();
                for _ in 0..1 + below(8, &mut rng) {
                    let i = below(b.len(), &mut rng);
                    b[i] ^= 1 << below(8, &mut rng);
                }
                b
            }
            // Another format version.
            3 => {
                let mut b = blob.clone();
                let v = (rng.next_u64() as u32).max(3);
                b[8..12].copy_from_slice(&v.to_le_bytes());
                b
            }
            // Bytes appended.
            _ => {
                let mut b = blob.clone();
                let n = 1 + below(64, &mut rng);
                b.extend((0..n).map(|_| rng.next_u64() as u8));
                b
            }
        };
        if damaged == blob {
            continue;
        }
        let result = std::panic::catch_unwind(|| Core::deserialize(&damaged).is_err());
        assert_eq!(
            result.ok(),
            Some(true),
            "case {case} (kind {kind}) was accepted or panicked"
        );
        counts[kind] += 1;
    }
    eprintln!("refused: {counts:?} (random, truncated, bit-flipped, version, trailing)");
}
