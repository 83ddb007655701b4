"""A generator torque law that holds a rotor at a commanded tip-speed ratio.

The law of both worked examples: the FMPy master loop of examples/tsr_controller.py calls it, and
the controller FMU of examples/ssp/ (built with pythonfmu) ships this file and calls it, so both
run the same law. Plain Python without imports from outside the standard library, because the
controller FMU imports it inside whatever interpreter loads that FMU.

Torque = K w|w| + kp e + ki (integral of e), e = w - lambda_c U / R: the FMU's internal law K w^2
as the feed-forward (exact at its own ratio, about 9.7) and a PI on the speed error that moves the
rotor to the commanded ratio and, through the integral, supplies the torque the feed-forward
misses there.
"""

import math

# The FMU's built-in design, designs/seed.toml: [water] density, [rotor] tip_radius and inertia,
# and the design point (Cp,max, design ratio) its [generator] gain is computed from. A run with
# another design file or design parameters needs these changed to match.
WATER_DENSITY = 1030.0  # kg/m^3
TIP_RADIUS = 10.0  # m
ROTOR_INERTIA = 1.87e5  # kg m^2, each rotor
CP_MAX = 0.55
TSR_DESIGN = 10.14
# The internal law's gain K = rho pi R^5 Cp,max / (2 lambda*^3): 85 350 N m s^2.
GAIN = 0.5 * WATER_DENSITY * math.pi * TIP_RADIUS**5 * CP_MAX / TSR_DESIGN**3

# The ratio of the Cp peak of the rotor's BEM (docs/physics.md: 0.507 at 8), the examples' default.
PEAK_RATIO = 8.0

# The gains place the poles of the linearised spin, J s dw = -(D + kp) dw - ki dw / s, where
# D = 2 K w - dQ/dw is the damping that the feed-forward and the rotor's own torque Q already give.
# At ratio 8 in 1.6 m/s, 2 K w = 2.2e5 N m s and the steady BEM's torques at ratios 7 and 9
# (examples/bem_curve.rs) give -dQ/dw = 1.8e5 N m s, so D = 4.0e5 (3.0e5 at ratio 7, 4.8e5 at 12).
# Both poles at -1.4 rad/s (critical damping): a change of ratio settles within 1 % in 4 s, with
# the loop far below a 0.1 s step's Nyquist rate (31 rad/s), so the step's hold and the step of
# delay that an SSP master adds cost little (gains of 1e6 make the SSP runs ring).
ROTOR_DAMPING = 4.0e5  # N m s, D at ratio 8
POLE = 1.4  # rad/s
KP = 2.0 * POLE * ROTOR_INERTIA - ROTOR_DAMPING  # N m s/rad: 1.24e5
KI = POLE**2 * ROTOR_INERTIA  # N m/rad: 3.67e5


class TipSpeedRatioLaw:
    """One rotor's torque law; keeps the integral of its speed error."""

    def __init__(self, ratio: float):
        self.ratio = ratio
        self.integral = 0.0

    def reference_speed(self, hub_flow_speed: float) -> float:
        """Rotor speed [rad/s] at the commanded ratio in the current at the hub [m/s]."""
        return self.ratio * hub_flow_speed / TIP_RADIUS

    def torque(self, rotor_speed: float, hub_flow_speed: float, step: float) -> float:
        """Generator torque [N m], positive braking, to hold over the next step [s]."""
        error = rotor_speed - self.reference_speed(hub_flow_speed)
        self.integral += error * step
        # w|w| rather than w^2, as tests/coupling.rs applies the internal law: braking either way.
        return GAIN * rotor_speed * abs(rotor_speed) + KP * error + KI * self.integral
