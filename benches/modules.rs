//! What one solver step of the model (the default `solver_step`, 0.1 s) spends in each module,
//! through the crate's public API: `cargo bench --bench modules` (criterion, release profile).
//! A step of `Simulation::advance` evaluates:
//!
//! - both rotors' loads once (`Rotor::loads` ×2, extrapolated and held over the RK4 stages),
//!   and their dynamic wake every `wake_interval` (default 0.3 s: `Rotor::update_wake` ×2 every
//!   third step);
//! - the body's other loads four times (`Simulation::loads`, one per RK4 stage: gravity,
//!   buoyancy, hull drag, the wing, the cable's top force);
//! - the cable once (`Cable::advance` over the step, sub-cycled);
//! - the flow wherever one of these samples it (`Flow::velocity`).
//!
//! `docs/performance.md` adds these up against the whole step (`model/advance_one_step`).
//! Wall-clock figures on a shared machine: compare ratios.

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion};
use dual_rotor_oct::design::Design;
use dual_rotor_oct::model::{Inputs, Parameters, Simulation};
use dual_rotor_oct::physics::body::frames;
use dual_rotor_oct::physics::body::kinematics::BodyMotion;
use dual_rotor_oct::physics::flow::turbulence::TurbulenceSpec;
use dual_rotor_oct::physics::flow::Flow;
use dual_rotor_oct::physics::mooring::cable::Cable;
use dual_rotor_oct::physics::rotor::{Rotor, RotorParams};
use nalgebra::Vector3;
use std::hint::black_box;
use std::time::Duration;

/// The model's default solver step and wake interval.
fn step() -> f64 {
    Parameters::default().solver_step
}
fn wake_interval() -> f64 {
    Parameters::default().wake_interval
}
/// The body's reference point at the baseline depth, level, facing the current.
const BODY: Vector3<f64> = Vector3::new(0.0, 0.0, 75.0);

fn uniform() -> Flow {
    Flow::uniform(1.6)
}

/// The default turbulent current: TI 10 % (FAU three-component), seed 1, the grid centred on
/// the hubs' depth, frozen from the body's position.
fn turbulent() -> Flow {
    let mut flow = Flow::uniform(1.6);
    flow.set_turbulence(TurbulenceSpec {
        intensity: 0.1,
        seed: 1,
        mean_speed: 1.6,
        x0: BODY.x,
        centre_depth: BODY.z + Design::seed().hubs()[0].z,
        direction: 0.0,
        record: 3600.0,
        hub_offset: Design::seed().hubs()[0].y,
        rotor_radius: Design::seed().rotor.tip_radius,
    })
    .unwrap();
    let hubs = Design::seed().hubs();
    flow.follow(&(BODY + 0.5 * (hubs[0] + hubs[1])));
    flow
}

/// The body held still at `BODY` at time `t`.
fn motion(flow: &Flow, t: f64) -> BodyMotion<'_> {
    BodyMotion {
        position: BODY,
        rot: frames::body_to_earth(&frames::attitude(0.0, 0.0, 0.0)),
        velocity: Vector3::zeros(),
        rate: Vector3::zeros(),
        flow,
        time: t,
        held_water: None,
    }
}

/// The starboard rotor of the model (15 elements per blade), at its torque balance in `flow`
/// with a settled wake.
fn rotor(flow: &Flow) -> Rotor {
    let d = Design::seed();
    let geometry = d.rotor_geometry();
    let mut r = Rotor::new(RotorParams {
        blade: d.rotor.table.elements(&geometry, 15).unwrap().into(),
        geometry,
        hub: d.hubs()[0],
        sense: 1.0,
        inertia: d.rotor.inertia,
        gain: d.generator.gain,
        efficiency: d.generator.efficiency,
        lag_rate: d.generator.lag_rate,
        water_density: d.water.density,
        rated: None,
    });
    r.balance(&motion(flow, 0.0));
    r
}

fn rotor_benches(c: &mut Criterion) {
    let mut g = c.benchmark_group("rotor");
    for (name, flow) in [("uniform", uniform()), ("turbulent", turbulent())] {
        // Loads at the present induction: what each solver step asks of each rotor. The spin
        // and the clock move on so that every call sees a new azimuth and a new flow.
        let mut r = rotor(&flow);
        let mut t = 0.0;
        let step = step();
        g.bench_function(BenchmarkId::new("loads", name), |b| {
            b.iter(|| {
                t += step;
                let l = r.loads(black_box(&motion(&flow, t)));
                r.advance_spin(step, l.hydro_torque);
                l.thrust
            })
        });
        // One wake update: the quasi-steady BEM solve of every element (warm-started) and the
        // Øye filters, every `wake_interval`.
        let mut r = rotor(&flow);
        let mut t = 0.0;
        let interval = wake_interval();
        g.bench_function(BenchmarkId::new("update_wake", name), |b| {
            b.iter(|| {
                t += interval;
                r.update_wake(black_box(&motion(&flow, t)), interval);
                r.turn(0.9);
            })
        });
    }
    g.finish();
}

fn wing_and_hull_benches(c: &mut Criterion) {
    let mut g = c.benchmark_group("body");
    let flow = uniform();
    let wing = Design::seed().wing().unwrap();
    g.bench_function("wing_loads", |b| {
        b.iter(|| wing.loads(black_box(&motion(&flow, 0.0))).lift)
    });
    let hull = Design::seed().hull();
    g.bench_function("hull_drag", |b| {
        b.iter(|| hull.drag(black_box(&motion(&flow, 0.0))).force.x)
    });
    g.finish();
}

/// The cable of the baseline (607 m, anchor on the seabed at 325 m, top at the baseline's
/// attachment point) in its static shape under the current.
fn cable(segments: usize, flow: &Flow) -> (Cable, Vector3<f64>) {
    let props = Design::seed().cable_properties(607.0);
    let anchor = Vector3::new(0.0, 0.0, 325.0);
    let top = Vector3::new(500.0, 0.0, 77.0);
    let nodes = Cable::catenary_shape(&props, &anchor, &top, segments).unwrap();
    let mut cable = Cable::new(props, &nodes, 325.0);
    cable.solve_static(flow, 0.0, 1e-9).unwrap();
    (cable, top)
}

fn cable_benches(c: &mut Criterion) {
    let mut g = c.benchmark_group("cable");
    let flow = uniform();
    for segments in [20, 40, 80] {
        // One body step: the sub-cycled explicit integration with the top held.
        let (mut cable, top) = cable(segments, &flow);
        let mut t = 0.0;
        let step = step();
        g.bench_function(BenchmarkId::new("advance_one_step", segments), |b| {
            b.iter(|| {
                t += step;
                cable.advance(step, &top, &top, black_box(&flow), t);
            })
        });
    }
    // The force on the body, once per RK4 stage.
    let (cable, top) = cable(20, &flow);
    g.bench_function(BenchmarkId::new("top_force", 20), |b| {
        b.iter(|| cable.top_force(black_box(&top), &Vector3::zeros(), 0.0, &flow, 0.0))
    });
    g.finish();
}

fn flow_benches(c: &mut Criterion) {
    let mut g = c.benchmark_group("flow");
    // Points spread over the starboard rotor's disc and times over a minute, as the rotors'
    // elements sample the flow; computed beforehand so that only the sampling is timed.
    let points: Vec<(Vector3<f64>, f64)> = (0..64)
        .map(|k| {
            let a = k as f64 * 0.7;
            let r = 1.5 + 8.5 * (k % 8) as f64 / 7.0;
            let p = Vector3::new(3.0, 19.1 + r * a.cos(), 75.57 + r * a.sin());
            (p, k as f64 * 0.93)
        })
        .collect();
    for (name, flow) in [("uniform", uniform()), ("turbulent", turbulent())] {
        let mut k = 0usize;
        g.bench_function(BenchmarkId::new("velocity", name), |b| {
            b.iter(|| {
                k = (k + 1) & 63;
                let (p, t) = &points[k];
                flow.velocity(black_box(p), black_box(*t))
            })
        });
    }
    g.finish();
}

/// The FMU's default parameters, with `turbulence_intensity` set.
fn parameters(turbulence: f64) -> Parameters {
    Parameters {
        turbulence_intensity: turbulence,
        ..Parameters::default()
    }
}

fn model_benches(c: &mut Criterion) {
    let mut g = c.benchmark_group("model");
    for (name, turbulence) in [("laminar", 0.0), ("turbulent", 0.1)] {
        let (mut sim, warning) =
            Simulation::new(parameters(turbulence), Inputs::default(), 0.0).unwrap();
        assert!(warning.is_none(), "{warning:?}");
        // Parts of a step at the model's present state: both rotors' loads (once per step) and
        // the rest of the body's loads (once per RK4 stage, four per step).
        let body = sim.body();
        let t = sim.time();
        g.bench_function(BenchmarkId::new("rotor_loads_both", name), |b| {
            b.iter(|| sim.rotor_loads(black_box(t), black_box(&body)))
        });
        g.bench_function(BenchmarkId::new("body_loads_one_stage", name), |b| {
            b.iter(|| sim.loads(black_box(t), black_box(&body)))
        });
        // What the FMU adds after each communication step: every output from the state, with
        // the rotors' loads that the step left (as after every `fmi2DoStep`).
        let mut stepped = sim.clone();
        stepped.advance(step()).unwrap();
        g.bench_function(BenchmarkId::new("outputs", name), |b| {
            b.iter(|| stepped.outputs())
        });
        // The whole step, run on from the static start (the turbulent field repeats after an
        // hour, so the state stays representative however many steps criterion takes).
        let step = step();
        g.bench_function(BenchmarkId::new("advance_one_step", name), |b| {
            b.iter(|| sim.advance(step).unwrap())
        });
    }
    g.finish();
}

fn config() -> Criterion {
    // Short windows so that the whole suite runs in about a minute on two cores.
    Criterion::default()
        .warm_up_time(Duration::from_millis(500))
        .measurement_time(Duration::from_secs(2))
        .sample_size(50)
}

criterion_group! {
    name = benches;
    config = config();
    targets = rotor_benches, wing_and_hull_benches, cable_benches, flow_benches, model_benches
}
criterion_main!(benches);
