//! The static start: the moored system's equilibrium for the start inputs, so that a run with
//! constant inputs shows no start-up transient.
//!
//! Unknowns are the body's range and elevation seen from the anchor, and its pitch θ, in the
//! vertical plane through the anchor along the mean current's direction β at `initial_depth`
//! ([`heading`]): the body faces the current (yaw β) and roll and the offset across stay zero,
//! since the turbine and its loads are symmetric about that plane. (A current whose direction
//! changes with depth breaks the symmetry a little: the run then starts with a small swing.) For each trial pose the rotors spin at their torque balance with a settled wake, the
//! cable settles into its lumped-mass static shape under the current (Newton on the node
//! positions, warm-started from the last shape), and the residual is the body's net horizontal
//! and vertical force and pitch moment at rest. Newton's method with a finite-difference Jacobian
//! and step halving drives it to zero. With `start_at_equilibrium = false` only x is solved, at
//! `initial_depth` and level attitude.

use super::loads::motion;
use super::Simulation;
use crate::physics::body::frames;
use crate::physics::body::rigid_body::BodyState;
use crate::physics::flow::Flow;
use nalgebra::{DMatrix, DVector, Rotation3, Vector3};

/// Force and moment residuals accepted as equilibrium [N], [N m]: far below anything that
/// moves the 240 t body measurably in a minute.
const FORCE_TOLERANCE: f64 = 0.5;
const MOMENT_TOLERANCE: f64 = 5.0;
/// Cable relaxation tolerance, relative to one node's wet weight.
const CABLE_TOLERANCE: f64 = 1e-7;
const MAX_ITERATIONS: usize = 60;

impl Simulation {
    /// Sets each rotor at body state `s` to the spin where its hydrodynamic torque meets the
    /// generator's, with the wake settled: a rotor that has run long in this state.
    pub(super) fn balance_rotors(&mut self, s: &BodyState) {
        self.x.previous_rotor_loads = None;
        self.m.rotor_loads_now = None;
        let motion = motion(&self.flow, self.x.time, s);
        for r in &mut self.rotors {
            r.balance(&motion);
        }
        // Rated control pitches both rotors alike: they start at the mean of their balances,
        // its integral at the pitch it commands.
        if self.rotors[0].params().rated.is_some() {
            let pitch = 0.5 * (self.rotors[0].pitch() + self.rotors[1].pitch());
            for r in &mut self.rotors {
                r.hold_rated_pitch(pitch, &motion);
            }
            self.x.pitch_integral = pitch;
        }
        self.x.wake_clock = 0.0;
    }
}

/// The direction [rad] the mean current flows towards at `depth` and time `t`, the start's
/// heading; the input's direction where there is no current.
pub(super) fn heading(flow: &Flow, depth: f64, t: f64) -> f64 {
    let v = flow.mean_velocity(depth, t);
    if v.xy().norm() > 0.0 {
        v.y.atan2(v.x)
    } else {
        flow.direction()
    }
}

/// A first guess of the body's distance downstream of the anchor: the cable at nine tenths of
/// its reach.
pub(super) fn first_guess_x(cable_length: f64, seabed_depth: f64, depth: f64) -> f64 {
    let drop = seabed_depth - depth;
    0.9 * (cable_length.powi(2) - drop.powi(2)).max(0.0).sqrt()
}

/// Places the body and cable of `sim` in static equilibrium (see module docs): over x, depth
/// and pitch when `full`, over x alone at `initial_depth` otherwise.
pub(super) fn settle(sim: &mut Simulation, full: bool) -> Result<(), String> {
    let p = sim.parameters().clone();
    let x0 = first_guess_x(p.cable_length, p.seabed_depth, p.initial_depth);
    // The full pose in polar form about the anchor — range ρ and elevation β of the body —
    // so that the nearly inextensible cable's stiff direction (ρ) and the soft swing (β) are
    // separate unknowns: in (x, depth) Newton must follow a curved, narrow valley.
    // The thrust keeps the cable nearly taut: start at its full length (a slack start leaves
    // the forces almost independent of the pose, and Newton's first steps wander).
    let rise = p.seabed_depth - p.initial_depth;
    let range = p.cable_length.max(rise * 1.001);
    let mut u = if full {
        DVector::from_vec(vec![range, (rise / range).asin(), 0.0])
    } else {
        DVector::from_vec(vec![x0])
    };
    let pose = |u: &DVector<f64>| -> (f64, f64, f64) {
        if full {
            (u[0] * u[1].cos(), p.seabed_depth - u[0] * u[1].sin(), u[2])
        } else {
            (u[0], p.initial_depth, 0.0)
        }
    };
    let steps = if full {
        vec![0.02, 1e-4, 1e-3]
    } else {
        vec![0.5]
    };
    let limits = if full {
        vec![20.0, 0.1, 0.2]
    } else {
        vec![50.0]
    };
    let tolerances = if full {
        vec![FORCE_TOLERANCE, FORCE_TOLERANCE, MOMENT_TOLERANCE]
    } else {
        vec![FORCE_TOLERANCE]
    };
    let mut r = residual(sim, pose(&u), full)?;
    for _ in 0..MAX_ITERATIONS {
        if r.iter().zip(&tolerances).all(|(v, t)| v.abs() < *t) {
            return Ok(());
        }
        let n = u.len();
        let mut jacobian = DMatrix::zeros(n, n);
        for j in 0..n {
            let mut up = u.clone();
            up[j] += steps[j];
            let rj = residual(sim, pose(&up), full)?;
            jacobian.set_column(j, &((rj - &r) / steps[j]));
        }
        let mut delta = jacobian
            .lu()
            .solve(&(-&r))
            .ok_or("the static equilibrium's Jacobian is singular")?;
        for j in 0..n {
            delta[j] = delta[j].clamp(-limits[j], limits[j]);
        }
        let norm = |r: &DVector<f64>| {
            r.iter()
                .zip(&tolerances)
                .map(|(v, t)| (v / t).powi(2))
                .sum::<f64>()
        };
        let mut accepted = false;
        for _ in 0..8 {
            let trial = &u + &delta;
            let rt = residual(sim, pose(&trial), full)?;
            if norm(&rt) < norm(&r) {
                u = trial;
                r = rt;
                accepted = true;
                break;
            }
            delta /= 2.0;
        }
        if !accepted {
            break;
        }
    }
    // Leave the simulation at the best pose found, and say why it is not an equilibrium.
    residual(sim, pose(&u), full)?;
    let (x, depth, pitch) = pose(&u);
    Err(format!(
        "Newton's method stopped at x = {x:.1} m, depth {depth:.1} m, pitch {:.2}° with {}",
        pitch.to_degrees(),
        unbalanced(r.as_slice())
    ))
}

/// The loads a residual leaves unbalanced, by name and unit: the net horizontal force, and
/// with the full pose the vertical force and the pitch moment.
fn unbalanced(r: &[f64]) -> String {
    if r.iter().any(|v| !v.is_finite()) {
        return "loads that are not finite numbers there (the trial pose is outside what the models can take)".into();
    }
    let names = [
        ("horizontal force", "N"),
        ("vertical force", "N"),
        ("pitch moment", "N m"),
    ];
    let parts: Vec<String> = r
        .iter()
        .zip(names)
        .map(|(v, (what, unit))| format!("{what} {v:.4e} {unit}"))
        .collect();
    format!("{} unbalanced", parts.join(", "))
}

/// Sets the body at rest at x downstream of the anchor along the start's heading and at
/// `depth`, with pitch θ, settles the cable, and returns the body's net force along the heading
/// and down and its body-frame pitch moment (or the force along the heading alone).
fn residual(
    sim: &mut Simulation,
    (x, depth, pitch): (f64, f64, f64),
    full: bool,
) -> Result<DVector<f64>, String> {
    let beta = heading(sim.flow(), sim.parameters().initial_depth, sim.time());
    let along = Rotation3::from_axis_angle(&Vector3::z_axis(), beta);
    let body = BodyState {
        position: along * Vector3::new(x, 0.0, depth),
        attitude: frames::attitude(0.0, pitch, beta),
        velocity: Vector3::zeros(),
        rate: Vector3::zeros(),
    };
    sim.set_body(&body);
    sim.balance_rotors(&body);
    let top = sim.p.attachment(&body).0;
    let flow = sim.flow().clone();
    let time = sim.time();
    let cable = sim.cable_mut();
    // Only the top moves: the free nodes keep their taut static shape, which Newton needs.
    let mut nodes = cable.nodes().to_vec();
    let n = nodes.len() - 1;
    if nodes[n] != top {
        nodes[n] = top;
        cable.set_shape(&nodes);
    }
    cable.solve_static(&flow, time, CABLE_TOLERANCE)?;
    let w = sim.total_loads(time, &body);
    let f = along.inverse_transform_vector(&(body.attitude * w.force));
    Ok(if full {
        DVector::from_vec(vec![f.x, f.z, w.moment.y])
    } else {
        DVector::from_vec(vec![f.x])
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::{Inputs, Parameters};

    #[test]
    fn an_unbalanced_residual_is_named_and_a_non_finite_one_said_in_words() {
        assert_eq!(
            unbalanced(&[1234.5]),
            "horizontal force 1.2345e3 N unbalanced"
        );
        let full = unbalanced(&[1.0, -2.0, 3.0]);
        assert!(full.contains("vertical force -2.0000e0 N") && full.contains("pitch moment"));
        let nan = unbalanced(&[f64::NAN, 1.0, 2.0]);
        assert!(!nan.contains("NaN") && nan.contains("not finite"), "{nan}");
    }

    #[test]
    fn the_fallback_warning_says_what_failed_and_where_the_run_starts() {
        // In still water the buoyant turbine would float up on a slack cable: no equilibrium.
        let still = Inputs {
            flow_speed: 0.0,
            ..Inputs::default()
        };
        let (_, warning) = Simulation::new(Parameters::default(), still, 0.0).unwrap();
        let w = warning.expect("no equilibrium in still water");
        assert!(
            w.starts_with("no static equilibrium of the moored turbine found"),
            "{w}"
        );
        assert!(
            w.contains("the run starts instead at initial_depth (75 m), level"),
            "{w}"
        );
        assert!(!w.contains('[') && !w.contains("NaN"), "{w}");
    }
}
