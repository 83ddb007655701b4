//! The lumped-mass mooring cable against the closed-form catenary, a taut-string frequency and
//! its own convergence, and the moored turbine's static start.

use dual_rotor_oct::design::Design;
use dual_rotor_oct::model::{Inputs, Parameters, Simulation};
use dual_rotor_oct::physics::flow::Flow;
use dual_rotor_oct::physics::mooring::cable::Cable;
use dual_rotor_oct::physics::mooring::catenary::{self, CatenaryLine};
use nalgebra::Vector3;
use std::f64::consts::PI;

const SEABED: f64 = 325.0;

fn still() -> Flow {
    Flow::uniform(0.0)
}

/// A cable of `n` segments from the anchor to `top`, settled under `flow`.
fn settled(n: usize, top: Vector3<f64>, flow: &Flow) -> Cable {
    let props = Design::seed().cable_properties(607.0);
    let anchor = Vector3::new(0.0, 0.0, SEABED);
    let nodes = Cable::catenary_shape(&props, &anchor, &top, n).unwrap();
    let mut cable = Cable::new(props, &nodes, SEABED);
    cable.solve_static(flow, 0.0, 1e-9).unwrap();
    cable
}

/// Where the line leaves the seabed: from the first suspended node, along the catenary that
/// leaves the seabed horizontally with horizontal tension `h`, x − x_td = (h/w)·acosh(1 + w·z/h).
fn touchdown(cable: &Cable, h: f64) -> f64 {
    let w = cable.properties().wet_weight();
    let nodes = cable.nodes();
    let floor = nodes[1].z;
    let first = nodes.iter().position(|p| floor - p.z > 0.05).unwrap();
    let p = nodes[first];
    p.x - h / w * (1.0 + w * (floor - p.z) / h).acosh()
}

#[test]
fn static_shape_matches_the_elastic_catenary_with_seabed_contact() {
    // Jonkman (2007), NREL/TP-500-41958 §4.2: fairlead 500 m downstream and 248 m above the
    // anchor, part of the line on a frictionless seabed.
    let top = Vector3::new(500.0, 0.0, 77.0);
    let cable = settled(40, top, &still());
    let props = cable.properties();
    let line = CatenaryLine {
        length: props.length,
        weight_per_length: props.wet_weight(),
        axial_stiffness: props.axial_stiffness,
        seabed_friction: 0.0,
    };
    let exact = catenary::solve(500.0, SEABED - 77.0, &line).unwrap();
    assert!(exact.seabed_length > 50.0, "the case must touch down");
    let f = cable.top_force(&top, &Vector3::zeros(), 0.0, &still(), 0.0);
    let tension = f.norm();
    let exact_tension = exact.hf.hypot(exact.vf);
    let td = touchdown(&cable, -f.x);
    eprintln!(
        "N = 40: top tension {tension:.0} N (catenary {exact_tension:.0} N), touchdown {td:.2} m (catenary {:.2} m)",
        exact.touchdown_x
    );
    assert!((tension - exact_tension).abs() < 0.01 * exact_tension);
    assert!((td - exact.touchdown_x).abs() < 0.01 * exact.touchdown_x);
}

#[test]
fn top_tension_converges_with_segments() {
    let top = Vector3::new(500.0, 0.0, 77.0);
    let flow = Flow::uniform(1.6);
    let tension: Vec<f64> = [10, 20, 40, 80]
        .iter()
        .map(|&n| {
            settled(n, top, &flow)
                .top_force(&top, &Vector3::zeros(), 0.0, &flow, 0.0)
                .norm()
        })
        .collect();
    let d: Vec<f64> = tension.windows(2).map(|w| (w[1] - w[0]).abs()).collect();
    eprintln!(
        "top tension at N = 10, 20, 40, 80 in 1.6 m/s: {tension:.1?} N; successive changes {d:.1?} N"
    );
    // The first doubling removes most of the error; beyond it the touchdown node's position
    // relative to the seabed leaves a small non-monotonic remainder.
    assert!(d[1] < 0.5 * d[0], "{tension:?}");
    assert!(
        d[1] < 5e-4 * tension[3] && d[2] < 5e-4 * tension[3],
        "{tension:?}"
    );
}

#[test]
fn moored_equilibrium_converges_with_segments() {
    let run = |n: usize| -> (f64, f64, f64) {
        let (sim, warning) = Simulation::new(parameters(n, true), baseline_inputs(), 0.0).unwrap();
        assert!(warning.is_none(), "{warning:?}");
        let o = sim.outputs();
        (o.depth, o.x, o.cable_tension_top)
    };
    let results: Vec<(f64, f64, f64)> = [10, 20, 40, 80].iter().map(|&n| run(n)).collect();
    eprintln!("(depth, x, top tension) at N = 10, 20, 40, 80: {results:.3?}");
    let x: Vec<f64> = results.iter().map(|r| r.1).collect();
    let dx: Vec<f64> = x.windows(2).map(|w| (w[1] - w[0]).abs()).collect();
    eprintln!(
        "observed order in x: {:.2}, {:.2}",
        (dx[0] / dx[1]).log2(),
        (dx[1] / dx[2]).log2()
    );
    assert!(dx[1] < dx[0] && dx[2] < dx[1], "{x:?}");
    // Depth is set by a soft vertical balance; it still settles to a tenth of a percent.
    let depth: Vec<f64> = results.iter().map(|r| r.0).collect();
    assert!((depth[3] - depth[2]).abs() < 1e-3 * depth[3], "{depth:?}");
}

#[test]
fn taut_line_first_frequency_matches_the_string_formula() {
    // A horizontal line stretched 0.5 % between two fixed points, plucked sideways in its
    // first mode: out of the plane of its sag it vibrates as a taut string,
    // ω₁ = (π/L_s)·√(T/m′), with m′ the mass per stretched length including added mass.
    let n = 40;
    let props = Design::seed().cable_properties(607.0);
    let stretched = 1.005 * props.length;
    let depth = 150.0;
    let a = Vector3::new(0.0, 0.0, depth);
    let b = Vector3::new(stretched, 0.0, depth);
    let nodes: Vec<Vector3<f64>> = (0..=n)
        .map(|i| a + (b - a) * (i as f64 / n as f64))
        .collect();
    let mut cable = Cable::new(props.clone(), &nodes, 1000.0);
    cable.solve_static(&still(), 0.0, 1e-9).unwrap();
    let static_tension = cable.tensions().iter().sum::<f64>() / n as f64;
    let mut plucked = cable.nodes().to_vec();
    for (i, p) in plucked.iter_mut().enumerate() {
        p.y += 0.2 * (PI * i as f64 / n as f64).sin();
    }
    cable.set_shape(&plucked);
    let dt = 0.01;
    let mut t = 0.0;
    let mut last = cable.nodes()[n / 2].y;
    let mut crossings = Vec::new();
    while crossings.len() < 4 && t < 100.0 {
        cable.advance(dt, &b, &b, &still(), t);
        t += dt;
        let y = cable.nodes()[n / 2].y;
        if last > 0.0 && y <= 0.0 {
            crossings.push(t - dt * y / (y - last));
        }
        last = y;
    }
    let measured = 2.0 * PI / ((crossings[3] - crossings[0]) / 3.0);
    // The tension is the static line's own: the sag adds a little to the 0.5 % stretch.
    let tension = static_tension;
    let added = 1030.0 * props.area() * props.ca_normal;
    let per_stretched = (props.mass_per_length + added) * props.length / stretched;
    let hand = PI / stretched * (tension / per_stretched).sqrt();
    eprintln!("taut line: ω₁ measured {measured:.4} rad/s, string formula {hand:.4} rad/s");
    assert!((measured - hand).abs() < 0.01 * hand);
}

#[test]
fn cable_energy_decays_and_never_grows() {
    let top = Vector3::new(500.0, 0.0, 77.0);
    let mut cable = settled(20, top, &still());
    let rest = cable.energy();
    let mut shape = cable.nodes().to_vec();
    for (i, p) in shape.iter_mut().enumerate().take(20).skip(1) {
        p.y += 2.0 * (PI * i as f64 / 20.0).sin();
        p.z -= 1.0 * (2.0 * PI * i as f64 / 20.0).sin();
    }
    cable.set_shape(&shape);
    let start = cable.energy() - rest;
    assert!(start > 0.0);
    let mut last = start;
    for k in 0..600 {
        cable.advance(0.1, &top, &top, &still(), k as f64 * 0.1);
        let e = cable.energy() - rest;
        assert!(
            e <= last + 1e-6 * start,
            "energy grew at t = {} s: {last} → {e}",
            (k + 1) as f64 * 0.1
        );
        last = e;
    }
    assert!(last < 0.2 * start, "no decay: {start} → {last}");
}

/// The FMU's defaults (the variable table's start values) with `n` segments.
fn parameters(n: usize, equilibrium: bool) -> Parameters {
    Parameters {
        cable_segments: n,
        seabed_depth: SEABED,
        start_at_equilibrium: equilibrium,
        ..Parameters::default()
    }
}

/// The seed's baseline: 1.6 m/s, both chambers half full.
fn baseline_inputs() -> Inputs {
    Inputs {
        flow_speed: 1.6,
        fill_fore: 0.5,
        fill_aft: 0.5,
        depth_ref: 75.0,
        ..Inputs::default()
    }
}

fn baseline(n: usize, equilibrium: bool) -> Simulation {
    Simulation::new(parameters(n, equilibrium), baseline_inputs(), 0.0)
        .unwrap()
        .0
}

#[test]
fn static_start_shows_no_transient() {
    let mut sim = baseline(20, true);
    let start = sim.outputs();
    sim.advance(60.0).unwrap();
    let end = sim.outputs();
    eprintln!(
        "static start: depth {} → {}, pitch {} → {}, tension {} → {}",
        start.depth,
        end.depth,
        start.pitch,
        end.pitch,
        start.cable_tension_top,
        end.cable_tension_top
    );
    assert!((end.depth - start.depth).abs() < 3.0, "{start:?} → {end:?}");
    assert!(
        (end.cable_tension_top - start.cable_tension_top).abs() < 0.01 * start.cable_tension_top
    );
}

#[test]
fn hundred_segments_stay_stable_for_twenty_minutes() {
    // Released at 75 m, level, the body finds its moored equilibrium on its own; with 100
    // segments the sub-cycled cable must stay bounded and on the seabed, not through it.
    let mut sim = baseline(100, false);
    let mut deepest: f64 = 0.0;
    for _ in 0..1200 {
        sim.advance(1.0).unwrap();
        deepest = deepest.max(sim.cable().nodes().iter().map(|p| p.z).fold(0.0, f64::max));
    }
    let o = sim.outputs();
    assert!(o.depth.is_finite() && o.cable_tension_top.is_finite());
    assert!(
        deepest < SEABED + 0.05,
        "a node sank {} m into the seabed",
        deepest - SEABED
    );
    let later = {
        sim.advance(10.0).unwrap();
        sim.outputs()
    };
    assert!(
        (later.depth - o.depth).abs() < 0.5,
        "not settled: {o:?} → {later:?}"
    );
}

#[test]
fn pump_takes_the_fore_chamber_from_half_to_full_in_435_seconds() {
    // 10 m³ at 0.023 m³/s is 434.78 s.
    let mut p = parameters(20, true);
    p.pump_rate = 0.023;
    let (mut sim, _) = Simulation::new(p, baseline_inputs(), 0.0).unwrap();
    sim.set_inputs(Inputs {
        fill_fore: 1.0,
        ..baseline_inputs()
    })
    .unwrap();
    let step = 0.02;
    let mut full_at = None;
    for k in 1..=25_000 {
        sim.advance(step).unwrap();
        if full_at.is_none() && sim.outputs().fill_fore_actual >= 1.0 {
            full_at = Some(k as f64 * step);
            break;
        }
    }
    let full_at = full_at.expect("never full");
    assert!(
        (full_at - 10.0 / 0.023).abs() <= step,
        "full after {full_at} s"
    );
    assert_eq!(sim.outputs().fill_aft_actual, 0.5);
}
