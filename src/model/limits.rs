//! How far a step may go, and what ends it: the sub-step the rotors' held loads allow, and the
//! checks after a step that stop a non-finite, diverged or grounded solution before it reads
//! as a result.

use super::Simulation;
use crate::physics::body::frames;
use crate::physics::body::rigid_body;
use nalgebra::Vector3;

/// Flow speed × sub-step below which the rotors' spin stays stable under their held loads [m].
/// The hydrodynamic torque is held over a sub-step, so the spin is integrated explicitly
/// against it, and its rate of decay, ∂Q/∂ω over the inertia, grows with the flow speed.
/// CALIBRATED: with the default rotor and 50/50 fills, a sub-step of dt at a steady speed U
/// stayed stable over 200 s for U·dt up to 0.50 m and diverged, the spin flipping sign every
/// step, from 0.54 m (U = 5, 5.5, 6, 8, 10 m/s; dt 0.05–0.1 s); 0.35 m keeps a margin of 1.4.
/// At the default 1.6 m/s and TI 10 % it allows 0.19 s, so the default 0.1 s is untouched.
pub const HELD_LOAD_REACH: f64 = 0.35;
/// The shortest sub-step [s], `solver_step`'s declared minimum: the accepted ranges of flow
/// speed, shear and turbulence never ask for less (510 m/s at TI 1 gives 0.25 ms); only a corrupt state
/// could, and it would stall the step.
const MIN_SUBSTEP: f64 = 1e-5;

/// The most sub-steps one step takes: a day at the default `solver_step` of 0.1 s, 30 to 45 s
/// of wall time at the default resolution (docs/performance.md), during which the step cannot
/// be interrupted. A step that needs more, from a short `solver_step` or a fast flow, is
/// refused before it starts.
pub const MAX_SUBSTEPS: usize = 864_000;

/// Bounds past which the motion counts as diverged. Body speed: this many times the fastest
/// water it meets (at least 10 m/s); the unmoored body drifts with the current at its speed,
/// and no case of `tests/physical_limits.rs` moves it faster than that.
const DIVERGED_SPEEDS: f64 = 10.0;
/// Body rotation rate [rad/s]: a turn in 0.6 s, for a body whose free pitch period is 36 s.
const DIVERGED_BODY_RATE: f64 = 10.0;
/// Rotor tip-speed ratio: the rotor balance searches up to 40; a free-wheeling rotor (no
/// generator torque) settles near its zero-torque ratio, well below.
const DIVERGED_TIP_SPEED_RATIO: f64 = 40.0;

impl Simulation {
    /// The number of equal sub-steps of a step `h`: none longer than `solver_step`, nor, in
    /// fast flow, than keeps the rotors' spin stable under their held loads (see
    /// [`HELD_LOAD_REACH`]), the flow being its mean at the body's depth raised by three
    /// standard deviations of the turbulence's u-component; an error, before anything moved,
    /// for more than [`MAX_SUBSTEPS`].
    pub fn substeps(&self, h: f64) -> Result<usize, String> {
        let p = &self.p.parameters;
        let sigma_u = p.turbulence_intensity / 3f64.sqrt();
        let depth = rigid_body::depth(&self.x.body);
        let mean = self.flow.mean_speed(depth, self.x.time);
        let speed = mean * (1.0 + 3.0 * sigma_u) + self.flow.wave_speed_bound(depth);
        let limit = p.solver_step.min(HELD_LOAD_REACH / speed);
        if limit.is_nan() || limit < MIN_SUBSTEP {
            return Err(format!(
                "a sub-step of {limit:.3e} s (the flow the body meets is {mean:.3e} m/s) is below the {MIN_SUBSTEP} s of the shortest solver_step"
            ));
        }
        let n = (h / limit * (1.0 - 1e-12)).ceil().max(1.0);
        if n > MAX_SUBSTEPS as f64 {
            return Err(format!(
                "a step of {h} s needs {n:.3e} solver sub-steps of {limit:.3e} s (solver_step {} s, or less in fast flow), more than the {MAX_SUBSTEPS} one step takes (a day at the default 0.1 s, about half a minute of wall time): take steps of at most {:.6e} s, or a longer solver_step",
                p.solver_step,
                MAX_SUBSTEPS as f64 * limit
            ));
        }
        Ok(n as usize)
    }

    /// After a step of `h` in `n` sub-steps from the present time: an error if the state is no
    /// longer finite, the motion diverged or the turbine reached the seabed.
    pub(super) fn check_step(&self, h: f64, n: usize) -> Result<(), String> {
        let (t0, t1, dt) = (self.x.time, self.x.time + h, h / n as f64);
        let finite = self.x.body.iter().all(|v| v.is_finite())
            && self.rotors.iter().all(|r| r.speed().is_finite())
            && self
                .cable
                .nodes()
                .iter()
                .all(|p| p.iter().all(|v| v.is_finite()));
        if !finite {
            return Err(format!(
                "the state became non-finite between t = {t0} s and t = {t1} s (solver sub-step {dt:.4} s)"
            ));
        }
        self.check_bounded(t1, dt)?;
        let lowest = self.lowest_point();
        let seabed = self.p.parameters.seabed_depth;
        if lowest > seabed {
            return Err(format!(
                "the turbine reached the seabed between t = {t0} s and t = {t1} s (its lowest point at {lowest:.2} m, the seabed at {seabed} m): contact of the body with the seabed is not modelled"
            ));
        }
        Ok(())
    }

    /// Motion far beyond anything the flow, the buoyancy or the rotors can drive is a diverged
    /// solution, not physics: stopped here, with what diverged, before it reads as a position.
    fn check_bounded(&self, t: f64, dt: f64) -> Result<(), String> {
        let body = self.body();
        // The fastest water the body meets, or the largest flow_speed the interface takes.
        let flow =
            (self.flow.mean_speed(body.position.z, t) + self.flow.wave_speed_bound(0.0)).max(10.0);
        let rotor_limit = DIVERGED_TIP_SPEED_RATIO * flow / self.p.design.rotor.tip_radius;
        let limits = [
            (
                "body speed",
                body.velocity.norm(),
                DIVERGED_SPEEDS * flow,
                "m/s",
            ),
            (
                "body rotation rate",
                body.rate.norm(),
                DIVERGED_BODY_RATE,
                "rad/s",
            ),
            (
                "rotor 1 speed",
                self.rotors[0].speed().abs(),
                rotor_limit,
                "rad/s",
            ),
            (
                "rotor 2 speed",
                self.rotors[1].speed().abs(),
                rotor_limit,
                "rad/s",
            ),
        ];
        for (what, value, limit, unit) in limits {
            if value > limit {
                return Err(format!(
                    "the solution diverged by t = {t} s: the {what} reached {value:.3e} {unit}, beyond the {limit:.3e} {unit} no flow of at most {flow} m/s can drive; the solver sub-step was {dt:.4} s, try a shorter solver_step"
                ));
            }
        }
        Ok(())
    }

    /// Depth of the body's lowest point [m]: the hull strips' bottoms and the rotor discs' rims.
    pub fn lowest_point(&self) -> f64 {
        let s = self.body();
        let rot = frames::body_to_earth(&s.attitude);
        let hull = self
            .p
            .hull
            .strips
            .iter()
            .map(|st| s.position.z + (rot * st.centre).z + 0.5 * st.height)
            .fold(f64::MIN, f64::max);
        // A disc of radius R about the shaft a reaches R·√(1 − a_z²) below its hub.
        let a_z = (rot * Vector3::x()).z;
        let rim = self.p.design.rotor.tip_radius * (1.0 - a_z * a_z).max(0.0).sqrt();
        self.p
            .hubs
            .iter()
            .map(|h| s.position.z + (rot * h).z + rim)
            .fold(hull, f64::max)
    }
}
