//! The free body against hand calculations from seed Tables 1–2.

use dual_rotor_oct::design::Design;
use dual_rotor_oct::model::{Inputs, Options, Parameters, Simulation};
use dual_rotor_oct::physics::body::frames;
use dual_rotor_oct::physics::body::rigid_body::BodyState;
use nalgebra::Vector3;
use std::f64::consts::PI;

const RHO: f64 = 1030.0;
const G: f64 = 9.80665;
const DRY_MASS: f64 = 218_680.0;

/// Hull volume from Table 2: tank π·1.1²·15, two annular nacelles π(3² − 2²)·4, and a 30 m wing
/// of 5 m chord whose 12 % section has area 0.68505·t·c; plus the calibrated trim volume.
fn hull_volume() -> f64 {
    PI * 1.1 * 1.1 * 15.0
        + 2.0 * PI * (9.0 - 4.0) * 4.0
        + 30.0 * 0.68505 * 0.6 * 5.0
        + Design::seed().tank.trim_volume
}

/// Fills with zero net buoyancy and the CG straight below the CB: the water volume makes up
/// the mass deficit, and its fore–aft split cancels the dry CG's −0.0023 m offset about the
/// chambers at ±4.5 m. With the calibrated trim volume that takes 52 m³, more than the 40 m³ the
/// chambers hold: fills above 1 are a test device here for a neutral free body (the FMU's fill
/// inputs stop at 1).
fn neutral_fills() -> (f64, f64) {
    let water = hull_volume() - DRY_MASS / RHO;
    let split = DRY_MASS * 0.0023 / (RHO * 4.5);
    ((water + split) / 40.0, (water - split) / 40.0)
}

/// The free body: the cable is built (so the start is well defined) and then unhooked; the
/// fills are set past the inputs' range where the test asks for more than the chambers hold.
fn simulation(fills: (f64, f64), flow: f64, step: f64) -> Simulation {
    let p = Parameters {
        solver_step: step,
        ..Parameters::default()
    };
    free_body(p, fills, flow, true)
}

/// The body of `parameters` (started level at `initial_depth`, no static solve) with the
/// cable unhooked, the wing and rotors off, the hull's drag on or off, at x = 0.
fn free_body(mut p: Parameters, fills: (f64, f64), flow: f64, hull_drag: bool) -> Simulation {
    p.start_at_equilibrium = false;
    let i = Inputs {
        flow_speed: flow,
        depth_ref: 75.0,
        ..Inputs::default()
    };
    let (mut sim, _) = Simulation::new(p, i, 0.0).unwrap();
    sim.overfill([fills.0, fills.1]);
    sim.set_options(Options {
        hull_drag,
        mooring: false,
        wing: false,
        rotors: false,
    });
    let mut b = sim.body();
    b.position.x = 0.0;
    sim.place_body(&b);
    sim
}

fn with_attitude(sim: &mut Simulation, roll: f64, pitch: f64, v: Vector3<f64>, w: Vector3<f64>) {
    let mut b = sim.body();
    b.attitude = frames::attitude(roll, pitch, 0.0);
    b.velocity = v;
    b.rate = w;
    sim.place_body(&b);
}

#[test]
fn net_buoyancy_at_half_fill_by_hand() {
    // V = 57.020 + 125.664 + 61.655 = 244.338 m³ of bare hull, B = ρ g V = 2 468 023 N, plus
    // the calibrated trim volume's ρ g ΔV (19.6 m³: 197 976 N).
    // Weight: (218 680 kg dry + 2 × 10 m³ × 1030 kg/m³ water) g = 239 280 · 9.80665 = 2 346 535 N.
    // Net: +121 487 N of bare hull, +319 464 N with the trim.
    let sim = simulation((0.5, 0.5), 1.6, 0.02);
    let trim = RHO * G * Design::seed().tank.trim_volume;
    assert!(
        (sim.net_buoyancy() - trim - 121_487.3).abs() < 1.0,
        "{}",
        sim.net_buoyancy()
    );
    let hand = RHO * G * hull_volume() - (DRY_MASS + 20.0 * RHO) * G;
    assert!((sim.net_buoyancy() - hand).abs() < 1e-6);
}

#[test]
fn the_chambers_span_their_water_weight_and_full_tanks_still_float() {
    let (empty, full) = (
        simulation((0.0, 0.0), 0.0, 0.02).net_buoyancy(),
        simulation((1.0, 1.0), 0.0, 0.02).net_buoyancy(),
    );
    // 40 m³ of water: ρ g · 40 = 404 034 N between empty and full.
    assert!((empty - full - RHO * G * 40.0).abs() < 1e-6);
    // With the calibrated trim volume the full turbine is still buoyant (+117 kN): the wing
    // pulls it down only when pitched nose down.
    assert!(full > 100e3 && full < 130e3, "{full}");
}

#[test]
fn still_water_with_neutral_trim_stays_put() {
    let mut sim = simulation(neutral_fills(), 0.0, 0.02);
    assert!(sim.net_buoyancy().abs() < 1e-3);
    sim.advance(600.0).unwrap();
    let o = sim.outputs();
    assert!(
        (o.depth - 75.0).abs() < 1e-6 && o.x.abs() < 1e-9 && o.y.abs() < 1e-9,
        "{o:?}"
    );
    assert!(
        o.pitch.abs() < 1e-9 && o.roll.abs() < 1e-9 && o.yaw.abs() < 1e-9,
        "{o:?}"
    );
}

/// Period of the first few pitch oscillations, from upward zero crossings.
fn pitch_period(sim: &mut Simulation, cycles: usize) -> f64 {
    let dt = 0.01;
    let mut crossings = Vec::new();
    let mut last = sim.outputs().pitch;
    while crossings.len() < cycles + 1 {
        sim.advance(dt).unwrap();
        let p = sim.outputs().pitch;
        if last < 0.0 && p >= 0.0 {
            // Linear interpolation of the crossing time.
            crossings.push(sim.time() - dt * p / (p - last));
        }
        last = p;
        assert!(sim.time() < 1000.0, "no oscillation");
    }
    (crossings[cycles] - crossings[0]) / cycles as f64
}

#[test]
fn small_pitch_oscillation_period_matches_the_hand_formula() {
    let fills = neutral_fills();
    let mut sim = simulation(fills, 0.0, 0.02);
    sim.set_options(Options {
        hull_drag: false,
        mooring: false,
        wing: false,
        rotors: false,
    });
    with_attitude(
        &mut sim,
        0.0,
        1f64.to_radians(),
        Vector3::zeros(),
        Vector3::zeros(),
    );
    let measured = pitch_period(&mut sim, 4);
    // By hand: the free body turns about its CG under the restoring moment W·BG·θ.
    // Water masses ρ·20·f at x = ±4.5 m; dry CG at z = 0.057 m below the CB.
    let (wf, wa) = (RHO * 20.0 * fills.0, RHO * 20.0 * fills.1);
    let m = DRY_MASS + wf + wa;
    let xg = (DRY_MASS * -0.0023 + (wf - wa) * 4.5) / m;
    let zg = DRY_MASS * 0.057 / m;
    let iyy_origin =
        1.46e6 + DRY_MASS * (0.0023f64.powi(2) + 0.057f64.powi(2)) + (wf + wa) * 4.5 * 4.5;
    let iyy_cg = iyy_origin - m * (xg * xg + zg * zg);
    // Added inertia in pitch by strip theory: the tank's 15 strips of ρπR² at x = −7…7 m
    // (Σx² = 280 m²), each nacelle's 4 strips of ρπ·3² at ±0.5, ±1.5 m (Σx² = 5 m²), and the
    // wing's elliptic section, ρπ((c/2)² − (t/2)²)²/8 per metre over 30 m.
    let added = RHO * PI * 1.21 * 280.0
        + 2.0 * RHO * PI * 9.0 * 5.0
        + 30.0 * RHO * PI * (6.25f64 - 0.09).powi(2) / 8.0;
    let hand = 2.0 * PI * ((iyy_cg + added) / (m * G * zg)).sqrt();
    let without_added_mass = 2.0 * PI * (iyy_cg / (m * G * zg)).sqrt();
    eprintln!("pitch period: measured {measured:.3} s, hand {hand:.3} s ({without_added_mass:.3} s without added mass)");
    assert!(
        (measured - hand).abs() < 0.01 * hand,
        "measured {measured} s, hand {hand} s"
    );
}

fn perturbed(step: f64) -> Simulation {
    let mut sim = simulation(neutral_fills(), 0.0, step);
    sim.set_options(Options {
        hull_drag: false,
        mooring: false,
        wing: false,
        rotors: false,
    });
    with_attitude(
        &mut sim,
        3f64.to_radians(),
        5f64.to_radians(),
        Vector3::new(0.2, 0.1, -0.05),
        Vector3::new(0.01, 0.02, 0.005),
    );
    sim
}

#[test]
fn energy_is_conserved_without_drag() {
    let mut sim = perturbed(0.02);
    let e0 = sim.energy();
    let b = sim.body();
    // Kinetic part alone: the same body at rest has only the potential.
    let mut rest = perturbed(0.02);
    let mut r = rest.body();
    r.velocity = Vector3::zeros();
    r.rate = Vector3::zeros();
    rest.place_body(&r);
    let kinetic = e0 - rest.energy();
    assert!(kinetic > 1e3, "{kinetic}");
    let mut worst: f64 = 0.0;
    for _ in 0..200 {
        sim.advance(1.0).unwrap();
        worst = worst.max((sim.energy() - e0).abs());
    }
    assert!(
        worst < 1e-6 * kinetic,
        "energy drift {worst} J of {kinetic} J"
    );
    assert!(b.position != sim.body().position);
}

#[test]
fn body_integration_converges_at_fourth_order() {
    let state_at = |step: f64| -> BodyState {
        let mut sim = perturbed(step);
        sim.advance(20.0).unwrap();
        sim.body()
    };
    let reference = state_at(0.0025);
    let err = |step: f64| -> f64 {
        let s = state_at(step);
        (s.position - reference.position).norm() + 10.0 * s.attitude.angle_to(&reference.attitude)
    };
    let (e1, e2) = (err(0.08), err(0.04));
    let order = (e1 / e2).log2();
    assert!(
        (order - 4.0).abs() < 0.3,
        "observed order {order} ({e1}, {e2})"
    );
}

#[test]
fn free_body_in_the_current_drifts_and_floats_up() {
    // Not moored: a +121 kN net buoyancy lifts the body to the surface, where it
    // floats with part of the hull above water, and drag carries it along with the current.
    // Fills of 99 % give the bare hull's net buoyancy at 50/50 (+121 kN): 19.6 m³ of trim
    // volume offset by 0.49 × 40 m³ of water.
    let mut sim = simulation((0.99, 0.99), 1.6, 0.02);
    sim.advance(900.0).unwrap();
    // Quadratic drag damps the last of the drift and of the heave (with the wing's large heave
    // added mass, a slow bobbing) only slowly: judge the last five minutes on average.
    let (mut buoyancy, mut samples) = (0.0, 0.0);
    for _ in 0..300 {
        sim.advance(1.0).unwrap();
        let o = sim.outputs();
        assert!(o.depth < 3.0 && o.depth > 0.0, "{o:?}");
        buoyancy += o.net_buoyancy;
        samples += 1.0;
    }
    let o = sim.outputs();
    eprintln!("free body after 1200 s: {o:?}");
    // Quadratic drag closes the gap to the current as 1/t, slower still with the surge added
    // mass: after 20 minutes the body moves within a few per cent of the current.
    assert!(o.velocity_x > 1.45 && o.velocity_x <= 1.6, "{o:?}");
    assert!(
        (buoyancy / samples).abs() < 0.05 * 121_487.0,
        "mean net buoyancy {}",
        buoyancy / samples
    );
    assert!(o.x > 1200.0, "{o:?}");
}

#[test]
fn reaching_the_seabed_stops_the_run_with_the_reason() {
    // The model carries no contact of the body with the seabed: a turbine driven there must
    // stop the run and say why rather than sink through. Placed in still water with its rotor
    // rims 1 m above the seabed and heading down at 3 m/s, it gets there within the next second.
    let mut p = Parameters::default();
    p.start_at_equilibrium = false;
    p.initial_depth = 200.0;
    p.seabed_depth = p.initial_depth + Design::seed().rotor.axis_depth + 10.0 + 1.0;
    let still = Inputs {
        flow_speed: 0.0,
        ..Inputs::default()
    };
    let (mut sim, _) = Simulation::new(p, still, 0.0).unwrap();
    assert!((sim.lowest_point() - (sim.parameters().seabed_depth - 1.0)).abs() < 1e-9);
    let mut b = sim.body();
    b.velocity = Vector3::new(0.0, 0.0, 3.0);
    sim.place_body(&b);
    let why = sim.advance(1.0).expect_err("the rims pass the seabed");
    assert!(
        why.contains("seabed") && why.contains("not modelled"),
        "{why}"
    );
    // The default run stays clear of it: the check costs nothing there.
    let (mut sim, _) = Simulation::new(Parameters::default(), Inputs::default(), 0.0).unwrap();
    assert!(sim.advance(60.0).is_ok());
}

#[test]
fn a_neutral_free_body_moves_with_the_waves_water() {
    // Morison's equation for a body whose mass is the water it displaces: (m + A)·a_body =
    // (ρV + A)·a_water, so the body takes the water's acceleration, whatever its added mass A.
    // Without the Froude–Krylov term it would take only A/(m + A) of it. 30 m down under an
    // Hs 4 m, Tp 12 s sea, without drag, wing, cable or rotors, in still water otherwise;
    // against a twin in calm water, whose slow drift (the hand-made neutral fills leave a
    // residue of net buoyancy) is taken out.
    let free = |wave_height: f64| {
        let p = Parameters {
            solver_step: 0.02,
            initial_depth: 30.0,
            wave_height,
            wave_period: 12.0,
            ..Parameters::default()
        };
        free_body(p, neutral_fills(), 0.0, false)
    };
    // The body's acceleration over each 0.1 s step against the water's local acceleration
    // at the body's middle position and time (comparing velocities instead would mix in the
    // second-order change of the water's velocity along the body's path).
    let (mut sea, mut calm) = (free(4.0), free(0.0));
    let (mut worst, mut largest) = (0.0_f64, 0.0_f64);
    for _ in 0..300 {
        let (v0, w0, p0) = (
            sea.body().earth_velocity(),
            calm.body().earth_velocity(),
            sea.body().position,
        );
        let t0 = sea.time();
        sea.advance(0.1).unwrap();
        calm.advance(0.1).unwrap();
        let a_body =
            ((sea.body().earth_velocity() - v0) - (calm.body().earth_velocity() - w0)) / 0.1;
        let middle = 0.5 * (p0 + sea.body().position);
        let a_water = sea.flow().acceleration(&middle, t0 + 0.05);
        worst = worst.max((a_body - a_water).norm());
        largest = largest.max(a_water.norm());
    }
    println!("largest acceleration of the water {largest:.4} m/s², largest miss {worst:.2e} m/s²");
    assert!(largest > 0.05, "the sea reaches 30 m: {largest}");
    assert!(worst < 0.005 * largest, "{worst} of {largest}");
}
