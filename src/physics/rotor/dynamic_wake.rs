//! Øye's dynamic wake: the induced velocity of each blade element lags the quasi-steady BEM
//! value through two first-order filters (Snel & Schepers, *Joint investigation of dynamic
//! inflow effects and implementation of an engineering method*, ECN-C--94-107, 1995; OpenFAST
//! AeroDyn DBEMT, model 2 with time-varying τ1):
//!
//!   W_int + τ1·dW_int/dt = W_qs + k·τ1·dW_qs/dt,     W + τ2·dW/dt = W_int,
//!
//! τ1 = 1.1/(1 − 1.3·min(ā, 0.5)) · R/V0,  τ2 = (0.39 − 0.26·(r/R)²)·τ1,  k = 0.6
//! (docs/sources.md §5; the FAU model's `rotor_forces_20mD_turbulence_v3.m`). ā is the rotor's
//! mean axial induction and V0 its mean axial inflow.
//!
//! Each filter is advanced by its exact solution for an input held over the update interval
//! (the first with W_qs's rate taken as the difference of the last two quasi-steady values,
//! the second with the mean of W_int over the interval), so the update is unconditionally
//! stable and settles exactly on the quasi-steady value.
//!
//! The skewed-wake correction (Glauert; Burton et al., *Wind Energy Handbook*, 2011, §4.2)
//! raises the axial induction on the downwind side of a disc whose axis is misaligned with the
//! inflow: a(r, ψ) = a·[1 + (15π/32)·(r/R)·tan(χ/2)·cos(ψ − ψ_d)], with the wake skew
//! χ = (1 + 0.6·ā)·γ for a misalignment γ and ψ_d the azimuth of the downwind side.

use nalgebra::Vector2;
use serde::{Deserialize, Serialize};
use std::f64::consts::PI;

/// Øye's k (docs/sources.md §5).
pub const OYE_K: f64 = 0.6;

/// τ1 [s] for mean axial induction `a_mean`, tip radius `tip` [m] and mean axial inflow `v0`.
pub fn tau1(a_mean: f64, tip: f64, v0: f64) -> f64 {
    1.1 / (1.0 - 1.3 * a_mean.clamp(0.0, 0.5)) * tip / v0.max(1e-3)
}

/// τ2 [s] of an element at radius fraction `r_over_tip`.
pub fn tau2(tau1: f64, r_over_tip: f64) -> f64 {
    (0.39 - 0.26 * r_over_tip * r_over_tip) * tau1
}

/// The filter state of one element: induced velocity, axial and tangential [m/s].
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct WakeElement {
    /// The intermediate value W_int.
    pub intermediate: Vector2<f64>,
    /// The induced velocity the element sees, W.
    pub induced: Vector2<f64>,
    /// The last quasi-steady input, for its rate.
    pub quasi_steady: Vector2<f64>,
}

impl WakeElement {
    /// The state of a wake in equilibrium with the quasi-steady value `w`.
    pub fn settled(w: Vector2<f64>) -> Self {
        WakeElement {
            intermediate: w,
            induced: w,
            quasi_steady: w,
        }
    }

    /// Advances over `dt` [s] towards the new quasi-steady value `w_qs`.
    pub fn advance(&mut self, dt: f64, w_qs: Vector2<f64>, tau1: f64, tau2: f64) {
        self.advance_by(dt, w_qs, tau1, (-dt / tau1).exp(), (-dt / tau2).exp());
    }

    /// [`WakeElement::advance`] with the filters' decay factors over `dt` given, e1 = e^(−dt/τ1)
    /// and e2 = e^(−dt/τ2): a rotor shares e1 over its disc and e2 along each radius.
    pub fn advance_by(&mut self, dt: f64, w_qs: Vector2<f64>, tau1: f64, e1: f64, e2: f64) {
        let rate = (w_qs - self.quasi_steady) / dt;
        let target = w_qs + rate * (OYE_K * tau1);
        // The second filter sees W_int moving from its old to its new value; taking the mean of
        // the two as its held input keeps the pair second-order in dt.
        let start = self.intermediate;
        self.intermediate = target + (start - target) * e1;
        let mean = (start + self.intermediate) * 0.5;
        self.induced = mean + (self.induced - mean) * e2;
        self.quasi_steady = w_qs;
    }
}

/// Øye's filters as differential equations, the form a linearization takes. With
/// z = W_int − k·W_qs the quasi-steady value's rate leaves the first filter,
///
///   τ1·ż = (1 − k)·W_qs − z,     τ2·Ẇ = z + k·W_qs − W,
///
/// and W_int = z + k·W_qs follows the quasi-steady value at once by its share k (as
/// [`WakeElement::advance_by`] passes it in the limit of short intervals). Returns (ż, Ẇ).
pub fn rates(
    z: Vector2<f64>,
    w: Vector2<f64>,
    w_qs: Vector2<f64>,
    tau1: f64,
    tau2: f64,
) -> (Vector2<f64>, Vector2<f64>) {
    (
        (w_qs * (1.0 - OYE_K) - z) / tau1,
        (z + w_qs * OYE_K - w) / tau2,
    )
}

/// Glauert's skewed wake for misalignment `gamma` [rad] and mean induction `a_mean`: the
/// disc's part of the factor on the axial induction, formed once per disc.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Skew(f64);

impl Skew {
    pub fn new(gamma: f64, a_mean: f64) -> Self {
        let chi = ((1.0 + 0.6 * a_mean.clamp(0.0, 0.5)) * gamma).min(0.5 * PI * 0.95);
        Skew(15.0 * PI / 32.0 * (0.5 * chi).tan())
    }

    /// The factor at an element at radius fraction `r_over_tip` whose radial direction has
    /// the cosine `cos_downwind` with the downwind side of the disc.
    #[inline]
    pub fn factor(&self, r_over_tip: f64, cos_downwind: f64) -> f64 {
        1.0 + self.0 * r_over_tip * cos_downwind
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Advances a settled element through a step of its quasi-steady input from `from` to
    /// `to` and returns its induced velocity every `dt` for `steps` steps.
    fn step_response(dt: f64, steps: usize, t1: f64, t2: f64) -> Vec<f64> {
        let mut e = WakeElement::settled(Vector2::new(-0.5, 0.0));
        (0..steps)
            .map(|_| {
                e.advance(dt, Vector2::new(-0.8, 0.0), t1, t2);
                e.induced.x
            })
            .collect()
    }

    #[test]
    fn the_tail_of_a_step_response_decays_with_tau1() {
        let (t1, t2) = (6.0, 1.2);
        let dt = 0.05;
        let w = step_response(dt, 2000, t1, t2);
        // Long after the step only the slow mode is left: log|W − W∞| falls at 1/τ1.
        let (i, j) = (600, 800);
        let fall = ((w[i] + 0.8).abs() / (w[j] + 0.8).abs()).ln();
        let measured = (j - i) as f64 * dt / fall;
        assert!((measured - t1).abs() < 1e-3 * t1, "τ = {measured}");
        // Øye's k·τ1·dW_qs/dt term makes an immediate part (k = 0.6) of the step pass the
        // first filter; the second smooths it over τ2, so W moves in the step's direction from
        // the first update and never overshoots.
        assert!(w[0] < -0.5 && w.iter().all(|&v| v > -0.8 - 1e-12));
        assert!((w[1999] + 0.8).abs() < 1e-6);
    }

    #[test]
    fn the_update_converges_with_the_interval_and_is_exact_in_steady_state() {
        let (t1, t2) = (6.0, 1.2);
        // Induced velocity 3 s after the step, with update intervals 0.1, 0.05, 0.025 s.
        let at3 = |dt: f64| {
            step_response(dt, (3.0 / dt).round() as usize, t1, t2)
                .pop()
                .unwrap()
        };
        let (a, b, c) = (at3(0.1), at3(0.05), at3(0.025));
        let order = ((a - b) / (b - c)).abs().log2();
        assert!(order > 0.8, "observed order {order}: {a} {b} {c}");
        assert!((a - c).abs() < 0.01 * 0.3, "{a} vs {c}");
        let mut e = WakeElement::settled(Vector2::new(-0.4, 0.02));
        e.advance(0.1, Vector2::new(-0.4, 0.02), t1, t2);
        assert_eq!(e, WakeElement::settled(Vector2::new(-0.4, 0.02)));
    }

    #[test]
    fn the_differential_form_is_the_limit_of_the_update() {
        // The step response of the ODEs (RK4 at 1 ms) against the update at 0.3 s, the FMU's
        // interval, and at 0.01 s: the update converges on the ODEs' solution.
        let (t1, t2) = (6.0, 1.2);
        let (from, to) = (Vector2::new(-0.5, 0.01), Vector2::new(-0.8, 0.02));
        let (mut z, mut w) = (from * (1.0 - OYE_K), from);
        let h = 1e-3;
        let mut ode = Vec::new();
        for i in 1..=6000 {
            let f = |z: Vector2<f64>, w: Vector2<f64>| rates(z, w, to, t1, t2);
            let (k1z, k1w) = f(z, w);
            let (k2z, k2w) = f(z + k1z * (0.5 * h), w + k1w * (0.5 * h));
            let (k3z, k3w) = f(z + k2z * (0.5 * h), w + k2w * (0.5 * h));
            let (k4z, k4w) = f(z + k3z * h, w + k3w * h);
            z += (k1z + k2z * 2.0 + k3z * 2.0 + k4z) * (h / 6.0);
            w += (k1w + k2w * 2.0 + k3w * 2.0 + k4w) * (h / 6.0);
            if i % 300 == 0 {
                ode.push(w);
            }
        }
        // At rest on the quasi-steady value, the rates vanish.
        let (dz, dw) = rates(from * (1.0 - OYE_K), from, from, t1, t2);
        assert!(dz.norm() < 1e-15 && dw.norm() < 1e-15);
        let update = |dt: f64| {
            let mut e = WakeElement::settled(from);
            let per = (0.3 / dt).round() as usize;
            (0..ode.len() * per)
                .filter_map(|i| {
                    e.advance(dt, to, t1, t2);
                    ((i + 1) % per == 0).then_some(e.induced)
                })
                .collect::<Vec<_>>()
        };
        let gap = |u: &[Vector2<f64>]| {
            u.iter()
                .zip(&ode)
                .map(|(a, b)| (a - b).norm())
                .fold(0.0, f64::max)
        };
        let (coarse, fine) = (gap(&update(0.3)), gap(&update(0.01)));
        let size = (to - from).norm();
        // At 0.3 s against τ2 = 1.2 s the update lags the ODEs by 6.5 % of the step at most;
        // at 0.01 s, an interval 30 times shorter, by less than a twentieth of that.
        assert!(coarse < 0.08 * size, "0.3 s: {coarse}");
        assert!(
            fine < 0.05 * coarse,
            "0.01 s: {fine} against 0.3 s: {coarse}"
        );
    }

    #[test]
    fn time_constants_follow_oye() {
        // Lightly loaded rotor of R = 10 m in 1.6 m/s: τ1 = 1.1·10/1.6 = 6.875 s.
        assert!((tau1(0.0, 10.0, 1.6) - 6.875).abs() < 1e-12);
        // ā = 0.3: 1.1/(1 − 0.39)·10/1.6 = 11.27 s; capped at ā = 0.5.
        assert!((tau1(0.3, 10.0, 1.6) - 1.1 / 0.61 * 6.25).abs() < 1e-12);
        assert_eq!(tau1(0.7, 10.0, 1.6), tau1(0.5, 10.0, 1.6));
        assert!((tau2(10.0, 1.0) - 1.3).abs() < 1e-12);
        assert!((tau2(10.0, 0.0) - 3.9).abs() < 1e-12);
    }

    #[test]
    fn skew_raises_the_induction_downwind_only_when_misaligned() {
        assert_eq!(Skew::new(0.0, 0.3).factor(0.8, 1.0), 1.0);
        let down = Skew::new(0.2, 0.3).factor(0.8, 1.0);
        let up = Skew::new(0.2, 0.3).factor(0.8, -1.0);
        assert!(down > 1.0 && up < 1.0);
        assert!((down - 1.0 + (up - 1.0)).abs() < 1e-12);
        // χ = 1.18·0.2; factor − 1 = 15π/32 · 0.8 · tan(χ/2).
        let expected = 15.0 * PI / 32.0 * 0.8 * (0.5 * 1.18 * 0.2f64).tan();
        assert!((down - 1.0 - expected).abs() < 1e-12);
    }
}
