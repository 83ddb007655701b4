//! Lumped-mass mooring cable in the formulation of MoorDyn (Hall & Goupee, Ocean Engineering
//! 104, 2015): N segments, N + 1 nodes; node 0 is the anchor, node N the attachment point on
//! the body, nodes 1…N−1 carry three translational DOF each.
//!
//! Per segment: axial stiffness EA in tension only and internal damping BA·ε̇. Per node (half of
//! each adjacent segment): structural mass with normal and tangential added mass, wet weight,
//! quadratic drag of the water relative to the node — normal on d·l, tangential on π·d·l — and
//! seabed contact (spring and damper per unit length over d·l) below the anchor depth. The
//! current reaches every node through [`Flow::velocity`].
//!
//! Integration: the axial waves of this line (20 segments: 2√(k/m) ≈ 190 rad/s) are far faster
//! than the body. Within each body step the cable takes linearly implicit Euler sub-steps of
//! at most [`IMPLICIT_SUBSTEP`], its top node moved along the body's attachment point: the
//! segments' axial stiffness and damping, the sag's geometric stiffness and the seabed's
//! spring and damper act at the sub-step's end (one symmetric block-tridiagonal solve, linear
//! in N), drag and weight at its start. No wave limits the sub-step, so the cost per body step
//! is linear in the segments; against the explicit symplectic scheme at its stability limit
//! (sub-steps of 5 ms at N = 20), 300 s in TI 10 % with a ballast step move the depth by 1 mm,
//! the top tension by 0.7 kN (0.09 %) and the power by 0.55 kW (0.12 %). The static
//! relaxation keeps the explicit scheme.
//!
//! Properties (docs/sources.md §6: the FAU model mask; seed Table 1): length 607 m, diameter
//! 0.16 m, 46 kg/m, EA 3.91e8 N, normal Cd 1.5. Other coefficients:
//! - normal added-mass coefficient 1.0: potential flow about a circular cylinder;
//! - tangential added mass 0: a smooth cylinder entrains no water along its axis (MoorDyn's
//!   usual Cat = 0 for wire and cable);
//! - tangential drag coefficient 0.05 on π·d·l: MoorDyn's documented typical value for a
//!   smooth line (the FAU model's tangential drag comes from empirical loading functions
//!   instead, docs/sources.md §6);
//! - internal damping: 50 % of critical for a single segment, BA = 0.5·l·√(EA·μ) (MoorDyn's
//!   form BA = ζ(L/N)√(EA·w)). Calibrated (docs/sources.md §9): the FAU mask's "1000" has no
//!   stated unit, and a segment ratio of 0.5 damps the axial ringing that a real polyester
//!   line also dissipates while leaving the slow modes that move the body (periods > 10 s)
//!   practically undamped;
//! - seabed: kBot 3e6 Pa/m and cBot 3e5 Pa·s/m over d·l (MoorDyn defaults, docs/sources.md §6).

use super::catenary::{self, CatenaryLine};
use crate::physics::constants::GRAVITY;
use crate::physics::flow::Flow;
use nalgebra::{Matrix3, Vector3};
use serde::{Deserialize, Serialize};
use std::f64::consts::PI;

#[derive(Clone, Debug, PartialEq)]
pub struct CableProperties {
    /// Unstretched length [m].
    pub length: f64,
    pub diameter: f64,
    /// Structural mass per unit length [kg/m].
    pub mass_per_length: f64,
    pub axial_stiffness: f64,
    pub cd_normal: f64,
    pub cd_tangential: f64,
    pub ca_normal: f64,
    pub ca_tangential: f64,
    /// Internal damping as a fraction of a single segment's critical damping.
    pub segment_damping_ratio: f64,
    pub seabed_stiffness: f64,
    pub seabed_damping: f64,
    /// Of the water around it [kg/m³].
    pub water_density: f64,
}

impl CableProperties {
    pub fn area(&self) -> f64 {
        PI * self.diameter * self.diameter / 4.0
    }

    /// Weight in water per unit length [N/m].
    pub fn wet_weight(&self) -> f64 {
        (self.mass_per_length - self.water_density * self.area()) * GRAVITY
    }
}

/// The cable: its constants, its state and its scratch.
#[derive(Clone, Debug, PartialEq)]
pub struct Cable {
    p: CableParams,
    x: CableState,
    m: CableScratch,
}

/// What the cable is made of and how it is cut, formed once.
#[derive(Clone, Debug, PartialEq)]
pub struct CableParams {
    props: CableProperties,
    /// Unstretched segment length [m].
    l0: f64,
    /// Internal damping coefficient BA [N s].
    ba: f64,
    /// Wet weight per unit length [N/m], formed once for the per-node loads.
    weight: f64,
    /// Node mass, and with normal and tangential added mass [kg].
    mass: f64,
    mass_normal: f64,
    mass_tangential: f64,
    seabed_depth: f64,
    /// Longest stable sub-step of the explicit scheme [s], which the static relaxation uses.
    max_substep: f64,
    segments: usize,
}

/// The nodes' positions and velocities, earth frame; node 0 anchor, node N top.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct CableState {
    pub pos: Vec<Vector3<f64>>,
    pub vel: Vec<Vector3<f64>>,
}

impl CableState {
    /// An error unless the state is of a cable of `n` segments.
    pub fn check_segments(&self, n: usize) -> Result<(), String> {
        if self.pos.len() != n + 1 || self.vel.len() != n + 1 {
            return Err(format!(
                "a cable state of {} positions and {} velocities, the cable has {} nodes",
                self.pos.len(),
                self.vel.len(),
                n + 1
            ));
        }
        Ok(())
    }
}

/// Buffers refilled by every evaluation, kept so that none allocates.
#[derive(Clone, Debug, PartialEq)]
struct CableScratch {
    /// Per-node forces.
    force: Vec<Vector3<f64>>,
    /// Node tangents of the last force evaluation, for the mass split of the update.
    tangent: Vec<Vector3<f64>>,
    /// Segment tensions of the last force evaluation [N].
    tension: Vec<f64>,
    /// The undisturbed water velocity at each node, sampled once per `advance`: the nodes move
    /// millimetres within a body step and the flow field changes over a quarter second, so the
    /// sub-steps share one sample.
    water: Vec<Vector3<f64>>,
    /// Of the implicit sub-step: per segment its direction and its coupling block
    /// dt·C + dt²·K; per free node the inverse of its eliminated diagonal block and its
    /// eliminated right-hand side.
    segment_direction: Vec<Vector3<f64>>,
    segment_block: Vec<Matrix3<f64>>,
    eliminated_inverse: Vec<Matrix3<f64>>,
    eliminated_rhs: Vec<Vector3<f64>>,
    /// Axial stiffness in compression [N]: zero, except while Newton searches for the static
    /// shape (see [`Cable::solve_static`]).
    compression_stiffness: f64,
}

impl CableParams {
    pub fn properties(&self) -> &CableProperties {
        &self.props
    }

    /// The constants of a cable of `props` in `segments` segments, anchored on a seabed at
    /// `seabed_depth`.
    pub fn new(props: CableProperties, segments: usize, seabed_depth: f64) -> Self {
        let l0 = props.length / segments as f64;
        let mu = props.mass_per_length;
        let ea = props.axial_stiffness;
        let ba = props.segment_damping_ratio * l0 * (ea * mu).sqrt();
        let mass = mu * l0;
        let displaced = props.water_density * props.area() * l0;
        let mass_tangential = mass + props.ca_tangential * displaced;
        // The static relaxation's explicit step. Highest axial mode of a spring chain,
        // ω = 2√(k/m), and its damping ratio: symplectic Euler stays stable for
        // ω·dt < 2(√(1+ζ²) − ζ); 0.8 of that leaves room for the slower transverse, drag and
        // seabed terms (the seabed spring's √(k/m) is 85 rad/s at N = 20, the drag's rate
        // about 6 1/s, against ω = 190 rad/s).
        let omega = 2.0 * (ea / l0 / mass_tangential).sqrt();
        let zeta = (ba / l0) * 2.0 / (2.0 * (ea / l0 * mass_tangential).sqrt());
        let max_substep = 0.8 * 2.0 * ((1.0 + zeta * zeta).sqrt() - zeta) / omega;
        CableParams {
            l0,
            ba,
            weight: props.wet_weight(),
            mass,
            mass_normal: mass + props.ca_normal * displaced,
            mass_tangential,
            seabed_depth,
            max_substep,
            segments,
            props,
        }
    }
}

impl Cable {
    /// A cable of `segments` segments whose nodes start at `nodes` (N + 1 points, anchor first),
    /// at rest.
    #[cfg(any(test, feature = "testing"))]
    pub fn new(props: CableProperties, nodes: &[Vector3<f64>], seabed_depth: f64) -> Self {
        let n = nodes.len() - 1;
        let state = CableState {
            pos: nodes.to_vec(),
            vel: vec![Vector3::zeros(); n + 1],
        };
        Self::with_state(CableParams::new(props, n, seabed_depth), state)
            .expect("a state of the cable's own node count")
    }

    /// The cable of `p` in `state`; an error if the state's node count is not the cable's.
    pub fn with_state(p: CableParams, state: CableState) -> Result<Self, String> {
        let n = p.segments;
        state.check_segments(n)?;
        Ok(Cable {
            p,
            x: state,
            m: CableScratch {
                force: vec![Vector3::zeros(); n + 1],
                tangent: vec![Vector3::zeros(); n + 1],
                water: vec![Vector3::zeros(); n + 1],
                tension: vec![0.0; n],
                segment_direction: vec![Vector3::zeros(); n],
                segment_block: vec![Matrix3::zeros(); n],
                eliminated_inverse: vec![Matrix3::zeros(); n + 1],
                eliminated_rhs: vec![Vector3::zeros(); n + 1],
                compression_stiffness: 0.0,
            },
        })
    }

    pub fn params(&self) -> &CableParams {
        &self.p
    }

    pub fn state(&self) -> &CableState {
        &self.x
    }

    pub fn segments(&self) -> usize {
        self.x.pos.len() - 1
    }

    pub fn properties(&self) -> &CableProperties {
        &self.p.props
    }

    pub fn nodes(&self) -> &[Vector3<f64>] {
        &self.x.pos
    }

    /// Tension [N] of each segment at the last force evaluation, anchor first.
    #[cfg(feature = "testing")]
    pub fn tensions(&self) -> &[f64] {
        &self.m.tension
    }

    /// The point at `fraction` of the unstretched length from the anchor, interpolated
    /// linearly between nodes.
    pub fn point_at(&self, fraction: f64) -> Vector3<f64> {
        let n = self.segments();
        let s = fraction.clamp(0.0, 1.0) * n as f64;
        let j = (s.floor() as usize).min(n - 1);
        self.x.pos[j] + (self.x.pos[j + 1] - self.x.pos[j]) * (s - j as f64)
    }

    /// Tension of the segment at the anchor [N].
    pub fn anchor_tension(&self) -> f64 {
        self.segment_tension(
            &self.x.pos[0],
            &self.x.pos[1],
            &self.x.vel[0],
            &self.x.vel[1],
        )
        .0
    }

    /// Elevation above the horizontal of the top segment, rising towards the top [rad].
    pub fn top_angle(&self) -> f64 {
        let n = self.segments();
        let d = self.x.pos[n] - self.x.pos[n - 1];
        (-d.z).atan2(d.xy().norm())
    }

    /// Sets the free nodes' positions (the anchor and top stay) and brings them to rest.
    pub fn set_shape(&mut self, nodes: &[Vector3<f64>]) {
        self.x.pos.copy_from_slice(nodes);
        self.x.vel.iter_mut().for_each(|v| *v = Vector3::zeros());
    }

    /// Axial force of the segment from `a` to `b`: positive in tension, along a→b.
    #[inline]
    fn segment_tension(
        &self,
        a: &Vector3<f64>,
        b: &Vector3<f64>,
        va: &Vector3<f64>,
        vb: &Vector3<f64>,
    ) -> (f64, Vector3<f64>) {
        let d = b - a;
        let len = d.norm();
        let q = d / len;
        let strain = len / self.p.l0 - 1.0;
        let strain_rate = q.dot(&(vb - va)) / self.p.l0;
        let elastic = if strain > 0.0 {
            self.p.props.axial_stiffness * strain
        } else {
            self.m.compression_stiffness * strain
        };
        (elastic + self.p.ba * strain_rate, q)
    }

    /// Force the cable exerts on the body at the attachment point (earth frame) when the top is
    /// at `top` moving at `top_vel`, `ahead` seconds after the free nodes were last advanced:
    /// the top segment's tension plus the weight and drag of the top node's half segment, whose
    /// small inertia is the body's. The node below the top is carried along its velocity over
    /// `ahead`; held still instead, it would make the body's coupling to the cable first order
    /// in the body step (`tests/step_accuracy.rs`).
    pub fn top_force(
        &self,
        top: &Vector3<f64>,
        top_vel: &Vector3<f64>,
        ahead: f64,
        flow: &Flow,
        t: f64,
    ) -> Vector3<f64> {
        let n = self.segments();
        let vbelow = &self.x.vel[n - 1];
        let below = self.x.pos[n - 1] + vbelow * ahead;
        let (tension, q) = self.segment_tension(&below, top, vbelow, top_vel);
        // The top node's tangent is the top segment's direction.
        -q * tension + self.node_loads(top, top_vel, &q, 0.5, &flow.velocity(top, t))
    }

    /// The acceleration of free node `i` under the forces of the present state, the flow
    /// sampled at `t`: M⁻¹·F with the node's mass split along its tangent and the seabed's
    /// damper included, the forces the implicit sub-step integrates. The node above the last
    /// free one is the top, at `top` moving at `top_vel` when given.
    fn node_acceleration(
        &self,
        i: usize,
        top: Option<(&Vector3<f64>, &Vector3<f64>)>,
        flow: &Flow,
        t: f64,
    ) -> Vector3<f64> {
        let (pos, vel) = (&self.x.pos, &self.x.vel);
        let (above, v_above) = match top {
            Some((p, v)) if i + 1 == self.segments() => (*p, *v),
            _ => (pos[i + 1], vel[i + 1]),
        };
        let (lower, q_lower) = self.segment_tension(&pos[i - 1], &pos[i], &vel[i - 1], &vel[i]);
        let (upper, q_upper) = self.segment_tension(&pos[i], &above, &vel[i], &v_above);
        let tangent = (above - pos[i - 1]).normalize();
        let water = flow.velocity(&pos[i], t);
        let mut f = q_upper * upper - q_lower * lower
            + self.node_loads(&pos[i], &vel[i], &tangent, 1.0, &water);
        if pos[i].z > self.p.seabed_depth {
            f.z -= self.p.props.seabed_damping * self.p.props.diameter * self.p.l0 * vel[i].z;
        }
        let along = tangent * f.dot(&tangent);
        (f - along) / self.p.mass_normal + along / self.p.mass_tangential
    }

    /// The time derivative of [`Cable::top_force`] (`ahead` 0) with the top at `top`, moving
    /// at `top_vel` and accelerating at `top_acc` (earth frame): the force with the node below
    /// carried along its velocity and its acceleration ([`Cable::node_acceleration`]), the
    /// top along its own and the flow along time, differenced centrally over ±[`RATE_SPAN`].
    /// The force is smooth in all of them, so the difference is the chain rule's derivative
    /// to within ε²; its rounding, |F|·1e-16/ε, is below 1e-7 N/s.
    pub fn top_force_rate(
        &self,
        top: &Vector3<f64>,
        top_vel: &Vector3<f64>,
        top_acc: &Vector3<f64>,
        flow: &Flow,
        t: f64,
    ) -> Vector3<f64> {
        let n = self.segments();
        let a = self.node_acceleration(n - 1, Some((top, top_vel)), flow, t);
        let (pb, vb) = (self.x.pos[n - 1], self.x.vel[n - 1]);
        let at = |e: f64| {
            let (p, v) = (top + top_vel * e, top_vel + top_acc * e);
            let (tension, q) = self.segment_tension(&(pb + vb * e), &p, &(vb + a * e), &v);
            -q * tension + self.node_loads(&p, &v, &q, 0.5, &flow.velocity(&p, t + e))
        };
        (at(RATE_SPAN) - at(-RATE_SPAN)) / (2.0 * RATE_SPAN)
    }

    /// The time derivative of [`Cable::anchor_tension`]: the anchor segment's tension with its
    /// upper node carried along its velocity and acceleration, differenced as in
    /// [`Cable::top_force_rate`].
    pub fn anchor_tension_rate(&self, flow: &Flow, t: f64) -> f64 {
        let a = self.node_acceleration(1, None, flow, t);
        let (p, v) = (self.x.pos[1], self.x.vel[1]);
        let at = |e: f64| {
            let (tension, _) =
                self.segment_tension(&self.x.pos[0], &(p + v * e), &self.x.vel[0], &(v + a * e));
            tension
        };
        (at(RATE_SPAN) - at(-RATE_SPAN)) / (2.0 * RATE_SPAN)
    }

    /// Wet weight, drag and seabed spring of a node representing `share` of a segment.
    #[inline]
    fn node_loads(
        &self,
        p: &Vector3<f64>,
        v: &Vector3<f64>,
        tangent: &Vector3<f64>,
        share: f64,
        water: &Vector3<f64>,
    ) -> Vector3<f64> {
        let l = self.p.l0 * share;
        let d = self.p.props.diameter;
        let mut f = Vector3::new(0.0, 0.0, self.p.weight * l);
        let u = water - v;
        let along = u.dot(tangent);
        let ut = tangent * along;
        let un = u - ut;
        let half_rho = 0.5 * self.p.props.water_density;
        f += un * (half_rho * self.p.props.cd_normal * d * l * un.norm());
        f += ut * (half_rho * self.p.props.cd_tangential * PI * d * l * along.abs());
        f.z -=
            self.p.props.seabed_stiffness * d * l * smooth_penetration(p.z - self.p.seabed_depth);
        f
    }

    /// Samples the flow at every free node.
    fn sample_water(&mut self, flow: &Flow, t: f64) {
        for i in 1..self.segments() {
            self.m.water[i] = flow.velocity(&self.x.pos[i], t);
        }
    }

    /// Sums the forces on every free node into the scratch buffer and records the tensions,
    /// with the flow sampled now.
    fn evaluate(&mut self, flow: &Flow, t: f64) {
        self.sample_water(flow, t);
        self.evaluate_held();
    }

    /// As `evaluate`, with the flow of the last sample.
    fn evaluate_held(&mut self) {
        let n = self.segments();
        for f in self.m.force.iter_mut() {
            *f = Vector3::zeros();
        }
        for j in 0..n {
            let (tension, q) = self.segment_tension(
                &self.x.pos[j],
                &self.x.pos[j + 1],
                &self.x.vel[j],
                &self.x.vel[j + 1],
            );
            self.m.tension[j] = tension;
            self.m.force[j] += q * tension;
            self.m.force[j + 1] -= q * tension;
        }
        for i in 1..n {
            let tangent = (self.x.pos[i + 1] - self.x.pos[i - 1]).normalize();
            self.m.tangent[i] = tangent;
            let loads = self.node_loads(
                &self.x.pos[i],
                &self.x.vel[i],
                &tangent,
                1.0,
                &self.m.water[i],
            );
            self.m.force[i] += loads;
        }
    }

    /// Puts the nodes at `pos` moving at `vel` (anchor first, top last): a linearization's
    /// perturbed state.
    pub fn set_motion(&mut self, pos: &[Vector3<f64>], vel: &[Vector3<f64>]) {
        self.x.pos.copy_from_slice(pos);
        self.x.vel.copy_from_slice(vel);
    }

    /// The free nodes' accelerations at the present state with the flow sampled now, into
    /// `out` by node (anchor and top left alone): the continuous equations that the sub-steps
    /// integrate, each node's force through its mass with the normal and tangential added
    /// mass, the seabed's damper on a node below the seabed.
    pub fn accelerations(&mut self, flow: &Flow, t: f64, out: &mut [Vector3<f64>]) {
        self.evaluate(flow, t);
        let seabed_rate = self.p.props.seabed_damping * self.p.props.diameter * self.p.l0;
        for (i, a) in out.iter_mut().enumerate().take(self.segments()).skip(1) {
            let tangent = self.m.tangent[i];
            let mut f = self.m.force[i];
            if self.x.pos[i].z > self.p.seabed_depth {
                f.z -= seabed_rate * self.x.vel[i].z;
            }
            let ft = tangent * f.dot(&tangent);
            *a = (f - ft) / self.p.mass_normal + ft / self.p.mass_tangential;
        }
    }

    /// Advances the free nodes over `h` while the top node moves in a straight line from
    /// `top_start` to `top_end`, in linearly implicit Euler sub-steps no longer than
    /// [`IMPLICIT_SUBSTEP`]: the axial stiffness and damping, the sag's geometric stiffness and
    /// the seabed act at the sub-step's end, so no wave of the line limits it, and the cost is
    /// linear in the segments.
    pub fn advance(
        &mut self,
        h: f64,
        top_start: &Vector3<f64>,
        top_end: &Vector3<f64>,
        flow: &Flow,
        t: f64,
    ) {
        let n = self.segments();
        let substeps = (h / IMPLICIT_SUBSTEP * (1.0 - 1e-12)).ceil().max(1.0) as usize;
        let dt = h / substeps as f64;
        let top_vel = (top_end - top_start) / h;
        self.sample_water(flow, t);
        for k in 0..substeps {
            self.x.pos[n] = top_start + top_vel * (k as f64 * dt);
            self.x.vel[n] = top_vel;
            self.implicit_substep(dt);
        }
        self.x.pos[n] = *top_end;
        self.x.vel[n] = top_vel;
    }

    /// One sub-step of the free nodes, the top node moving at its velocity: with the forces F
    /// at the present state, their Jacobians J_x (each taut segment's k·q qᵀ plus the sag's
    /// T/l·(I − q qᵀ), the seabed spring) and J_v (the segments' BA/l0·q qᵀ, the seabed
    /// damper), the new velocities solve (M − dt·J_v − dt²·J_x)·v′ = M·v + dt·(F − J_v·v), a
    /// symmetric block-tridiagonal system solved by block elimination; then x′ = x + dt·v′.
    /// Drag and weight stay explicit.
    fn implicit_substep(&mut self, dt: f64) {
        let n = self.segments();
        self.evaluate_held();
        let ea = self.p.props.axial_stiffness;
        for j in 0..n {
            let d = self.x.pos[j + 1] - self.x.pos[j];
            let len = d.norm();
            let q = d / len;
            let strain = len / self.p.l0 - 1.0;
            let (axial, elastic) = if strain > 0.0 {
                (ea / self.p.l0, ea * strain)
            } else {
                (
                    self.m.compression_stiffness / self.p.l0,
                    self.m.compression_stiffness * strain,
                )
            };
            let geometric = elastic.max(0.0) / len;
            self.m.segment_direction[j] = q;
            self.m.segment_block[j] = Matrix3::identity() * (dt * dt * geometric)
                + q * q.transpose() * (dt * self.p.ba / self.p.l0 + dt * dt * (axial - geometric));
        }
        let seabed_rate = self.p.props.seabed_damping * self.p.props.diameter * self.p.l0;
        let seabed_stiffness = self.p.props.seabed_stiffness * self.p.props.diameter * self.p.l0;
        let damping = |s: &Self, j: usize, a: &Vector3<f64>, b: &Vector3<f64>| -> Vector3<f64> {
            // dt·C_j·(a − b) of segment j.
            let q = s.m.segment_direction[j];
            q * (dt * s.p.ba / s.p.l0 * q.dot(&(a - b)))
        };
        let singular = Matrix3::from_element(f64::NAN);
        for i in 1..n {
            let t = self.m.tangent[i];
            let v = self.x.vel[i];
            let mass = Matrix3::identity() * self.p.mass_normal
                + t * t.transpose() * (self.p.mass_tangential - self.p.mass_normal);
            let mut diagonal = mass + self.m.segment_block[i - 1] + self.m.segment_block[i];
            let mut rhs = mass * v
                + self.m.force[i] * dt
                + damping(self, i, &v, &self.x.vel[i + 1])
                + damping(self, i - 1, &v, &self.x.vel[i - 1]);
            let penetration = self.x.pos[i].z - self.p.seabed_depth;
            if penetration > 0.0 {
                diagonal[(2, 2)] += dt * seabed_rate;
            }
            diagonal[(2, 2)] += dt * dt * seabed_stiffness * smooth_penetration_slope(penetration);
            if i + 1 == n {
                // The top's velocity over the sub-step is known: its column goes to the right.
                rhs += self.m.segment_block[i] * self.x.vel[n];
            }
            if i > 1 {
                let coupling = self.m.segment_block[i - 1];
                let s = coupling * self.m.eliminated_inverse[i - 1];
                diagonal -= s * coupling;
                rhs += s * self.m.eliminated_rhs[i - 1];
            }
            self.m.eliminated_inverse[i] = diagonal.try_inverse().unwrap_or(singular);
            self.m.eliminated_rhs[i] = rhs;
        }
        let mut next = Vector3::zeros();
        for i in (1..n).rev() {
            let mut rhs = self.m.eliminated_rhs[i];
            if i + 1 < n {
                rhs += self.m.segment_block[i] * next;
            }
            next = self.m.eliminated_inverse[i] * rhs;
            self.x.vel[i] = next;
            self.x.pos[i] += next * dt;
        }
    }

    /// One symplectic Euler sub-step of the free nodes with the forces of the present state,
    /// the seabed damper implicit: the static relaxation's dynamics.
    fn explicit_substep(&mut self, dt: f64) {
        let n = self.segments();
        let seabed_rate = self.p.props.seabed_damping * self.p.props.diameter * self.p.l0;
        self.evaluate_held();
        for i in 1..n {
            let tangent = self.m.tangent[i];
            let f = self.m.force[i];
            let ft = tangent * f.dot(&tangent);
            let mut v = self.x.vel[i]
                + (f - ft) * (dt / self.p.mass_normal)
                + ft * (dt / self.p.mass_tangential);
            if self.x.pos[i].z > self.p.seabed_depth {
                // Implicit seabed damper on the vertical velocity.
                v.z /= 1.0 + dt * seabed_rate / self.p.mass_normal;
            }
            self.x.vel[i] = v;
            self.x.pos[i] += v * dt;
        }
    }

    /// Kinetic energy of the free nodes with their added mass plus the potential of wet
    /// weight and axial strain [J].
    #[cfg(feature = "testing")]
    pub fn energy(&self) -> f64 {
        let n = self.segments();
        let mut e = 0.0;
        for i in 1..n {
            let tangent = (self.x.pos[i + 1] - self.x.pos[i - 1]).normalize();
            let v = self.x.vel[i];
            let vt = v.dot(&tangent);
            let vn2 = v.norm_squared() - vt * vt;
            e += 0.5 * (self.p.mass_normal * vn2 + self.p.mass_tangential * vt * vt);
            e -= self.p.weight * self.p.l0 * self.x.pos[i].z;
            let seabed = self.p.props.seabed_stiffness * self.p.props.diameter * self.p.l0;
            e += seabed * smooth_penetration_energy(self.x.pos[i].z - self.p.seabed_depth);
        }
        for j in 0..n {
            let strain = (self.x.pos[j + 1] - self.x.pos[j]).norm() / self.p.l0 - 1.0;
            if strain > 0.0 {
                e += 0.5 * self.p.props.axial_stiffness * strain * strain * self.p.l0;
            }
        }
        e
    }

    /// Settles the free nodes into their static shape under the current with the anchor and
    /// top fixed, by dynamic relaxation with kinetic damping (the cable's own dynamics, all
    /// velocities zeroed whenever the kinetic energy passes a peak). Stops when the largest
    /// residual force on a free node is below `tolerance` times a node's wet weight, and
    /// returns that ratio; an error if `max_steps` sub-steps do not get there.
    pub fn relax(
        &mut self,
        flow: &Flow,
        t: f64,
        tolerance: f64,
        max_steps: usize,
    ) -> Result<f64, String> {
        let n = self.segments();
        let top = self.x.pos[n];
        let dt = self.p.max_substep;
        let node_weight = self.p.weight * self.p.l0;
        let mut last_kinetic = 0.0;
        for step in 0..max_steps {
            self.sample_water(flow, t);
            self.x.pos[n] = top;
            self.x.vel[n] = Vector3::zeros();
            self.explicit_substep(dt);
            let kinetic: f64 = self.x.vel[1..n].iter().map(|v| v.norm_squared()).sum();
            if kinetic < last_kinetic {
                self.x.vel.iter_mut().for_each(|v| *v = Vector3::zeros());
                last_kinetic = 0.0;
            } else {
                last_kinetic = kinetic;
            }
            if step % 64 == 0 {
                self.evaluate(flow, t);
                let residual = self.m.force[1..n]
                    .iter()
                    .map(|f| f.norm())
                    .fold(0.0, f64::max)
                    / node_weight;
                if residual < tolerance {
                    self.x.vel.iter_mut().for_each(|v| *v = Vector3::zeros());
                    return Ok(residual);
                }
            }
        }
        Err(format!(
            "the cable did not settle into a static shape within {max_steps} relaxation steps"
        ))
    }

    /// The largest force on a free node at rest, and the root-sum-square of all of them, each
    /// relative to one node's wet weight.
    fn static_residual(&mut self, flow: &Flow, t: f64) -> (f64, f64) {
        self.x.vel.iter_mut().for_each(|v| *v = Vector3::zeros());
        self.evaluate(flow, t);
        let n = self.segments();
        let scale = self.p.weight * self.p.l0;
        let largest = self.m.force[1..n]
            .iter()
            .map(|f| f.norm())
            .fold(0.0, f64::max)
            / scale;
        let rss = self.m.force[1..n]
            .iter()
            .map(|f| f.norm_squared())
            .sum::<f64>()
            .sqrt()
            / scale;
        (largest, rss)
    }

    /// Puts the free nodes in their static shape under the current, anchor and top fixed, by
    /// Newton's method on all node positions: the Jacobian is block-tridiagonal (a node's force
    /// depends on itself and its two neighbours), formed by nine finite-difference sweeps with
    /// every third node perturbed at once, and solved by the block Thomas algorithm. Newton
    /// needs taut segments to start from: from a nearby static shape it converges in a few
    /// steps, from a catenary's node positions (whose chords are shorter than its arcs, so every
    /// segment is slack) it stalls, and dynamic relaxation takes over. Returns the final
    /// relative residual.
    pub fn solve_static(&mut self, flow: &Flow, t: f64, tolerance: f64) -> Result<f64, String> {
        // A slack segment has no stiffness, and Newton's linearisation fails on it. Searching
        // with a thousandth of EA in compression removes that; the line's static shape has
        // every segment in tension, so the answer is the same, which the closing solve with
        // the true law checks.
        self.m.compression_stiffness = 1e-3 * self.p.props.axial_stiffness;
        let searched = self.newton(flow, t, tolerance, 50);
        self.m.compression_stiffness = 0.0;
        if searched.is_some() {
            if let Some(r) = self.newton(flow, t, tolerance, 10) {
                return Ok(r);
            }
        }
        self.relax(flow, t, tolerance, 5_000_000)
    }

    /// Newton's method for the static shape (see [`Cable::solve_static`]); the residual reached,
    /// or None if it is still above `tolerance` after `iterations`.
    fn newton(&mut self, flow: &Flow, t: f64, tolerance: f64, iterations: usize) -> Option<f64> {
        let n = self.segments();
        let m = n - 1;
        let eps = 1e-6 * self.p.l0.max(1.0);
        let mut r0 = vec![Vector3::zeros(); m];
        let mut diag = vec![Matrix3::zeros(); m];
        let mut upper = vec![Matrix3::zeros(); m];
        let mut lower = vec![Matrix3::zeros(); m];
        let mut step = vec![Vector3::zeros(); m];
        let (mut residual, mut rss) = self.static_residual(flow, t);
        let mu_min = 1e-6 * self.p.props.axial_stiffness / self.p.l0;
        let mut mu = mu_min;
        for _ in 0..iterations {
            if residual < tolerance {
                return Some(residual);
            }
            r0.copy_from_slice(&self.m.force[1..n]);
            for colour in 0..3 {
                for d in 0..3 {
                    for i in (colour..m).step_by(3) {
                        self.x.pos[i + 1][d] += eps;
                    }
                    self.static_residual(flow, t);
                    for i in (colour..m).step_by(3) {
                        self.x.pos[i + 1][d] -= eps;
                    }
                    // Column d of the blocks that couple each node to the perturbed one.
                    for j in 0..m {
                        let dr = (self.m.force[j + 1] - r0[j]) / eps;
                        if j % 3 == colour {
                            diag[j].set_column(d, &dr);
                        } else if j + 1 < m && (j + 1) % 3 == colour {
                            upper[j].set_column(d, &dr);
                        } else if j >= 1 && (j - 1) % 3 == colour {
                            lower[j].set_column(d, &dr);
                        }
                    }
                }
            }
            // Levenberg–Marquardt: a spring μ from every node to where it is now keeps slack
            // segments' pivots invertible and shortens steps the linearisation does not
            // support; μ grows tenfold after a failed step and shrinks after a good one.
            let start: Vec<Vector3<f64>> = self.x.pos[1..n].to_vec();
            let mut improved = false;
            for _ in 0..16 {
                let mut pivots = diag.clone();
                for block in pivots.iter_mut() {
                    *block -= Matrix3::identity() * mu;
                }
                if solve_block_tridiagonal(&mut pivots, &upper, &lower, &r0, &mut step) {
                    // J·Δ = −R, each node's move capped at a quarter segment.
                    let cap = 0.25 * self.p.l0;
                    for j in 0..m {
                        let d = step[j];
                        let scale = (cap / d.norm()).min(1.0);
                        self.x.pos[j + 1] = start[j] - d * scale;
                    }
                    // Newton's direction descends the sum of squares, not the largest term.
                    let (largest, trial) = self.static_residual(flow, t);
                    if trial < rss {
                        (residual, rss) = (largest, trial);
                        improved = true;
                        mu = (mu / 3.0).max(mu_min);
                        break;
                    }
                }
                mu *= 10.0;
            }
            if !improved {
                self.x.pos[1..n].copy_from_slice(&start);
                break;
            }
        }
        (residual < tolerance).then_some(residual)
    }

    /// The elastic catenary with seabed contact (no current) between the anchor `nodes[0]` and
    /// the top `nodes[N]`, as node positions: the first guess of the static shape. None if the
    /// catenary has no solution for these ends.
    pub fn catenary_shape(
        props: &CableProperties,
        anchor: &Vector3<f64>,
        top: &Vector3<f64>,
        segments: usize,
    ) -> Option<Vec<Vector3<f64>>> {
        let horizontal = (top - anchor).xy();
        let xf = horizontal.norm();
        let zf = anchor.z - top.z;
        let line = CatenaryLine {
            length: props.length,
            weight_per_length: props.wet_weight(),
            axial_stiffness: props.axial_stiffness,
            seabed_friction: 0.0,
        };
        let solution = catenary::solve(xf, zf, &line).ok()?;
        let dir = if xf > 0.0 {
            horizontal / xf
        } else {
            nalgebra::Vector2::x()
        };
        let mut nodes: Vec<Vector3<f64>> = solution
            .node_positions(segments)
            .into_iter()
            .map(|(x, z)| Vector3::new(anchor.x + dir.x * x, anchor.y + dir.y * x, anchor.z - z))
            .collect();
        nodes[0] = *anchor;
        nodes[segments] = *top;
        Some(nodes)
    }
}

/// Width over which the seabed spring engages [m]: a millimetre, far below anything the line's
/// shape resolves, so that the contact force is smooth and Newton's method converges on it.
const SEABED_SMOOTHING: f64 = 1e-3;

/// Longest sub-step of the implicit scheme [s]: no stability limit, so an accuracy choice,
/// for the line's slow transverse swing and the explicit drag.
pub const IMPLICIT_SUBSTEP: f64 = 0.05;

/// The half span of the central differences of the tension rates [s]: short against every
/// motion of the line that the body step resolves, long against the rounding of the forces.
pub const RATE_SPAN: f64 = 1e-3;

/// The slope of [`smooth_penetration`]: the logistic function of p/δ.
#[inline]
fn smooth_penetration_slope(p: f64) -> f64 {
    let x = p / SEABED_SMOOTHING;
    if x > 30.0 {
        1.0
    } else if x < -30.0 {
        0.0
    } else {
        1.0 / (1.0 + (-x).exp())
    }
}

/// max(p, 0), smoothed: δ·ln(1 + e^(p/δ)), exact to 4.5e-5·δ beyond ten widths.
#[inline]
fn smooth_penetration(p: f64) -> f64 {
    let x = p / SEABED_SMOOTHING;
    if x > 30.0 {
        p
    } else if x < -30.0 {
        0.0
    } else {
        SEABED_SMOOTHING * x.exp().ln_1p()
    }
}

/// ∫ smooth_penetration dp from −∞ to p: δ²·(−Li₂(−e^(p/δ))), by its alternating series for
/// p ≤ 0 and the inversion −Li₂(−e^x) = x²/2 + π²/6 + Li₂(−e^(−x)) above.
#[cfg(feature = "testing")]
fn smooth_penetration_energy(p: f64) -> f64 {
    let x = p / SEABED_SMOOTHING;
    let neg_li2_neg_exp = |x: f64| -> f64 {
        // −Li₂(−y) = Σ (−1)^(k+1) y^k / k² for 0 < y ≤ 1.
        let y = x.exp();
        let mut sum = 0.0;
        let mut term = y;
        for k in 1..200 {
            let kf = k as f64;
            sum += if k % 2 == 1 {
                term / (kf * kf)
            } else {
                -term / (kf * kf)
            };
            term *= y;
            if term < 1e-17 {
                break;
            }
        }
        sum
    };
    let value = if x < -40.0 {
        0.0
    } else if x <= 0.0 {
        neg_li2_neg_exp(x)
    } else {
        0.5 * x * x + PI * PI / 6.0 - neg_li2_neg_exp(-x)
    };
    SEABED_SMOOTHING * SEABED_SMOOTHING * value
}

/// Solves the block-tridiagonal system with diagonal `diag`, super-diagonal `upper` and
/// sub-diagonal `lower` blocks for J·x = r (x into `x`); `diag` is overwritten. False if a
/// pivot block is singular.
fn solve_block_tridiagonal(
    diag: &mut [Matrix3<f64>],
    upper: &[Matrix3<f64>],
    lower: &[Matrix3<f64>],
    r: &[Vector3<f64>],
    x: &mut [Vector3<f64>],
) -> bool {
    let m = diag.len();
    x.copy_from_slice(r);
    for i in 1..m {
        let Some(inv) = diag[i - 1].try_inverse() else {
            return false;
        };
        let l = lower[i] * inv;
        diag[i] -= l * upper[i - 1];
        let prev = x[i - 1];
        x[i] -= l * prev;
    }
    for i in (0..m).rev() {
        let Some(inv) = diag[i].try_inverse() else {
            return false;
        };
        let rhs = if i + 1 < m {
            x[i] - upper[i] * x[i + 1]
        } else {
            x[i]
        };
        x[i] = inv * rhs;
    }
    x.iter().all(|v| v.iter().all(|c| c.is_finite()))
}
