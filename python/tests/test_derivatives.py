"""Smooth coupling through the packaged FMU (canInterpolateInputs, maxOutputDerivativeOrder 1).

fmi2SetRealInputDerivatives ramps a continuous input across the next fmi2DoStep, each solver
sub-step taking the ramp's value at its middle; fmi2GetRealOutputDerivatives gives the first
time derivatives of the outputs the manual lists. Checked here as a coupling master uses them:
the issue's ramp of flow_speed from 1.6 to 1.8 m/s over 60 s in 1 s steps against the same ramp
set in 0.01 s steps, the derivatives against central differences of the outputs, and every bad
call refused with fmi2Error, a message for the instance, and nothing changed.
"""

import numpy as np
import pytest
from fmpy.fmi1 import FMICallException

from conftest import expect_error

WATCHED = ["depth", "pitch", "power", "cable_tension_top", "cable_tension_anchor", "rotor_speed_1"]


def start(new_slave, vr, name, reals=None):
    slave = new_slave(name)
    slave.setupExperiment(startTime=0.0)
    for key, value in (reals or {}).items():
        slave.setReal([vr[key]], [value])
    slave.enterInitializationMode()
    slave.exitInitializationMode()
    return slave


def test_the_model_description_declares_both(model_description):
    cs = model_description.coSimulation
    assert cs.canInterpolateInputs
    assert cs.maxOutputDerivativeOrder == 1


def test_a_ramp_through_derivatives_is_the_ramp_through_fine_steps(new_slave, vr):
    """flow_speed 1.6 -> 1.8 m/s over 60 s: 1 s steps with its derivative set before each,
    against 0.01 s steps each with the ramp's value at its middle set (the ramp's mean over the
    step, as each of the derivative's sub-steps takes it), and against 1 s steps holding the
    ramp's value at each step's start (a master without derivatives). All three take
    solver_step 0.01 s, so that they take the same sub-steps and differ only in how the input
    reaches them: the fine steps' fmi2SetReal is a jump to the model, after which the rotors'
    loads are evaluated anew instead of extrapolated. The derivative's run agrees with the fine
    steps to within 1e-3 of each watched output's change over the run (measured: 8.6e-5 for
    the tensions to 2.7e-4 for the depth); holding the input misses by 8.8e-3 to 1.6e-2, 53 to
    103 times more (asserted: 20 times)."""
    solver = {"solver_step": 0.01}
    u0, u1, duration = 1.6, 1.8, 60.0
    rate = (u1 - u0) / duration
    refs = [vr[n] for n in WATCHED]
    ramped, fine, held = (start(new_slave, vr, name, solver) for name in ("ramped", "fine", "held"))
    assert ramped.getReal([vr["flow_speed"]])[0] == u0
    start_values = np.array(fine.getReal(refs))
    worst_ramped = np.zeros(len(WATCHED))
    worst_held = np.zeros(len(WATCHED))
    change = np.zeros(len(WATCHED))
    for s in range(round(duration)):
        t = float(s)
        ramped.setRealInputDerivatives([vr["flow_speed"]], [1], [rate])
        ramped.doStep(currentCommunicationPoint=t, communicationStepSize=1.0)
        held.setReal([vr["flow_speed"]], [u0 + rate * t])
        held.doStep(currentCommunicationPoint=t, communicationStepSize=1.0)
        for k in range(100):
            tk = t + k * 0.01
            fine.setReal([vr["flow_speed"]], [u0 + rate * (tk + 0.005)])
            fine.doStep(currentCommunicationPoint=tk, communicationStepSize=0.01)
        # After the step the input is the ramp's end, its derivative spent.
        assert ramped.getReal([vr["flow_speed"]])[0] == pytest.approx(u0 + rate * (t + 1.0), abs=1e-12)
        a, b, c = (np.array(x.getReal(refs)) for x in (ramped, fine, held))
        worst_ramped = np.maximum(worst_ramped, np.abs(a - b))
        worst_held = np.maximum(worst_held, np.abs(c - b))
        change = np.maximum(change, np.abs(b - start_values))
    assert ramped.getReal([vr["flow_speed"]])[0] == pytest.approx(u1, abs=1e-12)
    for name, r, h, c in zip(WATCHED, worst_ramped, worst_held, change):
        print(f"{name}: change {c:.4e}, ramp vs fine {r / c:.2e}, held vs fine {h / c:.2e} of the change")
        assert r <= 1e-3 * c, f"{name}: the ramp is {r:e} off the fine steps, the change {c:e}"
        assert 20.0 * r <= h, f"{name}: the ramp ({r:e}) is not far closer to the fine steps than holding ({h:e})"


def test_output_derivatives_are_the_outputs_slopes(new_slave, vr, model_description):
    """Over 20 s after the current steps from 1.6 to 2.0 m/s, at the defaults (20 cable
    segments, 15 blade elements, solver_step 0.1 s), each derivative equals the central
    difference of its output over the 0.01 s steps either side, to a share of the largest such
    difference over the run. Measured: the kinematics (position, attitude, the attachment point)
    within 1.3e-4, held to 1e-3; the accelerations, spin-up and power within 6.9e-3, held to
    2e-2, their rounding and the sub-step's held rotor loads being what is left; the anchor
    tension within 1.8e-2, held to 3e-2. The top tension's derivative is the cable's equations'
    (its damping reads the node below's acceleration under them), which the cable's implicit
    sub-steps, damping its stiff axial motion, follow only after the jump has passed: within
    0.18 of the largest slope in the first 0.5 s (held to 0.25) and 6.1e-2 after (held to
    0.08)."""
    names = [v.name for v in model_description.modelVariables if v.causality == "output" and v.type == "Real"]
    slave = start(new_slave, vr, "slopes")
    slave.setReal([vr["flow_speed"]], [2.0])
    flagged = []
    for name in names:
        try:
            slave.getRealOutputDerivatives([vr[name]], [1])
            flagged.append(name)
        except FMICallException:
            pass
    for must in ("depth", "pitch", "power", "cable_tension_top", "cable_tension_anchor"):
        assert must in flagged
    refs = [vr[n] for n in flagged]
    h, n = 0.01, 2000
    values, slopes = [], []
    for k in range(n + 1):
        values.append(slave.getReal(refs))
        slopes.append(slave.getRealOutputDerivatives(refs, [1] * len(refs)))
        if k < n:
            slave.doStep(currentCommunicationPoint=k * h, communicationStepSize=h)
    values, slopes = np.array(values), np.array(slopes)
    differences = (values[2:] - values[:-2]) / (2.0 * h)
    early = np.arange(1, n) * h < 0.5
    for i, name in enumerate(flagged):
        scale = np.abs(differences[:, i]).max()
        error = np.abs(slopes[1:-1, i] - differences[:, i])
        if name == "cable_tension_top":
            bounds = [(early, 0.25), (~early, 0.08)]
        elif name == "cable_tension_anchor":
            bounds = [(early | ~early, 0.03)]
        else:
            bounds = [(early | ~early, 1e-3 if name in KINEMATICS else 0.02)]
        for window, tolerance in bounds:
            worst = error[window].max()
            print(f"{name}: largest slope {scale:.4e}, worst {worst / scale:.2e} of it")
            assert worst <= tolerance * scale, f"{name}: {worst:e} off the central differences, slopes up to {scale:e}"


KINEMATICS = {"depth", "x", "y", "roll", "pitch", "yaw", "anchor_distance", "cap_x", "cap_y", "cap_depth"}


def test_bad_calls_are_refused_and_change_nothing(new_slave, vr, log_categories):
    slave = new_slave("bad")
    name = "bad"
    fs = vr["flow_speed"]
    # Set before initialization, the derivative is for the first step.
    slave.setRealInputDerivatives([fs], [1], [0.1])
    bad_sets = [
        ([fs], [0], [0.2]),  # order 0 is not allowed (FMI 2.0)
        ([fs], [2], [0.2]),  # this FMU interpolates to first order
        ([fs], [-1], [0.2]),
        ([fs], [1], [float("nan")]),
        ([fs], [1], [float("inf")]),
        ([fs, 987654], [1, 1], [0.2, 0.0]),  # unknown value reference
        ([fs, vr["depth"]], [1, 1], [0.2, 0.0]),  # an output
        ([fs, vr["solver_step"]], [1, 1], [0.2, 0.0]),  # a parameter
        ([fs, vr["cable_segments"]], [1, 1], [0.2, 0.0]),  # an Integer
        ([fs, fs], [1, 1], [0.2, 0.3]),  # twice
    ]
    for refs, orders, values in bad_sets:
        expect_error(lambda: slave.setRealInputDerivatives(refs, orders, values), name, log_categories)
    slave.setupExperiment(startTime=0.0)
    slave.enterInitializationMode()
    # Output derivatives are not there before the first step's state is (FMI 2.0's table).
    expect_error(lambda: slave.getRealOutputDerivatives([vr["depth"]], [1]), name, log_categories)
    slave.exitInitializationMode()
    bad_gets = [
        ([vr["depth"]], [0]),
        ([vr["depth"]], [2]),
        ([vr["depth"], 987654], [1, 1]),
        ([vr["depth"], fs], [1, 1]),  # an input
        ([vr["depth"], vr["blade_pitch_actual_1"]], [1, 1]),  # an output without a derivative
    ]
    slave.doStep(currentCommunicationPoint=0.0, communicationStepSize=1.0)
    # The refused calls left the 0.1 m/s per second of before initialization, spent now.
    assert slave.getReal([fs])[0] == pytest.approx(1.7, abs=1e-12)
    for refs, orders in bad_gets:
        expect_error(lambda: slave.getRealOutputDerivatives(refs, orders), name, log_categories)
    # A ramp that would leave the input's range by the step's end is refused before the step.
    slave.setRealInputDerivatives([vr["fill_fore"]], [1], [1.0])
    expect_error(lambda: slave.doStep(currentCommunicationPoint=1.0, communicationStepSize=1.0), name, log_categories)
    # Refused calls leave a ramp that was set as it was: the next step ramps fill_fore at it.
    slave.setRealInputDerivatives([vr["fill_fore"]], [1], [0.01])
    fill = slave.getReal([vr["fill_fore"]])[0]
    for order in (0, 2):
        expect_error(lambda: slave.setRealInputDerivatives([vr["fill_fore"]], [order], [0.5]), name, log_categories)
    slave.doStep(currentCommunicationPoint=1.0, communicationStepSize=1.0)
    assert slave.getReal([vr["fill_fore"]])[0] == pytest.approx(fill + 0.01, abs=1e-12)
    slave.terminate()
    expect_error(lambda: slave.setRealInputDerivatives([fs], [1], [0.1]), name, log_categories)
    # After fmi2Terminate the outputs and their derivatives stay readable.
    assert np.isfinite(slave.getRealOutputDerivatives([vr["depth"]], [1])[0])


def test_with_rated_control_the_power_derivative_follows_the_law_it_is_on(new_slave, vr):
    """generator_control 3, the current stepped from 1.9 to 2.0 m/s: the rotors spin up past the
    rated speed, where the generators hold rated_power (500 kW each), and slow back under it as
    the pitch loop acts. Held, the power's derivative is 0 (measured 3e-3 W/s); on the K w^2 law
    it is the central difference's to 3e-2 of the largest (measured 2.4e-2, where the dynamic
    wake's update every wake_interval, 0.3 s, steps the rotors' loads: the power's slopes here
    are 40 times smaller than after the default run's jump, the wake's steps no smaller). Where the speed
    crosses the rated speed the power has a corner, and the derivative is that of the branch
    the speed is on: the differences within two steps of it are left out."""
    slave = new_slave("rated slopes")
    slave.setupExperiment(startTime=0.0)
    slave.setInteger([vr["generator_control"]], [3])
    slave.setReal([vr["flow_speed"]], [1.9])
    slave.enterInitializationMode()
    slave.exitInitializationMode()
    slave.setReal([vr["flow_speed"]], [2.0])
    rated = slave.getReal([vr["rated_power"]])[0]
    refs = [vr["power_1"], vr["rotor_speed_1"]]
    h, n = 0.01, 1500
    values, slopes = [], []
    for k in range(n + 1):
        values.append(slave.getReal(refs))
        slopes.append(slave.getRealOutputDerivatives(refs, [1, 1]))
        if k < n:
            slave.doStep(currentCommunicationPoint=k * h, communicationStepSize=h)
    values, slopes = np.array(values), np.array(slopes)
    held = values[:, 0] > rated * (1 - 1e-6)
    assert held.any() and (~held).any(), "the run reaches rated power and leaves it"
    differences = (values[2:] - values[:-2]) / (2.0 * h)
    inner = slopes[1:-1]
    # Each inner sample k with its stencil k +- 1 and one step more on either side on one
    # branch: the step after the corner still carries the generator's lag and the pitch's turn.
    far = np.ones(n - 1, dtype=bool)
    for corner in np.flatnonzero(held[1:] != held[:-1]):
        far[max(corner - 3, 0) : corner + 3] = False
    one_branch = far
    on_rated, on_law = one_branch & held[1:-1], one_branch & ~held[1:-1]
    assert np.abs(inner[on_rated, 0]).max() <= 1e-6 * rated
    scale = np.abs(differences[on_law, 0]).max()
    worst = np.abs(inner[on_law, 0] - differences[on_law, 0]).max()
    print(f"power_1 on the law: largest slope {scale:.4e}, worst {worst / scale:.2e} of it")
    assert worst <= 0.03 * scale
    # The spin-up has no corner: the speed's derivative holds across it (measured 2.1e-2, in
    # the first step after the jump).
    scale = np.abs(differences[:, 1]).max()
    worst = np.abs(inner[:, 1] - differences[:, 1]).max()
    print(f"rotor_speed_1: largest slope {scale:.4e}, worst {worst / scale:.2e} of it")
    assert worst <= 0.03 * scale
