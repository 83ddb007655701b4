//! The current value of every variable, one slot per row of the variable table, and the
//! mapping between those slots and the physics' parameters, inputs and outputs.

use super::variables::{index_of, slot, vr, Start, VARIABLES};
use crate::model::{Inputs, Outputs, Parameters, CABLE_SHAPE_POINTS};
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

    pub fn parameters(&self) -> Parameters {
        Parameters {
            initial_depth: self.get(INITIAL_DEPTH),
            solver_step: self.get(SOLVER_STEP),
            wake_interval: self.get(WAKE_INTERVAL),
            cable_segments: self.get(CABLE_SEGMENTS) as usize,
            cable_length: self.get(CABLE_LENGTH),
            seabed_depth: self.get(SEABED_DEPTH),
            start_at_equilibrium: self.get(START_AT_EQUILIBRIUM) != 0.0,
            pump_rate: self.get(PUMP_RATE),
            blade_elements: self.get(BLADE_ELEMENTS) as usize,
            rotor_senses: [self.get(ROTOR_SENSE_1), self.get(ROTOR_SENSE_2)],
            current_shear: self.get(CURRENT_SHEAR),
            shear_reference_depth: self.get(SHEAR_REFERENCE_DEPTH),
            turbulence_intensity: self.get(TURBULENCE_INTENSITY),
            turbulence_seed: self.get(TURBULENCE_SEED) as u64,
            depth_control: self.get(DEPTH_CONTROL) != 0.0,
            kp: self.get(KP),
            ki: self.get(KI),
            internal_cable: self.get(INTERNAL_CABLE) != 0.0,
            initial_x: self.get(INITIAL_X),
            external_generator: self.get(GENERATOR_CONTROL) == GENERATOR_CONTROL_EXTERNAL,
        }
    }

    pub fn inputs(&self) -> Inputs {
        Inputs {
            flow_speed: self.get(FLOW_SPEED),
            fill_fore: self.get(FILL_FORE),
            fill_aft: self.get(FILL_AFT),
            depth_ref: self.get(DEPTH_REF),
            cable_force: Vector3::new(
                self.get(CABLE_FORCE_X),
                self.get(CABLE_FORCE_Y),
                self.get(CABLE_FORCE_DOWN),
            ),
            generator_torque: [self.get(GENERATOR_TORQUE_1), self.get(GENERATOR_TORQUE_2)],
        }
    }

    pub fn store_outputs(&mut self, o: &Outputs) {
        each_output(o, |slot, x| self.set(slot, x));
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

/// Calls `put` with the slot and value of every output of `o`.
fn each_output(o: &Outputs, mut put: impl FnMut(usize, f64)) {
    put(DEPTH, o.depth);
    put(X, o.x);
    put(Y, o.y);
    put(ROLL, o.roll);
    put(PITCH, o.pitch);
    put(YAW, o.yaw);
    put(VELOCITY_X, o.velocity_x);
    put(VELOCITY_Y, o.velocity_y);
    put(DEPTH_RATE, o.depth_rate);
    put(NET_BUOYANCY, o.net_buoyancy);
    put(ROLL_RATE, o.roll_rate);
    put(PITCH_RATE, o.pitch_rate);
    put(YAW_RATE, o.yaw_rate);
    put(FILL_FORE_ACTUAL, o.fill_fore_actual);
    put(FILL_AFT_ACTUAL, o.fill_aft_actual);
    put(CABLE_TENSION_TOP, o.cable_tension_top);
    put(CABLE_TENSION_ANCHOR, o.cable_tension_anchor);
    put(CABLE_ANGLE_TOP, o.cable_angle_top);
    put(ANCHOR_DISTANCE, o.anchor_distance);
    put(CONTROL_COMMAND, o.control_command);
    put(CONTROL_INTEGRAL, o.control_integral);
    put(WING_ANGLE_OF_ATTACK, o.wing.angle_of_attack);
    put(WING_LIFT, o.wing.lift);
    put(WING_DRAG, o.wing.drag);
    put(POWER, o.rotors[0].power + o.rotors[1].power);
    for (k, r) in o.rotors.iter().enumerate() {
        put(POWER_1 + k, r.power);
        put(THRUST_1 + k, r.thrust);
        put(ROTOR_TORQUE_1 + k, r.aero_torque);
        put(GENERATOR_TORQUE_ACTUAL_1 + k, r.generator_torque);
        put(ROTOR_SPEED_1 + k, r.speed);
        put(TIP_SPEED_RATIO_1 + k, r.tip_speed_ratio);
        put(CP_1 + k, r.cp);
        put(CT_1 + k, r.ct);
        put(ROOT_FLAP_MOMENT_1 + k, r.root_flap);
        put(ROOT_EDGE_MOMENT_1 + k, r.root_edge);
        put(HUB_FLOW_SPEED_1 + k, o.hub_flow_speed[k]);
    }
    put(CAP_X, o.cap.x);
    put(CAP_Y, o.cap.y);
    put(CAP_DEPTH, o.cap.z);
    put(CAP_VX, o.cap_velocity.x);
    put(CAP_VY, o.cap_velocity.y);
    put(CAP_VDOWN, o.cap_velocity.z);
    for (k, p) in o.cable_shape.iter().enumerate() {
        put(CABLE_X + k, p.x);
        put(CABLE_Y + k, p.y);
        put(CABLE_DEPTH + k, p.z);
    }
}

const FLOW_SPEED: usize = slot(vr::FLOW_SPEED);
const FILL_FORE: usize = slot(vr::FILL_FORE);
const FILL_AFT: usize = slot(vr::FILL_AFT);
const INITIAL_DEPTH: usize = slot(vr::INITIAL_DEPTH);
const SOLVER_STEP: usize = slot(vr::SOLVER_STEP);
const WAKE_INTERVAL: usize = slot(vr::WAKE_INTERVAL);
const CABLE_SEGMENTS: usize = slot(vr::CABLE_SEGMENTS);
const CABLE_LENGTH: usize = slot(vr::CABLE_LENGTH);
const SEABED_DEPTH: usize = slot(vr::SEABED_DEPTH);
const START_AT_EQUILIBRIUM: usize = slot(vr::START_AT_EQUILIBRIUM);
const PUMP_RATE: usize = slot(vr::PUMP_RATE);
const CURRENT_SHEAR: usize = slot(vr::CURRENT_SHEAR);
const SHEAR_REFERENCE_DEPTH: usize = slot(vr::SHEAR_REFERENCE_DEPTH);
const DEPTH_REF: usize = slot(vr::DEPTH_REF);
const DEPTH_CONTROL: usize = slot(vr::DEPTH_CONTROL);
const KP: usize = slot(vr::KP);
const KI: usize = slot(vr::KI);
const CONTROL_COMMAND: usize = slot(vr::CONTROL_COMMAND);
const CONTROL_INTEGRAL: usize = slot(vr::CONTROL_INTEGRAL);
const TURBULENCE_INTENSITY: usize = slot(vr::TURBULENCE_INTENSITY);
const TURBULENCE_SEED: usize = slot(vr::TURBULENCE_SEED);
const BLADE_ELEMENTS: usize = slot(vr::BLADE_ELEMENTS);
const ROTOR_SENSE_1: usize = slot(vr::ROTOR_SENSE_1);
const ROTOR_SENSE_2: usize = slot(vr::ROTOR_SENSE_2);
const DEPTH: usize = slot(vr::DEPTH);
const X: usize = slot(vr::X);
const Y: usize = slot(vr::Y);
const ROLL: usize = slot(vr::ROLL);
const PITCH: usize = slot(vr::PITCH);
const YAW: usize = slot(vr::YAW);
const VELOCITY_X: usize = slot(vr::VELOCITY_X);
const VELOCITY_Y: usize = slot(vr::VELOCITY_Y);
const DEPTH_RATE: usize = slot(vr::DEPTH_RATE);
const NET_BUOYANCY: usize = slot(vr::NET_BUOYANCY);
const ROLL_RATE: usize = slot(vr::ROLL_RATE);
const PITCH_RATE: usize = slot(vr::PITCH_RATE);
const YAW_RATE: usize = slot(vr::YAW_RATE);
const FILL_FORE_ACTUAL: usize = slot(vr::FILL_FORE_ACTUAL);
const FILL_AFT_ACTUAL: usize = slot(vr::FILL_AFT_ACTUAL);
const CABLE_TENSION_TOP: usize = slot(vr::CABLE_TENSION_TOP);
const CABLE_TENSION_ANCHOR: usize = slot(vr::CABLE_TENSION_ANCHOR);
const CABLE_ANGLE_TOP: usize = slot(vr::CABLE_ANGLE_TOP);
const ANCHOR_DISTANCE: usize = slot(vr::ANCHOR_DISTANCE);
const WING_ANGLE_OF_ATTACK: usize = slot(vr::WING_ANGLE_OF_ATTACK);
const WING_LIFT: usize = slot(vr::WING_LIFT);
const WING_DRAG: usize = slot(vr::WING_DRAG);
const POWER: usize = slot(vr::POWER);
// Per-rotor rows come in pairs, rotor 1 then rotor 2 (checked below).
const POWER_1: usize = slot(vr::POWER_1);
const THRUST_1: usize = slot(vr::THRUST_1);
const ROTOR_TORQUE_1: usize = slot(vr::ROTOR_TORQUE_1);
const GENERATOR_TORQUE_ACTUAL_1: usize = slot(vr::GENERATOR_TORQUE_ACTUAL_1);
const GENERATOR_TORQUE_1: usize = slot(vr::GENERATOR_TORQUE_1);
const GENERATOR_TORQUE_2: usize = slot(vr::GENERATOR_TORQUE_2);
const CABLE_FORCE_X: usize = slot(vr::CABLE_FORCE_X);
const CABLE_FORCE_Y: usize = slot(vr::CABLE_FORCE_Y);
const CABLE_FORCE_DOWN: usize = slot(vr::CABLE_FORCE_DOWN);
const INTERNAL_CABLE: usize = slot(vr::INTERNAL_CABLE);
const INITIAL_X: usize = slot(vr::INITIAL_X);
const GENERATOR_CONTROL: usize = slot(vr::GENERATOR_CONTROL);
/// `generator_control`'s value for external torque (variables.toml).
const GENERATOR_CONTROL_EXTERNAL: f64 = 2.0;
const CAP_X: usize = slot(vr::CAP_X);
const CAP_Y: usize = slot(vr::CAP_Y);
const CAP_DEPTH: usize = slot(vr::CAP_DEPTH);
const CAP_VX: usize = slot(vr::CAP_VX);
const CAP_VY: usize = slot(vr::CAP_VY);
const CAP_VDOWN: usize = slot(vr::CAP_VDOWN);
const ROTOR_SPEED_1: usize = slot(vr::ROTOR_SPEED_1);
const TIP_SPEED_RATIO_1: usize = slot(vr::TIP_SPEED_RATIO_1);
const CP_1: usize = slot(vr::CP_1);
const CT_1: usize = slot(vr::CT_1);
const ROOT_FLAP_MOMENT_1: usize = slot(vr::ROOT_FLAP_MOMENT_1);
const ROOT_EDGE_MOMENT_1: usize = slot(vr::ROOT_EDGE_MOMENT_1);
const HUB_FLOW_SPEED_1: usize = slot(vr::HUB_FLOW_SPEED_1);
const _: () = {
    assert!(slot(vr::POWER_2) == POWER_1 + 1);
    assert!(slot(vr::THRUST_2) == THRUST_1 + 1);
    assert!(slot(vr::ROTOR_TORQUE_2) == ROTOR_TORQUE_1 + 1);
    assert!(slot(vr::GENERATOR_TORQUE_ACTUAL_2) == GENERATOR_TORQUE_ACTUAL_1 + 1);
    assert!(slot(vr::ROTOR_SPEED_2) == ROTOR_SPEED_1 + 1);
    assert!(slot(vr::TIP_SPEED_RATIO_2) == TIP_SPEED_RATIO_1 + 1);
    assert!(slot(vr::CP_2) == CP_1 + 1);
    assert!(slot(vr::CT_2) == CT_1 + 1);
    assert!(slot(vr::ROOT_FLAP_MOMENT_2) == ROOT_FLAP_MOMENT_1 + 1);
    assert!(slot(vr::ROOT_EDGE_MOMENT_2) == ROOT_EDGE_MOMENT_1 + 1);
    assert!(slot(vr::HUB_FLOW_SPEED_2) == HUB_FLOW_SPEED_1 + 1);
};
// The generated table lists each row with a count as consecutive variables.
const CABLE_X: usize = slot(vr::CABLE_X_0);
const CABLE_Y: usize = slot(vr::CABLE_Y_0);
const CABLE_DEPTH: usize = slot(vr::CABLE_DEPTH_0);
const _: () = {
    let last = vr::CABLE_X_0 + CABLE_SHAPE_POINTS as u32 - 1;
    assert!(slot(last) == CABLE_X + CABLE_SHAPE_POINTS - 1);
    assert!(index_of(last + 1).is_none());
};

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::Simulation;

    #[test]
    fn a_non_finite_output_is_named() {
        let v = Values::start();
        let (sim, _) = Simulation::new(v.parameters(), v.inputs(), 0.0).unwrap();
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
