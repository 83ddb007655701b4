//! The main body: its rigid-body dynamics and attitude, its mass with the ballast water, its
//! hull (buoyancy, drag, added mass) and the variable-buoyancy tank.

pub mod added_mass;
pub mod frames;
pub mod hull;
pub mod kinematics;
pub mod mass;
pub mod rigid_body;
pub mod tank;
pub mod wrench;
