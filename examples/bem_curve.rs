//! The FAU 20 m rotor's steady Cp(λ) and Ct(λ) from the FMU's own BEM at 1.6 m/s, as CSV, for
//! `python/tests/test_bem_independent.py` to check against an independent solution.
//!
//! Columns: tsr,cp,ct,thrust_n,torque_nm; λ = 2…16; 3 blades, 30 elements, pitch 0, ρ 1030.

use dual_rotor_oct::physics::constants::WATER_DENSITY;
use dual_rotor_oct::physics::rotor::bem::steady_rotor;
use dual_rotor_oct::physics::rotor::fau_20m::{blade, FAU_ROTOR, TIP_RADIUS};

fn main() {
    let blade = blade(30).expect("the shipped blade parses");
    let geometry = FAU_ROTOR;
    let speed = 1.6;
    println!("tsr,cp,ct,thrust_n,torque_nm");
    for tsr in 2..=16 {
        let omega = tsr as f64 * speed / TIP_RADIUS;
        let l = steady_rotor(&blade, &geometry, WATER_DENSITY, speed, omega, 0.0);
        println!("{tsr},{},{},{},{}", l.cp, l.ct, l.thrust, l.torque);
    }
}
