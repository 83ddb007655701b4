"""Generate data/wing_polar.csv, the lift, drag and moment polar of the turbine's main wing.

The wing (seed paper, Mokari et al.) has two 15 m spans of 5 m chord and 0.6 m thickness (12 %),
rigidly mounted at +4 deg static pitch: span 30 m, area 150 m^2, aspect ratio AR = 30^2/150 = 6.

Section: NACA 4412. The paper gives only "12 % thick"; a cambered section is chosen over the
symmetric NACA 0012 because the paper mounts the wing at a fixed +4 deg as the angle of best
lift-to-drag ratio, and that holds for the 4412: at this Reynolds number NeuralFoil puts the
section's maximum L/D (about 165) at +4 ... +4.5 deg, while a 0012's best L/D lies near +10 deg.
The 4412 also gives lift (CL ~ 0.5) at zero incidence, which is what a rigidly pitched lifting
wing is for. The paper's "stalls beyond about +15 deg" is met too: the section's lift keeps
rising, ever more slowly, up to its maximum at +19 deg (trailing-edge stall, typical of the 4412).
The finite wing stalls later, at about +25.7 deg, by the induced angle CL_max/(pi e AR) = 6.7 deg.

Steps, all deterministic:

1. Section polar. NeuralFoil (PyPI `neuralfoil`, the XFoil-trained network of P. Sharpe, MIT),
   model_size "xxxlarge" (its most accurate model against XFoil), n_crit = 9 (the standard
   e^9 free-transition value, an average-turbulence free stream), free transition on both
   sides, alpha = -20 ... +25 deg in 0.5 deg steps. The NACA 4-digit coordinates are made by
   AeroSandbox's analytic generator (AeroSandbox is a required dependency of NeuralFoil anyway).
   Reynolds number Re = V c / nu at the 1.6 m/s design current: c = 5.0 m and
   nu = 1.05e-6 m^2/s for seawater at 20 deg C and 35 g/kg: mu = 1.0766e-3 Pa s from the
   seawater viscosity correlation of Sharqawy, Lienhard & Zubair (2010, Desalination and Water
   Treatment 16, eq. 22) over rho = 1024.76 kg/m^3 (UNESCO EOS-80) gives nu = 1.0506e-6 m^2/s
   (ITTC Recommended Procedure 7.5-02-01-03, "Fresh Water and Seawater Properties", tabulates
   the same properties from these sources). Re = 1.6 * 5.0 / 1.05e-6 = 7.62e6. The design range
   1.0 ... 2.2 m/s spans Re = 4.8e6 ... 1.05e7; the polar changes little with Re here: between
   7.0e6 and 7.62e6 CL differs by at most 0.012 and CD by 3.1 % over -18 ... +19 deg (0.027
   and 6.9 % at the negative stall, -19.5 deg).

2. Reliable range. XFoil (and so NeuralFoil) is trustworthy up to the lift maximum; past it the
   separated flow is beyond its boundary-layer model. The data are kept from the negative-side CL
   minimum to the positive-side CL maximum (found on the 0.5 deg grid); beyond these "stall
   points" the Viterna extension takes over. NeuralFoil's own analysis_confidence stays above
   0.94 over the whole -20 ... +25 range, so it does not discriminate and is not used.

3. Finite span, attached range. Prandtl lifting line for AR = 6 with span efficiency e = 0.9
   (a rectangular, untwisted planform of this aspect ratio has e ~ 0.9 - 0.95; 0.9 is the usual
   conservative value). A section at effective angle alpha_eff carries CL(alpha_eff); the wing's
   geometric angle is alpha = alpha_eff + CL/(pi e AR) and its drag is CD + CL^2/(pi e AR). The
   lift-curve slope becomes a = a0/(1 + a0/(pi e AR)); CM (about the quarter chord) is the
   section's. The corrected points are resampled onto the output grid by linear interpolation.

4. Post-stall, 0 ... +-180 deg: Viterna-Corrigan as in NREL AirfoilPrep
   (WISDEM AirfoilPreppy, Polar.extrapolate):
       CD,max = 1.11 + 0.018 AR = 1.218
       CL = CD,max/2 sin(2a) + A2 cos^2(a)/sin(a),     CD = CD,max sin^2(a) + B2 cos(a)
       A2 = (CL_s - CD,max sin(a_s) cos(a_s)) sin(a_s)/cos^2(a_s)
       B2 = (CD_s - CD,max sin^2(a_s))/cos(a_s)
   matched to the finite-wing values (CL_s, CD_s incl. induced drag) at the finite-wing stall
   angle a_s, separately on the positive and on the negative side (the negative side uses the
   same formulas with |alpha| and the sign of CL reflected), so both ends of the data join
   continuously. Viterna-Corrigan's method is itself a finite-wing model (CD,max depends on AR),
   so no further lifting-line correction is applied past stall: the induced drag and angle at the
   stall point are carried in by the match. The rear half (|alpha| > 90 deg, flow from the
   trailing edge) is AirfoilPrep's reflection of the positive-side curve: CL = -0.7 CL_V(180-a)
   down to 180 - a_s, then linear to 0 at 180; CD = CD_V(180 - a); mirrored for negative angles.
   So CL = 0 and CD = CD,max at +-90 deg, and the values at -180 and +180 are equal.

5. Post-stall moment. Viterna gives no CM; here CM = -CN (x_cp - 1/4) with the normal force
   CN = CL cos(a) + CD sin(a) and a centre of pressure x_cp (fraction of chord) moving linearly
   from the value that matches the section CM at the stall point to 1/2 at +-90 deg and to 3/4 at
   +-180 deg (the reversed section's quarter chord), which makes CM continuous and zero at +-180.

Output: alpha_deg,cl,cd,cm from -180 to +180 deg in uniform 0.5 deg steps (721 rows, uniform so
that a lookup is a direct index), fixed 6-decimal formatting so reruns give an identical file.
alpha is the wing's geometric angle of attack; coefficients use the planform area 150 m^2 and the
chord 5 m; CM is about the quarter chord, positive nose up.

Regenerate:  .venv/bin/python python/tools/make_wing_polar.py
(or --output PATH to write elsewhere; python/tests/test_wing_polar.py checks the two agree).
"""

from __future__ import annotations

import argparse
import math
import sys
from dataclasses import dataclass
from importlib.metadata import version
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[2]
DEFAULT_OUTPUT = ROOT / "data" / "wing_polar.csv"

# Wing geometry (seed paper).
CHORD_M = 5.0
SPAN_M = 30.0
AREA_M2 = 150.0
ASPECT_RATIO = SPAN_M**2 / AREA_M2  # 6.0
SECTION = "naca4412"

# Flow: 1.6 m/s design current, seawater at 20 deg C (see the docstring for the source of nu).
DESIGN_SPEED_M_S = 1.6
NU_SEAWATER_M2_S = 1.05e-6
REYNOLDS = DESIGN_SPEED_M_S * CHORD_M / NU_SEAWATER_M2_S  # 7.62e6

# NeuralFoil settings.
MODEL_SIZE = "xxxlarge"
N_CRIT = 9.0
ALPHA_SECTION_DEG = np.arange(-40, 51) * 0.5  # -20 ... +25 deg, 0.5 deg steps

# Finite span and post-stall.
SPAN_EFFICIENCY = 0.9
PI_E_AR = math.pi * SPAN_EFFICIENCY * ASPECT_RATIO
CD_MAX = 1.11 + 0.018 * ASPECT_RATIO  # 1.218
CL_ADJ_REAR = 0.7  # AirfoilPrep's lift factor for the reversed-flow half

# Output grid: -180 ... +180 deg, 0.5 deg.
STEP_DEG = 0.5
ALPHA_OUT_DEG = np.arange(-360, 361) * STEP_DEG
DECIMALS = 6

REGENERATE = ".venv/bin/python python/tools/make_wing_polar.py"


@dataclass(frozen=True)
class SectionPolar:
    """NeuralFoil's 2-D polar of the section."""

    alpha_deg: np.ndarray
    cl: np.ndarray
    cd: np.ndarray
    cm: np.ndarray
    confidence: np.ndarray


def section_polar() -> SectionPolar:
    """The 2-D section polar from NeuralFoil at the design Reynolds number."""
    import aerosandbox as asb
    import neuralfoil as nf

    airfoil = asb.Airfoil(SECTION)
    aero = nf.get_aero_from_airfoil(
        airfoil=airfoil,
        alpha=ALPHA_SECTION_DEG,
        Re=REYNOLDS,
        n_crit=N_CRIT,
        xtr_upper=1.0,
        xtr_lower=1.0,
        model_size=MODEL_SIZE,
    )
    return SectionPolar(
        alpha_deg=ALPHA_SECTION_DEG.copy(),
        cl=np.asarray(aero["CL"], dtype=float),
        cd=np.asarray(aero["CD"], dtype=float),
        cm=np.asarray(aero["CM"], dtype=float),
        confidence=np.asarray(aero["analysis_confidence"], dtype=float),
    )


def stall_indices(section: SectionPolar) -> tuple[int, int]:
    """Indices of the negative-side CL minimum and the positive-side CL maximum.

    Raises if either lies on the end of the computed range: then the range does not contain the
    stall and must be widened.
    """
    a, cl = section.alpha_deg, section.cl
    neg = np.flatnonzero(a < 0.0)
    pos = np.flatnonzero(a > 0.0)
    i_neg = int(neg[np.argmin(cl[neg])])
    i_pos = int(pos[np.argmax(cl[pos])])
    if i_neg == 0 or i_pos == len(a) - 1:
        raise RuntimeError(
            f"stall not inside the computed range: CL extremes at {a[i_neg]} and {a[i_pos]} deg"
        )
    return i_neg, i_pos


def section_lift_slope_per_rad(section: SectionPolar, half_width_deg: float = 2.0) -> float:
    """Least-squares 2-D lift slope a0 over [-half_width, +half_width] deg."""
    sel = np.abs(section.alpha_deg) <= half_width_deg + 1e-9
    slope_per_deg = np.polyfit(section.alpha_deg[sel], section.cl[sel], 1)[0]
    return float(slope_per_deg * 180.0 / math.pi)


@dataclass(frozen=True)
class Viterna:
    """Viterna-Corrigan post-stall curve matched at (alpha_s, CL_s, CD_s), alpha_s > 0."""

    alpha_s: float  # rad
    cl_s: float
    cd_s: float
    cd_max: float = CD_MAX

    @property
    def a2(self) -> float:
        s, c = math.sin(self.alpha_s), math.cos(self.alpha_s)
        return (self.cl_s - self.cd_max * s * c) * s / c**2

    @property
    def b2(self) -> float:
        s, c = math.sin(self.alpha_s), math.cos(self.alpha_s)
        return (self.cd_s - self.cd_max * s * s) / c

    def cl(self, alpha: np.ndarray) -> np.ndarray:
        """Lift for alpha in (0, pi/2] rad."""
        return self.cd_max / 2.0 * np.sin(2.0 * alpha) + self.a2 * np.cos(alpha) ** 2 / np.sin(alpha)

    def cd(self, alpha: np.ndarray) -> np.ndarray:
        """Drag for alpha in [0, pi/2] rad."""
        return self.cd_max * np.sin(alpha) ** 2 + self.b2 * np.cos(alpha)


@dataclass(frozen=True)
class WingPolar:
    alpha_deg: np.ndarray
    cl: np.ndarray
    cd: np.ndarray
    cm: np.ndarray
    section: SectionPolar
    i_stall_neg: int
    i_stall_pos: int
    alpha_stall_neg_deg: float  # finite-wing (geometric) stall angles
    alpha_stall_pos_deg: float


def finite_wing_polar(section: SectionPolar) -> WingPolar:
    """Lifting-line attached range, Viterna beyond, on the uniform output grid."""
    i_neg, i_pos = stall_indices(section)
    keep = slice(i_neg, i_pos + 1)
    cl2 = section.cl[keep]
    cd2 = section.cd[keep]
    cm2 = section.cm[keep]
    alpha_eff = np.radians(section.alpha_deg[keep])

    # Lifting line: geometric angle and drag of the wing whose sections sit at alpha_eff.
    alpha3 = alpha_eff + cl2 / PI_E_AR
    cd3 = cd2 + cl2**2 / PI_E_AR
    if not np.all(np.diff(alpha3) > 0.0):
        raise RuntimeError("finite-wing angles are not increasing; lift slope below -pi e AR")
    a_lo, a_hi = float(alpha3[0]), float(alpha3[-1])

    pos = Viterna(alpha_s=a_hi, cl_s=float(cl2[-1]), cd_s=float(cd3[-1]))
    neg = Viterna(alpha_s=-a_lo, cl_s=-float(cl2[0]), cd_s=float(cd3[0]))

    alpha = np.radians(ALPHA_OUT_DEG)
    cl = np.empty_like(alpha)
    cd = np.empty_like(alpha)
    cm = np.full_like(alpha, np.nan)
    half_pi = math.pi / 2.0

    attached = (alpha >= a_lo) & (alpha <= a_hi)
    cl[attached] = np.interp(alpha[attached], alpha3, cl2)
    cd[attached] = np.interp(alpha[attached], alpha3, cd3)
    cm[attached] = np.interp(alpha[attached], alpha3, cm2)

    # Front quadrants past stall.
    m = (alpha > a_hi) & (alpha <= half_pi)
    cl[m], cd[m] = pos.cl(alpha[m]), pos.cd(alpha[m])
    m = (alpha < a_lo) & (alpha >= -half_pi)
    cl[m], cd[m] = -neg.cl(-alpha[m]), neg.cd(-alpha[m])

    # Rear half: the positive-side curve reflected (AirfoilPrep).
    m = alpha > half_pi
    theta = math.pi - alpha[m]  # in [0, pi/2)
    cl[m] = np.where(
        theta >= a_hi,
        -CL_ADJ_REAR * pos.cl(np.maximum(theta, a_hi)),
        -CL_ADJ_REAR * pos.cl_s * theta / a_hi,
    )
    cd[m] = pos.cd(theta)
    m = alpha < -half_pi
    theta = math.pi + alpha[m]
    cl[m] = np.where(
        theta >= a_hi,
        CL_ADJ_REAR * pos.cl(np.maximum(theta, a_hi)),
        CL_ADJ_REAR * pos.cl_s * theta / a_hi,
    )
    cd[m] = pos.cd(theta)

    # Moment past stall: centre-of-pressure model, matched to the section CM at each stall point.
    cn = cl * np.cos(alpha) + cd * np.sin(alpha)
    cn_hi = float(cl2[-1] * math.cos(a_hi) + cd3[-1] * math.sin(a_hi))
    cn_lo = float(cl2[0] * math.cos(a_lo) + cd3[0] * math.sin(a_lo))
    d_hi = -float(cm2[-1]) / cn_hi  # x_cp - 1/4 at the stall points
    d_lo = -float(cm2[0]) / cn_lo
    abs_a = np.abs(alpha)
    d = np.where(
        abs_a > half_pi,
        0.25 + 0.25 * (abs_a - half_pi) / half_pi,
        np.where(
            alpha > 0.0,
            d_hi + (0.25 - d_hi) * (alpha - a_hi) / (half_pi - a_hi),
            d_lo + (0.25 - d_lo) * (-alpha + a_lo) / (half_pi + a_lo),
        ),
    )
    post = ~attached
    cm[post] = -cn[post] * d[post]

    # Periodic by construction; make the two ends bit-identical.
    cl[0], cd[0], cm[0] = cl[-1], cd[-1], cm[-1]
    if not (np.all(np.isfinite(cl)) and np.all(np.isfinite(cd)) and np.all(np.isfinite(cm))):
        raise RuntimeError("non-finite value in the polar")
    if np.any(cd <= 0.0):
        raise RuntimeError("non-positive drag in the polar")

    return WingPolar(
        alpha_deg=ALPHA_OUT_DEG.copy(),
        cl=cl,
        cd=cd,
        cm=cm,
        section=section,
        i_stall_neg=i_neg,
        i_stall_pos=i_pos,
        alpha_stall_neg_deg=math.degrees(a_lo),
        alpha_stall_pos_deg=math.degrees(a_hi),
    )


def _fmt(x: float) -> str:
    v = round(float(x), DECIMALS)
    if v == 0.0:
        v = 0.0  # no "-0.000000"
    return f"{v:.{DECIMALS}f}"


def render_csv(wing: WingPolar) -> str:
    s = wing.section
    i_n, i_p = wing.i_stall_neg, wing.i_stall_pos
    a0 = section_lift_slope_per_rad(s)
    a3 = a0 / (1.0 + a0 / PI_E_AR)
    header = [
        "Main-wing polar of the moored dual-rotor ocean current turbine (finite wing, AR 6).",
        f"Source: python/tools/make_wing_polar.py; section by NeuralFoil {version('neuralfoil')} "
        f"(model_size {MODEL_SIZE}, n_crit {N_CRIT:g}, free transition) on AeroSandbox "
        f"{version('aerosandbox')} NACA 4-digit coordinates.",
        f"Section NACA 4412 (12 % thick, 4 % camber), chord {CHORD_M:g} m, span {SPAN_M:g} m, "
        f"area {AREA_M2:g} m^2.",
        f"Re = {REYNOLDS:.4g} = V c / nu, V = {DESIGN_SPEED_M_S:g} m/s (design current), "
        f"c = {CHORD_M:g} m, nu = {NU_SEAWATER_M2_S:.3g} m^2/s (seawater 20 C, 35 g/kg, Sharqawy et al. 2010).",
        f"Section data -20..+25 deg step 0.5 deg, kept from its CL minimum "
        f"({s.alpha_deg[i_n]:g} deg, CL {s.cl[i_n]:.4f}) to its CL maximum "
        f"({s.alpha_deg[i_p]:g} deg, CL {s.cl[i_p]:.4f}); 2-D slope a0 = {a0:.3f} /rad.",
        f"Finite span (lifting line), attached range: AR = {ASPECT_RATIO:g}, e = {SPAN_EFFICIENCY:g}, "
        f"alpha = alpha_eff + CL/(pi e AR), CD = CD_2D + CL^2/(pi e AR); "
        f"a = a0/(1 + a0/(pi e AR)) = {a3:.3f} /rad.",
        f"Post-stall: Viterna-Corrigan (AirfoilPrep), CDmax = 1.11 + 0.018 AR = {CD_MAX:.3f}, matched "
        f"at the wing's stall angles {wing.alpha_stall_neg_deg:.3f} and "
        f"{wing.alpha_stall_pos_deg:.3f} deg; rear half reflected with CL factor {CL_ADJ_REAR:g}.",
        "Post-stall CM = -CN (x_cp - 1/4), x_cp linear from the stall match to 1/2 at +-90 deg "
        "and 3/4 at +-180 deg.",
        "alpha_deg: geometric angle of attack of the wing [deg]; cl, cd on the planform area; "
        "cm about the quarter chord, nose up positive.",
        f"Regenerate: {REGENERATE}",
    ]
    lines = [f"# {h}" for h in header]
    lines.append("alpha_deg,cl,cd,cm")
    for a, cl, cd, cm in zip(wing.alpha_deg, wing.cl, wing.cd, wing.cm):
        lines.append(f"{a:.1f},{_fmt(cl)},{_fmt(cd)},{_fmt(cm)}")
    return "\n".join(lines) + "\n"


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument(
        "--output", type=Path, default=DEFAULT_OUTPUT, help=f"CSV to write (default {DEFAULT_OUTPUT})"
    )
    args = parser.parse_args(argv)
    wing = finite_wing_polar(section_polar())
    text = render_csv(wing)
    args.output.parent.mkdir(parents=True, exist_ok=True)
    args.output.write_text(text, encoding="utf-8", newline="\n")
    print(f"wrote {args.output} ({len(wing.alpha_deg)} rows)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
