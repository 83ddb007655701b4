//! The current value of every variable, one slot per row of the variable table, and the
//! mapping between those slots and the physics' parameters, inputs and outputs.

use super::variables::{index_of, slot, vr, Start, VARIABLES};
use crate::model::{
    GeneratorControl, Inputs, OutputRates, Outputs, Parameters, CABLE_SHAPE_POINTS, PROBES,
};
use nalgebra::Vector3;
use serde::{Deserialize, Serialize};

/// Reals as they are; Integers and Booleans stored exactly as f64 (every i32 and 0/1 is exact).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Values(Vec<f64>);

impl Values {
    /// The start values of the table (NaN until an output is first calculated).
    pub fn start() -> Self {
        Values(
            VARIABLES
                .iter()
                .map(|v| match v.start {
                    Start::Real(x) => x,
                    Start::Integer(i) => i as f64,
                    Start::Boolean(b) => b as i32 as f64,
                    Start::None | Start::String(_) => f64::NAN,
                })
                .collect(),
        )
    }

    /// Every slot 0: the input derivatives before any is set.
    pub fn zeros() -> Self {
        Values(vec![0.0; VARIABLES.len()])
    }

    /// Slots held: one per table row in every Values the FMU makes.
    pub fn slots(&self) -> usize {
        self.0.len()
    }

    #[inline]
    pub fn get(&self, slot: usize) -> f64 {
        self.0[slot]
    }

    #[inline]
    pub fn set(&mut self, slot: usize, value: f64) {
        self.0[slot] = value;
    }

    pub fn store_outputs(&mut self, o: &Outputs) {
        each_output(o, |slot, x| self.set(slot, x));
    }

    /// The probes' velocities (`Simulation::probes`).
    pub fn store_probes(&mut self, probes: &[Vector3<f64>; PROBES]) {
        for (k, v) in probes.iter().enumerate() {
            self.set(slot::PROBE_U_0 + k, v.x);
            self.set(slot::PROBE_V_0 + k, v.y);
            self.set(slot::PROBE_W_0 + k, v.z);
        }
    }

    /// Whether `slot` is a probe's velocity.
    pub fn is_probe(slot: usize) -> bool {
        (slot::PROBE_U_0..=slot::PROBE_W_20).contains(&slot)
    }

    /// The name of the first output of `o` that is not finite, if any.
    pub fn non_finite_output(o: &Outputs) -> Option<&'static str> {
        let mut first = None;
        each_output(o, |slot, x| {
            if first.is_none() && !x.is_finite() {
                first = Some(VARIABLES[slot].name);
            }
        });
        first
    }
}

/// The first derivative in `r` of the output in `slot`, if it has one (the outputs with
/// `derivative = true` in the table, which a test holds to this list).
pub fn output_rate(slot: usize, r: &OutputRates) -> Option<f64> {
    Some(match slot {
        slot::DEPTH => r.depth,
        slot::X => r.x,
        slot::Y => r.y,
        slot::ROLL => r.roll,
        slot::PITCH => r.pitch,
        slot::YAW => r.yaw,
        slot::VELOCITY_X => r.velocity_x,
        slot::VELOCITY_Y => r.velocity_y,
        slot::DEPTH_RATE => r.depth_rate,
        slot::ROLL_RATE => r.roll_rate,
        slot::PITCH_RATE => r.pitch_rate,
        slot::YAW_RATE => r.yaw_rate,
        slot::ANCHOR_DISTANCE => r.anchor_distance,
        slot::CABLE_TENSION_TOP => r.cable_tension_top,
        slot::CABLE_TENSION_ANCHOR => r.cable_tension_anchor,
        slot::CAP_X => r.cap.x,
        slot::CAP_Y => r.cap.y,
        slot::CAP_DEPTH => r.cap.z,
        slot::POWER => r.power[0] + r.power[1],
        slot::POWER_1 => r.power[0],
        slot::POWER_2 => r.power[1],
        slot::ROTOR_SPEED_1 => r.rotor_speed[0],
        slot::ROTOR_SPEED_2 => r.rotor_speed[1],
        _ => return None,
    })
}

/// Calls `put` with the slot and value of every output of `o`.
fn each_output(o: &Outputs, mut put: impl FnMut(usize, f64)) {
    put(slot::DEPTH, o.depth);
    put(slot::X, o.x);
    put(slot::Y, o.y);
    put(slot::ROLL, o.roll);
    put(slot::PITCH, o.pitch);
    put(slot::YAW, o.yaw);
    put(slot::VELOCITY_X, o.velocity_x);
    put(slot::VELOCITY_Y, o.velocity_y);
    put(slot::DEPTH_RATE, o.depth_rate);
    put(slot::NET_BUOYANCY, o.net_buoyancy);
    put(slot::ROLL_RATE, o.roll_rate);
    put(slot::PITCH_RATE, o.pitch_rate);
    put(slot::YAW_RATE, o.yaw_rate);
    put(slot::FILL_FORE_ACTUAL, o.fill_fore_actual);
    put(slot::FILL_AFT_ACTUAL, o.fill_aft_actual);
    put(slot::CABLE_TENSION_TOP, o.cable_tension_top);
    put(slot::CABLE_TENSION_ANCHOR, o.cable_tension_anchor);
    put(slot::CABLE_ANGLE_TOP, o.cable_angle_top);
    put(slot::ANCHOR_DISTANCE, o.anchor_distance);
    put(slot::CONTROL_COMMAND, o.control_command);
    put(slot::CONTROL_INTEGRAL, o.control_integral);
    put(slot::WING_ANGLE_OF_ATTACK, o.wing.angle_of_attack);
    put(slot::WING_LIFT, o.wing.lift);
    put(slot::WING_DRAG, o.wing.drag);
    put(slot::POWER, o.rotors[0].power + o.rotors[1].power);
    for (k, r) in o.rotors.iter().enumerate() {
        put(slot::POWER_1 + k, r.power);
        put(slot::THRUST_1 + k, r.thrust);
        put(slot::ROTOR_TORQUE_1 + k, r.hydro_torque);
        put(slot::GENERATOR_TORQUE_ACTUAL_1 + k, r.generator_torque);
        put(slot::ROTOR_SPEED_1 + k, r.speed);
        put(slot::TIP_SPEED_RATIO_1 + k, r.tip_speed_ratio);
        put(slot::CP_1 + k, r.cp);
        put(slot::CT_1 + k, r.ct);
        put(slot::ROOT_FLAP_MOMENT_1 + k, r.root_flap);
        put(slot::ROOT_EDGE_MOMENT_1 + k, r.root_edge);
        put(slot::HUB_FLOW_SPEED_1 + k, o.hub_flow_speed[k]);
        put(slot::BLADE_PITCH_ACTUAL_1 + k, r.pitch);
    }
    put(slot::CAP_X, o.cap.x);
    put(slot::CAP_Y, o.cap.y);
    put(slot::CAP_DEPTH, o.cap.z);
    put(slot::CAP_VX, o.cap_velocity.x);
    put(slot::CAP_VY, o.cap_velocity.y);
    put(slot::CAP_VDOWN, o.cap_velocity.z);
    put(slot::WAVE_ELEVATION, o.wave_elevation);
    for (k, p) in o.cable_shape.iter().enumerate() {
        put(slot::CABLE_X_0 + k, p.x);
        put(slot::CABLE_Y_0 + k, p.y);
        put(slot::CABLE_DEPTH_0 + k, p.z);
    }
}

// Per-rotor rows come in pairs, rotor 1 then rotor 2, and a row with a count is consecutive
// variables.
const _: () = {
    assert!(slot::POWER_2 == slot::POWER_1 + 1);
    assert!(slot::THRUST_2 == slot::THRUST_1 + 1);
    assert!(slot::ROTOR_TORQUE_2 == slot::ROTOR_TORQUE_1 + 1);
    assert!(slot::GENERATOR_TORQUE_ACTUAL_2 == slot::GENERATOR_TORQUE_ACTUAL_1 + 1);
    assert!(slot::ROTOR_SPEED_2 == slot::ROTOR_SPEED_1 + 1);
    assert!(slot::TIP_SPEED_RATIO_2 == slot::TIP_SPEED_RATIO_1 + 1);
    assert!(slot::CP_2 == slot::CP_1 + 1);
    assert!(slot::CT_2 == slot::CT_1 + 1);
    assert!(slot::ROOT_FLAP_MOMENT_2 == slot::ROOT_FLAP_MOMENT_1 + 1);
    assert!(slot::ROOT_EDGE_MOMENT_2 == slot::ROOT_EDGE_MOMENT_1 + 1);
    assert!(slot::HUB_FLOW_SPEED_2 == slot::HUB_FLOW_SPEED_1 + 1);
    assert!(slot::BLADE_PITCH_ACTUAL_2 == slot::BLADE_PITCH_ACTUAL_1 + 1);
    assert!(slot::CABLE_X_10 == slot::CABLE_X_0 + CABLE_SHAPE_POINTS - 1);
    assert!(slot::CABLE_Y_10 == slot::CABLE_Y_0 + CABLE_SHAPE_POINTS - 1);
    assert!(slot::CABLE_DEPTH_10 == slot::CABLE_DEPTH_0 + CABLE_SHAPE_POINTS - 1);
    assert!(index_of(vr::CABLE_X_10 + 1).is_none());
    assert!(index_of(vr::CABLE_Y_10 + 1).is_none());
    assert!(index_of(vr::CABLE_DEPTH_10 + 1).is_none());
    assert!(slot::PROBE_U_20 == slot::PROBE_U_0 + PROBES - 1);
    assert!(slot::PROBE_V_0 == slot::PROBE_U_20 + 1 && slot::PROBE_W_0 == slot::PROBE_V_20 + 1);
    assert!(slot::PROBE_V_20 == slot::PROBE_V_0 + PROBES - 1);
    assert!(slot::PROBE_W_20 == slot::PROBE_W_0 + PROBES - 1);
    assert!(slot::PROBE_X_20 == slot::PROBE_X_0 + PROBES - 1);
    assert!(slot::PROBE_Y_20 == slot::PROBE_Y_0 + PROBES - 1);
    assert!(slot::PROBE_DEPTH_20 == slot::PROBE_DEPTH_0 + PROBES - 1);
    assert!(index_of(vr::PROBE_U_20 + 1).is_none());
};

include!(concat!(env!("OUT_DIR"), "/values.rs"));

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::Simulation;

    #[test]
    fn the_outputs_with_a_derivative_are_the_tables() {
        let r = OutputRates::default();
        for (i, v) in VARIABLES.iter().enumerate() {
            assert_eq!(output_rate(i, &r).is_some(), v.derivative, "{}", v.name);
        }
        assert!(VARIABLES.iter().filter(|v| v.derivative).count() >= 20);
    }

    #[test]
    fn a_non_finite_output_is_named() {
        let (sim, _) = Simulation::new(Parameters::default(), Inputs::default(), 0.0).unwrap();
        let mut o = sim.outputs();
        assert_eq!(Values::non_finite_output(&o), None);
        o.rotors[1].cp = f64::NAN;
        assert_eq!(Values::non_finite_output(&o), Some("cp_2"));
        o.cable_shape[3].z = f64::INFINITY;
        assert_eq!(Values::non_finite_output(&o), Some("cp_2"), "the first one");
        o.rotors[1].cp = 0.4;
        assert_eq!(Values::non_finite_output(&o), Some("cable_depth_3"));
    }
}
