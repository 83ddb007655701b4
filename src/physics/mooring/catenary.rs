//! Quasi-static elastic catenary with seabed contact for a single mooring line.
//!
//! The closed-form equations of Jonkman's thesis (J. M. Jonkman, *Dynamics Modeling and Loads
//! Analysis of an Offshore Floating Wind Turbine*, NREL/TP-500-41958, 2007, §4.2 "quasi-static
//! mooring"), which are those of FAST's `Catenary` routine and of MAP++'s and MoorPy's
//! `catenary` (MoorPy 1.3.0, `moorpy/Catenary.py`, `eval_func_cat`, profile types 1–4).
//!
//! The line lies in a vertical plane: anchor at the origin on a flat seabed z = 0, z up, the
//! fairlead at (XF, ZF) with XF ≥ 0 and ZF > 0. Inputs are the unstretched length L, the weight
//! in water per unit length w > 0, the axial stiffness EA and the seabed friction coefficient
//! CB ≥ 0. s is the unstretched arc length from the anchor. Unknowns are the horizontal and
//! vertical tension components at the fairlead, HF and VF (VF positive when the line pulls the
//! fairlead down). The horizontal component is constant along the suspended part.
//!
//! **Fully suspended** (VF ≥ w·L, so the anchor tension has uplift VA = VF − w·L ≥ 0):
//!
//! ```text
//! XF = (HF/w)·[asinh(VF/HF) − asinh(VA/HF)] + HF·L/EA
//! ZF = (HF/w)·[√(1 + (VF/HF)²) − √(1 + (VA/HF)²)] + (VF·L − w·L²/2)/EA
//! ```
//!
//! **Seabed contact** (VF < w·L): the unstretched length on the seabed is LB = L − VF/w, the
//! suspended part leaves the seabed horizontally at the touchdown point, and friction lets the
//! tension along the laid part fall off as CB·w per metre towards the anchor; it reaches zero at
//! s = xB = LB − HF/(CB·w) when that is positive:
//!
//! ```text
//! XF = LB + (HF/w)·asinh(VF/HF) + HF·L/EA − (CB·w/2EA)·[LB² − max(xB, 0)²]
//! ZF = (HF/w)·[√(1 + (VF/HF)²) − 1] + VF²/(2·EA·w)
//! ```
//!
//! with anchor tensions HA = max(HF − CB·w·LB, 0) and VA = 0 (for CB = 0: HA = HF). Both sets
//! agree at VF = w·L with their first derivatives, so one Newton iteration crosses the boundary.
//!
//! **Slack** (XF ≤ L − lH, where lH is the unstretched length that hangs straight down to the
//! fairlead, lH + w·lH²/(2EA) = ZF): the line hangs vertically below the fairlead and the rest
//! lies on the seabed without tension, so HF = 0, VF = w·lH. This is MoorPy's profile type 4; it
//! is the limit HF → 0 of the contact equations, where they are singular, so it is handled in
//! closed form. A vertical taut line (XF = 0, L < lH) is also closed form: HF = 0,
//! VA = (ZF − L)·EA/L − w·L/2.
//!
//! Otherwise HF, VF solve the two span equations by a 2-D Newton iteration with the analytic
//! Jacobian, started from the guess of Peyrot & Goulois (1979) used in FAST, MAP++ and MoorPy
//! (λ0 = 0.2 for a taut line, else λ0 = √(3·((L² − ZF²)/XF² − 1)); HF0 = w·XF/(2λ0),
//! VF0 = (w/2)·(ZF/tanh λ0 + L)), with the steps cut so that HF and VF stay positive and
//! backtracked until the squared residual decreases (Armijo). It stops when both span residuals
//! are below 1e-10 × max(√(XF² + ZF²), 10⁻³·L): relative to the span, with a floor so that a line
//! far longer than its span is not asked for less than about ten times the round-off of its own
//! length.
//!
//! Differences of asinh and of √(1 + ·²) are evaluated in forms that do not cancel, so that the
//! nearly straight lines of very stiff moorings are as accurate as slack ones. Nothing here
//! allocates except [`CatenarySolution::node_positions`] and the message of an error.

/// Newton iterations allowed (each with its own backtracking).
const MAX_ITERATIONS: usize = 200;
/// Span residual tolerance relative to the span.
const RELATIVE_TOLERANCE: f64 = 1e-10;

/// Properties of the line that the catenary equations need.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CatenaryLine {
    /// Unstretched length L [m].
    pub length: f64,
    /// Weight in water per unit length w [N/m], positive (the line sinks).
    pub weight_per_length: f64,
    /// Axial stiffness EA [N].
    pub axial_stiffness: f64,
    /// Seabed friction coefficient CB [-], ≥ 0 (0: frictionless seabed).
    pub seabed_friction: f64,
}

/// Which set of equations holds at the solution.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Profile {
    /// No part of the line rests on the seabed; the anchor sees uplift VA ≥ 0.
    Suspended,
    /// Part of the line rests on the seabed; the suspended part leaves it horizontally.
    Touchdown,
    /// HF = 0: the line hangs vertically below the fairlead and the rest lies slack on the
    /// seabed.
    Slack,
}

/// The solved line.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CatenarySolution {
    /// Horizontal tension at the fairlead HF [N] (the line pulls the fairlead towards the
    /// anchor with it).
    pub hf: f64,
    /// Vertical tension at the fairlead VF [N] (the line pulls the fairlead down with it).
    pub vf: f64,
    /// Horizontal tension at the anchor HA [N] (pulls the anchor towards the fairlead).
    pub ha: f64,
    /// Vertical tension at the anchor VA [N] (pulls the anchor up; 0 with seabed contact).
    pub va: f64,
    /// Unstretched length resting on the seabed LB [m]; 0 when fully suspended.
    pub seabed_length: f64,
    /// Horizontal distance of the touchdown point from the anchor [m] (the stretched position
    /// of s = LB); 0 when fully suspended, XF when slack.
    pub touchdown_x: f64,
    pub profile: Profile,
    /// Newton iterations taken (0 for the closed-form profiles).
    pub iterations: usize,
    xf: f64,
    zf: f64,
    line: CatenaryLine,
}

/// Solve the line between the anchor (origin) and the fairlead at horizontal distance `xf` ≥ 0
/// and height `zf` > 0 above it, from the Peyrot–Goulois first guess.
pub fn solve(xf: f64, zf: f64, line: &CatenaryLine) -> Result<CatenarySolution, String> {
    solve_with_guess(xf, zf, line, None)
}

/// As [`solve`], starting Newton from `guess` = (HF, VF) when it is given and both are positive
/// and finite (a previous solution nearby); falls back to the Peyrot–Goulois guess if the
/// iteration from it fails.
pub fn solve_with_guess(
    xf: f64,
    zf: f64,
    line: &CatenaryLine,
    guess: Option<(f64, f64)>,
) -> Result<CatenarySolution, String> {
    check_inputs(xf, zf, line)?;
    let l = line.length;
    let w = line.weight_per_length;
    let ea = line.axial_stiffness;

    // Unstretched length hanging straight down to the fairlead: lH + w·lH²/(2EA) = ZF, written
    // without the cancellation of √(…) − EA/w for stiff lines.
    let hanging = 2.0 * zf / (1.0 + (1.0 + 2.0 * zf * w / ea).sqrt());
    if xf <= l - hanging {
        return Ok(CatenarySolution {
            hf: 0.0,
            vf: w * hanging,
            ha: 0.0,
            va: 0.0,
            seabed_length: l - hanging,
            touchdown_x: xf,
            profile: Profile::Slack,
            iterations: 0,
            xf,
            zf,
            line: *line,
        });
    }
    if xf == 0.0 {
        // Vertical and taut (L < lH): tension VA + w·s, stretched length L + (VA·L + wL²/2)/EA.
        let va = (zf - l) * ea / l - 0.5 * w * l;
        return Ok(CatenarySolution {
            hf: 0.0,
            vf: va + w * l,
            ha: 0.0,
            va,
            seabed_length: 0.0,
            touchdown_x: 0.0,
            profile: Profile::Suspended,
            iterations: 0,
            xf,
            zf,
            line: *line,
        });
    }

    let equations = Equations {
        xf,
        zf,
        line: *line,
    };
    let start = peyrot_goulois_guess(xf, zf, line);
    let result = match guess {
        Some((h, v)) if h.is_finite() && v.is_finite() && h > 0.0 && v > 0.0 => equations
            .newton(h, v)
            .or_else(|_| equations.newton(start.0, start.1)),
        _ => equations.newton(start.0, start.1),
    };
    let (hf, vf, iterations) = result?;

    let (profile, seabed_length, ha, va) = if vf >= w * l {
        (Profile::Suspended, 0.0, hf, vf - w * l)
    } else {
        let lb = l - vf / w;
        let ha = (hf - line.seabed_friction * w * lb).max(0.0);
        (Profile::Touchdown, lb, ha, 0.0)
    };
    let mut solution = CatenarySolution {
        hf,
        vf,
        ha,
        va,
        seabed_length,
        touchdown_x: 0.0,
        profile,
        iterations,
        xf,
        zf,
        line: *line,
    };
    if profile == Profile::Touchdown {
        solution.touchdown_x = solution.position(seabed_length).0;
    }
    Ok(solution)
}

fn check_inputs(xf: f64, zf: f64, line: &CatenaryLine) -> Result<(), String> {
    let named = [
        ("horizontal span XF", xf),
        ("vertical span ZF", zf),
        ("unstretched length L", line.length),
        ("weight per length w", line.weight_per_length),
        ("axial stiffness EA", line.axial_stiffness),
        ("seabed friction CB", line.seabed_friction),
    ];
    for (name, value) in named {
        if !value.is_finite() {
            return Err(format!("catenary: {name} = {value} is not finite"));
        }
    }
    if xf < 0.0 {
        return Err(format!("catenary: horizontal span XF = {xf} m is negative"));
    }
    if zf <= 0.0 {
        return Err(format!(
            "catenary: vertical span ZF = {zf} m must be positive (fairlead above the anchor)"
        ));
    }
    if line.length <= 0.0 {
        return Err(format!(
            "catenary: unstretched length L = {} m must be positive",
            line.length
        ));
    }
    if line.weight_per_length <= 0.0 {
        return Err(format!(
            "catenary: weight per length w = {} N/m must be positive (a buoyant line is not \
             supported)",
            line.weight_per_length
        ));
    }
    if line.axial_stiffness <= 0.0 {
        return Err(format!(
            "catenary: axial stiffness EA = {} N must be positive",
            line.axial_stiffness
        ));
    }
    if line.seabed_friction < 0.0 {
        return Err(format!(
            "catenary: seabed friction CB = {} must not be negative",
            line.seabed_friction
        ));
    }
    Ok(())
}

/// First guess of Peyrot & Goulois (1979), as in Jonkman (2007) §4.2, FAST and MoorPy.
fn peyrot_goulois_guess(xf: f64, zf: f64, line: &CatenaryLine) -> (f64, f64) {
    let l = line.length;
    let w = line.weight_per_length;
    let lambda = if l <= xf.hypot(zf) {
        0.2
    } else {
        (3.0 * ((l * l - zf * zf) / (xf * xf) - 1.0)).sqrt()
    };
    // Floors keep the guess strictly positive (λ0 can be huge for a nearly vertical line).
    let hf = (0.5 * w * xf / lambda).max(1e-9 * w * l);
    let vf = (0.5 * w * (zf / lambda.tanh() + l)).max(1e-9 * w * l);
    (hf, vf)
}

/// asinh(p) − asinh(q) for p > q, given d = p − q computed without cancellation.
fn asinh_difference(p: f64, q: f64, d: f64) -> f64 {
    if p * q > 0.0 {
        // sinh(A − B) = p·√(1+q²) − q·√(1+p²) = (p − q)(p + q)/(p·√(1+q²) + q·√(1+p²)).
        let sp = 1.0f64.hypot(p);
        let sq = 1.0f64.hypot(q);
        (d * (p + q) / (p * sq + q * sp)).asinh()
    } else {
        p.asinh() - q.asinh()
    }
}

/// √(1+p²) − √(1+q²), given d = p − q computed without cancellation.
fn root_difference(p: f64, q: f64, d: f64) -> f64 {
    d * (p + q) / (1.0f64.hypot(p) + 1.0f64.hypot(q))
}

/// The span equations of one problem.
struct Equations {
    xf: f64,
    zf: f64,
    line: CatenaryLine,
}

impl Equations {
    /// Span residuals (X(HF, VF) − XF, Z(HF, VF) − ZF) and the Jacobian ∂(X, Z)/∂(HF, VF),
    /// rows X then Z, for HF > 0.
    fn evaluate(&self, h: f64, v: f64) -> ([f64; 2], [[f64; 2]; 2]) {
        let CatenaryLine {
            length: l,
            weight_per_length: w,
            axial_stiffness: ea,
            seabed_friction: cb,
        } = self.line;
        let p = v / h;
        let sp = 1.0f64.hypot(p);
        if v >= w * l {
            // Fully suspended.
            let a = v - w * l;
            let q = a / h;
            let sq = 1.0f64.hypot(q);
            let d = w * l / h;
            let x = h / w * asinh_difference(p, q, d) + h * l / ea;
            let z = h / w * root_difference(p, q, d) + (v * l - 0.5 * w * l * l) / ea;
            let cross = (1.0 / sp - 1.0 / sq) / w;
            let jacobian = [
                [
                    (asinh_difference(p, q, d) - p / sp + q / sq) / w + l / ea,
                    cross,
                ],
                [cross, (p / sp - q / sq) / w + l / ea],
            ];
            ([x - self.xf, z - self.zf], jacobian)
        } else {
            // Seabed contact.
            let lb = l - v / w;
            let (friction, dfriction_dh, dfriction_dv) = if cb > 0.0 {
                let xb = lb - h / (cb * w);
                if xb > 0.0 {
                    (
                        -0.5 * cb * w / ea * (lb * lb - xb * xb),
                        -xb / ea,
                        h / (w * ea),
                    )
                } else {
                    (-0.5 * cb * w / ea * lb * lb, 0.0, cb * lb / ea)
                }
            } else {
                (0.0, 0.0, 0.0)
            };
            let x = lb + h / w * p.asinh() + h * l / ea + friction;
            let z = v / w * p / (sp + 1.0) + v * v / (2.0 * ea * w);
            let cross = (1.0 / sp - 1.0) / w;
            let jacobian = [
                [
                    (p.asinh() - p / sp) / w + l / ea + dfriction_dh,
                    cross + dfriction_dv,
                ],
                [cross, p / sp / w + v / (w * ea)],
            ];
            ([x - self.xf, z - self.zf], jacobian)
        }
    }

    /// Safeguarded Newton iteration from (h, v); returns (HF, VF, iterations).
    fn newton(&self, mut h: f64, mut v: f64) -> Result<(f64, f64, usize), String> {
        let scale = self.xf.hypot(self.zf).max(1e-3 * self.line.length);
        let tolerance = RELATIVE_TOLERANCE * scale;
        let (mut r, mut j) = self.evaluate(h, v);
        for iteration in 0..MAX_ITERATIONS {
            if !(r[0].is_finite() && r[1].is_finite()) {
                break;
            }
            if r[0].abs() <= tolerance && r[1].abs() <= tolerance {
                return Ok((h, v, iteration));
            }
            let det = j[0][0] * j[1][1] - j[0][1] * j[1][0];
            if !det.is_finite() || det == 0.0 {
                break;
            }
            let dh = -(j[1][1] * r[0] - j[0][1] * r[1]) / det;
            let dv = -(j[0][0] * r[1] - j[1][0] * r[0]) / det;
            // Step limit: neither tension may fall below a tenth of its value in one step.
            let mut alpha: f64 = 1.0;
            if dh < 0.0 {
                alpha = alpha.min(0.9 * h / -dh);
            }
            if dv < 0.0 {
                alpha = alpha.min(0.9 * v / -dv);
            }
            // Backtracking on ½|r|², whose slope along the Newton step is −|r|².
            let merit = 0.5 * (r[0] * r[0] + r[1] * r[1]);
            let mut accepted = false;
            while alpha > 1e-12 {
                let (hn, vn) = (h + alpha * dh, v + alpha * dv);
                let (rn, jn) = self.evaluate(hn, vn);
                let merit_new = 0.5 * (rn[0] * rn[0] + rn[1] * rn[1]);
                if merit_new.is_finite() && merit_new <= (1.0 - 2e-4 * alpha) * merit {
                    (h, v, r, j) = (hn, vn, rn, jn);
                    accepted = true;
                    break;
                }
                alpha *= 0.5;
            }
            if !accepted {
                break;
            }
        }
        Err(format!(
            "catenary: Newton iteration did not converge for XF = {} m, ZF = {} m, L = {} m, \
             w = {} N/m, EA = {} N, CB = {} (last HF = {h} N, VF = {v} N, span residuals \
             {:e} m, {:e} m)",
            self.xf,
            self.zf,
            self.line.length,
            self.line.weight_per_length,
            self.line.axial_stiffness,
            self.line.seabed_friction,
            r[0],
            r[1]
        ))
    }
}

impl CatenarySolution {
    /// Horizontal span XF the line was solved for [m].
    pub fn xf(&self) -> f64 {
        self.xf
    }

    /// Vertical span ZF the line was solved for [m].
    pub fn zf(&self) -> f64 {
        self.zf
    }

    pub fn line(&self) -> &CatenaryLine {
        &self.line
    }

    /// Unstretched length of the suspended part, L − LB [m].
    pub fn suspended_length(&self) -> f64 {
        self.line.length - self.seabed_length
    }

    /// Arc length from the anchor where the laid part's tension starts [m]: the friction-free
    /// stretch of line nearest the anchor has zero tension when CB·w·LB > HF (MoorPy's xB).
    fn zero_tension_length(&self) -> f64 {
        let cb = self.line.seabed_friction;
        if cb > 0.0 && self.profile == Profile::Touchdown {
            (self.seabed_length - self.hf / (cb * self.line.weight_per_length)).max(0.0)
        } else {
            0.0
        }
    }

    /// Position (x, z) of the point at unstretched arc length `s` from the anchor (clamped to
    /// [0, L]), in the line's vertical plane with the anchor at the origin and z up.
    ///
    /// Suspended: with V(s) = VA + w·s,
    /// x = (HF/w)·[asinh(V(s)/HF) − asinh(VA/HF)] + HF·s/EA,
    /// z = (HF/w)·[√(1 + (V(s)/HF)²) − √(1 + (VA/HF)²)] + (VA·s + w·s²/2)/EA.
    /// Laid part (s ≤ LB): z = 0, x = s + [HA·(s − s0) + CB·w·(s − s0)²/2]/EA beyond the
    /// tension-free stretch s ≤ s0 = max(xB, 0), x = s on it. Suspended part of a touching
    /// line, u = s − LB: x = x(LB) + (HF/w)·asinh(w·u/HF) + HF·u/EA,
    /// z = (HF/w)·[√(1 + (w·u/HF)²) − 1] + w·u²/(2EA). Slack: the laid part is spread evenly
    /// over [0, XF] (its shape is undetermined; this is a first guess), the hanging part is
    /// vertical at x = XF with z = u + w·u²/(2EA).
    pub fn position(&self, s: f64) -> (f64, f64) {
        let CatenaryLine {
            length: l,
            weight_per_length: w,
            axial_stiffness: ea,
            ..
        } = self.line;
        let s = s.clamp(0.0, l);
        let h = self.hf;
        match self.profile {
            Profile::Suspended => {
                let stretch_z = (self.va * s + 0.5 * w * s * s) / ea;
                if h == 0.0 {
                    return (0.0, s + stretch_z);
                }
                let q = self.va / h;
                let d = w * s / h;
                let p = q + d;
                let x = h / w * asinh_difference(p, q, d) + h * s / ea;
                let z = h / w * root_difference(p, q, d) + stretch_z;
                (x, z)
            }
            Profile::Touchdown => {
                let lb = self.seabed_length;
                let laid_x = |s: f64| {
                    let s0 = self.zero_tension_length();
                    if s <= s0 {
                        s
                    } else {
                        let t = s - s0;
                        s + (self.ha * t + 0.5 * self.line.seabed_friction * w * t * t) / ea
                    }
                };
                if s <= lb {
                    (laid_x(s), 0.0)
                } else {
                    let u = s - lb;
                    let p = w * u / h;
                    let x = laid_x(lb) + h / w * p.asinh() + h * u / ea;
                    let z = u * p / (1.0f64.hypot(p) + 1.0) + w * u * u / (2.0 * ea);
                    (x, z)
                }
            }
            Profile::Slack => {
                let lb = self.seabed_length;
                if s <= lb {
                    // lb ≥ XF here; lb = 0 only for a vertical line exactly as long as lH.
                    (if lb > 0.0 { self.xf * s / lb } else { 0.0 }, 0.0)
                } else {
                    let u = s - lb;
                    (self.xf, u + w * u * u / (2.0 * ea))
                }
            }
        }
    }

    /// Effective tension at unstretched arc length `s` from the anchor (clamped to [0, L]) [N].
    pub fn tension(&self, s: f64) -> f64 {
        let l = self.line.length;
        let w = self.line.weight_per_length;
        let s = s.clamp(0.0, l);
        match self.profile {
            Profile::Suspended => self.hf.hypot(self.va + w * s),
            Profile::Touchdown | Profile::Slack => {
                let lb = self.seabed_length;
                if s > lb {
                    self.hf.hypot(w * (s - lb))
                } else if self.profile == Profile::Slack {
                    0.0
                } else {
                    let s0 = self.zero_tension_length();
                    if s < s0 {
                        0.0
                    } else {
                        self.ha + self.line.seabed_friction * w * (s - s0)
                    }
                }
            }
        }
    }

    /// Positions of `segments` + 1 nodes evenly spaced in unstretched arc length, anchor first
    /// (at the origin) and fairlead last (at (XF, ZF)): the first guess of a lumped-mass cable.
    pub fn node_positions(&self, segments: usize) -> Vec<(f64, f64)> {
        let n = segments.max(1);
        (0..=n)
            .map(|i| self.position(self.line.length * i as f64 / n as f64))
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The turbine's mooring line: 607 m, 46 kg/m less 20.6 kg/m displaced, EA 3.91e8 N.
    fn turbine_line() -> CatenaryLine {
        CatenaryLine {
            length: 607.0,
            weight_per_length: 249.0,
            axial_stiffness: 3.91e8,
            seabed_friction: 0.0,
        }
    }

    const TURBINE_ZF: f64 = 250.0;

    /// Jonkman's span equations written plainly (no rearrangement), for checking solutions.
    fn spans_by_hand(hf: f64, vf: f64, line: &CatenaryLine) -> (f64, f64) {
        let (l, w, ea, cb) = (
            line.length,
            line.weight_per_length,
            line.axial_stiffness,
            line.seabed_friction,
        );
        if vf >= w * l {
            let va = vf - w * l;
            let x = hf / w * ((vf / hf).asinh() - (va / hf).asinh()) + hf * l / ea;
            let z = hf / w * ((1.0 + (vf / hf).powi(2)).sqrt() - (1.0 + (va / hf).powi(2)).sqrt())
                + (vf * l - w * l * l / 2.0) / ea;
            (x, z)
        } else {
            let lb = l - vf / w;
            let xb = if cb > 0.0 { lb - hf / (cb * w) } else { 0.0 };
            let xb = xb.max(0.0);
            let x = lb + hf / w * (vf / hf).asinh() + hf * l / ea
                - cb * w / (2.0 * ea) * (lb * lb - xb * xb);
            let z = hf / w * ((1.0 + (vf / hf).powi(2)).sqrt() - 1.0) + vf * vf / (2.0 * ea * w);
            (x, z)
        }
    }

    fn assert_reproduces_spans(xf: f64, zf: f64, line: &CatenaryLine, sol: &CatenarySolution) {
        let (x, z) = if sol.profile == Profile::Slack {
            // Vertical hanging part of length VF/w; the laid part must fit under the fairlead.
            let lh = sol.vf / line.weight_per_length;
            assert!(line.length - lh >= xf, "{sol:?}");
            (xf, lh + sol.vf * lh / (2.0 * line.axial_stiffness))
        } else if sol.hf == 0.0 {
            // Vertical and taut: mean tension VA + wL/2 over the whole length.
            let l = line.length;
            let mean = sol.va + 0.5 * line.weight_per_length * l;
            (0.0, l + mean * l / line.axial_stiffness)
        } else {
            spans_by_hand(sol.hf, sol.vf, line)
        };
        // The plain formulas lose (HF/w)·ε·√(1 + (VF/HF)²) to cancellation (it matters only for
        // very taut, very stiff lines), so that much round-off is allowed on top of 1e-9.
        let span = xf.hypot(zf);
        let round_off = 16.0 * f64::EPSILON * sol.hf.hypot(sol.vf) / line.weight_per_length;
        let allowed = 1e-9 * span + round_off;
        assert!(
            (x - xf).abs() <= allowed && (z - zf).abs() <= allowed,
            "XF {xf} → {x}, ZF {zf} → {z} ({sol:?})"
        );
    }

    fn close(a: f64, b: f64, rel: f64) -> bool {
        (a - b).abs() <= rel * a.abs().max(b.abs())
    }

    #[test]
    fn taut_case_reproduces_the_spans() {
        let line = turbine_line();
        // √(560² + 250²) = 613.3 m > 607 m: the line must stretch.
        let sol = solve(560.0, TURBINE_ZF, &line).unwrap();
        assert_eq!(sol.profile, Profile::Suspended);
        assert!(sol.va > 0.0);
        assert_reproduces_spans(560.0, TURBINE_ZF, &line, &sol);
        // The line is taut: the tension stretches it by about the missing length.
        let t_mean = 0.5 * (sol.tension(0.0) + sol.tension(line.length));
        let stretch = t_mean * line.length / line.axial_stiffness;
        assert!(line.length + stretch > 560.0f64.hypot(TURBINE_ZF));
    }

    #[test]
    fn slack_case_reproduces_the_spans() {
        let line = turbine_line();
        // The slack limit is XF = L − lH = 357 m; past it part of the line still rests on the
        // seabed, with tension.
        let sol = solve(450.0, TURBINE_ZF, &line).unwrap();
        assert_eq!(sol.profile, Profile::Touchdown);
        assert!(sol.seabed_length > 0.0 && sol.va == 0.0 && sol.hf > 0.0);
        assert_reproduces_spans(450.0, TURBINE_ZF, &line, &sol);
    }

    #[test]
    fn inelastic_limit_matches_the_textbook_catenary() {
        let (l, w) = (607.0, 249.0);
        let line = CatenaryLine {
            length: l,
            weight_per_length: w,
            axial_stiffness: 1e15,
            seabed_friction: 0.0,
        };
        for (h, v) in [(5e4, 2.0e5), (2e4, 1.6e5), (1.2e5, 3.0e5)] {
            // Inextensible catenary between two points, anchor end at tension (H, V − wL).
            let x = (h / w) * ((v / h).asinh() - ((v - w * l) / h).asinh());
            let z = (h / w)
                * ((1.0 + (v / h).powi(2)).sqrt() - (1.0 + ((v - w * l) / h).powi(2)).sqrt());
            let sol = solve(x, z, &line).unwrap();
            assert_eq!(sol.profile, Profile::Suspended);
            assert!(close(sol.hf, h, 1e-6), "HF {} vs {h}", sol.hf);
            assert!(close(sol.vf, v, 1e-6), "VF {} vs {v}", sol.vf);
            assert!(close(sol.va, v - w * l, 1e-6));
        }
    }

    #[test]
    fn line_mostly_on_the_seabed_hangs_its_suspended_weight() {
        let line = turbine_line();
        let w = line.weight_per_length;
        let hanging = 2.0 * TURBINE_ZF / (1.0 + (1.0 + 2.0 * TURBINE_ZF * w / 3.91e8f64).sqrt());
        // Hanging length by its definition lH + w·lH²/(2EA) = ZF.
        assert!(close(
            hanging + w * hanging * hanging / (2.0 * 3.91e8),
            TURBINE_ZF,
            1e-14
        ));

        // Tiny horizontal span: slack, the fairlead carries the vertical part only.
        let sol = solve(1.0, TURBINE_ZF, &line).unwrap();
        assert_eq!(sol.profile, Profile::Slack);
        assert_eq!(sol.hf, 0.0);
        assert!(close(sol.vf, w * (line.length - sol.seabed_length), 1e-12));
        assert!(close(sol.seabed_length, line.length - hanging, 1e-12));
        assert!(sol.vf < w * TURBINE_ZF);

        // Just past the slack limit Newton takes over and HF grows from zero continuously.
        let limit = line.length - hanging;
        let mut previous = 0.0;
        for excess in [1e-6, 1e-3, 0.1, 1.0, 5.0] {
            let sol = solve(limit + excess, TURBINE_ZF, &line).unwrap();
            assert_eq!(sol.profile, Profile::Touchdown);
            assert!(sol.hf > previous, "HF {} at excess {excess}", sol.hf);
            assert!(sol.hf < 0.05 * w * TURBINE_ZF, "HF {} not small", sol.hf);
            assert!(close(sol.vf, w * (line.length - sol.seabed_length), 1e-12));
            assert!(close(sol.vf, w * hanging, 0.02), "VF {}", sol.vf);
            assert!(sol.seabed_length > 0.5 * line.length);
            assert_reproduces_spans(limit + excess, TURBINE_ZF, &line, &sol);
            previous = sol.hf;
        }
        let sol = solve(limit + 1e-6, TURBINE_ZF, &line).unwrap();
        assert!(close(sol.vf, w * hanging, 1e-5), "VF {}", sol.vf);
    }

    #[test]
    fn forces_balance_the_weight_and_the_friction() {
        for cb in [0.0, 0.3, 5.0] {
            let line = CatenaryLine {
                seabed_friction: cb,
                ..turbine_line()
            };
            let w = line.weight_per_length;
            for xf in [200.0, 450.0, 540.0, 558.0] {
                let sol = solve(xf, TURBINE_ZF, &line).unwrap();
                assert_reproduces_spans(xf, TURBINE_ZF, &line, &sol);
                // Vertical: the fairlead and anchor carry the suspended weight.
                assert!(close(sol.vf - sol.va, w * sol.suspended_length(), 1e-12));
                // Horizontal: the seabed holds back what friction can, at most all of HF.
                let friction = (cb * w * sol.seabed_length).min(sol.hf);
                assert!((sol.hf - sol.ha - friction).abs() <= 1e-12 * sol.hf);
                // End tensions agree with the tension profile.
                assert!(close(sol.tension(line.length), sol.hf.hypot(sol.vf), 1e-12));
                assert!(close(sol.tension(0.0), sol.ha.hypot(sol.va), 1e-12) || sol.ha == 0.0);
                // The shape's slope at the fairlead is the tension's direction VF/HF.
                let ds = 1e-4;
                let (x1, z1) = sol.position(line.length - ds);
                let (x2, z2) = sol.position(line.length);
                if sol.hf > 0.0 {
                    assert!(close((z2 - z1) / (x2 - x1), sol.vf / sol.hf, 1e-5));
                } else {
                    assert_eq!(x1, x2);
                }
                assert!(close(x2, xf, 1e-9) && close(z2, TURBINE_ZF, 1e-9));
            }
        }
    }

    #[test]
    fn friction_releases_the_anchor() {
        let line = CatenaryLine {
            seabed_friction: 1.0,
            ..turbine_line()
        };
        let w = line.weight_per_length;
        // Much line on the seabed: friction takes all of HF before the anchor.
        let sol = solve(400.0, TURBINE_ZF, &line).unwrap();
        assert_eq!(sol.profile, Profile::Touchdown);
        assert!(w * sol.seabed_length > sol.hf);
        assert_eq!(sol.ha, 0.0);
        assert_eq!(sol.tension(0.0), 0.0);
        assert_reproduces_spans(400.0, TURBINE_ZF, &line, &sol);
        // Friction shortens the laid part's stretch, so HF is larger than without it.
        let frictionless = solve(400.0, TURBINE_ZF, &turbine_line()).unwrap();
        assert!(sol.hf > frictionless.hf);
        assert!(sol.touchdown_x < frictionless.touchdown_x);
    }

    #[test]
    fn turbine_line_over_its_range_of_spans() {
        let line = turbine_line();
        let mut previous: Option<CatenarySolution> = None;
        eprintln!("  XF [m]      HF [N]         VF [N]      LB [m]   x_TD [m]   VA [N]   profile");
        for i in 0..=46 {
            let xf = 100.0 + 10.0 * i as f64;
            let sol = solve(xf, TURBINE_ZF, &line).unwrap();
            assert_reproduces_spans(xf, TURBINE_ZF, &line, &sol);
            if i % 5 == 0 || xf >= 520.0 {
                eprintln!(
                    "{xf:7.1} {:13.3} {:13.3} {:9.3} {:9.3} {:10.3} {:?}",
                    sol.hf, sol.vf, sol.seabed_length, sol.touchdown_x, sol.va, sol.profile
                );
            }
            if let Some(p) = previous {
                // HF is zero up to the slack limit, then grows.
                if sol.profile == Profile::Slack {
                    assert_eq!(sol.hf, 0.0);
                } else {
                    assert!(sol.hf > p.hf, "HF not increasing at XF = {xf}");
                }
                assert!(sol.vf >= p.vf, "VF not increasing at XF = {xf}");
                assert!(sol.seabed_length <= p.seabed_length);
            }
            previous = Some(sol);
        }
        let last = previous.unwrap();
        assert_eq!(last.profile, Profile::Suspended);
        assert_eq!(
            solve(100.0, TURBINE_ZF, &line).unwrap().profile,
            Profile::Slack
        );
        assert_eq!(
            solve(400.0, TURBINE_ZF, &line).unwrap().profile,
            Profile::Touchdown
        );
    }

    #[test]
    fn node_positions_run_from_the_anchor_to_the_fairlead() {
        let line = CatenaryLine {
            seabed_friction: 0.5,
            ..turbine_line()
        };
        for xf in [0.0, 50.0, 300.0, 500.0, 560.0] {
            let sol = solve(xf, TURBINE_ZF, &line).unwrap();
            let nodes = sol.node_positions(40);
            assert_eq!(nodes.len(), 41);
            assert_eq!(nodes[0], (0.0, 0.0));
            let (x, z) = nodes[40];
            assert!((x - xf).abs() <= 1e-9 * TURBINE_ZF, "x {x} vs {xf}");
            assert!((z - TURBINE_ZF).abs() <= 1e-9 * TURBINE_ZF, "z {z}");
            for pair in nodes.windows(2) {
                assert!(pair[1].0 >= pair[0].0 && pair[1].1 >= pair[0].1);
            }
            if sol.profile != Profile::Slack {
                // The shape's stretched length is L + ∫T/EA ds of the tension profile.
                let n = 20_000;
                let fine = sol.node_positions(n);
                let polyline: f64 = fine
                    .windows(2)
                    .map(|p| (p[1].0 - p[0].0).hypot(p[1].1 - p[0].1))
                    .sum();
                let ds = line.length / n as f64;
                let stretch: f64 = (0..n)
                    .map(|i| sol.tension((i as f64 + 0.5) * ds) * ds / line.axial_stiffness)
                    .sum();
                assert!(stretch > 0.0);
                assert!(
                    (polyline - line.length - stretch).abs() <= 1e-3 * stretch,
                    "polyline {polyline} vs {} + {stretch}",
                    line.length
                );
            }
            if sol.profile == Profile::Touchdown {
                let (x_td, z_td) = sol.position(sol.seabed_length);
                assert_eq!((x_td, z_td), (sol.touchdown_x, 0.0));
                assert!(sol.touchdown_x < xf);
            }
        }
    }

    #[test]
    fn vertical_lines_are_closed_form() {
        let line = turbine_line();
        let w = line.weight_per_length;
        // Slack: L > ZF.
        let sol = solve(0.0, TURBINE_ZF, &line).unwrap();
        assert_eq!(sol.profile, Profile::Slack);
        assert!(close(sol.position(line.length).1, TURBINE_ZF, 1e-12));
        // Taut: 607 m stretched to 620 m.
        let sol = solve(0.0, 620.0, &line).unwrap();
        assert_eq!(sol.profile, Profile::Suspended);
        let mean_tension = sol.va + 0.5 * w * line.length;
        assert!(close(
            line.length * (1.0 + mean_tension / line.axial_stiffness),
            620.0,
            1e-12
        ));
        assert!(close(sol.position(line.length).1, 620.0, 1e-12));
        // A nearly vertical taut line goes to the same tensions through Newton.
        let near = solve(1e-3, 620.0, &line).unwrap();
        assert!(near.iterations > 0);
        assert!(close(near.vf, sol.vf, 1e-6) && near.hf < 1e-3 * sol.vf);
    }

    #[test]
    fn converges_over_a_wide_range_of_lines() {
        let mut count = 0;
        for &ea in &[1e5f64, 1e7, 3.91e8, 1e11, 1e15] {
            for &cb in &[0.0f64, 1.0] {
                for &zf in &[1.0f64, 50.0, 250.0, 1000.0] {
                    for &l in &[100.0f64, 607.0, 2000.0] {
                        // From the slack limit to 3 % beyond the straight line (or to a
                        // span of L/2 when L < ZF and the line must stretch to reach).
                        let w = 249.0;
                        let hanging = 2.0 * zf / (1.0 + (1.0 + 2.0 * zf * w / ea).sqrt());
                        let x0 = (l - hanging).max(0.0);
                        let x1 = if l > zf {
                            1.03 * (l * l - zf * zf).sqrt()
                        } else {
                            0.5 * l
                        };
                        for k in 0..=24 {
                            let xf = x0 + (x1 - x0) * k as f64 / 24.0;
                            let d = xf.hypot(zf);
                            let line = CatenaryLine {
                                length: l,
                                weight_per_length: w,
                                axial_stiffness: ea,
                                seabed_friction: cb,
                            };
                            let sol = solve(xf, zf, &line).unwrap_or_else(|e| panic!("{e}"));
                            if sol.profile != Profile::Slack {
                                assert_reproduces_spans(xf, zf, &line, &sol);
                            }
                            let (x, z) = sol.position(l);
                            assert!((x - xf).abs() <= 1e-9 * d && (z - zf).abs() <= 1e-9 * d);
                            // Warm start from the answer converges at once.
                            let warm =
                                solve_with_guess(xf, zf, &line, Some((sol.hf, sol.vf))).unwrap();
                            assert!(warm.iterations <= 1, "{warm:?}");
                            count += 1;
                            // ... and from a poor guess it still converges.
                            let poor = solve_with_guess(xf, zf, &line, Some((1.0, 1e9))).unwrap();
                            assert!(
                                close(poor.hf, sol.hf, 1e-6)
                                    || (poor.hf - sol.hf).abs() < 1e-6 * sol.vf
                            );
                            assert!(close(poor.vf, sol.vf, 1e-6));
                        }
                    }
                }
            }
        }
        assert!(count > 1000);
    }

    #[test]
    fn jacobian_matches_finite_differences() {
        // Points in each branch: suspended, contact without friction, contact with friction
        // reaching the anchor (xB < 0) and stopping short of it (xB > 0).
        let cases = [
            (0.0, 2e5, 5e4),
            (0.0, 9e4, 3e4),
            (0.3, 9e4, 3e4),
            (2.0, 6e4, 1e4),
        ];
        for (cb, v, h) in cases {
            let line = CatenaryLine {
                seabed_friction: cb,
                ..turbine_line()
            };
            let eq = Equations {
                xf: 400.0,
                zf: TURBINE_ZF,
                line,
            };
            let (_, j) = eq.evaluate(h, v);
            for (col, (dh, dv)) in [(1e-3 * h, 0.0), (0.0, 1e-3 * v)].into_iter().enumerate() {
                let (rp, _) = eq.evaluate(h + dh, v + dv);
                let (rm, _) = eq.evaluate(h - dh, v - dv);
                let step = dh + dv;
                for row in 0..2 {
                    let fd = (rp[row] - rm[row]) / (2.0 * step);
                    assert!(
                        (j[row][col] - fd).abs() <= 1e-5 * (j[row][col].abs() + fd.abs()) + 1e-12,
                        "CB {cb}, HF {h}, VF {v}: J[{row}][{col}] = {} vs {fd}",
                        j[row][col]
                    );
                }
            }
        }
    }

    #[test]
    fn impossible_inputs_are_errors() {
        let line = turbine_line();
        let bad = |xf: f64, zf: f64, line: CatenaryLine, word: &str| {
            let e = solve(xf, zf, &line).unwrap_err();
            assert!(e.contains(word), "{e}");
        };
        bad(f64::NAN, 250.0, line, "XF");
        bad(-1.0, 250.0, line, "XF");
        bad(100.0, 0.0, line, "ZF");
        bad(100.0, -5.0, line, "ZF");
        bad(100.0, f64::INFINITY, line, "ZF");
        bad(
            100.0,
            250.0,
            CatenaryLine {
                length: 0.0,
                ..line
            },
            "L",
        );
        bad(
            100.0,
            250.0,
            CatenaryLine {
                weight_per_length: -1.0,
                ..line
            },
            "w",
        );
        bad(
            100.0,
            250.0,
            CatenaryLine {
                axial_stiffness: 0.0,
                ..line
            },
            "EA",
        );
        bad(
            100.0,
            250.0,
            CatenaryLine {
                seabed_friction: -0.1,
                ..line
            },
            "CB",
        );
        bad(
            100.0,
            250.0,
            CatenaryLine {
                seabed_friction: f64::NAN,
                ..line
            },
            "CB",
        );
        // A line far shorter than the span is elastic, hence possible: just very taut.
        let sol = solve(1000.0, 250.0, &line).unwrap();
        assert!(sol.hf > 0.5 * line.axial_stiffness);
    }
}
