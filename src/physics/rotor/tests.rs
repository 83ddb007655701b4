//! The rotor and its generator: against the steady BEM, at its runaway speed, on its torque
//! law and its lag, and its wake's time constant.

use super::*;
use crate::physics::body::frames;
use crate::physics::flow::Flow;
use bem::steady_rotor;

use crate::physics::test_fixtures::{blade, ROTOR, WATER_DENSITY};
use generator::torque_gain;

/// The seed's rotor, water and generator: the FAU torque law and lag (designs/seed.toml).
fn g() -> RotorGeometry {
    ROTOR
}
fn tip() -> f64 {
    ROTOR.tip
}
fn rho() -> f64 {
    WATER_DENSITY
}
pub(super) fn seed_gain() -> f64 {
    torque_gain(WATER_DENSITY, ROTOR.tip, 0.55, 10.14)
}
fn lag_rate() -> f64 {
    700.0
}

fn motion(flow: &Flow) -> BodyMotion<'_> {
    BodyMotion {
        position: Vector3::new(0.0, 0.0, 75.0),
        rot: frames::body_to_earth(&frames::attitude(0.0, 0.0, 0.0)),
        velocity: Vector3::zeros(),
        rate: Vector3::zeros(),
        flow,
        time: 0.0,
        held_water: None,
    }
}

pub(super) fn rotor(sense: f64, gain: f64) -> Rotor {
    Rotor::new(RotorParams {
        blade: blade(15).unwrap().into(),
        geometry: g(),
        hub: Vector3::new(4.0, 19.1, 0.0),
        sense,
        inertia: 1.87e5,
        gain,
        efficiency: 0.98,
        lag_rate: lag_rate(),
        water_density: rho(),
        rated: None,
    })
}

/// Spins a rotor on a body held still until its speed settles; returns the speed.
fn settle(flow_speed: f64, gain: f64) -> f64 {
    let flow = Flow::uniform(flow_speed);
    let m = motion(&flow);
    let mut r = rotor(1.0, gain);
    r.x.speed = 0.5 * flow_speed;
    r.settle_wake(&m);
    let dt = 0.05;
    for _ in 0..8_000 {
        r.update_wake(&m, dt);
        let l = r.loads(&m);
        r.advance_spin(dt, l.hydro_torque);
    }
    r.x.speed
}

#[test]
fn aligned_rotor_with_a_settled_wake_matches_the_steady_bem() {
    // In a uniform axial stream every blade sees the same inflow, so the sum over blades is
    // the steady BEM of the annuli.
    let flow = Flow::uniform(1.6);
    let omega = 9.0 * 1.6 / tip();
    let blade = blade(15).unwrap();
    let steady = steady_rotor(&blade, &g(), rho(), 1.6, omega, 0.0);
    let mut r = rotor(1.0, seed_gain());
    r.x.speed = omega;
    r.x.generator_torque = r.p.gain * omega * omega;
    r.x.azimuth = 0.3;
    r.settle_wake(&motion(&flow));
    let l = r.loads(&motion(&flow));
    assert!((l.thrust - steady.thrust).abs() < 1e-9 * steady.thrust);
    assert!((l.hydro_torque - steady.torque).abs() < 1e-9 * steady.torque);
    assert!((l.inflow - 1.6).abs() < 1e-12);
    // Thrust pushes the body downstream (−x).
    assert!((l.wrench.force.x + steady.thrust).abs() < 1e-6 * steady.thrust);
    // About the shaft the body feels the generator's reaction, in the sense of the spin,
    // and counter-rotating rotors mirror each other.
    let mut other = rotor(-1.0, seed_gain());
    other.x.speed = omega;
    other.x.generator_torque = r.x.generator_torque;
    other.x.azimuth = 0.3;
    other.settle_wake(&motion(&flow));
    let o = other.loads(&motion(&flow));
    assert!((l.wrench.moment.x - l.generator_torque).abs() < 1e-6 * l.generator_torque);
    assert!((o.wrench.moment.x + l.wrench.moment.x).abs() < 1e-6 * l.generator_torque);
    // Blade 1 carries a third of the thrust; its flap moment is that thrust's moment arm.
    assert!(l.root_flap > 0.0 && l.root_flap < l.thrust / 3.0 * (tip() - g().hub));
    // Its edgewise moment about the root is less than a third of the shaft torque, which
    // also carries the hub radius's arm.
    assert!(l.root_edge > 0.0 && 3.0 * l.root_edge < l.hydro_torque);
}

#[test]
fn free_rotor_runs_up_to_its_runaway_speed() {
    // With no generator torque the rotor accelerates until its hydrodynamic torque vanishes.
    let speed = settle(1.6, 0.0);
    let blade = blade(15).unwrap();
    let torque = |tsr: f64| steady_rotor(&blade, &g(), rho(), 1.6, tsr * 1.6 / tip(), 0.0).torque;
    // The runaway λ by bisection on the steady torque.
    let (mut lo, mut hi) = (10.0, 40.0);
    assert!(torque(lo) > 0.0 && torque(hi) < 0.0);
    for _ in 0..60 {
        let mid = 0.5 * (lo + hi);
        if torque(mid) > 0.0 {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    let tsr = speed * tip() / 1.6;
    eprintln!("runaway: λ = {tsr:.3} simulated, {lo:.3} from the steady torque");
    assert!((tsr - lo).abs() < 0.01 * lo);
}

#[test]
fn generator_law_holds_one_tip_speed_ratio_at_every_flow_speed() {
    let k = seed_gain();
    let tsr: Vec<f64> = [1.0, 1.6, 2.2]
        .iter()
        .map(|&v| settle(v, k) * tip() / v)
        .collect();
    eprintln!("generator law: λ = {tsr:.4?} at 1.0, 1.6, 2.2 m/s");
    assert!(
        tsr.iter().all(|t| (t - tsr[1]).abs() < 0.002 * tsr[1]),
        "{tsr:?}"
    );
    assert!(tsr[1] > 7.0 && tsr[1] < 12.0);
}

#[test]
fn generator_torque_lags_its_law_by_alpha() {
    // A rotor held at constant speed by a matching hydrodynamic torque, its generator
    // starting from zero: τ(t) = Kω²(1 − e^(−αt)), sampled at 0.1 ms steps.
    let mut r = rotor(1.0, seed_gain());
    r.x.speed = 1.5;
    let law = r.p.gain * 1.5 * 1.5;
    let dt = 1e-4;
    let mut t = 0.0;
    while t < 2.0 / lag_rate() - 1e-12 {
        // The hydrodynamic torque that keeps the speed: J·0 = Q − τ at the step's end.
        let e = (-lag_rate() * dt).exp();
        let next = e * r.x.generator_torque + (1.0 - e) * law;
        r.advance_spin(dt, next);
        t += dt;
    }
    let expected = law * (1.0 - (-lag_rate() * t).exp());
    assert!((r.x.speed - 1.5).abs() < 1e-9);
    assert!(
        (r.x.generator_torque - expected).abs() < 1e-3 * law,
        "{} vs {expected}",
        r.x.generator_torque
    );
}

#[test]
fn induction_relaxes_after_a_flow_step_with_oyes_tau1() {
    // Rotor held at a fixed speed; the flow steps from 1.6 to 1.8 m/s. Thrust first jumps
    // (the kinematics change at once), then follows the induction: its slow tail decays
    // with τ1 = 1.1/(1 − 1.3ā)·R/V0 of the new state.
    let omega = 9.0 * 1.6 / tip();
    let mut r = rotor(1.0, 0.0);
    r.x.speed = omega;
    r.settle_wake(&motion(&Flow::uniform(1.6)));
    let after = Flow::uniform(1.8);
    let m = motion(&after);
    let dt = 0.02;
    let mut thrust = Vec::new();
    for _ in 0..(120.0 / dt) as usize {
        r.update_wake(&m, dt);
        thrust.push(r.loads(&m).thrust);
    }
    let blade = blade(15).unwrap();
    let steady = steady_rotor(&blade, &g(), rho(), 1.8, omega, 0.0);
    let last = *thrust.last().unwrap();
    assert!(
        (last - steady.thrust).abs() < 1e-4 * steady.thrust,
        "{last} vs {}",
        steady.thrust
    );
    // Disc-mean induction of the settled new state, for τ1.
    let mut settled = rotor(1.0, 0.0);
    settled.x.speed = omega;
    let (a_mean, v0) = settled.quasi_steady(&m, false, |_, _| {});
    let tau1 = dynamic_wake::tau1(a_mean, tip(), v0);
    let at = |t: f64| thrust[(t / dt) as usize - 1] - last;
    let (t0, t1) = (3.0 * tau1, 5.0 * tau1);
    let measured = (t1 - t0) / (at(t0) / at(t1)).ln();
    eprintln!("τ1 {tau1:.3} s (ā {a_mean:.3}), measured {measured:.3} s");
    assert!((measured - tau1).abs() < 0.03 * tau1);
}

#[test]
fn pitched_rotor_with_a_settled_wake_matches_the_steady_bem_at_that_pitch() {
    // The pitch reaches both the wake's BEM solve and the loads' angle of attack: a rotor with
    // the blades feathered by 0.1 rad gives the steady BEM at 0.1 rad, less than at 0.
    let flow = Flow::uniform(1.6);
    let omega = 9.0 * 1.6 / tip();
    let blade = blade(15).unwrap();
    let flat = steady_rotor(&blade, &g(), rho(), 1.6, omega, 0.0);
    let steady = steady_rotor(&blade, &g(), rho(), 1.6, omega, 0.1);
    let mut r = rotor(1.0, seed_gain());
    r.x.speed = omega;
    r.x.azimuth = 0.3;
    r.set_pitch(0.1);
    r.settle_wake(&motion(&flow));
    let l = r.loads(&motion(&flow));
    assert!((l.thrust - steady.thrust).abs() < 1e-9 * steady.thrust);
    assert!((l.hydro_torque - steady.torque).abs() < 1e-9 * steady.torque);
    assert!(steady.thrust < 0.7 * flat.thrust && steady.torque < 0.9 * flat.torque);
}

#[test]
fn the_pitch_moves_at_its_rate_exactly_and_stops_on_the_command() {
    let mut r = rotor(1.0, seed_gain());
    assert_eq!(r.pitch(), 0.0);
    let mut moved = 0;
    for k in 1..=12 {
        moved += r.advance_pitch(0.1, 0.1, 0.1) as usize;
        let expected = (0.01 * k as f64).min(0.1);
        assert!(
            (r.pitch() - expected).abs() < 1e-15,
            "step {k}: {}",
            r.pitch()
        );
        assert!(r.pitch() <= 0.1);
    }
    assert_eq!(r.pitch(), 0.1, "on the command, not a rounding off it");
    assert_eq!(moved, 10, "it stops moving on the command");
    // Down, at the same rate, to a command a fraction of a step away.
    r.advance_pitch(-0.025, 0.1, 0.1);
    assert!((r.pitch() - 0.09).abs() < 1e-15);
    for _ in 0..20 {
        r.advance_pitch(-0.025, 0.1, 0.1);
        assert!(r.pitch() >= -0.025);
    }
    assert_eq!(r.pitch(), -0.025);
}
