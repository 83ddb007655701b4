//! Steady blade-element momentum theory after Ning, *A simple solution method for the blade
//! element momentum equations with guaranteed convergence*, Wind Energy 17(9), 2014: the
//! element's equations reduce to one residual in the inflow angle φ,
//! R(φ) = sin φ/(1 − a) − (V_x/V_y)·cos φ·(1 − k′),
//! whose root is bracketed (in (0, π/2] for normal operation, else in Ning's propeller-brake
//! or −π/4…0 intervals) and found by Brent's method, so it always converges. Prandtl tip and
//! hub losses; Buhl's correction above a = 0.4 (k > 2/3). Forces per element follow from the
//! relative velocity W and the normal and tangential coefficients cn, ct.

use super::blade::{BladeElement, RotorGeometry};
use std::f64::consts::{FRAC_PI_2, FRAC_PI_4, PI};

/// What one element's solution gives.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ElementState {
    pub phi: f64,
    pub alpha: f64,
    /// Axial and tangential induction factors.
    pub a: f64,
    pub a_prime: f64,
    /// Normal and tangential force coefficients on the rotor plane.
    pub cn: f64,
    pub ct: f64,
    /// Squared relative speed [m²/s²].
    pub w2: f64,
}

/// Prandtl's tip and hub loss factor.
fn loss(g: &RotorGeometry, r: f64, sin_phi: f64) -> f64 {
    let b = g.blades as f64;
    let s = sin_phi.abs().max(1e-9);
    let tip = prandtl(b * (g.tip - r) / (2.0 * r * s));
    let hub = prandtl(b * (r - g.hub) / (2.0 * g.hub * s));
    (tip * hub).max(1e-6)
}

/// One of Prandtl's factors, (2/π)·acos(e^(−f)).
#[inline]
fn prandtl(f: f64) -> f64 {
    // From f = 40 on, e^(−f) < 4.3e-18, below 2^-55, where acos returns π/2 rounded (glibc
    // returns it outright): the same number without the two calls, for the many elements far
    // from the hub whose hub factor it is.
    if f >= 40.0 {
        return (2.0 / PI) * FRAC_PI_2;
    }
    (2.0 / PI) * (-f).exp().clamp(0.0, 1.0).acos()
}

/// Inductions and coefficients at inflow angle φ, and the residual.
fn evaluate(
    e: &BladeElement,
    g: &RotorGeometry,
    vx: f64,
    vy: f64,
    pitch: f64,
    phi: f64,
) -> (f64, ElementState) {
    let (s, c) = phi.sin_cos();
    let alpha = phi - (e.twist + pitch);
    let (cl, cd) = e.coefficients(alpha);
    let cn = cl * c + cd * s;
    let ct = cl * s - cd * c;
    let f = loss(g, e.radius, s);
    let sigma = g.blades as f64 * e.chord / (2.0 * PI * e.radius);
    let k = sigma * cn / (4.0 * f * s * s);
    let kp = sigma * ct / (4.0 * f * s * c);
    let a = if phi > 0.0 {
        if k <= 2.0 / 3.0 {
            k / (1.0 + k)
        } else {
            // Buhl's empirical correction for heavily loaded elements.
            let g1 = 2.0 * f * k - (10.0 / 9.0 - f);
            let g2 = (2.0 * f * k - f * (4.0 / 3.0 - f)).max(0.0);
            let g3 = 2.0 * f * k - (25.0 / 9.0 - 2.0 * f);
            if g3.abs() < 1e-6 {
                1.0 - 1.0 / (2.0 * g2.sqrt())
            } else {
                (g1 - g2.sqrt()) / g3
            }
        }
    } else {
        // Propeller-brake region (Ning eq. 22).
        if k > 1.0 {
            k / (k - 1.0)
        } else {
            0.0
        }
    };
    let a_prime = kp / (1.0 - kp);
    // Ning eq. 13 (momentum and Buhl regions) and eq. 23 (propeller brake).
    let residual = if phi > 0.0 {
        s / (1.0 - a) - vx / vy * c * (1.0 - kp)
    } else {
        s * (1.0 - k) - vx / vy * c * (1.0 - kp)
    };
    let w2 = (vx * (1.0 - a)).powi(2) + (vy * (1.0 + a_prime)).powi(2);
    (
        residual,
        ElementState {
            phi,
            alpha,
            a,
            a_prime,
            cn,
            ct,
            w2,
        },
    )
}

/// Brent's method on [lo, hi] with f(lo), f(hi) of opposite signs.
pub(crate) fn brent(mut f: impl FnMut(f64) -> f64, lo: f64, hi: f64, flo: f64, fhi: f64) -> f64 {
    let (mut a, mut b, mut fa, mut fb) = (lo, hi, flo, fhi);
    if fa.abs() < fb.abs() {
        std::mem::swap(&mut a, &mut b);
        std::mem::swap(&mut fa, &mut fb);
    }
    let (mut c, mut fc) = (a, fa);
    let mut d = b - a;
    let mut bisected = true;
    for _ in 0..100 {
        if fb == 0.0 || (b - a).abs() < 1e-12 {
            break;
        }
        let mut s = if fa != fc && fb != fc {
            a * fb * fc / ((fa - fb) * (fa - fc))
                + b * fa * fc / ((fb - fa) * (fb - fc))
                + c * fa * fb / ((fc - fa) * (fc - fb))
        } else {
            b - fb * (b - a) / (fb - fa)
        };
        let between = (s - (3.0 * a + b) / 4.0) * (s - b) < 0.0;
        let slow = if bisected {
            (s - b).abs() >= (b - c).abs() / 2.0
        } else {
            (s - b).abs() >= (c - d).abs() / 2.0
        };
        if !between || slow {
            s = (a + b) / 2.0;
            bisected = true;
        } else {
            bisected = false;
        }
        let fs = f(s);
        d = c;
        c = b;
        fc = fb;
        if fa * fs < 0.0 {
            b = s;
            fb = fs;
        } else {
            a = s;
            fa = fs;
        }
        if fa.abs() < fb.abs() {
            std::mem::swap(&mut a, &mut b);
            std::mem::swap(&mut fa, &mut fb);
        }
    }
    b
}

/// Solves one element with axial inflow `vx` > 0 and tangential speed `vy` > 0 (both the
/// element's own, relative to the blade), at blade pitch `pitch`.
pub fn solve_element(
    e: &BladeElement,
    g: &RotorGeometry,
    vx: f64,
    vy: f64,
    pitch: f64,
) -> ElementState {
    let eps = 1e-6;
    let r = |phi: f64| evaluate(e, g, vx, vy, pitch, phi).0;
    let brackets = [(eps, FRAC_PI_2), (-FRAC_PI_4, -eps), (FRAC_PI_2, PI - eps)];
    for (lo, hi) in brackets {
        let (flo, fhi) = (r(lo), r(hi));
        if flo * fhi < 0.0 {
            let phi = brent(r, lo, hi, flo, fhi);
            return evaluate(e, g, vx, vy, pitch, phi).1;
        }
    }
    // No sign change anywhere (Ning: only for degenerate inflow): the flow angle without
    // induction.
    evaluate(e, g, vx, vy, pitch, vx.atan2(vy)).1
}

/// [`solve_element`] warm-started from a previous solution's inflow angle `guess` and the
/// residual's slope there, `slope` (0 if unknown): secant steps from it, the first one along
/// that slope, kept inside the guess's own interval, where the residual has a single root
/// (Ning 2014). The first iterate whose residual is below 1e-10 is the root (within about
/// 1e-10 rad); when the inflow has changed little that takes two or three residuals. If eight
/// steps do not get there, the full bracketed search. Returns the solution and the last
/// secant slope, the next solve's `slope`.
pub fn solve_element_near(
    e: &BladeElement,
    g: &RotorGeometry,
    vx: f64,
    vy: f64,
    pitch: f64,
    guess: f64,
    slope: f64,
) -> (ElementState, f64) {
    const TOLERANCE: f64 = 1e-10;
    let eps = 1e-6;
    let (lo, hi) = if guess > FRAC_PI_2 {
        (FRAC_PI_2, PI - eps)
    } else if guess > 0.0 {
        (eps, FRAC_PI_2)
    } else {
        (-FRAC_PI_4, -eps)
    };
    let r = |phi: f64| evaluate(e, g, vx, vy, pitch, phi);
    let x0 = guess.clamp(lo, hi);
    let (mut f0, s0) = r(x0);
    if f0.abs() < TOLERANCE {
        return (s0, slope);
    }
    // The first step along the last solve's slope, if it is a usable one; else a probe.
    let step = if slope.is_finite() && slope != 0.0 {
        (-f0 / slope).clamp(-0.1, 0.1)
    } else {
        1e-3
    };
    let (mut x0, mut x1) = (x0, (x0 + step).clamp(lo, hi));
    if x0 == x1 {
        x1 = x0 - step.abs().max(1e-3);
    }
    let (mut f1, mut s1) = r(x1);
    for _ in 0..8 {
        if f1 == f0 {
            break;
        }
        let secant = (f1 - f0) / (x1 - x0);
        if f1.abs() < TOLERANCE {
            return (s1, secant);
        }
        let x2 = (x1 - f1 / secant).clamp(lo, hi);
        (x0, f0) = (x1, f1);
        x1 = x2;
        (f1, s1) = r(x1);
    }
    (solve_element(e, g, vx, vy, pitch), 0.0)
}

/// Integrated steady loads of a rotor.
#[cfg(any(test, feature = "testing"))]
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SteadyLoads {
    pub thrust: f64,
    pub torque: f64,
    pub power: f64,
    pub cp: f64,
    pub ct: f64,
}

/// Steady thrust, torque and power of a rotor of `blade` elements in a uniform axial stream
/// `speed` [m/s] turning at `omega` [rad/s], water density `rho`.
#[cfg(any(test, feature = "testing"))]
pub fn steady_rotor(
    blade: &[BladeElement],
    g: &RotorGeometry,
    rho: f64,
    speed: f64,
    omega: f64,
    pitch: f64,
) -> SteadyLoads {
    let b = g.blades as f64;
    let (mut thrust, mut torque) = (0.0, 0.0);
    for e in blade {
        let s = solve_element(e, g, speed, omega * e.radius, pitch);
        let q = 0.5 * rho * s.w2 * e.chord * e.width * b;
        thrust += q * s.cn;
        torque += q * s.ct * e.radius;
    }
    let area = PI * g.tip * g.tip;
    let power = torque * omega;
    SteadyLoads {
        thrust,
        torque,
        power,
        cp: power / (0.5 * rho * area * speed.powi(3)),
        ct: thrust / (0.5 * rho * area * speed * speed),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::physics::test_fixtures::{blade, ROTOR, WATER_DENSITY};

    fn g() -> RotorGeometry {
        ROTOR
    }
    fn rho() -> f64 {
        WATER_DENSITY
    }

    #[test]
    fn prandtls_short_cut_is_the_formula_to_the_bit() {
        let formula = |f: f64| (2.0 / PI) * (-f).exp().clamp(0.0, 1.0).acos();
        for f in [
            40.0,
            40.000001,
            41.0,
            55.5,
            100.0,
            745.0,
            1e4,
            1e300,
            f64::INFINITY,
        ] {
            assert_eq!(prandtl(f).to_bits(), formula(f).to_bits(), "f = {f}");
        }
        // Below the cut the formula itself.
        for f in [0.0, 1e-3, 0.5, 3.0, 39.999] {
            assert_eq!(prandtl(f).to_bits(), formula(f).to_bits(), "f = {f}");
        }
        assert!((prandtl(3.0) - 0.9683).abs() < 1e-4 && (prandtl(0.1) - 0.2800).abs() < 1e-4);
    }

    #[test]
    fn every_element_satisfies_blade_element_and_momentum_together() {
        // At the solution the blade-element thrust of an annulus equals the momentum thrust
        // 4πrρV²a(1 − a)F·dr (for a below Buhl's 0.4), element by element.
        let blade = blade(15).unwrap();
        let (v, omega) = (1.6, 10.0 * 1.6 / g().tip);
        for e in &blade {
            let s = solve_element(e, &g(), v, omega * e.radius, 0.0);
            if s.a > 0.0 && s.a < 0.4 {
                let f = loss(&g(), e.radius, s.phi.sin());
                let element = 0.5 * rho() * s.w2 * e.chord * 3.0 * s.cn;
                let momentum = 4.0 * PI * e.radius * rho() * v * v * s.a * (1.0 - s.a) * f;
                assert!(
                    (element - momentum).abs() < 1e-6 * momentum,
                    "r = {}: {element} vs {momentum}",
                    e.radius
                );
            }
        }
    }

    #[test]
    fn warm_start_finds_the_same_root() {
        let blade = blade(15).unwrap();
        let omega = 10.0 * 1.6 / g().tip;
        for e in &blade {
            let cold = solve_element(e, &g(), 1.6, omega * e.radius, 0.0);
            for (v, guess) in [(1.62, cold.phi), (1.6, cold.phi + 0.3), (2.2, 0.01)] {
                let (warm, slope) =
                    solve_element_near(e, &g(), v, omega * e.radius, 0.0, guess, 0.0);
                let reference = solve_element(e, &g(), v, omega * e.radius, 0.0);
                assert!((warm.phi - reference.phi).abs() < 1e-9, "r = {}", e.radius);
                // Warm again, from that root and its slope, after the inflow moved on.
                let (again, _) =
                    solve_element_near(e, &g(), v + 0.03, omega * e.radius, 0.0, warm.phi, slope);
                let reference = solve_element(e, &g(), v + 0.03, omega * e.radius, 0.0);
                assert!((again.phi - reference.phi).abs() < 1e-9, "r = {}", e.radius);
            }
        }
    }

    #[test]
    fn power_stays_under_betz_at_every_tip_speed_ratio() {
        let blade = blade(15).unwrap();
        let mut best = (0.0, 0.0);
        for tsr in 2..=16 {
            let omega = tsr as f64 * 1.6 / g().tip;
            let l = steady_rotor(&blade, &g(), rho(), 1.6, omega, 0.0);
            assert!(l.cp < 16.0 / 27.0, "λ {tsr}: Cp {}", l.cp);
            assert!(l.ct < 2.0, "λ {tsr}: Ct {}", l.ct);
            if l.cp > best.0 {
                best = (l.cp, tsr as f64);
            }
        }
        // docs/sources.md §4: this rotor works near Cp 0.49 at a tip-speed ratio near 10.
        assert!(best.0 > 0.44 && best.0 < 0.54, "max Cp {}", best.0);
        assert!(best.1 >= 8.0 && best.1 <= 12.0, "at λ {}", best.1);
    }
}
